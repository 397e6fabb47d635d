//! Independent runs in parallel.

use crate::error::{Error, Result};
use crate::sqp::IterationLog;
use rayon::prelude::*;

/// What a batch of plans reports while it runs (from the worker threads).
#[derive(Debug, Clone, Copy)]
pub enum Progress<'a, T> {
    /// The plan labelled `plan` finished an SQP iteration.
    Iteration {
        /// Which plan (an objective's alias, a road and K).
        plan: &'a str,
        /// Its log line.
        log: &'a IterationLog,
    },
    /// The plan labelled `plan` finished with `result`.
    Done {
        /// Which plan.
        plan: &'a str,
        /// Its result.
        result: &'a T,
    },
}

/// Maps `f` over `items` on a thread pool of `threads` workers (`None`: one per core) and
/// returns the results in the order of `items`, whatever order they finish in.
///
/// Every item is its own task (no batching), so a few long runs next to many short ones still
/// keep all workers busy. Put the longest items first for the best balance.
pub fn par_map<T, R, F>(items: &[T], threads: Option<usize>, f: F) -> Result<Vec<R>>
where
    T: Sync,
    R: Send,
    F: Fn(&T) -> R + Sync + Send,
{
    if threads == Some(0) {
        return Err(Error::invalid(
            "jobs",
            "the number of threads must be at least 1",
        ));
    }
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n);
    }
    let pool = builder
        .build()
        .map_err(|e| Error::invalid("jobs", format!("cannot start the thread pool: {e}")))?;
    Ok(pool.install(|| items.par_iter().with_max_len(1).map(&f).collect()))
}

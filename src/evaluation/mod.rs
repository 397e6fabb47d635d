//! Evaluation of the planner after the paper's section 4: the five objectives run side by
//! side on one scenario ([`compare`](mod@compare)), the discrete search for the `K` of weighted-centering
//! over a family of U-turns ([`tune_k`](mod@tune_k)), the figures of both ([`figure`]), and the paper's
//! published numbers to compare against ([`paper`]).
//!
//! Runs are independent plans, so they are spread over a thread pool ([`batch`]); each plan
//! is deterministic, and results are always returned in input order, so the output does not
//! depend on the number of threads.

pub mod batch;
pub mod compare;
pub mod figure;
pub mod paper;
pub mod tune_k;

pub use batch::par_map;
pub use compare::{
    compare, objective_problems, table_csv, table_markdown, AfterCurve, ObjectiveRun, TableRow,
};
pub use tune_k::{parse_grid, search_k, uturn_family, KPoint, KSearch, UTURN_FAMILY_CURVATURES};

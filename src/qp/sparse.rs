//! Compressed-sparse-column matrices assembled from triplets, for the sparse form of a stage
//! QP that the reference backend solves.

/// A compressed-sparse-column matrix.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CscMatrix {
    /// Rows.
    pub m: usize,
    /// Columns.
    pub n: usize,
    /// Column pointers, length `n + 1`.
    pub colptr: Vec<usize>,
    /// Row index of each stored entry.
    pub rowval: Vec<usize>,
    /// Value of each stored entry.
    pub nzval: Vec<f64>,
}

/// Collects `(row, col, value)` entries and compresses them, summing duplicates. Its buffers
/// are kept between uses so that repeated assembly does not allocate once warmed up.
#[derive(Debug, Clone, Default)]
pub struct TripletBuilder {
    rows: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<f64>,
    count: Vec<usize>,
    next: Vec<usize>,
    order: Vec<usize>,
}

impl TripletBuilder {
    /// Adds `value` at `(row, col)`.
    #[inline]
    pub fn push(&mut self, row: usize, col: usize, value: f64) {
        self.rows.push(row);
        self.cols.push(col);
        self.vals.push(value);
    }

    /// Compresses into `out` (an `m x n` matrix), rows sorted within each column, duplicates
    /// summed.
    pub fn compress_into(&mut self, m: usize, n: usize, out: &mut CscMatrix) {
        let nnz = self.rows.len();
        self.count.clear();
        self.count.resize(n + 1, 0);
        for &c in &self.cols {
            self.count[c + 1] += 1;
        }
        for c in 0..n {
            self.count[c + 1] += self.count[c];
        }
        // Counting sort by column, then by row within each column.
        self.order.clear();
        self.order.resize(nnz, 0);
        self.next.clear();
        self.next.extend_from_slice(&self.count);
        for k in 0..nnz {
            let c = self.cols[k];
            self.order[self.next[c]] = k;
            self.next[c] += 1;
        }
        out.m = m;
        out.n = n;
        out.colptr.clear();
        out.rowval.clear();
        out.nzval.clear();
        out.colptr.push(0);
        for c in 0..n {
            let (a, b) = (self.count[c], self.count[c + 1]);
            let rows = &self.rows;
            self.order[a..b].sort_unstable_by_key(|&k| rows[k]);
            let mut last_row = usize::MAX;
            for idx in a..b {
                let k = self.order[idx];
                let r = self.rows[k];
                if r == last_row {
                    *out.nzval.last_mut().expect("an entry was pushed") += self.vals[k];
                } else {
                    out.rowval.push(r);
                    out.nzval.push(self.vals[k]);
                    last_row = r;
                }
            }
            out.colptr.push(out.rowval.len());
        }
    }
}

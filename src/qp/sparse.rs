//! Compressed-sparse-column matrices assembled from triplets into reused buffers.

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

impl CscMatrix {
    /// `y = A x`.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for c in 0..self.n {
            for k in self.colptr[c]..self.colptr[c + 1] {
                y[self.rowval[k]] += self.nzval[k] * x[c];
            }
        }
    }

    /// `x' A x` for a matrix holding the upper triangle of a symmetric one.
    pub fn quad_form_upper(&self, x: &[f64]) -> f64 {
        let mut acc = 0.0;
        for c in 0..self.n {
            for k in self.colptr[c]..self.colptr[c + 1] {
                let r = self.rowval[k];
                let v = self.nzval[k] * x[r] * x[c];
                acc += if r == c { v } else { 2.0 * v };
            }
        }
        acc
    }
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
    /// Forgets the entries, keeps the capacity.
    pub fn clear(&mut self) {
        self.rows.clear();
        self.cols.clear();
        self.vals.clear();
    }

    /// Adds `value` at `(row, col)`.
    #[inline]
    pub fn push(&mut self, row: usize, col: usize, value: f64) {
        self.rows.push(row);
        self.cols.push(col);
        self.vals.push(value);
    }

    /// Calls `f(row, col, value)` for every entry pushed.
    pub fn for_each(&self, mut f: impl FnMut(usize, usize, f64)) {
        for k in 0..self.rows.len() {
            f(self.rows[k], self.cols[k], self.vals[k]);
        }
    }

    /// Number of entries pushed.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// True when nothing was pushed.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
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

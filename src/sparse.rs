//! Compressed sparse column matrices for clarabel, from triplets.

use clarabel::algebra::CscMatrix;

/// An `m × n` CSC matrix from `(row, col, value)` triplets (no duplicates),
/// rows sorted within each column as clarabel requires.
pub(crate) fn csc(m: usize, n: usize, mut trips: Vec<(usize, usize, f64)>) -> CscMatrix<f64> {
    trips.sort_by_key(|&(r, c, _)| (c, r));
    let mut colptr = vec![0usize; n + 1];
    for &(_, c, _) in &trips {
        colptr[c + 1] += 1;
    }
    for c in 0..n {
        colptr[c + 1] += colptr[c];
    }
    let rowval = trips.iter().map(|t| t.0).collect();
    let nzval = trips.iter().map(|t| t.2).collect();
    CscMatrix::new(m, n, colptr, rowval, nzval)
}

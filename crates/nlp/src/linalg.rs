//! Small dense and sparse linear-algebra helpers used by the solver and the AD adapter.

use nalgebra::{DMatrix, SymmetricEigen};

/// Writes into `out` the projection of the symmetric `k x k` matrix `h` (row-major) onto the
/// cone of positive semidefinite matrices: `V max(Λ, 0) V'`, the nearest PSD matrix in the
/// Frobenius norm (Higham, "Computing a nearest symmetric positive semidefinite matrix", 1988).
/// A matrix that is already PSD (a Cholesky factorization succeeds) is copied unchanged.
pub fn project_psd(k: usize, h: &[f64], out: &mut [f64]) {
    if k == 1 {
        out[0] = h[0].max(0.0);
        return;
    }
    let m = DMatrix::from_row_slice(k, k, h);
    if m.clone().cholesky().is_some() {
        out.copy_from_slice(h);
        return;
    }
    let eig = SymmetricEigen::new(m);
    let v = &eig.eigenvectors;
    for a in 0..k {
        for b in 0..k {
            let mut s = 0.0;
            for (l, &lam) in eig.eigenvalues.iter().enumerate() {
                if lam > 0.0 {
                    s += v[(a, l)] * lam * v[(b, l)];
                }
            }
            out[a * k + b] = s;
        }
    }
}

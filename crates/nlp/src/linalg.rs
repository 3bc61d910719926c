//! Small dense and sparse linear-algebra helpers used by the solver and the AD adapter.

use nalgebra::{DMatrix, SMatrix, SymmetricEigen};

/// Writes into `out` the positive semidefinite modification `V |Λ| V'` of the symmetric `k x k`
/// matrix `h` (row-major): eigenvalues are replaced by their absolute values (Greenstadt 1967;
/// Nocedal & Wright 2006, sect. 3.4). Unlike the nearest PSD matrix `V max(Λ, 0) V'` (Higham
/// 1988), which leaves no curvature at all in the directions of negative curvature, this keeps
/// the step in those directions at the scale the problem's curvature sets; projecting to zero
/// produced LP-like steps to far vertices (HS 63 then stalled at a local minimum of the
/// constraint violation). A matrix that is already PSD (Cholesky succeeds) is copied unchanged.
///
/// Up to 8 x 8 the matrix is a fixed-size (stack) `SMatrix` (the same Cholesky and symmetric
/// eigen algorithms, without the three heap allocations per call that dominated a per-element
/// projection of the cart-pole's 3 x 3 blocks).
pub fn project_psd(k: usize, h: &[f64], out: &mut [f64]) {
    // `SymmetricEigen` needs a literal dimension (`DimSub<U1>`), hence one arm per size.
    macro_rules! fixed {
        ($($k:literal),*) => {
            match k {
                1 => out[0] = h[0].abs(),
                $($k => {
                    let m = SMatrix::<f64, $k, $k>::from_row_slice(h);
                    if m.cholesky().is_some() {
                        out.copy_from_slice(h);
                        return;
                    }
                    let eig = SymmetricEigen::new(m);
                    let v = &eig.eigenvectors;
                    for a in 0..$k {
                        for b in 0..$k {
                            let mut s = 0.0;
                            for (l, &lam) in eig.eigenvalues.iter().enumerate() {
                                s += v[(a, l)] * lam.abs() * v[(b, l)];
                            }
                            out[a * $k + b] = s;
                        }
                    }
                })*
                _ => project_psd_dynamic(k, h, out),
            }
        };
    }
    fixed!(2, 3, 4, 5, 6, 7, 8)
}

fn project_psd_dynamic(k: usize, h: &[f64], out: &mut [f64]) {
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
                s += v[(a, l)] * lam.abs() * v[(b, l)];
            }
            out[a * k + b] = s;
        }
    }
}

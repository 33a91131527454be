//! Linear algebra of the small fixed-size matrices of an N-dimensional map, for any N: the
//! determinant, a linear solve and the eigenvalues. nalgebra's fixed-size routines need
//! per-dimension trait bounds that a `const N` cannot name, so these go through its dynamic
//! matrices (N is at most a few; the maps' integrations dominate), with N = 1 in closed form.

use nalgebra::{Complex, DMatrix, DVector, SMatrix, SVector};

/// det(m).
pub fn determinant<const N: usize>(m: &SMatrix<f64, N, N>) -> f64 {
    match N {
        1 => m[(0, 0)],
        _ => DMatrix::from_fn(N, N, |r, c| m[(r, c)]).determinant(),
    }
}

/// The solution x of m x = b (LU with partial pivoting), or `None` where m is singular.
pub fn solve<const N: usize>(
    m: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
) -> Option<SVector<f64, N>> {
    if N == 1 {
        return Some(SVector::<f64, N>::repeat(b[0] / m[(0, 0)]));
    }
    let x = DMatrix::from_fn(N, N, |r, c| m[(r, c)])
        .lu()
        .solve(&DVector::from_fn(N, |r, _| b[r]))?;
    Some(SVector::<f64, N>::from_fn(|r, _| x[r]))
}

/// The eigenvalues of m, in no particular order.
pub fn eigenvalues<const N: usize>(m: &SMatrix<f64, N, N>) -> Vec<Complex<f64>> {
    match N {
        1 => vec![Complex::new(m[(0, 0)], 0.0)],
        _ => DMatrix::from_fn(N, N, |r, c| m[(r, c)])
            .complex_eigenvalues()
            .iter()
            .copied()
            .collect(),
    }
}

//! The dense products of the responses: one GEMM per block of samples (matrixmultiply's,
//! called directly for the shapes the outputs take).

use nalgebra::DMatrix;

/// `c = (a b[:, ..c.nrows()])^T`, column-major, by matrixmultiply's GEMM whatever the sizes
/// (nalgebra's `gemm` uses it only above 5 rows), as `b^T a^T`: `a` has few rows (the
/// outputs), `b` many columns (the block's samples), and the kernel's tiles (8 x 4 with AVX2)
/// are filled better with the samples as rows; each output's samples are then contiguous for
/// its trackers.
pub(super) fn gemm_transposed(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &mut DMatrix<f64>) {
    let (m, k, n) = (a.nrows(), a.ncols(), c.nrows());
    assert!(b.nrows() == k && b.ncols() >= n && c.ncols() == m);
    gemm_transposed_slices(m, k, n, a.as_slice(), b.as_slice(), c.as_mut_slice());
}

/// [`gemm_transposed`] on column-major slices: `a` (m x k), the first `n` columns of `b`
/// (k x n or more), `c` (n x m, its first `n m` values).
pub(super) fn gemm_transposed_slices(
    m: usize,
    k: usize,
    n: usize,
    a: &[f64],
    b: &[f64],
    c: &mut [f64],
) {
    assert!(a.len() >= m * k && b.len() >= k * n && c.len() >= n * m);
    if m == 0 || n == 0 {
        return;
    }
    // SAFETY: column-major storage of the three matrices, whose lengths were checked above:
    // `a` is m x k, the first n columns of `b` are k x n, `c` is n x m; `c` does not alias
    // `a` or `b` (it is borrowed mutably). Element (i, j) of `b^T` (n x k) is `b[j + i k]`,
    // of `a^T` (k x m) `a[j + i m]` and of `c` (n x m) `c[i + j n]`: row strides `k`, `m`,
    // 1 and column strides 1, 1, `n`.
    unsafe {
        matrixmultiply::dgemm(
            n,
            k,
            m,
            1.0,
            b.as_ptr(),
            k as isize,
            1,
            a.as_ptr(),
            m as isize,
            1,
            0.0,
            c.as_mut_ptr(),
            1,
            n as isize,
        );
    }
}

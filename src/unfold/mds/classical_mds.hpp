#pragma once
// Classical (Torgerson-Gower) multidimensional scaling of a dense distance matrix.
#include <Eigen/Core>

namespace unfold::mds {

/// Embeds k points in `dims` dimensions from their pairwise distances D (k x k, input units;
/// symmetrized as (D + D^T)/2, diagonal ignored). Double centering B = -1/2 J D.^2 J, then the
/// top `dims` eigenpairs of B (Lanczos, Spectra: O(k^2) per iteration, 0.04 s at k = 2000; the
/// dense O(k^3) solver for k below about 40).
/// Returns X (k x dims, same units as D), centred at the origin, column c = sqrt(lambda_c) v_c with
/// lambda_1 >= lambda_2 >= ... (principal axes). Columns for non-positive eigenvalues are zero.
/// Sign convention: in each column the entry of largest magnitude is positive.
/// Exact (up to an orthogonal transform, reflections included) for Euclidean distances of points
/// in R^dims. Throws unfold::Error on a non-square or non-finite D or dims < 1.
Eigen::MatrixXd classical_mds(const Eigen::MatrixXd& D, int dims = 3);

}  // namespace unfold::mds

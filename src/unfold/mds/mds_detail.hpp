#pragma once
// Internals shared by the MDS sources (not installed API).
#include <Eigen/Core>
#include <string>

namespace unfold::mds::detail {

/// Top `dims` eigenpairs of B = -1/2 J (D.^2) J for a k x k distance matrix (symmetrized):
/// values descending (dims-vector, 0 past the first min(dims, k)), vectors k x dims (zero columns
/// past k), each column's largest-magnitude entry positive. Also the row means of D.^2 (delta_mu of
/// de Silva-Tenenbaum).
struct CenteredEigen {
  Eigen::VectorXd values;
  Eigen::MatrixXd vectors;
  Eigen::VectorXd mean_squared;  ///< k-vector: mean over j of D_ij^2
};
CenteredEigen centered_top_eigenpairs(const Eigen::MatrixXd& D, int dims, const std::string& who);

/// Flips the sign of each column of M so that its largest-magnitude entry is positive (ties: the
/// first one).
void normalize_column_signs(Eigen::MatrixXd& M);

}  // namespace unfold::mds::detail

#pragma once
// Reusable closest-point queries against a fixed 3D point set (kd-tree, nanoflann; parallel).
#include <Eigen/Core>
#include <memory>

namespace unfold::align {

/// Result of ClosestPoints::nearest for q query points.
struct NearestPoints {
  Eigen::VectorXi indices;            ///< q: row of the point set closest to each query
  Eigen::VectorXd squared_distances;  ///< q: squared Euclidean distance to it (units^2)
};

/// A kd-tree over the rows of V (n x 3), built once and queried many times (e.g. every ICP
/// iteration). The points are copied, so V may be discarded after construction. Queries are
/// const and thread-safe; batched queries run in parallel over the queries with oneTBB.
/// Ties between equidistant points are resolved by the tree (deterministically, not by index).
class ClosestPoints {
 public:
  /// Builds the tree over the rows of V (n x 3, n >= 1, finite coordinates); throws unfold::Error
  /// otherwise. O(n log n).
  explicit ClosestPoints(const Eigen::MatrixXd& V);
  ~ClosestPoints();
  ClosestPoints(ClosestPoints&&) noexcept;
  ClosestPoints& operator=(ClosestPoints&&) noexcept;
  ClosestPoints(const ClosestPoints&) = delete;
  ClosestPoints& operator=(const ClosestPoints&) = delete;

  /// Closest point for every row of Q (q x 3, same units as V): `auto [I, D2] = tree.nearest(Q);`
  /// Rows with non-finite coordinates get index -1 and distance +infinity.
  NearestPoints nearest(const Eigen::MatrixXd& Q) const;

  /// Same as above into caller-owned vectors (resized to q), for allocation-free loops.
  void nearest(const Eigen::MatrixXd& Q, Eigen::VectorXi& indices, Eigen::VectorXd& squared_distances) const;

  /// Index of the point closest to q; its squared distance in *squared_distance when non-null.
  int nearest(const Eigen::RowVector3d& q, double* squared_distance = nullptr) const;

  /// Number of points n.
  int size() const;

  /// The points (n x 3) the tree was built over.
  const Eigen::MatrixXd& points() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace unfold::align

#pragma once
// Generalized winding number of a triangle soup (Jacobson et al. 2013), evaluated fast with a
// bounding-volume hierarchy and the far-field dipole approximation of Barill et al. 2018.
// Internal to the tetrahedralization stage.
#include <Eigen/Core>
#include <memory>
#include <vector>

namespace unfold::tet {

class WindingNumber {
 public:
  /// V: n x 3, F: m x 3. Faces with any orientation are accepted; the winding number is about
  /// +1 inside a closed outward-oriented surface, -1 inside an inward-oriented one, 0 outside.
  WindingNumber(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);
  ~WindingNumber();
  WindingNumber(const WindingNumber&) = delete;
  WindingNumber& operator=(const WindingNumber&) = delete;

  /// Winding number at q. Exact (up to rounding) near the surface, within about 1e-3 far away.
  double operator()(const Eigen::Vector3d& q) const;
  /// Winding numbers (q) at each row of Q (q x 3), in parallel.
  Eigen::VectorXd evaluate(const Eigen::MatrixXd& Q) const;

 private:
  struct Node {
    Eigen::Vector3d center;  // area-weighted centroid
    Eigen::Vector3d normal;  // sum of area vectors (half cross products)
    double radius = 0.0;     // distance from center to the farthest face vertex
    int left = -1, right = -1;
    int begin = 0, end = 0;  // face range (leaves)
  };
  int build(int begin, int end);
  std::vector<Node> nodes_;
  std::vector<int> order_;  // face permutation, leaves reference [begin, end)
  Eigen::MatrixXd V_;
  Eigen::MatrixXi F_;
};

}  // namespace unfold::tet

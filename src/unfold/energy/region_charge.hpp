#pragma once
// Region charges: an optional addition to Eq. 4's charge term that makes small parts unfold.
//
// Why: Eq. 4's charge is -(1/2) sum over pairs ||x_i - x_j||^2 = -(n/2) sum ||x_i - c||^2, so its
// force on a vertex is proportional to its distance from the centroid: an affine "explosion"
// field. A uniform stretch along the shape's long axis answers that field almost perfectly, while
// opening a curled finger or lifting an arm off the torso moves little mass and gains little
// moment. Measured: McGill b62 (hand) and b96 (human) keep their curled fingers and lowered arms at
// every alpha down to 250, where they are stretched by 60 %.
//
// The region charge repeats the (log) charge inside K soft regions of the rest shape:
//   E_R = -(beta / (2 K)) sum_k log I_k,   I_k = sum_i a_ki ||x_i - c_k||^2 / A_k,
//   c_k = sum_i a_ki x_i / A_k,  A_k = sum_i a_ki,  a_ki = m_i exp(-d_k(i)^2 / (2 sigma^2)),
// with m_i the vertex's rest volume (a quarter of its one-ring), d_k the shortest-path distance
// along tet edges in the rest shape from the k-th of K farthest-point centres, and sigma = width
// times the largest such distance found. In the log form a uniform stretch by (1 + s) gains
// beta s for any K, while opening a hand's fingers raises the hand region's own moment by a large
// factor: the charge rewards unfolding each part in proportion to the part's size. The term is
// invariant to rigid motions and to scaling (up to a constant), like the rest of the problem.
// Its Hessian is a per-vertex diagonal plus 4 K positive rank-one terms (hessian_parts), which
// the Newton solver adds by Sherman-Morrison-Woodbury like the global charge's dense part.
#include <Eigen/Core>

namespace unfold::energy {

/// The region charge's regions and weight (solve options; 0 weight = the paper's energy).
struct RegionChargeOptions {
  int regions = 16;     ///< K, the number of soft regions
  double weight = 0.0;  ///< beta; 0 = off (the paper's Eq. 4 alone)
  double width = 0.15;  ///< sigma as a fraction of the largest centre distance
};

/// Eq. 4's log charge repeated inside K soft regions of the rest shape (Gaussian weights of the
/// tet-edge distance to K farthest-point centres), so small parts unfold as the whole does.
class RegionCharge {
 public:
  RegionCharge() = default;  ///< inactive
  /// x_rest: 3n normalized rest dofs (x[3i + c]); edges: e x 2 vertex pairs (the tet-mesh edges)
  /// with rest lengths `lengths` (e); mass: n positive vertex weights. At most n regions (more
  /// are capped to n: regions() says how many). Throws unfold::Error for bad options (regions < 1,
  /// weight < 0, width <= 0), sizes, a mesh without extent, or a width so small that a region
  /// holds only its centre; energy() and its derivatives throw if a region collapses to a point.
  RegionCharge(const Eigen::VectorXd& x_rest, const Eigen::MatrixXi& edges, const Eigen::VectorXd& lengths,
               const Eigen::VectorXd& mass, const RegionChargeOptions& options);

  bool active() const { return weight_ > 0 && a_.rows() > 0; }  ///< adds to the energy
  int regions() const { return static_cast<int>(a_.rows()); }  ///< K, at most the vertex count
  /// K x n region weights a_ki.
  const Eigen::MatrixXd& weights() const { return a_; }
  /// Farthest-point centre vertex of each region.
  const Eigen::VectorXi& centres() const { return centres_; }

  /// E_R at dofs x (3n); 0 when inactive.
  double energy(const Eigen::VectorXd& x) const;
  /// Adds scale * grad E_R into g (3n).
  void add_gradient(const Eigen::VectorXd& x, double scale, Eigen::VectorXd& g) const;
  /// The Hessian of scale * E_R (scale > 0) as diag(d) (x) I_3 + U U^T: d (n) per vertex and U
  /// (3n x 4K) dense columns (3 per region and coordinate, 1 along each region's gradient).
  void hessian_parts(const Eigen::VectorXd& x, double scale, Eigen::VectorXd& d, Eigen::MatrixXd& U) const;

 private:
  struct Moments {
    Eigen::MatrixXd c;   // 3 x K centroids
    Eigen::VectorXd I;   // K moments
  };
  Moments moments(const Eigen::VectorXd& x) const;

  double weight_ = 0.0;
  Eigen::MatrixXd a_;      // K x n
  Eigen::VectorXd A_;      // K
  Eigen::VectorXi centres_;
};

}  // namespace unfold::energy

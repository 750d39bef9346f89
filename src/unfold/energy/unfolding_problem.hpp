#pragma once
// The unfolding problem of Sec. 3: minimize Eq. 4 subject to Eqs. 5 and 6 with the centroid fixed.
//
// Normalization (so that alpha means the same at any scale and resolution):
//   coordinates are x_i = (v_i - c0) / L with c0 the rest centroid and L^3 the total rest volume;
//   charge term   E_c = phi(I), I = (1 / n^2) sum_{i<j} ||x_i - x_j||^2 = (1 / n) sum_i ||x_i||^2
//                 (the mean squared distance to the centroid; the sum form is exact while the
//                 centroid stays at 0, which the solvers enforce), with phi one of two forms:
//                   linear: phi(I) = -I / 2, the paper's Eq. 4 charge springs with k = 1 / n^2;
//                   log:    phi(I) = -log(I) / 2. Its gradient is the linear one divided by I, so
//                           a stationary point is one of Eq. 4 with charge constant k = 1 / (n^2 I)
//                           at the solution: the charges are normalized by the canonical pose's
//                           own size instead of the rest volume, which makes the stretch that
//                           balances them depend far less on the shape's aspect (a thin rope or
//                           coil stretches like a compact body instead of tens of times more);
//   edge springs  E_s = (kappa alpha / 2) sum_e (V_e / V) ((l_e - r_e) / r_e)^2,
//                 V_e a sixth of the rest volume of the tets around edge e, so sum_e V_e = V and
//                 E_s is a volume-weighted mean squared strain;
//   constraints   ring_i(x) / l_i = 1 (Eq. 5) and vol_t(x) / vol0_t >= eps / vol0_t (Eq. 6), with
//                 eps = min_t vol0_t / 100: every constraint is relative to its rest value.
// Scaling the input by s therefore scales the solution by exactly s, and refining the tet mesh
// leaves both terms' magnitudes unchanged. kappa (alpha_calibration(): kAlphaCalibration for the
// linear charge, kAlphaCalibrationLog for the log one) is fixed once per form so that the paper's
// default alpha = 5000 stretches SCAPE mesh000 by about Table I's 14 %.
#include <Eigen/Core>
#include <optional>
#include <string_view>
#include <vector>

#include "unfold/energy/pose_guide.hpp"
#include "unfold/energy/region_charge.hpp"

namespace unfold::energy {

/// The 6 edges of a tet as pairs of its local vertex slots, in the order of tet_edges().
inline constexpr int kTetEdgeVertices[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

/// Multiplies alpha with the linear charge; see the header comment and README ("Calibration of alpha").
inline constexpr double kAlphaCalibration = 0.08;
/// Multiplies alpha with the log charge (CanonicalPoseOptions' default form; UnfoldingProblem's
/// constructor defaults to linear): 0.5 kAlphaCalibration / I*, I* = 2.4217 the moment of SCAPE
/// mesh000's canonical pose under the linear charge. 0.08 / I* made the two forms
/// share mesh000's canonical pose on its TetGen -pY mesh (the log gradient is the linear one over I);
/// the factor 0.5 recalibrates for the default quality tet mesh (radius-edge 2), which is stiffer:
/// alpha 5000 stretches SCAPE mesh000 by 14.3 % on it, Table I's 14 % (README, "Calibration of
/// alpha"). Until session 12 the factor was 1: an old `--charge log --alpha A` is `--alpha 2A` now.
inline constexpr double kAlphaCalibrationLog = 0.5 * 0.08 / 2.4217;

/// The form phi of the charge term (header comment).
enum class ChargeForm { linear, log };
/// "linear" or "log".
const char* charge_form_name(ChargeForm form);
/// The form named "linear" or "log"; nullopt for any other name.
std::optional<ChargeForm> charge_form_from_name(std::string_view name);
/// kAlphaCalibration or kAlphaCalibrationLog.
double alpha_calibration(ChargeForm form);

/// phi(I) and its first two derivatives.
struct ChargeDerivatives {
  double value = 0, d1 = 0, d2 = 0;
};

/// The paper's default edge-spring weight (Sec. 4.2.2).
inline constexpr double kDefaultAlpha = 5000.0;

/// The unfolding problem of Sec. 3 on one tet mesh: Eq. 4's energy (charge plus alpha-weighted
/// edge springs) with its derivatives, Eq. 5's one-ring volumes and Eq. 6's bounds, in normalized
/// dofs; what both solvers minimize.
class UnfoldingProblem {
 public:
  /// V_rest: n x 3 rest positions (file units), T: k x 4 positively oriented tets using every
  /// vertex; alpha: the edge springs' weight of Eq. 4 (dimensionless, the paper's 5000 by
  /// default); charge: Eq. 4's charge term or its log form. Throws unfold::Error for inverted/degenerate tets or vertices in no tet.
  /// virtual_edges (m x 2 vertex pairs, optional): topological noise as in the paper's Sec. 4.3,
  /// extra springs between vertices no tet joins, appended to edges() after the tet edges, rest
  /// length = their rest distance, weight = that of a mean tet edge (edge volume V / e) at that
  /// length. Pairs that are already tet edges, repeat, join a vertex to itself or join two vertices
  /// closer than 1e-6 mean tet edges at rest (no strain to keep; infinite weight) are skipped.
  UnfoldingProblem(const Eigen::MatrixXd& V_rest, const Eigen::MatrixXi& T, double alpha = kDefaultAlpha,
                   const Eigen::MatrixXi& virtual_edges = Eigen::MatrixXi(0, 2),
                   ChargeForm charge = ChargeForm::linear);

  /// Adds the region charge (region_charge.hpp) to Eq. 4; weight 0 removes it. Only the Newton
  /// solver takes it (its Hessian is dense low-rank). Throws unfold::Error for bad options.
  void set_region_charge(const RegionChargeOptions& options);
  const RegionCharge& region_charge() const { return region_; }  ///< inactive unless set
  /// Adds a pose guide (pose_guide.hpp) to the energy; a default PoseGuide removes it. Newton
  /// solver only.
  void set_pose_guide(PoseGuide guide) { guide_ = std::move(guide); }
  const PoseGuide& pose_guide() const { return guide_; }  ///< inactive unless set

  int num_vertices() const { return n_; }  ///< n
  int num_tets() const { return static_cast<int>(T_.rows()); }  ///< k
  /// Springs: the tet-mesh edges plus the virtual edges (num_virtual_edges() of them).
  int num_edges() const { return static_cast<int>(edges_.rows()); }
  int num_virtual_edges() const { return virtual_edges_; }  ///< virtual edges kept (after skipping)
  int num_dofs() const { return 3 * n_; }  ///< 3n
  double alpha() const { return alpha_; }  ///< the edge springs' weight, as given
  ChargeForm charge_form() const { return charge_; }  ///< the charge term, as given
  /// k x 4 tets, as given to the constructor.
  const Eigen::MatrixXi& tets() const { return T_; }
  /// e x 2 unique tet-mesh edges (i < j), then the virtual edges (num_virtual_edges() of them).
  const Eigen::MatrixXi& edges() const { return edges_; }
  /// k x 6 edge index of each tet's edges, in the order (01, 02, 03, 12, 13, 23).
  const Eigen::MatrixXi& tet_edges() const { return tet_edges_; }

  /// Normalized rest state x0 (3n, vertex-major: x[3i + c]).
  const Eigen::VectorXd& rest_dofs() const { return x_rest_; }
  /// File-unit positions (n x 3) of normalized dofs x (3n).
  Eigen::MatrixXd positions(const Eigen::VectorXd& x) const;
  /// L, the file-unit length of one normalized unit (L^3 = the total rest volume).
  double length_unit() const { return L_; }
  /// Normalized dofs (3n, x[3i + c]) of file-unit positions V (n x 3): positions() inverted.
  Eigen::VectorXd dofs(const Eigen::MatrixXd& V) const;

  /// Eq. 4 in normalized form (dimensionless) at dofs x (3n, vertex-major), plus the region charge
  /// and the pose guide when set. The charge term takes x as centered (I = |x|^2 / n).
  double energy(const Eigen::VectorXd& x) const;
  /// Adds the gradient of energy() (region charge and pose guide included) times `scale` into g
  /// (size 3n) at dofs x (3n), the charge's as that of phi(|x|^2 / n).
  void add_energy_gradient(const Eigen::VectorXd& x, double scale, Eigen::VectorXd& g) const;
  /// The charge term phi(|x|^2 / n) of Eq. 4 at dofs x (3n, centered), dimensionless.
  double charge_energy(const Eigen::VectorXd& x) const;
  /// Adds the gradient of spring_energy() times `scale` into g (size 3n).
  void add_spring_gradient(const Eigen::VectorXd& x, double scale, Eigen::VectorXd& g) const;
  /// Edge e's spring Hessian block d^2 / dx_i^2 of scale * 0.5 w_e (l_e - r_e)^2 at dofs x (3n), 3 x 3:
  /// scale w_e ((1 - r_e / l_e) I + (r_e / l_e) u u^T), u the unit edge vector; the blocks of the
  /// pair (i, j) are +K, +K and -K. With compression = false the transverse term of a compressed
  /// edge (l_e < r_e, the only negative curvature) is dropped. Zero for a zero-length edge.
  Eigen::Matrix3d spring_hessian_block(Eigen::Index e, const Eigen::Ref<const Eigen::VectorXd>& x, double scale,
                                       bool compression = true) const;
  /// phi and its derivatives at the moment I (> 0).
  ChargeDerivatives charge_derivatives(double I) const;
  /// The edge springs' sum 0.5 sum_e w_e (l_e - r_e)^2 at dofs x (3n), dimensionless.
  double spring_energy(const Eigen::VectorXd& x) const;

  /// Normalized rest volumes vol0_t (k), rest one-ring volumes l_i (n) and eps.
  const Eigen::VectorXd& rest_tet_volumes() const { return tet_rest_; }
  const Eigen::VectorXd& rest_one_ring_volumes() const { return ring_rest_; }
  double epsilon() const { return eps_; }
  /// Weight w_e of edge e's spring (0.5 w_e (l - r)^2) and rest length r_e (normalized).
  const Eigen::VectorXd& edge_weights() const { return edge_weight_; }
  const Eigen::VectorXd& edge_rest_lengths() const { return edge_rest_; }

  /// Tet volumes (k) and one-ring volumes (n) at dofs x (3n), in normalized units.
  Eigen::VectorXd tet_volumes_of(const Eigen::VectorXd& x) const;
  Eigen::VectorXd one_ring_volumes_of(const Eigen::VectorXd& x) const;

  /// Constraint diagnostics for a state x.
  struct ConstraintReport {
    double max_relative_volume_error = 0;  ///< max_i |ring_i / l_i - 1|
    double min_tet_volume_over_eps = 0;    ///< min_t vol_t / eps
    int inverted_tets = 0;                 ///< tets with vol_t <= 0
    double centroid_offset = 0;            ///< ||mean x_i|| (normalized units)
  };
  /// Eq. 5 and Eq. 6 at the dofs x (3n, normalized units, as rest_dofs()).
  ConstraintReport check_constraints(const Eigen::VectorXd& x) const;

 private:
  int n_ = 0;
  double alpha_ = 0, L_ = 1, eps_ = 0;
  ChargeForm charge_ = ChargeForm::linear;
  Eigen::RowVector3d c0_;
  Eigen::MatrixXi T_, edges_, tet_edges_;
  int virtual_edges_ = 0;
  Eigen::VectorXd x_rest_, tet_rest_, ring_rest_, edge_rest_, edge_weight_;
  RegionCharge region_;
  PoseGuide guide_;
};

}  // namespace unfold::energy

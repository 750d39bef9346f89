#include "unfold/solve/canonical_pose.hpp"

#include <fmt/format.h>

#include <chrono>

#include "unfold/common/error.hpp"
#include "unfold/energy/unfolding_problem.hpp"
#include "unfold/mds/mds_canonical_form.hpp"
#include "unfold/metrics/surface_measures.hpp"
#include "unfold/solve/ipopt_solver.hpp"
#include "unfold/solve/newton_solver.hpp"

namespace unfold::solve {
namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
// Landmarks of the guide's MDS form (`unfold pose --method lmds`'s default).
constexpr int kGuideLandmarks = 100;
constexpr int kGuideIterations = 40;  // of the guided stage

}  // namespace

CanonicalPoseResult canonical_pose(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                   const CanonicalPoseOptions& options) {
  if (options.solver != "ipopt" && options.solver != "newton")
    throw Error(fmt::format("unknown solver '{}' (expected newton or ipopt)", options.solver));
  // Ipopt is given the Hessian of Eq. 4 alone; the region charge's is dense low-rank.
  if (options.region.weight > 0 && options.solver != "newton") throw Error("the region charge needs --solver newton");
  if (options.guide > 0 && options.solver != "newton") throw Error("the pose guide needs --solver newton");
  if (options.guide_keep && !(options.guide > 0)) throw Error("--guide-keep needs --guide W with W > 0");
  CanonicalPoseResult out;
  auto t0 = std::chrono::steady_clock::now();
  tet::TetrahedralizeResult tets = tet::tetrahedralize(V, F, options.tet);
  out.seconds_tetrahedralize = seconds_since(t0);
  out.tet_path = tets.path;
  out.max_repair_displacement = tets.max_repair_displacement;
  out.repaired_vertices = tets.repaired_vertices;
  out.dropped_flat_tets = tets.dropped_flat_tets;
  out.T = tets.T;

  // Vertices of the tet mesh that no tet uses (unreferenced input vertices) are not part of the
  // elastic body: solve on the used ones and leave the others in place.
  const Eigen::Index n_all = tets.V.rows();
  std::vector<int> compact(n_all, -1);
  int used = 0;
  for (Eigen::Index t = 0; t < tets.T.rows(); ++t)
    for (int k = 0; k < 4; ++k) compact[tets.T(t, k)] = 0;
  std::vector<int> original;
  for (Eigen::Index i = 0; i < n_all; ++i)
    if (compact[i] == 0) {
      compact[i] = used++;
      original.push_back(static_cast<int>(i));
    }
  for (Eigen::Index i = 0; i < V.rows(); ++i) out.vertices_outside_tets += compact[i] < 0;
  Eigen::MatrixXd V_used(used, 3);
  for (int i = 0; i < used; ++i) V_used.row(i) = tets.V.row(original[i]);
  Eigen::MatrixXi T_used(tets.T.rows(), 4);
  for (Eigen::Index t = 0; t < tets.T.rows(); ++t)
    for (int k = 0; k < 4; ++k) T_used(t, k) = compact[tets.T(t, k)];

  Eigen::MatrixXi virtual_edges(0, 2);
  for (Eigen::Index e = 0; e < options.virtual_edges.rows(); ++e) {
    const int a = options.virtual_edges(e, 0), b = options.virtual_edges(e, 1);
    if (a < 0 || b < 0 || a >= V.rows() || b >= V.rows()) throw Error("virtual edge vertex out of range");
    if (compact[a] < 0 || compact[b] < 0) continue;  // a vertex in no tet: nothing to pull
    virtual_edges.conservativeResize(virtual_edges.rows() + 1, 2);
    virtual_edges.row(virtual_edges.rows() - 1) << compact[a], compact[b];
  }
  energy::UnfoldingProblem problem(V_used, T_used, options.alpha, virtual_edges, options.charge);
  if (options.region.weight > 0) problem.set_region_charge(options.region);
  t0 = std::chrono::steady_clock::now();
  SolveOptions solve_options = options.solve;
  if (options.guide > 0) {
    // Targets: the surface vertices' landmark MDS canonical form (100 landmarks, heat geodesics),
    // in the problem's units; interior vertices are not pulled.
    const auto t_mds = std::chrono::steady_clock::now();
    mds::MdsOptions mds_options;
    mds_options.samples = kGuideLandmarks;
    // Its handedness is the input's (mds_canonical_form's rule), as the guide aligns by proper motions.
    const Eigen::MatrixXd form = mds::mds_canonical_form(V, F, mds::MdsMethod::Landmark, mds_options);
    out.guide.seconds_mds = seconds_since(t_mds);
    std::vector<int> surface;
    Eigen::MatrixXd targets(V.rows(), 3);
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      if (compact[i] >= 0) {
        targets.row(static_cast<Eigen::Index>(surface.size())) = form.row(i);
        surface.push_back(compact[i]);
      }
    targets.conservativeResize(static_cast<Eigen::Index>(surface.size()), 3);
    // In the problem's normalized units (file units / L; the offset does not matter).
    problem.set_pose_guide(energy::PoseGuide(used, surface, targets / problem.length_unit(), options.guide));
    out.guide.used = true;
  }
  if (options.guide > 0 && !options.guide_keep) {
    // The guided stage only has to bring the limbs near the form, not to converge (run to the end
    // it took 369 iterations on SCAPE mesh000).
    SolveOptions guided_options = solve_options;
    guided_options.max_iterations = std::min(solve_options.max_iterations, kGuideIterations);
    const SolveResult guided = solve_with_newton(problem, guided_options);
    problem.set_pose_guide({});
    out.guide.iterations = guided.iterations;
    out.guide.factorizations = guided.factorizations;
    out.guide.converged = guided.converged;
    out.guide.seconds_solve = guided.seconds;
    solve_options.initial_dofs = guided.x;
  }
  if (options.solver == "newton") out.solve = solve_with_newton(problem, solve_options);
  else out.solve = solve_with_ipopt(problem, options.solve);
  out.seconds_solve = seconds_since(t0);
  if (out.guide.used) {
    out.solve.iterations += out.guide.iterations;
    out.solve.factorizations += out.guide.factorizations;
    out.solve.seconds += out.guide.seconds_solve;
  }
  const auto report = problem.check_constraints(out.solve.x);
  out.max_relative_volume_error = report.max_relative_volume_error;
  out.min_tet_volume_over_eps = report.min_tet_volume_over_eps;
  out.inverted_tets = report.inverted_tets;

  const Eigen::MatrixXd X = problem.positions(out.solve.x);
  out.V_tets = tets.V;
  for (int i = 0; i < used; ++i) out.V_tets.row(original[i]) = X.row(i);
  out.V = out.V_tets.topRows(V.rows());
  out.stretch_percent = metrics::stretch_percent(V, out.V, F);
  return out;
}

}  // namespace unfold::solve

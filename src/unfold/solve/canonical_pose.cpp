#include "unfold/solve/canonical_pose.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <chrono>

#include "unfold/common/error.hpp"
#include "unfold/common/timing.hpp"
#include "unfold/common/incidence.hpp"
#include "unfold/energy/unfolding_problem.hpp"
#include "unfold/mds/mds_canonical_form.hpp"
#include "unfold/mesh/simplify_surface.hpp"
#include "unfold/metrics/surface_measures.hpp"
#include "unfold/solve/ipopt_solver.hpp"
#include "unfold/solve/newton_solver.hpp"
#include "unfold/tet/tet_embedding.hpp"

namespace unfold::solve {
namespace {
// Landmarks of the guide's MDS form (`unfold pose --method lmds`'s default).
constexpr int kGuideLandmarks = 100;
constexpr int kGuideIterations = 40;  // of the guided stage

// Fine tets whose volume is at most eps (Eq. 6 violated or active) in state x.
int thin_tets(const energy::UnfoldingProblem& problem, const Eigen::VectorXd& x, std::vector<char>* touched = nullptr) {
  const Eigen::VectorXd vol = problem.tet_volumes_of(x);
  int thin = 0;
  for (Eigen::Index t = 0; t < vol.size(); ++t)
    if (vol[t] <= problem.epsilon()) {
      ++thin;
      if (touched)
        for (int k = 0; k < 4; ++k) (*touched)[problem.tets()(t, k)] = 1;
    }
  return thin;
}

// A fine tet that straddles coarse tets (or lies outside them) can come out thinner than eps where
// the piecewise-linear map kinks. Around such tets (a neighbourhood that grows by one ring per
// round) every vertex moves to where the affine map that best carries its neighbours' rest
// positions to their current ones takes it: a locally affine map keeps a tet's orientation, and
// unlike a uniform Laplacian it does not pull vertices off an affine map (which folded more tets
// on SCAPE mesh000). Returns the tets still thin at the end (0 = x is a feasible start).
int unfold_thin_tets(const energy::UnfoldingProblem& problem, const Eigen::VectorXd& x_rest, Eigen::VectorXd& x) {
  constexpr int kRounds = 8, kSweeps = 10;
  const int n = problem.num_vertices();
  const int tet_edges = problem.num_edges() - problem.num_virtual_edges();
  const Eigen::MatrixXi E = problem.edges().topRows(tet_edges);
  const Incidence edges_of = vertex_incidence(n, E);
  auto neighbour = [&](int i, int s) {
    const int e = edges_of.elements[s];
    return E(e, 0) == i ? E(e, 1) : E(e, 0);
  };
  std::vector<char> marked(n, 0);
  int thin = thin_tets(problem, x, &marked);
  for (int round = 0; round < kRounds && thin > 0; ++round) {
    std::vector<char> grown = marked;
    for (int e = 0; e < tet_edges; ++e)
      if (marked[E(e, 0)] || marked[E(e, 1)]) grown[E(e, 0)] = grown[E(e, 1)] = 1;
    marked = std::move(grown);
    for (int sweep = 0; sweep < kSweeps; ++sweep)
      for (int i = 0; i < n; ++i) {
        const int degree = edges_of.count(i);
        if (!marked[i] || degree < 4) continue;
        Eigen::Vector3d p_mean = Eigen::Vector3d::Zero(), x_mean = Eigen::Vector3d::Zero();
        for (int s = edges_of.begin(i); s < edges_of.end(i); ++s) {
          p_mean += x_rest.segment<3>(3 * neighbour(i, s));
          x_mean += x.segment<3>(3 * neighbour(i, s));
        }
        p_mean /= degree;
        x_mean /= degree;
        Eigen::Matrix3d PP = Eigen::Matrix3d::Zero(), XP = Eigen::Matrix3d::Zero();
        for (int s = edges_of.begin(i); s < edges_of.end(i); ++s) {
          const Eigen::Vector3d p = x_rest.segment<3>(3 * neighbour(i, s)) - p_mean;
          PP += p * p.transpose();
          XP += (x.segment<3>(3 * neighbour(i, s)) - x_mean) * p.transpose();
        }
        const Eigen::LDLT<Eigen::Matrix3d> ldlt(PP);
        if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-12 * PP.trace())) continue;
        const Eigen::Matrix3d A = ldlt.solve(XP.transpose()).transpose();  // A PP = XP
        x.segment<3>(3 * i) = x_mean + A * (x_rest.segment<3>(3 * i) - p_mean);
      }
    thin = thin_tets(problem, x, &marked);
  }
  return thin;
}

// Normalized start for `problem` (rest positions V_used) from the canonical pose of a
// simplification of the surface (CanonicalPoseOptions::coarse_start); empty when the coarse level
// gives none (it did not converge, or tets stay thin). Fills `stage`.
Eigen::VectorXd coarse_start_dofs(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& V_used,
                                  const energy::UnfoldingProblem& problem, const CanonicalPoseOptions& options,
                                  CoarseStage& stage) {
  const auto t0 = std::chrono::steady_clock::now();
  Eigen::MatrixXd Vc;
  Eigen::MatrixXi Fc;
  mesh::simplify_surface(V, F, options.coarse_start, Vc, Fc);
  CanonicalPoseOptions coarse_options = options;
  coarse_options.coarse_start = 0;
  coarse_options.solve.on_iteration = nullptr;
  coarse_options.solve.verbosity = 0;
  coarse_options.virtual_edges.resize(0, 2);  // they name vertices of the fine surface
  coarse_options.solve.convex_first_stage = true;  // only a start: the cheapest path will do
  const CanonicalPoseResult coarse = canonical_pose(Vc, Fc, coarse_options);
  stage.used = true;
  stage.vertices = static_cast<int>(coarse.V_tets.rows());
  stage.tets = static_cast<int>(coarse.T.rows());
  stage.iterations = coarse.solve.iterations;
  stage.factorizations = coarse.solve.factorizations;
  stage.converged = coarse.solve.converged;
  Eigen::VectorXd x;
  if (coarse.solve.converged) {
    const tet::TetEmbedding embedding = tet::embed_in_tets(coarse.V_tets_rest, coarse.T, V_used);
    stage.outside = embedding.outside;
    x = problem.dofs(tet::map_embedded_points(embedding, coarse.T, coarse.V_tets));
    stage.thin_tets = thin_tets(problem, x);
    stage.thin_tets_left = unfold_thin_tets(problem, problem.rest_dofs(), x);
    if (stage.thin_tets_left > 0) x.resize(0);
  }
  stage.started_there = x.size() > 0;
  stage.seconds = seconds_since(t0);
  return x;
}

}  // namespace

CanonicalPoseResult canonical_pose(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                   const CanonicalPoseOptions& options) {
  if (options.solver != "ipopt" && options.solver != "newton")
    throw Error(fmt::format("unknown solver '{}' (expected newton or ipopt)", options.solver));
  // Ipopt is given the Hessian of Eq. 4 alone; the region charge's is dense low-rank.
  if (options.region.weight > 0 && options.solver != "newton") throw Error("the region charge needs --solver newton");
  if (options.guide > 0 && options.solver != "newton") throw Error("the pose guide needs --solver newton");
  if (options.guide_keep && !(options.guide > 0)) throw Error("--guide-keep needs --guide W with W > 0");
  if (options.coarse_start > 0 && options.solver != "newton") throw Error("the coarse start needs --solver newton");
  if (options.solve.convex_first_stage && options.solver != "newton")
    throw Error("the convexified first stage needs --solver newton");
  if (!options.solve.projected_fallback && options.solver != "newton")
    throw Error("--no-projected-fallback needs --solver newton");
  if (options.coarse_start > 0 && options.guide > 0) throw Error("--coarse-start and --guide are two different starts: pick one");
  CanonicalPoseResult out;
  auto t0 = std::chrono::steady_clock::now();
  tet::TetrahedralizeResult tets = tet::tetrahedralize(V, F, options.tet);
  out.seconds_tetrahedralize = seconds_since(t0);
  out.tet_path = tets.path;
  out.max_repair_displacement = tets.max_repair_displacement;
  out.bbox_diagonal = tets.bbox_diagonal;
  out.repaired_vertices = tets.repaired_vertices;
  out.dropped_flat_tets = tets.dropped_flat_tets;
  out.T = tets.T;
  out.V_tets_rest = tets.V;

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
  for (const int stand_in : tets.isolated_stand_ins)  // one per isolated vertex (< n)
    if (stand_in >= 0) {
      --out.vertices_outside_tets;
      ++out.vertices_moved_with_a_duplicate;
    }
  Eigen::MatrixXd V_used(used, 3);
  for (int i = 0; i < used; ++i) V_used.row(i) = tets.V.row(original[i]);
  Eigen::MatrixXi T_used(tets.T.rows(), 4);
  for (Eigen::Index t = 0; t < tets.T.rows(); ++t)
    for (int k = 0; k < 4; ++k) T_used(t, k) = compact[tets.T(t, k)];

  Eigen::MatrixXi virtual_edges(options.virtual_edges.rows(), 2);
  Eigen::Index kept_edges = 0;
  for (Eigen::Index e = 0; e < options.virtual_edges.rows(); ++e) {
    const int a = options.virtual_edges(e, 0), b = options.virtual_edges(e, 1);
    if (a < 0 || b < 0 || a >= V.rows() || b >= V.rows()) throw Error("virtual edge vertex out of range");
    if (compact[a] < 0 || compact[b] < 0) continue;  // a vertex in no tet: nothing to pull
    virtual_edges.row(kept_edges++) << compact[a], compact[b];
  }
  virtual_edges.conservativeResize(kept_edges, 2);  // once: growing it per edge copied it each time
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
  if (options.coarse_start > 0 && V.rows() > 2 * options.coarse_start) {
    const Eigen::VectorXd x0 = coarse_start_dofs(V, F, V_used, problem, options, out.coarse);
    if (x0.size() > 0) {
      solve_options.initial_dofs = x0;
      solve_options.initial_barrier = options.coarse_start_barrier;
    }
    // From the carried pose the exact matrix needed shifts of 1e16 and the solve stalled (SCAPE
    // mesh000); the convexified fallback made it converge. From the input pose it is the faster
    // path too (README, "Coarse-to-fine start").
    solve_options.convex_first_stage = true;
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
  if (out.coarse.used) {
    out.solve.iterations += out.coarse.iterations;
    out.solve.factorizations += out.coarse.factorizations;
    out.solve.seconds += out.coarse.seconds;
  }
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
  // A welded or merged duplicate follows its stand-in: the input's faces may still use it.
  for (size_t k = 0; k < std::min(tets.isolated_vertices.size(), tets.isolated_stand_ins.size()); ++k)
    if (tets.isolated_stand_ins[k] >= 0) out.V_tets.row(tets.isolated_vertices[k]) = out.V_tets.row(tets.isolated_stand_ins[k]);
  out.V = out.V_tets.topRows(V.rows());
  out.stretch_percent = metrics::stretch_percent(V, out.V, F);
  return out;
}

}  // namespace unfold::solve

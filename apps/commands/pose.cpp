// unfold pose IN -o OUT: the detail-preserving canonical pose of a surface mesh.
#include <fmt/format.h>

#include <chrono>
#include <optional>
#include <utility>

#include "cli_common.hpp"
#include "pose_settings.hpp"
#include "unfold/common/error.hpp"
#include "unfold/energy/unfolding_problem.hpp"
#include "unfold/geodesic/virtual_edges.hpp"
#include "unfold/mesh/simplify_surface.hpp"
#include "unfold/tet/boundary_faces.hpp"
#include "unfold/common/json_text.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/mds/mds_canonical_form.hpp"
#include "unfold/metrics/surface_measures.hpp"

namespace unfold::cli {

namespace {

// The MDS baseline a --method names, or nullopt for the others (unfold, input).
std::optional<mds::MdsMethod> mds_method_of(const std::string& method) {
  if (method == "cmds") return mds::MdsMethod::Classical;
  if (method == "lsmds") return mds::MdsMethod::LeastSquares;
  if (method == "lmds") return mds::MdsMethod::Landmark;
  return std::nullopt;
}

}  // namespace

void check_pose_settings(const CLI::App& cmd, const PoseSettings& s) {
  auto given = [&cmd](const char* name) { return cmd.count(name) > 0; };
  if (s.mds_samples > 0 && !mds_method_of(s.method))
    throw CLI::ValidationError("--samples", "applies to the MDS methods only (--method cmds, lsmds or lmds), not to --method " + s.method);
  // Options of the unfolding alone: an MDS form or the input pose would silently ignore them.
  if (s.method != "unfold") {
    for (const char* name : {"--alpha", "--charge", "--region-charge", "--regions", "--region-width", "--solver",
                             "--guide", "--guide-keep", "--coarse-start", "--coarse-barrier", "--convex-first-stage",
                             "--no-projected-fallback", "--max-iterations", "--tolerance", "--quality",
                             "--max-tet-volume", "--repair", "--no-repair"})
      if (given(name)) throw CLI::ValidationError(name, "applies to --method unfold only, not to --method " + s.method);
    if (s.method == "input" && (given("--virtual-edges") || given("--noise-seed")))
      throw CLI::ValidationError(given("--virtual-edges") ? "--virtual-edges" : "--noise-seed",
                                 "--method input computes no canonical form, so there is no topological noise to add");
  }
  const solve::CanonicalPoseOptions& o = s.options;
  // The newton solver's own options (canonical_pose checks the same for library callers; here they
  // are usage errors, reported before any output is touched).
  if (o.solver != "newton") {
    const std::pair<bool, const char*> newton_only[] = {{o.region.weight > 0, "--region-charge"},
                                                        {o.guide > 0, "--guide"},
                                                        {o.coarse_start > 0, "--coarse-start"},
                                                        {o.solve.convex_first_stage, "--convex-first-stage"},
                                                        {!o.solve.projected_fallback, "--no-projected-fallback"}};
    for (const auto& [used, name] : newton_only)
      if (used) throw CLI::ValidationError(name, "needs --solver newton, not --solver " + o.solver);
  }
  if (o.guide_keep && !(o.guide > 0)) throw CLI::ValidationError("--guide-keep", "needs --guide W with W > 0");
  if (o.coarse_start > 0 && o.guide > 0)
    throw CLI::ValidationError("--coarse-start", "and --guide are two different starts: pick one");
  // Options that only refine another one.
  if (given("--coarse-barrier") && !(o.coarse_start > 0))
    throw CLI::ValidationError("--coarse-barrier", "applies only with --coarse-start N (N > 0)");
  if (given("--noise-seed") && s.virtual_edges == 0)
    throw CLI::ValidationError("--noise-seed", "applies only with --virtual-edges K (K > 0)");
  for (const char* name : {"--regions", "--region-width"})
    if (given(name) && !(o.region.weight > 0))
      throw CLI::ValidationError(name, "applies only with --region-charge W (W > 0)");
}

void add_pose_options(CLI::App& cmd, PoseSettings& s) {
  auto& o = s.options;
  cmd.add_option("--alpha", o.alpha, "edge-spring weight of Eq. 4 (larger keeps details stiffer, stretches less)")
      ->capture_default_str()
      ->check(positive());
  cmd.add_option_function<std::string>(
         "--charge", [&o](const std::string& name) { o.charge = *energy::charge_form_from_name(name); },
         "charge term of Eq. 4: log (normalized by the pose's own size, so how much a shape stretches depends "
         "far less on how thin it is) or linear (the paper's springs, normalized by the rest volume)")
      ->check(CLI::IsMember({"linear", "log"}))  // checked before the function runs
      ->default_str(energy::charge_form_name(solve::CanonicalPoseOptions{}.charge));
  cmd.add_option("--region-charge", o.region.weight,
                 "weight of the region charge added to Eq. 4: the log charge repeated inside soft regions of the "
                 "shape, so small parts (fingers, arms) unfold instead of the whole shape stretching (0 = off, "
                 "the paper's energy; newton solver only)")
      ->capture_default_str()
      ->check(non_negative());
  // At most 1000: each region is a dense row over the vertices and 4 Woodbury columns per step.
  cmd.add_option("--regions", o.region.regions, "number of soft regions of --region-charge (at most 1000)")
      ->capture_default_str()
      ->check(count_within(1, 1000));
  cmd.add_option("--region-width", o.region.width,
                 "width of each soft region, as a fraction of the largest distance along tet edges")
      ->capture_default_str()
      ->check(positive());
  cmd.add_option("--solver", o.solver,
                 "solver: newton (primal-dual interior-point Newton written for this problem) or ipopt (general-purpose interior "
                 "point, the reference; slower, and on some inputs it does not finish)")
      ->capture_default_str()
      ->check(CLI::IsMember({"newton", "ipopt"}));
  cmd.add_option("--guide", o.guide,
                 "newton solver: first unfold with the surface pulled toward its landmark MDS canonical form (which "
                 "does not depend on the pose) with this strength, then solve the paper's problem from there "
                 "(0 = start from the input pose)")
      ->capture_default_str()
      ->check(non_negative());
  cmd.add_flag("--guide-keep", o.guide_keep,
               "keep the --guide pull in the final solve (the pose then minimizes Eq. 4 plus the guide, not the paper's "
               "energy alone)");
  cmd.add_option("--coarse-start", o.coarse_start,
                 "newton solver: first unfold a simplification of the surface to about this many vertices, then "
                 "start the solve from that pose carried through the coarse tets (0 = start from the input pose)")
      ->capture_default_str()
      ->check(zero_or_at_least(mesh::kMinSimplifiedVertices));
  cmd.add_option("--coarse-barrier", o.coarse_start_barrier,
                 "barrier parameter the solve starts with after --coarse-start")
      ->capture_default_str()
      ->check(positive());
  cmd.add_flag("--convex-first-stage", o.solve.convex_first_stage,
               "newton solver: in the first barrier stage, factorize a convexified Newton matrix (compressive "
               "spring curvature and tet-volume Hessians dropped) instead of shifting the exact one far "
               "(--coarse-start turns it on for the solve it starts)");
  // A callback flag: CLI11's "!--flag" form prints "--no-projected-fallback{false}" in --help.
  cmd.add_flag_callback("--no-projected-fallback", [&o] { o.solve.projected_fallback = false; },
               "newton solver: when the exact Newton matrix needs a shift, raise the shift instead of first "
               "trying the matrix with each near-bound tet's barrier block projected to positive semidefinite "
               "(the solver before session 19)");
  cmd.add_option("--max-iterations", o.solve.max_iterations, "solver iteration limit")
      ->capture_default_str()
      ->check(positive());
  cmd.add_option("--tolerance", o.solve.optimality_tolerance, "first-order optimality tolerance")
      ->capture_default_str()
      ->check(positive());
  cmd.add_option("--quality", o.tet.quality, "TetGen radius-edge bound for the tet mesh (0 = none, the paper's tet counts; alpha stretches alike at any resolution only with a bound; at least 1: below that TetGen never finishes)")
      ->capture_default_str()
      ->check(zero_or_at_least(1.0));
  add_max_tet_volume_option(cmd, o.tet.max_volume_fraction);
  add_repair_flags(cmd, s.repair_topology, o.tet);
  cmd.add_option("--virtual-edges", s.virtual_edges,
                 "topological noise: join this many random vertex pairs by virtual edges (springs for unfold, "
                 "geodesic shortcuts for MDS), as in the paper's robustness experiment (at most 100000)")
      ->capture_default_str()
      ->check(count_within(0, 100000));
  cmd.add_option("--noise-seed", s.noise_seed, "seed of the virtual edges' vertex pairs")
      ->capture_default_str()
      ->check(non_negative());  // CLI11 reads -1 into the unsigned seed as 2^64 - 1
}

solve::CanonicalPoseResult run_canonical_pose(const std::string& input, const Eigen::MatrixXd& V,
                                              const Eigen::MatrixXi& F, PoseSettings& s) {
  s.options.solve.verbosity = global_options().verbose;
  // The Newton solver prints a line per iteration at -v itself (Ipopt only at -v -v).
  if (s.solver_progress)
    s.options.solve.on_iteration = solver_progress(s.options.solve.max_iterations, s.options.solver == "newton");
  s.options.tet.verbose = global_options().verbose > 1;
  solve::CanonicalPoseResult r = solve::canonical_pose(V, F, s.options);
  end_progress();
  info(fmt::format("tetrahedralized ({}): {} vertices, {} tets in {:.2f} s", r.tet_path, r.V_tets.rows(), r.T.rows(),
                   r.seconds_tetrahedralize));
  if (r.guide.used && s.options.guide_keep)
    info(fmt::format("guide kept in the final solve (MDS {:.2f} s)", r.guide.seconds_mds));
  else if (r.guide.used)
    info(fmt::format("guided stage: {} after {} iterations, {:.2f} s (MDS {:.2f} s)",
                     r.guide.converged ? "converged" : "not converged", r.guide.iterations, r.guide.seconds_solve,
                     r.guide.seconds_mds));
  if (s.options.coarse_start > 0 && !r.coarse.used)
    warn(fmt::format("{}: --coarse-start {} not used: the surface has {} vertices, at most twice as many, so it was "
                     "solved directly",
                     input, s.options.coarse_start, V.rows()));
  if (r.coarse.used)
    info(fmt::format("coarse start: {} vertices, {} tets, {} after {} iterations, {:.2f} s; {} tets thin when "
                     "carried over, {} after smoothing: {}",
                     r.coarse.vertices, r.coarse.tets, r.coarse.converged ? "converged" : "not converged",
                     r.coarse.iterations, r.coarse.seconds, r.coarse.thin_tets, r.coarse.thin_tets_left,
                     r.coarse.started_there ? "started there" : "started from the input pose"));
  info(fmt::format("solved: {} after {} iterations in {:.2f} s", r.solve.status, r.solve.iterations, r.seconds_solve));
  if (!r.solve.converged)
    warn(fmt::format("{}: the solver did not converge ({}) after {} iterations; the result is its last iterate",
                     input, r.solve.status, r.solve.iterations));
  if (r.inverted_tets > 0) warn(fmt::format("{} tets are inverted in the result", r.inverted_tets));
  if (s.options.tet.max_volume_fraction > 0)
    warn_if_tet_volume_bound_unmet(input, s.options.tet.max_volume_fraction,
                                   largest_tet_volume_fraction(r.V_tets_rest, r.T));
  if (r.vertices_outside_tets > 0)
    warn(fmt::format("{} surface vertices belong to no tet and were left in place", r.vertices_outside_tets));
  warn_if_repair_moved_vertices(input, r.repaired_vertices, r.max_repair_displacement, r.bbox_diagonal);
  return r;
}

nlohmann::json pose_report(const std::string& input, const PoseSettings& s, const Eigen::MatrixXi& F,
                           const solve::CanonicalPoseResult& r, double seconds_total) {
  nlohmann::json j;
  j["input"] = input;
  j["method"] = s.method;
  j["solver"] = s.options.solver;
  j["alpha"] = s.options.alpha;
  j["charge"] = energy::charge_form_name(s.options.charge);
  j["alpha_calibration"] = energy::alpha_calibration(s.options.charge);
  if (s.options.region.weight > 0)
    j["region_charge"] = {{"weight", s.options.region.weight},
                          {"regions", s.options.region.regions},
                          {"width", s.options.region.width}};
  j["surface"] = {{"vertices", r.V.rows()}, {"faces", F.rows()}};
  if (r.guide.used && s.options.guide_keep)  // no guided stage: the final solve is guided
    j["guide"] = {{"strength", s.options.guide}, {"keep", true}, {"seconds", {{"mds", r.guide.seconds_mds}}}};
  else if (r.guide.used)
    j["guide"] = {{"strength", s.options.guide},
                  {"keep", false},
                  {"iterations", r.guide.iterations},
                  {"converged", r.guide.converged},
                  {"seconds", {{"mds", r.guide.seconds_mds}, {"solve", r.guide.seconds_solve}}}};
  if (r.coarse.used)
    j["coarse_start"] = {{"target_vertices", s.options.coarse_start},
                         {"vertices", r.coarse.vertices},
                         {"tets", r.coarse.tets},
                         {"iterations", r.coarse.iterations},
                         {"factorizations", r.coarse.factorizations},
                         {"converged", r.coarse.converged},
                         {"vertices_outside_coarse_tets", r.coarse.outside},
                         {"thin_tets", r.coarse.thin_tets},
                         {"thin_tets_after_smoothing", r.coarse.thin_tets_left},
                         {"started_there", r.coarse.started_there},
                         {"barrier", s.options.coarse_start_barrier},
                         {"seconds", r.coarse.seconds}};
  if (s.options.solve.convex_first_stage) j["convex_first_stage"] = true;
  if (s.options.solver == "newton") j["projected_fallback"] = s.options.solve.projected_fallback;
  j["volume"] = {{"vertices", r.V_tets.rows()},
                 {"tets", r.T.rows()},
                 {"path", r.tet_path},
                 {"quality", s.options.tet.quality},
                 {"repaired_vertices", r.repaired_vertices},
                 {"dropped_flat_tets", r.dropped_flat_tets},
                 {"max_repair_displacement", r.max_repair_displacement},
                 {"surface_vertices_outside_tets", r.vertices_outside_tets},
                 {"surface_vertices_moved_with_a_duplicate", r.vertices_moved_with_a_duplicate}};
  j["energy"] = {{"initial", r.solve.energy_initial}, {"final", r.solve.energy_final}};
  j["iterations"] = r.solve.iterations;
  if (r.solve.factorizations > 0) j["factorizations"] = r.solve.factorizations;
  j["converged"] = r.solve.converged;
  j["status"] = r.solve.status;
  j["tolerances"] = {{"optimality", s.options.solve.optimality_tolerance},
                     {"constraint", s.options.solve.constraint_tolerance}};
  j["constraints"] = {{"max_relative_volume_error", r.max_relative_volume_error},
                      {"min_tet_volume_over_eps", r.min_tet_volume_over_eps},
                      {"inverted_tets", r.inverted_tets}};
  j["stretch_percent"] = r.stretch_percent;
  j["seconds"] = {{"tetrahedralize", r.seconds_tetrahedralize}, {"solve", r.seconds_solve}, {"total", seconds_total}};
  j["peak_rss_mb"] = peak_rss_mb();
  return j;
}

PoseOutput compute_pose(const std::string& input, const io::SurfaceMesh& mesh, PoseSettings& s) {
  const auto start = std::chrono::steady_clock::now();
  PoseOutput out;
  if (s.method == "input") {  // no canonical form: the input pose itself (a retrieval baseline)
    out.V = mesh.V;
    out.report = {{"input", input},
                  {"method", s.method},
                  {"surface", {{"vertices", mesh.V.rows()}, {"faces", mesh.F.rows()}}},
                  {"stretch_percent", 0.0},
                  {"seconds", {{"total", seconds_since(start)}}}};
    return out;
  }
  const Eigen::MatrixXi virtual_edges =
      s.virtual_edges > 0
          ? with_file_context(input, [&] { return geodesic::random_vertex_pairs(static_cast<int>(mesh.V.rows()), s.virtual_edges, s.noise_seed); })
          : Eigen::MatrixXi(0, 2);
  if (s.method == "unfold") {
    s.options.virtual_edges = virtual_edges;
    check_input_surface(input, mesh.V, mesh.F, s.repair_topology);
    solve::CanonicalPoseResult r = with_file_context(input, [&] { return run_canonical_pose(input, mesh.V, mesh.F, s); });
    out.report = pose_report(input, s, mesh.F, r, seconds_since(start));
    if (s.virtual_edges > 0) out.report["virtual_edges"] = {{"count", s.virtual_edges}, {"seed", s.noise_seed}};
    out.converged = r.solve.converged;
    out.stretch_percent = r.stretch_percent;
    out.V = std::move(r.V);
    out.V_tets = std::move(r.V_tets);
    out.T = std::move(r.T);
    return out;
  }
  // The baselines of Sec. 4: MDS canonical forms of the heat-method geodesics, with a report of
  // the same shape as unfold's where the numbers exist. No surface check: MDS needs no tet mesh,
  // and mds_canonical_form handles open surfaces, several components (they ride along rigidly)
  // and degenerate faces itself.
  // The extent is still checked: geodesics on a 1e-100 or 1e200 surface failed, and the form came
  // out as the input pose, rigidly moved, without a word.
  check_surface_extent(input, mesh.V, mesh.F);
  mds::MdsOptions options;
  const mds::MdsMethod method = mds_method_of(s.method).value_or(mds::MdsMethod::Landmark);
  options.samples = s.mds_samples > 0 ? s.mds_samples : (method == mds::MdsMethod::Landmark ? 100 : 1000);
  options.virtual_edges = virtual_edges;
  mds::MdsFormStats stats;
  out.V = with_file_context(input, [&] { return mds::mds_canonical_form(mesh.V, mesh.F, method, options, &stats); });
  out.stretch_percent = metrics::stretch_percent(mesh.V, out.V, mesh.F);
  nlohmann::json& j = out.report;
  j["input"] = input;
  j["method"] = s.method;
  // The points MDS embedded (fewer than asked on a small surface) and what was asked.
  j["mds"] = {{"algorithm", mds::to_string(method)},
              {"samples", stats.points},
              {"samples_requested", options.samples},
              {"main_component_vertices", stats.main_component_vertices},
              {"geodesics", "heat"}};
  if (s.virtual_edges > 0) j["virtual_edges"] = {{"count", s.virtual_edges}, {"seed", s.noise_seed}};
  j["surface"] = {{"vertices", mesh.V.rows()}, {"faces", mesh.F.rows()}};
  j["stretch_percent"] = out.stretch_percent;
  j["seconds"] = {{"total", seconds_since(start)}};
  j["peak_rss_mb"] = peak_rss_mb();
  info(fmt::format("{} MDS with {} points: stretch {:.1f} %, total {:.1f} s", mds::to_string(method), stats.points,
                   out.stretch_percent, seconds_since(start)));
  return out;
}

void add_pose_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("pose", "compute the detail-preserving canonical pose of a surface mesh");
  struct Args {
    std::string input, output, report, tets_out;
    PoseSettings settings;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("input", args->input, "surface mesh (.off .obj .ply .stl, optionally .gz/.xz)")->required();
  cmd->add_option("-o,--output", args->output, "canonical pose, same vertices in the same order")->required();
  cmd->add_option("--report", args->report, "write a JSON report");
  cmd->add_option("--tets-out", args->tets_out, "write the unfolded tet mesh (.mesh or .node)");
  cmd->add_option("--method", args->settings.method,
                  "canonical form: unfold (this paper), or the baselines on heat-method geodesics: cmds (classical "
                  "MDS), lsmds (least-squares MDS, SMACOF), lmds (landmark MDS)")
      ->capture_default_str()
      ->check(CLI::IsMember({"unfold", "cmds", "lsmds", "lmds"}));
  cmd->add_option("--samples", args->settings.mds_samples,
                  "MDS methods: farthest-point samples embedded by MDS, the other vertices interpolated "
                  "(default 1000; lmds: 100 landmarks; at most 10000: MDS keeps k x n distances, 4 GB at 10000 on "
                  "50,000 vertices)")
      ->check(count_within(4, 10000));
  add_pose_options(*cmd, args->settings);
  cmd->callback([cmd, args] {
    check_pose_settings(*cmd, args->settings);
    const auto start = std::chrono::steady_clock::now();
    const auto limit = apply_thread_limit();
    // The command line first (exit 2), then a bad output name before minutes of solving, then
    // the input; warnings only once all of that holds.
    if (!args->tets_out.empty() && args->settings.method != "unfold")
      throw CLI::ValidationError("--tets-out", "needs --method unfold (MDS uses no tets)");
    check_surface_output(args->output);
    if (!args->tets_out.empty()) check_volume_output(args->tets_out);
    check_output(args->report);
    check_distinct_outputs({args->output, args->tets_out, args->report}, {args->input});
    const io::SurfaceMesh mesh = io::read_surface(args->input);
    warn_if_vertex_order_is_lost(args->output);
    PoseOutput pose = compute_pose(args->input, mesh, args->settings);
    // All outputs in one step: a report that cannot be written leaves no new pose beside an old
    // report, and the other way round.
    auto files = io::surface_files(args->output, pose.V, mesh.F);
    // With its boundary triangles, as `unfold tetrahedralize` writes them (the input's faces when
    // they are the boundary, so a viewer shows the surface as given).
    if (!args->tets_out.empty()) {
      const Eigen::MatrixXi boundary = tet::boundary_faces(pose.T);
      for (auto& file : io::tet_mesh_files(
               args->tets_out, {pose.V_tets, pose.T, tet::same_oriented_triangles(boundary, mesh.F) ? mesh.F : boundary}))
        files.push_back(std::move(file));
    }
    pose.report["seconds"]["total"] = seconds_since(start);
    if (!args->report.empty()) files.emplace_back(args->report, json_text(pose.report, 2) + "\n");
    io::write_files_atomic(files);
    if (args->settings.method == "unfold")
      info(fmt::format("stretch {:.1f} %, max relative volume error {:.2e}, total {:.1f} s", pose.stretch_percent,
                       pose.report["constraints"]["max_relative_volume_error"].get<double>(), seconds_since(start)));
    // A pose the solver did not converge to is not passed off as a result (run_canonical_pose warned).
    if (args->settings.method == "unfold" && !pose.converged) throw CLI::RuntimeError(kExitNotConverged);
  });
}

}  // namespace unfold::cli

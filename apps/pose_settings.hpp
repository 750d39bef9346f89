#pragma once
// Settings of the canonical-pose pipeline as the CLI exposes them, and its JSON report.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <cstdint>
#include <string>

#include "unfold/io/mesh_io.hpp"
#include "unfold/solve/canonical_pose.hpp"

namespace unfold::cli {

struct PoseSettings {
  solve::CanonicalPoseOptions options;
  std::string method = "unfold";
  /// MDS methods only: MDS points (0 = the method's default: 1000, landmark MDS 100).
  int mds_samples = 0;
  /// --repair: accept open, non-manifold, multi-component or degenerate input and repair it.
  bool repair_topology = false;
  /// Topological noise (Sec. 4.3): this many virtual edges between random vertex pairs drawn
  /// with noise_seed (0 = none).
  int virtual_edges = 0;
  std::uint64_t noise_seed = 1;
  /// Draw the solver's progress line on a terminal (off when several shapes are solved at once).
  bool solver_progress = true;
};

/// --alpha, --charge, --solver, --max-iterations, --tolerance, --quality, --max-tet-volume, --repair, --no-repair,
/// --virtual-edges, --noise-seed.
void add_pose_options(CLI::App& cmd, PoseSettings& settings);

/// Usage errors, checked before any output is touched: an option the chosen method or solver
/// would ignore (--samples outside the MDS methods, an unfolding option with --method cmds, a
/// newton-only option with --solver ipopt), an option given without the one it refines
/// (--coarse-barrier without --coarse-start, --noise-seed without --virtual-edges), and options
/// that exclude each other. `cmd` is the command the options were added to (what was given is
/// what it counts). Throws CLI::ValidationError naming the option (exit code 2).
void check_pose_settings(const CLI::App& cmd, const PoseSettings& settings);

/// Runs the pipeline with progress display; warns, naming `input` (the surface's file), when the
/// solver did not converge. The one such warning per shape: callers do not add their own.
solve::CanonicalPoseResult run_canonical_pose(const std::string& input, const Eigen::MatrixXd& V,
                                              const Eigen::MatrixXi& F, PoseSettings& settings);

/// The report of `unfold pose --report`.
nlohmann::json pose_report(const std::string& input, const PoseSettings& settings, const Eigen::MatrixXi& F,
                           const solve::CanonicalPoseResult& result, double seconds_total);

/// A canonical pose with its report.
struct PoseOutput {
  Eigen::MatrixXd V;        ///< n x 3, the input's vertices in order
  Eigen::MatrixXd V_tets;   ///< unfold only: the whole unfolded tet mesh
  Eigen::MatrixXi T;        ///< unfold only: its tets
  nlohmann::json report;    ///< what `unfold pose --report` writes
  bool converged = true;    ///< false when the solver stopped short (MDS: always true)
  double stretch_percent = 0;
};

/// The canonical pose of `mesh` (read from `input`, named in errors) by settings.method: the
/// unfolding of Sec. 3 (after check_input_surface), an MDS baseline, or "input" (no canonical
/// form: the input pose itself, the retrieval baseline). Throws unfold::Error.
PoseOutput compute_pose(const std::string& input, const io::SurfaceMesh& mesh, PoseSettings& settings);

}  // namespace unfold::cli

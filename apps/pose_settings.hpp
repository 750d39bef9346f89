#pragma once
// Settings of the canonical-pose pipeline as the CLI exposes them, and its JSON report.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>

#include "unfold/solve/canonical_pose.hpp"

namespace unfold::cli {

struct PoseSettings {
  solve::CanonicalPoseOptions options;
  std::string method = "unfold";
  /// MDS methods only: MDS points (0 = the method's default: 1000, landmark MDS 100).
  int mds_samples = 0;
  /// --repair: accept open, non-manifold, multi-component or degenerate input and repair it.
  bool repair_topology = false;
};

/// --alpha, --solver, --max-iterations, --tolerance, --quality, --max-tet-volume, --repair, --no-repair.
void add_pose_options(CLI::App& cmd, PoseSettings& settings);

/// Runs the pipeline with progress display; warns when the solver did not converge.
solve::CanonicalPoseResult run_canonical_pose(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                              PoseSettings& settings);

/// The report of `unfold pose --report`.
nlohmann::json pose_report(const std::string& input, const PoseSettings& settings, const Eigen::MatrixXi& F,
                           const solve::CanonicalPoseResult& result, double seconds_total);

}  // namespace unfold::cli

#pragma once
// Internal to the tetrahedralization stage: one TetGen run, isolated in a child process.
#include <Eigen/Core>
#include <string>

namespace unfold::tet::detail {

struct TetgenMesh {
  Eigen::MatrixXd V;  // TetGen's points: the input points first, in order (with -J), then Steiner
  Eigen::MatrixXi T;  // k x 4, 0-based, TetGen's orientation
};

/// Runs TetGen with `switches` on points P (n x 3) and, when F is given, the triangle facets F
/// (PLC mode, needs "p" in the switches); without F a Delaunay tetrahedralization of P. TetGen
/// runs in a forked child; a crash, an error code or a run longer than timeout_seconds (the
/// child is then killed) is a failure. Returns "" on success (out filled), else why it failed.
std::string run_tetgen(const Eigen::MatrixXd& P, const Eigen::MatrixXi* F, const std::string& switches,
                       bool verbose, TetgenMesh& out, int timeout_seconds = 1800);

}  // namespace unfold::tet::detail

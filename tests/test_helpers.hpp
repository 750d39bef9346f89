#pragma once
// Small meshes built in code for unit tests.
#include <Eigen/Core>
#include <filesystem>
#include <string>

namespace unfold::testing {

/// A unit-ish cube split into tets on a (k x k x k) grid of cells (6 tets per cell), all
/// positively oriented; vertices jittered by `jitter` (fraction of a cell) with a fixed seed.
void cube_tet_mesh(int k, double jitter, Eigen::MatrixXd& V, Eigen::MatrixXi& T);

/// Path of the shared benchmark data (../shared/data next to the repo), empty if absent.
std::string shared_data_dir();

}  // namespace unfold::testing

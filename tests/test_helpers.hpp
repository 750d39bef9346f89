#pragma once
// Helpers shared by the unit tests: small meshes built in code, shell commands, error messages.
#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>

namespace unfold::testing {

/// A unit-ish cube split into tets on a (k x k x k) grid of cells (6 tets per cell), all
/// positively oriented; vertices jittered by `jitter` (fraction of a cell) with a fixed seed.
void cube_tet_mesh(int k, double jitter, Eigen::MatrixXd& V, Eigen::MatrixXi& T);

/// A flat triangulated unit square: (k+1)^2 vertices, vertex y*(k+1)+x at (x/k, y/k, 0), 2 k^2
/// faces. Every cell is split along (x,y)-(x+1,y+1), or, with alternate_diagonals, the split
/// direction alternates so the triangulation has no preferred direction.
void unit_square_grid(int k, Eigen::MatrixXd& V, Eigen::MatrixXi& F, bool alternate_diagonals = false);

/// Unit icosphere: an icosahedron subdivided `levels` times (10 * 4^levels + 2 vertices), vertices
/// projected to the unit sphere, faces outward.
void unit_icosphere(int levels, Eigen::MatrixXd& V, Eigen::MatrixXi& F);

/// Axis-aligned box [0, a] x [0, b] x [0, c]: 8 vertices, 12 outward triangles.
void box(double a, double b, double c, Eigen::MatrixXd& V, Eigen::MatrixXi& F);

/// Torus of radii R > r about the z axis on an nu x nv grid (vertex i nv + j at angles 2 pi i / nu
/// around the axis and 2 pi j / nv around the tube), each quad split into two outward triangles.
void torus(double R, double r, int nu, int nv, Eigen::MatrixXd& V, Eigen::MatrixXi& F);

/// Makes the surface (a unit icosphere) self-intersect locally: the first edge (v, u) of a face
/// with both ends past the 12 icosahedron corners, v pushed over u (its fan folds over u's).
/// Returns {v, u}, or {-1, -1} when there is no such face.
std::pair<int, int> fold_vertex_over_neighbour(Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

/// The built-in articulated example shape (example::articulated_shape) at about `vertices`
/// surface vertices in pose `pose_seed`, the other options at their defaults.
void articulated_example(int vertices, unsigned pose_seed, Eigen::MatrixXd& V, Eigen::MatrixXi& F);

/// Central differences of a scalar function at x: entry i is (f(x + h e_i) - f(x - h e_i)) / (2 h).
Eigen::VectorXd central_difference_gradient(const std::function<double(const Eigen::VectorXd&)>& f,
                                            const Eigen::VectorXd& x, double h = 1e-6);
/// The same for a vector function (m values): the m x n Jacobian, column j from the steps along e_j.
Eigen::MatrixXd central_difference_jacobian(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                                            const Eigen::VectorXd& x, double h = 1e-6);

/// Runs a shell command and returns its stdout (with stderr folded in when merge_stderr); status
/// is its exit code (-1 if it could not run or did not exit normally).
std::string run_command(const std::string& command, int& status, bool merge_stderr = true);
/// Path of the shared benchmark data (../shared/data next to the repo), empty if absent.
std::string shared_data_dir();

/// The what() of the unfold::Error that f throws, or "(no error)" when it throws none (any other
/// exception propagates).
std::string error_of(const std::function<void()>& f);

}  // namespace unfold::testing

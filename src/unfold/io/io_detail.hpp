#pragma once
// Internals of the mesh I/O stage shared by the format .cpp files (not part of the public API).
// Every parser works on the whole (decompressed) file held in memory and reports errors as
// unfold::Error(name, "line N: what is wrong").
#include "unfold/io/mesh_io.hpp"

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace unfold::io::detail {

// ---- surface formats: parse bytes -> mesh, format mesh -> bytes ----------------------------------
SurfaceMesh parse_off(std::string_view data, const std::string& name);
SurfaceMesh parse_obj(std::string_view data, const std::string& name);
SurfaceMesh parse_ply(std::string_view data, const std::string& name);
SurfaceMesh parse_stl(std::string_view data, const std::string& name);

std::string format_off(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);
std::string format_obj(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);
std::string format_ply(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);
std::string format_stl(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

// ---- volume formats ------------------------------------------------------------------------------
TetMesh parse_medit(std::string_view data, const std::string& name);
TetMesh parse_tetgen(std::string_view node_data, const std::string& node_name,
                     std::string_view ele_data, const std::string& ele_name);
std::string format_medit(const TetMesh& mesh);
std::string format_tetgen_node(const Eigen::MatrixXd& V);
std::string format_tetgen_ele(const Eigen::MatrixXi& T);

// ---- files ---------------------------------------------------------------------------------------
/// gzip compression and decompression (name: for errors). zlib takes at most 4 GiB per call, so
/// input and output go through it max_chunk bytes at a time (the default; tests pass small ones).
std::string gzip(std::string_view in, const std::string& name, std::size_t max_chunk = std::size_t{1} << 30);
std::string gunzip(std::string_view in, const std::string& name, std::size_t max_chunk = std::size_t{1} << 30);

/// ".gz", ".xz" (lower case) when the file name ends in one of them, else "".
std::string compression_suffix(const std::filesystem::path& path);

// ---- helpers -------------------------------------------------------------------------------------
/// Appends the shortest decimal text that reads back as exactly x (round-trip precision, like
/// %.17g but without the noise digits).
void append_double(std::string& out, double x);
void append_int(std::string& out, long long x);

/// Appends to tri (3 per triangle) a triangulation of the polygon of n >= 4 corners (indices into
/// xyz, 3 doubles per vertex), with the polygon's orientation: the fan (0,1,2), (0,2,3), ... when
/// the polygon is convex (or degenerate: a corner repeated, no area), the fan from the reflex
/// corner of a concave quad, else CGAL's constrained Delaunay triangulation in its best-fit plane
/// (3D search for far-from-planar ones), which stays inside a concave polygon where the fan may
/// cross itself; the fan again when CGAL finds none.
void triangulate_polygon(const std::vector<double>& xyz, const int* corners, std::size_t n, std::vector<int>& tri);

/// Collects vertices and faces while parsing; turns into a SurfaceMesh at the end. Polygons are
/// triangulated there, once every vertex is known (a PLY file may list its faces first).
struct Soup {
  std::vector<double> xyz;  // 3 per vertex
  std::vector<int> tri;     // 3 per triangle
  // Polygons of 4 or more corners: polygon p's corners are polygon_corners[polygon_start[p] ..
  // polygon_start[p + 1]), and its triangles go after the first polygon_slot[p] triangles of tri,
  // so the faces keep the file's order.
  std::vector<int> polygon_corners;
  std::vector<std::size_t> polygon_start{0}, polygon_slot;
  int num_vertices() const { return static_cast<int>(xyz.size() / 3); }
  void add_vertex(double x, double y, double z) {
    xyz.push_back(x);
    xyz.push_back(y);
    xyz.push_back(z);
  }
  /// Adds the face idx[0..n) (n >= 3).
  void add_polygon(const int* idx, std::size_t n) {
    if (n == 3) {
      tri.insert(tri.end(), idx, idx + 3);
      return;
    }
    polygon_slot.push_back(tri.size() / 3);
    polygon_corners.insert(polygon_corners.end(), idx, idx + n);
    polygon_start.push_back(polygon_corners.size());
  }
  /// Whether any face (triangle or polygon) was added.
  bool has_faces() const { return !tri.empty() || !polygon_slot.empty(); }
};

/// True when `rest` holds nothing but white space, NUL padding and DOS end-of-file marks (^Z):
/// what writers leave after a file's data, which the readers do not count as more data.
inline bool only_padding(std::string_view rest) {
  return rest.find_first_not_of(std::string_view(" \t\r\n\f\v\x1a\0", 8)) == std::string_view::npos;
}

/// Copies the soup into Eigen matrices; throws if it has no vertices or no faces.
SurfaceMesh soup_to_mesh(const Soup& soup, const std::string& name);

/// Swaps two corners of every tetrahedron with negative signed volume so that T is positively
/// oriented (det[b-a, c-a, d-a] > 0) as TetMesh promises; degenerate ones are left as they are.
void orient_tets_positively(const Eigen::MatrixXd& V, Eigen::MatrixXi& T);

/// Throws unless V is n x 3 with finite entries and F is m x cols with indices in [0, n).
void check_mesh_for_writing(const std::string& name, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                            int cols, const char* what);

}  // namespace unfold::io::detail

// Format dispatch for surface and volume meshes, plus helpers shared by the format files.
//
// Which parser reads what (CGAL 5.5.1's polygon-soup readers were tried first; the probe is
// summarised in each format file):
//   .off  hand-written (off_format.cpp)     .obj  hand-written (obj_format.cpp)
//   .ply  hand-written (ply_format.cpp)     .stl  hand-written (stl_format.cpp)
//   .mesh / .node+.ele  hand-written (tet_formats.cpp; CGAL only has writers for these)
// The common reason: CGAL's readers return a bare bool (reasons go to std::cerr, never a line
// number), and each of them accepts some malformed input silently (details per file).
#include "unfold/io/mesh_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <cctype>
#include <charconv>
#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "unfold/common/error.hpp"
#include "unfold/io/io_detail.hpp"

namespace unfold::io {

namespace fs = std::filesystem;

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// The path without a trailing .gz/.xz.
fs::path strip_compression(const fs::path& path) {
  if (detail::compression_suffix(path).empty()) return path;
  fs::path p = path;
  p.replace_extension();
  return p;
}

bool all_whitespace(std::string_view s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; });
}

}  // namespace

std::string mesh_extension(const fs::path& path) { return lower(strip_compression(path).extension().string()); }

SurfaceMesh read_surface(const fs::path& path) {
  const std::string name = path.string();
  if (name.empty()) throw Error("the input file name is empty");
  if (!path.has_filename()) {  // "dir/": say what is there rather than "no extension"
    std::error_code ec;
    throw Error(name, fs::is_directory(path, ec) ? "cannot open file (it is a directory)" : "no file name");
  }
  const std::string ext = mesh_extension(path);
  SurfaceMesh (*parse)(std::string_view, const std::string&) = nullptr;
  if (ext == ".off") parse = detail::parse_off;
  else if (ext == ".obj") parse = detail::parse_obj;
  else if (ext == ".ply") parse = detail::parse_ply;
  else if (ext == ".stl") parse = detail::parse_stl;
  else if (ext.empty())
    throw Error(name, "unsupported mesh format: the file name has no extension (expected .off, .obj, .ply, .stl)");
  else
    throw Error(name, "unsupported mesh format '" + ext + "' (expected .off, .obj, .ply, .stl)");
  const std::string bytes = read_file_bytes(path);
  std::string_view text = bytes;
  // A UTF-8 byte-order mark, which Windows editors write, is not part of a text format's first
  // token: OBJ read "\xEF\xBB\xBFv" as an unknown statement and lost its first vertex, shifting every
  // face index by one. Binary STL headers are arbitrary bytes: an STL file loses the mark only
  // when "solid" follows it (an ASCII file saved as UTF-8).
  constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";
  if (text.starts_with(kUtf8Bom) && (ext != ".stl" || text.substr(kUtf8Bom.size()).starts_with("solid")))
    text.remove_prefix(kUtf8Bom.size());
  if (all_whitespace(text)) throw Error(name, "file is empty");
  // Classic Mac OS text (CR-only line ends) in the text-only formats: every CR is a line end.
  // The OFF reader took such a file for one line, the OBJ reader for one vertex and no faces.
  // (PLY and STL may hold binary data, where a CR byte is data.)
  if ((ext == ".off" || ext == ".obj") && text.find('\n') == std::string_view::npos &&
      text.find('\r') != std::string_view::npos) {
    std::string unix_text(text);
    std::replace(unix_text.begin(), unix_text.end(), '\r', '\n');
    return parse(unix_text, name);
  }
  return parse(text, name);
}

void write_surface(const fs::path& path, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  write_files_atomic(surface_files(path, V, F));
}

std::vector<std::pair<fs::path, std::string>> surface_files(const fs::path& path, const Eigen::MatrixXd& V,
                                                            const Eigen::MatrixXi& F) {
  const std::string name = path.string();
  const std::string ext = mesh_extension(path);
  std::string (*format)(const Eigen::MatrixXd&, const Eigen::MatrixXi&) = nullptr;
  if (ext == ".off") format = detail::format_off;
  else if (ext == ".obj") format = detail::format_obj;
  else if (ext == ".ply") format = detail::format_ply;
  else if (ext == ".stl") format = detail::format_stl;
  else
    throw Error(name, "unsupported mesh format '" + ext + "' (expected .off, .obj, .ply, .stl)");
  detail::check_mesh_for_writing(name, V, F, 3, "face");
  // STL stores floats: a larger coordinate became infinity, a file no reader takes back.
  if (ext == ".stl" && V.size() > 0 && V.cwiseAbs().maxCoeff() > std::numeric_limits<float>::max())
    throw Error(name, fmt::format("cannot write: STL stores 32-bit floats, and a coordinate of {:g} is beyond their "
                                  "range (3.4e38); write .off, .obj or .ply",
                                  V.cwiseAbs().maxCoeff()));
  return {{path, format(V, F)}};
}

TetMesh read_tet_mesh(const fs::path& path) {
  const std::string name = path.string();
  const std::string ext = mesh_extension(path);
  if (ext == ".mesh") {
    const std::string bytes = read_file_bytes(path);
    if (all_whitespace(bytes)) throw Error(name, "file is empty");
    return detail::parse_medit(bytes, name);
  }
  // TetGen: X.node, X.ele or the base name X (a compression suffix applies to both files).
  const std::string comp = detail::compression_suffix(path);
  fs::path base = strip_compression(path);
  if (ext == ".node" || ext == ".ele") {
    base.replace_extension();
  } else {
    fs::path node = base;
    node += ".node" + comp;
    std::error_code ec;
    if (!fs::exists(node, ec)) {
      if (ext.empty())
        throw Error(name, "cannot open file: no TetGen file '" + node.string() + "' for this base name");
      throw Error(name, "unsupported volume mesh format '" + ext +
                            "' (expected .mesh, .node, .ele or the base name of a TetGen .node/.ele pair)");
    }
  }
  fs::path node = base, ele = base;
  node += ".node" + comp;
  ele += ".ele" + comp;
  const std::string node_bytes = read_file_bytes(node);
  if (all_whitespace(node_bytes)) throw Error(node.string(), "file is empty");
  const std::string ele_bytes = read_file_bytes(ele);
  if (all_whitespace(ele_bytes)) throw Error(ele.string(), "file is empty");
  return detail::parse_tetgen(node_bytes, node.string(), ele_bytes, ele.string());
}

void write_tet_mesh(const fs::path& path, const TetMesh& mesh) { write_files_atomic(tet_mesh_files(path, mesh)); }

std::vector<std::pair<fs::path, std::string>> tet_mesh_files(const fs::path& path, const TetMesh& mesh) {
  const std::string name = path.string();
  const std::string ext = mesh_extension(path);
  if (ext != ".mesh" && ext != ".node" && ext != ".ele")
    throw Error(name, "unsupported volume mesh format '" + ext + "' (expected .mesh or .node)");
  detail::check_mesh_for_writing(name, mesh.V, mesh.T, 4, "tetrahedron");
  if (ext == ".mesh") {
    if (mesh.F.size() > 0) detail::check_mesh_for_writing(name, mesh.V, mesh.F, 3, "triangle");
    return {{path, detail::format_medit(mesh)}};
  }
  const std::string comp = detail::compression_suffix(path);
  fs::path node = strip_compression(path);
  node.replace_extension();
  node += ".node" + comp;
  return {{node, detail::format_tetgen_node(mesh.V)}, {tetgen_ele_path(node), detail::format_tetgen_ele(mesh.T)}};
}

fs::path tetgen_ele_path(const fs::path& node_path) {
  fs::path ele = strip_compression(node_path);
  ele.replace_extension();
  ele += ".ele" + detail::compression_suffix(node_path);
  return ele;
}

namespace detail {

void append_double(std::string& out, double x) {
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, ptr);
}

void append_int(std::string& out, long long x) {
  char buf[24];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, ptr);
}

SurfaceMesh soup_to_mesh(const Soup& soup, const std::string& name) {
  if (soup.xyz.empty()) throw Error(name, "the file has no vertices");
  if (!soup.has_faces()) throw Error(name, "the file has no faces");
  SurfaceMesh m;
  m.V = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(
      soup.xyz.data(), static_cast<Eigen::Index>(soup.xyz.size() / 3), 3);
  if (soup.polygon_slot.empty()) {
    m.F = Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>>(
        soup.tri.data(), static_cast<Eigen::Index>(soup.tri.size() / 3), 3);
    return m;
  }
  // Triangles and triangulated polygons in the file's order.
  std::vector<int> tri;
  tri.reserve(soup.tri.size() + 3 * (soup.polygon_corners.size() - 2 * soup.polygon_slot.size()));
  std::size_t copied = 0;  // triangles of soup.tri already in tri
  for (std::size_t p = 0; p < soup.polygon_slot.size(); ++p) {
    tri.insert(tri.end(), soup.tri.begin() + 3 * copied, soup.tri.begin() + 3 * soup.polygon_slot[p]);
    copied = soup.polygon_slot[p];
    triangulate_polygon(soup.xyz, soup.polygon_corners.data() + soup.polygon_start[p],
                        soup.polygon_start[p + 1] - soup.polygon_start[p], tri);
  }
  tri.insert(tri.end(), soup.tri.begin() + 3 * copied, soup.tri.end());
  m.F = Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>>(
      tri.data(), static_cast<Eigen::Index>(tri.size() / 3), 3);
  return m;
}

void orient_tets_positively(const Eigen::MatrixXd& V, Eigen::MatrixXi& T) {
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    const Eigen::Vector3d a = V.row(T(t, 0)).transpose();
    const Eigen::Vector3d u = V.row(T(t, 1)).transpose() - a;
    const Eigen::Vector3d v = V.row(T(t, 2)).transpose() - a;
    const Eigen::Vector3d w = V.row(T(t, 3)).transpose() - a;
    if (u.cross(v).dot(w) < 0) std::swap(T(t, 2), T(t, 3));
  }
}

void check_mesh_for_writing(const std::string& name, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                            int cols, const char* what) {
  if (V.cols() != 3)
    throw Error(name, "cannot write: the vertex matrix has " + std::to_string(V.cols()) + " columns (expected 3)");
  if (F.cols() != cols && F.size() > 0)
    throw Error(name, std::string("cannot write: the ") + what + " matrix has " + std::to_string(F.cols()) +
                          " columns (expected " + std::to_string(cols) + ")");
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(V(i, k)))
        throw Error(name, "cannot write: vertex " + std::to_string(i) + " has a non-finite coordinate");
  for (Eigen::Index i = 0; i < F.rows(); ++i)
    for (Eigen::Index k = 0; k < F.cols(); ++k)
      if (F(i, k) < 0 || F(i, k) >= V.rows())
        throw Error(name, std::string("cannot write: ") + what + " " + std::to_string(i) + " refers to vertex " +
                              std::to_string(F(i, k)) + ", but the mesh has " + std::to_string(V.rows()) +
                              " vertices");
}

}  // namespace detail
}  // namespace unfold::io

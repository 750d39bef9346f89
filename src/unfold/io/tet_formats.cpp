// Volume meshes: Medit .mesh (ASCII) and TetGen .node/.ele, read and write.
//
// Hand-written: CGAL 5.5 only has writers for these (CGAL/IO/File_medit.h and File_tetgen.h
// write a Mesh_complex_3_in_triangulation_3) and no reader for a plain vertex/tet list.
//
// Medit: sections MeshVersionFormatted, Dimension (3), Vertices, Tetrahedra, Triangles are read
// (1-based indices, reference numbers ignored); Edges, Corners, Ridges, Quadrilaterals,
// Hexahedra, Prisms, Normals, Tangents, Required* and the *At* sections are skipped; End stops.
// TetGen: .node "n 3 attributes markers" then "id x y z [attributes] [marker]"; .ele
// "k 4|10 attributes" then "id n1..n4 [n5..n10] [attribute]". Indices are 0- or 1-based as
// decided by the first point id in the .node file (TetGen's rule); '#' comments.
// Tetrahedra come back positively oriented (negative ones get two corners swapped).
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "unfold/common/error.hpp"
#include "unfold/io/io_detail.hpp"
#include "unfold/io/text_scanner.hpp"

namespace unfold::io::detail {

namespace {

/// Token reader with line-numbered errors for the counted-record formats below.
class Records {
 public:
  Records(std::string_view data, const std::string& name)
      : sc_(data, true), name_(name), end_(data.data() + data.size()) {}

  Error fail(const std::string& what) const { return Error(name_, "line " + std::to_string(sc_.line()) + ": " + what); }
  Error fail_here(const std::string& what) const {
    return Error(name_, "line " + std::to_string(sc_.current_line()) + ": " + what);
  }

  bool next(std::string_view& tok) { return sc_.next(tok); }
  bool next_on_line(std::string_view& tok) { return sc_.next_on_line(tok); }
  void skip_line() { sc_.skip_line(); }
  int line() const { return sc_.line(); }

  /// An integer; `ends` is the message when the file ends instead.
  long long integer(const std::string& what, const std::string& ends) {
    std::string_view tok;
    if (!sc_.next(tok)) throw fail_here(ends);
    long long v = 0;
    if (!parse_int(tok, v)) throw fail("bad " + what + " " + quote(tok));
    return v;
  }
  double real(const std::string& what, const std::string& ends) {
    std::string_view tok;
    if (!sc_.next(tok)) throw fail_here(ends);
    double v = 0;
    if (!parse_double(tok, v)) throw fail("bad " + what + " " + quote(tok));
    if (!std::isfinite(v)) throw fail("non-finite " + what + " " + quote(tok));
    return v;
  }
  long long count(const std::string& what) {
    const long long n = integer(what, "truncated file: missing the " + what);
    if (n < 0 || n > 2'000'000'000) throw fail("bad " + what + " " + std::to_string(n));
    return n;
  }
  /// How many of n records (each at least min_bytes long) to reserve memory for: no more than
  /// the rest of the file can hold, so a lying count cannot exhaust memory.
  std::size_t capped(long long n, long long min_bytes) const {
    return static_cast<std::size_t>(std::min(n, static_cast<long long>(end_ - sc_.position()) / min_bytes + 1));
  }

 private:
  Scanner sc_;
  const std::string& name_;
  const char* end_;
};

template <class T>
Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> to_matrix(const std::vector<T>& v, Eigen::Index cols) {
  return Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      v.data(), static_cast<Eigen::Index>(v.size()) / cols, cols);
}

std::string ends_after(long long i, long long n, const char* what) {
  return "file ends after " + std::to_string(i) + " of the " + std::to_string(n) + " declared " + what;
}

/// Reads `n` index records of `k` indices (+ `extra` trailing numbers) into M (n x k), converting
/// from `base`-based; the upper bound is checked later (sections may come in any order).
void read_index_records(Records& r, long long n, int k, int extra, long long base, Eigen::MatrixXi& M,
                        std::vector<int>& lines, const char* what, const char* what_plural) {
  std::vector<int> buf;
  buf.reserve(r.capped(n, 2 * (k + extra)) * static_cast<std::size_t>(k));
  lines.clear();
  lines.reserve(r.capped(n, 2 * (k + extra)));
  for (long long i = 0; i < n; ++i) {
    for (int c = 0; c < k; ++c) {
      const long long v = r.integer("vertex index", ends_after(i, n, what_plural));
      if (c == 0) lines.push_back(r.line());
      if (v - base < 0 || v - base > 2'000'000'000)
        throw r.fail(std::string(what) + " refers to vertex " + std::to_string(v) +
                     (base == 1 ? " (indices start at 1)" : ""));
      buf.push_back(static_cast<int>(v - base));
    }
    for (int c = 0; c < extra; ++c) r.real("reference number", ends_after(i, n, what_plural));
  }
  M = to_matrix(buf, k);
}

void check_indices(const std::string& name, const Eigen::MatrixXi& M, const std::vector<int>& lines, long long nv,
                   long long base, const char* what) {
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index c = 0; c < M.cols(); ++c)
      if (M(i, c) >= nv)
        throw Error(name, "line " + std::to_string(lines[static_cast<std::size_t>(i)]) + ": " + what +
                              " refers to vertex " + std::to_string(M(i, c) + base) + ", but the file has " +
                              std::to_string(nv) + " vertices");
}

}  // namespace

TetMesh parse_medit(std::string_view data, const std::string& name) {
  Records r(data, name);
  TetMesh m;
  bool have_vertices = false, have_tets = false;
  std::vector<int> tet_lines, tri_lines;
  std::string_view tok;
  // Skipped sections: numbers per record.
  struct Skip {
    const char* name;
    int per_record;
  };
  static const Skip skips[] = {{"Edges", 3},          {"Corners", 1},          {"Ridges", 1},
                               {"RequiredVertices", 1}, {"RequiredEdges", 1},    {"RequiredTriangles", 1},
                               {"Quadrilaterals", 5},  {"Hexahedra", 9},        {"Prisms", 7},
                               {"Normals", 3},         {"NormalAtVertices", 2}, {"Tangents", 3},
                               {"TangentAtVertices", 2}, {"NormalAtTriangleVertices", 3}, {"Pyramids", 6}};
  bool first = true;
  while (r.next(tok)) {
    if (first && tok != "MeshVersionFormatted")
      throw r.fail("bad header " + quote(tok) + " (expected 'MeshVersionFormatted')");
    first = false;
    if (tok == "MeshVersionFormatted") {
      const long long v = r.integer("mesh version", "truncated file: missing the mesh version");
      if (v < 1 || v > 4) throw r.fail("unsupported mesh version " + std::to_string(v));
    } else if (tok == "Dimension") {
      const long long d = r.integer("dimension", "truncated file: missing the dimension");
      if (d != 3) throw r.fail("unsupported dimension " + std::to_string(d) + " (expected 3)");
    } else if (tok == "Vertices") {
      const long long n = r.count("vertex count");
      std::vector<double> xyz;
      xyz.reserve(r.capped(n, 8) * 3);
      for (long long i = 0; i < n; ++i) {
        for (int c = 0; c < 3; ++c) xyz.push_back(r.real("vertex coordinate", ends_after(i, n, "vertices")));
        r.real("reference number", ends_after(i, n, "vertices"));
      }
      m.V = to_matrix(xyz, 3);
      have_vertices = true;
    } else if (tok == "Tetrahedra") {
      const long long n = r.count("tetrahedron count");
      read_index_records(r, n, 4, 1, 1, m.T, tet_lines, "tetrahedron", "tetrahedra");
      have_tets = true;
    } else if (tok == "Triangles") {
      const long long n = r.count("triangle count");
      read_index_records(r, n, 3, 1, 1, m.F, tri_lines, "triangle", "triangles");
    } else if (tok == "End") {
      break;
    } else {
      const Skip* s = nullptr;
      for (const Skip& k : skips)
        if (tok == k.name) s = &k;
      if (!s) throw r.fail("unsupported section " + quote(tok));
      const std::string section(tok);
      const long long n = r.count(section + " count");
      for (long long i = 0; i < n * s->per_record; ++i)
        r.real("value", ends_after(i / s->per_record, n, section.c_str()));
    }
  }
  if (first) throw Error(name, "file is empty");
  if (!have_vertices || m.V.rows() == 0) throw Error(name, "the file has no vertices");
  if (!have_tets || m.T.rows() == 0) throw Error(name, "the file has no tetrahedra");
  check_indices(name, m.T, tet_lines, m.V.rows(), 1, "tetrahedron");
  check_indices(name, m.F, tri_lines, m.V.rows(), 1, "triangle");
  if (m.F.size() == 0) m.F.resize(0, 3);
  orient_tets_positively(m.V, m.T);
  return m;
}

TetMesh parse_tetgen(std::string_view node_data, const std::string& node_name, std::string_view ele_data,
                     const std::string& ele_name) {
  TetMesh m;
  long long base = 0;
  {
    Records r(node_data, node_name);
    const long long n = r.count("point count");
    const long long dim = r.integer("dimension", "truncated file: missing the dimension");
    if (dim != 3) throw r.fail("unsupported dimension " + std::to_string(dim) + " (expected 3)");
    const long long nattr = r.count("attribute count");
    const long long nmark = r.count("boundary marker flag");
    if (nmark > 1) throw r.fail("bad boundary marker flag " + std::to_string(nmark) + " (expected 0 or 1)");
    std::vector<double> xyz;
    xyz.reserve(r.capped(n, 8) * 3);
    for (long long i = 0; i < n; ++i) {
      const long long id = r.integer("point number", ends_after(i, n, "points"));
      if (i == 0) {
        if (id != 0 && id != 1) throw r.fail("first point number is " + std::to_string(id) + " (expected 0 or 1)");
        base = id;
      } else if (id != base + i) {
        throw r.fail("point number " + std::to_string(id) + " is out of sequence (expected " +
                     std::to_string(base + i) + ")");
      }
      for (int c = 0; c < 3; ++c) xyz.push_back(r.real("point coordinate", ends_after(i, n, "points")));
      for (long long a = 0; a < nattr + nmark; ++a) r.real("point attribute", ends_after(i, n, "points"));
    }
    if (n == 0) throw Error(node_name, "the file has no vertices");
    m.V = to_matrix(xyz, 3);
  }
  {
    Records r(ele_data, ele_name);
    const long long n = r.count("tetrahedron count");
    const long long per = r.integer("nodes per tetrahedron", "truncated file: missing the nodes per tetrahedron");
    if (per != 4 && per != 10) throw r.fail("bad nodes per tetrahedron " + std::to_string(per) + " (expected 4 or 10)");
    const long long nattr = r.count("attribute count");
    std::vector<int> tets;
    tets.reserve(r.capped(n, 10) * 4);
    for (long long i = 0; i < n; ++i) {
      const std::string ends = ends_after(i, n, "tetrahedra");
      r.integer("tetrahedron number", ends);
      for (long long c = 0; c < per; ++c) {
        const long long v = r.integer("vertex index", ends);
        if (v < base || v - base >= m.V.rows())
          throw r.fail("tetrahedron refers to vertex " + std::to_string(v) + ", but the .node file has " +
                       std::to_string(m.V.rows()) + " vertices numbered from " + std::to_string(base));
        if (c < 4) tets.push_back(static_cast<int>(v - base));
      }
      for (long long a = 0; a < nattr; ++a) r.real("tetrahedron attribute", ends);
    }
    if (n == 0) throw Error(ele_name, "the file has no tetrahedra");
    m.T = to_matrix(tets, 4);
  }
  m.F.resize(0, 3);
  orient_tets_positively(m.V, m.T);
  return m;
}

std::string format_medit(const TetMesh& mesh) {
  std::string out = "MeshVersionFormatted 2\nDimension 3\n\nVertices\n";
  append_int(out, mesh.V.rows());
  out += '\n';
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    for (int c = 0; c < 3; ++c) {
      append_double(out, mesh.V(i, c));
      out += ' ';
    }
    out += "0\n";
  }
  auto records = [&](const char* section, const Eigen::MatrixXi& M) {
    if (M.rows() == 0) return;
    out += "\n";
    out += section;
    out += '\n';
    append_int(out, M.rows());
    out += '\n';
    for (Eigen::Index i = 0; i < M.rows(); ++i) {
      for (Eigen::Index c = 0; c < M.cols(); ++c) {
        append_int(out, static_cast<long long>(M(i, c)) + 1);
        out += ' ';
      }
      out += "0\n";
    }
  };
  records("Tetrahedra", mesh.T);
  records("Triangles", mesh.F);
  out += "\nEnd\n";
  return out;
}

std::string format_tetgen_node(const Eigen::MatrixXd& V) {
  std::string out;
  append_int(out, V.rows());
  out += " 3 0 0\n";
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    append_int(out, i);
    for (int c = 0; c < 3; ++c) {
      out += ' ';
      append_double(out, V(i, c));
    }
    out += '\n';
  }
  return out;
}

std::string format_tetgen_ele(const Eigen::MatrixXi& T) {
  std::string out;
  append_int(out, T.rows());
  out += " 4 0\n";
  for (Eigen::Index i = 0; i < T.rows(); ++i) {
    append_int(out, i);
    for (int c = 0; c < 4; ++c) {
      out += ' ';
      append_int(out, T(i, c));
    }
    out += '\n';
  }
  return out;
}

}  // namespace unfold::io::detail

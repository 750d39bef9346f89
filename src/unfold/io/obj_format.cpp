// Wavefront OBJ reader and writer.
//
// Hand-written rather than CGAL::IO::read_OBJ (CGAL 5.5.1), which (probed) gets index
// validation wrong: a face index equal to n+1 in a file with n vertices is accepted (its check is
// maxi > n with maxi already 0-based) and yields an out-of-range index; index 0 is silently
// turned into n; indices separated by tabs are lost (it skips "v/vt/vn" with ignore(256, ' '));
// faces with 2 vertices are accepted; an 'l' (line) statement makes the whole file fail; and on
// any failure it returns a bare false with no reason or line number.
//
// Accepted: v x y z [w] (w, or r g b colours after xyz, ignored), f with v, v/vt, v//vn, v/vt/vn
// index forms, negative (relative) indices, polygons (triangulated), statements continued on the
// next line after a backslash that ends a line; vt, vn, vp, g, o, s, usemtl, mtllib, l, p and any
// other statement ignored; '#' comments; a UTF-8 byte-order mark (read_surface drops it).
#include <cmath>
#include <string>
#include <vector>

#include "unfold/common/error.hpp"
#include "unfold/io/io_detail.hpp"
#include "unfold/io/text_scanner.hpp"

namespace unfold::io::detail {

SurfaceMesh parse_obj(std::string_view data, const std::string& name) {
  Scanner sc(data, true);
  auto fail = [&](int line, const std::string& what) -> Error {
    return Error(name, "line " + std::to_string(line) + ": " + what);
  };
  Soup soup;
  soup.xyz.reserve(data.size() / 20);
  soup.tri.reserve(data.size() / 12);
  std::vector<int> poly;
  // Positive indices may refer to vertices defined further down; checked at the end.
  long long max_index = -1;
  int max_index_line = 0;
  std::string_view tok;
  while (sc.next(tok)) {
    if (tok == "v") {
      double c[3];
      for (int k = 0; k < 3; ++k) {
        if (!sc.next_on_continued_line(tok))
          throw fail(sc.line(), "vertex has " + std::to_string(k) + " coordinates (expected 3)");
        if (!parse_double(tok, c[k])) throw fail(sc.line(), "bad vertex coordinate " + quote(tok));
        if (!std::isfinite(c[k])) throw fail(sc.line(), "non-finite vertex coordinate " + quote(tok));
      }
      soup.add_vertex(c[0], c[1], c[2]);
    } else if (tok == "f") {
      poly.clear();
      const int line = sc.line();
      while (sc.next_on_continued_line(tok)) {
        const std::string_view idx = tok.substr(0, tok.find('/'));
        long long v = 0;
        if (!parse_int(idx, v)) throw fail(line, "bad face vertex index " + quote(tok));
        // v/vt, v//vn, v/vt/vn: the texture and normal indices are not used, but a corner that is
        // not one of those forms is a broken file ("1/x/y" was read as vertex 1).
        if (idx.size() < tok.size()) {
          std::string_view rest = tok.substr(idx.size() + 1);
          const std::size_t slash = rest.find('/');
          const std::string_view vt = rest.substr(0, slash);
          const std::string_view vn = slash == std::string_view::npos ? std::string_view() : rest.substr(slash + 1);
          long long unused = 0;
          const bool vt_ok = vt.empty() ? slash != std::string_view::npos : parse_int(vt, unused);
          const bool vn_ok = slash == std::string_view::npos || parse_int(vn, unused);
          if (!vt_ok || !vn_ok) throw fail(line, "bad face vertex " + quote(tok) + " (expected v, v/vt, v//vn or v/vt/vn)");
        }
        if (v == 0) throw fail(line, "face vertex index 0 is invalid (OBJ indices start at 1)");
        if (v < 0) {
          const long long abs_index = soup.num_vertices() + v;
          if (abs_index < 0)
            throw fail(line, "face refers to relative vertex " + std::to_string(v) + ", but only " +
                                 std::to_string(soup.num_vertices()) + " vertices precede it");
          v = abs_index;
        } else {
          v -= 1;
          if (v > max_index) {
            max_index = v;
            max_index_line = line;
          }
          if (v > 2'000'000'000) throw fail(line, "face vertex index " + quote(idx) + " is too large");
        }
        poly.push_back(static_cast<int>(v));
      }
      if (poly.size() < 3)
        throw fail(line, "face has " + std::to_string(poly.size()) + " vertices (at least 3 needed)");
      soup.add_polygon(poly.data(), poly.size());
    }
    // Everything else (vt, vn, vp, g, o, s, usemtl, mtllib, l, p, ...) is ignored.
    sc.skip_line();
  }
  if (max_index >= soup.num_vertices())
    throw fail(max_index_line, "face refers to vertex " + std::to_string(max_index + 1) + ", but the file has " +
                                   std::to_string(soup.num_vertices()) + " vertices");
  return soup_to_mesh(soup, name);
}

std::string format_obj(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  std::string out;
  out.reserve(static_cast<std::size_t>(V.rows() * 62 + F.rows() * 26 + 32));
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    out += 'v';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      append_double(out, V(i, k));
    }
    out += '\n';
  }
  for (Eigen::Index i = 0; i < F.rows(); ++i) {
    out += 'f';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      append_int(out, static_cast<long long>(F(i, k)) + 1);
    }
    out += '\n';
  }
  return out;
}

}  // namespace unfold::io::detail

// OFF reader and writer.
//
// Hand-written rather than CGAL::IO::read_OFF (CGAL 5.5.1). CGAL parses OFF/COFF/NOFF/CNOFF,
// comments and face colours correctly, but (probed): it only returns false on a bad file, with
// the reason on std::cerr and never a line number, so "face refers to vertex 5012, but the file
// has 5000 vertices" or "file ends after 3 of the 5 declared vertices" cannot be produced from
// it; it accepts 2-vertex faces; and it reads with iostream >> per token, about ten times slower
// than the std::from_chars scanner here (12,500-vertex SCAPE mesh, decompressed: 25-57 ms vs
// 3-6 ms, same machine).
//
// Accepted: [ST][C][N][4]OFF header (counts may follow on the same line, or the vertex count in
// the same token, "OFF4 4 0", as many ModelNet files have it), nOFF with dimension 3, the edge
// count on the counts' line or alone on the next, '#' comments and blank lines anywhere, one vertex per line (x y z [w if 4OFF], anything after that - normals, colours,
// texture coordinates - is ignored, so colour components may be 3 or 4 ints or floats), one face
// per line (n i1 .. in, optional colour after the indices), polygons triangulated (concave ones inside).
// Rejected: binary OFF, nOFF of a dimension other than 3.
#include <cmath>
#include <string>
#include <vector>

#include "unfold/common/error.hpp"
#include "unfold/io/io_detail.hpp"
#include "unfold/io/text_scanner.hpp"

namespace unfold::io::detail {

namespace {

/// Splits "[ST][C][N][4][n]OFF" into its flags; false if the token is not such a header.
bool parse_off_header(std::string_view h, bool& homogeneous, bool& ndim) {
  homogeneous = ndim = false;
  if (h.size() < 3 || h.substr(h.size() - 3) != "OFF") return false;
  std::string_view pre = h.substr(0, h.size() - 3);
  if (pre.substr(0, 2) == "ST") pre.remove_prefix(2);
  if (!pre.empty() && pre.front() == 'C') pre.remove_prefix(1);
  if (!pre.empty() && pre.front() == 'N') pre.remove_prefix(1);
  if (!pre.empty() && pre.front() == '4') {
    homogeneous = true;
    pre.remove_prefix(1);
  }
  if (!pre.empty() && pre.front() == 'n') {
    ndim = true;
    pre.remove_prefix(1);
  }
  return pre.empty();
}

}  // namespace

SurfaceMesh parse_off(std::string_view data, const std::string& name) {
  Scanner sc(data, true);
  auto fail = [&](int line, const std::string& what) -> Error {
    return Error(name, "line " + std::to_string(line) + ": " + what);
  };
  std::string_view tok;
  if (!sc.next(tok)) throw Error(name, "file is empty");
  bool homogeneous = false, ndim = false;
  // "OFF4 4 0": the vertex count glued to the keyword (ModelNet40 writes many files so).
  std::string_view glued_count;
  if (!parse_off_header(tok, homogeneous, ndim)) {
    const std::size_t off = tok.find("OFF");
    long long count = 0;
    if (off != std::string_view::npos && off + 3 < tok.size() && parse_off_header(tok.substr(0, off + 3), homogeneous, ndim) &&
        parse_int(tok.substr(off + 3), count)) {
      glued_count = tok.substr(off + 3);
      tok = tok.substr(0, off + 3);
    } else {
      throw fail(sc.line(), "bad header " + quote(tok) + " (expected OFF, COFF, NOFF, CNOFF or another [ST][C][N][4]OFF)");
    }
  }
  if (ndim) {
    // Geomview's nOFF: the vertex dimension comes next; 3 is plain OFF.
    const std::string header(tok);
    long long dim = 0;
    if (!glued_count.empty() || !sc.next(tok) || !parse_int(tok, dim) || dim != 3)
      throw fail(sc.line(), "unsupported OFF variant " + quote(header) + " (only dimension 3 is supported)");
  }

  // Counts: vertices faces [edges].
  long long counts[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    const char* what = k == 0 ? "vertex count" : "face count";
    if (k == 0 && !glued_count.empty()) {
      tok = glued_count;
    } else if (!sc.next(tok)) {
      throw fail(sc.current_line(), std::string("truncated header: missing the ") + what);
    }
    if (tok == "BINARY") throw fail(sc.line(), "binary OFF is not supported");
    if (!parse_int(tok, counts[k]) || counts[k] < 0 || counts[k] > 1'000'000'000)
      throw fail(sc.line(), std::string("bad header: ") + what + " " + quote(tok) + " is not a valid count");
  }
  if (sc.next_on_line(tok)) {
    long long edges = 0;
    if (!parse_int(tok, edges)) throw fail(sc.line(), "bad header: edge count " + quote(tok) + " is not a number");
    sc.skip_line();
  } else {
    sc.skip_line();
    // The edge count alone on the next line ("4 4\n6\n"): a line of one integer cannot be a
    // vertex (three coordinates), so it is taken for the edge count when vertices follow.
    Scanner ahead = sc;
    long long edges = 0;
    if (counts[0] > 0 && ahead.next(tok) && parse_int(tok, edges) && !ahead.next_on_line(tok)) sc = ahead, sc.skip_line();
  }
  const long long nv = counts[0], nf = counts[1];

  Soup soup;
  // Reserve no more than the data could possibly hold (a lying header must not exhaust memory).
  soup.xyz.reserve(static_cast<std::size_t>(std::min<long long>(nv, static_cast<long long>(data.size() / 6) + 1)) * 3);
  soup.tri.reserve(static_cast<std::size_t>(std::min<long long>(nf, static_cast<long long>(data.size() / 8) + 1)) * 3);

  for (long long i = 0; i < nv; ++i) {
    double c[4] = {0, 0, 0, 1};
    const int nc = homogeneous ? 4 : 3;
    for (int k = 0; k < nc; ++k) {
      const bool got = k == 0 ? sc.next(tok) : sc.next_on_line(tok);
      if (!got) {
        if (k == 0 || sc.at_end())
          throw fail(sc.current_line(), "file ends after " + std::to_string(i) + " of the " + std::to_string(nv) +
                                            " declared vertices");
        throw fail(sc.line(), "vertex has " + std::to_string(k) + " coordinates (expected " + std::to_string(nc) + ")");
      }
      if (!parse_double(tok, c[k])) throw fail(sc.line(), "bad vertex coordinate " + quote(tok));
      if (!std::isfinite(c[k])) throw fail(sc.line(), "non-finite vertex coordinate " + quote(tok));
    }
    if (homogeneous) {
      if (c[3] == 0) throw fail(sc.line(), "homogeneous vertex coordinate w is 0");
      for (int k = 0; k < 3; ++k) c[k] /= c[3];
    }
    soup.add_vertex(c[0], c[1], c[2]);
    sc.skip_line();  // normals, colours, texture coordinates
  }

  std::vector<int> poly;
  for (long long i = 0; i < nf; ++i) {
    if (!sc.next(tok))
      throw fail(sc.current_line(), "file ends after " + std::to_string(i) + " of the " + std::to_string(nf) +
                                        " declared faces");
    long long n = 0;
    if (!parse_int(tok, n) || n < 0) throw fail(sc.line(), "bad face vertex count " + quote(tok));
    if (n < 3) throw fail(sc.line(), "face has " + std::to_string(n) + " vertices (at least 3 needed)");
    poly.clear();
    for (long long k = 0; k < n; ++k) {
      if (!sc.next_on_line(tok)) {
        if (sc.at_end())
          throw fail(sc.current_line(), "file ends after " + std::to_string(i) + " of the " + std::to_string(nf) +
                                            " declared faces");
        throw fail(sc.line(), "face has " + std::to_string(k) + " of its " + std::to_string(n) + " vertex indices");
      }
      long long v = 0;
      if (!parse_int(tok, v)) throw fail(sc.line(), "bad face vertex index " + quote(tok));
      if (v < 0 || v >= nv)
        throw fail(sc.line(), "face refers to vertex " + std::to_string(v) + ", but the file has " +
                                  std::to_string(nv) + " vertices");
      poly.push_back(static_cast<int>(v));
    }
    soup.add_polygon(poly.data(), poly.size());
    sc.skip_line();  // face colour
  }
  // Data after the declared faces means the header's counts are wrong: it was dropped silently,
  // and `check` then blamed the missing faces ("open surface"). NUL padding and a DOS end-of-file
  // mark (^Z) are not data.
  while (sc.next(tok))
    if (!only_padding(tok))
      throw fail(sc.line(), "more data after the " + std::to_string(nf) +
                                " faces the header declares (do its counts match the file?)");
  return soup_to_mesh(soup, name);
}

std::string format_off(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  std::string out;
  out.reserve(static_cast<std::size_t>(V.rows() * 60 + F.rows() * 24 + 32));
  out += "OFF\n";
  append_int(out, V.rows());
  out += ' ';
  append_int(out, F.rows());
  out += " 0\n";
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (k) out += ' ';
      append_double(out, V(i, k));
    }
    out += '\n';
  }
  for (Eigen::Index i = 0; i < F.rows(); ++i) {
    out += '3';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      append_int(out, F(i, k));
    }
    out += '\n';
  }
  return out;
}

}  // namespace unfold::io::detail

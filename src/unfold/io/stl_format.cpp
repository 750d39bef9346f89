// STL reader (ASCII and binary) and writer (binary).
//
// Hand-written rather than CGAL::IO::read_STL (CGAL 5.5.1). CGAL merges duplicate vertices
// exactly in first-seen order (std::map on the point), as we do (hash map), and its "solid"
// heuristic with fallback does read binary files whose header starts with "solid"; but (probed)
// it returns true for an empty file, silently merges a NaN vertex of a binary file into another
// vertex (NaN compares equal to everything in its std::map), falls back to the other parser
// without clearing what the failed attempt appended, and gives no reason or line number on
// failure.
//
// Binary vs ASCII: a file whose size is exactly 84 + 50 * n (n = the uint32 at byte 80) is
// binary even if it starts with "solid" (many exporters write "solid" into the binary header);
// otherwise a file starting with "solid" (any case) is ASCII, or binary when it does not parse as
// ASCII and holds the n records; anything else is binary (and must be at least 84 + 50 * n bytes
// long). ASCII keywords are read in any case. Vertices are merged when their coordinates are exactly equal.
#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <unordered_map>
#include <vector>

#include "unfold/common/error.hpp"
#include "unfold/io/io_detail.hpp"
#include "unfold/io/text_scanner.hpp"

namespace unfold::io::detail {

namespace {

struct KeyHash {
  std::size_t operator()(const std::array<double, 3>& k) const {
    std::uint64_t h = 0x9e3779b97f4a7c15ull;
    for (double d : k) {
      std::uint64_t b;
      std::memcpy(&b, &d, 8);
      h ^= b + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    }
    return static_cast<std::size_t>(h);
  }
};

/// Exact-duplicate vertex merging, first-seen order.
class Merger {
 public:
  explicit Merger(std::size_t expected_corners) { map_.reserve(expected_corners / 4 + 16); }
  int index(Soup& soup, double x, double y, double z) {
    // +0.0 and -0.0 are the same point.
    std::array<double, 3> key = {x + 0.0, y + 0.0, z + 0.0};
    auto [it, inserted] = map_.try_emplace(key, soup.num_vertices());
    if (inserted) soup.add_vertex(x, y, z);
    return it->second;
  }

 private:
  std::unordered_map<std::array<double, 3>, int, KeyHash> map_;
};

float read_float_le(const char* p) {
  unsigned char b[4];
  std::memcpy(b, p, 4);
  if constexpr (std::endian::native == std::endian::big) {
    std::swap(b[0], b[3]);
    std::swap(b[1], b[2]);
  }
  float f;
  std::memcpy(&f, b, 4);
  return f;
}

std::uint32_t read_u32_le(const char* p) {
  const auto* b = reinterpret_cast<const unsigned char*>(p);
  return static_cast<std::uint32_t>(b[0]) | (static_cast<std::uint32_t>(b[1]) << 8) |
         (static_cast<std::uint32_t>(b[2]) << 16) | (static_cast<std::uint32_t>(b[3]) << 24);
}

SurfaceMesh parse_binary(std::string_view data, const std::string& name) {
  if (data.size() < 84)
    throw Error(name, "truncated file: " + std::to_string(data.size()) +
                          " bytes is too short for a binary STL header (84 bytes)");
  const std::uint64_t n = read_u32_le(data.data() + 80);
  const std::uint64_t need = 84 + 50 * n;
  if (data.size() < need)
    throw Error(name, "truncated file: the binary STL header declares " + std::to_string(n) + " triangles (" +
                          std::to_string(need) + " bytes), but the file has " + std::to_string(data.size()) +
                          " bytes");
  // More whole records than the header counts: a wrong count, which read the first n triangles
  // and blamed the surface ("open surface") for the header. Bytes after the records that are all
  // zero, or fewer than one record, are padding.
  if (data.size() >= need + 50 && data.find_first_not_of('\0', need) != std::string_view::npos)
    throw Error(name, "the binary STL header declares " + std::to_string(n) + " triangles (" + std::to_string(need) +
                          " bytes), but the file has " + std::to_string(data.size()) + " bytes, " +
                          std::to_string((data.size() - 84) / 50) + " records' worth (a wrong triangle count?)");
  Soup soup;
  soup.tri.reserve(static_cast<std::size_t>(n) * 3);
  Merger merger(static_cast<std::size_t>(n) * 3);
  for (std::uint64_t t = 0; t < n; ++t) {
    const char* rec = data.data() + 84 + 50 * t + 12;  // skip the normal
    int idx[3];
    for (int c = 0; c < 3; ++c) {
      const double x = read_float_le(rec + 12 * c), y = read_float_le(rec + 12 * c + 4),
                   z = read_float_le(rec + 12 * c + 8);
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
        throw Error(name, "triangle " + std::to_string(t) + " has a non-finite vertex coordinate");
      idx[c] = merger.index(soup, x, y, z);
    }
    soup.add_polygon(idx, 3);
  }
  return soup_to_mesh(soup, name);
}

// ASCII STL keywords in any case: exporters write "SOLID" and "FACET" too.
bool keyword(std::string_view tok, std::string_view word) {
  if (tok.size() != word.size()) return false;
  for (std::size_t i = 0; i < tok.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(tok[i])) != word[i]) return false;
  return true;
}

SurfaceMesh parse_ascii(std::string_view data, const std::string& name) {
  Scanner sc(data, false);
  auto fail = [&](int line, const std::string& what) -> Error {
    return Error(name, "line " + std::to_string(line) + ": " + what);
  };
  auto truncated = [&]() -> Error {
    return Error(name, "truncated file: it ends inside a solid (no 'endsolid' line)");
  };
  std::string_view tok;
  auto expect = [&](std::string_view word) {
    if (!sc.next(tok)) throw truncated();
    if (!keyword(tok, word)) throw fail(sc.line(), "expected '" + std::string(word) + "', got " + quote(tok));
  };
  Soup soup;
  Merger merger(data.size() / 40);
  std::vector<int> poly;
  sc.next(tok);  // "solid" (checked by the caller)
  sc.skip_line();  // solid name
  for (;;) {
    if (!sc.next(tok)) throw truncated();
    if (keyword(tok, "endsolid")) {
      sc.skip_line();
      // DOS end-of-file marks (^Z) and NUL padding after the last solid are not data.
      if (only_padding(std::string_view(sc.position(), static_cast<std::size_t>(data.data() + data.size() - sc.position()))))
        break;
      if (!sc.next(tok)) break;  // end of file
      if (!keyword(tok, "solid")) throw fail(sc.line(), "expected 'solid' or the end of the file, got " + quote(tok));
      sc.skip_line();
      continue;
    }
    if (!keyword(tok, "facet")) throw fail(sc.line(), "expected 'facet' or 'endsolid', got " + quote(tok));
    // "normal nx ny nz": not validated (exporters write nan normals for slivers) and not used.
    if (!sc.next(tok)) throw truncated();
    if (keyword(tok, "normal")) {
      for (int k = 0; k < 3; ++k)
        if (!sc.next(tok)) throw truncated();
      if (!sc.next(tok)) throw truncated();
    }
    if (!keyword(tok, "outer")) throw fail(sc.line(), "expected 'outer', got " + quote(tok));
    expect("loop");
    poly.clear();
    for (;;) {
      if (!sc.next(tok)) throw truncated();
      if (keyword(tok, "endloop")) break;
      if (!keyword(tok, "vertex")) throw fail(sc.line(), "expected 'vertex' or 'endloop', got " + quote(tok));
      double c[3];
      for (int k = 0; k < 3; ++k) {
        if (!sc.next_on_line(tok)) {
          if (sc.at_end()) throw truncated();
          throw fail(sc.line(), "vertex has " + std::to_string(k) + " coordinates (expected 3)");
        }
        if (!parse_double(tok, c[k])) throw fail(sc.line(), "bad vertex coordinate " + quote(tok));
        if (!std::isfinite(c[k])) throw fail(sc.line(), "non-finite vertex coordinate " + quote(tok));
      }
      poly.push_back(merger.index(soup, c[0], c[1], c[2]));
    }
    if (poly.size() < 3)
      throw fail(sc.line(), "facet has " + std::to_string(poly.size()) + " vertices (at least 3 needed)");
    soup.add_polygon(poly.data(), poly.size());
    expect("endfacet");
  }
  return soup_to_mesh(soup, name);
}

bool starts_with_solid(std::string_view data) {
  std::size_t i = 0;
  while (i < data.size() && (data[i] == ' ' || data[i] == '\t' || data[i] == '\r' || data[i] == '\n')) ++i;
  if (!keyword(data.substr(i, 5), "solid")) return false;
  return i + 5 == data.size() || std::isspace(static_cast<unsigned char>(data[i + 5]));
}

}  // namespace

SurfaceMesh parse_stl(std::string_view data, const std::string& name) {
  if (data.size() >= 84 && data.size() == 84 + 50 * static_cast<std::uint64_t>(read_u32_le(data.data() + 80)))
    return parse_binary(data, name);
  if (!starts_with_solid(data)) return parse_binary(data, name);
  try {
    return parse_ascii(data, name);
  } catch (const Error&) {
    // A binary file whose header starts with "solid" and that has bytes after its last triangle
    // (padding some exporters add): binary when its records are all there, as CGAL's reader
    // falls back too; else the ASCII reader's error is the one that explains.
    if (data.size() >= 84 && data.size() >= 84 + 50 * static_cast<std::uint64_t>(read_u32_le(data.data() + 80)))
      return parse_binary(data, name);
    // Bytes no text holds (NUL and other control bytes) after the 80-byte header: a binary file
    // with a "solid" header (SolidWorks writes them), whose error is the binary one (truncated,
    // a wrong count), not "expected 'facet'".
    if (data.size() > 80 && std::any_of(data.begin() + 80, data.end(), [](char c) {
          const auto u = static_cast<unsigned char>(c);
          return u < 0x20 && u != '\t' && u != '\n' && u != '\r' && u != '\f' && u != '\v' && u != 0x1a;
        }))
      return parse_binary(data, name);
    throw;
  }
}

std::string format_stl(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  std::string out(84 + 50 * static_cast<std::size_t>(F.rows()), '\0');
  // The header must not start with "solid" (readers that go by that word would take it as ASCII).
  const char header[] = "binary STL written by unfold";
  std::memcpy(out.data(), header, sizeof header - 1);
  const auto n = static_cast<std::uint32_t>(F.rows());
  for (int b = 0; b < 4; ++b) out[80 + b] = static_cast<char>((n >> (8 * b)) & 0xff);
  char* p = out.data() + 84;
  auto put = [&](double x) {
    const float f = static_cast<float>(x);
    unsigned char b[4];
    std::memcpy(b, &f, 4);
    if constexpr (std::endian::native == std::endian::big) {
      std::swap(b[0], b[3]);
      std::swap(b[1], b[2]);
    }
    std::memcpy(p, b, 4);
    p += 4;
  };
  for (Eigen::Index t = 0; t < F.rows(); ++t) {
    const Eigen::Vector3d a = V.row(F(t, 0)).transpose(), b = V.row(F(t, 1)).transpose(),
                          c = V.row(F(t, 2)).transpose();
    Eigen::Vector3d nrm = (b - a).cross(c - a);
    const double len = nrm.norm();
    nrm = len > 0 ? Eigen::Vector3d(nrm / len) : Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) put(nrm[k]);
    for (const Eigen::Vector3d* q : {&a, &b, &c})
      for (int k = 0; k < 3; ++k) put((*q)[k]);
    p += 2;  // attribute byte count 0
  }
  return out;
}

}  // namespace unfold::io::detail

// PLY reader (ASCII, binary_little_endian, binary_big_endian) and writer (binary little endian).
//
// Hand-written rather than CGAL::IO::read_PLY (CGAL 5.5.1), which (probed) only finds face
// lists whose index type is int or uint: "property list uchar ushort vertex_indices" (or uchar/
// short indices) fails with "can't find vertex indices"; it does not check face indices against
// the vertex count (index 9 in a 3-vertex file is returned as is); it accepts NaN coordinates;
// and it reports failures as a bare false, with messages on std::cerr (verbose is on by default
// for streams).
//
// Accepted: any element order; vertex x, y, z of any scalar type (other vertex properties, lists
// included, skipped); face 'vertex_indices' or 'vertex_index' list with any count and index
// types; other elements and properties skipped; comment/obj_info lines; \r\n line ends in the
// header.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "unfold/common/error.hpp"
#include "unfold/io/io_detail.hpp"
#include "unfold/io/text_scanner.hpp"

namespace unfold::io::detail {

namespace {

enum class Type { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool type_from_name(std::string_view s, Type& t) {
  if (s == "char" || s == "int8") t = Type::Int8;
  else if (s == "uchar" || s == "uint8") t = Type::UInt8;
  else if (s == "short" || s == "int16") t = Type::Int16;
  else if (s == "ushort" || s == "uint16") t = Type::UInt16;
  else if (s == "int" || s == "int32") t = Type::Int32;
  else if (s == "uint" || s == "uint32") t = Type::UInt32;
  else if (s == "float" || s == "float32") t = Type::Float32;
  else if (s == "double" || s == "float64") t = Type::Float64;
  else return false;
  return true;
}

std::size_t type_size(Type t) {
  switch (t) {
    case Type::Int8: case Type::UInt8: return 1;
    case Type::Int16: case Type::UInt16: return 2;
    case Type::Int32: case Type::UInt32: case Type::Float32: return 4;
    case Type::Float64: return 8;
  }
  return 0;
}

bool is_integer(Type t) { return t != Type::Float32 && t != Type::Float64; }

struct Property {
  std::string name;
  bool is_list = false;
  Type count_type = Type::UInt8;
  Type type = Type::Float32;
};

struct Element {
  std::string name;
  long long count = 0;
  std::vector<Property> props;
};

enum class Format { Ascii, BinaryLE, BinaryBE };

/// Reads property values from the body, in ASCII or binary.
class Reader {
 public:
  Reader(std::string_view body, Format format, int first_line)
      : body_(body), format_(format), sc_(body, false), first_line_(first_line) {}

  /// Next value as a double; false at the end of the data.
  bool read(Type t, double& x, bool& bad_token, std::string& token) {
    bad_token = false;
    if (format_ == Format::Ascii) {
      std::string_view tok;
      if (!sc_.next(tok)) return false;
      if (!parse_double(tok, x)) {
        bad_token = true;
        token = quote(tok);
      }
      return true;
    }
    const std::size_t n = type_size(t);
    if (pos_ + n > body_.size()) return false;
    unsigned char b[8];
    std::memcpy(b, body_.data() + pos_, n);
    pos_ += n;
    const bool swap = (format_ == Format::BinaryBE) == (std::endian::native == std::endian::little);
    if (swap)
      for (std::size_t i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
    switch (t) {
      case Type::Int8: { int8_t v; std::memcpy(&v, b, 1); x = v; break; }
      case Type::UInt8: { uint8_t v; std::memcpy(&v, b, 1); x = v; break; }
      case Type::Int16: { int16_t v; std::memcpy(&v, b, 2); x = v; break; }
      case Type::UInt16: { uint16_t v; std::memcpy(&v, b, 2); x = v; break; }
      case Type::Int32: { int32_t v; std::memcpy(&v, b, 4); x = v; break; }
      case Type::UInt32: { uint32_t v; std::memcpy(&v, b, 4); x = v; break; }
      case Type::Float32: { float v; std::memcpy(&v, b, 4); x = v; break; }
      case Type::Float64: { double v; std::memcpy(&v, b, 8); x = v; break; }
    }
    return true;
  }

  /// ASCII: true when the line of the value read last has more values (an element's values are
  /// one line). Binary: false.
  bool line_has_more() {
    if (format_ != Format::Ascii) return false;
    Scanner ahead = sc_;
    std::string_view tok;
    return ahead.next_on_line(tok);
  }
  /// True when data follows the last declared element: anything but white space, NUL padding
  /// and a DOS end-of-file mark (^Z), which writers leave after both kinds of body (a final line
  /// break after binary data, too).
  bool data_left() const {
    const std::size_t at = format_ == Format::Ascii ? static_cast<std::size_t>(sc_.position() - body_.data()) : pos_;
    return !only_padding(body_.substr(std::min(at, body_.size())));
  }

  /// "line N: " for ASCII, "" for binary.
  std::string where() const {
    if (format_ != Format::Ascii) return "";
    return "line " + std::to_string(first_line_ + sc_.line() - 1) + ": ";
  }

 private:
  std::string_view body_;
  Format format_;
  Scanner sc_;
  std::size_t pos_ = 0;
  int first_line_;
};

std::string number_text(double x) {
  std::string s;
  if (x == std::floor(x) && std::abs(x) < 1e18) append_int(s, static_cast<long long>(x));
  else append_double(s, x);
  return s;
}

}  // namespace

SurfaceMesh parse_ply(std::string_view data, const std::string& name) {
  // ---- header ----
  std::vector<Element> elements;
  Format format = Format::Ascii;
  bool have_format = false;
  std::size_t pos = 0;
  int line_no = 0;
  bool ended = false;
  while (pos < data.size()) {
    std::size_t eol = data.find('\n', pos);
    if (eol == std::string_view::npos) eol = data.size();
    std::string_view line = data.substr(pos, eol - pos);
    pos = eol < data.size() ? eol + 1 : eol;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    auto fail = [&](const std::string& what) -> Error {
      return Error(name, "line " + std::to_string(line_no) + ": " + what);
    };
    Scanner ls(line, false);
    std::string_view kw;
    if (line_no == 1) {
      if (!ls.next(kw) || kw != "ply") throw fail("bad header (expected 'ply' on the first line)");
      continue;
    }
    if (!ls.next(kw)) continue;  // blank line
    if (kw == "format") {
      std::string_view f;
      ls.next(f);
      if (f == "ascii") format = Format::Ascii;
      else if (f == "binary_little_endian") format = Format::BinaryLE;
      else if (f == "binary_big_endian") format = Format::BinaryBE;
      else throw fail("bad header: unknown PLY format " + quote(f));
      have_format = true;
    } else if (kw == "comment" || kw == "obj_info") {
    } else if (kw == "element") {
      std::string_view en, ec;
      long long count = 0;
      if (!ls.next(en) || !ls.next(ec) || !parse_int(ec, count) || count < 0)
        throw fail("bad header: malformed element line");
      elements.push_back({std::string(en), count, {}});
    } else if (kw == "property") {
      if (elements.empty()) throw fail("bad header: property before any element");
      Property p;
      std::string_view t1, t2, t3;
      if (!ls.next(t1)) throw fail("bad header: malformed property line");
      if (t1 == "list") {
        if (!ls.next(t2) || !ls.next(t3) || !ls.next(kw)) throw fail("bad header: malformed property line");
        p.is_list = true;
        if (!type_from_name(t2, p.count_type)) throw fail("bad header: unknown property type " + quote(t2));
        if (!is_integer(p.count_type)) throw fail("bad header: list count type " + quote(t2) + " is not an integer type");
        if (!type_from_name(t3, p.type)) throw fail("bad header: unknown property type " + quote(t3));
      } else {
        if (!ls.next(kw)) throw fail("bad header: malformed property line");
        if (!type_from_name(t1, p.type)) throw fail("bad header: unknown property type " + quote(t1));
      }
      p.name = std::string(kw);
      elements.back().props.push_back(p);
    } else if (kw == "end_header") {
      ended = true;
      break;
    } else {
      throw fail("bad header: unexpected line " + quote(line));
    }
  }
  if (line_no == 0) throw Error(name, "file is empty");
  if (!ended) throw Error(name, "truncated file: the header has no 'end_header' line");
  if (!have_format) throw Error(name, "bad header: no 'format' line");

  // ---- which element/property is what ----
  int vertex_el = -1, face_el = -1;
  int px = -1, py = -1, pz = -1, pf = -1;
  for (std::size_t e = 0; e < elements.size(); ++e) {
    const Element& el = elements[e];
    if ((el.name == "vertex" || el.name == "vertices") && vertex_el < 0) {
      vertex_el = static_cast<int>(e);
      for (std::size_t k = 0; k < el.props.size(); ++k) {
        const Property& p = el.props[k];
        if (p.is_list) continue;
        if (p.name == "x") px = static_cast<int>(k);
        if (p.name == "y") py = static_cast<int>(k);
        if (p.name == "z") pz = static_cast<int>(k);
      }
      if (px < 0 || py < 0 || pz < 0) throw Error(name, "bad header: element 'vertex' lacks an x, y or z property");
    } else if ((el.name == "face" || el.name == "faces") && face_el < 0) {
      face_el = static_cast<int>(e);
      for (std::size_t k = 0; k < el.props.size(); ++k)
        if (el.props[k].is_list && (el.props[k].name == "vertex_indices" || el.props[k].name == "vertex_index"))
          pf = static_cast<int>(k);
      if (pf < 0) throw Error(name, "bad header: element 'face' has no 'vertex_indices' list property");
    }
  }
  if (vertex_el < 0) throw Error(name, "bad header: no 'vertex' element");
  if (face_el < 0) throw Error(name, "bad header: no 'face' element");
  const long long nv = elements[static_cast<std::size_t>(vertex_el)].count;

  // ---- body ----
  Reader rd(data.substr(pos), format, line_no + 1);
  Soup soup;
  soup.xyz.reserve(static_cast<std::size_t>(std::min<long long>(nv, static_cast<long long>(data.size() / 3))) * 3);
  std::vector<int> poly;
  long long max_index = -1;
  std::string max_index_where;
  for (std::size_t e = 0; e < elements.size(); ++e) {
    const Element& el = elements[e];
    const bool is_vertex = static_cast<int>(e) == vertex_el, is_face = static_cast<int>(e) == face_el;
    if (el.props.empty()) continue;  // takes no bytes (and a huge count must not spin)
    for (long long i = 0; i < el.count; ++i) {
      double xyz[3] = {0, 0, 0};
      for (std::size_t k = 0; k < el.props.size(); ++k) {
        const Property& p = el.props[k];
        double x = 0;
        bool bad = false;
        std::string token;
        auto get = [&](Type t) {
          if (!rd.read(t, x, bad, token))
            throw Error(name, "truncated file: the data ends after " + std::to_string(i) + " of the " +
                                  std::to_string(el.count) + " declared '" + el.name + "' elements");
          if (bad)
            throw Error(name, rd.where() + "bad value " + token + " for property '" + p.name + "' of element '" +
                                  el.name + "'");
        };
        if (!p.is_list) {
          get(p.type);
          if (is_vertex && (static_cast<int>(k) == px || static_cast<int>(k) == py || static_cast<int>(k) == pz)) {
            if (!std::isfinite(x)) throw Error(name, rd.where() + "vertex " + std::to_string(i) + " has a non-finite coordinate");
            xyz[static_cast<int>(k) == px ? 0 : static_cast<int>(k) == py ? 1 : 2] = x;
          }
          continue;
        }
        get(p.count_type);
        if (x < 0 || x != std::floor(x) || x > 1e6)
          throw Error(name, rd.where() + "bad list length for property '" + p.name + "' of element '" + el.name + "'");
        const std::string where = rd.where();
        const long long n = static_cast<long long>(x);
        const bool indices = is_face && static_cast<int>(k) == pf;
        if (indices) {
          if (n < 3)
            throw Error(name, where + "face " + std::to_string(i) + " has " + std::to_string(n) +
                                  " vertices (at least 3 needed)");
          poly.clear();
        }
        for (long long j = 0; j < n; ++j) {
          get(p.type);
          if (!indices) continue;
          if (x < 0 || x != std::floor(x) || x > 2e9)
            throw Error(name, where + "face " + std::to_string(i) + " refers to vertex " + number_text(x) +
                                  ", which is not a valid index");
          const long long v = static_cast<long long>(x);
          if (v > max_index) {
            max_index = v;
            max_index_where = where + "face " + std::to_string(i);
          }
          poly.push_back(static_cast<int>(v));
        }
        if (indices) soup.add_polygon(poly.data(), poly.size());
      }
      // More values on the line than the header declares: said here, not as a bad value of the
      // next element (a vertex line of 4 numbers for x y z read "face 0 has 0 vertices").
      if (rd.line_has_more())
        throw Error(name, rd.where() + "'" + el.name + "' element " + std::to_string(i) + " has more values than its " +
                              std::to_string(el.props.size()) + " declared properties");
      if (is_vertex) soup.add_vertex(xyz[0], xyz[1], xyz[2]);
    }
  }
  // Data after the declared elements: the counts do not match the file (a face count of 3 for 4
  // faces read 3 and blamed the surface, "open surface").
  if (rd.data_left())
    throw Error(name, "data after the declared elements (" + std::to_string(nv) + " vertices, " +
                          std::to_string(elements[static_cast<std::size_t>(face_el)].count) +
                          " faces): do the header's counts match the file?");
  if (max_index >= nv)
    throw Error(name, max_index_where + " refers to vertex " + std::to_string(max_index) + ", but the file has " +
                          std::to_string(nv) + " vertices");
  return soup_to_mesh(soup, name);
}

std::string format_ply(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  std::string out;
  out += "ply\nformat binary_little_endian 1.0\ncomment written by unfold\nelement vertex ";
  append_int(out, V.rows());
  out += "\nproperty double x\nproperty double y\nproperty double z\nelement face ";
  append_int(out, F.rows());
  out += "\nproperty list uchar int vertex_indices\nend_header\n";
  const std::size_t head = out.size();
  out.resize(head + static_cast<std::size_t>(V.rows()) * 24 + static_cast<std::size_t>(F.rows()) * 13);
  char* p = out.data() + head;
  auto put = [&](const void* src, std::size_t n) {
    std::memcpy(p, src, n);
    if constexpr (std::endian::native == std::endian::big)
      for (std::size_t i = 0; i < n / 2; ++i) std::swap(p[i], p[n - 1 - i]);
    p += n;
  };
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k) {
      const double x = V(i, k);
      put(&x, 8);
    }
  for (Eigen::Index i = 0; i < F.rows(); ++i) {
    const uint8_t three = 3;
    put(&three, 1);
    for (int k = 0; k < 3; ++k) {
      const int32_t v = F(i, k);
      put(&v, 4);
    }
  }
  return out;
}

}  // namespace unfold::io::detail

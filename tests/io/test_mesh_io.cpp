// Tests of the mesh I/O stage (src/unfold/io): every reader variant, every writer's round trip,
// compression, atomic writes, every error case, and the shared benchmark data when present.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "unfold/common/error.hpp"
#include "unfold/io/io_detail.hpp"
#include "unfold/io/mesh_io.hpp"

namespace fs = std::filesystem;
using unfold::io::check_distinct_outputs;
using unfold::io::check_output_path;
using unfold::io::mesh_extension;
using unfold::io::write_files_atomic;
using unfold::io::read_file_bytes;
using unfold::io::read_surface;
using unfold::io::read_tet_mesh;
using unfold::io::SurfaceMesh;
using unfold::io::TetMesh;
using unfold::io::write_file_atomic;
using unfold::io::write_surface;
using unfold::io::write_tet_mesh;

namespace {

// ---- helpers --------------------------------------------------------------------------------------

class MeshIoFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    static int counter = 0;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("unfold_io_" + std::to_string(::getpid()) + "_" + info->test_suite_name() +
                                        "_" + info->name() + "_" + std::to_string(counter++));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  /// Writes raw bytes (no compression, not atomic) to dir/name.
  fs::path put(const std::string& name, std::string_view bytes) {
    const fs::path p = dir_ / name;
    std::ofstream f(p, std::ios::binary);
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return p;
  }
  /// Names of all entries in the temp dir.
  std::vector<std::string> entries() const {
    std::vector<std::string> v;
    for (const auto& e : fs::directory_iterator(dir_)) v.push_back(e.path().filename().string());
    std::sort(v.begin(), v.end());
    return v;
  }
  fs::path dir_;
};

class MeshIoOff : public MeshIoFixture {};
class MeshIoObj : public MeshIoFixture {};
class MeshIoPly : public MeshIoFixture {};
class MeshIoStl : public MeshIoFixture {};
class MeshIoRoundTrip : public MeshIoFixture {};
class MeshIoCompression : public MeshIoFixture {};
class MeshIoAtomic : public MeshIoFixture {};
class MeshIoErrors : public MeshIoFixture {};
class MeshIoTet : public MeshIoFixture {};

/// The message of the unfold::Error thrown by f (fails the test if none is thrown).
std::string error_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const unfold::Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw a non-unfold exception: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no exception thrown";
  return "";
}

/// EXPECT_THROW plus: the message is "PATH: reason..." on one line, contains `reason`, starts
/// lower case after the path and has no trailing period.
void expect_error(const std::function<void()>& f, const fs::path& path, const std::string& reason) {
  EXPECT_THROW(f(), unfold::Error);
  const std::string msg = error_message(f);
  const std::string prefix = path.string() + ": ";
  EXPECT_EQ(msg.rfind(prefix, 0), 0u) << "message does not start with the file name: " << msg;
  EXPECT_NE(msg.find(reason), std::string::npos) << "message lacks '" << reason << "': " << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  ASSERT_FALSE(msg.empty());
  EXPECT_NE(msg.back(), '.') << msg;
  if (msg.size() > prefix.size()) {
    const char c = msg[prefix.size()];
    EXPECT_FALSE(c >= 'A' && c <= 'Z') << "reason starts upper case: " << msg;
  }
}

void expect_read_error(const fs::path& path, const std::string& reason) {
  expect_error([&] { read_surface(path); }, path, reason);
}

Eigen::MatrixXd rows(std::initializer_list<std::initializer_list<double>> r) {
  Eigen::MatrixXd M(static_cast<Eigen::Index>(r.size()), 3);
  Eigen::Index i = 0;
  for (const auto& row : r) {
    Eigen::Index k = 0;
    for (double x : row) M(i, k++) = x;
    ++i;
  }
  return M;
}

Eigen::MatrixXi irows(std::initializer_list<std::initializer_list<int>> r) {
  const Eigen::Index cols = static_cast<Eigen::Index>(r.begin()->size());
  Eigen::MatrixXi M(static_cast<Eigen::Index>(r.size()), cols);
  Eigen::Index i = 0;
  for (const auto& row : r) {
    Eigen::Index k = 0;
    for (int x : row) M(i, k++) = x;
    ++i;
  }
  return M;
}

// The unit square split in two, plus an unreferenced vertex (kept by every format but STL).
const Eigen::MatrixXd kSquareV = rows({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {5, 5, 5}});
const Eigen::MatrixXi kSquareF = irows({{0, 1, 2}, {0, 2, 3}});

void expect_square(const SurfaceMesh& m) {
  EXPECT_EQ(m.V, kSquareV);
  EXPECT_EQ(m.F, kSquareF);
}

/// Coordinates that need all 17 significant digits, tiny/huge exponents, and negative zero.
Eigen::MatrixXd awkward_vertices() {
  Eigen::MatrixXd V(6, 3);
  V << 0.1, 1.0 / 3.0, -2.0 / 7.0,  //
      1e-300, 1.7976931348623157e308, -4.9406564584124654e-324,  //
      123456789.123456789, -0.0, 3.141592653589793,  //
      std::nextafter(1.0, 2.0), std::nextafter(1.0, 0.0), 2.718281828459045,  //
      -1e-7, 6.02214076e23, 0.30000000000000004,  //
      7, 8, 9;
  return V;
}
const Eigen::MatrixXi kAwkwardF = irows({{0, 1, 2}, {2, 3, 4}, {4, 3, 0}});

// A binary little/big-endian byte builder for PLY/STL test files.
struct Bytes {
  std::string s;
  bool big = false;
  template <class T>
  Bytes& put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big != (std::endian::native == std::endian::big))
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    s.append(b, sizeof(T));
    return *this;
  }
};

std::string stl_ascii_facet(const double (&a)[3], const double (&b)[3], const double (&c)[3]) {
  std::ostringstream o;
  o.precision(17);
  o << "  facet normal 0 0 1\n    outer loop\n";
  for (const double* p : {a, b, c}) o << "      vertex " << p[0] << " " << p[1] << " " << p[2] << "\n";
  o << "    endloop\n  endfacet\n";
  return o.str();
}

std::string stl_binary(const std::vector<std::array<float, 9>>& tris, const std::string& header) {
  Bytes b;
  std::string h = header;
  h.resize(80, ' ');
  b.s = h;
  b.put<uint32_t>(static_cast<uint32_t>(tris.size()));
  for (const auto& t : tris) {
    b.put<float>(0).put<float>(0).put<float>(1);
    for (float x : t) b.put<float>(x);
    b.put<uint16_t>(0);
  }
  return b.s;
}

}  // namespace

// ---- OFF ------------------------------------------------------------------------------------------

TEST_F(MeshIoOff, ReadsTrianglesAndKeepsUnreferencedVertices) {
  expect_square(read_surface(put("a.off", "OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n5 5 5\n3 0 1 2\n3 0 2 3\n")));
}

TEST_F(MeshIoOff, CountsOnHeaderLineCommentsBlankLinesAndCrlf) {
  expect_square(read_surface(put("a.off",
                                 "# leading comment\n\nOFF 5 2 0 # counts here\n# c\n0 0 0\n\n1 0 0 # x\n1 1 0\n"
                                 "0 1 0\n5 5 5\n# faces\n3 0 1 2\n\n3 0 2 3\n")));
  expect_square(read_surface(put("b.off", "OFF\r\n5 2 0\r\n0 0 0\r\n1 0 0\r\n1 1 0\r\n0 1 0\r\n5 5 5\r\n3 0 1 2\r\n"
                                          "3 0 2 3\r\n")));
  // Edge count left out.
  expect_square(read_surface(put("c.off", "OFF\n5 2\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n5 5 5\n3 0 1 2\n3 0 2 3\n")));
}

// Headers as real files write them: the vertex count glued to the keyword (ModelNet40:
// "OFF4 4 0"), Geomview's nOFF with dimension 3, the edge count alone on its own line; and
// classic Mac OS line ends (CR only), in OFF and OBJ. Each was an error, or (CR-only OBJ) one
// vertex and "no faces".
TEST_F(MeshIoOff, HeaderVariantsOfRealFilesAndCrOnlyLines) {
  const std::string body = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n5 5 5\n3 0 1 2\n3 0 2 3\n";
  expect_square(read_surface(put("modelnet.off", "OFF5 2 0\n" + body)));
  expect_square(read_surface(put("cmodelnet.off", "COFF5 2 0\n" + body)));
  expect_square(read_surface(put("n3.off", "nOFF\n3\n5 2 0\n" + body)));
  expect_square(read_surface(put("edges.off", "OFF\n5 2\n6\n" + body)));
  expect_square(read_surface(put("split.off", "OFF\n5\n2 6\n" + body)));
  std::string cr = "OFF\n5 2 0\n" + body;
  std::replace(cr.begin(), cr.end(), '\n', '\r');
  expect_square(read_surface(put("cr.off", cr)));
  std::string obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 5 5 5\nf 1 2 3\nf 1 3 4\n";
  std::replace(obj.begin(), obj.end(), '\n', '\r');
  expect_square(read_surface(put("cr.obj", obj)));
}

TEST_F(MeshIoOff, ColoredAndNormalVariants) {
  // COFF with rgba ints, COFF with rgb floats, NOFF, CNOFF, STOFF; face colours after the indices.
  expect_square(read_surface(put("coff.off",
                                 "COFF\n5 2 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n1 1 0 0 0 255 255\n"
                                 "0 1 0 9 9 9 255\n5 5 5 1 2 3 4\n3 0 1 2 255 0 0\n3 0 2 3 0.5 0.5 0.5 1\n")));
  expect_square(read_surface(put("coff3.off",
                                 "COFF\n5 2 0\n0 0 0 .1 .2 .3\n1 0 0 .1 .2 .3\n1 1 0 .1 .2 .3\n0 1 0 .1 .2 .3\n"
                                 "5 5 5 .1 .2 .3\n3 0 1 2\n3 0 2 3\n")));
  expect_square(read_surface(put("noff.off",
                                 "NOFF\n5 2 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n1 1 0 0 0 1\n0 1 0 0 0 1\n5 5 5 1 0 0\n"
                                 "3 0 1 2\n3 0 2 3\n")));
  expect_square(read_surface(put("cnoff.off",
                                 "CNOFF\n5 2 0\n0 0 0 0 0 1 1 0 0 1\n1 0 0 0 0 1 1 0 0 1\n1 1 0 0 0 1 1 0 0 1\n"
                                 "0 1 0 0 0 1 1 0 0 1\n5 5 5 0 0 1 1 0 0 1\n3 0 1 2\n3 0 2 3\n")));
  expect_square(read_surface(put("stoff.off",
                                 "STOFF\n5 2 0\n0 0 0 0 0\n1 0 0 1 0\n1 1 0 1 1\n0 1 0 0 1\n5 5 5 0 0\n3 0 1 2\n"
                                 "3 0 2 3\n")));
}

TEST_F(MeshIoOff, HomogeneousCoordinatesAreDivided) {
  const SurfaceMesh m = read_surface(put("h.off", "4OFF\n3 1 0\n0 0 0 1\n2 0 0 2\n0 4 0 4\n3 0 1 2\n"));
  EXPECT_EQ(m.V, rows({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}));
}

TEST_F(MeshIoOff, PolygonsAreFanTriangulated) {
  const SurfaceMesh m = read_surface(
      put("p.off", "OFF\n6 2 0\n0 0 0\n1 0 0\n2 1 0\n1 2 0\n0 1 0\n9 9 9\n5 0 1 2 3 4\n4 5 0 1 2\n"));
  EXPECT_EQ(m.V.rows(), 6);
  EXPECT_EQ(m.F, irows({{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {5, 0, 1}, {5, 1, 2}}));
}

// A concave polygon is not fanned: from a corner that does not see the others the fan leaves the
// polygon, and the triangles overlap and flip (then tetrahedralize found "intersecting face pairs"
// and its repair moved the input's vertices). The L-shape below starts at such a corner in each
// format; its triangles must tile it: each turns the polygon's way, and their areas add up to its
// area, 3.
TEST_F(MeshIoOff, ConcavePolygonsAreTriangulatedInside) {
  const std::string corners = "2 0 0\n2 1 0\n1 1 0\n1 2 0\n0 2 0\n0 0 0\n";
  for (const std::string& file :
       {put("l.off", "OFF\n6 1 0\n" + corners + "6 0 1 2 3 4 5\n"),
        put("l.obj", "v " + std::string("2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nv 0 0 0\nf 1 2 3 4 5 6\n")),
        put("l.ply", "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\n"
                     "element face 1\nproperty list uchar int vertex_indices\nend_header\n" + corners + "6 0 1 2 3 4 5\n")}) {
    SCOPED_TRACE(file);
    const SurfaceMesh m = read_surface(file);
    ASSERT_EQ(m.F.rows(), 4);
    double area = 0;
    for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
      const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
      const double z = (b - a).cross(c - a).z() / 2;  // the polygon turns counter-clockwise about +z
      EXPECT_GT(z, 0) << "face " << f;
      area += z;
    }
    EXPECT_NEAR(area, 3.0, 1e-12);
  }
  // Warped concave polygons (random star-shaped ones, corners up to 0.6 off their plane): the triangles
  // must be oriented as one patch, each boundary edge once in the polygon's direction and each
  // inner edge once each way (a steep triangle came out alone reversed).
  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int seed = 0; seed < 200; ++seed) {
    SCOPED_TRACE(seed);
    const int n = 5 + seed % 5;
    // Star-shaped about the origin (sorted angles), so simple; radii and heights at random.
    std::vector<double> angles(n);
    for (double& a : angles) a = 2 * M_PI * unit(random);
    std::sort(angles.begin(), angles.end());
    std::string obj;
    for (int i = 0; i < n; ++i) {
      const double r = 0.2 + 0.8 * unit(random), z = 0.6 * (2 * unit(random) - 1);
      obj += "v " + std::to_string(r * std::cos(angles[i])) + " " + std::to_string(r * std::sin(angles[i])) + " " +
             std::to_string(z) + "\n";
    }
    obj += "f";
    for (int i = 1; i <= n; ++i) obj += " " + std::to_string(i);
    const SurfaceMesh w = read_surface(put("w.obj", obj + "\n"));
    ASSERT_EQ(w.F.rows(), n - 2);
    std::map<std::pair<int, int>, int> directed;
    for (Eigen::Index f = 0; f < w.F.rows(); ++f)
      for (int k = 0; k < 3; ++k) ++directed[{w.F(f, k), w.F(f, (k + 1) % 3)}];
    for (const auto& [edge, count] : directed) {
      const bool boundary = (edge.first + 1) % n == edge.second;
      EXPECT_EQ(count, 1) << edge.first << "->" << edge.second;
      if (!boundary) EXPECT_EQ(directed.count({edge.second, edge.first}), 1u) << edge.first << "->" << edge.second;
      EXPECT_NE((edge.second + 1) % n, edge.first) << "boundary edge reversed: " << edge.first << "->" << edge.second;
    }
  }
  // A dart (concave quad) is split along the diagonal from its reflex corner (1 here; the fan
  // from 0 took the diagonal 0-2, which lies outside, and its first triangle came out flipped).
  const SurfaceMesh dart = read_surface(put("d.off", "OFF\n4 1 0\n2 0 0\n0.5 0.5 0\n0 2 0\n0 0 0\n4 0 1 2 3\n"));
  EXPECT_EQ(dart.F, irows({{1, 2, 3}, {1, 3, 0}}));
  // A convex polygon keeps the fan from its first corner (a quad's 0-2 diagonal, as files expect).
  const SurfaceMesh q = read_surface(put("q.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n"));
  EXPECT_EQ(q.F, irows({{0, 1, 2}, {0, 2, 3}}));
}

// A convex polygon with a corner on one of its edges (a T-junction's vertex) is fanned from a
// corner whose neighbours both turn: the fan from its first corner held a zero-area triangle,
// which check then reported and the tetrahedralization had to repair. With a vertex on every edge
// of a triangle, no fan avoids one, and the split must still have none.
TEST_F(MeshIoOff, CornersOnAnEdgeGiveNoZeroAreaTriangles) {
  auto expect_tiled = [](const SurfaceMesh& m, int triangles, double area) {
    ASSERT_EQ(m.F.rows(), triangles);
    double sum = 0;
    for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
      const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
      const double z = (b - a).cross(c - a).z() / 2;
      EXPECT_GT(z, 1e-6) << "face " << f << ": " << m.F.row(f);
      sum += z;
    }
    EXPECT_NEAR(sum, area, 1e-12);
  };
  // The unit square with (1, 0.5) on its right edge, the flat corner 2: the fan from 0 is fine, but
  // starting at 1 it was (1, 2, 3), on one line.
  expect_tiled(read_surface(put("t1.off", "OFF\n5 1 0\n0 0 0\n1 0 0\n1 0.5 0\n1 1 0\n0 1 0\n5 1 2 3 4 0\n")), 3, 1.0);
  // A triangle with its first corner's neighbour on an edge.
  expect_tiled(read_surface(put("t2.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 2 0\nf 1 2 3 4\n")), 2, 2.0);
  // A vertex on every edge: every corner that turns has a flat neighbour.
  expect_tiled(read_surface(put("t3.off", "OFF\n6 1 0\n0 0 0\n1 0 0\n2 0 0\n1 1 0\n0 2 0\n0 1 0\n6 0 1 2 3 4 5\n")),
               4, 2.0);
}

TEST_F(MeshIoOff, Errors) {
  expect_read_error(put("h.off", "OFFX\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), "line 1: bad header 'OFFX'");
  expect_read_error(put("n.off", "3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), "bad header '3'");
  expect_read_error(put("nd.off", "nOFF\n4\n3 1 0\n0 0 0 0\n1 0 0 0\n0 1 0 0\n3 0 1 2\n"),
                    "line 2: unsupported OFF variant 'nOFF' (only dimension 3 is supported)");
  expect_read_error(put("nd2.off", "OFFx4 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), "line 1: bad header 'OFFx4'");
  expect_read_error(put("bin.off", "OFF BINARY\n"), "binary OFF is not supported");
  expect_read_error(put("c.off", "OFF\n3\n"), "truncated header: missing the face count");
  expect_read_error(put("c2.off", "OFF\nx 1 0\n"), "line 2: bad header: vertex count 'x' is not a valid count");
  expect_read_error(put("c3.off", "OFF\n-3 1 0\n"), "bad header: vertex count '-3'");
  expect_read_error(put("v.off", "OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n"), "file ends after 3 of the 5 declared vertices");
  expect_read_error(put("f.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
                    "file ends after 1 of the 2 declared faces");
  expect_read_error(put("tf.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n3 0 1 2\n"),
                    "line 6: face has 2 of its 3 vertex indices");
  // More faces (or anything else) than the header declares: the rest was dropped silently.
  expect_read_error(put("mf.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 1\n"),
                    "line 7: more data after the 1 faces the header declares (do its counts match the file?)");
  EXPECT_EQ(read_surface(put("tc.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 255 0 0\n\n# end\n  \n")).F.rows(), 1);
  // NUL padding and a DOS end-of-file mark are not data.
  EXPECT_EQ(read_surface(put("pad.off", std::string("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n") + std::string(7, '\0') +
                                            "\x1a"))
                .F.rows(),
            1);
  expect_read_error(put("tf2.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1"),
                    "line 6: file ends after 0 of the 1 declared faces");
  expect_read_error(put("tv2.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1"),
                    "line 5: file ends after 2 of the 3 declared vertices");
  expect_read_error(put("tv.off", "OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n"),
                    "line 4: vertex has 2 coordinates (expected 3)");
  expect_read_error(put("i.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n"),
                    "line 6: face refers to vertex 5, but the file has 3 vertices");
  expect_read_error(put("neg.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n"),
                    "line 6: face refers to vertex -1, but the file has 3 vertices");
  expect_read_error(put("nan.off", "OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n"),
                    "line 4: non-finite vertex coordinate 'nan'");
  expect_read_error(put("inf.off", "OFF\n3 1 0\n0 0 0\n1 0 -inf\n0 1 0\n3 0 1 2\n"),
                    "line 4: non-finite vertex coordinate '-inf'");
  expect_read_error(put("big.off", "OFF\n3 1 0\n0 0 0\n1 0 1e999\n0 1 0\n3 0 1 2\n"), "non-finite vertex coordinate");
  expect_read_error(put("bad.off", "OFF\n3 1 0\n0 0 0\n1 0 1.2.3\n0 1 0\n3 0 1 2\n"),
                    "line 4: bad vertex coordinate '1.2.3'");
  expect_read_error(put("two.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n"),
                    "line 6: face has 2 vertices (at least 3 needed)");
  expect_read_error(put("zero.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n"), "the file has no faces");
  expect_read_error(put("bi.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 x\n"), "line 6: bad face vertex index 'x'");
}

// ---- OBJ ------------------------------------------------------------------------------------------

TEST_F(MeshIoObj, ReadsTrianglesAndKeepsUnreferencedVertices) {
  expect_square(read_surface(put("a.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 5 5 5\nf 1 2 3\nf 1 3 4\n")));
}

TEST_F(MeshIoObj, IndexFormsAndIgnoredStatements) {
  expect_square(read_surface(put("a.obj",
                                 "# exported\r\nmtllib a.mtl\r\no square\r\ng group1\r\ns off\r\nusemtl red\r\n"
                                 "v 0 0 0\r\nv 1 0 0 1.0\r\nv\t1\t1\t0\r\nv 0 1 0\r\nv 5 5 5\r\n"
                                 "vt 0 0\r\nvt 1 0\r\nvt 1 1\r\nvn 0 0 1\r\nvp 0.5\r\nl 1 2\r\np 3\r\n"
                                 "f 1/1/1 2/2/1 3/3/1\r\n"
                                 "f 1//1\t3//1  4//1 # comment\r\n")));
  expect_square(read_surface(put("b.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 5 5 5\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n")));
}

TEST_F(MeshIoObj, NegativeIndicesAreRelative) {
  const SurfaceMesh m = read_surface(
      put("n.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf -3 -2 -1\nv 0 1 0\nf -4/-1/-1 -2 -1\nv 5 5 5\n"));
  EXPECT_EQ(m.V, kSquareV);
  EXPECT_EQ(m.F, kSquareF);
}

TEST_F(MeshIoObj, PolygonsAreFanTriangulated) {
  const SurfaceMesh m = read_surface(put("p.obj", "v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4 5\n"));
  EXPECT_EQ(m.F, irows({{0, 1, 2}, {0, 2, 3}, {0, 3, 4}}));
}

// A backslash that ends a line continues the statement on the next one (OBJ spec); it was read
// as a face index ("bad face vertex index '\\'").
TEST_F(MeshIoObj, BackslashContinuesALine) {
  const SurfaceMesh m = read_surface(
      put("c.obj", "v 0 0 0\nv 1 0 \\\n 0\nv 1 1 0\nv 0 1 0\nv 5 5 5\nf 1 2\\\n 3\nf 1 3 \\  \r\n\\\n 4\n"));
  expect_square(m);
  expect_read_error(put("mid.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 \\ 2 3\n"), "line 4: bad face vertex index '\\'");
}

// A UTF-8 byte-order mark (Windows editors) is not part of the first token: OBJ lost its first
// vertex to it and shifted every face, OFF and PLY refused their header.
TEST_F(MeshIoObj, Utf8ByteOrderMarkIsSkipped) {
  const std::string bom = "\xEF\xBB\xBF";
  expect_square(read_surface(put("b.obj", bom + "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 5 5 5\nf 1 2 3\nf 1 3 4\n")));
  expect_square(read_surface(put("b.off", bom + "OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n5 5 5\n3 0 1 2\n3 0 2 3\n")));
  const SurfaceMesh p = read_surface(put("b.ply", bom + "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                                        "property float y\nproperty float z\nelement face 1\n"
                                                        "property list uchar int vertex_indices\nend_header\n"
                                                        "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"));
  EXPECT_EQ(p.F, irows({{0, 1, 2}}));
  // An ASCII STL saved as UTF-8 was taken for binary ("declares 1818521189 triangles").
  const SurfaceMesh s = read_surface(put("b.stl", bom + "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                                                        "vertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid x\n"));
  EXPECT_EQ(s.F, irows({{0, 1, 2}}));
}

TEST_F(MeshIoObj, FacesMayPrecedeTheirVertices) {
  const SurfaceMesh m = read_surface(put("late.obj", "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"));
  EXPECT_EQ(m.F, irows({{0, 1, 2}}));
}

TEST_F(MeshIoObj, Errors) {
  // n + 1 (CGAL 5.5's reader lets this one through).
  expect_read_error(put("i.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n"),
                    "line 5: face refers to vertex 4, but the file has 3 vertices");
  expect_read_error(put("z.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"), "line 4: face vertex index 0 is invalid");
  expect_read_error(put("r.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n"),
                    "line 4: face refers to relative vertex -4, but only 3 vertices precede it");
  expect_read_error(put("nan.obj", "v 0 0 0\nv 1 NaN 0\nv 0 1 0\nf 1 2 3\n"), "line 2: non-finite vertex coordinate 'NaN'");
  expect_read_error(put("inf.obj", "v 0 0 0\nv 1 0 0\nv inf 1 0\nf 1 2 3\n"), "line 3: non-finite vertex coordinate");
  expect_read_error(put("two.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n"), "line 4: face has 2 vertices (at least 3 needed)");
  expect_read_error(put("bad.obj", "v 0 0 0\nv 1 zero 0\nv 0 1 0\nf 1 2 3\n"), "line 2: bad vertex coordinate 'zero'");
  expect_read_error(put("short.obj", "v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n"), "line 2: vertex has 2 coordinates");
  expect_read_error(put("bi.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 a/1\n"), "line 4: bad face vertex index 'a/1'");
  // Texture and normal indices must be indices too (only the vertex index was checked).
  for (const std::string corner : {"3/x/y", "3/", "3//", "3/1/", "3/1/2/4", "3//x"})
    expect_read_error(put("vt.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 " + corner + "\n"),
                      "line 4: bad face vertex '" + corner + "' (expected v, v/vt, v//vn or v/vt/vn)");
  expect_read_error(put("nof.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"), "the file has no faces");
  expect_read_error(put("nov.obj", "# nothing\ng x\n"), "the file has no vertices");
  // Truncated in the middle of a face line.
  expect_read_error(put("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1"), "line 4: face has 1 vertices");
}

// ---- PLY ------------------------------------------------------------------------------------------

namespace {
const char* kPlyAsciiSquare =
    "ply\n"
    "format ascii 1.0\n"
    "comment made by hand\n"
    "obj_info nothing\n"
    "element vertex 5\n"
    "property float x\n"
    "property double y\n"
    "property float z\n"
    "property uchar red\n"
    "property list uchar float extra\n"
    "property float nx\n"
    "element face 2\n"
    "property uchar flags\n"
    "property list uchar int vertex_indices\n"
    "property float quality\n"
    "element edge 1\n"
    "property int vertex1\n"
    "property int vertex2\n"
    "end_header\n"
    "0 0 0 255 2 0.5 0.5 1\n"
    "1 0 0 255 0 1\n"
    "1 1 0 255 1 7 1\n"
    "0 1 0 0 0 1\n"
    "5 5 5 1 3 1 2 3 0\n"
    "1 3 0 1 2 0.5\n"
    "1 3 0 2 3\n0.5\n"  // ASCII items need not be one per line
    "0 1\n";
}  // namespace

TEST_F(MeshIoPly, AsciiSkipsOtherPropertiesAndElements) {
  const std::string s = kPlyAsciiSquare;
  expect_square(read_surface(put("a.ply", s)));
  // Same with \r\n line ends and 'vertex_index'.
  std::string crlf;
  for (char c : s) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  const std::size_t at = crlf.find("vertex_indices");
  crlf.replace(at, 14, "vertex_index");
  expect_square(read_surface(put("b.ply", crlf)));
}

TEST_F(MeshIoPly, AnyListCountAndIndexTypes) {
  for (const char* types : {"uchar ushort", "char short", "ushort uint", "uint int", "uint8 uint8", "int16 int32",
                            "uchar uint32", "int int"}) {
    const std::string s = std::string("ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
                                      "property float z\nelement face 2\nproperty list ") +
                          types +
                          " vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n5 5 5\n3 0 1 2\n3 0 2 3\n";
    SCOPED_TRACE(types);
    expect_square(read_surface(put("t.ply", s)));
  }
}

TEST_F(MeshIoPly, FacesBeforeVerticesAndPolygons) {
  const SurfaceMesh m = read_surface(put("f.ply",
                                         "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
                                         "element vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
                                         "end_header\n5 0 1 2 3 4\n0 0 0\n1 0 0\n2 1 0\n1 2 0\n0 1 0\n"));
  EXPECT_EQ(m.V.rows(), 5);
  EXPECT_EQ(m.F, irows({{0, 1, 2}, {0, 2, 3}, {0, 3, 4}}));
}

namespace {
/// Binary PLY of the square with mixed property types in the given byte order.
std::string binary_ply_square(bool big, bool double_coords) {
  Bytes b;
  b.big = big;
  const char* xt = double_coords ? "double" : "float";
  b.s = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
        " 1.0\ncomment mixed types\nelement vertex 5\nproperty short id\nproperty " + xt + " x\nproperty " + xt +
        " y\nproperty " + xt +
        " z\nproperty list ushort double weights\nproperty uchar alpha\nelement face 2\n"
        "property list uint ushort vertex_indices\nproperty int8 flag\nelement material 2\nproperty double shine\n"
        "property list uchar uchar name\nend_header\n";
  for (int i = 0; i < 5; ++i) {
    b.put<int16_t>(static_cast<int16_t>(-i));
    for (int k = 0; k < 3; ++k) {
      if (double_coords) b.put<double>(kSquareV(i, k));
      else b.put<float>(static_cast<float>(kSquareV(i, k)));
    }
    b.put<uint16_t>(static_cast<uint16_t>(i % 3));
    for (int j = 0; j < i % 3; ++j) b.put<double>(0.25 * j);
    b.put<uint8_t>(200);
  }
  for (int f = 0; f < 2; ++f) {
    b.put<uint32_t>(3);
    for (int k = 0; k < 3; ++k) b.put<uint16_t>(static_cast<uint16_t>(kSquareF(f, k)));
    b.put<int8_t>(-1);
  }
  for (int m = 0; m < 2; ++m) {
    b.put<double>(0.5);
    b.put<uint8_t>(2).put<uint8_t>('h').put<uint8_t>('i');
  }
  return b.s;
}
}  // namespace

TEST_F(MeshIoPly, BinaryLittleAndBigEndian) {
  expect_square(read_surface(put("le.ply", binary_ply_square(false, false))));
  expect_square(read_surface(put("be.ply", binary_ply_square(true, false))));
  expect_square(read_surface(put("le_d.ply", binary_ply_square(false, true))));
  expect_square(read_surface(put("be_d.ply", binary_ply_square(true, true))));
}

TEST_F(MeshIoPly, Errors) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                           "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  expect_read_error(put("sig.ply", "plx\nformat ascii 1.0\nend_header\n"), "line 1: bad header (expected 'ply'");
  // Counts that do not match the data: more faces than declared (read as an "open surface"), or
  // a vertex line with more values than properties (blamed on the next line as a bad face).
  expect_read_error(put("more.ply", head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 1\n"),
                    "data after the declared elements (3 vertices, 1 faces): do the header's counts match the file?");
  expect_read_error(put("cols.ply", head + "0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1 2\n"),
                    "line 10: 'vertex' element 0 has more values than its 3 declared properties");
  EXPECT_EQ(read_surface(put("ok.ply", head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n\n")).F.rows(), 1);
  expect_read_error(put("fmt.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n"),
                    "line 2: bad header: unknown PLY format 'binary_middle_endian'");
  expect_read_error(put("type.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float128 x\nend_header\n"),
                    "line 4: bad header: unknown property type 'float128'");
  expect_read_error(put("noend.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"),
                    "truncated file: the header has no 'end_header' line");
  expect_read_error(put("noidx.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                     "property float z\nelement face 1\nproperty list uchar int verts\nend_header\n"),
                    "element 'face' has no 'vertex_indices' list property");
  expect_read_error(put("noz.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                   "element face 1\nproperty list uchar int vertex_indices\nend_header\n"),
                    "element 'vertex' lacks an x, y or z property");
  // An element without properties takes no bytes, whatever its count.
  std::string huge = head;
  huge.replace(huge.find("end_header"), 10, "element nothing 999999999999\nend_header");
  EXPECT_EQ(read_surface(put("huge.ply", huge + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")).F, irows({{0, 1, 2}}));
  expect_read_error(put("fewv.ply", head + "0 0 0\n1 0 0\n"),
                    "truncated file: the data ends after 2 of the 3 declared 'vertex' elements");
  expect_read_error(put("fewf.ply", head + "0 0 0\n1 0 0\n0 1 0\n"),
                    "truncated file: the data ends after 0 of the 1 declared 'face' elements");
  expect_read_error(put("oob.ply", head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"),
                    "line 13: face 0 refers to vertex 3, but the file has 3 vertices");
  expect_read_error(put("neg.ply", head + "0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n"),
                    "line 13: face 0 refers to vertex -1, which is not a valid index");
  expect_read_error(put("two.ply", head + "0 0 0\n1 0 0\n0 1 0\n2 0 1\n"),
                    "line 13: face 0 has 2 vertices (at least 3 needed)");
  expect_read_error(put("nan.ply", head + "0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n"),
                    "line 11: vertex 1 has a non-finite coordinate");
  expect_read_error(put("tok.ply", head + "0 0 0\n1 q 0\n0 1 0\n3 0 1 2\n"),
                    "line 11: bad value 'q' for property 'y' of element 'vertex'");
  // Binary: truncated, and a NaN coordinate.
  std::string bin = binary_ply_square(false, false);
  expect_read_error(put("tb.ply", bin.substr(0, bin.size() - 30)), "truncated file: the data ends after");
  // A line break or NUL padding after the binary data is not data; another record is.
  expect_square(read_surface(put("bnl.ply", bin + "\n")));
  expect_square(read_surface(put("bpad.ply", bin + std::string(8, '\0'))));
  expect_read_error(put("bmore.ply", bin + std::string("\x03\x01\x02", 3)), "data after the declared elements");
  EXPECT_EQ(read_surface(put("asciiz.ply", head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n\x1a")).F.rows(), 1);
  Bytes b;
  b.s = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  b.put<float>(0).put<float>(0).put<float>(0).put<float>(1).put<float>(std::numeric_limits<float>::quiet_NaN());
  b.put<float>(0).put<float>(0).put<float>(1).put<float>(0);
  b.put<uint8_t>(3).put<int32_t>(0).put<int32_t>(1).put<int32_t>(2);
  expect_read_error(put("bnan.ply", b.s), "vertex 1 has a non-finite coordinate");
}

// ---- STL ------------------------------------------------------------------------------------------

TEST_F(MeshIoStl, AsciiMergesDuplicatesInFirstSeenOrder) {
  const double a[3] = {0, 0, 0}, b[3] = {1, 0, 0}, c[3] = {1, 1, 0}, d[3] = {0, 1, 0};
  const std::string s = "solid square with a long name\n" + stl_ascii_facet(c, a, b) + stl_ascii_facet(a, c, d) +
                        "endsolid square with a long name\n";
  const SurfaceMesh m = read_surface(put("a.stl", s));
  EXPECT_EQ(m.V, rows({{1, 1, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}}));
  EXPECT_EQ(m.F, irows({{0, 1, 2}, {1, 0, 3}}));
  // Two solids in one file, CRLF.
  std::string two = "solid a\r\n" + stl_ascii_facet(c, a, b) + "endsolid a\r\nsolid b\r\n" +
                    stl_ascii_facet(a, c, d) + "endsolid b\r\n";
  EXPECT_EQ(read_surface(put("two.stl", two)).F, m.F);
}

TEST_F(MeshIoStl, MergingIsExact) {
  const double a[3] = {0, 0, 0}, b[3] = {1, 0, 0}, c[3] = {0, 1, 0};
  const double b2[3] = {std::nextafter(1.0, 2.0), 0, 0}, a2[3] = {-0.0, 0, 0};
  const SurfaceMesh m = read_surface(put("e.stl", "solid\n" + stl_ascii_facet(a, b, c) +
                                                      stl_ascii_facet(a2, b2, c) + "endsolid\n"));
  // -0 is the same point as 0; 1 + ulp is a different point.
  EXPECT_EQ(m.V.rows(), 4);
  EXPECT_EQ(m.F, irows({{0, 1, 2}, {0, 3, 2}}));
}

TEST_F(MeshIoStl, BinaryEvenWhenHeaderStartsWithSolid) {
  const std::vector<std::array<float, 9>> tris = {{1, 1, 0, 0, 0, 0, 1, 0, 0}, {0, 0, 0, 1, 1, 0, 0, 1, 0}};
  for (const std::string header : {"solid exported by a CAD tool", "binary", ""}) {
    SCOPED_TRACE(header);
    const SurfaceMesh m = read_surface(put("b.stl", stl_binary(tris, header)));
    EXPECT_EQ(m.V, rows({{1, 1, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}}));
    EXPECT_EQ(m.F, irows({{0, 1, 2}, {1, 0, 3}}));
    // With padding after the last record it was read as ASCII and refused ("no 'endsolid' line").
    const SurfaceMesh padded = read_surface(put("p.stl", stl_binary(tris, header) + std::string(2, '\0')));
    EXPECT_EQ(padded.V, m.V);
    EXPECT_EQ(padded.F, m.F);
  }
}

// A binary triangle count that disagrees with the records is an error that says so (a count of 3
// for 4 records read 3 and blamed the surface, "open surface"; a count of 0 said "no vertices"),
// zero padding is not; a truncated binary file with a "solid" header gets the binary error, not
// the ASCII reader's; an ASCII file may end in DOS ^Z or NUL padding.
TEST_F(MeshIoStl, CountsTruncationAndPaddingOfRealFiles) {
  const std::vector<std::array<float, 9>> tris = {
      {0, 0, 0, 0, 1, 0, 1, 0, 0}, {0, 0, 0, 1, 0, 0, 0, 0, 1}, {0, 0, 0, 0, 0, 1, 0, 1, 0}, {1, 0, 0, 0, 1, 0, 0, 0, 1}};
  for (const std::string header : {"binary", "solid x"}) {
    SCOPED_TRACE(header);
    std::string wrong = stl_binary(tris, header);
    wrong[80] = 3;  // declares 3 of the 4 records
    expect_read_error(put("w.stl", wrong),
                      "the binary STL header declares 3 triangles (234 bytes), but the file has 284 bytes, 4 records' "
                      "worth (a wrong triangle count?)");
    wrong[80] = 0;
    expect_read_error(put("w0.stl", wrong), "declares 0 triangles");
    EXPECT_EQ(read_surface(put("z.stl", stl_binary(tris, header) + std::string(100, '\0'))).F.rows(), 4);
  }
  expect_read_error(put("cut.stl", stl_binary(tris, "solid exported by foo").substr(0, 200)),
                    "truncated file: the binary STL header declares 4 triangles (284 bytes), but the file has 200 bytes");
  std::string ascii = "solid t\n";
  for (const auto& t : tris) {
    ascii += "facet normal 0 0 0\nouter loop\n";
    for (int c = 0; c < 3; ++c) ascii += fmt::format("vertex {} {} {}\n", t[3 * c], t[3 * c + 1], t[3 * c + 2]);
    ascii += "endloop\nendfacet\n";
  }
  ascii += "endsolid t\n";
  EXPECT_EQ(read_surface(put("ctrlz.stl", ascii + "\x1a")).F.rows(), 4);
  EXPECT_EQ(read_surface(put("nul.stl", ascii + std::string(3, '\0'))).F.rows(), 4);
}

// ASCII keywords in upper case (some exporters) read like lower case; an "SOLID" file was taken
// for binary and refused with a header that "declares 824211557 triangles".
TEST_F(MeshIoStl, AsciiKeywordsInAnyCase) {
  const SurfaceMesh m = read_surface(put("u.stl",
                                         "SOLID part\nFACET NORMAL 0 0 1\nOUTER LOOP\nVERTEX 0 0 0\nVERTEX 1 0 0\n"
                                         "VERTEX 0 1 0\nENDLOOP\nENDFACET\nEndSolid part\n"));
  EXPECT_EQ(m.V, rows({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}));
  EXPECT_EQ(m.F, irows({{0, 1, 2}}));
}

TEST_F(MeshIoStl, Errors) {
  const std::vector<std::array<float, 9>> tris = {{1, 1, 0, 0, 0, 0, 1, 0, 0}, {0, 0, 0, 1, 1, 0, 0, 1, 0}};
  const std::string bin = stl_binary(tris, "binary");
  expect_read_error(put("tb.stl", bin.substr(0, bin.size() - 10)),
                    "truncated file: the binary STL header declares 2 triangles (184 bytes), but the file has 174 bytes");
  expect_read_error(put("short.stl", "binary header"), "too short for a binary STL header");
  const std::vector<std::array<float, 9>> bad = {{1, 1, 0, 0, std::numeric_limits<float>::infinity(), 0, 1, 0, 0}};
  expect_read_error(put("inf.stl", stl_binary(bad, "x")), "triangle 0 has a non-finite vertex coordinate");
  const double a[3] = {0, 0, 0}, b[3] = {1, 0, 0}, c[3] = {0, 1, 0};
  expect_read_error(put("ta.stl", "solid x\n" + stl_ascii_facet(a, b, c)), "truncated file: it ends inside a solid");
  std::string cut = "solid x\n" + stl_ascii_facet(a, b, c);
  expect_read_error(put("tc.stl", cut.substr(0, cut.size() - 30)), "truncated file");
  expect_read_error(put("nan.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\n"
                                   "vertex 0 1 0\nendloop\nendfacet\nendsolid x\n"),
                    "line 5: non-finite vertex coordinate 'nan'");
  expect_read_error(put("two.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                                   "endloop\nendfacet\nendsolid x\n"),
                    "line 6: facet has 2 vertices (at least 3 needed)");
  expect_read_error(put("kw.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertx 1 0 0\n"),
                    "line 5: expected 'vertex' or 'endloop', got 'vertx'");
  expect_read_error(put("empty_bin.stl", stl_binary({}, "binary")), "the file has no vertices");
}

// ---- round trips of every writer ------------------------------------------------------------------

TEST_F(MeshIoRoundTrip, TextAndBinaryFormatsAreExact) {
  const Eigen::MatrixXd V = awkward_vertices();
  for (const std::string name : {"m.off", "m.obj", "m.ply", "m.OFF", "m.off.gz", "m.obj.xz", "m.ply.gz", "m.ply.xz"}) {
    SCOPED_TRACE(name);
    const fs::path p = dir_ / name;
    write_surface(p, V, kAwkwardF);
    const SurfaceMesh m = read_surface(p);
    ASSERT_EQ(m.V.rows(), V.rows());  // vertex 5 is unreferenced and kept
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(m.V(i, k), V(i, k)) << i << "," << k;
        EXPECT_EQ(std::signbit(m.V(i, k)), std::signbit(V(i, k))) << i << "," << k;
      }
    EXPECT_EQ(m.F, kAwkwardF);
  }
}

TEST_F(MeshIoRoundTrip, StlKeepsFloatPrecisionAndReferencedVertices) {
  Eigen::MatrixXd V = awkward_vertices();
  V(1, 1) = 1e30;  // keep within float range
  V(1, 2) = -1e-30;
  for (const std::string name : {"m.stl", "m.stl.xz", "m.stl.gz"}) {
    SCOPED_TRACE(name);
    const fs::path p = dir_ / name;
    write_surface(p, V, kAwkwardF);
    const std::string bytes = read_file_bytes(p);
    EXPECT_EQ(bytes.size(), 84u + 50u * 3u);
    EXPECT_NE(bytes.rfind("solid", 0), 0u);  // binary header must not look like ASCII
    const SurfaceMesh m = read_surface(p);
    ASSERT_EQ(m.V.rows(), 5);  // vertex 5 is unreferenced: STL cannot store it
    for (Eigen::Index i = 0; i < 5; ++i)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(m.V(i, k), static_cast<double>(static_cast<float>(V(i, k))));
    EXPECT_EQ(m.F, kAwkwardF);  // first-seen order equals the original order here
  }
}

// STL stores floats: a coordinate beyond their range was written as infinity, a file no reader
// takes back. It is refused, and nothing is written.
TEST_F(MeshIoRoundTrip, StlRefusesCoordinatesBeyondFloatRange) {
  Eigen::MatrixXd V(4, 3);
  V << 0, 0, 0, 1e39, 0, 0, 0, 1e39, 0, 0, 0, 1e39;
  Eigen::MatrixXi F(4, 3);
  F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  const fs::path p = dir_ / "big.stl";
  expect_error([&] { write_surface(p, V, F); }, p, "STL stores 32-bit floats, and a coordinate of 1e+39 is beyond");
  EXPECT_FALSE(fs::exists(p));
  write_surface(dir_ / "big.off", V, F);  // OFF keeps doubles
  EXPECT_EQ(read_surface(dir_ / "big.off").V, V);
}

TEST_F(MeshIoRoundTrip, TextWritersUseRoundTripPrecision) {
  Eigen::MatrixXd V(3, 3);
  V << 0.1, 1.0 / 3.0, 2, 0, 1, 0, 0, 0, 1;
  write_surface(dir_ / "p.off", V, irows({{0, 1, 2}}));
  const std::string text = read_file_bytes(dir_ / "p.off");
  EXPECT_NE(text.find("0.1 0.3333333333333333 2\n"), std::string::npos) << text;
}

TEST_F(MeshIoRoundTrip, WriterRejectsBadInputAndLeavesNothing) {
  const fs::path p = dir_ / "bad.off";
  expect_error([&] { write_surface(p, kSquareV, irows({{0, 1, 5}})); }, p,
               "cannot write: face 0 refers to vertex 5, but the mesh has 5 vertices");
  Eigen::MatrixXd V = kSquareV;
  V(2, 1) = std::nan("");
  expect_error([&] { write_surface(p, V, kSquareF); }, p, "cannot write: vertex 2 has a non-finite coordinate");
  expect_error([&] { write_surface(dir_ / "x.xyz", kSquareV, kSquareF); }, dir_ / "x.xyz",
               "unsupported mesh format '.xyz'");
  EXPECT_TRUE(entries().empty());
}

// ---- compression ----------------------------------------------------------------------------------

TEST_F(MeshIoCompression, GzAndXzRoundTripBytes) {
  std::string bytes;
  for (int i = 0; i < 100000; ++i) bytes += static_cast<char>((i * 7919) % 251);
  bytes += std::string("\0\0binary\xff", 10);
  for (const std::string name : {"b.gz", "b.xz", "b.GZ", "b.bin"}) {
    SCOPED_TRACE(name);
    write_file_atomic(dir_ / name, bytes);
    EXPECT_EQ(read_file_bytes(dir_ / name), bytes);
  }
  // On disk: gzip and xz magic numbers, and actually compressed.
  std::ifstream gz(dir_ / "b.gz", std::ios::binary), xz(dir_ / "b.xz", std::ios::binary);
  std::string g((std::istreambuf_iterator<char>(gz)), {}), x((std::istreambuf_iterator<char>(xz)), {});
  EXPECT_EQ(g.substr(0, 2), "\x1f\x8b");
  EXPECT_EQ(x.substr(0, 6), std::string("\xfd" "7zXZ\0", 6));
  EXPECT_LT(g.size(), bytes.size());
  EXPECT_LT(x.size(), bytes.size());
  // Empty content compresses and decompresses too.
  write_file_atomic(dir_ / "e.xz", "");
  EXPECT_EQ(read_file_bytes(dir_ / "e.xz"), "");
  write_file_atomic(dir_ / "e.gz", "");
  EXPECT_EQ(read_file_bytes(dir_ / "e.gz"), "");
}

// zlib counts in 32 bits, so gzip and gunzip feed it bounded chunks (1 GiB); with chunks of a few
// bytes the same loops must still give the bytes back, across member boundaries, and still tell a
// truncated stream from a whole one. (Before, a 4 GiB+ input was silently compressed short.)
TEST(GzipChunks, SmallChunksRoundTripAndTruncationIsStillFound) {
  std::string bytes;
  for (int i = 0; i < 50000; ++i) bytes += static_cast<char>((i * 7919 + i / 97) % 251);
  for (const std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{4096}, std::size_t{1} << 30}) {
    SCOPED_TRACE(chunk);
    const std::string gz = unfold::io::detail::gzip(bytes, "x.gz", chunk);
    EXPECT_EQ(gz, unfold::io::detail::gzip(bytes, "x.gz"));  // the chunking does not change the stream
    EXPECT_EQ(unfold::io::detail::gunzip(gz, "x.gz", chunk), bytes);
    EXPECT_EQ(unfold::io::detail::gunzip(gz + unfold::io::detail::gzip("tail", "y.gz", chunk), "x.gz", chunk), bytes + "tail");
    EXPECT_EQ(unfold::io::detail::gunzip(gz + std::string(5, '\0'), "x.gz", chunk), bytes);  // zero padding
    try {
      unfold::io::detail::gunzip(gz.substr(0, gz.size() - 9), "x.gz", chunk);
      ADD_FAILURE() << "a truncated stream was accepted";
    } catch (const unfold::Error& e) {
      EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(unfold::io::detail::gunzip(unfold::io::detail::gzip("", "e.gz", 3), "e.gz", 3), "");
}

TEST_F(MeshIoCompression, ConcatenatedStreams) {
  write_file_atomic(dir_ / "a.gz", "hello ");
  write_file_atomic(dir_ / "b.gz", "world");
  write_file_atomic(dir_ / "a.xz", "hello ");
  write_file_atomic(dir_ / "b.xz", "world");
  for (const std::string ext : {".gz", ".xz"}) {
    std::string both;
    for (const char* f : {"a", "b"}) {
      std::ifstream in(dir_ / (f + ext), std::ios::binary);
      both.append((std::istreambuf_iterator<char>(in)), {});
    }
    EXPECT_EQ(read_file_bytes(put("ab" + ext, both)), "hello world") << ext;
  }
}

TEST_F(MeshIoCompression, CompressedMeshesReadTransparently) {
  write_surface(dir_ / "s.off.xz", kSquareV, kSquareF);
  write_surface(dir_ / "s.obj.gz", kSquareV, kSquareF);
  expect_square(read_surface(dir_ / "s.off.xz"));
  expect_square(read_surface(dir_ / "s.obj.gz"));
  EXPECT_EQ(read_file_bytes(dir_ / "s.off.xz").substr(0, 4), "OFF\n");
}

TEST_F(MeshIoCompression, CorruptAndTruncatedData) {
  const std::string text(20000, 'a');
  write_file_atomic(dir_ / "ok.gz", text + "OFF");
  write_file_atomic(dir_ / "ok.xz", text + "OFF");
  auto raw = [&](const char* f) {
    std::ifstream in(dir_ / f, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), {});
  };
  const std::string gz = raw("ok.gz"), xz = raw("ok.xz");
  std::string gz_flip = gz, xz_flip = xz;
  gz_flip[gz.size() / 2] ^= 0x55;
  gz_flip[gz.size() - 6] ^= 0x55;  // CRC / length trailer
  xz_flip[xz.size() / 2] ^= 0x55;
  const std::pair<std::string, std::string> cases[] = {
      {"flip.off.gz", gz_flip},          {"cut.off.gz", gz.substr(0, gz.size() / 2)},
      {"notgz.off.gz", "OFF\n3 1 0\n"},  {"empty.off.gz", ""},
      {"flip.off.xz", xz_flip},          {"cut.off.xz", xz.substr(0, xz.size() / 2)},
      {"notxz.off.xz", "OFF\n3 1 0\n"},  {"empty.off.xz", ""}};
  for (const auto& [name, bytes] : cases) {
    SCOPED_TRACE(name);
    const fs::path p = put(name, bytes);
    // An uncompressed file named .gz is said to be that, not in zlib's words ("incorrect header check").
    const std::string what = name == "notgz.off.gz" ? "not gzip data (the file does not start with a gzip or zlib header)"
                             : name.ends_with(".gz") ? "corrupt gzip data"
                                                     : "corrupt xz data";
    expect_error([&] { read_file_bytes(p); }, p, what);
    expect_read_error(p, what);
  }
  const fs::path p = put("cut2.off.xz", xz.substr(0, xz.size() - 4));
  expect_read_error(p, "corrupt xz data");
  const fs::path q = put("cut3.off.gz", gz.substr(0, gz.size() - 4));
  expect_read_error(q, "corrupt gzip data (truncated file)");
  // Text after a whole stream is named as such, not as "incorrect header check".
  expect_read_error(put("trail.off.gz", gz + "garbage\n"),
                    "corrupt gzip data (bytes after the end of the compressed stream are not gzip data)");
}

// ---- atomic writing -------------------------------------------------------------------------------

TEST_F(MeshIoAtomic, ReplacesExistingFileAndLeavesNoTempFiles) {
  const fs::path p = put("a.off", "old content");
  write_surface(p, kSquareV, kSquareF);
  expect_square(read_surface(p));
  write_file_atomic(dir_ / "b.txt.xz", "x");
  EXPECT_EQ(entries(), (std::vector<std::string>{"a.off", "b.txt.xz"}));
}

// A replaced file keeps its permissions: the temp file was created 0666 minus the umask, so a
// private file (0600) became readable by all through the rename.
TEST_F(MeshIoAtomic, ReplacedFileKeepsItsPermissions) {
  const fs::path p = put("private.off", "old");
  fs::permissions(p, fs::perms::owner_read | fs::perms::owner_write);
  write_surface(p, kSquareV, kSquareF);
  expect_square(read_surface(p));
  EXPECT_EQ(fs::status(p).permissions() & fs::perms::mask, fs::perms::owner_read | fs::perms::owner_write);
  fs::permissions(p, fs::perms::owner_all | fs::perms::group_read);  // odd bits come along too
  write_surface(p, kSquareV, kSquareF);
  EXPECT_EQ(fs::status(p).permissions() & fs::perms::mask, fs::perms::owner_all | fs::perms::group_read);
}

// A name the file system takes (up to 255 bytes) is written, its temp file's name cut to fit; a
// longer one fails the check before the work. The 244-byte name below passed the check and failed
// at the rename, after the whole solve.
TEST_F(MeshIoAtomic, LongFileNamesAreWrittenOrRefusedUpFront) {
  const fs::path ok = dir_ / (std::string(251, 'a') + ".off");
  check_output_path(ok);
  write_surface(ok, kSquareV, kSquareF);
  expect_square(read_surface(ok));
  EXPECT_EQ(entries(), (std::vector<std::string>{ok.filename().string()}));
  const fs::path too_long = dir_ / (std::string(252, 'b') + ".off");
  try {
    check_output_path(too_long);
    ADD_FAILURE() << "a 256-byte file name passed the check";
  } catch (const unfold::Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot create file (file name too long)"), std::string::npos) << e.what();
  }
}

TEST_F(MeshIoAtomic, FailureLeavesNoPartialOutput) {
  // Missing folder: nothing created.
  const fs::path missing = dir_ / "no_such_dir" / "a.off";
  expect_error([&] { write_surface(missing, kSquareV, kSquareF); }, missing, "cannot create file");
  // The target is a directory, so the final rename fails after the temp file was written: the
  // temp file must be removed again and the directory untouched.
  fs::create_directory(dir_ / "d.off");
  expect_error([&] { write_surface(dir_ / "d.off", kSquareV, kSquareF); }, dir_ / "d.off", "cannot create file");
  EXPECT_EQ(entries(), (std::vector<std::string>{"d.off"}));
  EXPECT_TRUE(fs::is_empty(dir_ / "d.off"));
  // A rejected mesh leaves an existing file as it was.
  const fs::path keep = put("keep.off", "old");
  EXPECT_THROW(write_surface(keep, kSquareV, irows({{0, 1, 9}})), unfold::Error);
  EXPECT_EQ(read_file_bytes(keep), "old");
  // TetGen pair: if the .ele cannot be placed, the .node is not written either.
  TetMesh t;
  t.V = rows({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}});
  t.T = irows({{0, 1, 2, 3}});
  fs::create_directory(dir_ / "pair.ele");
  EXPECT_THROW(write_tet_mesh(dir_ / "pair.node", t), unfold::Error);
  EXPECT_EQ(entries(), (std::vector<std::string>{"d.off", "keep.off", "pair.ele"}));
}

// Several files at once: when a later one fails (here the write into /dev/full, a special file
// written last), the files already renamed into place get their old content back and new ones
// are removed. Before, a replaced file kept its new content beside the others' old ones.
TEST_F(MeshIoAtomic, SeveralFilesAreAllWrittenOrAllKeptAsTheyWere) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this machine";
  const fs::path a = put("a.txt", "old a"), b = put("b.txt.gz", "");
  write_file_atomic(b, "old b");
  fs::create_hard_link(a, dir_ / "a-link.txt");  // another name of a's old file
  EXPECT_THROW(write_files_atomic({{a, "new a"}, {b, "new b"}, {dir_ / "c.txt", "new c"}, {"/dev/full", "x"}}),
               unfold::Error);
  EXPECT_EQ(read_file_bytes(a), "old a");
  EXPECT_EQ(read_file_bytes(b), "old b");
  EXPECT_EQ(read_file_bytes(dir_ / "a-link.txt"), "old a");
  EXPECT_EQ(entries(), (std::vector<std::string>{"a-link.txt", "a.txt", "b.txt.gz"}));  // no c, no temp or kept links
  // Without a failure all are replaced, and nothing else is left.
  write_files_atomic({{a, "new a"}, {b, "new b"}, {dir_ / "c.txt", "new c"}});
  EXPECT_EQ(read_file_bytes(a), "new a");
  EXPECT_EQ(read_file_bytes(b), "new b");
  EXPECT_EQ(read_file_bytes(dir_ / "c.txt"), "new c");
  EXPECT_EQ(entries(), (std::vector<std::string>{"a-link.txt", "a.txt", "b.txt.gz", "c.txt"}));
}

TEST_F(MeshIoAtomic, SymlinksAndSpecialFilesAreWrittenThroughNotReplaced) {
  // A rename onto the path would turn a link into a plain file, and /dev/stdout (a link to the
  // process's fd 1) or a FIFO into a regular file that nobody reads.
  const fs::path target = put("target.off", "old");
  fs::create_symlink("target.off", dir_ / "link.off");
  write_surface(dir_ / "link.off", kSquareV, kSquareF);
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "link.off")));
  expect_square(read_surface(target));
  EXPECT_EQ(entries(), (std::vector<std::string>{"link.off", "target.off"}));  // no temp file left
  write_file_atomic("/dev/null", "discarded");
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  const fs::path fifo = dir_ / "fifo.txt";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  check_output_path(fifo);  // probing must not open it (its reader would see an end of file)
  std::string got;
  std::thread reader([&] { got = read_file_bytes(fifo); });
  write_file_atomic(fifo, "through the pipe");
  reader.join();
  EXPECT_EQ(got, "through the pipe");
  EXPECT_TRUE(fs::is_fifo(fifo));
}

TEST_F(MeshIoAtomic, UnwritablePlacesAndTwoOutputsOnOneFileFailTheCheck) {
  // access() says yes to root in /proc; the probe file does not.
  expect_error([&] { check_output_path("/proc/unfold-test.json"); }, "/proc/unfold-test.json", "cannot create file");
  check_output_path(dir_ / "fine.off");
  EXPECT_EQ(entries(), std::vector<std::string>{});  // the probe is gone
  const fs::path a = dir_ / "a.off";
  const fs::path a_again = dir_ / "sub" / ".." / "a.off";
  fs::create_directory(dir_ / "sub");
  EXPECT_THROW(check_distinct_outputs({a, dir_ / "b.off", a_again}), unfold::Error);
  check_distinct_outputs({a, dir_ / "b.off"});
  const fs::path rel = fs::relative(a);
  EXPECT_THROW(check_distinct_outputs({rel, a}), unfold::Error);
}

// ---- error cases common to all formats ------------------------------------------------------------

TEST_F(MeshIoErrors, UnsupportedExtension) {
  const fs::path p = put("a.xyz", "1 2 3\n");
  EXPECT_THROW(read_surface(p), unfold::Error);
  EXPECT_EQ(error_message([&] { read_surface(p); }),
            p.string() + ": unsupported mesh format '.xyz' (expected .off, .obj, .ply, .stl)");
  expect_read_error(dir_ / "a.xyz.gz", "unsupported mesh format '.xyz' (expected .off, .obj, .ply, .stl)");
  expect_read_error(dir_ / "noext", "unsupported mesh format");
}

TEST_F(MeshIoErrors, MissingFileAndDirectory) {
  for (const char* name : {"missing.off", "missing.obj.xz", "missing.ply.gz", "missing.stl"})
    expect_read_error(dir_ / name, "cannot open file");
  expect_error([&] { read_file_bytes(dir_ / "nothing.bin"); }, dir_ / "nothing.bin", "cannot open file");
  fs::create_directory(dir_ / "dir.off");
  expect_read_error(dir_ / "dir.off", "cannot open file");
  // With a trailing slash it said "the file name has no extension"; an empty name named no file.
  expect_read_error(dir_ / "dir.off" / "", "cannot open file (it is a directory)");
  EXPECT_EQ(error_message([] { read_surface(""); }), "the input file name is empty");
}

TEST_F(MeshIoErrors, EmptyFiles) {
  for (const char* name : {"e.off", "e.obj", "e.ply", "e.stl"}) {
    expect_read_error(put(name, ""), "file is empty");
    expect_read_error(put(std::string("ws_") + name, " \n\r\n\t\n"), "file is empty");
  }
  write_file_atomic(dir_ / "e.off.xz", "");
  expect_read_error(dir_ / "e.off.xz", "file is empty");
  write_file_atomic(dir_ / "e.mesh", "");
  expect_error([&] { read_tet_mesh(dir_ / "e.mesh"); }, dir_ / "e.mesh", "file is empty");
  // Only comments.
  expect_read_error(put("c.off", "# nothing here\n"), "file is empty");
}

TEST(MeshIoExtension, StripsCompressionAndLowersCase) {
  EXPECT_EQ(mesh_extension("a/b.OFF.xz"), ".off");
  EXPECT_EQ(mesh_extension("a/b.obj.GZ"), ".obj");
  EXPECT_EQ(mesh_extension("b.Ply"), ".ply");
  EXPECT_EQ(mesh_extension("dir.d/b.stl"), ".stl");
  EXPECT_EQ(mesh_extension("mesh.1.node"), ".node");
  EXPECT_EQ(mesh_extension("b"), "");
  EXPECT_EQ(mesh_extension("b.xz"), "");
  EXPECT_EQ(mesh_extension("b.tar.gz"), ".tar");
}

// ---- volume meshes --------------------------------------------------------------------------------

namespace {
TetMesh two_tets() {
  TetMesh t;
  t.V = rows({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1.0 / 3.0, 1.0 / 3.0, -0.1}, {9, 9, 9}});
  t.T = irows({{0, 1, 2, 3}, {0, 2, 1, 4}});
  t.F = irows({{0, 2, 1}, {0, 1, 3}});
  return t;
}
}  // namespace

TEST_F(MeshIoTet, MeditRoundTrip) {
  const TetMesh t = two_tets();
  for (const std::string name : {"t.mesh", "t.mesh.gz", "t.MESH.xz"}) {
    SCOPED_TRACE(name);
    write_tet_mesh(dir_ / name, t);
    const TetMesh r = read_tet_mesh(dir_ / name);
    EXPECT_EQ(r.V, t.V);
    EXPECT_EQ(r.T, t.T);
    EXPECT_EQ(r.F, t.F);
  }
  TetMesh no_f = t;
  no_f.F.resize(0, 3);
  write_tet_mesh(dir_ / "n.mesh", no_f);
  EXPECT_EQ(read_tet_mesh(dir_ / "n.mesh").F.rows(), 0);
}

TEST_F(MeshIoTet, MeditSkipsOtherSectionsAndOrientsTets) {
  const TetMesh r = read_tet_mesh(put("a.mesh",
                                      "# comment\nMeshVersionFormatted 1\n\nDimension\n3\n"
                                      "Vertices\n4\n0 0 0 1\n1 0 0 1\n0 1 0 1\n0 0 1 1\n"
                                      "Edges\n1\n1 2 0\nCorners\n2\n1\n2\n"
                                      "Triangles\n1\n1 3 2 7\n"
                                      "Tetrahedra\n1\n1 3 2 4 0\n"  // negatively oriented in the file
                                      "NormalAtVertices\n1\n1 1\nNormals\n1\n0 0 1\nEnd\n"));
  EXPECT_EQ(r.V, rows({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}));
  EXPECT_EQ(r.T, irows({{0, 2, 3, 1}}));  // two corners swapped -> positive volume
  EXPECT_EQ(r.F, irows({{0, 2, 1}}));
}

TEST_F(MeshIoTet, MeditErrors) {
  const std::string head = "MeshVersionFormatted 2\nDimension 3\nVertices\n4\n0 0 0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\n";
  auto err = [&](const std::string& name, const std::string& text, const std::string& reason) {
    const fs::path p = put(name, text);
    expect_error([&] { read_tet_mesh(p); }, p, reason);
  };
  err("h.mesh", "MeshVersion 2\n", "line 1: bad header 'MeshVersion'");
  err("d.mesh", "MeshVersionFormatted 2\nDimension 2\n", "line 2: unsupported dimension 2 (expected 3)");
  err("v.mesh", "MeshVersionFormatted 2\nDimension 3\nVertices\n4\n0 0 0 0\n1 0 0 0\n",
      "file ends after 2 of the 4 declared vertices");
  err("t.mesh", head + "Tetrahedra\n2\n1 2 3 4 0\n", "file ends after 1 of the 2 declared tetrahedra");
  err("i.mesh", head + "Tetrahedra\n1\n1 2 3 5 0\n",
      "line 11: tetrahedron refers to vertex 5, but the file has 4 vertices");
  err("z.mesh", head + "Tetrahedra\n1\n0 1 2 3 0\n", "line 11: tetrahedron refers to vertex 0 (indices start at 1)");
  err("f.mesh", head + "Tetrahedra\n1\n1 2 3 4 0\nTriangles\n1\n1 2 9 0\n",
      "line 14: triangle refers to vertex 9, but the file has 4 vertices");
  err("nan.mesh", "MeshVersionFormatted 2\nDimension 3\nVertices\n1\n0 nan 0 0\n",
      "line 5: non-finite vertex coordinate 'nan'");
  err("s.mesh", head + "Spheres\n1\n", "line 9: unsupported section 'Spheres'");
  err("nt.mesh", head + "End\n", "the file has no tetrahedra");
  err("big.mesh", "MeshVersionFormatted 2\nDimension 3\nVertices\n2000000000\n0 0 0 0\n",
      "file ends after 1 of the 2000000000 declared vertices");
}

TEST_F(MeshIoTet, TetGenOneBasedWithAttributesAndMarkers) {
  put("m.1.node",
      "# TetGen output\n4  3  2  1\n"
      "   1    0 0 0   0.5 0.25   1\n"
      "   2    1 0 0   0.5 0.25   1\n"
      "   3    0 1 0   0.5 0.25   0\n"
      "   4    0 0 1   0.5 0.25   1\n"
      "# Generated by tetgen -pq\n");
  put("m.1.ele", "1  4  1\n    1     1 2 3 4    7\n");
  for (const char* arg : {"m.1.node", "m.1.ele", "m.1"}) {
    SCOPED_TRACE(arg);
    const TetMesh t = read_tet_mesh(dir_ / arg);
    EXPECT_EQ(t.V, rows({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}));
    EXPECT_EQ(t.T, irows({{0, 1, 2, 3}}));
    EXPECT_EQ(t.F.rows(), 0);
  }
}

TEST_F(MeshIoTet, TetGenZeroBasedAndTenNodeTets) {
  put("z.node", "5 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n4 0 0 -1\n");
  put("z.ele", "2 10 0\n0 0 1 2 3 4 4 4 4 4 4\n1 0 1 2 4 0 0 0 0 0 0\n");  // second is negative
  const TetMesh t = read_tet_mesh(dir_ / "z.ele");
  EXPECT_EQ(t.V.rows(), 5);
  EXPECT_EQ(t.T, irows({{0, 1, 2, 3}, {0, 1, 4, 2}}));
}

TEST_F(MeshIoTet, TetGenRoundTripWritesBothFiles) {
  TetMesh t = two_tets();
  t.F.resize(0, 3);
  write_tet_mesh(dir_ / "out.node", t);
  EXPECT_TRUE(fs::exists(dir_ / "out.node"));
  EXPECT_TRUE(fs::exists(dir_ / "out.ele"));
  const TetMesh r = read_tet_mesh(dir_ / "out");
  EXPECT_EQ(r.V, t.V);
  EXPECT_EQ(r.T, t.T);
  write_tet_mesh(dir_ / "c.node.xz", t);
  EXPECT_TRUE(fs::exists(dir_ / "c.ele.xz"));
  EXPECT_EQ(read_tet_mesh(dir_ / "c.ele.xz").T, t.T);
  EXPECT_EQ(entries(), (std::vector<std::string>{"c.ele.xz", "c.node.xz", "out.ele", "out.node"}));
}

TEST_F(MeshIoTet, TetGenErrors) {
  const std::string node = "4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n";
  put("a.node", node);
  put("a.ele", "1 4 0\n1 1 2 3 5\n");
  expect_error([&] { read_tet_mesh(dir_ / "a.node"); }, dir_ / "a.ele",
               "line 2: tetrahedron refers to vertex 5, but the .node file has 4 vertices numbered from 1");
  put("b.node", node);
  expect_error([&] { read_tet_mesh(dir_ / "b.node"); }, dir_ / "b.ele", "cannot open file");
  put("c.node", "4 3 0 0\n1 0 0 0\n2 1 0 0\n");
  put("c.ele", "1 4 0\n1 1 2 3 4\n");
  expect_error([&] { read_tet_mesh(dir_ / "c.node"); }, dir_ / "c.node", "file ends after 2 of the 4 declared points");
  put("d.node", "4 2 0 0\n");
  put("d.ele", "1 4 0\n1 1 2 3 4\n");
  expect_error([&] { read_tet_mesh(dir_ / "d.ele"); }, dir_ / "d.node", "line 1: unsupported dimension 2");
  put("e.node", "2 3 0 0\n1 0 0 0\n3 1 0 0\n");
  put("e.ele", "1 4 0\n1 1 2 3 4\n");
  expect_error([&] { read_tet_mesh(dir_ / "e.ele"); }, dir_ / "e.node",
               "line 3: point number 3 is out of sequence (expected 2)");
  put("f.node", node);
  put("f.ele", "2 4 0\n1 1 2 3 4\n");
  expect_error([&] { read_tet_mesh(dir_ / "f.ele"); }, dir_ / "f.ele", "file ends after 1 of the 2 declared tetrahedra");
  expect_error([&] { read_tet_mesh(dir_ / "nothing"); }, dir_ / "nothing", "cannot open file");
  expect_error([&] { read_tet_mesh(dir_ / "x.vtk"); }, dir_ / "x.vtk", "unsupported volume mesh format '.vtk'");
  TetMesh bad = two_tets();
  bad.T(1, 3) = 17;
  expect_error([&] { write_tet_mesh(dir_ / "w.mesh", bad); }, dir_ / "w.mesh",
               "cannot write: tetrahedron 1 refers to vertex 17, but the mesh has 6 vertices");
  expect_error([&] { write_tet_mesh(dir_ / "w.vtk", two_tets()); }, dir_ / "w.vtk", "unsupported volume mesh format");
}

// ---- the shared benchmark data --------------------------------------------------------------------

namespace {
const fs::path kData = UNFOLD_DATA_DIR;
}

TEST(MeshIoData, ScapeAndMcGillMeshes) {
  if (!fs::is_directory(kData)) GTEST_SKIP() << "shared data not found at " << kData;
  const fs::path scape0 = kData / "scape/mesh000.off.xz";
  const SurfaceMesh a = read_surface(scape0);
  EXPECT_EQ(a.V.rows(), 12500);
  EXPECT_EQ(a.F.rows(), 24998);
  EXPECT_GE(a.F.minCoeff(), 0);
  EXPECT_LT(a.F.maxCoeff(), 12500);
  // Ground-truth correspondence is by vertex index: every pose has the same vertex count. (The
  // triangulations differ between poses in these files: about 6,000 of the 24,998 faces.)
  const SurfaceMesh b = read_surface(kData / "scape/mesh001.off.xz");
  EXPECT_EQ(b.V.rows(), 12500);
  EXPECT_EQ(b.F.rows(), 24998);
  EXPECT_NE(a.V, b.V);

  const SurfaceMesh m = read_surface(kData / "mcgill_articulated/b0.obj.xz");
  EXPECT_EQ(m.V.rows(), 14800);  // the file's own "# 14800" / "# 29596" comments
  EXPECT_EQ(m.F.rows(), 29596);
  EXPECT_EQ(m.V(0, 0), 44.3997);  // "v 44.399700 44.270901 89.115700"
  EXPECT_EQ(m.V(0, 2), 89.1157);

  // Speed: a 12,500-vertex xz OFF must read well under 0.1 s. Best of 5 because the machine is
  // shared; about 17 ms when idle, 12 of them liblzma's decoding (the same as `xz -dc`).
  double best = 1e9;
  for (int i = 0; i < 5; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const SurfaceMesh s = read_surface(scape0);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    ASSERT_EQ(s.V.rows(), 12500);
  }
  std::printf("[ info     ] read %s in %.1f ms\n", scape0.filename().c_str(), best * 1e3);
  EXPECT_LT(best, 0.1);
}

TEST(MeshIoData, AllFilesRead) {
  if (!fs::is_directory(kData)) GTEST_SKIP() << "shared data not found at " << kData;
  const auto t0 = std::chrono::steady_clock::now();
  int files = 0;
  long long vertices = 0;
  for (const char* folder : {"scape", "mcgill_articulated", "watertight"}) {
    int in_folder = 0;
    for (const auto& e : fs::directory_iterator(kData / folder)) {
      const std::string ext = mesh_extension(e.path());
      if (ext != ".off" && ext != ".obj" && ext != ".ply" && ext != ".stl") continue;
      SCOPED_TRACE(e.path().string());
      try {
        const SurfaceMesh m = read_surface(e.path());
        EXPECT_GT(m.F.rows(), 0);
        EXPECT_GE(m.F.minCoeff(), 0);
        EXPECT_LT(m.F.maxCoeff(), m.V.rows());
        vertices += m.V.rows();
      } catch (const unfold::Error& err) {
        ADD_FAILURE() << err.what();
      }
      ++files;
      ++in_folder;
    }
    if (std::string(folder) == "scape") EXPECT_EQ(in_folder, 71);
    if (std::string(folder) == "mcgill_articulated") EXPECT_EQ(in_folder, 255);
    if (std::string(folder) == "watertight") EXPECT_EQ(in_folder, 180);
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[ info     ] read %d files, %lld vertices, in %.2f s\n", files, vertices, secs);
  EXPECT_EQ(files, 506);
}

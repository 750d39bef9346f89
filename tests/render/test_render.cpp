// Tests of the offscreen renderer (src/unfold/render): coverage, background, panels, scale,
// shading sanity, PNG round trip through libpng, determinism, errors, and the CLI command.
#include <gtest/gtest.h>

#include "test_helpers.hpp"
#include <png.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "unfold/common/error.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/render/render.hpp"

namespace fs = std::filesystem;
using unfold::render::Image;
using unfold::render::RenderOptions;

namespace {

/// Icosphere of radius r centred at c: 10 * 4^level + 2 vertices, outward oriented.
void icosphere(int level, double r, const Eigen::Vector3d& c, Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  unfold::testing::unit_icosphere(level, V, F);
  V = ((r * V).rowwise() + c.transpose()).eval();
}

using unfold::testing::box;

std::array<std::uint8_t, 3> bytes(const Eigen::Vector3d& c) {
  return {static_cast<std::uint8_t>(std::lround(c.x() * 255)), static_cast<std::uint8_t>(std::lround(c.y() * 255)),
          static_cast<std::uint8_t>(std::lround(c.z() * 255))};
}

/// Pixels in columns [x0, x1) that differ from the background colour.
long foreground(const Image& img, const std::array<std::uint8_t, 3>& bg, int x0, int x1) {
  long count = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = x0; x < x1; ++x)
      if (img.at(x, y) != bg) ++count;
  return count;
}

/// Bounding box of the foreground pixels in columns [x0, x1): {xmin, xmax, ymin, ymax}.
std::array<int, 4> foreground_box(const Image& img, const std::array<std::uint8_t, 3>& bg, int x0, int x1) {
  std::array<int, 4> b = {x1, x0 - 1, img.height, -1};
  for (int y = 0; y < img.height; ++y)
    for (int x = x0; x < x1; ++x)
      if (img.at(x, y) != bg) {
        b[0] = std::min(b[0], x), b[1] = std::max(b[1], x);
        b[2] = std::min(b[2], y), b[3] = std::max(b[3], y);
      }
  return b;
}

double luminance(const std::array<std::uint8_t, 3>& c) { return 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2]; }

fs::path temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  fs::path d = fs::temp_directory_path() /
               ("unfold_render_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Reads an 8-bit RGB PNG with libpng's simplified API.
Image read_png_with_libpng(const fs::path& path) {
  png_image pimg;
  std::memset(&pimg, 0, sizeof pimg);
  pimg.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&pimg, path.c_str())) {
    ADD_FAILURE() << "libpng: " << pimg.message;
    return {};
  }
  pimg.format = PNG_FORMAT_RGB;
  Image img;
  img.width = static_cast<int>(pimg.width);
  img.height = static_cast<int>(pimg.height);
  img.rgb.resize(PNG_IMAGE_SIZE(pimg));
  if (!png_image_finish_read(&pimg, nullptr, img.rgb.data(), 0, nullptr)) {
    ADD_FAILURE() << "libpng: " << pimg.message;
    png_image_free(&pimg);
    return {};
  }
  return img;
}

std::string run(const std::string& command, int& status) { return unfold::testing::run_command(command, status); }

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const unfold::Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("not an unfold::Error: ") + e.what();
  }
  return "no exception";
}

}  // namespace

TEST(RenderSphere, CoversExpectedPixelFraction) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  icosphere(4, 1.0, {3, -2, 5}, V, F);
  RenderOptions o;
  o.width = 400;
  o.height = 300;
  const Image img = unfold::render::render_mesh(V, F, o);
  ASSERT_EQ(img.width, 400);
  ASSERT_EQ(img.height, 300);
  ASSERT_EQ(img.rgb.size(), 400u * 300u * 3u);
  const auto bg = bytes(o.background);
  // The disc fills the height minus the margins: radius 0.9 * 300 / 2 = 135 pixels.
  const double radius = 0.5 * (1 - 2 * o.margin) * o.height;
  const double expected = M_PI * radius * radius / (o.width * o.height);
  const double fraction = static_cast<double>(foreground(img, bg, 0, img.width)) / (img.width * img.height);
  EXPECT_NEAR(fraction, expected, 0.02 * expected);
  // Centred and round.
  const auto b = foreground_box(img, bg, 0, img.width);
  EXPECT_NEAR(0.5 * (b[0] + b[1] + 1), 200, 1.5);
  EXPECT_NEAR(0.5 * (b[2] + b[3] + 1), 150, 1.5);
  EXPECT_NEAR(b[1] - b[0] + 1, 2 * radius, 3);
  EXPECT_NEAR(b[3] - b[2] + 1, 2 * radius, 3);
  // No holes: every pixel well inside the disc is mesh.
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      if (std::hypot(x + 0.5 - 200, y + 0.5 - 150) < radius - 3) {
        ASSERT_NE(img.at(x, y), bg) << x << "," << y;
      }
    }
}

TEST(RenderRaster, NoCracksBetweenTriangles) {
  // A flat square of 2 x 60 x 60 thin, jittered triangles seen head-on: any crack shows background.
  const int k = 60;
  Eigen::MatrixXd V((k + 1) * (k + 1), 3);
  std::uint32_t seed = 12345;
  auto jitter = [&seed] {
    seed = seed * 1664525u + 1013904223u;
    return ((seed >> 8) / 16777216.0 - 0.5) * 0.8;
  };
  for (int j = 0; j <= k; ++j)
    for (int i = 0; i <= k; ++i) {
      const bool inner = i > 0 && i < k && j > 0 && j < k;
      V.row(j * (k + 1) + i) << i + (inner ? jitter() : 0), j + (inner ? jitter() : 0), 0.0;
    }
  Eigen::MatrixXi F(2 * k * k, 3);
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i) {
      const int a = j * (k + 1) + i, b = a + 1, c = a + k + 1, d = c + 1;
      F.row(2 * (j * k + i)) << a, b, d;
      F.row(2 * (j * k + i) + 1) << a, d, c;
    }
  RenderOptions o;
  o.width = o.height = 257;
  o.view_direction = {0, 0, -1};
  o.up = {0, 1, 0};
  for (int aa : {1, 2, 3}) {
    o.antialias = aa;
    const Image img = unfold::render::render_mesh(V, F, o);
    const auto bg = bytes(o.background);
    const auto b = foreground_box(img, bg, 0, img.width);
    long holes = 0;
    for (int y = b[2] + 1; y < b[3]; ++y)
      for (int x = b[0] + 1; x < b[1]; ++x) holes += img.at(x, y) == bg;
    EXPECT_EQ(holes, 0) << "antialias " << aa;
    EXPECT_NEAR(b[1] - b[0] + 1, 0.9 * 257, 2);
  }
}

TEST(RenderSphere, BackgroundPixelsEqualBackgroundColour) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  icosphere(3, 2.0, {0, 0, 0}, V, F);
  RenderOptions o;
  o.width = 320;
  o.height = 240;
  o.background = {0.2, 0.4, 0.6};
  const Image img = unfold::render::render_mesh(V, F, o);
  const auto bg = bytes(o.background);
  EXPECT_EQ(img.at(0, 0), (std::array<std::uint8_t, 3>{51, 102, 153}));  // the corner shows the background
  const double radius = 0.5 * (1 - 2 * o.margin) * o.height;
  long outside = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (std::hypot(x + 0.5 - 160, y + 0.5 - 120) > radius + 2) {
        ++outside;
        ASSERT_EQ(img.at(x, y), bg) << x << "," << y;
      }
  EXPECT_GT(outside, 30000);
}

TEST(RenderSphere, ShadingIsSmoothAndLitFromTheFront) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  icosphere(4, 1.0, {0, 0, 0}, V, F);
  RenderOptions o;
  o.width = o.height = 300;
  o.mesh_colors = {Eigen::Vector3d(0.8, 0.3, 0.2)};
  const Image img = unfold::render::render_mesh(V, F, o);
  const auto centre = img.at(150, 150), rim = img.at(150, 150 + 125);
  EXPECT_GT(luminance(centre), luminance(rim) + 40);
  // The mesh colour shows: red dominates away from the highlight.
  const auto c = img.at(150 - 80, 150 + 60);
  EXPECT_GT(c[0], c[1]);
  EXPECT_GT(c[1], c[2] - 5);
  // Smooth: neighbouring pixels inside the disc differ little (no faceting).
  int max_jump = 0;
  for (int y = 60; y < 240; ++y)
    for (int x = 60; x < 239; ++x)
      if (std::hypot(x - 150, y - 150) < 100)
        for (int k = 0; k < 3; ++k) max_jump = std::max(max_jump, std::abs(img.at(x, y)[k] - img.at(x + 1, y)[k]));
  EXPECT_LE(max_jump, 12);
}

TEST(RenderSphere, InsideOutMeshLooksTheSame) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  icosphere(3, 1.0, {0, 0, 0}, V, F);
  Eigen::MatrixXi Fr = F;
  Fr.col(1) = F.col(2);
  Fr.col(2) = F.col(1);
  RenderOptions o;
  o.width = o.height = 200;
  const Image a = unfold::render::render_mesh(V, F, o), b = unfold::render::render_mesh(V, Fr, o);
  // Equal up to which of two triangles owns a sample on their shared edge near the silhouette.
  long differ = 0;
  for (std::size_t i = 0; i < a.rgb.size(); ++i) differ += std::abs(a.rgb[i] - b.rgb[i]) > 2;
  EXPECT_LT(differ, 200) << "of " << a.rgb.size();
}

TEST(RenderPanels, TwoMeshesSideBySideEachOccupyTheirPanel) {
  Eigen::MatrixXd V1, V2;
  Eigen::MatrixXi F1, F2;
  icosphere(3, 1.0, {0, 0, 0}, V1, F1);
  icosphere(3, 0.25, {10, 10, 10}, V2, F2);
  RenderOptions o;
  o.width = 600;
  o.height = 300;
  o.panel_separator = false;
  const auto bg = bytes(o.background);
  const Image img = unfold::render::render_meshes({{V1, F1}, {V2, F2}}, o);
  // Each fills its own 300 x 300 panel, whatever its size.
  const double radius = 0.5 * (1 - 2 * o.margin) * 300;
  const double disc = M_PI * radius * radius;
  const long left = foreground(img, bg, 0, 300), right = foreground(img, bg, 300, 600);
  EXPECT_NEAR(left, disc, 0.03 * disc);
  EXPECT_NEAR(right, disc, 0.03 * disc);
  const auto bl = foreground_box(img, bg, 0, 300), br = foreground_box(img, bg, 300, 600);
  EXPECT_NEAR(0.5 * (bl[0] + bl[1] + 1), 150, 1.5);
  EXPECT_NEAR(0.5 * (br[0] + br[1] + 1), 450, 1.5);
  EXPECT_GE(bl[0], 5);
  EXPECT_LE(bl[1], 294);
  EXPECT_GE(br[0], 305);

  // --same-scale: the small sphere is a quarter of the size.
  o.same_scale = true;
  const Image same = unfold::render::render_meshes({{V1, F1}, {V2, F2}}, o);
  EXPECT_NEAR(foreground(same, bg, 0, 300), disc, 0.03 * disc);
  EXPECT_NEAR(foreground(same, bg, 300, 600), disc / 16, 0.06 * disc / 16);

  // Each panel counts the pixels that show its mesh; a flat square seen edge-on shows none.
  ASSERT_EQ(img.covered_pixels.size(), 2u);
  EXPECT_EQ(img.covered_pixels[0], left);
  EXPECT_EQ(img.covered_pixels[1], right);
  Eigen::MatrixXd Q(4, 3);
  Q << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  Eigen::MatrixXi FQ(2, 3);
  FQ << 0, 1, 2, 0, 2, 3;
  RenderOptions edge_on = o;
  edge_on.view_direction = Eigen::Vector3d(1, 0, 0);
  const Image flat = unfold::render::render_meshes({{Q, FQ}, {V1, F1}}, edge_on);
  EXPECT_EQ(flat.covered_pixels[0], 0);
  EXPECT_EQ(foreground(flat, bg, 0, 300), 0);
  EXPECT_GT(flat.covered_pixels[1], 0);

  // The separator is a thin line between the panels, off the background colour.
  o.panel_separator = true;
  const Image sep = unfold::render::render_meshes({{V1, F1}, {V2, F2}}, o);
  EXPECT_NE(sep.at(300, 150), bg);
  EXPECT_EQ(sep.at(299, 150), bg);
  EXPECT_EQ(sep.at(301, 150), bg);
  EXPECT_EQ(sep.at(300, 2), bg);
}

TEST(RenderView, AutomaticViewStandsTheLongestAxisUpright) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  box(1.0, 2.0, 5.0, V, F);  // longest along z
  const auto fr = unfold::render::view_frame(V, F);
  EXPECT_GT(fr.up.z(), 0.95);
  EXPECT_NEAR(fr.direction.norm(), 1.0, 1e-12);
  EXPECT_NEAR(fr.up.dot(fr.direction), 0.0, 1e-12);
  EXPECT_NEAR(fr.right.dot(fr.direction.cross(fr.up)), 1.0, 1e-12);
  // The camera is mostly in front of the thinnest (x) axis: a 3/4 view, slightly from above.
  EXPECT_GT(std::abs(fr.direction.x()), 0.7);
  EXPECT_GT(std::abs(fr.direction.y()), 0.3);
  EXPECT_LT(fr.direction.z(), -0.1);

  RenderOptions o;
  o.width = 400;
  o.height = 400;
  const auto bg = bytes(o.background);
  const Image img = unfold::render::render_mesh(V, F, o);
  const auto b = foreground_box(img, bg, 0, img.width);
  EXPECT_GT(b[3] - b[2], 1.8 * (b[1] - b[0]));  // tall, not wide
  EXPECT_NEAR(b[3] - b[2] + 1, 0.9 * 400, 3);

  // An explicit view straight down -x with z up: the y-z face fills as a 2 x 5 rectangle.
  o.view_direction = {-1, 0, 0};
  o.up = {0, 0, 1};
  const Image side = unfold::render::render_mesh(V, F, o);
  const auto s = foreground_box(side, bg, 0, side.width);
  EXPECT_NEAR(s[3] - s[2] + 1, 360, 2);
  EXPECT_NEAR(s[1] - s[0] + 1, 360 * 2.0 / 5.0, 2);
  EXPECT_NEAR(static_cast<double>(foreground(side, bg, 0, side.width)), 360.0 * 144.0, 360.0 * 4);
}

TEST(RenderStyle, WireframeAndVertexColours) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  icosphere(2, 1.0, {0, 0, 0}, V, F);
  RenderOptions o;
  o.width = o.height = 240;
  const auto bg = bytes(o.background);
  const Image plain = unfold::render::render_mesh(V, F, o);
  o.wireframe = true;
  const Image wire = unfold::render::render_mesh(V, F, o);
  long dark_plain = 0, dark_wire = 0;
  for (int y = 0; y < 240; ++y)
    for (int x = 0; x < 240; ++x) {
      dark_plain += luminance(plain.at(x, y)) < 60;
      dark_wire += luminance(wire.at(x, y)) < 60;
    }
  EXPECT_GT(dark_wire, dark_plain + 2000);
  EXPECT_EQ(foreground(plain, bg, 0, 240), foreground(wire, bg, 0, 240));

  o.wireframe = false;
  Eigen::MatrixXd C(V.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i) C.row(i) << 0.0, 1.0, 0.0;
  o.vertex_colors = {C};
  const Image green = unfold::render::render_mesh(V, F, o);
  const auto c = green.at(120, 120);
  EXPECT_GT(c[1], 100);
  EXPECT_LT(c[0], c[1] / 2 + 40);  // the highlight adds some white
  EXPECT_LT(c[2], c[1] / 2 + 40);
}

TEST(RenderPng, RoundTripThroughLibpng) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  icosphere(2, 1.0, {0, 0, 0}, V, F);
  RenderOptions o;
  o.width = 173;  // odd sizes: no row padding assumptions
  o.height = 91;
  o.wireframe = true;
  const Image img = unfold::render::render_meshes({{V, F}, {V, F}}, o);
  const fs::path dir = temp_dir();
  const fs::path path = dir / "picture.png";
  unfold::render::write_png(path, img);
  const Image back = read_png_with_libpng(path);
  EXPECT_EQ(back.width, img.width);
  EXPECT_EQ(back.height, img.height);
  EXPECT_TRUE(back.rgb == img.rgb);
  // encode_png gives the same bytes as the file, and the folder holds no temp files.
  EXPECT_EQ(unfold::io::read_file_bytes(path), unfold::render::encode_png(img));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  fs::remove_all(dir);
}

TEST(RenderDeterminism, SameBytesWhateverTheThreadCount) {
  Eigen::MatrixXd V1, V2;
  Eigen::MatrixXi F1, F2;
  icosphere(4, 1.0, {0, 0, 0}, V1, F1);
  box(1, 3, 2, V2, F2);
  RenderOptions o;
  o.wireframe = true;
  std::vector<std::pair<Eigen::MatrixXd, Eigen::MatrixXi>> meshes = {{V1, F1}, {V2, F2}};
  const Image a = unfold::render::render_meshes(meshes, o);
  const Image b = unfold::render::render_meshes(meshes, o);
  Image c;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    c = unfold::render::render_meshes(meshes, o);
  }
  EXPECT_TRUE(a.rgb == b.rgb);
  EXPECT_TRUE(a.rgb == c.rgb);
  EXPECT_EQ(unfold::render::encode_png(a), unfold::render::encode_png(c));
}

TEST(RenderSpeed, TwelveThousandVerticesAt800x600) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  icosphere(5, 1.0, {0, 0, 0}, V, F);  // 10,242 vertices, 20,480 faces
  // Add bumps so the mesh is not trivially convex.
  for (Eigen::Index i = 0; i < V.rows(); ++i) V.row(i) *= 1.0 + 0.1 * std::sin(9 * V(i, 0)) * std::cos(7 * V(i, 1));
  RenderOptions o;  // 800 x 600, 2 x 2 supersampling
  // Best of three: the machine may be busy with other work.
  double best = 1e9;
  for (int k = 0; k < 3; ++k) {
    const auto start = std::chrono::steady_clock::now();
    const Image img = unfold::render::render_mesh(V, F, o);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    EXPECT_EQ(img.width, 800);
  }
  std::printf("render 800x600, %lld vertices: %.3f s\n", static_cast<long long>(V.rows()), best);
  EXPECT_LT(best, 1.0);
}

TEST(RenderErrors, DegenerateInputGivesClearErrors) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  icosphere(1, 1.0, {0, 0, 0}, V, F);
  using unfold::render::render_mesh;
  using unfold::render::render_meshes;
  EXPECT_EQ(error_of([&] { render_mesh(Eigen::MatrixXd(0, 3), Eigen::MatrixXi(0, 3)); }),
            "render: mesh 1: the mesh has no vertices");
  EXPECT_EQ(error_of([&] { render_mesh(V, Eigen::MatrixXi(0, 3)); }), "render: mesh 1: the mesh has no faces");
  EXPECT_EQ(error_of([&] { render_meshes({}); }), "render: no meshes to draw");
  Eigen::MatrixXd Vn = V;
  Vn(5, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(error_of([&] { render_meshes({{V, F}, {Vn, F}}); }).rfind("render: mesh 2: vertex 5 has a non-finite", 0),
            0u);
  Vn(5, 1) = std::numeric_limits<double>::infinity();
  EXPECT_NE(error_of([&] { render_mesh(Vn, F); }).find("non-finite"), std::string::npos);
  Eigen::MatrixXi Fb = F;
  Fb(3, 2) = static_cast<int>(V.rows());
  EXPECT_EQ(error_of([&] { render_mesh(V, Fb); }),
            "render: mesh 1: face 3 refers to vertex 42, but there are 42 vertices");
  Eigen::MatrixXd Vp = Eigen::MatrixXd::Ones(V.rows(), 3);
  EXPECT_NE(error_of([&] { render_mesh(Vp, F); }).find("coincide"), std::string::npos);
  EXPECT_NE(error_of([&] { render_mesh(V.leftCols(2), F); }).find("3 coordinates"), std::string::npos);

  RenderOptions o;
  o.width = 0;
  EXPECT_NE(error_of([&] { render_mesh(V, F, o); }).find("picture size"), std::string::npos);
  o = {};
  o.vertex_colors = {Eigen::MatrixXd::Zero(3, 3)};
  EXPECT_NE(error_of([&] { render_mesh(V, F, o); }).find("vertex colours must be 42 x 3"), std::string::npos);
  o = {};
  o.view_direction = {std::nan(""), 0, 0};
  EXPECT_NE(error_of([&] { render_mesh(V, F, o); }).find("finite"), std::string::npos);

  const fs::path never = temp_dir() / "never.png";
  EXPECT_NE(error_of([&] { unfold::render::write_png(never, Image{}); }).find("empty"), std::string::npos);
  EXPECT_FALSE(fs::exists(never));
  fs::remove_all(never.parent_path());
  const Image tiny = render_mesh(V, F, [] { RenderOptions r; r.width = r.height = 8; return r; }());
  EXPECT_NE(error_of([&] { unfold::render::write_png("/nonexistent-dir/x.png", tiny); }).rfind("/nonexistent-dir", 0),
            std::string::npos);
}

TEST(RenderBeforeAfter, AlignsTheCanonicalPoseAndUsesOneScale) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  box(1.0, 2.0, 5.0, V, F);
  // The "canonical pose": the same shape rotated and moved; aligned back it looks identical.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::MatrixXd W = (V * R.transpose()).rowwise() + Eigen::RowVector3d(7, -3, 2);
  RenderOptions o;
  o.width = 400;
  o.height = 300;
  o.mesh_colors = {Eigen::Vector3d(0.5, 0.6, 0.8)};
  o.panel_separator = false;
  const Image img = unfold::render::render_before_after(V, W, F, o);
  long differ = 0;
  for (int y = 0; y < 300; ++y)
    for (int x = 0; x < 200; ++x)
      for (int k = 0; k < 3; ++k) differ += std::abs(img.at(x, y)[k] - img.at(x + 200, y)[k]) > 3;
  EXPECT_LT(differ, 100);
  const auto bg = bytes(o.background);
  EXPECT_GT(foreground(img, bg, 0, 200), 5000);
  // One scale for both panels: a canonical pose 1.3 times larger is drawn 1.3 times larger (each
  // panel fitted on its own would draw both alike, and so would the identical pose above).
  const Image larger = unfold::render::render_before_after(V, 1.3 * W, F, o);
  const auto left = foreground_box(larger, bg, 0, 200), right = foreground_box(larger, bg, 200, 400);
  const double ratio = double(right[3] - right[2] + 1) / (left[3] - left[2] + 1);
  EXPECT_NEAR(ratio, 1.3, 0.05) << "left rows " << left[2] << ".." << left[3] << ", right rows " << right[2] << ".." << right[3];

  const fs::path dir = temp_dir();
  unfold::render::write_before_after_png(dir / "ba.png", V, W, F);
  const Image back = read_png_with_libpng(dir / "ba.png");
  EXPECT_EQ(back.width, 800);
  EXPECT_EQ(back.height, 600);
  EXPECT_NE(error_of([&] { unfold::render::render_before_after(V, W.topRows(4), F); }).find("canonical pose"),
            std::string::npos);
  fs::remove_all(dir);
}

TEST(RenderCli, WritesAPngAndReportsErrorsOnOneLine) {
  const fs::path dir = temp_dir();
  Eigen::MatrixXd V1, V2;
  Eigen::MatrixXi F1, F2;
  icosphere(2, 1.0, {0, 0, 0}, V1, F1);
  box(1, 2, 3, V2, F2);
  unfold::io::write_surface(dir / "a.off", V1, F1);
  unfold::io::write_surface(dir / "b.obj", V2, F2);
  const std::string cli = UNFOLD_CLI_PATH;
  int status = 0;
  std::string out = run(cli + " render " + (dir / "a.off").string() + " " + (dir / "b.obj").string() + " -o " +
                            (dir / "ab.png").string() + " --width 300 --height 200 --same-scale --wireframe",
                        status);
  EXPECT_EQ(status, 0) << out;
  const Image img = read_png_with_libpng(dir / "ab.png");
  EXPECT_EQ(img.width, 300);
  EXPECT_EQ(img.height, 200);

  out = run(cli + " render " + (dir / "a.off").string() + " -o " + (dir / "v.png").string() + " --view 0,0,-1", status);
  EXPECT_EQ(status, 0) << out;

  // A blank panel is written (the picture is what was asked for) but announced.
  const Eigen::MatrixXd Q = (Eigen::MatrixXd(4, 3) << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0).finished();
  unfold::io::write_surface(dir / "flat.off", Q, (Eigen::MatrixXi(2, 3) << 0, 1, 2, 0, 2, 3).finished());
  out = run(cli + " render " + (dir / "flat.off").string() + " -o " + (dir / "f.png").string() + " --view 1,0,0",
            status);
  EXPECT_EQ(status, 0);
  EXPECT_EQ(out, "unfold: warning: " + (dir / "flat.off").string() + ": no pixel of " + (dir / "f.png").string() +
                     " shows the surface (seen edge-on, or too small: try another --view)\n");
  EXPECT_TRUE(fs::exists(dir / "f.png"));

  out = run(cli + " render " + (dir / "a.off").string() + " -o " + (dir / "x.jpg").string(), status);
  EXPECT_NE(status, 0);
  EXPECT_EQ(out, "unfold: error: " + (dir / "x.jpg").string() + ": the output must be a .png file\n");

  out = run(cli + " render " + (dir / "a.off").string() + " -o " + (dir / "y.png").string() + " --view 0,0,0", status);
  EXPECT_EQ(status, 2);  // a bad option value, as CLI11's own checks
  EXPECT_EQ(out, "unfold: error: --view: must be a finite, non-zero vector\n");

  out = run(cli + " render " + (dir / "missing.off").string() + " -o " + (dir / "z.png").string(), status);
  EXPECT_NE(status, 0);
  EXPECT_EQ(out.rfind("unfold: error: ", 0), 0u) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_FALSE(fs::exists(dir / "z.png"));

  out = run(cli + " render --help", status);
  EXPECT_EQ(status, 0);
  EXPECT_NE(out.find("--same-scale"), std::string::npos);
  fs::remove_all(dir);
}

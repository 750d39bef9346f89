// Tests of the precision-recall plot (src/unfold/render/plot): curve pixels where the data is,
// background and grid elsewhere, distinct colours, legend swatches, PNG output, bad input.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "test_helpers.hpp"
#include "unfold/render/plot.hpp"
#include "unfold/render/render.hpp"

namespace fs = std::filesystem;
using unfold::testing::error_of;
using unfold::render::Image;
using unfold::render::PlotOptions;
using unfold::render::PrCurve;

namespace {

using Rgb = std::array<std::uint8_t, 3>;

const Rgb kWhite{255, 255, 255};
const Rgb kBlue{31, 119, 180}, kOrange{255, 127, 14};  // palette entries 1 and 2

bool close(const Rgb& a, const Rgb& b, int tol = 8) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(a[k] - b[k]) > tol) return false;
  return true;
}

/// Whether a pixel of colour c lies within `radius` pixels of (x, y).
bool colour_near(const Image& img, const Eigen::Vector2d& p, const Rgb& c, int radius = 2) {
  for (int dy = -radius; dy <= radius; ++dy)
    for (int dx = -radius; dx <= radius; ++dx) {
      const int x = static_cast<int>(std::floor(p.x())) + dx, y = static_cast<int>(std::floor(p.y())) + dy;
      if (x >= 0 && y >= 0 && x < img.width && y < img.height && close(img.at(x, y), c)) return true;
    }
  return false;
}

Rgb at(const Image& img, const Eigen::Vector2d& p) {
  return img.at(static_cast<int>(std::floor(p.x())), static_cast<int>(std::floor(p.y())));
}

}  // namespace

TEST(Plot, CurvesAreDrawnWhereTheDataIs) {
  // A horizontal line at precision 0.75 and a falling diagonal from (0, 1) to (1, 0).
  const std::vector<PrCurve> curves = {
      {"flat", {0.0, 0.5, 1.0}, {0.75, 0.75, 0.75}},
      {"diagonal", {0.0, 1.0}, {1.0, 0.0}},
  };
  const PlotOptions options;
  const Image img = unfold::render::render_precision_recall_plot(curves, options);
  ASSERT_EQ(img.width, 640);
  ASSERT_EQ(img.height, 480);
  ASSERT_EQ(img.rgb.size(), 640u * 480 * 3);
  using unfold::render::plot_position;

  // On each curve (away from the crossing at recall 0.25 and from the legend): exactly the curve colour.
  for (double r : {0.05, 0.4, 0.6}) {
    EXPECT_TRUE(close(at(img, plot_position(r, 0.75, options)), kBlue)) << r;
    EXPECT_TRUE(close(at(img, plot_position(r, 1 - r, options)), kOrange)) << r;
  }
  // The lines are at least 2 px wide: in the pixel column through the flat line, 2 to 4 pixels are
  // closer to blue than to white.
  const Eigen::Vector2d p = plot_position(0.4, 0.75, options);
  int bluish = 0;
  for (int dy = -6; dy <= 6; ++dy) bluish += img.at(static_cast<int>(p.x()), static_cast<int>(p.y()) + dy)[0] < 143;
  EXPECT_GE(bluish, 2);
  EXPECT_LE(bluish, 4);
  // Away from the curves and off the grid lines: background.
  for (const auto& [r, q] : std::vector<std::pair<double, double>>{{0.15, 0.35}, {0.55, 0.15}, {0.35, 0.55}}) {
    const Rgb c = at(img, plot_position(r, q, options));
    EXPECT_EQ(c, kWhite) << r << " " << q;
    EXPECT_FALSE(colour_near(img, plot_position(r, q, options), kBlue, 5));
  }
  // Grid lines at 0.1 steps are light grey, the axes dark.
  const Rgb grid = at(img, plot_position(0.3, 0.45, options));
  EXPECT_TRUE(grid[0] < 255 && grid[0] > 180 && grid[0] == grid[1] && grid[1] == grid[2]) << int(grid[0]);
  const Rgb axis = at(img, plot_position(0.0, 0.45, options));
  EXPECT_LT(axis[0], 100);
  const Rgb bottom = at(img, plot_position(0.45, 0.0, options));
  EXPECT_LT(bottom[0], 100);
  // Outside the frame (between the right axis and the border) is background.
  EXPECT_EQ(img.at(img.width - 2, img.height / 2), kWhite);

  // The legend shows one swatch of each colour in the upper right of the plot area.
  bool blue_swatch = false, orange_swatch = false;
  const Eigen::Vector2d tr = plot_position(1.0, 1.0, options);
  for (int y = static_cast<int>(tr.y()); y < tr.y() + 60; ++y)
    for (int x = static_cast<int>(tr.x()) - 200; x < tr.x(); ++x) {
      blue_swatch |= img.at(x, y) == kBlue;
      orange_swatch |= img.at(x, y) == kOrange;
    }
  EXPECT_TRUE(blue_swatch);
  EXPECT_TRUE(orange_swatch);
}

TEST(Plot, DistinctColoursAndCustomOptions) {
  std::vector<PrCurve> curves;
  for (int i = 0; i < 10; ++i) curves.push_back({"m" + std::to_string(i), {0, 1}, {0.05 + 0.09 * i, 0.05 + 0.09 * i}});
  PlotOptions options;
  options.width = 400;
  options.height = 300;
  options.text = false;
  options.legend = false;
  const Image img = unfold::render::render_precision_recall_plot(curves, options);
  std::set<Rgb> colours;
  for (int i = 0; i < 10; ++i) colours.insert(at(img, unfold::render::plot_position(0.3, 0.05 + 0.09 * i, options)));
  EXPECT_EQ(colours.size(), 10u);
  EXPECT_EQ(colours.count(kWhite), 0u);

  options.colors = {Eigen::Vector3d(1, 0, 0)};
  const Image red = unfold::render::render_precision_recall_plot({{"", {0.2}, {0.2}}}, options);  // one point: a dot
  EXPECT_EQ(at(red, unfold::render::plot_position(0.2, 0.2, options)), (Rgb{255, 0, 0}));

  // Deterministic; and it writes as PNG.
  EXPECT_EQ(unfold::render::render_precision_recall_plot(curves, options).rgb,
            unfold::render::render_precision_recall_plot(curves, options).rgb);
  const fs::path png = fs::temp_directory_path() / ("unfold_plot_" + std::to_string(::getpid()) + ".png");
  unfold::render::write_png(png, img);
  EXPECT_GT(fs::file_size(png), 100u);
  fs::remove(png);
}

TEST(Plot, TextIsDrawnOnlyWhenAsked) {
  const std::vector<PrCurve> curves = {{"CM-BOF", {0, 1}, {1, 0.5}}};
  PlotOptions with_text, without_text;
  without_text.text = false;
  // Count dark pixels below the x axis (tick labels, title) in both.
  auto dark_below_axis = [](const Image& img, const PlotOptions& o) {
    const int y0 = static_cast<int>(unfold::render::plot_position(0, 0, o).y()) + 8;
    int n = 0;
    for (int y = y0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) n += img.at(x, y)[0] < 100;
    return n;
  };
  EXPECT_GT(dark_below_axis(unfold::render::render_precision_recall_plot(curves, with_text), with_text), 100);
  EXPECT_EQ(dark_below_axis(unfold::render::render_precision_recall_plot(curves, without_text), without_text), 0);
}

TEST(Plot, BadInputThrows) {
  using unfold::render::render_precision_recall_plot;
  EXPECT_EQ(error_of([] { render_precision_recall_plot({}); }), "plot: no curves to plot");
  EXPECT_EQ(error_of([] { render_precision_recall_plot({{"a", {0, 1}, {1}}}); }),
            "plot: curve 1 (a) has 2 recall but 1 precision values");
  EXPECT_EQ(error_of([] { render_precision_recall_plot({{"a", {0, 1}, {1, 0}}, {"", {}, {}}}); }),
            "plot: curve 2 has no points");
  EXPECT_EQ(error_of([] { render_precision_recall_plot({{"a", {0, 1.5}, {1, 0}}}); }),
            "plot: curve 1 (a): point 2 is not in [0, 1] x [0, 1]");
  EXPECT_NE(error_of([] { render_precision_recall_plot({{"a", {0, NAN}, {1, 0}}}); }).find("point 2"),
            std::string::npos);
  PlotOptions tiny;
  tiny.width = 50;
  EXPECT_NE(error_of([&] { render_precision_recall_plot({{"a", {0}, {1}}}, tiny); }).find("120..16384"),
            std::string::npos);
  PlotOptions wide_line;
  wide_line.line_width = 0;
  EXPECT_NE(error_of([&] { render_precision_recall_plot({{"a", {0}, {1}}}, wide_line); }).find("line_width"),
            std::string::npos);
}

// Precision-recall plots: axes, grid, anti-aliased curves and a legend; text by OpenCV (imgproc).
#include "unfold/render/plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>

#include "unfold/common/error.hpp"
#include "unfold/descriptor/opencv.hpp"

namespace unfold::render {
namespace {

constexpr const char* kContext = "plot";

using Rgb = std::array<std::uint8_t, 3>;

Rgb to_rgb(const Eigen::Vector3d& c) {
  Rgb out;
  for (int k = 0; k < 3; ++k) out[k] = static_cast<std::uint8_t>(std::lround(std::clamp(c[k], 0.0, 1.0) * 255));
  return out;
}

// The picture is an OpenCV 8-bit 3-channel image whose channels hold R, G, B in that order
// (nothing here reads them as OpenCV's BGR).
cv::Scalar colour(const Rgb& c) { return cv::Scalar(c[0], c[1], c[2]); }

void fill_rect(cv::Mat& img, int x0, int y0, int x1, int y1, const Rgb& c) {  // [x0, x1) x [y0, y1)
  const cv::Rect r = cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, img.cols, img.rows);
  if (r.area() > 0) img(r).setTo(colour(c));
}

// Text: OpenCV's Hershey simplex font, anti-aliased, its capitals about 7 x scale pixels high.
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
double font_scale(int scale) { return scale * 7.0 / 22.0; }  // the font's capitals are 22 units high at 1.0
int font_thickness(int scale) { return std::max(1, (scale + 1) / 3); }
int text_height(int scale) { return 7 * scale; }

int text_width(const std::string& text, int scale) {
  if (text.empty()) return 0;
  int baseline = 0;
  return cv::getTextSize(text, kFont, font_scale(scale), font_thickness(scale), &baseline).width;
}

/// Text with its top-left corner at (x, y); vertical = rotated 90 degrees counter-clockwise
/// (reading upwards), then (x, y) is the bottom-left corner of the unrotated text's box.
void draw_text(cv::Mat& img, int x, int y, const std::string& text, int scale, const Rgb& c, bool vertical = false) {
  if (text.empty()) return;
  const int descent = 3 * scale;  // room below the baseline for g, p, y
  if (!vertical) {
    cv::putText(img, text, cv::Point(x, y + text_height(scale)), kFont, font_scale(scale), colour(c),
                font_thickness(scale), cv::LINE_AA);
    return;
  }
  // Drawn on white, turned, then laid over the picture by the darker of the two (the text is dark).
  cv::Mat box(text_height(scale) + descent + 2, text_width(text, scale) + 2, img.type(), cv::Scalar::all(255));
  cv::putText(box, text, cv::Point(1, 1 + text_height(scale)), kFont, font_scale(scale), colour(c),
              font_thickness(scale), cv::LINE_AA);
  cv::rotate(box, box, cv::ROTATE_90_COUNTERCLOCKWISE);
  const cv::Rect target(x - 1, y - box.rows + 1, box.cols, box.rows);
  const cv::Rect inside = target & cv::Rect(0, 0, img.cols, img.rows);
  if (inside.area() == 0) return;
  cv::Mat roi = img(inside);
  cv::min(roi, box(cv::Rect(inside.x - target.x, inside.y - target.y, inside.width, inside.height)), roi);
}

/// The plot frame: the axis lines are the pixel columns x0 and x1 and rows y0 (top) and y1
/// (bottom); x1 - x0 and y1 - y0 are multiples of 10, so every 0.1 grid line falls on a pixel.
struct Layout {
  int x0, x1, y0, y1;
  int scale;  // font scale
};

Layout layout(const PlotOptions& o) {
  if (o.width < 120 || o.height < 120 || o.width > 16384 || o.height > 16384)
    throw Error(kContext, "the plot must be 120..16384 pixels wide and high, got " + std::to_string(o.width) + " x " +
                              std::to_string(o.height));
  if (!(o.line_width >= 1 && o.line_width <= 20))
    throw Error(kContext, "line_width must be 1..20 pixels");
  for (const Eigen::Vector3d& c : o.colors)
    if (!c.allFinite() || c.minCoeff() < 0 || c.maxCoeff() > 1) throw Error(kContext, "colours must be RGB in 0..1");
  Layout L;
  L.scale = std::max(1, static_cast<int>(std::lround(std::min(o.width, o.height) / 240.0)));
  const int s = L.scale, tick = 5;
  const int left = o.text ? 8 + 7 * s + 8 + text_width("0.0", s) + 5 + tick : 16;
  const int bottom = o.text ? tick + 5 + 7 * s + 8 + 7 * s + 8 : 16;
  const int top = o.text ? std::max(12, 4 * s) : 12, right = o.text ? std::max(16, text_width("0", s)) : 12;
  const int w = (o.width - left - right) / 10 * 10, h = (o.height - top - bottom) / 10 * 10;
  if (w < 10 || h < 10) throw Error(kContext, "the plot is too small for its axes");
  // Centre the frame in the space left over by the rounding.
  L.x0 = left + (o.width - left - right - w) / 2;
  L.y0 = top + (o.height - top - bottom - h) / 2;
  L.x1 = L.x0 + w;
  L.y1 = L.y0 + h;
  return L;
}

Eigen::Vector2d position(const Layout& L, double recall, double precision) {
  return {L.x0 + 0.5 + recall * (L.x1 - L.x0), L.y1 + 0.5 - precision * (L.y1 - L.y0)};
}

/// Anti-aliased polyline: per-pixel coverage from the distance of the pixel centre to the nearest
/// segment (max over segments, so joints are not blended twice), then one blend per pixel.
/// Not cv::polylines: its thickness is a whole number and its anti-aliased lines come out wider
/// than it (thickness 1, 2, 3 cover 2, 4 and 6 pixel rows at least half), where `width` is the
/// curve's width in pixels, fractions included.
void draw_polyline(cv::Mat& img, const std::vector<Eigen::Vector2d>& points, double width, const Rgb& colour,
                   std::vector<float>& coverage) {
  const double hw = width / 2;
  std::fill(coverage.begin(), coverage.end(), 0.0f);
  int bx0 = img.cols, by0 = img.rows, bx1 = -1, by1 = -1;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector2d a = points[k], b = points[k + 1 < points.size() ? k + 1 : k];
    const int xa = std::max(0, static_cast<int>(std::floor(std::min(a.x(), b.x()) - hw - 1)));
    const int xb = std::min(img.cols - 1, static_cast<int>(std::ceil(std::max(a.x(), b.x()) + hw + 1)));
    const int ya = std::max(0, static_cast<int>(std::floor(std::min(a.y(), b.y()) - hw - 1)));
    const int yb = std::min(img.rows - 1, static_cast<int>(std::ceil(std::max(a.y(), b.y()) + hw + 1)));
    const Eigen::Vector2d ab = b - a;
    const double len2 = ab.squaredNorm();
    for (int y = ya; y <= yb; ++y)
      for (int x = xa; x <= xb; ++x) {
        const Eigen::Vector2d p(x + 0.5, y + 0.5);
        const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
        const double d = (p - (a + t * ab)).norm();
        const double c = std::clamp(hw + 0.5 - d, 0.0, 1.0);
        float& slot = coverage[static_cast<std::size_t>(y) * img.cols + x];
        if (c > slot) slot = static_cast<float>(c);
      }
    bx0 = std::min(bx0, xa), by0 = std::min(by0, ya), bx1 = std::max(bx1, xb), by1 = std::max(by1, yb);
  }
  for (int y = by0; y <= by1; ++y)
    for (int x = bx0; x <= bx1; ++x) {
      const float c = coverage[static_cast<std::size_t>(y) * img.cols + x];
      if (c <= 0) continue;
      cv::Vec3b& pixel = img.at<cv::Vec3b>(y, x);
      for (int k = 0; k < 3; ++k) pixel[k] = static_cast<std::uint8_t>(std::lround(pixel[k] * (1 - c) + colour[k] * c));
    }
}

const std::vector<Eigen::Vector3d>& default_palette() {
  static const std::vector<Eigen::Vector3d> palette = [] {
    const int c[10][3] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44},  {214, 39, 40}, {148, 103, 189},
                          {140, 86, 75},  {227, 119, 194}, {20, 20, 20}, {188, 189, 34}, {23, 190, 207}};
    std::vector<Eigen::Vector3d> p;
    for (const auto& rgb : c) p.emplace_back(rgb[0] / 255.0, rgb[1] / 255.0, rgb[2] / 255.0);
    return p;
  }();
  return palette;
}

std::string format_tick(int k) {  // k / 10
  if (k == 0) return "0";
  if (k == 10) return "1";
  return "0." + std::to_string(k);
}

}  // namespace

Eigen::Vector2d plot_position(double recall, double precision, const PlotOptions& options) {
  return position(layout(options), recall, precision);
}

Image render_precision_recall_plot(const std::vector<PrCurve>& curves, const PlotOptions& options) {
  const Layout L = layout(options);
  if (curves.empty()) throw Error(kContext, "no curves to plot");
  for (std::size_t i = 0; i < curves.size(); ++i) {
    const PrCurve& c = curves[i];
    const std::string which = "curve " + std::to_string(i + 1) + (c.name.empty() ? "" : " (" + c.name + ")");
    if (c.recall.size() != c.precision.size())
      throw Error(kContext, which + " has " + std::to_string(c.recall.size()) + " recall but " +
                                std::to_string(c.precision.size()) + " precision values");
    if (c.recall.empty()) throw Error(kContext, which + " has no points");
    for (std::size_t k = 0; k < c.recall.size(); ++k)
      for (double v : {c.recall[k], c.precision[k]})
        if (!std::isfinite(v) || v < 0 || v > 1)
          throw Error(kContext, which + ": point " + std::to_string(k + 1) + " is not in [0, 1] x [0, 1]");
  }

  cv::Mat img(options.height, options.width, CV_8UC3, cv::Scalar::all(255));
  const Rgb grid{225, 225, 225}, axis{40, 40, 40}, text{30, 30, 30};
  const int s = L.scale, tick = 5;

  // Grid, frame, ticks.
  for (int k = 1; k < 10; ++k) {
    const int gx = L.x0 + k * (L.x1 - L.x0) / 10, gy = L.y1 - k * (L.y1 - L.y0) / 10;
    fill_rect(img, gx, L.y0, gx + 1, L.y1, grid);
    fill_rect(img, L.x0, gy, L.x1, gy + 1, grid);
  }
  fill_rect(img, L.x0, L.y0, L.x1 + 1, L.y0 + 1, axis);
  fill_rect(img, L.x0, L.y1, L.x1 + 1, L.y1 + 1, axis);
  fill_rect(img, L.x0, L.y0, L.x0 + 1, L.y1 + 1, axis);
  fill_rect(img, L.x1, L.y0, L.x1 + 1, L.y1 + 1, axis);
  for (int k = 0; k <= 10; ++k) {
    const int gx = L.x0 + k * (L.x1 - L.x0) / 10, gy = L.y1 - k * (L.y1 - L.y0) / 10;
    const int len = k % 2 == 0 ? tick : tick - 2;
    fill_rect(img, gx, L.y1 + 1, gx + 1, L.y1 + 1 + len, axis);
    fill_rect(img, L.x0 - len, gy, L.x0, gy + 1, axis);
    if (options.text && k % 2 == 0) {
      const std::string label = format_tick(k);
      const int w = text_width(label, s);
      draw_text(img, gx - w / 2, L.y1 + 1 + tick + 4, label, s, text);
      draw_text(img, L.x0 - tick - 4 - w, gy - 7 * s / 2, label, s, text);
    }
  }
  if (options.text) {
    const int xw = text_width(options.x_label, s), yw = text_width(options.y_label, s);
    draw_text(img, (L.x0 + L.x1) / 2 - xw / 2, L.y1 + 1 + tick + 4 + 7 * s + 7, options.x_label, s, text);
    draw_text(img, 8, (L.y0 + L.y1) / 2 + yw / 2, options.y_label, s, text, /*vertical=*/true);
  }

  // Curves, in order (later ones on top).
  const std::vector<Eigen::Vector3d>& palette = options.colors.empty() ? default_palette() : options.colors;
  std::vector<float> coverage(static_cast<std::size_t>(img.cols) * img.rows, 0.0f);
  for (std::size_t i = 0; i < curves.size(); ++i) {
    std::vector<Eigen::Vector2d> points;
    for (std::size_t k = 0; k < curves[i].recall.size(); ++k)
      points.push_back(position(L, curves[i].recall[k], curves[i].precision[k]));
    draw_polyline(img, points, options.line_width, to_rgb(palette[i % palette.size()]), coverage);
  }

  // Legend, in the upper right of the plot area.
  const bool named = std::any_of(curves.begin(), curves.end(), [](const PrCurve& c) { return !c.name.empty(); });
  if (options.legend && (named || curves.size() >= 2)) {
    const int pad = 6, swatch = std::max(16, 10 * s), row = std::max(7 * s, 6) + 6;
    int name_width = 0;
    if (options.text)
      for (const PrCurve& c : curves) name_width = std::max(name_width, text_width(c.name, s));
    const int max_width = L.x1 - L.x0 - 16;
    int box_w = pad + swatch + (name_width > 0 ? pad + name_width : 0) + pad;
    box_w = std::min(box_w, max_width);
    const int rows = std::min<int>(static_cast<int>(curves.size()), std::max(1, (L.y1 - L.y0 - 16 - 2 * pad) / row));
    const int box_h = 2 * pad + rows * row - 6;
    const int bx1 = L.x1 - 8, bx0 = bx1 - box_w, by0 = L.y0 + 8;
    fill_rect(img, bx0, by0, bx1, by0 + box_h, {255, 255, 255});
    fill_rect(img, bx0, by0, bx1, by0 + 1, {150, 150, 150});
    fill_rect(img, bx0, by0 + box_h - 1, bx1, by0 + box_h, {150, 150, 150});
    fill_rect(img, bx0, by0, bx0 + 1, by0 + box_h, {150, 150, 150});
    fill_rect(img, bx1 - 1, by0, bx1, by0 + box_h, {150, 150, 150});
    const int name_room = box_w - 3 * pad - swatch;
    for (int r = 0; r < rows; ++r) {
      const int y = by0 + pad + r * row, mid = y + (row - 6) / 2;
      const Rgb colour = to_rgb(palette[r % palette.size()]);
      const int thick = std::max(3, static_cast<int>(std::lround(options.line_width)));
      fill_rect(img, bx0 + pad, mid - thick / 2, bx0 + pad + swatch, mid - thick / 2 + thick, colour);
      if (options.text && !curves[r].name.empty() && name_room > 0) {
        std::string name = curves[r].name;
        while (!name.empty() && text_width(name, s) > name_room) name.pop_back();
        draw_text(img, bx0 + 2 * pad + swatch, mid - 7 * s / 2, name, s, text);
      }
    }
  }
  Image out;
  out.width = img.cols;
  out.height = img.rows;
  out.rgb.assign(img.data, img.data + img.total() * img.elemSize());
  return out;
}

}  // namespace unfold::render

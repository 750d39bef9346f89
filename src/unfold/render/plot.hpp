#pragma once
// Precision-recall plots as RGB images (render::Image; write them with render::write_png).
// White background, a square-ish plot area with axes from 0 to 1, tick marks and light grid lines
// every 0.1, tick labels every 0.2 and axis titles in OpenCV's Hershey simplex font (printable
// ASCII), one anti-aliased polyline per curve in a distinct colour, and a legend (colour
// swatch + curve name, cut to fit) in the upper right of the plot area. Deterministic: the same
// input gives the same pixels.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "unfold/render/render.hpp"

namespace unfold::render {

/// One curve: recall[i], precision[i] (both 0..1) are its points, joined in the given order.
struct PrCurve {
  std::string name;  ///< legend text (may be empty: swatch only)
  std::vector<double> recall, precision;
};

/// Size and labels of a precision-recall plot.
struct PlotOptions {
  int width = 640, height = 480;  ///< pixels, each at least 120
  /// Colour of curve i is colors[i % size] (RGB 0..1); empty = the built-in palette of 10 distinct
  /// colours (blue, orange, green, red, purple, brown, pink, black, olive, cyan), cycled.
  std::vector<Eigen::Vector3d> colors;
  double line_width = 2.5;  ///< curve width, pixels, 1..20
  bool legend = true;       ///< the legend box (only drawn when at least one curve has a name or there are >= 2 curves)
  bool text = true;         ///< tick labels, axis titles and legend names (false: none, legend swatches only)
  std::string x_label = "Recall", y_label = "Precision";
};

/// The picture. Throws unfold::Error("plot", "...") when there is no curve, a curve has no points
/// or recall and precision of different lengths, a value is not finite or outside [0, 1], or an
/// option is out of range.
Image render_precision_recall_plot(const std::vector<PrCurve>& curves, const PlotOptions& options = {});

/// Pixel position (x to the right, y down, pixel centres at integer + 0.5) of the data point
/// (recall, precision) in a plot made with these options. Throws like render_precision_recall_plot
/// on bad options.
Eigen::Vector2d plot_position(double recall, double precision, const PlotOptions& options = {});

}  // namespace unfold::render

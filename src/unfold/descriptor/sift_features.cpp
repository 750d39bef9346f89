#include "unfold/descriptor/sift_features.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

#include "unfold/common/error.hpp"
#include "unfold/descriptor/byte_format.hpp"
#include "unfold/descriptor/opencv.hpp"
#include "unfold/descriptor/view_sphere.hpp"

namespace unfold::descriptor {
namespace {

using detail::get_u32;
using detail::put_u32;

using DescriptorRow = std::array<std::uint8_t, 128>;

void check_options(const SiftOptions& o) {
  const std::string c = "sift_features";
  if (o.max_features_per_view < 0) throw Error(c, "max_features_per_view must be >= 0");
  if (o.octave_layers < 1 || o.octave_layers > 16) throw Error(c, "octave_layers must be 1..16");
  if (!(o.contrast_threshold >= 0.0) || !std::isfinite(o.contrast_threshold))
    throw Error(c, "contrast_threshold must be finite and >= 0");
  if (!(o.edge_threshold > 0.0) || !std::isfinite(o.edge_threshold))
    throw Error(c, "edge_threshold must be finite and > 0");
  if (!(o.sigma > 0.0) || !std::isfinite(o.sigma)) throw Error(c, "sigma must be finite and > 0");
  if (o.image_size < 8 || o.image_size > 4096) throw Error(c, "image_size must be 8..4096");
}

/// The descriptors of one image, sorted lexicographically.
std::vector<DescriptorRow> image_descriptors(const DepthImage& image, const SiftOptions& o) {
  std::vector<std::uint8_t> gray = depth_to_gray8(image);
  const cv::Mat mat(image.size, image.size, CV_8U, gray.data());
  cv::Ptr<cv::SIFT> sift =
      cv::SIFT::create(o.max_features_per_view, o.octave_layers, o.contrast_threshold, o.edge_threshold, o.sigma, CV_8U);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat desc;
  sift->detectAndCompute(mat, cv::noArray(), keypoints, desc);
  std::vector<DescriptorRow> rows(static_cast<std::size_t>(desc.rows));
  if (desc.rows > 0 && (desc.cols != 128 || desc.type() != CV_8U))
    throw Error("sift_features", "unexpected OpenCV descriptor layout");
  for (int i = 0; i < desc.rows; ++i) std::memcpy(rows[i].data(), desc.ptr<std::uint8_t>(i), 128);
  if (o.max_features_per_view > 0 && static_cast<int>(rows.size()) > o.max_features_per_view) {
    // OpenCV keeps ties at the cut; keep exactly the strongest max_features_per_view.
    std::vector<int> order(rows.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      if (keypoints[a].response != keypoints[b].response) return keypoints[a].response > keypoints[b].response;
      return rows[a] < rows[b];
    });
    std::vector<DescriptorRow> kept;
    for (int i = 0; i < o.max_features_per_view; ++i) kept.push_back(rows[order[i]]);
    rows = std::move(kept);
  }
  std::sort(rows.begin(), rows.end());
  return rows;
}

constexpr char kMagic[4] = {'U', 'F', 'V', 'F'};
constexpr std::uint32_t kVersion = 1;

}  // namespace

std::vector<std::uint8_t> depth_to_gray8(const DepthImage& image) {
  std::vector<std::uint8_t> gray(image.depth.size());
  for (std::size_t i = 0; i < gray.size(); ++i) {
    const float d = image.depth[i];
    if (!(d > 0.0f)) {
      gray[i] = 0;
    } else {
      const long v = std::lround(255.0f * std::min(d, 1.0f));
      gray[i] = static_cast<std::uint8_t>(std::clamp(v, 1L, 255L));
    }
  }
  return gray;
}

ViewFeatures sift_features(const std::vector<DepthImage>& images, const SiftOptions& options) {
  check_options(options);
  for (std::size_t k = 0; k < images.size(); ++k) {
    const DepthImage& im = images[k];
    if (im.size < 8 || im.depth.size() != static_cast<std::size_t>(im.size) * im.size)
      throw Error("sift_features", "image " + std::to_string(k) + " is not a square of size >= 8 with size^2 values");
  }
  std::vector<std::vector<DescriptorRow>> per_view(images.size());
  tbb::parallel_for(std::size_t{0}, images.size(),
                    [&](std::size_t k) { per_view[k] = image_descriptors(images[k], options); });
  std::size_t total = 0;
  for (const auto& rows : per_view) total += rows.size();
  ViewFeatures out;
  out.view.reserve(total);
  out.descriptors.resize(static_cast<Eigen::Index>(total), 128);
  Eigen::Index r = 0;
  for (std::size_t k = 0; k < per_view.size(); ++k)
    for (const DescriptorRow& row : per_view[k]) {
      out.view.push_back(static_cast<int>(k));
      std::memcpy(out.descriptors.row(r++).data(), row.data(), 128);
    }
  return out;
}

ViewFeatures cmbof_features(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const SiftOptions& options) {
  check_options(options);
  const Eigen::MatrixXd W = normalize_pose(V, F);
  return sift_features(render_depth_images(W, F, cmbof_cameras(), options.image_size, options.framing), options);
}

std::string to_bytes(const ViewFeatures& features) {
  const std::size_t n = features.view.size();
  if (static_cast<std::size_t>(features.descriptors.rows()) != n)
    throw Error("view features", "descriptors and view have different numbers of rows");
  std::string s = detail::blob_header(kMagic, kVersion);
  s.reserve(12 + n * (4 + 128));
  put_u32(s, static_cast<std::uint32_t>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const int v = features.view[i];
    if (v < 0 || (i > 0 && v < features.view[i - 1]))
      throw Error("view features", "views negative or out of order at row " + std::to_string(i));
    put_u32(s, static_cast<std::uint32_t>(v));
  }
  if (n > 0) s.append(reinterpret_cast<const char*>(features.descriptors.data()), n * 128);
  return s;
}

ViewFeatures view_features_from_bytes(std::string_view bytes) {
  const std::string c = "view features";
  detail::check_blob_header(bytes, 12, kMagic, kVersion, c, "view-features");
  const std::uint64_t n = get_u32(bytes, 8);
  detail::check_blob_size(bytes, 12 + n * (4 + 128), n, "rows", c);
  ViewFeatures out;
  out.view.resize(n);
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::uint32_t v = get_u32(bytes, 12 + 4 * i);
    if (v > 0x7FFFFFFFu || (i > 0 && static_cast<int>(v) < out.view[i - 1]))
      throw Error(c, "views out of order at row " + std::to_string(i));
    out.view[i] = static_cast<int>(v);
  }
  out.descriptors.resize(static_cast<Eigen::Index>(n), 128);
  if (n > 0) std::memcpy(out.descriptors.data(), bytes.data() + 12 + 4 * n, n * 128);
  return out;
}

}  // namespace unfold::descriptor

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

// 128 descriptor bytes, then the keypoint's octave + 1 and its radius byte (ViewFeatures::radius),
// so rows sort by descriptor first.
using DescriptorRow = std::array<std::uint8_t, 130>;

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
  if (o.dense_step < 0) throw Error(c, "dense_step must be >= 0");
  if (!(o.dense_size >= 2.0 * o.sigma) || !std::isfinite(o.dense_size))
    throw Error(c, "dense_size must be finite and >= 2 sigma (the image's own blur)");
  if (!(o.upsampled_min_response >= 0) || !std::isfinite(o.upsampled_min_response))
    throw Error(c, "upsampled_min_response must be finite and >= 0");
  if (o.max_features_per_view > 0 && (o.dense_step > 0 || !o.upsampled_octave))
    throw Error(c, "max_features_per_view works only with SIFT's detector and its upsampled octave (cv::SIFT cuts "
                   "before the octave filter, and dense keypoints have no response)");
}

/// Keypoints on a grid of `step` pixels over the covered pixels of gray, of diameter `size`, in
/// cv::SIFT's conventions: the octave and layer of its pyramid whose blur matches the size (SIFT's
/// size = 2 sigma 2^(octave + layer / layers)), and the angle of the peak of a 36-bin
/// gradient-orientation histogram around the point with SIFT's window (Gaussian of 1.5 x the
/// keypoint's blur size / 2, on the image blurred by size / 2); unlike SIFT's detector, without
/// smoothing the histogram, interpolating the peak or adding keypoints for secondary peaks, so the
/// angle is a 10-degree bin's centre.
std::vector<cv::KeyPoint> dense_keypoints(const cv::Mat& gray, const SiftOptions& o) {
  const double t = std::log2(o.dense_size / (2.0 * o.sigma));
  int octave = static_cast<int>(std::floor(t));
  const int layer = static_cast<int>(std::lround(o.octave_layers * (t - octave)));  // 0..layers: all in the pyramid
  cv::Mat f, blurred, gx, gy;
  gray.convertTo(f, CV_32F, 1.0 / 255.0);
  const double window_sigma = 1.5 * o.dense_size / 2.0;  // cv::SIFT: 1.5 x the keypoint's blur, size / 2
  cv::GaussianBlur(f, blurred, cv::Size(), o.dense_size / 2.0);
  cv::Sobel(blurred, gx, CV_32F, 1, 0);
  cv::Sobel(blurred, gy, CV_32F, 0, 1);
  const int radius = static_cast<int>(std::lround(3.0 * window_sigma));
  std::vector<cv::KeyPoint> points;
  for (int y = o.dense_step / 2; y < gray.rows; y += o.dense_step)
    for (int x = o.dense_step / 2; x < gray.cols; x += o.dense_step) {
      if (gray.at<std::uint8_t>(y, x) == 0) continue;
      double hist[36] = {};
      for (int dy = -radius; dy <= radius; ++dy)
        for (int dx = -radius; dx <= radius; ++dx) {
          const int yy = y + dy, xx = x + dx;
          if (yy < 0 || xx < 0 || yy >= gray.rows || xx >= gray.cols) continue;
          const double u = gx.at<float>(yy, xx), v = -gy.at<float>(yy, xx);  // v: upwards, as SIFT's dy
          const double m = std::hypot(u, v);
          if (m == 0.0) continue;
          double deg = std::atan2(v, u) * 180.0 / M_PI;
          if (deg < 0) deg += 360.0;
          hist[static_cast<int>(deg / 10.0) % 36] += m * std::exp(-(dx * dx + dy * dy) / (2.0 * window_sigma * window_sigma));
        }
      const int peak = static_cast<int>(std::max_element(hist, hist + 36) - hist);
      cv::KeyPoint kp(static_cast<float>(x), static_cast<float>(y), static_cast<float>(o.dense_size));
      const float angle = 360.0f - 10.0f * static_cast<float>(peak) - 5.0f;
      kp.angle = angle >= 360.0f ? angle - 360.0f : angle;
      kp.octave = octave | (layer << 8);
      points.push_back(kp);
    }
  return points;
}

/// The descriptors of one image, sorted lexicographically.
std::vector<DescriptorRow> image_descriptors(const DepthImage& image, const SiftOptions& o) {
  std::vector<std::uint8_t> gray = depth_to_gray8(image);
  const cv::Mat mat(image.size, image.size, CV_8U, gray.data());
  cv::Ptr<cv::SIFT> sift =
      cv::SIFT::create(o.max_features_per_view, o.octave_layers, o.contrast_threshold, o.edge_threshold, o.sigma, CV_8U);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat desc;
  if (o.dense_step > 0) {
    keypoints = dense_keypoints(mat, o);
    sift->detectAndCompute(mat, cv::noArray(), keypoints, desc, /*useProvidedKeypoints=*/true);
  } else {
    sift->detectAndCompute(mat, cv::noArray(), keypoints, desc);
  }
  if (!o.upsampled_octave || o.upsampled_min_response > 0) {
    // The low byte of cv::KeyPoint::octave is the signed octave index; -1 is the doubled image.
    std::vector<cv::KeyPoint> kept_points;
    cv::Mat kept_desc;
    for (int i = 0; i < desc.rows; ++i)
      if (static_cast<std::int8_t>(keypoints[i].octave & 255) >= 0 ||
          (o.upsampled_octave && keypoints[i].response >= o.upsampled_min_response)) {
        kept_points.push_back(keypoints[i]);
        kept_desc.push_back(desc.row(i));
      }
    keypoints = std::move(kept_points);
    desc = kept_desc;
  }
  std::vector<DescriptorRow> rows(static_cast<std::size_t>(desc.rows));
  if (desc.rows > 0 && (desc.cols != 128 || desc.type() != CV_8U))
    throw Error("sift_features", "unexpected OpenCV descriptor layout");
  const double centre = 0.5 * (image.size - 1);  // OpenCV puts pixel x's centre at x
  for (int i = 0; i < desc.rows; ++i) {
    std::memcpy(rows[i].data(), desc.ptr<std::uint8_t>(i), 128);
    rows[i][128] = static_cast<std::uint8_t>(static_cast<std::int8_t>(keypoints[i].octave & 255) + 1);
    const double r = std::hypot(keypoints[i].pt.x - centre, keypoints[i].pt.y - centre) / (0.5 * image.size);
    rows[i][129] = static_cast<std::uint8_t>(std::clamp(std::lround(180.0 * r), 0L, 255L));
  }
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
  out.octave.reserve(total);
  out.radius.reserve(total);
  out.descriptors.resize(static_cast<Eigen::Index>(total), 128);
  Eigen::Index r = 0;
  for (std::size_t k = 0; k < per_view.size(); ++k)
    for (const DescriptorRow& row : per_view[k]) {
      out.view.push_back(static_cast<int>(k));
      out.octave.push_back(static_cast<std::int8_t>(int(row[128]) - 1));
      out.radius.push_back(row[129]);
      std::memcpy(out.descriptors.row(r++).data(), row.data(), 128);
    }
  return out;
}

ViewFeatures cmbof_features(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const SiftOptions& options) {
  check_options(options);
  const Eigen::MatrixXd W = normalize_pose(V, F, options.pose);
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

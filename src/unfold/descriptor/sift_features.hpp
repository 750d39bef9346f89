#pragma once
// SIFT features of the CM-BOF depth images [Lian et al. 2010] (OpenCV's cv::SIFT, Lowe 2004), one
// bag of 128-byte descriptors per view, and their serialization.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "unfold/descriptor/depth_images.hpp"

namespace unfold::descriptor {

/// The SIFT descriptors of all views of one shape. Row i of descriptors (128 bytes, OpenCV's
/// scaling: each entry of the normalized, clipped descriptor times 512, saturated to 0..255)
/// belongs to view view[i]; views are in increasing order and, within a view, rows are sorted
/// lexicographically (so the result does not depend on OpenCV's keypoint order).
struct ViewFeatures {
  std::vector<int> view;
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 128, Eigen::RowMajor> descriptors;
  /// The octave of each row's keypoint in cv::SIFT's pyramid (-1 = the doubled image, 0 = the
  /// image, k = 2^k times coarser): its scale relative to the view. Empty when unknown: to_bytes
  /// does not store it.
  std::vector<std::int8_t> octave;
  /// Each row's keypoint distance from the picture's centre, in units of the half-side / 180
  /// (0 .. 255, so 1.0 is 180): where in the view the feature lies, unchanged when the view turns
  /// by quarter turns. Empty when unknown, like octave.
  std::vector<std::uint8_t> radius;

  int rows() const { return static_cast<int>(view.size()); }  ///< features in all views
};

/// OpenCV SIFT's detector settings for the depth images.
struct SiftOptions {
  /// Keep at most this many features per view (the strongest by contrast response);
  /// 0 = all that OpenCV finds.
  int max_features_per_view = 0;
  int octave_layers = 3;              ///< cv::SIFT nOctaveLayers (Lowe: 3)
  /// cv::SIFT contrastThreshold. 0 keeps every scale-space extremum, like VLFeat's default peak
  /// threshold (0), which the public CM-BOF re-implementation runs with; OpenCV's default is 0.04.
  double contrast_threshold = 0.0;
  /// cv::SIFT edgeThreshold: extrema whose principal curvature ratio exceeds it are dropped as
  /// edge-like. 5 (OpenCV and VLFeat default 10) keeps the blob- and corner-like ones (limb ends,
  /// junctions) and drops most points along a silhouette's straight edges, which all look alike.
  /// Descriptor cmbof-3; the choice and its cost are in the README (bench/cmbof_variants).
  double edge_threshold = 5.0;
  double sigma = 1.6;                 ///< cv::SIFT sigma (OpenCV default)
  /// Keep the keypoints of the octave at twice the image's resolution, which cv::SIFT always
  /// builds (its first octave is -1). false drops them, as VLFeat's default first octave (0) never
  /// builds that octave (only with max_features_per_view 0). Experimental (bench/cmbof_variants).
  bool upsampled_octave = true;
  /// With upsampled_octave: drop that octave's keypoints whose contrast response (OpenCV's, depth
  /// units of 1/255 per grey level) is below this; 0 keeps all. Many of them follow the 8-bit
  /// depth's one-grey-level steps inside smooth silhouettes. Experimental (bench/cmbof_variants).
  double upsampled_min_response = 0.0;
  /// Dense sampling [Furuya and Ohbuchi 2009] when > 0: instead of scale-space extrema, a keypoint
  /// every dense_step pixels (grid) on the covered pixels, of diameter dense_size pixels, each
  /// turned to the dominant gradient direction around it (so that a feature turns with the
  /// picture, as clock matching needs). Only with max_features_per_view 0. Experimental
  /// (bench/cmbof_variants).
  int dense_step = 0;
  double dense_size = 32.0;  ///< keypoint diameter of dense sampling (pixels), >= 2 sigma
  int image_size = 256;               ///< depth image size used by cmbof_features (pixels)
  /// What each depth image of cmbof_features shows: every view framed on the surface's own
  /// bounding square with a 5 % border. Against the unit sphere's square (ViewFraming{}), on the
  /// stored canonical poses (bench/cmbof_variants): McGill first tier 79.9 -> 80.5, second tier
  /// 91.8 -> 92.9; all 506 models 68.6 -> 70.1, 82.7 -> 83.7 (snakes and spectacles seen end-on
  /// were a few pixels wide).
  ViewFraming framing{0.05, true};
  /// The pose the views of cmbof_features are rendered in.
  PoseNormalization pose = PoseNormalization::pca;
};

/// The 8-bit image SIFT sees: pixel = round(255 * depth), at least 1 on covered pixels
/// (background stays 0), so the full depth range [0, 1] uses the full grey range.
std::vector<std::uint8_t> depth_to_gray8(const DepthImage& image);

/// SIFT descriptors of every image (image k = view k). cv::SIFT::detectAndCompute on
/// depth_to_gray8 of each image, parallel over images (oneTBB); deterministic.
/// Throws unfold::Error("sift_features", ...) for an image whose depth does not hold size^2 values
/// or for bad options.
ViewFeatures sift_features(const std::vector<DepthImage>& images, const SiftOptions& options = {});

/// normalize_pose(V, F, options.pose) + render_depth_images(cmbof_cameras(), options.image_size, options.framing) + sift_features
/// of the surface V (n x 3, units) and F (m x 3): the 66-view CM-BOF features of a shape.
/// Throws unfold::Error as those do.
ViewFeatures cmbof_features(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const SiftOptions& options = {});

/// Little-endian binary form: "UFVF", u32 version (1), u32 rows, rows x u32 view, rows x 128 bytes.
std::string to_bytes(const ViewFeatures& features);
/// Inverse of to_bytes. Throws unfold::Error("view features", ...) for a wrong magic, version or
/// size, or views out of order.
ViewFeatures view_features_from_bytes(std::string_view bytes);

}  // namespace unfold::descriptor

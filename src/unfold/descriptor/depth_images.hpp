#pragma once
// Pose normalization and depth images for CM-BOF [Lian et al. 2010]: the shape is moved into its
// area-weighted principal frame and scaled into the unit ball, then rendered orthographically
// by the 66 cameras of cmbof_cameras() into depth images. Software z-buffer rasterizer
// with exact fixed-point edge functions (no cracks between triangles), parallel over views
// (oneTBB); the output is deterministic whatever the thread count.
#include <Eigen/Core>
#include <vector>

namespace unfold::descriptor {

/// V (n x 3, units) moved into the canonical CM-BOF pose: translated so that the area-weighted
/// centroid of the surface (V, F m x 3) is at the origin, rotated into its area-weighted
/// principal frame (unfold::align::principal_frame(V, F): the axes of decreasing variance become
/// x, y, z; a proper rotation, the axis signs are arbitrary and left to clock matching), and
/// scaled so that the vertex of F farthest from the origin is at distance 1 (vertices not used by
/// F are moved along but ignored for the scale). Returns n x 3, unitless.
/// Throws unfold::Error("normalize_pose", ...) for a mesh unfold::render::validate_mesh rejects.
Eigen::MatrixXd normalize_pose(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

/// How a pose is normalized before its views are rendered.
enum class PoseNormalization {
  pca,  ///< normalize_pose: the area-weighted principal frame
  /// Lian et al.'s CM-BOF: the principal frame or the rectilinear one (unfold::align::
  /// rectilinear_frame, the rotation of least projected area), whichever shows fewer covered
  /// pixels in its three axis views (256 x 256, unit square); the principal frame on ties.
  pca_or_rectilinear,
};

/// normalize_pose with the rotation chosen by `mode` (the same centre and scale rule).
/// Throws as normalize_pose does, and unfold::Error("rectilinearity", ...) for a surface of zero area.
Eigen::MatrixXd normalize_pose(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, PoseNormalization mode);

/// A square depth image: size x size pixels, row-major, rows top to bottom:
/// depth[y * size + x]. 0 = background (no surface); a covered pixel holds (1 + p.v) / 2 of the
/// nearest surface point p seen along viewpoint v, clamped to [2^-16, 1]: larger = nearer to the
/// camera, 1 = at distance 1 from the origin towards the camera.
struct DepthImage {
  int size = 0;
  std::vector<float> depth;

  float at(int x, int y) const { return depth[static_cast<std::size_t>(y) * size + x]; }
};

/// What each picture shows: by default the square [-1, 1]^2 of the picture plane (the unit
/// sphere of a normalized pose, at one scale in every view).
struct ViewFraming {
  /// Empty border as a fraction of the picture's half-width (the square's half-side maps to
  /// 1 - margin).
  double margin = 0.0;
  /// Frame each view on the surface's own bounding square in that view instead, so thin or
  /// elongated shapes fill the picture seen end-on as well as side-on.
  bool fit_each_view = false;
};

/// The camera of one view: unit vectors, right-handed picture (right = -towards x up).
struct DepthCamera {
  Eigen::Vector3d towards;  ///< the viewpoint: from the origin towards the camera
  Eigen::Vector3d up;       ///< picture up, orthogonal to towards
  Eigen::Vector3d right;    ///< picture right = (-towards) x up
};

/// The camera for the viewpoint direction v (any length, non-zero) with picture-up `up` made
/// orthogonal to v; up = zero: +z made orthogonal to v, or +y when |v.z| > 0.9 |v|.
/// Throws unfold::Error("depth_camera", ...) for a zero or non-finite v, or an up parallel to v.
DepthCamera depth_camera(const Eigen::Vector3d& v, const Eigen::Vector3d& up = Eigen::Vector3d::Zero());

/// The 66 CM-BOF cameras: cmbof_viewpoints() with cmbof_view_up_vectors(), so that the images of
/// a shape turned by an octahedral rotation are the shape's images permuted (cmbof_view_permutations)
/// and turned in the picture by multiples of 90 degrees (exactly, pixel for pixel, up to rounding
/// of the rasterizer's fixed-point coordinates).
std::vector<DepthCamera> cmbof_cameras();

/// Depth images of the surface (V_normalized n x 3, F m x 3; usually normalize_pose output) seen
/// by each camera: orthographic, looking from camera.towards towards the origin, the picture
/// covering [-1, 1]^2 in (right, up) coordinates, pixel (x, y) sampled at its centre
/// (-1 + (2x + 1) / size, 1 - (2y + 1) / size). Every triangle is drawn whatever its orientation;
/// surface outside [-1, 1]^2 is cut off. `framing` scales (right, up) by 1 - margin first, and
/// with fit_each_view centres and scales them per camera so that the surface's bounding square in
/// that view becomes [-(1 - margin), 1 - margin]^2 (depth keeps its common scale). Vertices not
/// used by F are ignored (as normalize_pose ignores them for the scale). Returns one
/// size x size image per camera, in order. Throws unfold::Error("render_depth_images", ...) for a
/// mesh validate_mesh rejects, a vertex of F farther than 2 from the origin, a camera that is not
/// orthonormal, size outside 8..4096 or a margin outside [0, 1).
std::vector<DepthImage> render_depth_images(const Eigen::MatrixXd& V_normalized, const Eigen::MatrixXi& F,
                                            const std::vector<DepthCamera>& cameras, int size = 256,
                                            const ViewFraming& framing = {});

/// Same with depth_camera(viewpoints.row(k)) (default up rule) for each row of viewpoints (k x 3,
/// e.g. cmbof_viewpoints()). Note: cmbof_features renders with cmbof_cameras() instead, whose up
/// vectors follow the octahedral rotations.
std::vector<DepthImage> render_depth_images(const Eigen::MatrixXd& V_normalized, const Eigen::MatrixXi& F,
                                            const Eigen::Matrix<double, Eigen::Dynamic, 3>& viewpoints,
                                            int size = 256);

}  // namespace unfold::descriptor

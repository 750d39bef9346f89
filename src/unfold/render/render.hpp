#pragma once
// Offscreen software rendering of triangle meshes into RGB8 images (no display, no GPU), for
// pictures of inputs and canonical poses. libigl-style: plain Eigen matrices in, an image out.
//
// Orthographic camera, z-buffer rasterization with exact fixed-point edge functions (no cracks
// between triangles), smooth per-vertex-normal shading (a headlight from the camera, a fill light
// from the upper left, a Blinn-Phong highlight), two-sided lighting (back faces are lit like front
// faces, so open or inconsistently oriented meshes look right), supersampling anti-aliasing.
// Several meshes are drawn side by side, each in its own panel. Output is deterministic: the same
// input gives the same bytes whatever the thread count.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace unfold::render {

/// width x height pixels, 3 bytes (R, G, B) each, rows top to bottom: rgb[3 * (y * width + x) + c].
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  /// Per mesh (panel) of render_meshes: how many pixels show it (at least one of their samples).
  /// 0 means a blank panel: a flat mesh seen exactly edge-on, say.
  std::vector<std::int64_t> covered_pixels;

  std::array<std::uint8_t, 3> at(int x, int y) const {
    const std::size_t i = 3 * (static_cast<std::size_t>(y) * width + x);
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

/// Picture size, camera, scale and style of render_mesh() and render_before_after().
struct RenderOptions {
  int width = 800, height = 600;  ///< of the whole picture (all panels), pixels
  /// Direction the camera looks along (from the camera towards the mesh), any length. Zero =
  /// automatic, per mesh: a 3/4 view in the mesh's PCA frame (see view_frame).
  Eigen::Vector3d view_direction = Eigen::Vector3d::Zero();
  /// World direction that points up in the picture (made orthogonal to the view). Zero =
  /// automatic, per mesh: the mesh's largest principal axis, so figures stand upright.
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  Eigen::Vector3d background = Eigen::Vector3d(1.0, 1.0, 1.0);  ///< RGB 0..1
  /// Colour of mesh i is mesh_colors[i % size]; empty = the built-in palette (blue-grey, gold, ...).
  std::vector<Eigen::Vector3d> mesh_colors;
  /// Optional per-vertex colours: vertex_colors[i] is empty or n_i x 3 (RGB 0..1) for mesh i,
  /// interpolated across faces; it replaces mesh i's colour. Fewer entries than meshes = the rest
  /// use their mesh colour.
  std::vector<Eigen::MatrixXd> vertex_colors;
  /// true: one scale for all panels, so sizes compare (the largest mesh fits its panel);
  /// false: each mesh is scaled to fill its own panel.
  bool same_scale = false;
  bool wireframe = false;  ///< draw the visible triangle edges over the shading
  Eigen::Vector3d wireframe_color = Eigen::Vector3d(0.12, 0.12, 0.15);
  double wireframe_width = 1.0;  ///< pixels
  /// Supersampling factor per axis (k x k samples per pixel), 1..4.
  int antialias = 2;
  /// Empty border around each mesh, as a fraction of its panel's width and height (0..0.45).
  double margin = 0.05;
  /// A thin vertical line between adjacent panels (slightly darker than the background, leaving
  /// 4% of the height free at the top and bottom). No text is ever drawn.
  bool panel_separator = true;
};

/// The camera of one panel: unit vectors, right = direction x up.
struct ViewFrame {
  Eigen::Vector3d direction;  ///< the camera looks along this
  Eigen::Vector3d up;         ///< points up in the picture, orthogonal to direction
  Eigen::Vector3d right;      ///< points right in the picture
};

/// The camera used for a mesh with the given view_direction / up (zero = automatic).
/// Automatic: from the area-weighted principal axes of the surface, up = the largest axis (its
/// sign chosen so that its largest coordinate is positive), replaced by the nearest coordinate
/// axis when within about 25 degrees of it (files are usually authored upright along an axis);
/// width and depth = the principal axes orthogonal to up (width snapped likewise when up was);
/// the camera sits in front of the depth axis, turned 30 degrees towards the width axis and
/// raised 15 degrees (a 3/4 view). Figures whose largest extent is their height therefore stand
/// upright; elongated horizontal shapes (a four-legged animal) stand on end unless `up` is given.
/// Throws unfold::Error for a mesh that validate_mesh rejects.
/// V is n x 3, F m x 3; view_direction and up are zero for automatic.
ViewFrame view_frame(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                     const Eigen::Vector3d& view_direction = Eigen::Vector3d::Zero(),
                     const Eigen::Vector3d& up = Eigen::Vector3d::Zero());

/// Throws unfold::Error(context, "...") unless V is n x 3 with finite coordinates, F is m x 3
/// with m >= 1 and indices in 0..n-1, and the referenced vertices do not all coincide.
void validate_mesh(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const std::string& context);

/// Draws meshes[i] = (V_i n_i x 3, F_i m_i x 3) in panel i of options.width / meshes.size()
/// pixels, left to right. Throws unfold::Error("render: mesh K", "...") on bad input
/// (K counts from 1) and unfold::Error("render", "...") on bad options.
Image render_meshes(const std::vector<std::pair<Eigen::MatrixXd, Eigen::MatrixXi>>& meshes,
                    const RenderOptions& options = {});

/// One mesh (V n x 3, F m x 3) filling the picture.
Image render_mesh(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const RenderOptions& options = {});

/// The image as PNG bytes (8-bit RGB, no interlacing). Throws unfold::Error for an empty image.
std::string encode_png(const Image& image);

/// Writes the image as PNG, atomically (encoded in memory, then io::write_file_atomic).
/// Throws unfold::Error(path, "...") on an empty image or a failed write.
void write_png(const std::filesystem::path& path, const Image& image);

/// Input pose (left) and canonical pose (right) of one surface (V_input and V_canonical n x 3, the
/// same F m x 3, vertex i corresponds to
/// vertex i), seen from the same camera (the input's automatic view unless options set one) at the
/// same scale. The canonical pose is rigidly aligned to the input first (best rotation +
/// translation over the vertex correspondence), since the unfolding leaves its orientation free.
/// options.same_scale is ignored (always on). Default size: options.width x options.height.
Image render_before_after(const Eigen::MatrixXd& V_input, const Eigen::MatrixXd& V_canonical,
                          const Eigen::MatrixXi& F, const RenderOptions& options = {});

/// render_before_after written to PATH as PNG (atomic).
void write_before_after_png(const std::filesystem::path& path, const Eigen::MatrixXd& V_input,
                            const Eigen::MatrixXd& V_canonical, const Eigen::MatrixXi& F,
                            const RenderOptions& options = {});

}  // namespace unfold::render

// Input and canonical pose side by side, from one camera at one scale.
#include <fmt/format.h>

#include "unfold/align/rigid_alignment.hpp"
#include "unfold/common/error.hpp"
#include "unfold/render/render.hpp"

namespace unfold::render {

Image render_before_after(const Eigen::MatrixXd& V_input, const Eigen::MatrixXd& V_canonical,
                          const Eigen::MatrixXi& F, const RenderOptions& options) {
  validate_mesh(V_input, F, "render: input pose");
  validate_mesh(V_canonical, F, "render: canonical pose");
  if (V_canonical.rows() != V_input.rows())
    throw Error("render", fmt::format("the canonical pose has {} vertices, the input {}", V_canonical.rows(),
                                      V_input.rows()));
  // Rigidly align the canonical pose onto the input (its orientation is arbitrary).
  Eigen::Matrix3d R;
  Eigen::RowVector3d t;
  align::best_rigid_transform(V_canonical, V_input, R, t);
  Eigen::MatrixXd aligned = (V_canonical * R.transpose()).rowwise() + t;
  if (!aligned.allFinite()) aligned = V_canonical;  // degenerate alignment: show it as it is

  RenderOptions o = options;
  const ViewFrame frame = view_frame(V_input, F, options.view_direction, options.up);
  o.view_direction = frame.direction;
  o.up = frame.up;
  o.same_scale = true;
  return render_meshes({{V_input, F}, {aligned, F}}, o);
}

void write_before_after_png(const std::filesystem::path& path, const Eigen::MatrixXd& V_input,
                            const Eigen::MatrixXd& V_canonical, const Eigen::MatrixXi& F,
                            const RenderOptions& options) {
  write_png(path, render_before_after(V_input, V_canonical, F, options));
}

}  // namespace unfold::render

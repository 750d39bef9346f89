// unfold render MESH... -o OUT.png: pictures of surface meshes, side by side.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>

#include "cli_common.hpp"
#include "unfold/common/error.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/render/render.hpp"

namespace unfold::cli {
namespace {

/// Most supersamples (width x height x antialias^2) a picture may take: 16384 x 16384 at 2 x 2.
constexpr double kMaxRenderSamples = 1073741824.0;

Eigen::Vector3d vector3(const std::vector<double>& v, const std::string& what) {
  if (v.empty()) return Eigen::Vector3d::Zero();
  // Bad option values are usage errors (exit code 2), as CLI11's own checks report them.
  if (v.size() != 3) throw CLI::ValidationError(what, fmt::format("expected 3 comma-separated numbers x,y,z, got {}", v.size()));
  const Eigen::Vector3d r(v[0], v[1], v[2]);
  if (!r.allFinite() || r.norm() == 0) throw CLI::ValidationError(what, "must be a finite, non-zero vector");
  return r;
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("render", "draw surface meshes side by side into a PNG picture");
  struct Args {
    std::vector<std::string> inputs;
    std::string output;
    render::RenderOptions options;
    std::vector<double> view, up;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("meshes", args->inputs, "surface meshes (.off .obj .ply .stl, optionally .gz/.xz), one panel each")
      ->required();
  cmd->add_option("-o,--output", args->output, "the picture (.png)")->required();
  cmd->add_option("--width", args->options.width, "picture width in pixels (all panels)")
      ->capture_default_str()
      ->check(count_within(16, 16384));
  cmd->add_option("--height", args->options.height, "picture height in pixels")
      ->capture_default_str()
      ->check(count_within(16, 16384));
  cmd->add_option("--view", args->view,
                  "direction the camera looks along, x,y,z (default: a 3/4 view in each mesh's principal frame)")
      ->delimiter(',')
      ->expected(3);
  cmd->add_option("--up", args->up,
                  "direction shown upwards, x,y,z (default: each mesh's largest principal axis, or the "
                  "coordinate axis within 25 degrees of it)")
      ->delimiter(',')
      ->expected(3);
  cmd->add_flag("--same-scale", args->options.same_scale, "one scale for all panels, so sizes compare");
  cmd->add_flag("--wireframe", args->options.wireframe, "draw the triangle edges");
  cmd->add_option("--antialias", args->options.antialias, "supersampling factor per axis")
      ->capture_default_str()
      ->check(count_within(1, 4));
  cmd->callback([args] {
    const auto start = std::chrono::steady_clock::now();
    const auto limit = apply_thread_limit();
    std::string ext = std::filesystem::path(args->output).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext != ".png") throw Error(args->output, "the output must be a .png file");
    check_output(args->output);
    check_distinct_outputs({args->output}, args->inputs);
    args->options.view_direction = vector3(args->view, "--view");
    args->options.up = vector3(args->up, "--up");
    // Time grows with the supersamples: 16384 x 16384 at 4 x 4 (4.3e9 of them) ran for minutes.
    const double samples = static_cast<double>(args->options.width) * args->options.height * args->options.antialias *
                           args->options.antialias;
    if (samples > kMaxRenderSamples)
      throw CLI::ValidationError("--width", fmt::format("{} x {} pixels at --antialias {} are {:.3g} samples, more than {:.3g}",
                                                        args->options.width, args->options.height, args->options.antialias,
                                                        samples, kMaxRenderSamples));
    if (static_cast<int>(args->inputs.size()) * 16 > args->options.width)
      throw CLI::ValidationError("--width", fmt::format("{} pixels are too narrow for {} panels (at least 16 pixels each)",
                                         args->options.width, args->inputs.size()));
    std::vector<std::pair<Eigen::MatrixXd, Eigen::MatrixXi>> meshes;
    meshes.reserve(args->inputs.size());
    for (const std::string& in : args->inputs) {
      io::SurfaceMesh m = io::read_surface(in);
      render::validate_mesh(m.V, m.F, in);
      check_surface_extent(in, m.V, m.F);  // a 1e300 surface drew a blank picture
      meshes.emplace_back(std::move(m.V), std::move(m.F));
    }
    const render::Image img = render::render_meshes(meshes, args->options);
    render::write_png(args->output, img);
    for (std::size_t i = 0; i < meshes.size(); ++i)
      if (img.covered_pixels[i] == 0)
        warn(fmt::format("{}: no pixel of {} shows the surface (seen edge-on, or too small: try another --view)",
                         args->inputs[i], args->output));
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    info(fmt::format("{}: {} x {} pixels, {} panel{} in {:.2f} s", args->output, img.width, img.height,
                     meshes.size(), meshes.size() == 1 ? "" : "s", seconds));
  });
}

}  // namespace unfold::cli

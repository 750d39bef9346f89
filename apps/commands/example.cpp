// unfold example: generate the built-in articulated shape and unfold it (the README's first command).
#include <fmt/format.h>

#include <chrono>
#include <filesystem>

#include "cli_common.hpp"
#include "pose_settings.hpp"
#include "unfold/common/error.hpp"
#include "unfold/common/json_text.hpp"
#include "unfold/example/articulated_shape.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/render/render.hpp"

namespace unfold::cli {

void add_example_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("example", "unfold the built-in articulated example shape");
  struct Args {
    std::string out_dir = "example-out";
    example::ArticulatedShapeOptions shape;
    PoseSettings settings;
    bool generate_only = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("-o,--out-dir", args->out_dir, "folder for input.off, canonical.off, report.json, before_after.png")
      ->capture_default_str();
  cmd->add_option("--vertices", args->shape.target_vertices, "approximate surface vertex count")
      ->capture_default_str()
      ->check(count_within(200, 200000));
  cmd->add_option("--pose", args->shape.pose_seed, "pose seed (0 = straight limbs)")->capture_default_str();
  cmd->add_option("--bend", args->shape.bend, "joint bending 0..1")->capture_default_str()->check(within(0.0, 1.0));
  cmd->add_flag("--generate-only", args->generate_only,
                "write input.off and stop (a previous run's canonical.off, before_after.png and report.json are "
                "removed, by every run: they would describe another input)");
  // The unfolding's options: the ones add_pose_options adds after the shape's own.
  const std::size_t shape_options = cmd->get_options().size();
  add_pose_options(*cmd, args->settings);
  const std::vector<CLI::Option*> all = cmd->get_options();
  const std::vector<const CLI::Option*> pose_options(all.begin() + static_cast<std::ptrdiff_t>(shape_options), all.end());
  cmd->callback([cmd, args, pose_options] {
    // Every option is checked before a previous run's outputs are replaced or removed.
    check_pose_settings(*cmd, args->settings);
    if (args->shape.pose_seed == 0 && cmd->count("--bend") > 0)
      throw CLI::ValidationError("--bend", "bends a posed shape's joints, and --pose 0 keeps the limbs straight");
    if (args->generate_only)
      for (const CLI::Option* option : pose_options)
        if (option->count() > 0)
          throw CLI::ValidationError(option->get_name(), "is an unfolding option, and --generate-only does not unfold");
    const auto start = std::chrono::steady_clock::now();
    const auto limit = apply_thread_limit();
    // The outputs are checked before the shape is built (seconds at --vertices 200000).
    const std::filesystem::path dir(args->out_dir);
    io::create_output_folder(dir);
    for (const char* file : {"input.off", "canonical.off", "before_after.png", "report.json"})
      io::check_output_path(dir / file);
    Eigen::MatrixXd V;
    Eigen::MatrixXi F;
    example::articulated_shape(args->shape, V, F);
    io::write_surface(dir / "input.off", V, F);
    // A previous run's outputs describe another input: they go now, so that a run that fails or
    // stops after this point (or --generate-only) never leaves them beside the new input.
    for (const char* file : {"canonical.off", "before_after.png", "report.json"}) {
      std::error_code ec;
      std::filesystem::remove(dir / file, ec);
      if (ec) throw Error((dir / file).string(), "cannot remove a previous run's output: " + ec.message());
    }
    if (args->generate_only) return;
    // The same path as `unfold pose` (surface check, virtual edges, report).
    const std::string input = (dir / "input.off").string();
    PoseOutput pose = compute_pose(input, io::SurfaceMesh{V, F}, args->settings);
    // The pose, its picture and its report in one all-or-nothing write.
    auto files = io::surface_files(dir / "canonical.off", pose.V, F);
    files.emplace_back(dir / "before_after.png", render::encode_png(render::render_before_after(V, pose.V, F)));
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    pose.report["seconds"]["total"] = total;
    files.emplace_back(dir / "report.json", json_text(pose.report, 2) + "\n");
    io::write_files_atomic(files);
    // The result line is data (stdout), which -q does not silence.
    std::printf("%s: %lld vertices, %lld tets, %s in %d iterations, stretch %.1f %%, max volume error %.1e, %.1f s\n",
                (dir / "canonical.off").c_str(), static_cast<long long>(V.rows()), static_cast<long long>(pose.T.rows()),
                pose.converged ? "converged" : "NOT converged", pose.report["iterations"].get<int>(),
                pose.stretch_percent, pose.report["constraints"]["max_relative_volume_error"].get<double>(), total);
    if (!pose.converged) {
      std::fflush(stdout);  // the result line first (main's flush check is skipped on this path)
      throw CLI::RuntimeError(kExitNotConverged);
    }
  });
}

}  // namespace unfold::cli

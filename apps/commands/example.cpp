// unfold example: generate the built-in articulated shape and unfold it (the README's first command).
#include <fmt/format.h>

#include <chrono>
#include <filesystem>

#include "cli_common.hpp"
#include "pose_settings.hpp"
#include "unfold/common/error.hpp"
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
  add_pose_options(*cmd, args->settings);
  cmd->callback([args] {
    const auto start = std::chrono::steady_clock::now();
    const auto limit = apply_thread_limit();
    Eigen::MatrixXd V;
    Eigen::MatrixXi F;
    example::articulated_shape(args->shape, V, F);
    const std::filesystem::path dir(args->out_dir);
    io::create_output_folder(dir);
    for (const char* file : {"input.off", "canonical.off", "before_after.png", "report.json"})
      io::check_output_path(dir / file);
    io::write_surface(dir / "input.off", V, F);
    // A previous run's outputs describe another input: they go now, so that a run that fails or
    // stops after this point (or --generate-only) never leaves them beside the new input.
    for (const char* file : {"canonical.off", "before_after.png", "report.json"}) {
      std::error_code ec;
      std::filesystem::remove(dir / file, ec);
      if (ec) throw Error((dir / file).string(), "cannot remove a previous run's output: " + ec.message());
    }
    if (args->generate_only) return;
    const solve::CanonicalPoseResult r = run_canonical_pose((dir / "input.off").string(), V, F, args->settings);
    io::write_surface(dir / "canonical.off", r.V, F);
    render::write_before_after_png((dir / "before_after.png").string(), V, r.V, F);
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    write_json((dir / "report.json").string(), pose_report((dir / "input.off").string(), args->settings, F, r, total));
    // The result line is data (stdout), which -q does not silence.
    std::printf("%s: %lld vertices, %lld tets, %s in %d iterations, stretch %.1f %%, max volume error %.1e, %.1f s\n",
                (dir / "canonical.off").c_str(), static_cast<long long>(V.rows()), static_cast<long long>(r.T.rows()),
                r.solve.converged ? "converged" : "NOT converged", r.solve.iterations, r.stretch_percent,
                r.max_relative_volume_error, total);
    if (!r.solve.converged) {
      std::fflush(stdout);  // the result line first (main's flush check is skipped on this path)
      throw CLI::RuntimeError(kExitNotConverged);
    }
  });
}

}  // namespace unfold::cli

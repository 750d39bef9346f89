// unfold tetrahedralize IN -o OUT.mesh: the volume mesh the unfolding works on.
#include <fmt/format.h>

#include <chrono>

#include "cli_common.hpp"
#include "unfold/common/json_text.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/tet/boundary_faces.hpp"
#include "unfold/tet/tetrahedralize.hpp"

namespace unfold::cli {

void add_tetrahedralize_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("tetrahedralize", "tetrahedralize the volume of a closed surface, keeping its vertices");
  struct Args {
    std::string input, output, report;
    tet::TetrahedralizeOptions options;
    bool repair_topology = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("input", args->input, "surface mesh (.off .obj .ply .stl, optionally .gz/.xz)")->required();
  cmd->add_option("-o,--output", args->output, "tet mesh (.mesh or .node/.ele)")->required();
  cmd->add_option("--report", args->report, "write a JSON report");
  cmd->add_option("--quality", args->options.quality,
                  "radius-edge quality bound (0 = none; at least 1: below that TetGen never finishes)")
      ->capture_default_str()
      ->check(zero_or_at_least(1.0));
  add_max_tet_volume_option(*cmd, args->options.max_volume_fraction);
  add_repair_flags(*cmd, args->repair_topology, args->options);
  cmd->callback([args] {
    const auto start = std::chrono::steady_clock::now();
    check_volume_output(args->output);
    check_output(args->report);
    check_distinct_outputs({args->output, args->report}, {args->input});
    const io::SurfaceMesh mesh = io::read_surface(args->input);
    check_input_surface(args->input, mesh.V, mesh.F, args->repair_topology);
    args->options.verbose = global_options().verbose > 1;
    const auto t0 = std::chrono::steady_clock::now();
    const tet::TetrahedralizeResult r =
        with_file_context(args->input, [&] { return tet::tetrahedralize(mesh.V, mesh.F, args->options); });
    const double seconds_tet = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // The file's triangles are the tet mesh's surface: the input's faces when they are exactly
    // its boundary, else (a repair closed holes or dropped faces, the winding-number path kept
    // another volume) the boundary itself.
    const Eigen::MatrixXi boundary = tet::boundary_faces(r.T);
    // The tet mesh and the report in one all-or-nothing write: a report that cannot be written
    // leaves no tet mesh behind (nor a .node without its .ele).
    auto files = io::tet_mesh_files(args->output,
                                    {r.V, r.T, tet::same_oriented_triangles(boundary, mesh.F) ? mesh.F : boundary});
    warn_if_repair_moved_vertices(args->input, r.repaired_vertices, r.max_repair_displacement, r.bbox_diagonal);
    const double largest_fraction = largest_tet_volume_fraction(r.V, r.T);
    warn_if_tet_volume_bound_unmet(args->input, args->options.max_volume_fraction, largest_fraction);
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    info(fmt::format("{}: {} vertices, {} tets via {} in {:.2f} s", args->input, r.V.rows(), r.T.rows(), r.path,
                     seconds_tet));
    if (!args->report.empty()) {
      nlohmann::json j;
      j["input"] = args->input;
      j["surface"] = {{"vertices", mesh.V.rows()}, {"faces", mesh.F.rows()}};
      j["volume"] = {{"vertices", r.V.rows()},
                     {"tets", r.T.rows()},
                     {"path", r.path},
                     {"quality", args->options.quality},
                     {"repaired_vertices", r.repaired_vertices},
                     {"dropped_flat_tets", r.dropped_flat_tets},
                     {"largest_tet_volume_fraction", largest_fraction},
                     {"max_repair_displacement", r.max_repair_displacement}};
      j["seconds"] = {{"tetrahedralize", seconds_tet}, {"total", total}};
      j["peak_rss_mb"] = peak_rss_mb();
      files.emplace_back(args->report, json_text(j, 2) + "\n");
    }
    io::write_files_atomic(files);
  });
}

}  // namespace unfold::cli

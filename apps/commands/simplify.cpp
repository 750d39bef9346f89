// unfold simplify IN -o OUT --vertices N: the simplification `unfold index` applies to large inputs.
#include <fmt/format.h>

#include "cli_common.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/mesh/simplify_surface.hpp"

namespace unfold::cli {

void add_simplify_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("simplify", "simplify a surface by edge collapse (what `unfold index --simplify` does)");
  struct Args {
    std::string input, output;
    int vertices = 3000;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("input", args->input, "surface mesh (.off .obj .ply .stl, optionally .gz/.xz)")->required();
  cmd->add_option("-o,--output", args->output, "simplified surface (a new mesh: vertex order is not kept)")->required();
  cmd->add_option("--vertices", args->vertices,
                  "about this many vertices: edge collapses stop below 3 N edges, which leaves N + 1 on a closed "
                  "genus-0 surface (N + 1 - 2 g with g handles)")->capture_default_str()->check(count_within(4, 100000000));
  cmd->callback([args] {
    check_surface_output(args->output);
    check_distinct_outputs({args->output}, {args->input});
    const io::SurfaceMesh mesh = io::read_surface(args->input);
    check_surface_extent(args->input, mesh.V, mesh.F);  // a 1e200 surface collapsed nothing, silently
    io::SurfaceMesh out;
    const auto stats = with_file_context(
        args->input, [&] { return mesh::simplify_surface(mesh.V, mesh.F, args->vertices, out.V, out.F); });
    if (out.F.rows() == 0)
      throw Error(args->input, fmt::format("the simplification left no faces ({} vertices before): the surface is "
                                           "degenerate (`unfold check` names its defects)",
                                           mesh.V.rows()));
    io::write_surface(args->output, out.V, out.F);
    info(fmt::format("{}: {} -> {} vertices ({} edges collapsed)", args->input, stats.input_vertices,
                     stats.output_vertices, stats.collapsed_edges));
  });
}

}  // namespace unfold::cli

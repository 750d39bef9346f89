// unfold check FILE...: reads each surface and names its defects (open, non-manifold,
// misoriented, several components, degenerate or duplicate data, self-intersections, an
// unsupported size), one line per file.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstdio>

#include "cli_common.hpp"
#include "unfold/common/coordinate_range.hpp"
#include "unfold/common/error.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/io/surface_check.hpp"
#include "unfold/tet/self_intersections.hpp"
#include "unfold/common/json_text.hpp"

namespace unfold::cli {

void add_check_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("check", "check surfaces for defects that stop or spoil an unfolding");
  cmd->footer("Exit code 0 when every file is clean, 1 when some file has a defect (named on its line; pose "
              "tolerates some of them with a warning) or cannot be read.");
  struct Args {
    std::vector<std::string> inputs;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("inputs", args->inputs, "surface meshes (.off .obj .ply .stl, optionally .gz/.xz)")->required();
  cmd->add_flag("--json", args->json, "print one JSON document (an array, one object per file) instead of lines");
  cmd->callback([args] {
    const auto limit = apply_thread_limit();  // the self-intersection test runs in parallel
    nlohmann::json all = nlohmann::json::array();
    int bad = 0;
    for (const std::string& path : args->inputs) {
      nlohmann::json j{{"file", path}};
      try {
        const io::SurfaceMesh mesh = io::read_surface(path);
        const io::SurfaceDefects d = io::check_surface(mesh.V, mesh.F);
        // Self-intersections (exact predicates; touching faces and coincident vertices of
        // different index count), on valid, finite data: pose's repair moves vertices to undo
        // them. A face given twice is a duplicate face (counted above, and dropped by --repair),
        // not also an intersecting pair.
        int intersecting_pairs = 0;
        if (d.non_finite_vertices == 0 && d.out_of_range_faces == 0 && d.faces > 0)
          for (const auto& [f, g] : tet::find_soup_defects(mesh.V, mesh.F).intersecting_pairs) {
            std::array<int, 3> a{mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2)}, b{mesh.F(g, 0), mesh.F(g, 1), mesh.F(g, 2)};
            std::sort(a.begin(), a.end());
            std::sort(b.begin(), b.end());
            intersecting_pairs += a != b;
          }
        const bool clean = d.clean() && intersecting_pairs == 0;
        std::string summary = d.describe();
        if (intersecting_pairs > 0)
          summary = (d.clean() ? std::string() : summary + ", ") + fmt::format("{} intersecting face pairs", intersecting_pairs);
        bad += !clean;
        j["clean"] = clean;
        j["summary"] = summary;
        j["bbox_diagonal"] = d.bbox_diagonal;
        j["size_supported"] = extent_is_supported(d.bbox_diagonal);
        j["vertices"] = d.vertices;
        j["faces"] = d.faces;
        j["defects"] = {{"non_finite_vertices", d.non_finite_vertices},
                        {"out_of_range_faces", d.out_of_range_faces},
                        {"intersecting_face_pairs", intersecting_pairs},
                        {"unreferenced_vertices", d.unreferenced_vertices},
                        {"duplicate_vertices", d.duplicate_vertices},
                        {"repeated_index_faces", d.repeated_index_faces},
                        {"zero_area_faces", d.zero_area_faces},
                        {"duplicate_faces", d.duplicate_faces},
                        {"boundary_edges", d.boundary_edges},
                        {"non_manifold_edges", d.non_manifold_edges},
                        {"non_manifold_vertices", d.non_manifold_vertices},
                        {"misoriented_edges", d.misoriented_edges},
                        {"components", d.components}};
        if (!args->json) std::printf("%s: %s\n", path.c_str(), summary.c_str());
      } catch (const Error& e) {
        ++bad;
        j["clean"] = false;
        j["error"] = e.what();
        if (!args->json) print_error(e.what());
      }
      all.push_back(j);
    }
    if (args->json) std::printf("%s\n", json_text(all, 2).c_str());
    if (bad > 0) throw CLI::RuntimeError(1);
  });
}

}  // namespace unfold::cli

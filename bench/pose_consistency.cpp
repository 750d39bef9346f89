// Pose invariance of canonical poses: for every pair of poses of one subject (same vertex order),
// the RMS vertex distance after the best rigid alignment divided by sqrt(surface area), for the
// original poses and for their canonical poses, per pair and averaged.
//   pose_consistency --original A.off B.off ... --canonical A1.off B1.off ...
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>

#include "unfold/common/error.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/metrics/surface_measures.hpp"

int main(int argc, char** argv) {
  CLI::App app{"pose consistency of canonical poses against the original poses"};
  std::vector<std::string> originals, canonicals;
  app.add_option("--original", originals, "original poses, same vertex order")->required();
  app.add_option("--canonical", canonicals, "canonical poses, in the same order")->required();
  bool allow_reflections = false;
  app.add_flag("--allow-reflections", allow_reflections,
               "align canonical poses by proper or improper orthogonal maps (MDS forms are defined up to a reflection)");
  CLI11_PARSE(app, argc, argv);
  try {
    if (originals.size() != canonicals.size() || originals.size() < 2)
      throw unfold::Error("need at least two poses and one canonical pose per original");
    std::vector<unfold::io::SurfaceMesh> orig, canon;
    for (size_t i = 0; i < originals.size(); ++i) {
      orig.push_back(unfold::io::read_surface(originals[i]));
      canon.push_back(unfold::io::read_surface(canonicals[i]));
      if (orig[i].V.rows() != orig[0].V.rows() || canon[i].V.rows() != orig[i].V.rows())
        throw unfold::Error(canonicals[i], "vertex count differs from the first pose");
    }
    if (allow_reflections) std::printf("canonical poses aligned with reflections allowed\n");
    std::printf("%-14s %-14s %10s %10s %7s\n", "pose A", "pose B", "original", "canonical", "ratio");
    double sum_o = 0, sum_c = 0;
    int pairs = 0;
    for (size_t a = 0; a < orig.size(); ++a)
      for (size_t b = a + 1; b < orig.size(); ++b) {
        const double d_o = unfold::metrics::pose_distance(orig[a].V, orig[b].V, orig[a].F);
        const double d_c = unfold::metrics::pose_distance(canon[a].V, canon[b].V, canon[a].F, allow_reflections);
        auto stem = [](const std::string& p) {
          std::string s = std::filesystem::path(p).filename().string();
          return s.substr(0, s.find('.'));
        };
        std::printf("%-14s %-14s %10.4f %10.4f %7.3f\n", stem(originals[a]).c_str(), stem(originals[b]).c_str(), d_o,
                    d_c, d_c / d_o);
        sum_o += d_o;
        sum_c += d_c;
        ++pairs;
      }
    std::printf("mean over %d pairs: original %.4f  canonical %.4f  ratio %.3f\n", pairs, sum_o / pairs, sum_c / pairs,
                sum_c / sum_o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pose_consistency: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

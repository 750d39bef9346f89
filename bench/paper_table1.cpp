// Table I of the paper: stretching S (Eq. 7) and geodesic error A (Eq. 8) of canonical poses,
// averaged per shape class, beside the paper's values.
// S uses geodesic diameters along mesh edges (metrics::stretch_percent, as `unfold pose` reports):
// the heat method's diameter of a strongly distorted canonical pose can be far off (Watertight
// octopus 125: heat -63.9 % against +74.3 % along edges), so it is printed per model only. A
// needs geodesics on the original surface alone, where the heat method is accurate.
//   paper_table1 --models MODELS.tsv [--samples 1000]
// MODELS.tsv: one line per model, "COLUMN<TAB>ORIGINAL<TAB>CANONICAL" (COLUMN one of the paper's:
// glasses ant chair octopus table fish rope armadillo fourleg SCAPE hand). Models whose canonical
// pose is missing are reported and left out of their class average. The JSON report next to a
// canonical pose (same stem, from `unfold pose --report`) says whether its solve converged; the
// table counts the ones that did not.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "unfold/common/error.hpp"
#include "unfold/geodesic/heat_geodesics.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/metrics/geodesic_metrics.hpp"
#include "unfold/metrics/surface_measures.hpp"

namespace {

struct PaperColumn {
  const char* name;
  double S, A;  // Table I of the paper
};
constexpr PaperColumn kPaper[] = {{"glasses", 11, .55}, {"ant", 13, .46},      {"chair", 4, .71},    {"octopus", 7, .74},
                                  {"table", 7, .66},    {"fish", 12, .50},     {"rope", 14, .40},    {"armadillo", 13, .51},
                                  {"fourleg", 11, .57}, {"SCAPE", 14, .44},    {"hand", 6, .62}};

struct Sums {
  double S = 0, A = 0;
  int models = 0, missing = 0, not_converged = 0;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Table I: stretching S and geodesic error A per shape class, beside the paper"};
  std::string models;
  int samples = 1000;
  app.add_option("--models", models, "COLUMN<TAB>ORIGINAL<TAB>CANONICAL per line")->required();
  app.add_option("--samples", samples, "farthest-point samples of A (Eq. 8; at most 10000, as unfold evaluate)")->check(CLI::Range(4, 10000));
  CLI11_PARSE(app, argc, argv);
  try {
    std::ifstream in(models);
    if (!in) throw unfold::Error(models, "cannot open");
    std::map<std::string, Sums> sums;
    std::string line;
    std::fprintf(stderr, "%-10s %-40s %8s %10s %8s\n", "column", "model", "S %", "S_heat %", "A");
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      std::istringstream fields(line);
      std::string column, original, canonical;
      if (!std::getline(fields, column, '\t') || !std::getline(fields, original, '\t') ||
          !std::getline(fields, canonical, '\t'))
        throw unfold::Error(models, "expected COLUMN<TAB>ORIGINAL<TAB>CANONICAL, got '" + line + "'");
      Sums& s = sums[column];
      if (!std::filesystem::exists(canonical)) {
        std::fprintf(stderr, "%-10s %-40s missing canonical pose %s\n", column.c_str(), original.c_str(),
                     canonical.c_str());
        ++s.missing;
        continue;
      }
      const auto o = unfold::io::read_surface(original);
      const auto c = unfold::io::read_surface(canonical);
      if (c.V.rows() != o.V.rows()) throw unfold::Error(canonical, "vertex count differs from " + original);
      bool converged = true;
      const std::filesystem::path report = std::filesystem::path(canonical).replace_extension(".json");
      if (std::ifstream r(report); r) converged = nlohmann::json::parse(r).value("converged", true);
      s.not_converged += !converged;
      const double S = unfold::metrics::stretch_percent(o.V, c.V, o.F);
      const unfold::geodesic::HeatGeodesics heat(o.V, o.F);  // one factorization for both measures
      const double S_heat = unfold::metrics::stretch_percent_heat(heat, c.V, o.F);
      const double A = unfold::metrics::geodesic_error(heat, c.V, samples).value;
      std::fprintf(stderr, "%-10s %-40s %8.1f %10.1f %8.3f%s\n", column.c_str(), original.c_str(), S, S_heat, A,
                   converged ? "" : "  (solver did not converge)");
      s.S += S;
      s.A += A;
      ++s.models;
    }
    std::printf("| | ");
    for (const auto& p : kPaper) std::printf("%s | ", p.name);
    std::printf("\n|---|");
    for (size_t k = 0; k < std::size(kPaper); ++k) std::printf("---|");
    auto row = [&](const char* label, auto value) {
      std::printf("\n| %s | ", label);
      for (const auto& p : kPaper) std::printf("%s | ", value(p).c_str());
    };
    auto ours = [&](const PaperColumn& p, bool S) -> std::string {
      const auto it = sums.find(p.name);
      if (it == sums.end()) return "-";
      if (it->second.models == 0) return fmt::format("- (0 of {})", it->second.missing);  // every pose missing
      const Sums& s = it->second;
      std::string v = S ? fmt::format("{:.1f}", s.S / s.models) : fmt::format("{:.2f}", s.A / s.models);
      if (s.missing > 0) v += fmt::format(" ({} of {})", s.models, s.models + s.missing);
      if (s.not_converged > 0) v += fmt::format(" ({} not conv.)", s.not_converged);
      return v;
    };
    row("S % (paper)", [](const PaperColumn& p) { return fmt::format("{:.0f}", p.S); });
    row("S % (ours)", [&](const PaperColumn& p) { return ours(p, true); });
    row("A (paper)", [](const PaperColumn& p) { return fmt::format("{:.2f}", p.A); });
    row("A (ours)", [&](const PaperColumn& p) { return ours(p, false); });
    std::printf("\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "paper_table1: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

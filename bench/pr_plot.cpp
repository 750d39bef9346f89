// Precision-recall curves of several benchmark runs in one picture, as the paper's Fig. 11:
//   pr_plot -o fig11.png NAME=DIR [NAME=DIR ...]
// DIR is an `unfold benchmark` (or hks_retrieval) output folder; its precision_recall.csv is read
// and the recall levels no query reaches (queries = 0) are left out, as the benchmark's own plot does.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "unfold/common/error.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/render/plot.hpp"

int main(int argc, char** argv) {
  CLI::App app{"precision-recall curves of benchmark folders in one PNG"};
  std::vector<std::string> runs;
  std::string output;
  int width = 800, height = 600;
  app.add_option("runs", runs, "NAME=DIR: legend name and benchmark output folder")->required();
  app.add_option("-o,--output", output, "the picture (.png)")->required();
  app.add_option("--width", width, "pixels")->capture_default_str();
  app.add_option("--height", height, "pixels")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    std::vector<unfold::render::PrCurve> curves;
    for (const std::string& run : runs) {
      const auto eq = run.find('=');
      if (eq == std::string::npos) throw unfold::Error(run, "expected NAME=DIR");
      const std::filesystem::path csv = std::filesystem::path(run.substr(eq + 1)) / "precision_recall.csv";
      std::istringstream in(unfold::io::read_file_bytes(csv));
      unfold::render::PrCurve curve;
      curve.name = run.substr(0, eq);
      std::string line;
      std::getline(in, line);  // header: recall,precision,queries
      while (std::getline(in, line)) {
        std::replace(line.begin(), line.end(), ',', ' ');  // folders written before session 34 have tabs
        double recall = 0, precision = 0;
        long queries = 0;
        if (std::sscanf(line.c_str(), "%lf %lf %ld", &recall, &precision, &queries) != 3)
          throw unfold::Error(csv.string(), fmt::format("malformed line '{}'", line));
        if (queries == 0) continue;
        curve.recall.push_back(recall);
        curve.precision.push_back(precision);
      }
      curves.push_back(std::move(curve));
    }
    unfold::render::PlotOptions options;
    options.width = width;
    options.height = height;
    unfold::render::write_png(output, unfold::render::render_precision_recall_plot(curves, options));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pr_plot: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

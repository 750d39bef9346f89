// Prints a Markdown table of `unfold pose --report` JSON files: one row per report.
//   report_table R1.json R2.json ...
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  const char* usage = "usage: report_table REPORT.json...  (a Markdown table of `unfold pose --report` files)\n";
  if (argc < 2) {
    std::fprintf(stderr, "%s", usage);
    return 2;
  }
  for (int a = 1; a < argc; ++a)
    if (std::string(argv[a]) == "-h" || std::string(argv[a]) == "--help") {
      std::printf("%s", usage);
      return 0;
    }
  // Every report is read before anything is printed: a bad file leaves no partial table.
  std::vector<std::string> rows;
  for (int a = 1; a < argc; ++a) {
    std::ifstream in(argv[a]);
    if (!in) {
      std::fprintf(stderr, "report_table: error: %s: cannot open the file\n", argv[a]);
      return 1;
    }
    nlohmann::json j;
    try {
      in >> j;
      std::string name = std::filesystem::path(j.at("input").get<std::string>()).filename().string();
      name = name.substr(0, name.find('.'));
      rows.push_back(fmt::format("| {} | {} | {} | {} | {:.1f} | {} | {} | {:.6f} | {:.1e} | {:.2f} | {} | {:.1f} |", name,
                                      j["volume"]["tets"].get<long>(), j["volume"]["path"].get<std::string>(),
                                      j["solver"].get<std::string>(), j["seconds"]["solve"].get<double>(),
                                      j["iterations"].get<int>(), j["converged"].get<bool>() ? "yes" : "**no**",
                                      j["energy"]["final"].get<double>(),
                                      j["constraints"]["max_relative_volume_error"].get<double>(),
                                      j["constraints"]["min_tet_volume_over_eps"].get<double>(),
                                      j["constraints"]["inverted_tets"].get<int>(), j["stretch_percent"].get<double>()));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "report_table: error: %s: %s\n", argv[a], e.what());
      return 1;
    }
  }
  std::printf("| mesh | tets | tet path | solver | solver s | iterations | converged | final energy | max rel. volume error | min vol/eps | inverted | stretch %% |\n");
  std::printf("|---|---:|---|---|---:|---:|---|---:|---:|---:|---:|---:|\n");
  for (const std::string& row : rows) std::printf("%s\n", row.c_str());
  return 0;
}

// `unfold evaluate`: JSON output, report file, and the vertex-count error.
#include <gtest/gtest.h>

#include "test_helpers.hpp"
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "unfold/io/mesh_io.hpp"

namespace {

using unfold::testing::run_command;

void grid(int k, Eigen::MatrixXd& V, Eigen::MatrixXi& F) { unfold::testing::unit_square_grid(k, V, F); }

}  // namespace

TEST(GeodesicMetricsCli, EvaluatePrintsJsonWritesReportAndChecksVertexCounts) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("unfold_evaluate_test_" + std::to_string(getpid()));
  fs::create_directories(dir);
  Eigen::MatrixXd V, W;
  Eigen::MatrixXi F, G;
  grid(12, V, F);
  grid(3, W, G);
  const std::string original = (dir / "plane.off").string(), canonical = (dir / "plane_big.ply").string(),
                    small = (dir / "small.obj").string(), report = (dir / "r.json").string();
  unfold::io::write_surface(original, V, F);
  unfold::io::write_surface(canonical, 1.1 * V, F);  // a uniformly stretched "canonical pose"
  unfold::io::write_surface(small, W, G);
  const std::string cli = UNFOLD_CLI_PATH;

  int status = 0;
  const std::string out =
      run_command(cli + " evaluate " + original + " " + canonical + " --samples 40 --json --report " + report, status);
  ASSERT_EQ(status, 0) << out;
  const nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_NEAR(j["stretch_percent"]["heat"].get<double>(), 10.0, 1e-6);
  EXPECT_NEAR(j["stretch_percent"]["edge_graph"].get<double>(), 10.0, 1e-6);
  EXPECT_EQ(j["geodesic_error"]["samples"].get<int>(), 40);
  // Same shape: only the heat error remains (0.045 on this coarse 13 x 13 grid).
  EXPECT_LT(j["geodesic_error"]["A"].get<double>(), 0.08);
  EXPECT_NEAR(j["extent"]["canonical"]["diagonal"].get<double>(), 1.1 * std::sqrt(2.0), 1e-9);
  EXPECT_EQ(j["surface"]["vertices"].get<int>(), 169);
  std::ifstream in(report);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(nlohmann::json::parse(text.str()), j);

  // The table on stdout.
  const std::string table = run_command(cli + " evaluate " + original + " " + canonical + " --samples 40", status);
  ASSERT_EQ(status, 0) << table;
  EXPECT_NE(table.find("stretch S (heat)"), std::string::npos) << table;
  EXPECT_NE(table.find("geodesic error A"), std::string::npos) << table;
  EXPECT_NE(table.find("extent canonical"), std::string::npos) << table;

  const std::string bad = run_command(cli + " evaluate " + original + " " + small, status);
  EXPECT_NE(status, 0);
  EXPECT_EQ(bad.rfind("unfold: error: " + small + ": has 16 vertices but the original " + original + " has 169", 0), 0u)
      << bad;
  EXPECT_EQ(std::count(bad.begin(), bad.end(), '\n'), 1) << bad;
  fs::remove_all(dir);
}

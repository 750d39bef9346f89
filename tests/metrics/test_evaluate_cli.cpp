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

  // The same pose with its vertices renumbered (as an .stl round trip does): the vertex counts
  // agree, but the measures would compare unrelated vertices (S came out 404 % for a 14 % pose).
  Eigen::MatrixXd R(V.rows(), 3);
  Eigen::MatrixXi RF(F.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i) R.row((i * 7) % V.rows()) = 1.1 * V.row(i);  // 7 is prime to 169
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) RF(f, k) = static_cast<int>((F(f, k) * 7) % V.rows());
  const std::string renumbered = (dir / "renumbered.off").string();
  unfold::io::write_surface(renumbered, R, RF);
  const std::string refused = run_command(cli + " evaluate " + original + " " + renumbered, status);
  EXPECT_NE(status, 0);
  EXPECT_EQ(refused.rfind("unfold: error: " + renumbered + ": only ", 0), 0u) << refused;
  EXPECT_NE(refused.find("not in the original's order"), std::string::npos) << refused;
  EXPECT_EQ(std::count(refused.begin(), refused.end(), '\n'), 1) << refused;
  // Faces listed in another order, or split the other way, keep the vertices: measured, with a warning.
  Eigen::MatrixXi reversed = F.colwise().reverse();
  const std::string reordered = (dir / "reordered.off").string();
  unfold::io::write_surface(reordered, 1.1 * V, reversed);
  const std::string warned = run_command(cli + " evaluate " + original + " " + reordered + " --samples 40 --json", status);
  EXPECT_EQ(status, 0) << warned;
  EXPECT_NE(warned.find("its faces differ from the original's (100.0 % of its edges shared)"), std::string::npos) << warned;
  fs::remove_all(dir);
}

// A canonical pose squashed flat (as folded MDS forms are): heat-method distances on its
// degenerate triangles fall below its straight-line extent, which no geodesic can. evaluate warns
// instead of printing an impossible stretch silently; the original itself gets no warning.
TEST(GeodesicMetricsCli, EvaluateWarnsAboutImpossibleHeatDiameters) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("unfold_evaluate_flat_" + std::to_string(getpid()));
  const std::string data = unfold::testing::shared_data_dir();
  if (data.empty()) GTEST_SKIP() << "../shared/data is absent";
  fs::create_directories(dir);
  // McGill b0 (an ant) at 1,500 vertices, squashed along z (the generated shape's heat distances
  // stay above its extent when squashed).
  const std::string original = (dir / "shape.off").string(), squashed = (dir / "flat.off").string();
  int status = 0;
  run_command(std::string(UNFOLD_CLI_PATH) + " -q simplify " + data + "/mcgill_articulated/b0.obj.xz --vertices 1500 -o " +
                  original,
              status);
  ASSERT_EQ(status, 0);
  const auto mesh = unfold::io::read_surface(original);
  Eigen::MatrixXd flat = mesh.V;
  flat.col(2).setZero();
  unfold::io::write_surface(squashed, flat, mesh.F);
  const std::string err = (dir / "err.txt").string();
  run_command(std::string(UNFOLD_CLI_PATH) + " evaluate " + original + " " + squashed + " 2> " + err, status, false);
  EXPECT_EQ(status, 0);
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("warning: " + squashed + ": heat-method geodesic diameter"), std::string::npos) << text;
  EXPECT_EQ(text.find("warning: " + original), std::string::npos) << text;
  // A long straight strip, whose diameter is about its extent, is no such case.
  Eigen::MatrixXd S;
  Eigen::MatrixXi SF;
  grid(24, S, SF);
  S.col(0) *= 20.0;
  const std::string strip = (dir / "strip.off").string();
  unfold::io::write_surface(strip, S, SF);
  run_command(std::string(UNFOLD_CLI_PATH) + " evaluate " + strip + " " + strip + " 2> " + err, status, false);
  EXPECT_EQ(status, 0);
  std::ifstream in2(err);
  const std::string text2((std::istreambuf_iterator<char>(in2)), {});
  EXPECT_EQ(text2.find("heat-method geodesic diameter"), std::string::npos) << text2;
  fs::remove_all(dir);
}

// `unfold pose --method cmds|lsmds|lmds`: the MDS baselines through the CLI keep the input's
// vertices in order, write a report, and reject options that need the unfolding.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_helpers.hpp"
#include "unfold/example/articulated_shape.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/metrics/surface_measures.hpp"

namespace fs = std::filesystem;

TEST(MdsPoseCli, BaselinesKeepVerticesInOrderAndReport) {
  const fs::path dir = fs::temp_directory_path() / ("unfold_mds_pose_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  unfold::example::ArticulatedShapeOptions o;
  o.target_vertices = 600;
  o.pose_seed = 3;
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  unfold::example::articulated_shape(o, V, F);
  const std::string input = (dir / "body.off").string();
  unfold::io::write_surface(input, V, F);
  const std::string cli = UNFOLD_CLI_PATH;
  for (const std::string method : {"cmds", "lsmds", "lmds"}) {
    const std::string out = (dir / (method + ".obj")).string(), report = (dir / (method + ".json")).string();
    int status = 0;
    const std::string log =
        unfold::testing::run_command(cli + " pose -q --method " + method + " --samples 200 " + input + " -o " + out +
                                         " --report " + report,
                                     status);
    ASSERT_EQ(status, 0) << method << ": " << log;
    const auto form = unfold::io::read_surface(out);
    ASSERT_EQ(form.V.rows(), V.rows()) << method;
    EXPECT_EQ(form.F, F) << method;
    ASSERT_TRUE(form.V.allFinite());
    // An MDS form is not the input moved rigidly (it straightens the bent limbs) ...
    EXPECT_GT(unfold::metrics::pose_distance(V, form.V, F, true), 0.01) << method;
    std::ifstream in(report);
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_EQ(j["method"], method);
    EXPECT_EQ(j["mds"]["samples"].get<int>(), 200);
    EXPECT_EQ(j["mds"]["samples_requested"].get<int>(), 200);
    EXPECT_EQ(j["mds"]["main_component_vertices"].get<int>(), V.rows());
    EXPECT_TRUE(j["stretch_percent"].is_number());
  }
  int status = 0;
  // More samples than vertices: the report says how many MDS embedded (it echoed the request).
  const std::string report = (dir / "all.json").string();
  unfold::testing::run_command(cli + " pose -q --method lmds --samples 5000 " + input + " -o " + (dir / "all.off").string() +
                                   " --report " + report,
                               status);
  ASSERT_EQ(status, 0);
  std::ifstream all(report);
  const nlohmann::json r = nlohmann::json::parse(all);
  EXPECT_EQ(r["mds"]["samples"].get<int>(), V.rows());
  EXPECT_EQ(r["mds"]["samples_requested"].get<int>(), 5000);
  const std::string bad = unfold::testing::run_command(
      cli + " pose --method cmds " + input + " -o " + (dir / "x.off").string() + " --tets-out " +
          (dir / "x.mesh").string(),
      status);
  EXPECT_EQ(status, 2);  // a usage error
  EXPECT_EQ(bad, "unfold: error: --tets-out: needs --method unfold (MDS uses no tets)\n");
  EXPECT_FALSE(fs::exists(dir / "x.off"));
  EXPECT_NE(unfold::testing::run_command(cli + " pose --method spectral " + input + " -o " + (dir / "y.off").string(),
                                         status)
                .size(),
            0u);
  EXPECT_NE(status, 0);
  fs::remove_all(dir);
}

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "align_test_shapes.hpp"
#include "unfold/io/mesh_io.hpp"

namespace fs = std::filesystem;
using unfold::testing::align::bumpy_ellipsoid;
using unfold::testing::align::moved;
using unfold::testing::align::random_rotation;

namespace {
struct CliRun {
  int status = -1;
  std::string out;
};
// Runs the CLI with stderr folded into the captured output when `merge_stderr`.
CliRun run_cli(const std::string& arguments, bool merge_stderr = false) {
  const std::string command = std::string("\"") + UNFOLD_CLI_PATH + "\" " + arguments + (merge_stderr ? " 2>&1" : "");
  CliRun r;
  r.out = unfold::testing::run_command(command, r.status, false);
  return r;
}
std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST(CorrespondCli, MatchesAMovedCopyAndReportsTheMeasures) {
  const fs::path dir = fs::temp_directory_path() / fs::path("unfold-correspond-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  bumpy_ellipsoid(2, V, F);  // 162 vertices
  std::mt19937 rng(21);
  unfold::io::write_surface(dir / "a.off", moved(V, random_rotation(rng), Eigen::RowVector3d(1, 2, 3)), F);
  unfold::io::write_surface(dir / "b.off", V, F);

  const std::string a = (dir / "a.off").string(), b = (dir / "b.off").string(), map = (dir / "map.txt").string();
  const CliRun r = run_cli("correspond " + a + " " + b + " -o " + map + " --ground-truth identity --report " +
                        (dir / "r.json").string() + " -q");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("icp_mean_distance "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("correspondence_cost "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("distortion 0\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("correspondence_cost 0\n"), std::string::npos) << r.out;
  std::string expected;
  for (int i = 0; i < V.rows(); ++i) expected += std::to_string(i) + "\n";
  EXPECT_EQ(read_text(map), expected);
  EXPECT_NE(read_text(dir / "r.json").find("\"distortion\""), std::string::npos);

  // A ground-truth file in the MAP format gives the same answer.
  const CliRun g = run_cli("correspond " + a + " " + b + " -o " + (dir / "map2.txt").string() + " --ground-truth " + map);
  ASSERT_EQ(g.status, 0) << g.out;
  EXPECT_NE(g.out.find("distortion 0\n"), std::string::npos) << g.out;

  // Errors are one line naming the file.
  const CliRun missing = run_cli("correspond " + (dir / "nope.off").string() + " " + b + " -o " + map, true);
  EXPECT_EQ(missing.status, 1);
  EXPECT_EQ(missing.out.rfind("unfold: error: " + (dir / "nope.off").string(), 0), 0u) << missing.out;
  EXPECT_EQ(std::count(missing.out.begin(), missing.out.end(), '\n'), 1) << missing.out;
  {
    std::ofstream bad(dir / "gt.txt");
    bad << "0\nx\n";
  }
  const CliRun bad_gt = run_cli("correspond " + a + " " + b + " -o " + map + " --ground-truth " + (dir / "gt.txt").string(), true);
  EXPECT_EQ(bad_gt.status, 1);
  EXPECT_NE(bad_gt.out.find("gt.txt: line 2"), std::string::npos) << bad_gt.out;
  // No known match at all: an error, not a perfect distortion of 0.
  const auto vertices = unfold::io::read_surface(a).V.rows();
  {
    std::ofstream unknown(dir / "unknown.txt");
    for (Eigen::Index i = 0; i < vertices; ++i) unknown << "-1\n";
  }
  const CliRun none_gt =
      run_cli("correspond " + a + " " + b + " -o " + map + " --ground-truth " + (dir / "unknown.txt").string(), true);
  EXPECT_EQ(none_gt.status, 1) << none_gt.out;
  EXPECT_NE(none_gt.out.find("unknown.txt: every entry is -1"), std::string::npos) << none_gt.out;
  EXPECT_EQ(run_cli("correspond --help").status, 0);
  fs::remove_all(dir);
}

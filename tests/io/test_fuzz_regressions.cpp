// Every file in tests/io/fuzz_regressions (the fuzzers' seed corpus, and every crashing input
// scripts/fuzz.sh ever found) must be read by the reader of its extension without crashing:
// it parses or throws unfold::Error, nothing else. The seeds are valid files, so they must parse.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "unfold/common/error.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/io/surface_check.hpp"

namespace fs = std::filesystem;

TEST(FuzzRegressions, EveryFileParsesOrFailsCleanly) {
  const fs::path dir = UNFOLD_FUZZ_REGRESSIONS_DIR;
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  // Seeds known to be valid (a crash file is named by the fuzzer, e.g. off-crash-<sha1>).
  const std::set<std::string> valid = {"tetrahedron.off", "tetrahedron.obj", "tetrahedron.ply",
                                       "triangle.stl",    "tet.mesh",        "tet.node"};
  int files = 0;
  std::set<std::string> parsed_seeds;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const fs::path p = entry.path();
    const std::string ext = p.extension().string();
    if (ext == ".ele" || ext == ".md") continue;  // read with its .node / documentation
    ++files;
    const bool volume = ext == ".mesh" || ext == ".node";
    try {
      if (volume) {
        const auto m = unfold::io::read_tet_mesh(p);
        EXPECT_GT(m.T.rows(), 0) << p;
      } else {
        const auto m = unfold::io::read_surface(p);
        (void)unfold::io::check_surface(m.V, m.F).describe();
      }
      if (valid.count(p.filename().string())) parsed_seeds.insert(p.filename().string());
    } catch (const unfold::Error& e) {
      EXPECT_FALSE(valid.count(p.filename().string())) << p << " is a valid seed but: " << e.what();
    }
  }
  EXPECT_GT(files, static_cast<int>(valid.size()));  // the seeds and at least one crash input
  EXPECT_EQ(parsed_seeds, valid);  // every seed is present and parses
}

TEST(SurfaceCheck, MatricesOfOtherShapesAreAnError) {
  // Bad content is counted; a face matrix of 2 columns would be read outside its storage.
  EXPECT_THROW(unfold::io::check_surface(Eigen::MatrixXd::Zero(3, 3), Eigen::MatrixXi::Zero(1, 2)), unfold::Error);
  EXPECT_THROW(unfold::io::check_surface(Eigen::MatrixXd::Zero(3, 2), Eigen::MatrixXi::Zero(1, 3)), unfold::Error);
  EXPECT_EQ(unfold::io::check_surface(Eigen::MatrixXd::Zero(3, 3), Eigen::MatrixXi::Constant(1, 3, 9)).out_of_range_faces, 1);
}

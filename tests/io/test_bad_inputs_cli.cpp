// Bad inputs through the CLI (issue 12): every case fails with one line on stderr naming the file
// and the problem, a non-zero exit code and no output file; repairable cases succeed with
// --repair and say what they repaired. `unfold check` names the defects.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "test_helpers.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/common/coordinate_range.hpp"
#include "unfold/common/error.hpp"
#include "unfold/io/surface_check.hpp"
#include "unfold/tet/boundary_faces.hpp"
#include "unfold/tet/tetrahedralize.hpp"

namespace fs = std::filesystem;

namespace {

// A closed, outward-oriented tetrahedron surface: the smallest clean input.
const char* kTetrahedron = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
const char* kTetrahedronFaces = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

class BadInputs : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("unfold_bad_inputs_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& bytes) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p.string();
  }
  static std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  std::string off(const std::string& name, int v, int f, const std::string& vertices, const std::string& faces) {
    return write(name, "OFF\n" + std::to_string(v) + " " + std::to_string(f) + " 0\n" + vertices + faces);
  }

  // Runs `unfold ARGS` with stderr captured separately; returns stderr.
  std::string run(const std::string& args, int& status) {
    const std::string err = (dir_ / "stderr.txt").string();
    unfold::testing::run_command(std::string(UNFOLD_CLI_PATH) + " " + args + " 2> " + err, status, false);
    std::ifstream in(err);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

  // The input must be rejected by `command` with one error line naming it and containing `what`,
  // and no output may appear.
  void expect_rejected(const std::string& command, const std::string& input, const std::string& what,
                       const std::string& output_name = "out.mesh") {
    const fs::path out = dir_ / output_name;
    int status = 0;
    const std::string err = run(command + " " + input + " -o " + out.string(), status);
    EXPECT_NE(status, 0) << command << " " << input;
    EXPECT_EQ(err.rfind("unfold: error: " + input + ": ", 0), 0u) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_NE(err.find(what), std::string::npos) << "expected '" << what << "' in: " << err;
    EXPECT_FALSE(fs::exists(out)) << "partial output left by " << command << " " << input;
    for (const auto& entry : fs::directory_iterator(dir_))  // no temp files of the atomic writer
      EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  }

  // `unfold ARGS` must fail as a usage error: exit code 2, exactly the line "unfold: error:
  // MESSAGE", and no file at `output`.
  void expect_usage_error_without(const std::string& args, const std::string& message, const std::string& output) {
    int status = 0;
    const std::string err = run(args, status);
    EXPECT_EQ(status, 2) << args;
    EXPECT_EQ(err, "unfold: error: " + message + "\n") << args;
    EXPECT_FALSE(fs::exists(output)) << args;
  }

  fs::path dir_;
};

}  // namespace

TEST_F(BadInputs, FilesThatCannotBeRead) {
  expect_rejected("tetrahedralize", (dir_ / "missing.off").string(), "cannot open file (no such file or directory)");
  fs::create_directories(dir_ / "folder.off");
  expect_rejected("tetrahedralize", (dir_ / "folder.off").string(), "it is a directory");
  expect_rejected("tetrahedralize", write("shape.xyz", "1 2 3\n"), "unsupported mesh format '.xyz'");
  expect_rejected("tetrahedralize", write("noext", "OFF\n"), "no extension");
  expect_rejected("tetrahedralize", write("empty.off", ""), "file is empty");
  expect_rejected("pose", write("empty2.obj", "\n\n"), "file is empty", "out.off");
}

TEST_F(BadInputs, WrongFormatAndTruncatedFiles) {
  expect_rejected("tetrahedralize", write("obj_inside.off", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), "bad header");
  expect_rejected("tetrahedralize", off("short.off", 4, 4, kTetrahedron, "3 0 2 1\n3 0 1 3\n"), "declared faces");
  expect_rejected("tetrahedralize", off("few_vertices.off", 4, 4, "0 0 0\n1 0 0\n", ""),
                  "line 5: file ends after 2 of the 4 declared vertices");
  expect_rejected("tetrahedralize", write("binary.stl", std::string(80, ' ') + std::string("\x05\0\0\0", 4) + "abc"),
                  "truncated file");
  expect_rejected("tetrahedralize",
                  write("binary.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n"
                                      "property float y\nproperty float z\nelement face 4\n"
                                      "property list uchar int vertex_indices\nend_header\n\x01\x02"),
                  "truncated file");
  // Compressed data cut short.
  const std::string good = off("good.off", 4, 4, kTetrahedron, kTetrahedronFaces);
  const std::string xz = (dir_ / "cut.off.xz").string(), gz = (dir_ / "cut.off.gz").string();
  unfold::io::write_file_atomic(xz, unfold::io::read_file_bytes(good));
  unfold::io::write_file_atomic(gz, unfold::io::read_file_bytes(good));
  for (const std::string& z : {xz, gz}) {
    std::string bytes;
    {
      std::ifstream in(z, std::ios::binary);
      bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    std::ofstream(z, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
    expect_rejected("tetrahedralize", z, "truncated");
  }
  write("garbage.off.gz", "this is not gzip data at all");
  expect_rejected("tetrahedralize", (dir_ / "garbage.off.gz").string(), "not gzip data (the file does not start with a gzip or zlib header)");
}

TEST_F(BadInputs, BadNumbersAndIndices) {
  expect_rejected("tetrahedralize", off("nan.off", 4, 4, "0 0 0\n1 0 nan\n0 1 0\n0 0 1\n", kTetrahedronFaces),
                  "non-finite vertex coordinate");
  expect_rejected("tetrahedralize", off("inf.off", 4, 4, "0 0 0\n1 0 inf\n0 1 0\n0 0 1\n", kTetrahedronFaces),
                  "non-finite vertex coordinate");
  expect_rejected("tetrahedralize", off("index.off", 4, 4, kTetrahedron, "3 0 2 1\n3 0 1 3\n3 0 3 9\n3 1 2 3\n"),
                  "refers to vertex 9");
  expect_rejected("tetrahedralize", write("index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n"),
                  "line 4: face refers to vertex 7, but the file has 3 vertices");
  expect_rejected("tetrahedralize", write("negative.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -5\n"),
                  "face refers to relative vertex -5, but only 2 vertices precede it");
  expect_rejected("tetrahedralize", off("novertices.off", 0, 0, "", ""), "no vertices");
  expect_rejected("tetrahedralize", write("nofaces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"), "no faces");
}

TEST_F(BadInputs, TopologicalDefectsNeedRepair) {
  struct Case {
    std::string file, what;
  };
  const std::vector<Case> cases = {
      // A cube with its bottom face missing.
      {off("open.off", 8, 10, "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n",
           "3 4 5 6\n3 4 6 7\n3 0 1 5\n3 0 5 4\n3 1 2 6\n3 1 6 5\n3 2 3 7\n3 2 7 6\n3 3 0 4\n3 3 4 7\n"),
       "open surface (4 boundary edges)"},
      // A tetrahedron with a fin on one edge.
      {off("fin.off", 5, 5, std::string(kTetrahedron) + "0.5 -1 0.2\n", std::string(kTetrahedronFaces) + "3 0 1 4\n"),
       "non-manifold edges"},
      // Two separate tetrahedra.
      {off("two.off", 8, 8, std::string(kTetrahedron) + "5 0 0\n6 0 0\n5 1 0\n5 0 1\n",
           std::string(kTetrahedronFaces) + "3 4 6 5\n3 4 5 7\n3 4 7 6\n3 5 6 7\n"),
       "2 components"},
      // A tetrahedron plus a zero-area triangle on one of its edges (vertex 4 on edge 0-1's line).
      {off("sliver.off", 5, 5, std::string(kTetrahedron) + "2 0 0\n", std::string(kTetrahedronFaces) + "3 0 1 4\n"),
       "zero-area faces"},
      // A tetrahedron with one face repeated.
      {off("dupface.off", 4, 5, kTetrahedron, std::string(kTetrahedronFaces) + "3 1 2 3\n"), "duplicate faces"},
  };
  for (const Case& c : cases) {
    expect_rejected("tetrahedralize", c.file, c.what);
    expect_rejected("pose", c.file, c.what, "out.off");
    int status = 0;
    const std::string err = run("tetrahedralize --repair " + c.file + " -o " + (dir_ / "fixed.mesh").string(), status);
    EXPECT_EQ(status, 0) << c.file << ": " << err;
    EXPECT_NE(err.find("warning: " + c.file + ": repairing "), std::string::npos) << err;
    EXPECT_NE(err.find(c.what), std::string::npos) << err;
    EXPECT_TRUE(fs::exists(dir_ / "fixed.mesh")) << c.file;
    fs::remove(dir_ / "fixed.mesh");
  }
}

// Vertices in one plane enclose nothing: one line, before TetGen (which aborted on an assertion
// in its predicates, two lines of its own on stderr, or crashed).
TEST_F(BadInputs, FlatSurfacesEncloseNoVolume) {
  const std::string flat = off("flat.off", 4, 4, "0 0 0\n1 0 0\n0 1 0\n1 1 0\n", kTetrahedronFaces);
  expect_rejected("tetrahedralize", flat, "the surface is flat (all its vertices lie in one plane): it encloses no volume");
  expect_rejected("pose", flat, "it encloses no volume", "out.off");
}

// A surface far smaller or larger than any real one has volumes outside the range of doubles
// (a 1e-100 tetrahedron's volume is 1e-300, and its face areas underflowed to 0, so pose blamed
// "zero-area faces"; TetGen crashed on a 1e200 one): one line naming the size, before TetGen.
TEST_F(BadInputs, SurfacesOfUnsupportedSizeAreRefused) {
  for (const double scale : {1e-100, 1e-45, 1e45, 1e200}) {
    std::ostringstream v;
    v.precision(17);
    v << 0 << " " << 0 << " " << 0 << "\n" << scale << " 0 0\n0 " << scale << " 0\n0 0 " << scale << "\n";
    const std::string tiny = off("scaled.off", 4, 4, v.str(), kTetrahedronFaces);
    expect_rejected("pose", tiny, "outside the supported 1e-40 to 1e+40", "out.off");
    expect_rejected("tetrahedralize", tiny, "rescale the surface");
    // The commands that measure, align, draw or simplify refuse it too: MDS returned the input
    // pose without a word, render drew a blank picture, simplify collapsed nothing, correspond
    // failed in ICP naming no file, evaluate blamed the (valid) triangles.
    expect_rejected("pose --method cmds", tiny, "rescale the surface", "out.off");
    expect_rejected("simplify --vertices 4", tiny, "rescale the surface", "out.off");
    expect_rejected("render", tiny, "rescale the surface", "out.png");
    expect_rejected("correspond " + tiny, tiny, "rescale the surface", "out.map");
    int status = 0;
    const std::string evaluated = run("evaluate " + tiny + " " + tiny + " --report " + (dir_ / "r.json").string(), status);
    EXPECT_EQ(status, 1);
    EXPECT_EQ(evaluated.rfind("unfold: error: " + tiny + ": the bounding-box diagonal is", 0), 0u) << evaluated;
    EXPECT_EQ(std::count(evaluated.begin(), evaluated.end(), '\n'), 1) << evaluated;
    EXPECT_FALSE(fs::exists(dir_ / "r.json"));
    const std::string out =
        unfold::testing::run_command(std::string(UNFOLD_CLI_PATH) + " check " + tiny, status, false);
    EXPECT_EQ(status, 1);
    EXPECT_NE(out.find("outside the supported"), std::string::npos) << out;
    EXPECT_EQ(out.find("zero-area"), std::string::npos) << out;  // areas are measured relative to the size
    EXPECT_THROW(unfold::tet::tetrahedralize(
                     (Eigen::MatrixXd(4, 3) << 0, 0, 0, scale, 0, 0, 0, scale, 0, 0, 0, scale).finished(),
                     (Eigen::MatrixXi(4, 3) << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3).finished()),
                 unfold::Error);
  }
  // Sizes near the bounds pass the whole check.
  for (const double scale : {2e-40, 5e39}) {
    std::ostringstream v;
    v.precision(17);
    v << "0 0 0\n" << scale << " 0 0\n0 " << scale << " 0\n0 0 " << scale << "\n";
    int status = 0;
    const std::string out = unfold::testing::run_command(
        std::string(UNFOLD_CLI_PATH) + " check " + off("ok.off", 4, 4, v.str(), kTetrahedronFaces), status, false);
    EXPECT_EQ(status, 0) << out;
  }
  // The bounds themselves are supported, the next doubles outside are not.
  EXPECT_TRUE(unfold::extent_is_supported(unfold::kMinSupportedExtent));
  EXPECT_TRUE(unfold::extent_is_supported(unfold::kMaxSupportedExtent));
  EXPECT_FALSE(unfold::extent_is_supported(std::nextafter(unfold::kMinSupportedExtent, 0.0)));
  EXPECT_FALSE(unfold::extent_is_supported(std::nextafter(unfold::kMaxSupportedExtent, 1e300)));
  EXPECT_FALSE(unfold::extent_is_supported(std::nan("")));
  // check_surface measures the diagonal without underflow (a squared 1e-200 is 0).
  Eigen::MatrixXd W(4, 3);
  W << 0, 0, 0, 1e-200, 0, 0, 0, 1e-200, 0, 0, 0, 1e-200;
  Eigen::MatrixXi T(4, 3);
  T << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  EXPECT_NEAR(unfold::io::check_surface(W, T).bbox_diagonal, std::sqrt(3.0) * 1e-200, 1e-214);
  EXPECT_EQ(unfold::io::check_surface(W, T).zero_area_faces, 0);
}

// A self-intersecting surface is repaired by default, which moves vertices of the input itself:
// pose says so (it did not, though a repair can move a vertex far: 56 % of the bounding box's
// diagonal on a surface one of whose vertices was mirrored through the centre).
TEST_F(BadInputs, ARepairThatMovesVerticesIsAnnounced) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  unfold::testing::unit_icosphere(3, V, F);
  ASSERT_GE(unfold::testing::fold_vertex_over_neighbour(V, F).first, 0);
  const std::string folded = (dir_ / "folded.off").string();
  unfold::io::write_surface(folded, V, F);
  int status = 0;
  std::string err = run("pose " + folded + " -o " + (dir_ / "p.off").string(), status);
  EXPECT_EQ(status, 0) << err;
  EXPECT_NE(err.find("warning: " + folded + ": the surface intersects itself or has degenerate faces; the repair moved "),
            std::string::npos)
      << err;
  err = run("-q pose " + folded + " -o " + (dir_ / "q.off").string(), status);
  EXPECT_EQ(status, 0);
  EXPECT_EQ(err, "");
  // tetrahedralize runs the same repair and said nothing (only -v named the path).
  err = run("tetrahedralize " + folded + " -o " + (dir_ / "t.mesh").string(), status);
  EXPECT_EQ(status, 0) << err;
  EXPECT_NE(err.find("warning: " + folded + ": the surface intersects itself or has degenerate faces; the repair moved "),
            std::string::npos)
      << err;
}

// The Triangles of tetrahedralize's .mesh are the tet mesh's surface. They were the input's faces
// as read, so after --repair they listed a duplicate and a degenerate face, or missed the faces
// that closed a hole. Clean input keeps its own faces, in its order.
TEST_F(BadInputs, TetrahedralizedSurfaceIsTheTetMeshBoundary) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  unfold::testing::unit_icosphere(1, V, F);
  Eigen::MatrixXi open = F.topRows(F.rows() - 1);  // one face missing
  Eigen::MatrixXi extra(F.rows() + 2, 3);           // a duplicate face and one repeating a vertex
  extra << F, F.row(0), Eigen::RowVector3i(0, 0, 1);
  int status = 0;
  for (const auto& [name, faces] : {std::pair<std::string, Eigen::MatrixXi>{"clean", F}, {"open", open}, {"extra", extra}}) {
    const std::string in = (dir_ / (name + ".off")).string(), out = (dir_ / (name + ".mesh")).string();
    unfold::io::write_surface(in, V, faces);
    const std::string err = run("tetrahedralize " + in + " -o " + out + (name == "clean" ? "" : " --repair"), status);
    ASSERT_EQ(status, 0) << name << ": " << err;
    const unfold::io::TetMesh m = unfold::io::read_tet_mesh(out);
    EXPECT_TRUE(unfold::tet::same_oriented_triangles(m.F, unfold::tet::boundary_faces(m.T))) << name;
    EXPECT_EQ(m.F.rows(), F.rows()) << name;  // the closed icosphere's faces, each once
    if (name == "clean") EXPECT_EQ(m.F, F);
  }
  // pose --tets-out writes the unfolded tet mesh with the same Triangles (it wrote none).
  const std::string in = (dir_ / "clean.off").string(), tets = (dir_ / "posed.mesh").string();
  const std::string err = run("pose " + in + " -o " + (dir_ / "posed.off").string() + " --quality 0 --tets-out " + tets, status);
  ASSERT_EQ(status, 0) << err;
  const unfold::io::TetMesh posed = unfold::io::read_tet_mesh(tets);
  EXPECT_EQ(posed.F, F);
}

// STL cannot keep a pose's vertex order (evaluate then measured 600 % stretch on a pose of 10 %):
// pose says so before it starts.
TEST_F(BadInputs, StlPosesWarnThatTheVertexOrderIsLost) {
  const std::string good = off("good.off", 4, 4, kTetrahedron, kTetrahedronFaces);
  const std::string stl = (dir_ / "p.stl").string();
  int status = 0;
  const std::string err = run("pose " + good + " -o " + stl, status);
  EXPECT_EQ(status, 0) << err;
  EXPECT_NE(err.find("warning: " + stl + ": STL stores every triangle's corners"), std::string::npos) << err;
  EXPECT_EQ(run("pose " + good + " -o " + (dir_ / "p.off").string(), status).find("STL"), std::string::npos);
}

// pose writes -o, --tets-out and --report in one step: a report that cannot be written (a full
// disk, here /dev/full) leaves the previous pose and tet mesh as they were, not a new pose beside
// an old report.
TEST_F(BadInputs, PoseAndCorrespondOutputsAreWrittenAllOrNothing) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this machine";
  const std::string good = off("good.off", 4, 4, kTetrahedron, kTetrahedronFaces);
  const std::string pose = write("keep.off", "old pose"), tets = write("keep.mesh", "old tets");
  int status = 0;
  const std::string err = run("pose " + good + " -o " + pose + " --tets-out " + tets + " --report /dev/full", status);
  EXPECT_EQ(status, 1) << err;
  EXPECT_EQ(err, "unfold: error: /dev/full: cannot write file (no space left on device)\n");
  EXPECT_EQ(unfold::io::read_file_bytes(pose), "old pose");
  EXPECT_EQ(unfold::io::read_file_bytes(tets), "old tets");
  // correspond writes its files after its data on stdout, and none when stdout fails (the map
  // was left behind).
  const std::string map = (dir_ / "m.map").string();
  const std::string failed = run("correspond " + good + " " + good + " -o " + map + " --report " +
                                     (dir_ / "c.json").string() + " > /dev/full",
                                 status);
  EXPECT_EQ(status, 1) << failed;
  EXPECT_EQ(failed.rfind("unfold: error: standard output: cannot write", 0), 0u) << failed;
  EXPECT_FALSE(fs::exists(map));
  EXPECT_FALSE(fs::exists(dir_ / "c.json"));
}

// Data that cannot be written to stdout is an error (it was rc 0 with nothing written).
TEST_F(BadInputs, UnwritableStandardOutputIsAnError) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this machine";
  const std::string good = off("good.off", 4, 4, kTetrahedron, kTetrahedronFaces);
  int status = 0;
  const std::string err = run("check " + good + " > /dev/full", status);
  EXPECT_EQ(status, 1) << err;
  EXPECT_EQ(err.rfind("unfold: error: standard output: cannot write", 0), 0u) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}

TEST_F(BadInputs, ToleratedDefectsWarnAndProceed) {
  // One face flipped: TetGen ignores facet orientation, so this only warns.
  const std::string flipped = off("flipped.off", 4, 4, kTetrahedron, "3 0 1 2\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  int status = 0;
  std::string err = run("tetrahedralize " + flipped + " -o " + (dir_ / "f.mesh").string(), status);
  EXPECT_EQ(status, 0) << err;
  EXPECT_NE(err.find("warning: " + flipped + ": inconsistent orientation"), std::string::npos) << err;
  // -q silences the warning.
  err = run("-q tetrahedralize " + flipped + " -o " + (dir_ / "g.mesh").string(), status);
  EXPECT_EQ(status, 0);
  EXPECT_EQ(err, "");
}

TEST_F(BadInputs, OutputProblemsLeaveNothingBehind) {
  const std::string good = off("good.off", 4, 4, kTetrahedron, kTetrahedronFaces);
  int status = 0;
  std::string err = run("tetrahedralize " + good + " -o " + (dir_ / "no_such_dir" / "t.mesh").string(), status);
  EXPECT_NE(status, 0);
  EXPECT_NE(err.find("cannot create file"), std::string::npos) << err;
  err = run("pose " + good + " -o " + (dir_ / "t.xyz").string(), status);
  EXPECT_NE(status, 0);
  EXPECT_NE(err.find("'.xyz'"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_ / "t.xyz"));
}

// Commands with several outputs check all of them before their work, so a bad --report or
// --tets-out fails at once (one error line) and the main output is not written either.
TEST_F(BadInputs, EveryOutputIsCheckedBeforeTheWork) {
  const std::string good = off("good.off", 4, 4, kTetrahedron, kTetrahedronFaces);
  const std::string missing_dir = (dir_ / "no_such_dir").string();
  auto expect_one_error_and_no_output = [&](const std::string& args, const std::string& bad_path,
                                            const fs::path& main_output) {
    int status = 0;
    const std::string err = run(args, status);
    EXPECT_EQ(status, 1) << args;
    EXPECT_EQ(err, "unfold: error: " + bad_path + ": cannot create file (no such file or directory)\n") << args;
    EXPECT_FALSE(fs::exists(main_output)) << args;
  };
  const fs::path mesh = dir_ / "t.mesh", pose = dir_ / "p.off";
  expect_one_error_and_no_output("tetrahedralize " + good + " -o " + mesh.string() + " --report " + missing_dir + "/r.json",
                                 missing_dir + "/r.json", mesh);
  expect_one_error_and_no_output("pose " + good + " -o " + pose.string() + " --report " + missing_dir + "/r.json",
                                 missing_dir + "/r.json", pose);
  expect_one_error_and_no_output("pose " + good + " -o " + pose.string() + " --tets-out " + missing_dir + "/t.mesh",
                                 missing_dir + "/t.mesh", pose);
  expect_one_error_and_no_output("pose " + good + " -o " + missing_dir + "/p.off", missing_dir + "/p.off", pose);
  // An output folder whose name is taken by a file.
  const std::string file = write("taken", "x");
  int status = 0;
  std::string err = run("example --generate-only -o " + file, status);
  EXPECT_EQ(status, 1);
  EXPECT_EQ(err, "unfold: error: " + file + ": cannot create folder (a file of that name is in the way)\n");
  // An empty name (a script's unset variable) is named as such ("unsupported output format ''"):
  // a usage error for an option's value, the reader's error for an input.
  err = run("pose " + good + " -o ''", status);
  EXPECT_EQ(status, 2);
  EXPECT_EQ(err, "unfold: error: --output: the value is empty\n");
  err = run("check ''", status);
  EXPECT_EQ(status, 1);
  EXPECT_EQ(err, "unfold: error: the input file name is empty\n");
}

// example --generate-only writes a new input.off: an earlier run's pose, picture and report
// would describe another input, so they go (they were left beside it). The summary line of a
// full run is data on stdout, which -q leaves alone (it silenced it).
TEST_F(BadInputs, ExampleOutputsDescribeOneRun) {
  const fs::path out = dir_ / "ex";
  fs::create_directories(out);
  for (const char* stale : {"canonical.off", "before_after.png", "report.json"}) std::ofstream(out / stale) << "old";
  std::ofstream(out / "notes.txt") << "mine";
  int status = 0;
  std::string err = run("example --generate-only --vertices 300 -o " + out.string(), status);
  EXPECT_EQ(status, 0) << err;
  EXPECT_TRUE(fs::exists(out / "input.off"));
  for (const char* stale : {"canonical.off", "before_after.png", "report.json"}) EXPECT_FALSE(fs::exists(out / stale)) << stale;
  EXPECT_TRUE(fs::exists(out / "notes.txt"));  // only the command's own outputs

  const std::string printed = unfold::testing::run_command(
      std::string(UNFOLD_CLI_PATH) + " -q example --vertices 300 -o " + out.string() + " 2> " + (dir_ / "e.txt").string(),
      status, false);
  EXPECT_EQ(status, 0);
  EXPECT_EQ(printed.rfind((out / "canonical.off").string() + ": ", 0), 0u) << printed;
  EXPECT_NE(printed.find(" iterations, stretch "), std::string::npos) << printed;
  EXPECT_EQ(read_text((dir_ / "e.txt").string()), "");
  EXPECT_TRUE(fs::exists(out / "canonical.off"));
}

// A surface whose vertices all lie at one point has no frame: correspond names it (the error came
// from the alignment without a file).
TEST_F(BadInputs, CorrespondNamesASurfaceWithoutExtent) {
  const std::string good = off("good.off", 4, 4, kTetrahedron, kTetrahedronFaces);
  const std::string point = off("point.off", 4, 4, "1 1 1\n1 1 1\n1 1 1\n1 1 1\n", kTetrahedronFaces);
  for (const std::string& args : {good + " " + point + " --normalize-scale", point + " " + good}) {
    int status = 0;
    const std::string err = run("correspond " + args + " -o " + (dir_ / "map.txt").string(), status);
    EXPECT_EQ(status, 1);
    EXPECT_EQ(err, "unfold: error: " + point + ": all vertices lie at one point: the surface has no extent to align\n");
    EXPECT_FALSE(fs::exists(dir_ / "map.txt"));
  }
}

// An output that exists as a folder but takes no files (/proc), or two outputs on one file, fail
// before the work: the main output already there is left as it was.
TEST_F(BadInputs, UnwritableOrDuplicateOutputsLeaveTheOthersAlone) {
  const std::string good = off("good.off", 4, 4, kTetrahedron, kTetrahedronFaces);
  const std::string marker = write("marker.off", "MARKER\n");
  int status = 0;
  std::string err = run("pose " + good + " -o " + marker + " --report /proc/unfold-r.json", status);
  EXPECT_EQ(status, 1);
  EXPECT_EQ(err.find("unfold: error: /proc/unfold-r.json: cannot create file"), 0u) << err;
  EXPECT_EQ(read_text(marker), "MARKER\n");
  err = run("pose " + good + " -o " + marker + " --report " + (dir_ / "." / "marker.off").string(), status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(err.find("cannot write two outputs to one file"), std::string::npos) << err;
  EXPECT_EQ(read_text(marker), "MARKER\n");
}

// An output naming a file the command reads would replace it (a JSON report over the mesh it
// measured, a map over a mesh, a pose over its input): refused before the work, the input left as
// it was, also through a hard link. A .node output's .ele counts as an output.
TEST_F(BadInputs, OutputsOverInputsAreRefused) {
  const std::string good = off("good.off", 4, 4, kTetrahedron, kTetrahedronFaces);
  const std::string other = off("other.off", 4, 4, kTetrahedron, kTetrahedronFaces);
  const std::string text = read_text(good);
  const fs::path link = dir_ / "link.off";
  fs::create_hard_link(good, link);
  auto expect_refused = [&](const std::string& args, const std::string& out, const std::string& in) {
    int status = 0;
    const std::string err = run(args, status);
    EXPECT_EQ(status, 1) << args;
    EXPECT_EQ(err, "unfold: error: " + out + ": cannot write an output over an input of this command (" + in + ")\n")
        << args;
    EXPECT_EQ(read_text(good), text) << args;
  };
  expect_refused("evaluate " + good + " " + other + " --report " + good, good, good);
  expect_refused("pose " + good + " -o " + link.string(), link.string(), good);
  expect_refused("simplify " + good + " -o " + good, good, good);
  expect_refused("tetrahedralize " + good + " -o " + (dir_ / "t.mesh").string() + " --report " + link.string(),
                 link.string(), good);
  expect_refused("correspond " + good + " " + other + " -o " + good, good, good);
  int status = 0;
  const std::string ele = (dir_ / "t.ele").string();
  const std::string err = run("pose " + good + " -o " + (dir_ / "p.off").string() + " --tets-out " +
                                  (dir_ / "t.node").string() + " --report " + ele,
                              status);
  EXPECT_EQ(status, 1);
  EXPECT_EQ(err, "unfold: error: " + ele + ": cannot write two outputs to one file (" + ele + " is the other)\n");
  EXPECT_FALSE(fs::exists(dir_ / "p.off"));
  const std::string ele_gz = (dir_ / "t.ele.gz").string();
  EXPECT_EQ(run("pose " + good + " -o " + (dir_ / "p.off").string() + " --tets-out " + (dir_ / "t.node.gz").string() +
                    " --report " + ele_gz,
                status),
            "unfold: error: " + ele_gz + ": cannot write two outputs to one file (" + ele_gz + " is the other)\n");
  EXPECT_EQ(status, 1);
  // A special file is written through, not replaced: /dev/null is no conflict with anything.
  EXPECT_EQ((run("evaluate " + good + " " + other + " --report /dev/null", status), status), 0);
}

// A measurement that fails on a surface says which file it measured.
TEST_F(BadInputs, EvaluateErrorsNameTheSurface) {
  const std::string flat = off("flat.off", 2, 1, "0 0 0\n1 0 0\n", "3 0 1 1\n");  // one degenerate face
  int status = 0;
  const std::string err = run("evaluate " + flat + " " + flat, status);
  EXPECT_EQ(status, 1);
  EXPECT_EQ(err.find("unfold: error: " + flat + ": "), 0u) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}

// Linux file names are bytes: one that is not UTF-8 still gets its JSON report (the bad bytes
// replaced by U+FFFD) instead of an internal JSON error.
TEST_F(BadInputs, FileNamesThatAreNotUtf8StillGetJsonReports) {
  const std::string bad = off("bad\xff\xfename.off", 4, 4, kTetrahedron, kTetrahedronFaces);
  const std::string report = (dir_ / "r.json").string();
  int status = 0;
  const std::string err = run("-q pose '" + bad + "' -o " + (dir_ / "p.off").string() + " --report " + report, status);
  EXPECT_EQ(status, 0) << err;
  const nlohmann::json j = nlohmann::json::parse(read_text(report));
  EXPECT_NE(j["input"].get<std::string>().find("bad\xef\xbf\xbd\xef\xbf\xbdname.off"), std::string::npos);
}

// Option values: one short message, NaN refused, an unknown command named.
TEST_F(BadInputs, BadOptionValuesAndCommands) {
  const std::string good = off("good.off", 4, 4, kTetrahedron, kTetrahedronFaces);
  const std::string out = (dir_ / "t.mesh").string();
  auto expect_usage_error = [&](const std::string& args, const std::string& message) {
    expect_usage_error_without(args, message, out);
  };
  expect_usage_error("tetrahedralize " + good + " -o " + out + " --quality -1", "--quality: must be 0 or >= 1, got -1");
  // Below a radius-edge bound of 1 TetGen refines for ever (0.9 ran for minutes on 1,500 vertices).
  expect_usage_error("tetrahedralize " + good + " -o " + out + " --quality 0.5", "--quality: must be 0 or >= 1, got 0.5");
  expect_usage_error("pose " + good + " -o " + out + " --quality 0.9", "--quality: must be 0 or >= 1, got 0.9");
  expect_usage_error("tetrahedralize " + good + " -o " + out + " --quality nan", "--quality: not a finite number: 'nan'");
  expect_usage_error("pose " + good + " -o " + out + " --alpha 0", "--alpha: must be > 0, got 0");
  expect_usage_error("simplify " + good + " -o " + out + " --vertices abc", "--vertices: not an integer: 'abc'");
  expect_usage_error("simplify " + good + " -o " + out + " --vertices 3", "--vertices: must be an integer in [4, 100000000], got 3");
  expect_usage_error("pose " + good + " -o " + out + " --coarse-start 3", "--coarse-start: must be 0 or >= 4, got 3");
  expect_usage_error("render " + good + " -o " + (dir_ / "r.png").string() + " --width 16384 --height 16384 --antialias 4",
                     "--width: 16384 x 16384 pixels at --antialias 4 are 4.29e+09 samples, more than 1.07e+09");
  EXPECT_FALSE(fs::exists(dir_ / "r.png"));
  expect_usage_error("index " + good + " --db " + out + " --simplify 3", "--simplify: must be 0 or >= 4, got 3");
  expect_usage_error("index " + good + " --db " + out + " --shard ''", "--shard: '' is not K/N with 1 <= K <= N");
  // Options that would otherwise be ignored or read as something else.
  expect_usage_error("-q -v pose " + good + " -o " + out, "--quiet excludes --verbose");
  // An empty value (an unset shell variable) read as "not given" for an optional output.
  expect_usage_error("pose " + good + " -o " + out + " --report ''", "--report: the value is empty");
  expect_usage_error("correspond " + good + " " + good + " -o ''", "--output: the value is empty");
  expect_usage_error("pose " + good + " -o " + out + " --samples 50",
                     "--samples: applies to the MDS methods only (--method cmds, lsmds or lmds), not to --method unfold");
  expect_usage_error("index " + good + " --db " + out + " --method input --samples 50",
                     "--samples: applies to the MDS methods only (--method cmds, lsmds or lmds), not to --method input");
  expect_usage_error("pose " + good + " -o " + out + " --virtual-edges 3 --noise-seed -1", "--noise-seed: must be >= 0, got -1");
  expect_usage_error("export b0.obj --db " + out + " -o " + (dir_ / "x.off").string() + " --format ply",
                     "--format: applies to --out-dir only; with -o the extension of the file name is the format");
  expect_usage_error("evaluate " + good + " " + good + " --samples 2",
                     "--samples: must be an integer in [3, 10000], got 2");
  expect_usage_error("-q tetrahedralise " + good, "unknown command 'tetrahedralise' (`unfold --help` lists the commands)");
}

// --help anywhere on the line prints the command's help and succeeds, whatever else is wrong with
// the line (CLI11 validated the other options first: an --alpha error instead of the help).
TEST_F(BadInputs, HelpWinsOverBadOptions) {
  for (const std::string args : {"pose --help --alpha 0", "pose --alpha 0 -h", "-q index --shard 9/2 --help"}) {
    int status = 0;
    const std::string out = unfold::testing::run_command(std::string(UNFOLD_CLI_PATH) + " " + args, status);
    EXPECT_EQ(status, 0) << args << ": " << out;
    const std::string command = args.find("pose") != std::string::npos ? "pose" : "index";
    EXPECT_NE(out.find("Usage: unfold " + command + " [OPTIONS]"), std::string::npos) << args << ": " << out;
    EXPECT_EQ(out.find("unfold: error"), std::string::npos) << args << ": " << out;
  }
}

// A solve that stops short is not passed off as a canonical pose: pose and example write their
// outputs (the last iterate, for a look) and the report says "converged": false, but they exit
// with 4 instead of 0, so a script cannot take the pose for a result.
TEST_F(BadInputs, AnUnconvergedSolveExitsWithFour) {
  const std::string example = (dir_ / "ex").string();
  int status = 0;
  const std::string out = unfold::testing::run_command(
      std::string(UNFOLD_CLI_PATH) + " example -q -o " + example + " --vertices 300 --max-iterations 2", status, false);
  EXPECT_EQ(status, 4) << out;
  EXPECT_NE(out.find("NOT converged in 2 iterations"), std::string::npos) << out;  // the result line still prints
  EXPECT_TRUE(fs::exists(fs::path(example) / "canonical.off"));
  const std::string input = example + "/input.off", pose = (dir_ / "p.off").string(), report = (dir_ / "r.json").string();
  std::string err = run("pose " + input + " -o " + pose + " --report " + report + " --max-iterations 2", status);
  EXPECT_EQ(status, 4) << err;
  EXPECT_NE(err.find("warning: " + input + ": the solver did not converge"), std::string::npos) << err;
  EXPECT_TRUE(fs::exists(pose));
  std::ifstream in(report);
  EXPECT_FALSE(nlohmann::json::parse(in)["converged"].get<bool>());
  err = run("pose " + input + " -o " + pose, status);  // converged: 0
  EXPECT_EQ(status, 0) << err;
}

// TetGen cannot split a tet whose split point would lie on the surface (it adds none there), and
// then ignores --max-tet-volume silently: a single tetrahedron stayed one tet at 0.01. Announced.
TEST_F(BadInputs, AnUnmetTetVolumeBoundIsAnnounced) {
  const std::string good = off("good.off", 4, 4, kTetrahedron, kTetrahedronFaces);
  int status = 0;
  std::string err = run("tetrahedralize " + good + " -o " + (dir_ / "t.mesh").string() + " --max-tet-volume 0.01 --report " +
                            (dir_ / "t.json").string(),
                        status);
  EXPECT_EQ(status, 0) << err;
  EXPECT_EQ(err, "unfold: warning: " + good +
                     ": the largest tet holds 1 of the volume, above --max-tet-volume 0.01: TetGen adds no points on the "
                     "surface, so it could not split it\n");
  std::ifstream in(dir_ / "t.json");
  EXPECT_EQ(nlohmann::json::parse(in).at("volume").at("largest_tet_volume_fraction").get<double>(), 1.0);
  err = run("pose " + good + " -o " + (dir_ / "p.off").string() + " --max-tet-volume 0.01", status);
  EXPECT_NE(err.find("above --max-tet-volume 0.01"), std::string::npos) << err;
  err = run("tetrahedralize " + good + " -o " + (dir_ / "u.mesh").string() + " --max-tet-volume 1", status);
  EXPECT_EQ(status, 0);
  EXPECT_EQ(err, "");  // a bound that holds says nothing
}

// --version prints the program version and the two revisions an index records (the scripts name
// pose caches after the solver revision), on stdout, exit code 0, also after a command's name.
TEST_F(BadInputs, VersionNamesTheSolverAndDescriptorRevisions) {
  for (const std::string args : {"--version", "-q --version", "pose --version"}) {
    int status = 0;
    const std::string out = unfold::testing::run_command(std::string(UNFOLD_CLI_PATH) + " " + args, status, false);
    EXPECT_EQ(status, 0) << args;
    EXPECT_EQ(out.rfind("unfold ", 0), 0u) << out;
    EXPECT_NE(out.find("\nsolver revision "), std::string::npos) << out;
    EXPECT_NE(out.find("\ndescriptor cmbof-"), std::string::npos) << out;
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 3) << out;
  }
}

// Data goes to stdout, diagnostics to stderr, at every verbosity: the logs of TetGen and Ipopt
// (-v -v) once went to stdout and broke `unfold -v -v query --json`.
TEST_F(BadInputs, VerboseDiagnosticsStayOffStdout) {
  const std::string good = off("good.off", 4, 4, kTetrahedron, kTetrahedronFaces);
  const std::string out_file = (dir_ / "out.txt").string();
  auto expect_quiet_stdout = [&](const std::string& args, const std::string& log_line) {
    int status = 0;
    const std::string err = run("-v -v " + args + " > " + out_file, status);
    EXPECT_EQ(status, 0) << args << ": " << err;
    EXPECT_NE(err.find(log_line), std::string::npos) << args << ": the library's log is expected on stderr: " << err;
    std::ifstream in(out_file);
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "") << args;
  };
  expect_quiet_stdout("tetrahedralize " + good + " -o " + (dir_ / "t.mesh").string(), "Delaunizing");
  expect_quiet_stdout("pose " + good + " -o " + (dir_ / "p.off").string() + " --solver ipopt", "inf_pr");
}

TEST_F(BadInputs, CheckCommandNamesDefects) {
  const std::string good = off("good.off", 4, 4, kTetrahedron, kTetrahedronFaces);
  const std::string two = off("two.off", 8, 8, std::string(kTetrahedron) + "5 0 0\n6 0 0\n5 1 0\n5 0 1\n",
                              std::string(kTetrahedronFaces) + "3 4 6 5\n3 4 5 7\n3 4 7 6\n3 5 6 7\n");
  int status = 0;
  std::string out = unfold::testing::run_command(std::string(UNFOLD_CLI_PATH) + " check " + good, status, false);
  EXPECT_EQ(status, 0);
  EXPECT_EQ(out, good + ": no defects\n");
  out = unfold::testing::run_command(
      std::string(UNFOLD_CLI_PATH) + " check " + good + " " + two + " " + (dir_ / "none.off").string(), status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(out.find(two + ": 2 components"), std::string::npos) << out;
  EXPECT_NE(out.find("none.off: cannot open file"), std::string::npos) << out;

  // A face given twice is a duplicate face, not also a pair of intersecting faces.
  const std::string twice = off("twice.off", 4, 5, kTetrahedron, std::string(kTetrahedronFaces) + "3 0 2 1\n");
  out = unfold::testing::run_command(std::string(UNFOLD_CLI_PATH) + " check " + twice, status, false);
  EXPECT_EQ(status, 1);
  EXPECT_NE(out.find("1 duplicate faces"), std::string::npos) << out;
  EXPECT_EQ(out.find("intersecting"), std::string::npos) << out;

  // Self-intersections, which pose repairs by moving vertices, are named too (check missed them).
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  unfold::testing::unit_icosphere(3, V, F);
  const std::string sphere = (dir_ / "sphere.off").string();
  unfold::io::write_surface(sphere, V, F);
  out = unfold::testing::run_command(std::string(UNFOLD_CLI_PATH) + " check " + sphere, status, false);
  EXPECT_EQ(status, 0);
  EXPECT_EQ(out, sphere + ": no defects\n");
  ASSERT_GE(unfold::testing::fold_vertex_over_neighbour(V, F).first, 0);
  const std::string folded = (dir_ / "folded.off").string();
  unfold::io::write_surface(folded, V, F);
  out = unfold::testing::run_command(std::string(UNFOLD_CLI_PATH) + " check " + folded, status, false);
  EXPECT_EQ(status, 1);
  EXPECT_NE(out.find(folded + ": "), std::string::npos) << out;
  EXPECT_NE(out.find(" intersecting face pairs"), std::string::npos) << out;
  out = unfold::testing::run_command(std::string(UNFOLD_CLI_PATH) + " check --json " + folded, status, false);
  const nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_FALSE(j[0]["clean"].get<bool>());
  EXPECT_GT(j[0]["defects"]["intersecting_face_pairs"].get<int>(), 0);
}

// The library check on its own: every counter on purpose-built defects.
TEST(SurfaceCheck, CountsEachDefect) {
  Eigen::MatrixXd V(7, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 9, 9, 9;  // 4 duplicates 0; 6 unused
  Eigen::MatrixXi F(7, 3);
  F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3,  // closed tetrahedron
      0, 1, 5,                              // zero area (collinear), makes edge 0-1 non-manifold
      1, 1, 2,                              // repeated index
      4, 2, 3;                              // uses the duplicate vertex 4
  const unfold::io::SurfaceDefects d = unfold::io::check_surface(V, F);
  EXPECT_EQ(d.unreferenced_vertices, 1);
  EXPECT_EQ(d.duplicate_vertices, 1);
  EXPECT_EQ(d.repeated_index_faces, 1);
  EXPECT_EQ(d.zero_area_faces, 1);
  EXPECT_EQ(d.non_manifold_edges, 2);  // 0-1 (three faces) and 2-3 (faces 0 2 / 1 2 3 / 4 2 3)
  EXPECT_GT(d.boundary_edges, 0);
  EXPECT_EQ(d.components, 1);
  EXPECT_FALSE(d.clean());

  Eigen::MatrixXi T(4, 3);
  T << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  const Eigen::MatrixXd W = V.topRows(4);
  EXPECT_TRUE(unfold::io::check_surface(W, T).clean()) << unfold::io::check_surface(W, T).describe();
  T.row(0) << 0, 1, 2;  // flipped
  EXPECT_EQ(unfold::io::check_surface(W, T).misoriented_edges, 3);

  // The counters no reader lets through: two closed tetrahedra sharing only vertex 0 (a bow tie
  // of two fans there), an unused vertex with a NaN coordinate, and a face indexing past the end.
  Eigen::MatrixXd B(8, 3);
  B << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, -1, 0, 0, 0, -1, 0, 0, 0, -1, std::nan(""), 0, 0;
  Eigen::MatrixXi G(9, 3);
  G << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3,  // the first tetrahedron
      0, 4, 5, 0, 6, 4, 0, 5, 6, 4, 6, 5,   // its point reflection, oriented outward
      1, 2, 99;                             // out of range
  const unfold::io::SurfaceDefects b = unfold::io::check_surface(B, G);
  EXPECT_EQ(b.non_finite_vertices, 1);
  EXPECT_EQ(b.out_of_range_faces, 1);
  const unfold::io::SurfaceDefects bow_tie = unfold::io::check_surface(B.topRows(7), G.topRows(8));
  EXPECT_EQ(bow_tie.non_manifold_vertices, 1) << bow_tie.describe();
  EXPECT_EQ(bow_tie.non_manifold_edges, 0);
  EXPECT_EQ(bow_tie.boundary_edges, 0);
  EXPECT_EQ(bow_tie.misoriented_edges, 0);
  EXPECT_EQ(bow_tie.components, 1);  // faces sharing a vertex are one component
}

// Every command that reads a surface, not only pose and tetrahedralize, turns each unreadable
// input into one error line naming it, a non-zero exit code (no crash: a signal would show as a
// status above 128) and no output file.
TEST_F(BadInputs, EveryReadingCommandRejectsUnreadableInputs) {
  const std::string good = off("good.off", 4, 4, kTetrahedron, kTetrahedronFaces);
  fs::create_directories(dir_ / "folder.off");
  const std::vector<std::string> bad = {
      (dir_ / "missing.off").string(),
      (dir_ / "folder.off").string(),
      write("empty.off", ""),
      write("obj_inside.off", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
      off("nan.off", 4, 4, "0 0 0\n1 0 nan\n0 1 0\n0 0 1\n", kTetrahedronFaces),
      off("index.off", 4, 4, kTetrahedron, "3 0 2 1\n3 0 1 3\n3 0 3 9\n3 1 2 3\n"),
      write("nofaces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"),
      write("garbage.off.gz", "this is not gzip data at all"),
  };
  const fs::path out = dir_ / "out";
  // {command line with BAD where the bad input goes, output path it would write}
  const std::vector<std::pair<std::string, std::string>> commands = {
      {"render BAD -o " + out.string() + ".png", out.string() + ".png"},
      {"simplify BAD --vertices 100 -o " + out.string() + ".off", out.string() + ".off"},
      {"evaluate BAD " + good + " --report " + out.string() + ".json", out.string() + ".json"},
      {"evaluate " + good + " BAD --report " + out.string() + ".json", out.string() + ".json"},
      {"correspond BAD " + good + " -o " + out.string() + ".map", out.string() + ".map"},
      {"correspond " + good + " BAD -o " + out.string() + ".map", out.string() + ".map"},
      {"check BAD", ""},
  };
  for (const auto& input : bad)
    for (const auto& [pattern, output] : commands) {
      std::string args = pattern;
      args.replace(args.find("BAD"), 3, input);
      int status = 0;
      const std::string err = run(args, status);
      EXPECT_TRUE(status > 0 && status < 128) << args << ": status " << status;
      EXPECT_EQ(err.rfind("unfold: error: " + input + ": ", 0), 0u) << args << ": " << err;
      EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << args << ": " << err;
      if (!output.empty()) EXPECT_FALSE(fs::exists(output)) << "partial output left by " << args;
    }
}

// Options that only the Newton solver has, that only the unfolding has, that only refine another
// option, or that exclude each other, are usage errors (exit code 2, one line naming the option),
// reported before any output is touched: `example` replaced its input.off and removed the
// previous run's canonical.off before the solver's own check refused the line.
TEST_F(BadInputs, OptionsThatDoNotFitTheMethodOrSolver) {
  const std::string good = off("good.off", 4, 4, kTetrahedron, kTetrahedronFaces);
  const std::string out = (dir_ / "p.off").string();
  auto expect_usage_error = [&](const std::string& args, const std::string& message) {
    expect_usage_error_without(args, message, out);
  };
  const std::string pose = "pose " + good + " -o " + out;
  expect_usage_error(pose + " --solver ipopt --coarse-start 100", "--coarse-start: needs --solver newton, not --solver ipopt");
  expect_usage_error(pose + " --solver ipopt --convex-first-stage", "--convex-first-stage: needs --solver newton, not --solver ipopt");
  expect_usage_error(pose + " --solver ipopt --no-projected-fallback",
                     "--no-projected-fallback: needs --solver newton, not --solver ipopt");
  expect_usage_error(pose + " --solver ipopt --guide 1", "--guide: needs --solver newton, not --solver ipopt");
  expect_usage_error(pose + " --solver ipopt --region-charge 1", "--region-charge: needs --solver newton, not --solver ipopt");
  expect_usage_error(pose + " --coarse-start 100 --guide 1", "--coarse-start: and --guide are two different starts: pick one");
  expect_usage_error(pose + " --guide-keep", "--guide-keep: needs --guide W with W > 0");
  expect_usage_error(pose + " --coarse-barrier 0.01", "--coarse-barrier: applies only with --coarse-start N (N > 0)");
  expect_usage_error(pose + " --noise-seed 3", "--noise-seed: applies only with --virtual-edges K (K > 0)");
  expect_usage_error(pose + " --regions 4", "--regions: applies only with --region-charge W (W > 0)");
  expect_usage_error(pose + " --region-width 0.2", "--region-width: applies only with --region-charge W (W > 0)");
  for (const std::string option : {"--alpha 10", "--solver ipopt", "--quality 2", "--max-iterations 5", "--repair", "--charge log"})
    expect_usage_error(pose + " --method lsmds " + option,
                       option.substr(0, option.find(' ')) + ": applies to --method unfold only, not to --method lsmds");
  expect_usage_error("index " + good + " --db " + (dir_ / "s.db").string() + " --method input --virtual-edges 5",
                     "--virtual-edges: --method input computes no canonical form, so there is no topological noise to add");
  EXPECT_FALSE(fs::exists(dir_ / "s.db"));
  // The options that fit are taken: the MDS baselines take topological noise.
  int status = 0;
  run(pose + " --method cmds --virtual-edges 1 --noise-seed 2", status);
  EXPECT_EQ(status, 0);
  // A coarse start on a surface too small for one is skipped, and the warning says so (it was silent).
  const std::string skipped = run(pose + " --coarse-start 4", status);
  EXPECT_EQ(status, 0) << skipped;
  EXPECT_NE(skipped.find("warning: " + good + ": --coarse-start 4 not used: the surface has 4 vertices"), std::string::npos)
      << skipped;

  // example leaves a previous run's folder as it was.
  const fs::path ex = dir_ / "ex";
  fs::create_directories(ex);
  for (const char* f : {"input.off", "canonical.off", "report.json", "before_after.png"}) std::ofstream(ex / f) << "previous run";
  for (const std::string bad : {" --solver ipopt --coarse-start 100", " --generate-only --alpha 3"}) {
    const std::string err = run("example -o " + ex.string() + bad, status);
    EXPECT_EQ(status, 2) << bad << ": " << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    for (const char* f : {"input.off", "canonical.off", "report.json", "before_after.png"}) {
      std::ifstream in(ex / f);
      std::string text;
      std::getline(in, text);
      EXPECT_EQ(text, "previous run") << bad << ": " << f;
    }
  }
}

// `example` takes the pose options as `pose` does: the virtual edges (topological noise) used to
// be accepted and ignored.
TEST_F(BadInputs, ExampleTakesVirtualEdges) {
  int status = 0;
  const fs::path a = dir_ / "a", b = dir_ / "b";
  run("example -o " + a.string() + " --vertices 200 --quality 0", status);
  ASSERT_EQ(status, 0);
  run("example -o " + b.string() + " --vertices 200 --quality 0 --virtual-edges 30 --noise-seed 3", status);
  ASSERT_EQ(status, 0);
  std::ifstream in(b / "report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  EXPECT_EQ(report.at("virtual_edges").at("count").get<int>(), 30);
  EXPECT_EQ(report.at("virtual_edges").at("seed").get<int>(), 3);
  EXPECT_NE(unfold::io::read_surface(a / "canonical.off").V, unfold::io::read_surface(b / "canonical.off").V);
}

// Found by session 35's CLI audit, each reproduced before the fix.
TEST_F(BadInputs, TetrahedralizeAndEvaluateWriteNothingWhenAnOutputFails) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this machine";
  const std::string good = off("good.off", 4, 4, kTetrahedron, kTetrahedronFaces);
  int status = 0;
  // The tet mesh and its report are one write: the .mesh (or .node and .ele) was left behind.
  for (const char* name : {"t.mesh", "t.node"}) {
    const std::string err = run("tetrahedralize " + good + " -o " + (dir_ / name).string() + " --report /dev/full", status);
    EXPECT_EQ(status, 1) << err;
    EXPECT_EQ(err, "unfold: error: /dev/full: cannot write file (no space left on device)\n");
    EXPECT_FALSE(fs::exists(dir_ / name)) << name;
    EXPECT_FALSE(fs::exists(dir_ / "t.ele"));
  }
  // evaluate's report comes after its data on stdout: a failed stdout leaves no report.
  const std::string err = run("evaluate " + good + " " + good + " --report " + (dir_ / "r.json").string() + " > /dev/full", status);
  EXPECT_EQ(status, 1) << err;
  EXPECT_EQ(err.rfind("unfold: error: standard output: cannot write", 0), 0u) << err;
  EXPECT_FALSE(fs::exists(dir_ / "r.json"));
}

TEST_F(BadInputs, UsageErrorsComeFirstAndIgnoredOptionsAreRefused) {
  const std::string good = off("good.off", 4, 4, kTetrahedron, kTetrahedronFaces);
  const std::string out = (dir_ / "o.off").string();
  // --tets-out with an MDS method is a usage error even when the output name is bad too (exit 1).
  expect_usage_error_without("pose " + good + " -o " + (dir_ / "o.xyz").string() + " --method cmds --tets-out " +
                                 (dir_ / "t.mesh").string(),
                             "--tets-out: needs --method unfold (MDS uses no tets)", dir_ / "t.mesh");
  // A missing input gives its one error line, without the STL warning before it.
  int status = 0;
  const std::string missing = (dir_ / "missing.off").string();
  const std::string err = run("pose " + missing + " -o " + (dir_ / "o.stl").string(), status);
  EXPECT_EQ(status, 1);
  EXPECT_EQ(err.rfind("unfold: error: " + missing + ": ", 0), 0u) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  // Options that the run would ignore.
  expect_usage_error_without("correspond " + good + " " + good + " -o " + (dir_ / "m.map").string() + " --max-sources 5",
                             "--max-sources requires --ground-truth", dir_ / "m.map");
  expect_usage_error_without("example -o " + (dir_ / "ex").string() + " --generate-only --pose 0 --bend 0.5",
                             "--bend: bends a posed shape's joints, and --pose 0 keeps the limbs straight",
                             dir_ / "ex" / "input.off");
  // Sizes whose cost grows without bound.
  expect_usage_error_without("pose " + good + " -o " + out + " --method cmds --samples 10001",
                             "--samples: must be an integer in [4, 10000], got 10001", out);
  expect_usage_error_without("evaluate " + good + " " + good + " --samples 10001",
                             "--samples: must be an integer in [3, 10000], got 10001", out);
  expect_usage_error_without("tetrahedralize " + good + " -o " + (dir_ / "t.mesh").string() + " --max-tet-volume 1e-7",
                             "--max-tet-volume: must be 0 or >= 1e-06, got 1e-7", dir_ / "t.mesh");
  expect_usage_error_without("pose " + good + " -o " + out + " --region-charge 1 --regions 1001",
                             "--regions: must be an integer in [1, 1000], got 1001", out);
  expect_usage_error_without("pose " + good + " -o " + out + " --virtual-edges 100001",
                             "--virtual-edges: must be an integer in [0, 100000], got 100001", out);
  // Every command's help names the global options, which work after the command too.
  const std::string help = unfold::testing::run_command(std::string(UNFOLD_CLI_PATH) + " pose --help", status);
  EXPECT_EQ(status, 0);
  EXPECT_NE(help.find("Global options (before or after the command): -q/--quiet, -v/--verbose, --threads N"),
            std::string::npos);
}

TEST_F(BadInputs, ErrorsSayWhatIsWrongOnOneLine) {
  int status = 0;
  // A file name with a line break stays on one line.
  const std::string odd = (dir_ / "two\nlines.off").string();
  std::string err = run("check '" + odd + "'", status);
  EXPECT_EQ(status, 1);
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("two\\nlines.off"), std::string::npos) << err;
  // A device never ends: refused at once (reading /dev/zero grew memory until bad_alloc).
  if (fs::exists("/dev/zero")) {
    const std::string zero = write("placeholder", "");
    fs::remove(zero);
    fs::create_symlink("/dev/zero", dir_ / "zero.off");
    err = run("check " + (dir_ / "zero.off").string(), status);
    EXPECT_EQ(status, 1);
    EXPECT_EQ(err, "unfold: error: " + (dir_ / "zero.off").string() + ": cannot read a device file (it never ends or is a terminal)\n");
  }
  // Every vertex at one point: no scale fixes that.
  const std::string point = off("point.off", 4, 4, "1 1 1\n1 1 1\n1 1 1\n1 1 1\n", kTetrahedronFaces);
  expect_rejected("pose", point, "every vertex is at the same point (the bounding-box diagonal is 0): there is no surface",
                  "o.off");
  // An extra ground-truth line is named as one (it was blamed on its index being out of range).
  const std::string good = off("good.off", 4, 4, kTetrahedron, kTetrahedronFaces);
  const std::string gt = write("gt.txt", "0\n1\n2\n3\n4\n");
  err = run("correspond " + good + " " + good + " -o " + (dir_ / "m.map").string() + " --ground-truth " + gt, status);
  EXPECT_EQ(status, 1);
  EXPECT_EQ(err, "unfold: error: " + gt + ": line 5: more entries than the 4 source vertices\n");
  // A region width below the edges names the width (it was "region 0 collapsed to a point").
  err = run("pose " + good + " -o " + (dir_ / "o.off").string() + " --region-charge 1 --region-width 1e-30", status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(err.find("region 0 holds only its centre: the region width 1e-30 (--region-width) is too small"),
            std::string::npos)
      << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  // The default width still works on the smallest mesh.
  err = run("pose " + good + " -o " + (dir_ / "o.off").string() + " --region-charge 1", status);
  EXPECT_EQ(status, 0) << err;
}

TEST_F(BadInputs, RepairClosesATetWithAFaceMissingAndFarSurfacesWarn) {
  // Three of a tet's four faces: --repair closes the hole (it was "need at least 4 triangles").
  const std::string open = off("open.off", 4, 3, kTetrahedron, "3 0 2 1\n3 0 1 3\n3 0 3 2\n");
  int status = 0;
  std::string err = run("tetrahedralize --repair " + open + " -o " + (dir_ / "t.mesh").string(), status);
  EXPECT_EQ(status, 0) << err;
  EXPECT_TRUE(fs::exists(dir_ / "t.mesh"));
  // One triangle and faces the repair drops (a repeated corner, no area) cannot enclose a volume:
  // refused before TetGen (which aborted on the flat remainder, two lines on stderr).
  const std::pair<std::string, std::string> cases[] = {
      {"3 0 2 1\n3 3 3 0\n", "need at least 3 triangles"},
      {"3 0 2 1\n3 0 3 3\n3 1 1 2\n", "1 of the 3 triangles have three distinct corners and an area"}};
  for (const auto& [faces, what] : cases) {
    const std::string bad = off("degenerate.off", 4, static_cast<int>(std::count(faces.begin(), faces.end(), '\n')),
                                kTetrahedron, faces);
    expect_rejected("tetrahedralize -q --repair", bad, what);
  }
  const std::string collinear =
      off("collinear.off", 5, 3, "0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 2\n", "3 0 2 1\n3 0 3 4\n3 3 4 0\n");
  expect_rejected("tetrahedralize -q --repair", collinear, "1 of the 3 triangles have three distinct corners and an area");
  // A surface far from the origin relative to its size says its coordinates lost digits.
  const std::string far = off("far.off", 4, 4, "1e9 0 0\n1000000001 0 0\n1e9 1 0\n1e9 0 1\n", kTetrahedronFaces);
  err = run("tetrahedralize " + far + " -o " + (dir_ / "f.mesh").string(), status);
  EXPECT_EQ(status, 0) << err;
  EXPECT_NE(err.find(far + ": the surface lies 5.8e+08 times its size away from the origin"), std::string::npos) << err;
}

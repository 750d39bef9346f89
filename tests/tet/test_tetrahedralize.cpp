// Tests of the tetrahedralization stage: vertex order kept, positive tets, volume and boundary
// of the input surface reproduced, repair paths on defective input and on real data.
#include <gtest/gtest.h>

#include "test_helpers.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "unfold/common/error.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/mesh/simplify_surface.hpp"
#include "unfold/tet/self_intersections.hpp"
#include "unfold/tet/tetgen_process.hpp"
#include "unfold/tet/tetrahedralize.hpp"

namespace {

using unfold::tet::TetrahedralizeOptions;
using unfold::tet::TetrahedralizeResult;
using Face = std::array<int, 3>;

// Subdivided icosahedron projected on the unit sphere, outward faces.
void icosphere(int levels, Eigen::MatrixXd& V, Eigen::MatrixXi& F) { unfold::testing::unit_icosphere(levels, V, F); }

// Surface of the box [0,2]x[0,1]x[0,1] with a k x k grid of quads on every side, outward.
void box_surface(int k, Eigen::MatrixXd& V, Eigen::MatrixXi& F) {
  std::map<std::array<int, 3>, int> index;
  std::vector<Eigen::Vector3d> pts;
  std::vector<Face> faces;
  auto vid = [&](int i, int j, int l) {
    auto [it, inserted] = index.emplace(std::array<int, 3>{i, j, l}, static_cast<int>(pts.size()));
    if (inserted) pts.emplace_back(2.0 * i / k, static_cast<double>(j) / k, static_cast<double>(l) / k);
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side)
      for (int a = 0; a < k; ++a)
        for (int b = 0; b < k; ++b) {
          auto corner = [&](int da, int db) {
            std::array<int, 3> c{};
            c[axis] = side * k;
            c[(axis + 1) % 3] = a + da;
            c[(axis + 2) % 3] = b + db;
            return vid(c[0], c[1], c[2]);
          };
          const int p00 = corner(0, 0), p10 = corner(1, 0), p11 = corner(1, 1), p01 = corner(0, 1);
          // (axis+1, axis+2, axis) is right-handed: this winding faces +axis.
          if (side == 1) {
            faces.push_back({p00, p10, p11});
            faces.push_back({p00, p11, p01});
          } else {
            faces.push_back({p00, p11, p10});
            faces.push_back({p00, p01, p11});
          }
        }
  V.resize(pts.size(), 3);
  for (size_t i = 0; i < pts.size(); ++i) V.row(i) = pts[i].transpose();
  F.resize(faces.size(), 3);
  for (size_t i = 0; i < faces.size(); ++i) F.row(i) << faces[i][0], faces[i][1], faces[i][2];
}

// Torus (R = 1, r = 0.4) on a u x v grid, outward.
void torus(int nu, int nv, Eigen::MatrixXd& V, Eigen::MatrixXi& F) { unfold::testing::torus(1.0, 0.4, nu, nv, V, F); }

double divergence_volume(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  double vol = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    vol += a.dot(b.cross(c)) / 6.0;
  }
  return vol;
}

double tet_volume(const Eigen::MatrixXd& V, const Eigen::MatrixXi& T, Eigen::Index t) {
  const Eigen::Vector3d a = V.row(T(t, 0)), b = V.row(T(t, 1)), c = V.row(T(t, 2)), d = V.row(T(t, 3));
  return (b - a).dot((c - a).cross(d - a)) / 6.0;
}

Face canonical(int a, int b, int c) {  // rotation with the smallest index first, orientation kept
  if (b < a && b < c) return {b, c, a};
  if (c < a && c < b) return {c, a, b};
  return {a, b, c};
}

// Outward boundary faces of a positively oriented tet mesh.
std::set<Face> oriented_boundary(const Eigen::MatrixXi& T) {
  static constexpr int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  std::map<Face, int> count;  // by sorted triple
  std::map<Face, Face> oriented;
  for (Eigen::Index t = 0; t < T.rows(); ++t)
    for (const auto& f : kFace) {
      Face s{T(t, f[0]), T(t, f[1]), T(t, f[2])};
      const Face o = canonical(s[0], s[1], s[2]);
      std::sort(s.begin(), s.end());
      ++count[s];
      oriented[s] = o;
    }
  std::set<Face> out;
  for (const auto& [s, c] : count)
    if (c == 1) out.insert(oriented[s]);
  return out;
}

std::set<Face> face_set(const Eigen::MatrixXi& F) {
  std::set<Face> out;
  for (Eigen::Index f = 0; f < F.rows(); ++f) out.insert(canonical(F(f, 0), F(f, 1), F(f, 2)));
  return out;
}

// Properties every result must have.
void expect_valid(const Eigen::MatrixXd& V, const TetrahedralizeResult& r) {
  const Eigen::Index n = V.rows();
  ASSERT_GE(r.V.rows(), n);
  ASSERT_GT(r.T.rows(), 0);
  EXPECT_GE(r.T.minCoeff(), 0);
  EXPECT_LT(r.T.maxCoeff(), r.V.rows());
  // First n rows are the input vertices, moved at most by the reported repair displacement.
  for (Eigen::Index i = 0; i < n; ++i)
    ASSERT_LE((r.V.row(i) - V.row(i)).norm(), r.max_repair_displacement) << "vertex " << i;
  int nonpositive = 0;
  for (Eigen::Index t = 0; t < r.T.rows(); ++t) nonpositive += !(tet_volume(r.V, r.T, t) > 0);
  EXPECT_EQ(nonpositive, 0);
  for (const auto& f : oriented_boundary(r.T))
    for (int v : f) ASSERT_LT(v, n) << "Steiner point on the boundary";
}

double total_volume(const TetrahedralizeResult& r) {
  double vol = 0;
  for (Eigen::Index t = 0; t < r.T.rows(); ++t) vol += tet_volume(r.V, r.T, t);
  return vol;
}

TEST(Tetrahedralize, SphereKeepsVerticesVolumeAndBoundary) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  icosphere(3, V, F);
  const auto r = unfold::tet::tetrahedralize(V, F);
  expect_valid(V, r);
  EXPECT_EQ(r.path, "tetgen");
  EXPECT_TRUE(r.V.topRows(V.rows()) == V);  // exactly, not approximately
  EXPECT_EQ(r.repaired_vertices, 0);
  EXPECT_TRUE(r.isolated_vertices.empty());
  EXPECT_TRUE(r.boundary_matches_input);
  EXPECT_EQ(oriented_boundary(r.T), face_set(F));
  EXPECT_NEAR(total_volume(r), divergence_volume(V, F), 1e-9 * divergence_volume(V, F));
}

TEST(Tetrahedralize, BoxAndTorus) {
  for (int shape = 0; shape < 2; ++shape) {
    Eigen::MatrixXd V;
    Eigen::MatrixXi F;
    if (shape == 0) {
      box_surface(6, V, F);
    } else {
      torus(48, 16, V, F);
    }
    SCOPED_TRACE(shape == 0 ? "box" : "torus");
    const double vol = divergence_volume(V, F);
    ASSERT_GT(vol, 0);
    const auto r = unfold::tet::tetrahedralize(V, F);
    expect_valid(V, r);
    EXPECT_EQ(r.path, "tetgen");
    EXPECT_TRUE(r.V.topRows(V.rows()) == V);
    EXPECT_EQ(oriented_boundary(r.T), face_set(F));
    EXPECT_NEAR(total_volume(r), vol, 1e-9 * vol);
  }
}

TEST(Tetrahedralize, QualityAndMaxVolumeAddOnlyInteriorPoints) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  icosphere(2, V, F);
  const auto plain = unfold::tet::tetrahedralize(V, F);
  TetrahedralizeOptions opt;
  opt.quality = 1.5;
  opt.max_volume_fraction = 0.002;
  const auto r = unfold::tet::tetrahedralize(V, F, opt);
  expect_valid(V, r);
  EXPECT_GT(r.V.rows(), V.rows());
  EXPECT_GT(r.T.rows(), plain.T.rows());
  EXPECT_TRUE(r.V.topRows(V.rows()) == V);
  EXPECT_EQ(oriented_boundary(r.T), face_set(F));
  const double vol = divergence_volume(V, F);
  EXPECT_NEAR(total_volume(r), vol, 1e-9 * vol);
  double largest = 0;
  for (Eigen::Index t = 0; t < r.T.rows(); ++t) largest = std::max(largest, tet_volume(r.V, r.T, t));
  EXPECT_LE(largest, 0.002 * vol * (1 + 1e-6));
  // The radius-edge bound alone (no volume limit) is what --quality asks for: it removes the
  // plain mesh's badly shaped tets (TetGen cannot always meet it next to the fixed surface).
  TetrahedralizeOptions quality_only;
  quality_only.quality = 1.5;
  const auto q = unfold::tet::tetrahedralize(V, F, quality_only);
  expect_valid(V, q);
  auto above = [](const unfold::tet::TetrahedralizeResult& m, double bound) {
    int count = 0;
    for (Eigen::Index t = 0; t < m.T.rows(); ++t) {
      Eigen::Vector3d p[4];
      for (int k = 0; k < 4; ++k) p[k] = m.V.row(m.T(t, k)).transpose();
      Eigen::Matrix3d A;
      Eigen::Vector3d b;
      for (int k = 0; k < 3; ++k) {
        A.row(k) = (p[k + 1] - p[0]).transpose();
        b[k] = 0.5 * (p[k + 1] - p[0]).squaredNorm();
      }
      const double circumradius = A.fullPivLu().solve(b).norm();
      double shortest = std::numeric_limits<double>::infinity();
      for (int a = 0; a < 4; ++a)
        for (int c = a + 1; c < 4; ++c) shortest = std::min(shortest, (p[a] - p[c]).norm());
      count += circumradius / shortest > bound;
    }
    return count;
  };
  const int bad_quality = above(q, 1.5), bad_plain = above(plain, 1.5);
  std::printf("tets with radius-edge ratio > 1.5: %d of %lld with quality 1.5, %d of %lld without\n", bad_quality,
              static_cast<long long>(q.T.rows()), bad_plain, static_cast<long long>(plain.T.rows()));
  EXPECT_LT(bad_quality, bad_plain / 2);
}

TEST(Tetrahedralize, UnreferencedVertices) {
  Eigen::MatrixXd S;
  Eigen::MatrixXi F;
  icosphere(2, S, F);
  const Eigen::Index n = S.rows();
  Eigen::MatrixXd V(n + 2, 3);
  V.topRows(n) = S;
  V.row(n) << 0.1, 0.05, -0.02;  // inside: becomes an interior vertex
  V.row(n + 1) << 3.0, 0.0, 0.0;  // outside: kept in V, in no tet, reported
  const auto r = unfold::tet::tetrahedralize(V, F);
  expect_valid(V, r);
  EXPECT_EQ(r.path, "tetgen");
  EXPECT_TRUE(r.V.topRows(V.rows()) == V);
  EXPECT_TRUE((r.T.array() == static_cast<int>(n)).any());
  EXPECT_EQ(r.isolated_vertices, std::vector<int>{static_cast<int>(n + 1)});
  EXPECT_EQ(r.isolated_stand_ins, std::vector<int>{-1});  // no tet vertex at its position
  EXPECT_EQ(oriented_boundary(r.T), face_set(F));
}

TEST(Tetrahedralize, FoldOverIsRepaired) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  icosphere(3, V, F);
  // Push vertex v over its neighbour u: its fan then folds over u's fan.
  const Eigen::MatrixXd V_before = V;
  const auto [v, u] = unfold::testing::fold_vertex_over_neighbour(V, F);
  ASSERT_GE(v, 0);
  const Eigen::RowVector3d pu = V_before.row(u), pv = V_before.row(v);
  const auto defects = unfold::tet::find_soup_defects(V, F);
  ASSERT_GT(defects.intersecting_pairs.size(), 0u) << "the test surface should self-intersect";

  TetrahedralizeOptions strict;
  strict.repair = false;
  EXPECT_THROW(unfold::tet::tetrahedralize(V, F, strict), unfold::Error);

  const auto r = unfold::tet::tetrahedralize(V, F);
  expect_valid(V, r);
  EXPECT_EQ(r.path, "tetgen-after-repair");
  EXPECT_GT(r.repaired_vertices, 0);
  EXPECT_LT(r.repaired_vertices, 40);
  EXPECT_GT(r.max_repair_displacement, 0);
  // Local: well under the length of the folded edge (measured 0.014 against 0.16).
  EXPECT_LT(r.max_repair_displacement, 0.5 * (pu - pv).norm());
  EXPECT_EQ(oriented_boundary(r.T), face_set(F));
  // The repaired surface is clean and the tets fill exactly its volume.
  EXPECT_TRUE(unfold::tet::find_soup_defects(r.V.topRows(V.rows()), F).clean());
  const double vol = divergence_volume(r.V.topRows(V.rows()), F);
  EXPECT_NEAR(total_volume(r), vol, 1e-9 * vol);
}

TEST(Tetrahedralize, OpenSurfaceErrorsWithoutRepairAndIsClosedWithRepair) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F0;
  icosphere(2, V, F0);
  Eigen::MatrixXi F = F0.bottomRows(F0.rows() - 1);  // one triangle missing
  TetrahedralizeOptions strict;
  strict.repair = false;
  try {
    unfold::tet::tetrahedralize(V, F, strict);
    ADD_FAILURE() << "expected an error";
  } catch (const unfold::Error& e) {
    EXPECT_NE(std::string(e.what()).find("open surface: 3 boundary edges"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--no-repair"), std::string::npos) << e.what();
  }
  const auto r = unfold::tet::tetrahedralize(V, F);
  expect_valid(V, r);
  EXPECT_EQ(r.path, "tetgen-after-repair");
  EXPECT_EQ(r.filled_holes, 1);
  EXPECT_EQ(r.added_faces, 1);
  EXPECT_EQ(r.repaired_vertices, 0);
  EXPECT_EQ(oriented_boundary(r.T), face_set(F0));  // the hole is closed by the missing face

  // A larger hole: the fan of one vertex removed; that vertex is then in no face and outside.
  const int center = F0(0, 0);
  std::vector<int> keep;
  for (Eigen::Index f = 0; f < F0.rows(); ++f)
    if (F0(f, 0) != center && F0(f, 1) != center && F0(f, 2) != center) keep.push_back(static_cast<int>(f));
  Eigen::MatrixXi G(keep.size(), 3);
  for (size_t k = 0; k < keep.size(); ++k) G.row(k) = F0.row(keep[k]);
  const auto q = unfold::tet::tetrahedralize(V, G);
  expect_valid(V, q);
  EXPECT_EQ(q.filled_holes, 1);
  EXPECT_EQ(q.added_faces, static_cast<int>(F0.rows() - G.rows()) - 2);
  EXPECT_EQ(q.isolated_vertices, std::vector<int>{center});
  EXPECT_TRUE(q.V.row(center) == V.row(center));
}

TEST(Tetrahedralize, LastResortKeepsEveryVertex) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  torus(48, 16, V, F);
  TetrahedralizeOptions opt;
  const auto r = unfold::tet::tetrahedralize_by_winding_number(V, F, opt);
  expect_valid(V, r);
  EXPECT_EQ(r.path, "delaunay-winding");
  EXPECT_TRUE(r.V == V);  // Delaunay of the vertices: no new points
  EXPECT_TRUE(r.isolated_vertices.empty());
  const double vol = divergence_volume(V, F);
  EXPECT_NEAR(total_volume(r), vol, 0.05 * vol);  // the hole of the torus is not filled
}

TEST(Tetrahedralize, RejectsBadInput) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  icosphere(1, V, F);
  Eigen::MatrixXi G = F;
  G(3, 1) = static_cast<int>(V.rows());
  EXPECT_THROW(unfold::tet::tetrahedralize(V, G), unfold::Error);
  Eigen::MatrixXd W = V;
  W(2, 2) = NAN;
  EXPECT_THROW(unfold::tet::tetrahedralize(W, F), unfold::Error);
}

// Real meshes on which plain TetGen -pY fails (self-intersections), and SCAPE mesh000 on which
// it succeeds with the paper's tet count.
class TetrahedralizeData : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = UNFOLD_DATA_DIR;
    if (!std::filesystem::exists(dir_)) GTEST_SKIP() << "no benchmark data at " << dir_;
  }
  std::filesystem::path dir_;
};

TEST_F(TetrahedralizeData, Mesh000MatchesPaperTetCount) {
  const auto m = unfold::io::read_surface(dir_ / "scape/mesh000.off.xz");
  const auto r = unfold::tet::tetrahedralize(m.V, m.F);
  expect_valid(m.V, r);
  EXPECT_EQ(r.path, "tetgen");
  EXPECT_EQ(r.T.rows(), 43947);
  EXPECT_TRUE(r.boundary_matches_input);
}

TEST_F(TetrahedralizeData, KnownFailingMeshesAreRepaired) {
  for (const char* name : {"scape/mesh012.off.xz", "scape/mesh003.off.xz", "mcgill_articulated/b204.obj.xz",
                           "mcgill_articulated/b110.obj.xz", "watertight/282.off.xz"}) {
    SCOPED_TRACE(name);
    const auto m = unfold::io::read_surface(dir_ / name);
    EXPECT_FALSE(unfold::tet::find_soup_defects(m.V, m.F).clean());
    TetrahedralizeOptions strict;
    strict.repair = false;
    EXPECT_THROW(unfold::tet::tetrahedralize(m.V, m.F, strict), unfold::Error);
    const auto r = unfold::tet::tetrahedralize(m.V, m.F);
    expect_valid(m.V, r);
    EXPECT_EQ(r.path, "tetgen-after-repair");
    EXPECT_GT(r.intersecting_pairs, 0);
    EXPECT_LT(r.max_repair_displacement, 0.02 * r.bbox_diagonal);
    EXPECT_LT(r.repaired_vertices, m.V.rows() / 20);
    EXPECT_TRUE(r.boundary_matches_input);
    EXPECT_TRUE(r.isolated_vertices.empty());
    const Eigen::MatrixXd moved = r.V.topRows(m.V.rows());
    const double vol = divergence_volume(moved, m.F);
    EXPECT_NEAR(total_volume(r), vol, 1e-9 * vol);
  }
}

// Simplified to 3,000 vertices (as `unfold index` does), these three give TetGen -pY flat tets of
// co-planar boundary vertices, which made the unfolding problem reject the rest state; they are
// dropped and the rest state is valid.
TEST_F(TetrahedralizeData, FlatTetsOfSimplifiedWatertightShapesAreDropped) {
  for (const char* name : {"watertight/143.off.xz", "watertight/152.off.xz", "watertight/160.off.xz"}) {
    SCOPED_TRACE(name);
    const auto m = unfold::io::read_surface(dir_ / name);
    Eigen::MatrixXd V;
    Eigen::MatrixXi F;
    unfold::mesh::simplify_surface(m.V, m.F, 3000, V, F);
    const auto r = unfold::tet::tetrahedralize(V, F);
    expect_valid(V, r);
    EXPECT_EQ(r.path, "tetgen");
    EXPECT_GT(r.dropped_flat_tets, 0);
    EXPECT_FALSE(r.boundary_matches_input);  // the dropped tets' inner faces are boundary now
    const double mean = total_volume(r) / static_cast<double>(r.T.rows());
    for (Eigen::Index t = 0; t < r.T.rows(); ++t) ASSERT_GT(tet_volume(r.V, r.T, t), 1e-14 * mean) << "tet " << t;
    EXPECT_NEAR(total_volume(r), divergence_volume(V, F), 1e-9 * total_volume(r));
  }
}

}  // namespace

namespace {

// TetGen 1.5 crashes (SIGSEGV) on some intersecting input; the crash stays in the child process.
TEST(TetrahedralizeTetgenProcess, CrashOrErrorIsReportedNotFatal) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  icosphere(2, V, F);
  unfold::tet::detail::TetgenMesh ok;
  EXPECT_EQ(unfold::tet::detail::run_tetgen(V, &F, "pYJQ", false, ok), "");
  EXPECT_EQ(ok.V.rows(), V.rows());
  EXPECT_GT(ok.T.rows(), 0);
  // Two copies of the sphere, one shifted by half a radius: the surfaces cross.
  Eigen::MatrixXd W(2 * V.rows(), 3);
  W.topRows(V.rows()) = V;
  W.bottomRows(V.rows()) = V.rowwise() + Eigen::RowVector3d(0.5, 0.1, 0.05);
  Eigen::MatrixXi G(2 * F.rows(), 3);
  G.topRows(F.rows()) = F;
  G.bottomRows(F.rows()) = F.array() + static_cast<int>(V.rows());
  unfold::tet::detail::TetgenMesh bad;
  const std::string why = unfold::tet::detail::run_tetgen(W, &G, "pYJQ", false, bad);
  EXPECT_NE(why, "");
  // The public function repairs or falls back, never crashes.
  const auto r = unfold::tet::tetrahedralize(W, G);
  expect_valid(W, r);
  EXPECT_NE(r.path, "tetgen");
}

}  // namespace

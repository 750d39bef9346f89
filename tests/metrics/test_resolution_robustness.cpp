// Resolution robustness (Sec. 4.3, Fig. 13): a shape unfolded at its resolution and simplified to
// about 1.5K irregular tets gives nearly the same canonical pose: much closer to the fine
// canonical pose than the input pose is (measured with the defaults of session 12, log charge on a
// quality tet mesh: 0.0083 apart against 0.0711 from the input, 5.8K and 1.5K tets; the former
// defaults, linear charge on TetGen -pY meshes, gave 0.0152 against 0.0706 at 7.7K and 1.6K).
#include <gtest/gtest.h>

#include <cstdio>

#include "unfold/example/articulated_shape.hpp"
#include "unfold/mesh/simplify_surface.hpp"
#include "unfold/metrics/aligned_surface_distance.hpp"
#include "unfold/solve/canonical_pose.hpp"

namespace {

TEST(ResolutionRobustness, CoarseAndFineCanonicalPosesAgree) {
  unfold::example::ArticulatedShapeOptions shape;
  shape.target_vertices = 2000;
  shape.pose_seed = 3;
  Eigen::MatrixXd V, W;
  Eigen::MatrixXi F, G;
  unfold::example::articulated_shape(shape, V, F);
  unfold::mesh::simplify_surface(V, F, 450, W, G);
  unfold::solve::CanonicalPoseOptions options;
  options.solver = "newton";
  const auto fine = unfold::solve::canonical_pose(V, F, options);
  const auto coarse = unfold::solve::canonical_pose(W, G, options);
  ASSERT_TRUE(fine.solve.converged);
  ASSERT_TRUE(coarse.solve.converged);
  EXPECT_LT(coarse.T.rows(), 2000);
  const double canonical = unfold::metrics::aligned_surface_distance(fine.V, F, coarse.V, G);
  const double unfolding = unfold::metrics::aligned_surface_distance(fine.V, F, V, F);
  std::printf("fine %lld tets, coarse %lld tets: canonical poses %.4f apart, input to canonical %.4f\n",
              static_cast<long long>(fine.T.rows()), static_cast<long long>(coarse.T.rows()), canonical, unfolding);
  EXPECT_LT(canonical, 0.25 * unfolding);
}

}  // namespace

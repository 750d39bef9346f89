#include "unfold/metrics/aligned_surface_distance.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <cmath>
#include <vector>

#include "unfold/align/align_rigidly.hpp"
#include "unfold/common/error.hpp"
#include "unfold/metrics/surface_measures.hpp"
#include "unfold/metrics/surface_sampling.hpp"

namespace unfold::metrics {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangle = Kernel::Triangle_3;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, std::vector<Triangle>::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

/// Mean distance from the points P (k x 3) to the triangles (V, F).
double mean_distance_to_surface(const Eigen::MatrixXd& P, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  std::vector<Triangle> triangles;
  triangles.reserve(F.rows());
  auto point = [&](int i) { return Kernel::Point_3(V(i, 0), V(i, 1), V(i, 2)); };
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Triangle t(point(F(f, 0)), point(F(f, 1)), point(F(f, 2)));
    if (!t.is_degenerate()) triangles.push_back(t);
  }
  if (triangles.empty()) throw Error("surface distance: every triangle is degenerate");
  Tree tree(triangles.begin(), triangles.end());
  tree.accelerate_distance_queries();
  double sum = 0;
  for (Eigen::Index s = 0; s < P.rows(); ++s)
    sum += std::sqrt(tree.squared_distance(Kernel::Point_3(P(s, 0), P(s, 1), P(s, 2))));
  return sum / P.rows();
}

}  // namespace

double aligned_surface_distance(const Eigen::MatrixXd& V_a, const Eigen::MatrixXi& F_a, const Eigen::MatrixXd& V_b,
                                const Eigen::MatrixXi& F_b, const AlignedSurfaceDistanceOptions& options) {
  align::RigidAlignmentOptions alignment;
  alignment.pca.allow_reflections = options.allow_reflections;
  const align::RigidAlignmentResult fit = align::align_rigidly(V_b, F_b, V_a, F_a, alignment);
  const Eigen::MatrixXd B = fit.transform.apply(V_b);
  const double area = surface_area(V_a, F_a);
  if (!(area > 0)) throw Error("surface distance: surface A has zero area");
  const double ab = mean_distance_to_surface(area_samples(V_a, F_a, options.samples, 1), B, F_b);
  const double ba = mean_distance_to_surface(area_samples(B, F_b, options.samples, 2), V_a, F_a);
  return 0.5 * (ab + ba) / std::sqrt(area);
}

}  // namespace unfold::metrics

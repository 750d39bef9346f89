#include "unfold/metrics/geodesic_metrics.hpp"

#include <fmt/format.h>

#include "unfold/common/error.hpp"
#include "unfold/common/incidence.hpp"
#include "unfold/geodesic/exact_geodesics.hpp"
#include "unfold/geodesic/farthest_point_sampling.hpp"
#include "unfold/geodesic/heat_geodesics.hpp"
#include "unfold/geodesic/surface_components.hpp"

namespace unfold::metrics {

double stretch_percent_heat(const Eigen::MatrixXd& V_original, const Eigen::MatrixXd& V_canonical,
                            const Eigen::MatrixXi& F, int sweeps) {
  if (V_original.rows() != V_canonical.rows())
    throw Error(fmt::format("stretch: original has {} vertices, canonical pose {}", V_original.rows(),
                            V_canonical.rows()));
  return stretch_percent_heat(geodesic::HeatGeodesics(V_original, F), V_canonical, F, sweeps);
}

double stretch_percent_heat(const geodesic::HeatGeodesics& heat_original, const Eigen::MatrixXd& V_canonical,
                            const Eigen::MatrixXi& F, int sweeps) {
  if (heat_original.vertex_count() != V_canonical.rows())
    throw Error(fmt::format("stretch: original has {} vertices, canonical pose {}", heat_original.vertex_count(),
                            V_canonical.rows()));
  const double g0 = geodesic::heat_geodesic_diameter(heat_original, sweeps).length;
  const double g1 = geodesic::heat_geodesic_diameter(V_canonical, F, sweeps);
  return g0 > 0 ? 100.0 * (g1 - g0) / g0 : 0.0;
}

double normalized_matrix_difference(const Eigen::MatrixXd& E, const Eigen::MatrixXd& G) {
  if (E.rows() != G.rows() || E.cols() != G.cols())
    throw Error(fmt::format("Eq. 8: E is {}x{} but G is {}x{}", E.rows(), E.cols(), G.rows(), G.cols()));
  const double ne = E.norm(), ng = G.norm();
  const Eigen::MatrixXd e = ne > 0 ? Eigen::MatrixXd(E / ne) : Eigen::MatrixXd::Zero(E.rows(), E.cols());
  const Eigen::MatrixXd g = ng > 0 ? Eigen::MatrixXd(G / ng) : Eigen::MatrixXd::Zero(G.rows(), G.cols());
  return (e - g).norm();
}

Eigen::MatrixXd euclidean_distance_matrix(const Eigen::MatrixXd& V, const std::vector<int>& vertices) {
  const int k = static_cast<int>(vertices.size());
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(k, k);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < i; ++j) E(i, j) = E(j, i) = (V.row(vertices[i]) - V.row(vertices[j])).norm();
  return E;
}

namespace {

GeodesicErrorResult finish(const geodesic::FarthestPointSampling& fps, const Eigen::MatrixXd& V_canonical) {
  GeodesicErrorResult r;
  r.samples = fps.samples;
  r.sample_radius = fps.radius;
  r.max_geodesic = fps.distances.size() > 0 ? fps.distances.maxCoeff() : 0.0;
  r.value = normalized_matrix_difference(euclidean_distance_matrix(V_canonical, fps.samples), fps.distances);
  return r;
}

int first_sample(const geodesic::SurfaceComponents& components, int first) {
  if (first == -1) first = components.largest_component_vertex();
  if (first == -1) throw Error("geodesic error: the original surface has no usable triangle");
  return first;
}

}  // namespace

GeodesicErrorResult geodesic_error(const Eigen::MatrixXd& V_original, const Eigen::MatrixXd& V_canonical,
                                   const Eigen::MatrixXi& F, const GeodesicErrorOptions& options) {
  if (V_original.rows() != V_canonical.rows())
    throw Error(fmt::format("geodesic error: original has {} vertices, canonical pose {}", V_original.rows(),
                            V_canonical.rows()));
  if (options.method == GeodesicMethod::heat)
    return geodesic_error(geodesic::HeatGeodesics(V_original, F), V_canonical, options.samples, options.first);
  if (options.samples < 2) throw Error(fmt::format("geodesic error: need at least 2 samples, got {}", options.samples));
  geodesic::ExactGeodesics exact_original(V_original, F);  // one setup for all the samples' solves
  const SourceDistances exact = [&](int s) { return exact_original.distances(s); };
  return finish(geodesic::farthest_point_sampling(static_cast<int>(V_original.rows()), options.samples,
                                                  first_sample(exact_original.components(), options.first), exact),
                V_canonical);
}

GeodesicErrorResult geodesic_error(const geodesic::HeatGeodesics& heat_original, const Eigen::MatrixXd& V_canonical,
                                   int samples, int first) {
  if (heat_original.vertex_count() != V_canonical.rows())
    throw Error(fmt::format("geodesic error: original has {} vertices, canonical pose {}",
                            heat_original.vertex_count(), V_canonical.rows()));
  if (samples < 2) throw Error(fmt::format("geodesic error: need at least 2 samples, got {}", samples));
  return finish(geodesic::farthest_point_sampling(heat_original, samples, first_sample(heat_original.components(), first)),
                V_canonical);
}

Extent extent(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  Extent e;
  std::vector<char> used = used_vertices(static_cast<int>(V.rows()), F);
  if (F.rows() == 0) used.assign(V.rows(), 1);  // a point cloud: every vertex counts
  bool any = false;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    if (!used[v]) continue;
    if (!any) {
      e.min = e.max = V.row(v);
      any = true;
    } else {
      e.min = e.min.cwiseMin(V.row(v));
      e.max = e.max.cwiseMax(V.row(v));
    }
  }
  return e;
}

}  // namespace unfold::metrics

#include "unfold/geodesic/edge_graph_distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "unfold/common/error.hpp"
#include "unfold/common/shortest_paths.hpp"
#include "unfold/geodesic/farthest_point_sampling.hpp"

namespace unfold::geodesic {

EdgeGraphGeodesics::EdgeGraphGeodesics(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F)
    : vertices_(static_cast<int>(V.rows())) {
  // Bad indices would write outside the incidence lists below.
  if (F.size() > 0 && (F.cols() != 3 || F.minCoeff() < 0 || F.maxCoeff() >= V.rows()))
    throw Error("edge graph: F must be m x 3 with vertex indices in 0.." + std::to_string(V.rows() - 1));
  const std::vector<FaceEdge> edges = face_edges(F);
  E_.resize(static_cast<Eigen::Index>(edges.size()), 2);
  lengths_.resize(static_cast<Eigen::Index>(edges.size()));
  for (size_t e = 0; e < edges.size(); ++e) {
    E_(e, 0) = edges[e].a;
    E_(e, 1) = edges[e].b;
    lengths_[e] = (V.row(edges[e].a) - V.row(edges[e].b)).norm();
  }
  edges_of_ = vertex_incidence(vertices_, E_);
  if (F.rows() > 0) {
    probe_faces_.resize(4, 1);
    for (int probe = 0; probe < 4; ++probe) probe_faces_(probe, 0) = F((F.rows() - 1) * probe / 3, 0);
  }
}

Eigen::VectorXd EdgeGraphGeodesics::distances(int source) const {
  if (source < 0 || source >= vertices_) throw Error("geodesic source vertex out of range");
  return shortest_path_distances(edges_of_, E_, lengths_, source);
}

double EdgeGraphGeodesics::diameter(int sweeps) const {
  if (vertices_ == 0 || probe_faces_.size() == 0) return 0.0;
  // Start in the component that reaches the most vertices from a handful of seeds: tiny floating
  // components cannot hold the diameter of the shape.
  int source = probe_faces_(0, 0);
  int best_count = -1;
  for (int probe = 0; probe < 4; ++probe) {
    const int seed = probe_faces_(probe, 0);
    const int count = static_cast<int>(distances(seed).array().isFinite().count());
    if (count > best_count) {
      best_count = count;
      source = seed;
    }
  }
  return farthest_point_diameter(source, [this](int s) { return distances(s); }, sweeps).length;
}

Eigen::VectorXd edge_graph_distances(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int source) {
  if (source < 0 || source >= V.rows()) throw Error("geodesic source vertex out of range");
  return EdgeGraphGeodesics(V, F).distances(source);
}

double edge_graph_diameter(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int sweeps) {
  if (V.rows() == 0 || F.rows() == 0) return 0.0;
  return EdgeGraphGeodesics(V, F).diameter(sweeps);
}

}  // namespace unfold::geodesic

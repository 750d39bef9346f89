#pragma once
// Geodesic distances approximated by shortest paths along mesh edges (Dijkstra).
#include <Eigen/Core>
#include <vector>

#include "unfold/common/incidence.hpp"

namespace unfold::geodesic {

/// The edge graph of a surface, built once, for many distance queries: each query is one Dijkstra
/// run, O(m log n), instead of also sorting the 3m face edges again (the correspondence distortion
/// asks for up to 1004 distance fields on one target).
class EdgeGraphGeodesics {
 public:
  /// The undirected edges of the triangles F (m x 3) of V (n x 3), with their Euclidean lengths.
  /// Throws unfold::Error for vertex indices outside 0..n-1.
  EdgeGraphGeodesics(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);
  /// Distances (n, V's units) from `source` to every vertex; +infinity where unreachable. Safe to
  /// call from several threads at once.
  Eigen::VectorXd distances(int source) const;
  /// Estimate of the largest edge-path distance (V's units): see edge_graph_diameter.
  double diameter(int sweeps = 4) const;

 private:
  Eigen::MatrixXi E_;
  Eigen::VectorXd lengths_;
  Incidence edges_of_;
  Eigen::MatrixXi probe_faces_;  // the first corners of faces 0, (m-1)/3, 2(m-1)/3, m-1 (diameter's start)
  int vertices_ = 0;
};

/// Distances from `source` to every vertex along the edges of the triangles F (m x 3) of V (n x 3).
/// Unreachable vertices get +infinity. For many sources, build one EdgeGraphGeodesics.
Eigen::VectorXd edge_graph_distances(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int source);

/// Estimate of the largest edge-path distance on the surface V (n x 3), F (m x 3), in V's units:
/// a lower bound of it, from farthest-point sweeps (each one Dijkstra run, stopping early when the
/// distance stops growing; max(2, `sweeps`) at most, after 4 probe runs). The first sweep starts
/// from whichever of 4 probe vertices (the first corners of faces 0, (m-1)/3, 2(m-1)/3, m-1) reaches the most
/// vertices (first on ties), so small floating parts do not hold the estimate. 0 without vertices
/// or faces.
double edge_graph_diameter(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int sweeps = 4);

}  // namespace unfold::geodesic

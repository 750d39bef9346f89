#pragma once
// How distances reach the code that samples, sweeps or embeds by them: a callback returning the
// distances from one source vertex to every vertex, so any distance (edge graph, heat method,
// exact geodesics, Euclidean) plugs in.
#include <Eigen/Core>
#include <functional>

namespace unfold {

/// Distances (input units) from vertex `source` to all n vertices of the mesh, as an n-vector,
/// +infinity where the source cannot reach. Whether it may be called from several threads at
/// once is up to the caller that takes it (each says so).
using SourceDistances = std::function<Eigen::VectorXd(int source)>;

}  // namespace unfold

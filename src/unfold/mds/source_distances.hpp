#pragma once
// How geodesic distances reach the MDS code: a callback returning the distances from one source
// vertex to every vertex, so any geodesic method (edge graph, heat method, ...) plugs in.
#include <Eigen/Core>
#include <functional>

namespace unfold::mds {

/// Distances (input units) from vertex `source` to all n vertices of the mesh, as an n-vector.
/// Vertices the source cannot reach may be +infinity (only distances within the source's own
/// connected component are used). Called sequentially from the calling thread.
using SourceDistances = std::function<Eigen::VectorXd(int source)>;

}  // namespace unfold::mds

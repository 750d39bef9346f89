#include "unfold/mds/mds_canonical_form.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "unfold/align/rigid_alignment.hpp"
#include "unfold/common/error.hpp"
#include "unfold/common/union_find.hpp"
#include "unfold/geodesic/heat_geodesics.hpp"
#include "unfold/geodesic/virtual_edges.hpp"
#include "unfold/mds/classical_mds.hpp"
#include "unfold/mds/farthest_point_samples.hpp"
#include "unfold/mds/landmark_mds.hpp"
#include "unfold/mds/mds_detail.hpp"
#include "unfold/mds/smacof.hpp"

namespace unfold::mds {
namespace {

// Vertices of the largest connected component of F (ties: the one with the lowest vertex id),
// ascending.
std::vector<int> largest_component(int n, const Eigen::MatrixXi& F) {
  UnionFind sets(n);  // root = lowest id of the component
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) sets.unite(F(f, k), F(f, (k + 1) % 3));
  std::vector<int> size(static_cast<size_t>(n), 0);
  for (int v = 0; v < n; ++v) ++size[sets.find(v)];
  int best = 0;
  for (int r = 1; r < n; ++r)
    if (size[r] > size[best]) best = r;  // roots are component minima, so ties go to the lowest id
  std::vector<int> out;
  out.reserve(static_cast<size_t>(size[best]));
  for (int v = 0; v < n; ++v)
    if (sets.find(v) == best) out.push_back(v);
  return out;
}

// Distances from `source`, checked to be an n-vector.
Eigen::VectorXd distances_from(int n, int source, const SourceDistances& geodesics) {
  Eigen::VectorXd d = geodesics(source);
  if (d.size() != n)
    throw Error("MDS canonical form: geodesic callback returned " + std::to_string(d.size()) + " distances for " +
                std::to_string(n) + " vertices");
  return d;
}

// The vertices of `component` (ascending) at finite distance from a start vertex drawn with
// std::mt19937(seed). Should the callback split the component (e.g. a solver ignoring degenerate
// faces) and the start land in a piece with at most half of it, up to 4 more starts are tried (the
// lowest vertex not yet reached) and the largest piece kept.
std::vector<int> reachable_part(int n, const std::vector<int>& component, const SourceDistances& geodesics,
                                unsigned seed) {
  std::mt19937 rng(seed);
  int start = component[rng() % component.size()];
  std::vector<int> best;
  std::vector<char> covered(static_cast<size_t>(n), 0);
  for (int attempt = 0; attempt < 5; ++attempt) {
    const Eigen::VectorXd d = distances_from(n, start, geodesics);
    std::vector<int> part;
    for (int v : component)
      if (std::isfinite(d[v]) || v == start) {
        part.push_back(v);
        covered[v] = 1;
      }
    if (part.size() > best.size()) best = std::move(part);
    if (2 * best.size() > component.size()) break;
    start = -1;
    for (int v : component)
      if (!covered[v]) {
        start = v;
        break;
      }
    if (start < 0) break;
  }
  return best;
}

// Distances between all vertices of `ids` (dense c x c, row k from ids[k]) by the callback, checked.
Eigen::MatrixXd dense_distances(int n, const std::vector<int>& ids, const SourceDistances& geodesics) {
  const Eigen::Index c = static_cast<Eigen::Index>(ids.size());
  Eigen::MatrixXd D(c, c);
  for (Eigen::Index k = 0; k < c; ++k) {
    const Eigen::VectorXd d = distances_from(n, ids[k], geodesics);
    for (Eigen::Index j = 0; j < c; ++j) {
      const double v = d[ids[j]];
      if (!std::isfinite(v))
        throw Error("MDS canonical form: geodesic distance from vertex " + std::to_string(ids[k]) + " to vertex " +
                    std::to_string(ids[j]) + " is not finite");
      D(k, j) = std::max(v, 0.0);  // row k = distances from ids[k]
    }
  }
  return D;
}

// Centred principal-axes frame with the documented sign and handedness rules; V0 = the same
// vertices in the input (for the handedness test).
Eigen::MatrixXd canonical_frame(const Eigen::MatrixXd& X, const Eigen::MatrixXd& V0) {
  Eigen::MatrixXd Xc = X.rowwise() - X.colwise().mean();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(Eigen::Matrix3d(Xc.transpose() * Xc));
  Eigen::Matrix3d R;
  for (int c = 0; c < 3; ++c) R.col(c) = eig.eigenvectors().col(2 - c);  // descending variance
  Eigen::MatrixXd P = Xc * R;
  detail::normalize_column_signs(P);
  if (P.rows() >= 3) {
    Eigen::MatrixXd mirrored = P;
    mirrored.col(2) = -mirrored.col(2);
    if (align::aligned_rms_distance(V0, mirrored) < align::aligned_rms_distance(V0, P)) P = std::move(mirrored);
  }
  return P;
}

}  // namespace

const char* to_string(MdsMethod method) {
  switch (method) {
    case MdsMethod::Classical: return "classical";
    case MdsMethod::LeastSquares: return "least-squares";
    case MdsMethod::Landmark: return "landmark";
  }
  return "unknown";
}

MdsMethod mds_method_from_string(std::string_view name) {
  for (MdsMethod m : {MdsMethod::Classical, MdsMethod::LeastSquares, MdsMethod::Landmark})
    if (name == to_string(m)) return m;
  throw Error("unknown MDS method '" + std::string(name) + "'");
}

Eigen::MatrixXd mds_canonical_form(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, MdsMethod method,
                                   const SourceDistances& geodesics, const MdsOptions& options,
                                   MdsFormStats* stats) {
  const int n = static_cast<int>(V.rows());
  if (n == 0 || F.rows() == 0) throw Error("MDS canonical form: empty mesh");
  if (V.cols() != 3 || F.cols() != 3) throw Error("MDS canonical form: V must be n x 3 and F m x 3");
  if (!V.allFinite()) throw Error("MDS canonical form: non-finite vertex coordinates");
  if (F.minCoeff() < 0 || F.maxCoeff() >= n) throw Error("MDS canonical form: face index out of range");
  if (options.samples < 4) throw Error("MDS canonical form: samples must be at least 4");
  if (options.smacof_iterations < 0 || !(options.smacof_tolerance >= 0))
    throw Error("MDS canonical form: SMACOF iterations and tolerance must be >= 0");
  if (!geodesics) throw Error("MDS canonical form: no geodesic callback");

  // 1. The main component: the largest component of F, narrowed to the vertices the callback
  // reaches (a geodesic solver may ignore degenerate faces and split it further).
  const std::vector<int> largest = largest_component(n, F);
  const std::vector<int> main = reachable_part(n, largest, geodesics, options.seed);
  const Eigen::Index nm = static_cast<Eigen::Index>(main.size());
  const bool all = nm <= options.samples;
  Eigen::MatrixXd D;               // m x nm: distances from sample k to main[j]
  std::vector<int> sample_columns;  // sample k is main[sample_columns[k]]
  if (all) {
    D = dense_distances(n, main, geodesics);
    sample_columns.resize(main.size());
    std::iota(sample_columns.begin(), sample_columns.end(), 0);
  } else {
    FarthestPointSamples fps = farthest_point_samples(n, options.samples, geodesics, options.seed, main);
    D = std::move(fps.distances);
    sample_columns = std::move(fps.sample_columns);
  }
  const Eigen::Index m = static_cast<Eigen::Index>(sample_columns.size());
  if (stats) *stats = {static_cast<int>(m), static_cast<int>(nm)};
  const bool every_vertex_sampled = m == nm;  // also when FPS stopped early on coincident vertices
  Eigen::MatrixXd Dss(m, m);
  for (Eigen::Index k = 0; k < m; ++k) Dss.col(k) = D.col(sample_columns[k]);

  // 2. Embed the point set, 3. place the other main vertices.
  Eigen::MatrixXd Xmain;
  if (method == MdsMethod::LeastSquares) {
    SmacofOptions so;
    so.max_iterations = options.smacof_iterations;
    so.tolerance = options.smacof_tolerance;
    const Eigen::MatrixXd Y = smacof(Dss, classical_mds(Dss, 3), so).X;
    if (every_vertex_sampled) {
      Xmain.resize(nm, 3);
      for (Eigen::Index k = 0; k < m; ++k) Xmain.row(sample_columns[k]) = Y.row(k);
    } else {
      Xmain = smacof_out_of_sample(Y, D, triangulate_from_landmarks(Y, D), options.smacof_iterations,
                                   options.smacof_tolerance);
      for (Eigen::Index k = 0; k < m; ++k) Xmain.row(sample_columns[k]) = Y.row(k);
    }
  } else if (every_vertex_sampled && all) {
    Xmain = classical_mds(Dss, 3);  // sample k is main[k]
  } else {
    Xmain = landmark_mds(D, sample_columns, 3);
  }
  D.resize(0, 0);

  // 4. Frame, then the other components ride along rigidly.
  Eigen::MatrixXd Vmain(nm, 3);
  for (Eigen::Index j = 0; j < nm; ++j) Vmain.row(j) = V.row(main[j]);
  Xmain = canonical_frame(Xmain, Vmain);
  Eigen::MatrixXd X(n, 3);
  if (nm < n) {
    Eigen::Matrix3d R;
    Eigen::RowVector3d t;
    align::best_rigid_transform(Vmain, Xmain, R, t);
    X = (V * R.transpose()).rowwise() + t;
  }
  for (Eigen::Index j = 0; j < nm; ++j) X.row(main[j]) = Xmain.row(j);
  X.rowwise() -= X.colwise().mean();
  return X;
}

Eigen::MatrixXd mds_canonical_form(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, MdsMethod method,
                                   const MdsOptions& options, MdsFormStats* stats) {
  const geodesic::HeatGeodesics heat(V, F);
  const SourceDistances geodesics = geodesic::short_circuited(
      [&heat](int source) { return heat.distances(source); }, V, options.virtual_edges);
  return mds_canonical_form(V, F, method, geodesics, options, stats);
}

}  // namespace unfold::mds

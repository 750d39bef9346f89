#include "unfold/tet/tet_embedding.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <algorithm>
#include <limits>
#include <vector>

#include "unfold/align/closest_points.hpp"
#include "unfold/common/error.hpp"
#include "unfold/common/incidence.hpp"

namespace unfold::tet {
namespace {

Eigen::Vector4d barycentric_in(const Eigen::MatrixXd& V, const Eigen::MatrixXi& T, int t, const Eigen::Vector3d& p) {
  const Eigen::Vector3d a = V.row(T(t, 0)).transpose();
  Eigen::Matrix3d M;
  for (int k = 0; k < 3; ++k) M.col(k) = V.row(T(t, k + 1)).transpose() - a;
  const Eigen::Vector3d w = M.partialPivLu().solve(p - a);
  return {1.0 - w.sum(), w[0], w[1], w[2]};
}

constexpr double kInsideTolerance = -1e-9;

}  // namespace

TetEmbedding embed_in_tets(const Eigen::MatrixXd& V, const Eigen::MatrixXi& T, const Eigen::MatrixXd& P) {
  if (T.rows() == 0) throw Error("cannot embed points in an empty tet mesh");
  // A NaN point has no nearest vertex (the kd-tree answers -1).
  if (!P.allFinite()) throw Error("cannot embed points with non-finite coordinates in a tet mesh");
  if (V.cols() != 3 || P.cols() != 3 || T.cols() != 4 || T.minCoeff() < 0 || T.maxCoeff() >= V.rows())
    throw Error("cannot embed points: V and P must be n x 3 and T k x 4 with indices into V");
  const int n = static_cast<int>(V.rows());
  const Incidence tets_of = vertex_incidence(n, T);
  // Only vertices that some tet uses can be the starting vertex.
  std::vector<int> used;
  for (int i = 0; i < n; ++i)
    if (tets_of.count(i) > 0) used.push_back(i);
  Eigen::MatrixXd V_used(used.size(), 3);
  for (size_t i = 0; i < used.size(); ++i) V_used.row(static_cast<Eigen::Index>(i)) = V.row(used[i]);
  const align::ClosestPoints tree(V_used);

  TetEmbedding out;
  out.tet.resize(P.rows());
  out.barycentric.resize(P.rows(), 4);
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, P.rows(), 256), [&](const auto& range) {
    std::vector<int> ring;
    for (Eigen::Index q = range.begin(); q < range.end(); ++q) {
      const Eigen::Vector3d p = P.row(q).transpose();
      const int v = used[tree.nearest(Eigen::RowVector3d(P.row(q)))];
      int best = -1;
      double best_min = -std::numeric_limits<double>::infinity();
      Eigen::Vector4d best_w;
      auto consider = [&](int t) {
        const Eigen::Vector4d w = barycentric_in(V, T, t, p);
        if (w.minCoeff() > best_min) best_min = w.minCoeff(), best = t, best_w = w;
      };
      for (int s = tets_of.begin(v); s < tets_of.end(v); ++s) consider(tets_of.elements[s]);
      if (best_min < kInsideTolerance) {
        // Not in the one-ring of the nearest vertex: try the tets around its tets' vertices.
        ring.clear();
        for (int s = tets_of.begin(v); s < tets_of.end(v); ++s)
          for (int k = 0; k < 4; ++k) {
            const int u = T(tets_of.elements[s], k);
            for (int r = tets_of.begin(u); r < tets_of.end(u); ++r) ring.push_back(tets_of.elements[r]);
          }
        std::sort(ring.begin(), ring.end());
        ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
        for (int t : ring) consider(t);
      }
      out.tet[q] = best;
      out.barycentric.row(q) = best_w.transpose();
    }
  });
  for (Eigen::Index q = 0; q < P.rows(); ++q) out.outside += out.barycentric.row(q).minCoeff() < kInsideTolerance;
  return out;
}

Eigen::MatrixXd map_embedded_points(const TetEmbedding& embedding, const Eigen::MatrixXi& T, const Eigen::MatrixXd& X) {
  if (X.cols() != 3 || (T.size() > 0 && T.maxCoeff() >= X.rows()) ||
      (embedding.tet.size() > 0 && (embedding.tet.minCoeff() < 0 || embedding.tet.maxCoeff() >= T.rows())))
    throw Error("map embedded points: X must be n x 3 with a row for every vertex of T, and the embedding of T's tets");
  Eigen::MatrixXd out(embedding.tet.size(), 3);
  for (Eigen::Index q = 0; q < out.rows(); ++q) {
    Eigen::RowVector3d p = Eigen::RowVector3d::Zero();
    for (int k = 0; k < 4; ++k) p += embedding.barycentric(q, k) * X.row(T(embedding.tet[q], k));
    out.row(q) = p;
  }
  return out;
}

}  // namespace unfold::tet

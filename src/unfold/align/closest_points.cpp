#include "unfold/align/closest_points.hpp"

#include <nanoflann.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "unfold/common/error.hpp"

namespace unfold::align {
namespace {

// nanoflann's dataset interface over interleaved x y z coordinates (cache-friendly in the tree).
struct MatrixDataset {
  std::vector<double> xyz;
  size_t kdtree_get_point_count() const { return xyz.size() / 3; }
  double kdtree_get_pt(size_t i, size_t dim) const { return xyz[3 * i + dim]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, MatrixDataset>, MatrixDataset, 3,
                                                 std::uint32_t>;
constexpr size_t kLeafSize = 12;
constexpr Eigen::Index kGrain = 256;

}  // namespace

struct ClosestPoints::Impl {
  Eigen::MatrixXd V;
  MatrixDataset dataset;
  std::unique_ptr<Tree> tree;

  int query(const double* q, double& d2) const {
    std::uint32_t index = 0;
    d2 = std::numeric_limits<double>::infinity();
    nanoflann::KNNResultSet<double, std::uint32_t> result(1);
    result.init(&index, &d2);
    tree->findNeighbors(result, q, nanoflann::SearchParams());
    return static_cast<int>(index);
  }
};

ClosestPoints::ClosestPoints(const Eigen::MatrixXd& V) : impl_(std::make_unique<Impl>()) {
  if (V.cols() != 3 || V.rows() == 0) throw Error("closest points need a non-empty n x 3 point set");
  if (V.rows() > std::numeric_limits<int>::max()) throw Error("closest points: too many points");
  if (!V.allFinite()) throw Error("closest points: the point set has non-finite coordinates");
  impl_->V = V;
  impl_->dataset.xyz.resize(static_cast<size_t>(V.size()));
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k) impl_->dataset.xyz[static_cast<size_t>(3 * i + k)] = V(i, k);
  impl_->tree = std::make_unique<Tree>(3, impl_->dataset, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
}

ClosestPoints::~ClosestPoints() = default;
ClosestPoints::ClosestPoints(ClosestPoints&&) noexcept = default;
ClosestPoints& ClosestPoints::operator=(ClosestPoints&&) noexcept = default;

int ClosestPoints::size() const { return static_cast<int>(impl_->V.rows()); }

const Eigen::MatrixXd& ClosestPoints::points() const { return impl_->V; }

int ClosestPoints::nearest(const Eigen::RowVector3d& q, double* squared_distance) const {
  double d2 = std::numeric_limits<double>::infinity();
  int index = -1;
  if (q.allFinite()) {
    const double p[3] = {q[0], q[1], q[2]};
    index = impl_->query(p, d2);
  }
  if (squared_distance) *squared_distance = d2;
  return index;
}

void ClosestPoints::nearest(const Eigen::MatrixXd& Q, Eigen::VectorXi& indices, Eigen::VectorXd& squared_distances) const {
  if (Q.cols() != 3 && Q.rows() > 0) throw Error("closest points: queries must be q x 3");
  const Eigen::Index q = Q.rows();
  indices.resize(q);
  squared_distances.resize(q);
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, q, kGrain), [&](const tbb::blocked_range<Eigen::Index>& r) {
    for (Eigen::Index i = r.begin(); i != r.end(); ++i) {
      const double p[3] = {Q(i, 0), Q(i, 1), Q(i, 2)};
      if (std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) {
        double d2;
        indices[i] = impl_->query(p, d2);
        squared_distances[i] = d2;
      } else {
        indices[i] = -1;
        squared_distances[i] = std::numeric_limits<double>::infinity();
      }
    }
  });
}

NearestPoints ClosestPoints::nearest(const Eigen::MatrixXd& Q) const {
  NearestPoints result;
  nearest(Q, result.indices, result.squared_distances);
  return result;
}

}  // namespace unfold::align

#include "unfold/tet/winding_number.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace unfold::tet {
namespace {

constexpr int kLeafSize = 8;
constexpr double kBeta = 2.0;  // far field when |q - center| > beta * radius

// Solid angle of triangle (a, b, c) seen from q (van Oosterom and Strackee 1983).
double solid_angle(const Eigen::Vector3d& a0, const Eigen::Vector3d& b0, const Eigen::Vector3d& c0,
                   const Eigen::Vector3d& q) {
  const Eigen::Vector3d a = a0 - q, b = b0 - q, c = c0 - q;
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double det = a.dot(b.cross(c));
  const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
  return 2.0 * std::atan2(det, den);
}

}  // namespace

WindingNumber::WindingNumber(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) : V_(V), F_(F) {
  order_.resize(F.rows());
  for (int i = 0; i < F.rows(); ++i) order_[i] = i;
  nodes_.reserve(2 * F.rows() / kLeafSize + 2);
  if (F.rows() > 0) build(0, static_cast<int>(F.rows()));
}

WindingNumber::~WindingNumber() = default;

int WindingNumber::build(int begin, int end) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
  double area = 0.0;
  for (int k = begin; k < end; ++k) {
    const int f = order_[k];
    const Eigen::Vector3d a = V_.row(F_(f, 0)), b = V_.row(F_(f, 1)), c = V_.row(F_(f, 2));
    const Eigen::Vector3d n = 0.5 * (b - a).cross(c - a);
    const double ar = n.norm();
    weighted += ar * (a + b + c) / 3.0;
    area += ar;
    normal += n;
    lo = lo.cwiseMin(a).cwiseMin(b).cwiseMin(c);
    hi = hi.cwiseMax(a).cwiseMax(b).cwiseMax(c);
  }
  Eigen::Vector3d center = area > 0 ? Eigen::Vector3d(weighted / area) : Eigen::Vector3d(0.5 * (lo + hi));
  double radius = 0.0;
  for (int k = begin; k < end; ++k)
    for (int j = 0; j < 3; ++j)
      radius = std::max(radius, (Eigen::Vector3d(V_.row(F_(order_[k], j))) - center).norm());
  nodes_[id].center = center;
  nodes_[id].normal = normal;
  nodes_[id].radius = radius;
  nodes_[id].begin = begin;
  nodes_[id].end = end;
  if (end - begin > kLeafSize) {
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    const int mid = (begin + end) / 2;
    auto key = [&](int f) { return V_(F_(f, 0), axis) + V_(F_(f, 1), axis) + V_(F_(f, 2), axis); };
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                     [&](int x, int y) { return key(x) < key(y); });
    const int l = build(begin, mid);
    const int r = build(mid, end);
    nodes_[id].left = l;
    nodes_[id].right = r;
  }
  return id;
}

double WindingNumber::operator()(const Eigen::Vector3d& q) const {
  if (nodes_.empty()) return 0.0;
  double total = 0.0;
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    const Eigen::Vector3d d = node.center - q;
    const double dist = d.norm();
    if (dist > kBeta * node.radius) {
      total += d.dot(node.normal) / (dist * dist * dist);
    } else if (node.left < 0 || top + 2 > 128) {
      for (int k = node.begin; k < node.end; ++k) {
        const int f = order_[k];
        total += solid_angle(V_.row(F_(f, 0)), V_.row(F_(f, 1)), V_.row(F_(f, 2)), q);
      }
    } else {
      stack[top++] = node.left;
      stack[top++] = node.right;
    }
  }
  return total / (4.0 * std::numbers::pi);
}

Eigen::VectorXd WindingNumber::evaluate(const Eigen::MatrixXd& Q) const {
  Eigen::VectorXd w(Q.rows());
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, Q.rows(), 256), [&](const auto& r) {
    for (Eigen::Index i = r.begin(); i != r.end(); ++i) w(i) = (*this)(Q.row(i).transpose());
  });
  return w;
}

}  // namespace unfold::tet

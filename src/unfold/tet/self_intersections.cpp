// All CGAL code of the tetrahedralization stage (exact predicates, inexact constructions).
#include "unfold/tet/self_intersections.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>

namespace unfold::tet {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Triangle = K::Triangle_3;
using Segment = K::Segment_3;
using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, int, CGAL::Box_intersection_d::ID_EXPLICIT>;

struct Soup {
  std::vector<Point> points;
  std::vector<std::array<int, 3>> faces;
  std::vector<char> degenerate;
};

Soup make_soup(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  Soup s;
  s.points.reserve(V.rows());
  for (Eigen::Index i = 0; i < V.rows(); ++i) s.points.emplace_back(V(i, 0), V(i, 1), V(i, 2));
  s.faces.resize(F.rows());
  s.degenerate.assign(F.rows(), 0);
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, F.rows(), 1024), [&](const auto& r) {
    for (Eigen::Index f = r.begin(); f != r.end(); ++f) {
      const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
      s.faces[f] = {a, b, c};
      s.degenerate[f] = a == b || b == c || a == c || CGAL::collinear(s.points[a], s.points[b], s.points[c]);
    }
  });
  return s;
}

Box face_box(const Soup& s, int f) {
  const auto& t = s.faces[f];
  return Box(s.points[t[0]].bbox() + s.points[t[1]].bbox() + s.points[t[2]].bbox(), f);
}

// True when faces f and g (both non-degenerate) intersect in more than their shared simplex.
bool faces_intersect(const Soup& s, int f, int g) {
  const auto& a = s.faces[f];
  const auto& b = s.faces[g];
  int shared = 0, ia = -1, ib = -1;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (a[i] == b[j]) {
        ++shared;
        ia = i;
        ib = j;
      }
  const auto& P = s.points;
  if (shared == 3) return true;  // the same triangle twice
  if (shared == 2) {
    // Opposite corners: the ones not shared.
    int oa = -1, ob = -1;
    for (int i = 0; i < 3; ++i) {
      if (a[i] != b[0] && a[i] != b[1] && a[i] != b[2]) oa = a[i];
      if (b[i] != a[0] && b[i] != a[1] && b[i] != a[2]) ob = b[i];
    }
    int u = -1, v = -1;
    for (int i = 0; i < 3; ++i)
      if (a[i] != oa) (u < 0 ? u : v) = a[i];
    return CGAL::coplanar(P[u], P[v], P[oa], P[ob]) &&
           CGAL::coplanar_orientation(P[u], P[v], P[oa], P[ob]) == CGAL::POSITIVE;
  }
  const Triangle ta(P[a[0]], P[a[1]], P[a[2]]);
  const Triangle tb(P[b[0]], P[b[1]], P[b[2]]);
  if (shared == 1) {
    const Segment sa(P[a[(ia + 1) % 3]], P[a[(ia + 2) % 3]]);
    const Segment sb(P[b[(ib + 1) % 3]], P[b[(ib + 2) % 3]]);
    return CGAL::do_intersect(ta, sb) || CGAL::do_intersect(tb, sa);
  }
  return CGAL::do_intersect(ta, tb);
}

SoupDefects finish(const Soup& s, std::vector<std::pair<int, int>>& candidates, const std::vector<char>* active) {
  for (auto& [f, g] : candidates)
    if (f > g) std::swap(f, g);
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  std::vector<char> hit(candidates.size(), 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, candidates.size(), 512), [&](const auto& r) {
    for (size_t k = r.begin(); k != r.end(); ++k) hit[k] = faces_intersect(s, candidates[k].first, candidates[k].second);
  });
  SoupDefects out;
  for (size_t k = 0; k < candidates.size(); ++k)
    if (hit[k]) out.intersecting_pairs.push_back(candidates[k]);
  for (int f = 0; f < static_cast<int>(s.faces.size()); ++f)
    if (s.degenerate[f] && (!active || (*active)[f])) out.degenerate_faces.push_back(f);
  return out;
}

}  // namespace

SoupDefects find_soup_defects(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  const Soup s = make_soup(V, F);
  std::vector<Box> boxes;
  boxes.reserve(F.rows());
  for (int f = 0; f < static_cast<int>(F.rows()); ++f)
    if (!s.degenerate[f]) boxes.push_back(face_box(s, f));
  std::vector<std::pair<int, int>> candidates;
  CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), [&](const Box& x, const Box& y) {
    candidates.emplace_back(x.info(), y.info());
  });
  return finish(s, candidates, nullptr);
}

SoupDefects find_soup_defects(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const std::vector<char>& active) {
  // Only faces whose box meets the box around the active faces can take part.
  Soup s;
  s.points.reserve(V.rows());
  for (Eigen::Index i = 0; i < V.rows(); ++i) s.points.emplace_back(V(i, 0), V(i, 1), V(i, 2));
  s.faces.resize(F.rows());
  s.degenerate.assign(F.rows(), 0);
  CGAL::Bbox_3 region;
  bool any = false;
  for (int f = 0; f < static_cast<int>(F.rows()); ++f) {
    s.faces[f] = {F(f, 0), F(f, 1), F(f, 2)};
    if (!active[f]) continue;
    const Box b = face_box(s, f);
    region = any ? region + b.bbox() : b.bbox();
    any = true;
  }
  std::vector<Box> near, act;
  std::vector<char> act_degenerate(F.rows(), 0);
  if (any) {
    for (int f = 0; f < static_cast<int>(F.rows()); ++f) {
      const Box b = face_box(s, f);
      if (!CGAL::do_overlap(b.bbox(), region)) continue;
      const auto& t = s.faces[f];
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] ||
          CGAL::collinear(s.points[t[0]], s.points[t[1]], s.points[t[2]])) {
        s.degenerate[f] = 1;
        continue;
      }
      near.push_back(b);
      if (active[f]) act.push_back(b);
    }
  }
  std::vector<std::pair<int, int>> candidates;
  if (!act.empty())
    CGAL::box_intersection_d(act.begin(), act.end(), near.begin(), near.end(), [&](const Box& x, const Box& y) {
      if (x.info() != y.info()) candidates.emplace_back(x.info(), y.info());
    });
  return finish(s, candidates, &active);
}

}  // namespace unfold::tet

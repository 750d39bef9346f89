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

// The box-overlap candidates, tested a batch at a time (in parallel) as the box intersection
// reports them: a dense soup (60,000 random triangles in a cube) has billions of overlapping
// boxes, and storing them all before testing took 17.8 GB. Memory is now the batch plus the
// intersecting pairs.
class CandidateTester {
 public:
  explicit CandidateTester(const Soup& s) : s_(s) { batch_.reserve(kBatch); }
  void add(int f, int g) {
    batch_.emplace_back(std::min(f, g), std::max(f, g));
    if (batch_.size() == kBatch) test_batch();
  }
  SoupDefects finish(const std::vector<char>* active) {
    test_batch();
    std::sort(hits_.begin(), hits_.end());
    hits_.erase(std::unique(hits_.begin(), hits_.end()), hits_.end());
    SoupDefects out;
    out.intersecting_pairs = std::move(hits_);
    for (int f = 0; f < static_cast<int>(s_.faces.size()); ++f)
      if (s_.degenerate[f] && (!active || (*active)[f])) out.degenerate_faces.push_back(f);
    return out;
  }

 private:
  static constexpr std::size_t kBatch = 1 << 20;
  void test_batch() {
    std::vector<char> hit(batch_.size(), 0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, batch_.size(), 512), [&](const auto& r) {
      for (size_t k = r.begin(); k != r.end(); ++k) hit[k] = faces_intersect(s_, batch_[k].first, batch_[k].second);
    });
    for (size_t k = 0; k < batch_.size(); ++k)
      if (hit[k]) hits_.push_back(batch_[k]);
    batch_.clear();
  }
  const Soup& s_;
  std::vector<std::pair<int, int>> batch_, hits_;
};

}  // namespace

SoupDefects find_soup_defects(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  const Soup s = make_soup(V, F);
  std::vector<Box> boxes;
  boxes.reserve(F.rows());
  for (int f = 0; f < static_cast<int>(F.rows()); ++f)
    if (!s.degenerate[f]) boxes.push_back(face_box(s, f));
  CandidateTester tester(s);
  CGAL::box_self_intersection_d(boxes.begin(), boxes.end(),
                                [&](const Box& x, const Box& y) { tester.add(x.info(), y.info()); });
  return tester.finish(nullptr);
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
  CandidateTester tester(s);
  if (!act.empty())
    CGAL::box_intersection_d(act.begin(), act.end(), near.begin(), near.end(), [&](const Box& x, const Box& y) {
      if (x.info() != y.info()) tester.add(x.info(), y.info());
    });
  return tester.finish(&active);
}

}  // namespace unfold::tet

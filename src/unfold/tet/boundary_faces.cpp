#include "unfold/tet/boundary_faces.hpp"

#include <algorithm>
#include <array>
#include <vector>

namespace unfold::tet {
namespace {

using Triangle = std::array<int, 3>;

// The rotation of t that starts at its smallest corner: equal for the same oriented triangle.
Triangle rotated_to_smallest(Triangle t) {
  std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
  return t;
}

// F's triangles, each rotated to start at its smallest corner, sorted: equal for the same
// oriented triangles in any order.
std::vector<Triangle> sorted_rotations(const Eigen::MatrixXi& F) {
  std::vector<Triangle> out(static_cast<size_t>(F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f) out[f] = rotated_to_smallest({F(f, 0), F(f, 1), F(f, 2)});
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

Eigen::MatrixXi boundary_faces(const Eigen::MatrixXi& T) {
  // The outward faces of a positively oriented tet (a, b, c, d).
  static constexpr int kFaces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  struct Face {
    Triangle sorted;  // corners in increasing order: the same for both sides of a shared face
    Eigen::Index tet;
    int side;
  };
  std::vector<Face> faces;
  faces.reserve(4 * static_cast<size_t>(T.rows()));
  for (Eigen::Index t = 0; t < T.rows(); ++t)
    for (int s = 0; s < 4; ++s) {
      Triangle c = {T(t, kFaces[s][0]), T(t, kFaces[s][1]), T(t, kFaces[s][2])};
      std::sort(c.begin(), c.end());
      faces.push_back({c, t, s});
    }
  std::sort(faces.begin(), faces.end(), [](const Face& a, const Face& b) {
    return a.sorted != b.sorted ? a.sorted < b.sorted : a.tet != b.tet ? a.tet < b.tet : a.side < b.side;
  });
  std::vector<const Face*> boundary;
  for (size_t i = 0; i < faces.size();) {
    size_t j = i + 1;
    while (j < faces.size() && faces[j].sorted == faces[i].sorted) ++j;
    if (j - i == 1) boundary.push_back(&faces[i]);
    i = j;
  }
  std::sort(boundary.begin(), boundary.end(),
            [](const Face* a, const Face* b) { return a->tet != b->tet ? a->tet < b->tet : a->side < b->side; });
  Eigen::MatrixXi F(static_cast<Eigen::Index>(boundary.size()), 3);
  for (size_t f = 0; f < boundary.size(); ++f)
    for (int k = 0; k < 3; ++k) F(static_cast<Eigen::Index>(f), k) = T(boundary[f]->tet, kFaces[boundary[f]->side][k]);
  return F;
}

bool same_oriented_triangles(const Eigen::MatrixXi& F, const Eigen::MatrixXi& G) {
  return F.rows() == G.rows() && sorted_rotations(F) == sorted_rotations(G);
}

}  // namespace unfold::tet

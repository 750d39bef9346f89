// The only translation unit of unfold::geodesic with CGAL template code (slow to compile).
#include "unfold/geodesic/exact_geodesics.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_shortest_path.h>
#include <fmt/format.h>

#include <array>
#include <memory>
#include <cmath>
#include <limits>
#include <vector>

#include "unfold/common/error.hpp"
#include "unfold/geodesic/surface_components.hpp"

namespace unfold::geodesic {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Traits = CGAL::Surface_mesh_shortest_path_traits<Kernel, Mesh>;
using ShortestPath = CGAL::Surface_mesh_shortest_path<Traits>;
using Triangle = std::array<std::size_t, 3>;

// Records which point a vertex split by orient_polygon_soup copies (the visitor is copied by
// value inside CGAL, hence the pointer).
struct SplitRecorder : CGAL::Polygon_mesh_processing::Default_orientation_visitor {
  std::vector<std::size_t>* origin;
  void duplicated_vertex(std::size_t original, std::size_t copy) {
    if (origin->size() <= copy) origin->resize(copy + 1, std::numeric_limits<std::size_t>::max());
    (*origin)[copy] = original;
  }
};

// Builds a Surface_mesh from the triangles that CGAL accepts, in order, holding only vertices used
// by an accepted triangle; mesh_vertex[p] = its vertex for point p (or null).
Mesh build_mesh(const std::vector<Point>& points, const std::vector<Triangle>& triangles,
                std::vector<Mesh::Vertex_index>& mesh_vertex) {
  std::vector<char> accepted(triangles.size(), 0);
  {
    Mesh trial;
    std::vector<Mesh::Vertex_index> vs;
    vs.reserve(points.size());
    for (const Point& p : points) vs.push_back(trial.add_vertex(p));
    for (std::size_t t = 0; t < triangles.size(); ++t)
      accepted[t] = trial.add_face(vs[triangles[t][0]], vs[triangles[t][1]], vs[triangles[t][2]]) != Mesh::null_face();
  }
  std::vector<char> used(points.size(), 0);
  for (std::size_t t = 0; t < triangles.size(); ++t)
    if (accepted[t])
      for (std::size_t k : triangles[t]) used[k] = 1;
  Mesh mesh;
  mesh_vertex.assign(points.size(), Mesh::null_vertex());
  for (std::size_t p = 0; p < points.size(); ++p)
    if (used[p]) mesh_vertex[p] = mesh.add_vertex(points[p]);
  for (std::size_t t = 0; t < triangles.size(); ++t)
    if (accepted[t])
      mesh.add_face(mesh_vertex[triangles[t][0]], mesh_vertex[triangles[t][1]], mesh_vertex[triangles[t][2]]);
  return mesh;
}

}  // namespace

// One connected component of the surface, as CGAL sees it, with what every source in it reuses:
// the oriented, split mesh, the copies of each vertex, and the exact distances from each junction
// (split non-manifold vertex), computed once.
struct ExactGeodesics::Component {
  std::vector<int> local;  // input vertex -> local index, -1 outside the component
  std::vector<int> input;  // local index -> input vertex
  Mesh mesh;
  std::vector<std::vector<Mesh::Vertex_index>> copies;  // mesh vertices of each local vertex
  std::vector<std::size_t> junctions;                   // local vertices with several copies
  std::vector<std::vector<double>> from_junction;       // exact distances from each junction
  std::unique_ptr<ShortestPath> paths;                  // on `mesh`, which must not move

  // Distances (per local vertex, min over its copies) from all copies of one local vertex.
  std::vector<double> run(std::size_t from) {
    const double inf = std::numeric_limits<double>::infinity();
    paths->remove_all_source_points();
    for (auto v : copies[from]) paths->add_source_point(v);
    paths->build_sequence_tree();
    std::vector<double> d(input.size(), inf);
    for (std::size_t i = 0; i < input.size(); ++i)
      for (auto v : copies[i]) {
        const double x = CGAL::to_double(paths->shortest_distance_to_source_points(v).first);
        if (x >= 0.0 && x < d[i]) d[i] = x;
      }
    d[from] = 0.0;
    return d;
  }
};

ExactGeodesics::ExactGeodesics(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F)
    : V_(V), F_(F), components_(surface_components(V, F)) {}

ExactGeodesics::~ExactGeodesics() = default;

ExactGeodesics::Component& ExactGeodesics::component(int label) {
  if (auto it = built_.find(label); it != built_.end()) return *it->second;
  auto c = std::make_unique<Component>();
  const int n = static_cast<int>(V_.rows());
  // The component, renumbered 0..k-1.
  c->local.assign(n, -1);
  std::vector<Point> points;
  for (int v = 0; v < n; ++v)
    if (components_.label[v] == label) {
      c->local[v] = static_cast<int>(c->input.size());
      c->input.push_back(v);
      points.emplace_back(V_(v, 0), V_(v, 1), V_(v, 2));
    }
  std::vector<Triangle> triangles;
  for (Eigen::Index f = 0; f < F_.rows(); ++f)
    if (components_.usable_face[f] && components_.label[F_(f, 0)] == label)
      triangles.push_back({static_cast<std::size_t>(c->local[F_(f, 0)]), static_cast<std::size_t>(c->local[F_(f, 1)]),
                           static_cast<std::size_t>(c->local[F_(f, 2)])});

  std::vector<std::size_t> origin;
  SplitRecorder recorder;
  recorder.origin = &origin;
  CGAL::Polygon_mesh_processing::orient_polygon_soup(points, triangles, CGAL::parameters::visitor(recorder));
  // Input vertex of every point, following copies of copies back to an original point.
  const std::size_t originals = c->input.size();
  std::vector<int> point_input(points.size());
  for (std::size_t p = 0; p < points.size(); ++p) {
    std::size_t q = p;
    while (q >= originals && q < origin.size() && origin[q] != std::numeric_limits<std::size_t>::max()) q = origin[q];
    point_input[p] = q < originals ? c->input[q] : -1;
  }
  std::vector<Mesh::Vertex_index> mesh_vertex;
  c->mesh = build_mesh(points, triangles, mesh_vertex);
  c->copies.resize(originals);
  for (std::size_t p = 0; p < points.size(); ++p)
    if (mesh_vertex[p] != Mesh::null_vertex() && point_input[p] >= 0)
      c->copies[static_cast<std::size_t>(c->local[point_input[p]])].push_back(mesh_vertex[p]);
  c->paths = std::make_unique<ShortestPath>(c->mesh);
  // A split (non-manifold) vertex is one point of the surface: paths may pass through it from one
  // sheet to another. The exact distances from each junction serve every source of the component.
  for (std::size_t i = 0; i < originals; ++i)
    if (c->copies[i].size() > 1) c->junctions.push_back(i);
  for (std::size_t j : c->junctions) c->from_junction.push_back(c->run(j));
  return *built_.emplace(label, std::move(c)).first->second;
}

Eigen::VectorXd ExactGeodesics::distances(int source) {
  if (source < 0 || source >= V_.rows())
    throw Error(fmt::format("geodesic source vertex {} out of range (mesh has {} vertices)", source, V_.rows()));
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::VectorXd dist = Eigen::VectorXd::Constant(V_.rows(), inf);
  dist[source] = 0.0;
  if (!components_.referenced[source]) return dist;
  Component& c = component(components_.label[source]);
  const std::size_t local_source = static_cast<std::size_t>(c.local[source]);
  if (c.copies[local_source].empty()) return dist;  // every triangle at the source was rejected

  std::vector<double> best = c.run(local_source);
  // Distances through junctions: Dijkstra on the junctions with the exact distances between them.
  const std::size_t J = c.junctions.size();
  if (J > 0) {
    std::vector<double> reach(J);
    std::vector<char> done(J, 0);
    for (std::size_t a = 0; a < J; ++a) reach[a] = best[c.junctions[a]];
    for (std::size_t step = 0; step < J; ++step) {
      std::size_t u = J;
      for (std::size_t a = 0; a < J; ++a)
        if (!done[a] && std::isfinite(reach[a]) && (u == J || reach[a] < reach[u])) u = a;
      if (u == J) break;
      done[u] = 1;
      for (std::size_t a = 0; a < J; ++a) reach[a] = std::min(reach[a], reach[u] + c.from_junction[u][c.junctions[a]]);
    }
    for (std::size_t a = 0; a < J; ++a)
      if (std::isfinite(reach[a]))
        for (std::size_t i = 0; i < best.size(); ++i) best[i] = std::min(best[i], reach[a] + c.from_junction[a][i]);
  }
  for (std::size_t i = 0; i < best.size(); ++i) dist[c.input[i]] = best[i];
  dist[source] = 0.0;
  return dist;
}

Eigen::VectorXd exact_geodesic_distances(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int source) {
  if (source < 0 || source >= V.rows())
    throw Error(fmt::format("geodesic source vertex {} out of range (mesh has {} vertices)", source, V.rows()));
  return ExactGeodesics(V, F).distances(source);
}

}  // namespace unfold::geodesic

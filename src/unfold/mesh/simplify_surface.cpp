#include "unfold/mesh/simplify_surface.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Bounded_normal_change_placement.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <array>
#include <vector>

#include "unfold/common/error.hpp"

namespace unfold::mesh {
namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
namespace PMP = CGAL::Polygon_mesh_processing;
namespace SMS = CGAL::Surface_mesh_simplification;
}  // namespace

SimplifyStatistics simplify_surface(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int target_vertices,
                                    Eigen::MatrixXd& V_out, Eigen::MatrixXi& F_out) {
  if (target_vertices < kMinSimplifiedVertices)
    throw Error("simplify: the target must be at least " + std::to_string(kMinSimplifiedVertices) + " vertices");
  if (V.cols() != 3 || F.cols() != 3) throw Error("simplify: V must be n x 3 and F m x 3");
  if (F.size() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= V.rows())) throw Error("simplify: face index out of range");
  if (!V.allFinite()) throw Error("simplify: non-finite coordinates");
  SimplifyStatistics stats;
  stats.input_vertices = static_cast<int>(V.rows());
  if (V.rows() <= target_vertices) {
    V_out = V;
    F_out = F;
    stats.output_vertices = stats.input_vertices;
    return stats;
  }
  std::vector<Point> points(V.rows());
  for (Eigen::Index i = 0; i < V.rows(); ++i) points[i] = Point(V(i, 0), V(i, 1), V(i, 2));
  std::vector<std::array<std::size_t, 3>> faces(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) faces[f] = {std::size_t(F(f, 0)), std::size_t(F(f, 1)), std::size_t(F(f, 2))};
  // Real data has duplicate points, degenerate faces and non-manifold vertices; the soup functions
  // turn any of them into a valid halfedge mesh (splitting what cannot be oriented).
  PMP::repair_polygon_soup(points, faces);
  PMP::orient_polygon_soup(points, faces);
  if (faces.empty()) throw Error("simplify: no face left after removing degenerate faces");
  Mesh mesh;
  PMP::polygon_soup_to_polygon_mesh(points, faces, mesh);

  using Policies = SMS::GarlandHeckbert_plane_policies<Mesh, Kernel>;
  Policies policies(mesh);
  SMS::Bounded_normal_change_placement<Policies::Get_placement> placement(policies.get_placement());
  SMS::Count_stop_predicate<Mesh> stop(3 * static_cast<std::size_t>(target_vertices));
  stats.collapsed_edges = SMS::edge_collapse(mesh, stop, CGAL::parameters::get_cost(policies.get_cost()).get_placement(placement));
  mesh.collect_garbage();

  V_out.resize(mesh.number_of_vertices(), 3);
  for (const auto v : mesh.vertices()) {
    const Point& p = mesh.point(v);
    V_out.row(v.idx()) << p.x(), p.y(), p.z();
  }
  F_out.resize(mesh.number_of_faces(), 3);
  for (const auto f : mesh.faces()) {
    int c = 0;
    for (const auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) F_out(f.idx(), c++) = static_cast<int>(v.idx());
  }
  stats.output_vertices = static_cast<int>(V_out.rows());
  return stats;
}

}  // namespace unfold::mesh

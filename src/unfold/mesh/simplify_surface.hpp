#pragma once
// Surface simplification by edge collapse (CGAL Surface_mesh_simplification, Garland-Heckbert
// quadric error metrics), used to index large databases at a fixed resolution: the canonical pose
// depends little on resolution (Sec. 4.3, Fig. 13), its cost a lot.
#include <Eigen/Core>

namespace unfold::mesh {

/// The fewest vertices a simplification can target: a tetrahedron's.
constexpr int kMinSimplifiedVertices = 4;

/// What simplify_surface() did: sizes before and after, edges collapsed.
struct SimplifyStatistics {
  int input_vertices = 0, output_vertices = 0;  ///< vertex counts before and after
  int collapsed_edges = 0;                      ///< edge collapses made
};

/// Simplifies the triangle surface (V n x 3, F m x 3) to about `target_vertices` vertices (the
/// collapses stop once fewer than 3 target_vertices edges are left: target_vertices + 1 - 2 g
/// vertices on a closed surface of genus g, so one more than asked on a sphere-like one; the
/// index's poses are defined by this rule, so it stays) by
/// Garland-Heckbert edge collapses with placements that do not flip a face normal. Surfaces with at
/// most target_vertices vertices are returned unchanged. Before simplifying, coincident vertices
/// are merged and degenerate faces dropped, and non-manifold vertices are split (CGAL polygon soup
/// repair and orientation), so any soup gives a valid mesh; the output is a new mesh (vertex order
/// is not kept). Throws unfold::Error when no face survives the repair or target_vertices <
/// kMinSimplifiedVertices.
SimplifyStatistics simplify_surface(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int target_vertices,
                                    Eigen::MatrixXd& V_out, Eigen::MatrixXi& F_out);

}  // namespace unfold::mesh

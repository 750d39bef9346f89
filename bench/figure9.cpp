// Fig. 9 of the paper as a picture: landmark MDS [de Silva and Tenenbaum 2002] of the input
// surface from two affinity matrices, E (Euclidean distances in our canonical pose, the paper's
// geodesic approximation) and G (geodesic distances on the original, heat method). When E
// approximates G well the two embeddings look alike.
//   figure9 ORIGINAL CANONICAL -o FIG.png [--landmarks 100]
// Panels, left to right: the input, LMDS of E, LMDS of G; vertices coloured by their height in
// the input so parts can be followed. Prints the pose distance between the two embeddings
// (aligned RMS / sqrt(area), reflections allowed since MDS fixes no handedness).
#include <CLI/CLI.hpp>

#include <cstdio>

#include "unfold/common/error.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/mds/mds_canonical_form.hpp"
#include "unfold/metrics/surface_measures.hpp"
#include "unfold/render/render.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Fig. 9: landmark MDS of E (our canonical pose) and of G (original geodesics)"};
  std::string original, canonical, output;
  int landmarks = 100;
  app.add_option("ORIGINAL", original, "input surface")->required();
  app.add_option("CANONICAL", canonical, "its canonical pose (same vertices)")->required();
  app.add_option("-o,--output", output, "PNG picture")->required();
  app.add_option("--landmarks", landmarks, "landmarks (farthest-point samples)")->check(CLI::Range(4, 100000));
  CLI11_PARSE(app, argc, argv);
  try {
    const auto o = unfold::io::read_surface(original);
    const auto c = unfold::io::read_surface(canonical);
    if (c.V.rows() != o.V.rows()) throw unfold::Error(canonical, "vertex count differs from " + original);
    unfold::mds::MdsOptions options;
    options.samples = landmarks;
    const Eigen::MatrixXd from_G = unfold::mds::mds_canonical_form(o.V, o.F, unfold::mds::MdsMethod::Landmark, options);
    const auto euclidean_in_canonical = [&c](int source) -> Eigen::VectorXd {
      return (c.V.rowwise() - c.V.row(source)).rowwise().norm();
    };
    const Eigen::MatrixXd from_E = unfold::mds::mds_canonical_form(o.V, o.F, unfold::mds::MdsMethod::Landmark,
                                                                   euclidean_in_canonical, options);
    // Colour by height along the input's largest principal axis.
    const Eigen::MatrixXd centred = o.V.rowwise() - o.V.colwise().mean();
    const Eigen::VectorXd h = centred * unfold::render::view_frame(o.V, o.F).up;
    const Eigen::VectorXd t = (h.array() - h.minCoeff()) / std::max(1e-300, h.maxCoeff() - h.minCoeff());
    Eigen::MatrixXd colors(o.V.rows(), 3);
    colors.col(0) = 0.25 + 0.7 * t.array();
    colors.col(1) = 0.45 + 0.3 * (1 - (2 * t.array() - 1).abs());
    colors.col(2) = 0.95 - 0.7 * t.array();
    unfold::render::RenderOptions ro;
    ro.width = 1500;
    ro.height = 600;
    ro.vertex_colors = {colors, colors, colors};
    unfold::render::write_png(output, unfold::render::render_meshes({{o.V, o.F}, {from_E, o.F}, {from_G, o.F}}, ro));
    std::printf("landmark MDS with %d landmarks: pose distance between the E and G embeddings %.4f\n", landmarks,
                unfold::metrics::pose_distance(from_G, from_E, o.F, true));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "figure9: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

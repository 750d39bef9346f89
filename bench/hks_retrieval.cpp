// The descriptor-only retrieval baseline of the paper's Fig. 11: heat kernel signatures [Sun et
// al. 2009] in a bag of features [Bronstein et al. 2011], no canonical pose. Every shape is
// simplified as `unfold index` does (3000 vertices), scaled to unit area, and described by the
// area-weighted soft-quantized histogram of its per-vertex HKS over a k-means vocabulary trained on
// all shapes; shapes compare by the L1 distance of their histograms. Writes the same benchmark
// folder as `unfold benchmark` (metrics.json, distances.matrix, models.tsv, ranks.tsv, PR curve).
//   hks_retrieval --labels labels.tsv --out DIR MESH... [--simplify 3000] [--eigenpairs 100]
//                 [--times 16] [--t-min T] [--t-max T] [--words 48] [--name hks]
// Time scales as Sun et al. choose them, t_min = 4 ln 10 / lambda_max and t_max = 4 ln 10 / lambda_2,
// with the eigenvalues of Weyl's law for unit area (lambda_k ~ 4 pi k) so that every shape uses the
// same scales: 0.0073 and 0.37 for 100 eigenpairs. Measured on McGill (255 models): NN 93.3,
// 1-tier 52.9 with these against 84.7, 50.6 with [0.005, 0.1].
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include "unfold/common/error.hpp"
#include "unfold/descriptor/heat_kernel_signature.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/mesh/simplify_surface.hpp"
#include "unfold/metrics/surface_measures.hpp"
#include "unfold/retrieval/benchmark_report.hpp"
#include "unfold/retrieval/pairwise_matrix.hpp"
#include "unfold/retrieval/shape_database.hpp"
#include "unfold/retrieval/shape_labels.hpp"

namespace ud = unfold::descriptor;

int main(int argc, char** argv) {
  CLI::App app{"heat-kernel-signature bag-of-features retrieval (descriptor-only baseline)"};
  std::vector<std::string> inputs;
  std::string labels_path, out, name = "hks";
  int simplify = 3000, eigenpairs = 100, times = 16, words = 48;
  double t_min = 0, t_max = 0;  // 0: from Weyl's law (header comment)
  app.add_option("meshes", inputs, "surface meshes")->required();
  app.add_option("--labels", labels_path, "file<TAB>class labels")->required();
  app.add_option("--out", out, "output folder")->required();
  app.add_option("--simplify", simplify, "vertices after simplification (0 = keep the input)")->capture_default_str();
  app.add_option("--eigenpairs", eigenpairs, "Laplace-Beltrami eigenpairs")->capture_default_str();
  app.add_option("--times", times, "HKS time scales, log-spaced")->capture_default_str();
  app.add_option("--t-min", t_min, "smallest time scale, surface scaled to unit area (0 = 4 ln 10 / (4 pi eigenpairs))");
  app.add_option("--t-max", t_max, "largest time scale (0 = 4 ln 10 / (4 pi 2))");
  app.add_option("--words", words, "vocabulary size")->capture_default_str();
  app.add_option("--name", name, "curve name in the plot")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    const auto start = std::chrono::steady_clock::now();
    const unfold::retrieval::ShapeLabels labels = unfold::retrieval::read_shape_labels(labels_path);
    const double four_ln10_over_4pi = std::log(10.0) / M_PI;
    if (t_min == 0) t_min = four_ln10_over_4pi / eigenpairs;
    if (t_max == 0) t_max = four_ln10_over_4pi / 2;
    const Eigen::VectorXd t = ud::log_spaced_times(t_min, t_max, times);
    const int n = static_cast<int>(inputs.size());
    std::vector<Eigen::MatrixXd> hks(n);
    std::vector<Eigen::VectorXd> areas(n);
    std::vector<std::string> names(n), classes(n), errors(n);
    std::atomic<int> done{0};
    const bool progress = isatty(STDERR_FILENO);
    tbb::parallel_for(0, n, [&](int s) {
      names[s] = unfold::retrieval::shape_name(inputs[s]);
      classes[s] = unfold::retrieval::label_of(labels, names[s]);
      try {
        unfold::io::SurfaceMesh mesh = unfold::io::read_surface(inputs[s]);
        if (simplify > 0) {
          unfold::io::SurfaceMesh coarse;
          unfold::mesh::simplify_surface(mesh.V, mesh.F, simplify, coarse.V, coarse.F);
          mesh = std::move(coarse);
        }
        mesh.V /= std::sqrt(unfold::metrics::surface_area(mesh.V, mesh.F));
        const ud::LaplacianEigenbasis basis = ud::laplacian_eigenbasis(mesh.V, mesh.F, eigenpairs);
        hks[s] = ud::heat_kernel_signature(basis, t);
        areas[s] = basis.mass;
      } catch (const std::exception& e) {
        errors[s] = e.what();
      }
      const int finished = ++done;
      if (progress) std::fprintf(stderr, "\rhks: %d/%d shapes", finished, n);
    });
    if (progress) std::fprintf(stderr, "\n");
    std::vector<int> ok;
    std::vector<const Eigen::MatrixXd*> training;
    for (int s = 0; s < n; ++s) {
      if (!errors[s].empty()) {
        std::fprintf(stderr, "hks_retrieval: %s: %s (left out)\n", inputs[s].c_str(), errors[s].c_str());
        continue;
      }
      ok.push_back(s);
      training.push_back(&hks[s]);
    }
    if (ok.size() < 2) throw unfold::Error("hks_retrieval: fewer than 2 shapes were described");
    const Eigen::MatrixXd vocabulary = ud::train_feature_vocabulary(training, words);
    const double sigma = ud::soft_quantization_sigma(vocabulary);
    const int m = static_cast<int>(ok.size());
    std::vector<Eigen::VectorXd> bof(m);
    tbb::parallel_for(0, m, [&](int i) { bof[i] = ud::bag_of_features(hks[ok[i]], areas[ok[i]], vocabulary, sigma); });
    const Eigen::MatrixXf D =
        unfold::retrieval::symmetric_pairwise_matrix(m, [&](int i, int j) { return (bof[i] - bof[j]).lpNorm<1>(); });
    std::vector<std::string> ok_names, ok_classes;
    for (int i : ok) {
      ok_names.push_back(names[i]);
      ok_classes.push_back(classes[i]);
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const nlohmann::json extra = {{"match", "hks-bof"}, {"failed_left_out", n - m}, {"eigenpairs", eigenpairs},
                                  {"times", times},     {"t_min", t_min},        {"t_max", t_max},
                                  {"words", words},     {"simplify_vertices", simplify}, {"seconds", seconds}};
    const auto report = unfold::retrieval::write_benchmark_report(out, D, ok_names, ok_classes, name, extra);
    const auto& a = report.evaluation.average;
    std::printf("%-8s %6s %6s %6s %6s %6s %6s\n", "match", "models", "NN", "1-tier", "2-tier", "E", "DCG");
    std::printf("%-8s %6d %6.1f %6.1f %6.1f %6.1f %6.1f\n", "hks-bof", m, a.nn, a.first_tier, a.second_tier, a.e_measure,
                a.dcg);
    std::fprintf(stderr, "hks_retrieval: %d shapes in %.1f s\n", m, seconds);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hks_retrieval: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

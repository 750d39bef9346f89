// CM-BOF settings on the canonical poses stored in a shape database: recomputes every shape's
// SIFT features with the given depth-image size and SIFT settings, trains a vocabulary of the
// given size, and prints the retrieval scores. Nothing is written to the database.
//   cmbof_variants --db build/retrieval/mcgill-unfold.db [--image-size 256] [--words 1500]
//                  [--contrast 0] [--edge 5] [--octave-layers 3] [--sigma 1.6] [--words-per-feature 1]
//                  [--max-training 200000] [--margin 0.05] [--framing fit|unit] [--mirror] [--cache DIR] [--out DIR]
// With no options it computes descriptor cmbof-3 (today's); `--contrast 0.04 --edge 10` is cmbof-2, and
// `--contrast 0.04 --edge 10 --framing unit` cmbof-1.
#include <CLI/CLI.hpp>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "unfold/descriptor/cmbof.hpp"
#include "unfold/descriptor/sift_features.hpp"
#include "unfold/descriptor/visual_vocabulary.hpp"
#include "unfold/retrieval/benchmark_report.hpp"
#include "unfold/retrieval/pairwise_matrix.hpp"
#include "unfold/retrieval/retrieval_metrics.hpp"
#include "unfold/retrieval/shape_database.hpp"

int main(int argc, char** argv) {
  CLI::App app{"CM-BOF variants on stored canonical poses"};
  std::string db_path, out_dir;
  unfold::descriptor::SiftOptions sift;
  int words = 1500, max_training = 200000;
  app.add_option("--db", db_path, "shape database")->required();
  app.add_option("--image-size", sift.image_size, "depth image size (pixels)")->capture_default_str();
  app.add_option("--contrast", sift.contrast_threshold, "SIFT contrast threshold")->capture_default_str();
  app.add_option("--margin", sift.framing.margin, "empty border around the picture (fraction of the half-width)")
      ->capture_default_str();
  std::string framing = "fit";
  app.add_option("--framing", framing, "fit: every view framed on the surface's bounding square (the default); unit: "
                                       "the unit sphere's square in every view (with no --margin: margin 0, as descriptor cmbof-1)")
      ->capture_default_str()
      ->check(CLI::IsMember({"fit", "unit"}));
  app.add_option("--edge", sift.edge_threshold, "SIFT edge threshold")->capture_default_str();
  app.add_option("--octave-layers", sift.octave_layers, "SIFT layers per octave")->capture_default_str();
  app.add_option("--sigma", sift.sigma, "SIFT base blur (pixels)")->capture_default_str();
  app.add_option("--max-features", sift.max_features_per_view, "features kept per view (0 = all)")->capture_default_str();
  app.add_option("--words", words, "vocabulary size")->capture_default_str();
  app.add_option("--max-training", max_training, "k-means training descriptors")->capture_default_str();
  int words_per_feature = 1;
  app.add_option("--words-per-feature", words_per_feature, "count every feature in its k nearest words")
      ->capture_default_str();
  std::string cache_dir;
  app.add_option("--cache", cache_dir, "keep each setting's features in this folder and reuse them");
  bool mirror = false;
  app.add_flag("--mirror", mirror, "also match every shape's mirror image (distance = the smaller of the two)");
  app.add_option("--out", out_dir, "also write the benchmark files (as `unfold benchmark --out`) into this folder");
  CLI11_PARSE(app, argc, argv);
  sift.framing.fit_each_view = framing == "fit";
  if (framing == "unit" && app.count("--margin") == 0) sift.framing.margin = 0.0;  // descriptor cmbof-1 exactly
  try {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    const auto db = unfold::retrieval::ShapeDatabase::open(db_path, unfold::retrieval::ShapeDatabase::Mode::read_only);
    std::vector<unfold::retrieval::ShapeRecord> shapes;
    for (auto& r : db.shapes(unfold::retrieval::Columns::geometry))
      if (r.ok) shapes.push_back(std::move(r));
    std::vector<unfold::descriptor::ViewFeatures> features(shapes.size());
    // The cache file names the database and every SIFT setting, and is used only when it holds as
    // many shapes as the database; it cannot tell that a database was re-indexed with new poses
    // (delete the folder then).
    std::string cache_file;
    if (!cache_dir.empty()) {
      char key[512];
      std::snprintf(key, sizeof key, "%s-i%d-c%g-e%g-l%d-s%g-m%g-f%d-x%d.bin",
                    std::filesystem::path(db_path).stem().c_str(), sift.image_size, sift.contrast_threshold,
                    sift.edge_threshold, sift.octave_layers, sift.sigma, sift.framing.margin,
                    int(sift.framing.fit_each_view), sift.max_features_per_view);
      std::filesystem::create_directories(cache_dir);
      cache_file = (std::filesystem::path(cache_dir) / key).string();
    }
    bool cached = false;
    if (!cache_file.empty() && std::filesystem::exists(cache_file)) {
      std::ifstream in(cache_file, std::ios::binary);
      std::uint64_t count = 0;
      in.read(reinterpret_cast<char*>(&count), sizeof count);
      if (count == shapes.size()) {
        for (auto& f : features) {
          std::uint64_t bytes = 0;
          in.read(reinterpret_cast<char*>(&bytes), sizeof bytes);
          std::string s(bytes, '\0');
          in.read(s.data(), static_cast<std::streamsize>(bytes));
          f = unfold::descriptor::view_features_from_bytes(s);
        }
        cached = static_cast<bool>(in);
      }
    }
    if (!cached) {
      for (std::size_t i = 0; i < shapes.size(); ++i)
        features[i] = unfold::descriptor::cmbof_features(shapes[i].V, shapes[i].F, sift);
      if (!cache_file.empty()) {
        std::ofstream out(cache_file + ".tmp", std::ios::binary);
        const std::uint64_t count = shapes.size();
        out.write(reinterpret_cast<const char*>(&count), sizeof count);
        for (const auto& f : features) {
          const std::string s = unfold::descriptor::to_bytes(f);
          const std::uint64_t bytes = s.size();
          out.write(reinterpret_cast<const char*>(&bytes), sizeof bytes);
          out.write(s.data(), static_cast<std::streamsize>(bytes));
        }
        out.close();
        std::filesystem::rename(cache_file + ".tmp", cache_file);
      }
    }
    std::size_t descriptors = 0;
    std::vector<const unfold::descriptor::ViewFeatures*> pointers;
    for (const auto& f : features) {
      descriptors += f.view.size();
      pointers.push_back(&f);
    }
    const double t_features = std::chrono::duration<double>(Clock::now() - t0).count();
    const auto vocabulary = unfold::descriptor::VisualVocabulary::train(pointers, words, 1, max_training);
    std::vector<unfold::descriptor::ViewHistograms> h(shapes.size());
    tbb::parallel_for(std::size_t(0), shapes.size(),
                      [&](std::size_t i) { h[i] = unfold::descriptor::cmbof_histograms(features[i], vocabulary, words_per_feature); });
    std::vector<unfold::descriptor::ViewHistograms> hm(mirror ? shapes.size() : 0);
    tbb::parallel_for(std::size_t(0), hm.size(), [&](std::size_t i) {
      Eigen::MatrixXd Vm = shapes[i].V;
      Vm.col(0) *= -1.0;
      hm[i] = unfold::descriptor::cmbof_histograms(unfold::descriptor::cmbof_features(Vm, shapes[i].F, sift), vocabulary,
                                                   words_per_feature);
    });
    const Eigen::MatrixXf D = unfold::retrieval::symmetric_pairwise_matrix(static_cast<int>(shapes.size()), [&](int i, int j) {
      const double d = unfold::descriptor::cmbof_distance(h[i], h[j]);
      return mirror ? std::min(d, unfold::descriptor::cmbof_distance(h[i], hm[j])) : d;
    });
    std::vector<std::string> labels, names;
    for (const auto& r : shapes) labels.push_back(r.label), names.push_back(r.name);
    const auto e = unfold::retrieval::evaluate_retrieval(D, labels);
    if (!out_dir.empty())
      unfold::retrieval::write_benchmark_report(out_dir, D, names, labels, "cmbof_variants", nlohmann::json::object());
    std::printf("margin %.2f  fit %d  mirror %d  max %d  edge %.1f  layers %d  k %d  ", sift.framing.margin,
                int(sift.framing.fit_each_view), int(mirror), sift.max_features_per_view, sift.edge_threshold,
                sift.octave_layers, words_per_feature);
    std::printf("image %d  contrast %.3f  words %d  features/view %.1f  NN %.1f  FT %.1f  ST %.1f  E %.1f  DCG %.1f  "
                "(features %.0f s, total %.0f s)\n",
                sift.image_size, sift.contrast_threshold, words, double(descriptors) / (66.0 * shapes.size()),
                e.average.nn, e.average.first_tier, e.average.second_tier, e.average.e_measure, e.average.dcg, t_features,
                std::chrono::duration<double>(Clock::now() - t0).count());
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "cmbof_variants: error: %s\n", ex.what());
    return 1;
  }
  return 0;
}

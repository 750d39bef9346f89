// CM-BOF settings on the canonical poses stored in a shape database: recomputes every shape's
// SIFT features with the given depth-image size and SIFT settings, trains a vocabulary of the
// given size, and prints the retrieval scores. Nothing is written to the database.
//   cmbof_variants --db build/retrieval/mcgill-unfold.db [--image-size 256] [--words 1500]
//                  [--contrast 0] [--edge 5] [--octave-layers 3] [--sigma 1.6] [--words-per-feature 1]
//                  [--max-training 200000] [--margin 0.05] [--framing fit|unit] [--mirror] [--cache DIR] [--out DIR]
//                  [--root-sift] [--no-upsampled-octave] [--dense-step 0 --dense-size 32] [--scale-bins 1]
//                  [--spins 1 --spin-axis auto] [--idf] [--sqrt-counts] [--trim 0] [--seed 1]
//                  [--supersample 1] [--depth-floor 0] [--rings 1 --ring-split 0.5 --rings-plus]
// `--idf` is the view distance `unfold benchmark` uses by default (session 17); without it, Lian et al.'s.
// With no options it computes descriptor cmbof-3 (today's); `--contrast 0.04 --edge 10` is cmbof-2, and
// `--contrast 0.04 --edge 10 --framing unit` cmbof-1.
#include <CLI/CLI.hpp>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <array>
#include <functional>

#include <Eigen/Geometry>

#include "unfold/align/pca_alignment.hpp"
#include "unfold/descriptor/cmbof.hpp"
#include "unfold/descriptor/depth_images.hpp"
#include "unfold/descriptor/sift_features.hpp"
#include "unfold/descriptor/view_sphere.hpp"
#include "unfold/descriptor/visual_vocabulary.hpp"
#include "unfold/retrieval/benchmark_report.hpp"
#include "unfold/retrieval/pairwise_matrix.hpp"
#include "unfold/retrieval/retrieval_metrics.hpp"
#include "unfold/retrieval/shape_database.hpp"

namespace {
/// %g of x (cache file names).
std::string fmt_number(double x) {
  char s[32];
  std::snprintf(s, sizeof s, "%g", x);
  return s;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"CM-BOF variants on stored canonical poses"};
  std::string db_path, out_dir;
  unfold::descriptor::SiftOptions sift;
  int words = 1500, max_training = 200000;
  int supersample = 1;
  double depth_floor = 0.0;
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
  std::string pose = "pca";
  app.add_option("--pose", pose, "pose normalization before rendering: pca (the principal frame) or pca-or-rect (Lian et "
                                 "al.: the principal or the rectilinear frame, whichever shows less silhouette)")
      ->capture_default_str()
      ->check(CLI::IsMember({"pca", "pca-or-rect"}));
  app.add_option("--edge", sift.edge_threshold, "SIFT edge threshold")->capture_default_str();
  app.add_option("--octave-layers", sift.octave_layers, "SIFT layers per octave")->capture_default_str();
  app.add_option("--sigma", sift.sigma, "SIFT base blur (pixels)")->capture_default_str();
  bool no_upsampled = false;
  app.add_flag("--no-upsampled-octave", no_upsampled, "drop the keypoints of OpenCV's doubled-resolution first octave");
  app.add_option("--upsampled-min-response", sift.upsampled_min_response,
                 "drop the doubled octave's keypoints of contrast response below this (1/255 = one grey level)")
      ->capture_default_str();
  app.add_option("--dense-step", sift.dense_step, "dense sampling: keypoint grid step (pixels; 0 = SIFT's detector)")
      ->capture_default_str();
  app.add_option("--dense-size", sift.dense_size, "dense sampling: keypoint diameter (pixels)")->capture_default_str();
  app.add_option("--max-features", sift.max_features_per_view, "features kept per view (0 = all)")->capture_default_str();
  app.add_option("--words", words, "vocabulary size")->capture_default_str();
  app.add_option("--max-training", max_training, "k-means training descriptors")->capture_default_str();
  int words_per_feature = 1;
  app.add_option("--words-per-feature", words_per_feature, "count every feature in its k nearest words")
      ->capture_default_str();
  std::string cache_dir;
  app.add_option("--cache", cache_dir, "keep each setting's features in this folder and reuse them");
  bool mirror = false;
  bool idf = false, sqrt_counts = false;
  int trim = 0, scale_bins = 1, rings = 1;
  double ring_split = 0.5;
  bool rings_plus = false;
  app.add_option("--rings", rings, "split every word by where its keypoint lies in the view: R rings around the "
                 "picture's centre (R = 2: inside or outside --ring-split of the half-side)")->capture_default_str();
  app.add_option("--ring-split", ring_split, "radius between the rings (fraction of the half-side; R > 2: "
                 "the rings are split-wide)")->capture_default_str();
  app.add_flag("--rings-plus", rings_plus, "count every feature in its plain word as well as in its ring's word");
  app.add_option("--scale-bins", scale_bins, "split every word by its keypoint's octave (-1, 0, 1, ... and the rest in "
                                             "the last bin): words x bins histogram entries")
      ->capture_default_str();
  std::uint64_t seed = 1;
  app.add_option("--trim", trim, "clock matching: leave out the largest `trim` of the 66 view distances of a rotation")
      ->capture_default_str();
  app.add_option("--seed", seed, "k-means seed")->capture_default_str();
  int ensemble = 1;
  app.add_option("--ensemble", ensemble, "average the distance matrices of this many vocabularies (k-means seeds seed, seed + 1, ...)")
      ->capture_default_str()
      ->check(CLI::Range(1, 16));
  app.add_flag("--idf", idf, "weight every word by its inverse view frequency log(views / views holding it) in the "
                             "view distance (tf-idf)");
  app.add_flag("--sqrt-counts", sqrt_counts, "compare square roots of the counts (damps repeated words, burstiness)");
  bool root_sift = false;
  app.add_flag("--root-sift", root_sift,
               "RootSIFT [Arandjelovic and Zisserman 2012]: every descriptor L1-normalized and square-rooted "
               "(stored as 512 x value, clamped to 255) before the vocabulary is trained");
  int spins = 1;
  std::string spin_axis = "auto";
  app.add_option("--spins", spins, "also describe every shape turned by k/spins of a quarter turn (k < spins) about "
                                   "--spin-axis; distance = the smallest over the turns of either shape")
      ->capture_default_str();
  app.add_option("--spin-axis", spin_axis, "principal axis to turn about: x, y, z (largest to smallest variance) or "
                                           "auto (per shape, the one whose other two variances are the closest)")
      ->capture_default_str()
      ->check(CLI::IsMember({"x", "y", "z", "auto"}));
  app.add_option("--supersample", supersample, "render each view at S times the size and average S x S pixels "
                 "(anti-aliased silhouettes; background counts as 0)")->capture_default_str();
  app.add_option("--depth-floor", depth_floor, "map the depth range [0, 1] to [floor, 1] on the surface, so its far "
                 "side stays apart from the background's 0")->capture_default_str();
  app.add_flag("--mirror", mirror, "also match every shape's mirror image (distance = the smaller of the two)");
  app.add_option("--out", out_dir, "also write the benchmark files (as `unfold benchmark --out`) into this folder");
  CLI11_PARSE(app, argc, argv);
  sift.upsampled_octave = !no_upsampled;
  if (trim < 0 || trim > 65) {
    std::fprintf(stderr, "cmbof_variants: error: --trim must be 0..65\n");
    return 2;
  }
  if (rings < 1 || (rings > 1 && scale_bins > 1)) {
    std::fprintf(stderr, "cmbof_variants: error: --rings must be >= 1 and not with --scale-bins\n");
    return 2;
  }
  if (rings > 1 && !cache_dir.empty()) {
    std::fprintf(stderr, "cmbof_variants: error: --rings does not use --cache (the cache keeps no radii)\n");
    return 2;
  }
  const int bins = rings > 1 ? rings + (rings_plus ? 1 : 0) : scale_bins;
  if (scale_bins < 1 || (bins > 1 && (spins > 1 || mirror || words_per_feature > 1))) {
    std::fprintf(stderr, "cmbof_variants: error: --scale-bins must be >= 1, and --scale-bins or --rings > 1 only without "
                         "--spins, --mirror and --words-per-feature\n");
    return 2;
  }
  sift.framing.fit_each_view = framing == "fit";
  if (pose == "pca-or-rect") sift.pose = unfold::descriptor::PoseNormalization::pca_or_rectilinear;
  if (supersample < 1 || !(depth_floor >= 0.0 && depth_floor < 1.0) || ((supersample > 1 || depth_floor > 0) && spins > 1)) {
    std::fprintf(stderr, "cmbof_variants: error: --supersample must be >= 1 and --depth-floor in [0, 1), neither with --spins\n");
    return 2;
  }
  // Features of one normalized pose: the views rendered (supersampled, remapped), then SIFT.
  const auto features_of = [&](const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
    if (supersample == 1 && depth_floor == 0.0) return unfold::descriptor::cmbof_features(V, F, sift);
    const Eigen::MatrixXd W = unfold::descriptor::normalize_pose(V, F, sift.pose);
    const int S = supersample, n = sift.image_size;
    auto big = unfold::descriptor::render_depth_images(W, F, unfold::descriptor::cmbof_cameras(), n * S, sift.framing);
    std::vector<unfold::descriptor::DepthImage> small(big.size());
    for (std::size_t k = 0; k < big.size(); ++k) {
      small[k].size = n;
      small[k].depth.assign(std::size_t(n) * n, 0.0f);
      for (int y = 0; y < n * S; ++y)
        for (int x = 0; x < n * S; ++x) {
          const float d = big[k].at(x, y);
          if (d > 0.0f) small[k].depth[std::size_t(y / S) * n + x / S] += float(depth_floor + (1.0 - depth_floor) * d);
        }
      for (float& d : small[k].depth) d /= float(S * S);
    }
    return unfold::descriptor::sift_features(small, sift);
  };
  if (framing == "unit" && app.count("--margin") == 0) sift.framing.margin = 0.0;  // descriptor cmbof-1 exactly
  try {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    const auto db = unfold::retrieval::ShapeDatabase::open(db_path, unfold::retrieval::ShapeDatabase::Mode::read_only);
    std::vector<unfold::retrieval::ShapeRecord> shapes;
    for (auto& r : db.shapes(unfold::retrieval::Columns::geometry))
      if (r.ok) shapes.push_back(std::move(r));
    // Each feature set is cached in a file named after the database, every SIFT setting and the
    // spin (0 = the normalized pose itself). The file starts with a hash of the shapes it was
    // computed from (names and poses, in order) and is used only when the database's hash is the
    // same: a re-indexed database, or another one of the same file name, got the old features.
    // (A change of the rendering or SIFT code itself is not seen: delete the folder then.)
    constexpr std::uint64_t kCacheMagic = 0x3265686361636675ull;  // "ufcache2", little endian
    std::uint64_t shapes_hash = 1469598103934665603ull;
    auto mix = [&shapes_hash](const void* data, std::size_t bytes) {
      const auto* p = static_cast<const unsigned char*>(data);
      for (std::size_t i = 0; i < bytes; ++i) shapes_hash = (shapes_hash ^ p[i]) * 1099511628211ull;  // FNV-1a
    };
    for (const auto& s : shapes) {
      mix(s.name.data(), s.name.size() + 1);
      mix(s.V.data(), sizeof(double) * static_cast<std::size_t>(s.V.size()));
      mix(s.F.data(), sizeof(int) * static_cast<std::size_t>(s.F.size()));
    }
    const auto load_or_compute = [&](const std::string& spin_key,
                                     const std::function<unfold::descriptor::ViewFeatures(std::size_t)>& compute) {
      std::vector<unfold::descriptor::ViewFeatures> features(shapes.size());
      std::string cache_file;
      if (!cache_dir.empty()) {
        char key[512];
        std::snprintf(key, sizeof key, "%s-i%d-c%g-e%g-l%d-s%g-m%g-f%d-x%d%s.bin",
                      std::filesystem::path(db_path).stem().c_str(), sift.image_size, sift.contrast_threshold,
                      sift.edge_threshold, sift.octave_layers, sift.sigma, sift.framing.margin,
                      int(sift.framing.fit_each_view), sift.max_features_per_view,
                      (std::string(sift.upsampled_octave ? "" : "-u0") +
                       (sift.upsampled_min_response > 0 ? "-ur" + fmt_number(sift.upsampled_min_response) : "") +
                       (sift.dense_step > 0 ? "-d" + std::to_string(sift.dense_step) + "x" +
                                                  fmt_number(sift.dense_size) + "w" : "") +
                       (scale_bins > 1 ? "-oct" : "") +
                       (supersample > 1 ? "-ss" + std::to_string(supersample) : "") +
                       (depth_floor > 0 ? "-df" + fmt_number(depth_floor) : "") +
                       (pose != "pca" ? "-" + pose : "") + spin_key).c_str());
        std::filesystem::create_directories(cache_dir);
        cache_file = (std::filesystem::path(cache_dir) / key).string();
      }
      if (!cache_file.empty() && std::filesystem::exists(cache_file)) {
        std::ifstream in(cache_file, std::ios::binary);
        std::uint64_t magic = 0, hash = 0, count = 0;
        in.read(reinterpret_cast<char*>(&magic), sizeof magic);
        in.read(reinterpret_cast<char*>(&hash), sizeof hash);
        in.read(reinterpret_cast<char*>(&count), sizeof count);
        if (!(in && magic == kCacheMagic && hash == shapes_hash && count == shapes.size()))
          std::fprintf(stderr, "cmbof_variants: %s is of other shapes or an older format: computing again\n", cache_file.c_str());
        else {
          for (auto& f : features) {
            std::uint64_t bytes = 0;
            in.read(reinterpret_cast<char*>(&bytes), sizeof bytes);
            std::string s(bytes, '\0');
            in.read(s.data(), static_cast<std::streamsize>(bytes));
            f = unfold::descriptor::view_features_from_bytes(s);
            if (scale_bins > 1) {  // the octaves follow each shape's features (to_bytes does not keep them)
              f.octave.resize(f.view.size());
              in.read(reinterpret_cast<char*>(f.octave.data()), static_cast<std::streamsize>(f.octave.size()));
            }
          }
          if (in) return features;
        }
      }
      for (std::size_t i = 0; i < shapes.size(); ++i) features[i] = compute(i);
      if (!cache_file.empty()) {
        std::ofstream out(cache_file + ".tmp", std::ios::binary);
        const std::uint64_t count = shapes.size();
        out.write(reinterpret_cast<const char*>(&kCacheMagic), sizeof kCacheMagic);
        out.write(reinterpret_cast<const char*>(&shapes_hash), sizeof shapes_hash);
        out.write(reinterpret_cast<const char*>(&count), sizeof count);
        for (const auto& f : features) {
          const std::string s = unfold::descriptor::to_bytes(f);
          const std::uint64_t bytes = s.size();
          out.write(reinterpret_cast<const char*>(&bytes), sizeof bytes);
          out.write(s.data(), static_cast<std::streamsize>(bytes));
          if (scale_bins > 1) out.write(reinterpret_cast<const char*>(f.octave.data()), static_cast<std::streamsize>(f.octave.size()));
        }
        out.close();
        std::filesystem::rename(cache_file + ".tmp", cache_file);
      }
      return features;
    };
    auto features = load_or_compute("", [&](std::size_t i) {
      return features_of(shapes[i].V, shapes[i].F);
    });
    // Spun copies: the normalized pose turned by s/spins of a quarter turn about one principal
    // axis before it is rendered (clock matching covers the quarter turns themselves).
    std::vector<std::vector<unfold::descriptor::ViewFeatures>> spun;
    for (int s = 1; s < spins; ++s) {
      const double angle = 0.5 * M_PI * s / spins;
      spun.push_back(load_or_compute("-spin" + spin_axis + std::to_string(s) + "of" + std::to_string(spins),
                                     [&](std::size_t i) {
        const Eigen::MatrixXd W = unfold::descriptor::normalize_pose(shapes[i].V, shapes[i].F);
        int axis = spin_axis == "x" ? 0 : spin_axis == "y" ? 1 : 2;
        if (spin_axis == "auto") {
          // The axis whose two complementary variances are the closest: there PCA's in-plane
          // axes are the least determined.
          const Eigen::Vector3d var = unfold::align::principal_frame(W, shapes[i].F).variances;
          const double r[3] = {var(2) / var(1), var(2) / var(0), var(1) / var(0)};
          axis = int(std::max_element(r, r + 3) - r);
        }
        const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
        const Eigen::MatrixXd Ws = W * R.transpose();
        return unfold::descriptor::sift_features(
            unfold::descriptor::render_depth_images(Ws, shapes[i].F, unfold::descriptor::cmbof_cameras(),
                                                    sift.image_size, sift.framing),
            sift);
      }));
    }
    // RootSIFT compares descriptors by the Hellinger kernel instead of the Euclidean distance, which
    // damps the largest gradient bins; applied after the cache so the cached features stay raw.
    const auto to_root_sift = [](unfold::descriptor::ViewFeatures& f) {
      for (int r = 0; r < f.rows(); ++r) {
        const double sum = f.descriptors.row(r).cast<double>().sum();
        for (int c = 0; c < 128; ++c)
          f.descriptors(r, c) = static_cast<std::uint8_t>(
              std::min(255.0, std::round(512.0 * std::sqrt(sum > 0 ? f.descriptors(r, c) / sum : 0.0))));
      }
    };
    if (root_sift) {
      for (auto& f : features) to_root_sift(f);
      for (auto& set : spun)
        for (auto& f : set) to_root_sift(f);
    }
    std::size_t descriptors = 0;
    std::vector<const unfold::descriptor::ViewFeatures*> pointers;
    for (const auto& f : features) {
      descriptors += f.view.size();
      pointers.push_back(&f);
    }
    // Mirror images' features, computed once (they do not depend on the vocabulary).
    std::vector<unfold::descriptor::ViewFeatures> mirrored(mirror ? shapes.size() : 0);
    tbb::parallel_for(std::size_t(0), mirrored.size(), [&](std::size_t i) {
      Eigen::MatrixXd Vm = shapes[i].V;
      Vm.col(0) *= -1.0;
      mirrored[i] = features_of(Vm, shapes[i].F);
      if (root_sift) to_root_sift(mirrored[i]);
    });
    const double t_features = std::chrono::duration<double>(Clock::now() - t0).count();
    // One distance matrix per vocabulary; --ensemble averages those of consecutive k-means seeds
    // (the seeds alone move the first tier by up to 0.6 points).
    const auto matrix_for_seed = [&](unsigned vocabulary_seed) -> Eigen::MatrixXf {
      const auto vocabulary = unfold::descriptor::VisualVocabulary::train(pointers, words, vocabulary_seed, max_training);
      // Histograms with each word split by the keypoint's octave or ring: entry word x bins + bin
      // (--rings-plus: bin `rings` is the plain word).
      const auto binned = [&](const unfold::descriptor::ViewFeatures& f) {
        const Eigen::MatrixXi word = vocabulary.assign_nearest(f, 1);
        std::vector<std::vector<int>> ids(66), words_out(66), counts(66);
        for (int r = 0; r < f.rows(); ++r)
          if (rings > 1) {
            const int ring = std::min(rings - 1, int(f.radius[r] / 180.0 / ring_split));
            ids[f.view[r]].push_back(word(r, 0) * bins + ring);
            if (rings_plus) ids[f.view[r]].push_back(word(r, 0) * bins + rings);
          } else {
            ids[f.view[r]].push_back(word(r, 0) * scale_bins + std::clamp(int(f.octave[r]) + 1, 0, scale_bins - 1));
          }
        for (int v = 0; v < 66; ++v) {
          std::sort(ids[v].begin(), ids[v].end());
          for (std::size_t k = 0; k < ids[v].size(); ++k)
            if (k > 0 && ids[v][k] == ids[v][k - 1]) ++counts[v].back();
            else words_out[v].push_back(ids[v][k]), counts[v].push_back(1);
        }
        return unfold::descriptor::ViewHistograms(words * bins, words_out, counts);
      };
      std::vector<unfold::descriptor::ViewHistograms> h(shapes.size());
      tbb::parallel_for(std::size_t(0), shapes.size(), [&](std::size_t i) {
        h[i] = bins > 1 ? binned(features[i])
                              : unfold::descriptor::cmbof_histograms(features[i], vocabulary, words_per_feature);
      });
      std::vector<unfold::descriptor::ViewHistograms> hm(mirror ? shapes.size() : 0);
      tbb::parallel_for(std::size_t(0), hm.size(), [&](std::size_t i) {
        hm[i] = unfold::descriptor::cmbof_histograms(mirrored[i], vocabulary, words_per_feature);
      });
      std::vector<std::vector<unfold::descriptor::ViewHistograms>> hs(spun.size());
      for (std::size_t s = 0; s < spun.size(); ++s) {
        hs[s].resize(shapes.size());
        tbb::parallel_for(std::size_t(0), shapes.size(), [&](std::size_t i) {
          hs[s][i] = unfold::descriptor::cmbof_histograms(spun[s][i], vocabulary, words_per_feature);
        });
      }
      // Weighted view distance 1 - sum_w g_w min(f(a_w), f(b_w)) / max(sum_w g_w f(a_w), sum_w g_w f(b_w))
      // with g the idf weights (or 1) and f the square root (or the identity): the plain CM-BOF view
      // distance when both are off.
      const int entries = words * bins;
      std::vector<double> weight(entries, 1.0);
      if (idf) {
        std::vector<int> holding(entries, 0);
        for (const auto& x : h)
          for (int v = 0; v < 66; ++v)
            for (int w : x.words(v)) ++holding[w];
        const double views = 66.0 * double(h.size());
        for (int w = 0; w < entries; ++w) weight[w] = std::log(views / std::max(1, holding[w]));
      }
      const auto value = [&](int count) { return sqrt_counts ? std::sqrt(double(count)) : double(count); };
      const auto weighted_distance = [&](const unfold::descriptor::ViewHistograms& a,
                                         const unfold::descriptor::ViewHistograms& b) {
        static const auto perms = unfold::descriptor::cmbof_view_permutations();
        std::array<double, 66> mass_a{}, mass_b{};
        for (int v = 0; v < 66; ++v) {
          for (std::size_t k = 0; k < a.words(v).size(); ++k) mass_a[v] += weight[a.words(v)[k]] * value(a.counts(v)[k]);
          for (std::size_t k = 0; k < b.words(v).size(); ++k) mass_b[v] += weight[b.words(v)[k]] * value(b.counts(v)[k]);
        }
        std::vector<double> cache(66 * 66, -1.0);
        double best = 2.0;
        std::array<double, 66> per_view;
        for (const auto& p : perms) {
          double sum = 0.0;
          for (int v = 0; v < 66; ++v) {
            double& d = cache[v * 66 + p[v]];
            if (d < 0.0) {
              const auto wa = a.words(v), ca = a.counts(v), wb = b.words(p[v]), cb = b.counts(p[v]);
              double common = 0.0;
              for (std::size_t x = 0, y = 0; x < wa.size() && y < wb.size();) {
                if (wa[x] == wb[y]) common += weight[wa[x]] * std::min(value(ca[x]), value(cb[y])), ++x, ++y;
                else if (wa[x] < wb[y]) ++x;
                else ++y;
              }
              const double m = std::max(mass_a[v], mass_b[p[v]]);
              d = m > 0.0 ? 1.0 - common / m : (mass_a[v] == mass_b[p[v]] ? 0.0 : 1.0);
            }
            per_view[v] = d;
            sum += d;
          }
          if (trim > 0) {
            std::nth_element(per_view.begin(), per_view.begin() + (66 - trim), per_view.end());
            sum = 0.0;
            for (int v = 0; v < 66 - trim; ++v) sum += per_view[v];
          }
          best = std::min(best, sum / (66.0 - trim));
        }
        return best;
      };
      const auto distance = [&](const unfold::descriptor::ViewHistograms& a, const unfold::descriptor::ViewHistograms& b) {
        return (idf || sqrt_counts || trim > 0) ? weighted_distance(a, b) : unfold::descriptor::cmbof_distance(a, b);
      };
      return unfold::retrieval::symmetric_pairwise_matrix(static_cast<int>(shapes.size()), [&](int i, int j) {
        double d = distance(h[i], h[j]);
        if (mirror) d = std::min(d, distance(h[i], hm[j]));
        for (const auto& set : hs)  // symmetric: either shape turned against the other as stored
          d = std::min({d, distance(set[i], h[j]), distance(h[i], set[j])});
        return d;
      });
    };
    Eigen::MatrixXf D = matrix_for_seed(seed);
    for (int k = 1; k < ensemble; ++k) D += matrix_for_seed(seed + k);
    D /= float(ensemble);
    std::vector<std::string> labels, names;
    for (const auto& r : shapes) labels.push_back(r.label), names.push_back(r.name);
    const auto e = unfold::retrieval::evaluate_retrieval(D, labels);
    if (!out_dir.empty())
      unfold::retrieval::write_benchmark_report(out_dir, D, names, labels, "cmbof_variants", nlohmann::json::object());
    std::printf("margin %.2f  fit %d  mirror %d  max %d  edge %.1f  layers %d  k %d  root %d  spins %d (%s)  upsampled %d  dense %d/%g  idf %d  sqrt %d  trim %d  seed %d  bins %d  rings %d%s/%g  supersample %d  depth-floor %g  pose %s  ensemble %d  ", sift.framing.margin,
                int(sift.framing.fit_each_view), int(mirror), sift.max_features_per_view, sift.edge_threshold,
                sift.octave_layers, words_per_feature, int(root_sift), spins, spin_axis.c_str(),
                int(sift.upsampled_octave), sift.dense_step, sift.dense_size, int(idf),
                int(sqrt_counts), trim, int(seed), scale_bins, rings, rings_plus ? "+plain" : "", ring_split, supersample,
                depth_floor, pose.c_str(), ensemble);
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

// Correspondence distortion D (Eq. 9) over random SCAPE pose pairs, as in Sec. 4.2.2 of the paper
// (average D = 0.178 over 20 random pairs). SCAPE poses share one vertex order, so the ground
// truth of a pair is the identity map.
//
// For each pair (a, b): canonical pose a is aligned rigidly onto canonical pose b (PCA hypotheses
// + ICP), every vertex of a takes its closest vertex of b, and D is the mean geodesic distance on
// the ORIGINAL pose b between the matched and the true vertex, with b's geodesic diameter = 1
// (heat geodesics, 1000 evenly strided source vertices).
//
//   scape_correspondence --list [--pairs 20 --seed 2013 --poses 71]   prints "NNN MMM" per pair
//   scape_correspondence --data DIR --canonical DIR [--label NAME] [--allow-reflections]
//                        [--pairs ... --seed ...]
// Canonical pose of pose NNN: CANONICAL/meshNNN.off; original: DATA/meshNNN.off.xz.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "unfold/align/align_rigidly.hpp"
#include "unfold/align/correspondence.hpp"
#include "unfold/common/error.hpp"
#include "unfold/geodesic/heat_geodesics.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/metrics/correspondence_measures.hpp"

namespace {

/// `count` distinct unordered pairs of distinct poses out of `poses`, from std::mt19937(seed) with
/// plain modulo (unlike std::uniform_int_distribution, the same on every standard library).
std::vector<std::pair<int, int>> random_pose_pairs(int count, unsigned seed, int poses) {
  if (static_cast<long long>(count) > static_cast<long long>(poses) * (poses - 1) / 2)
    throw unfold::Error(fmt::format("--pairs {}: {} poses have only {} distinct pairs", count, poses,
                                    static_cast<long long>(poses) * (poses - 1) / 2));
  std::mt19937 gen(seed);
  std::set<std::pair<int, int>> seen;
  std::vector<std::pair<int, int>> pairs;
  while (static_cast<int>(pairs.size()) < count) {
    const int a = static_cast<int>(gen() % static_cast<unsigned>(poses));
    const int b = static_cast<int>(gen() % static_cast<unsigned>(poses));
    if (a == b || !seen.insert({std::min(a, b), std::max(a, b)}).second) continue;
    pairs.emplace_back(a, b);
  }
  return pairs;
}

std::string pose_name(int p) { return fmt::format("mesh{:03d}", p); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"correspondence distortion D (Eq. 9) over random SCAPE pose pairs"};
  int pair_count = 20, poses = 71;
  unsigned seed = 2013;
  bool list = false;
  std::string data, canonical, label = "canonical";
  app.add_flag("--list", list, "only print the pairs, one 'NNN MMM' line each");
  app.add_option("--pairs", pair_count, "number of pairs")->check(CLI::Range(1, 1000));
  app.add_option("--seed", seed, "seed of the pair selection");
  app.add_option("--poses", poses, "number of SCAPE poses to draw from")->check(CLI::Range(2, 10000));
  app.add_option("--data", data, "directory of the original poses meshNNN.off.xz");
  app.add_option("--canonical", canonical, "directory of the canonical poses meshNNN.off");
  app.add_option("--label", label, "name of the canonical poses in the output");
  unfold::align::RigidAlignmentOptions align_options;
  app.add_flag("--allow-reflections", align_options.pca.allow_reflections,
               "also try mirror images in the alignment (MDS forms are defined up to a reflection)");
  CLI11_PARSE(app, argc, argv);
  try {
    const auto pairs = random_pose_pairs(pair_count, seed, poses);
    if (list) {
      for (const auto& [a, b] : pairs) std::printf("%03d %03d\n", a, b);
      return 0;
    }
    if (data.empty() || canonical.empty()) throw unfold::Error("--data and --canonical are required without --list");
    std::printf("%-10s %-10s %10s %12s\n", "source", "target", "D", "ICP mean");
    double sum = 0;
    for (const auto& [a, b] : pairs) {
      const auto ca = unfold::io::read_surface(canonical + "/" + pose_name(a) + ".off");
      const auto cb = unfold::io::read_surface(canonical + "/" + pose_name(b) + ".off");
      const auto ob = unfold::io::read_surface(data + "/" + pose_name(b) + ".off.xz");
      if (ca.V.rows() != ob.V.rows() || cb.V.rows() != ob.V.rows())
        throw unfold::Error(canonical + "/" + pose_name(a) + ".off", "vertex count differs from the original pose");
      const auto alignment = unfold::align::align_rigidly(ca.V, ca.F, cb.V, cb.F, align_options);
      const Eigen::VectorXi map = unfold::align::correspond_closest_points(alignment.transform.apply(ca.V), cb.V);
      const Eigen::VectorXi truth = Eigen::VectorXi::LinSpaced(ob.V.rows(), 0, static_cast<int>(ob.V.rows()) - 1);
      const unfold::geodesic::HeatGeodesics geodesics(ob.V, ob.F);
      const auto d = unfold::metrics::ground_truth_distortion(
          map, truth, [&](int s) { return geodesics.distances(s); });
      std::printf("%-10s %-10s %10.4f %12.5g\n", pose_name(a).c_str(), pose_name(b).c_str(), d.value,
                  alignment.mean_distance);
      std::fflush(stdout);
      sum += d.value;
    }
    std::printf("%s: mean D over %d pairs (seed %u) = %.4f   (paper, its canonical poses: 0.178)\n", label.c_str(),
                static_cast<int>(pairs.size()), seed, sum / pairs.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scape_correspondence: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

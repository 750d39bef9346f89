// unfold query Q --db DB: the canonical pose of Q (with the database's settings) matched against
// every indexed shape, ranked.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <numeric>

#include "cli_common.hpp"
#include "index_settings.hpp"
#include "unfold/descriptor/sift_features.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/retrieval/correspondence_cost.hpp"
#include "unfold/retrieval/database_vocabulary.hpp"
#include "unfold/retrieval/shape_matching.hpp"

namespace unfold::cli {
namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

void add_query_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("query", "rank the shapes of a database by similarity to a query shape");
  struct Args {
    std::string input, db, match = "cmbof", word_weights = "idf", report;
    int k = 10;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("input", args->input, "query surface mesh (.off .obj .ply .stl, optionally .gz/.xz)")->required();
  cmd->add_option("--db", args->db, "shape database made by `unfold index`")->required();
  cmd->add_option("--match", args->match, "cmbof (CM-BOF histograms) or corr (correspondence cost, Eq. 10)")
      ->capture_default_str()
      ->check(CLI::IsMember({"cmbof", "corr"}));
  cmd->add_option("--word-weights", args->word_weights,
                  "CM-BOF view distance: idf (words weighted by the database's inverse view frequency) or "
                  "none (every word 1, as Lian et al. 2010)")
      ->capture_default_str()
      ->check(CLI::IsMember({"idf", "none"}));
  cmd->add_option("-k", args->k, "how many shapes to list (0 = all)")->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_flag("--json", args->json, "print the ranking as JSON instead of a table");
  cmd->add_option("--report", args->report, "also write the JSON to this file");
  cmd->callback([args] {
    const auto start = Clock::now();
    const auto limit = apply_thread_limit();
    const retrieval::Matcher matcher = retrieval::matcher_from_string(args->match);
    const auto db = retrieval::ShapeDatabase::open(args->db, retrieval::ShapeDatabase::Mode::read_only);
    IndexSettings settings = stored_index_settings(db);
    descriptor::VisualVocabulary vocabulary;
    if (matcher == retrieval::Matcher::cmbof) vocabulary = retrieval::stored_vocabulary(db);
    const auto load_start = Clock::now();
    const retrieval::MatchableShapes models = retrieval::load_matchable_shapes(
        db, matcher, retrieval::word_weighting_from_string(args->word_weights));
    const double load_seconds = seconds_since(load_start);
    if (models.names.empty()) throw Error(args->db, "no successfully indexed shape to match against");

    // The query goes through exactly what the indexed shapes went through.
    const auto pose_start = Clock::now();
    const io::SurfaceMesh mesh = read_indexed_surface(args->input, settings);
    const PoseOutput pose = compute_pose(args->input, mesh, settings.pose);
    if (!pose.converged) warn(fmt::format("{}: the solver did not converge; matching its last iterate", args->input));
    const double pose_seconds = seconds_since(pose_start);

    const auto match_start = Clock::now();
    retrieval::MatchingDescriptor query;
    with_file_context(args->input, [&] {
      if (matcher == retrieval::Matcher::cmbof)
        query.histograms = descriptor::cmbof_descriptor(pose.V, mesh.F, vocabulary);
      else
        query.samples = retrieval::correspondence_samples(pose.V, mesh.F);
    });
    const std::vector<double> d = retrieval::query_distances(query, models.descriptors, matcher, models.word_weights);
    std::vector<int> order(d.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return d[a] < d[b]; });
    const double match_seconds = seconds_since(match_start);

    const std::size_t shown = args->k == 0 ? order.size() : std::min<std::size_t>(args->k, order.size());
    nlohmann::json j;
    j["query"] = args->input;
    j["db"] = args->db;
    j["match"] = args->match;
    if (matcher == retrieval::Matcher::cmbof) j["word_weights"] = args->word_weights;
    j["models"] = models.names.size();
    j["results"] = nlohmann::json::array();
    for (std::size_t r = 0; r < shown; ++r) {
      const int i = order[r];
      j["results"].push_back(
          {{"rank", r + 1}, {"name", models.names[i]}, {"class", models.labels[i]}, {"distance", d[i]}, {"source", models.sources[i]}});
    }
    j["seconds"] = {{"load_database", load_seconds},
                    {"pose", pose_seconds},
                    {"match", match_seconds},
                    {"total", seconds_since(start)}};
    if (!args->report.empty()) write_json(args->report, j);
    if (args->json) {
      std::printf("%s\n", j.dump(2).c_str());
    } else {
      std::printf("%-5s %-12s %-28s %s\n", "rank", "distance", "name", "class");
      for (const auto& row : j["results"])
        std::printf("%-5d %-12.6f %-28s %s\n", row["rank"].get<int>(), row["distance"].get<double>(),
                    row["name"].get<std::string>().c_str(), row["class"].get<std::string>().c_str());
    }
    if (!global_options().quiet)
      std::fprintf(stderr, "query: pose %.2f s, matching %zu shapes %.3f s (database load %.3f s), total %.2f s\n",
                   pose_seconds, models.names.size(), match_seconds, load_seconds, seconds_since(start));
  });
}

}  // namespace unfold::cli

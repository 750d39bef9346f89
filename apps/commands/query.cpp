// unfold query Q --db DB: the canonical pose of Q (with the database's settings) matched against
// every indexed shape, ranked.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <numeric>
#include <optional>
#include <vector>

#include "cli_common.hpp"
#include "index_settings.hpp"
#include "unfold/descriptor/sift_features.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/retrieval/correspondence_cost.hpp"
#include "unfold/retrieval/database_neighbours.hpp"
#include "unfold/retrieval/database_vocabulary.hpp"
#include "unfold/retrieval/shape_matching.hpp"
#include "unfold/common/json_text.hpp"

namespace unfold::cli {
namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

void add_query_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("query", "rank the shapes of a database by similarity to a query shape");
  struct Args {
    std::string input, db, match = "cmbof", word_weights = "idf", report;
    int k = 10;
    retrieval::SharedNeighbourOptions shared{0, 0.5};  // k = 0: off
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("input", args->input, "query surface mesh (.off .obj .ply .stl, optionally .gz/.xz)")->required();
  cmd->add_option("--db", args->db, "shape database made by `unfold index`")->required();
  add_match_options(*cmd, args->match, args->word_weights);
  add_shared_neighbour_options(*cmd, args->shared);
  cmd->add_option("-k", args->k, "how many shapes to list (0 = all)")->capture_default_str()->check(non_negative());
  cmd->add_flag("--json", args->json, "print the ranking as JSON instead of a table");
  cmd->add_option("--report", args->report, "also write the JSON to this file");
  cmd->callback([cmd, args] {
    check_match_options(*cmd, args->match, args->shared);
    const auto start = Clock::now();
    const auto limit = apply_thread_limit();
    check_output(args->report);
    check_distinct_outputs({args->report}, {args->input, args->db});
    const retrieval::Matcher matcher = retrieval::matcher_from_string(args->match);
    const bool rerank = args->shared.neighbours > 0;
    if (rerank) retrieval::check_options(args->shared);
    const auto db = retrieval::ShapeDatabase::open(args->db, retrieval::ShapeDatabase::Mode::read_only);
    // Settings, vocabulary and histograms from one committed state: an index or merge running
    // beside this query must not hand it a new vocabulary with the old histograms.
    std::optional<retrieval::ShapeDatabase::ReadSnapshot> snapshot(std::in_place, db);
    IndexSettings settings = stored_index_settings(db);
    descriptor::VisualVocabulary vocabulary;
    if (matcher == retrieval::Matcher::cmbof) vocabulary = retrieval::stored_vocabulary(db);
    const auto load_start = Clock::now();
    const retrieval::MatchableShapes models = retrieval::load_matchable_shapes(
        db, matcher, retrieval::word_weighting_from_string(args->word_weights));
    snapshot.reset();
    const double load_seconds = seconds_since(load_start);
    if (models.names.empty()) throw Error(args->db, "no successfully indexed shape to match against");

    // The query goes through exactly what the indexed shapes went through.
    const auto pose_start = Clock::now();
    const io::SurfaceMesh mesh = read_indexed_surface(args->input, settings);
    const PoseOutput pose = compute_pose(args->input, mesh, settings.pose);
    const double pose_seconds = seconds_since(pose_start);

    const auto match_start = Clock::now();
    retrieval::MatchingDescriptor query;
    with_file_context(args->input, [&] {
      if (matcher == retrieval::Matcher::cmbof)
        query.histograms = descriptor::cmbof_descriptor(pose.V, mesh.F, vocabulary);
      else
        query.samples = retrieval::correspondence_samples(pose.V, mesh.F);
    });
    const std::vector<double> matched = retrieval::query_distances(query, models.descriptors, matcher, models.word_weights);
    const double match_seconds = seconds_since(match_start);

    // The re-ranking needs every database shape's own nearest neighbours: stored by `unfold index`
    // for CM-BOF with the idf weights; otherwise (or stale, or too few) the database's distance
    // matrix is computed here.
    double neighbour_seconds = 0;
    std::vector<double> d = matched;
    if (rerank) {
      const auto neighbour_start = Clock::now();
      // The stored lists exist for CM-BOF, idf and K <= kStoredNeighbours only, and only for the
      // histograms they were computed from; the warning says which of these failed.
      std::optional<std::vector<std::vector<int>>> lists;
      std::string why;
      if (matcher != retrieval::Matcher::cmbof) {
        why = "the correspondence cost has none stored";
      } else if (args->word_weights != "idf") {
        why = "they are stored for --word-weights idf only";
      } else {
        lists = retrieval::stored_neighbour_lists(db, models);
        const std::size_t needed = std::min<std::size_t>(args->shared.neighbours, models.names.size() - 1);
        if (!lists) {
          why = "none are stored for these histograms (`unfold index` or `unfold merge` on the database stores them)";
        } else if (!lists->empty() && lists->front().size() < needed) {
          why = fmt::format("--shared-neighbours {} is more than the {} stored", args->shared.neighbours,
                            retrieval::kStoredNeighbours);
          lists.reset();
        }
      }
      if (!lists) {
        warn(fmt::format("{}: no usable stored neighbour lists: {}; matching its {} shapes pairwise", args->db, why,
                         models.names.size()));
        lists = retrieval::nearest_neighbour_lists(
            retrieval::distance_matrix(models.descriptors, matcher, models.word_weights), args->shared.neighbours + 1);
      }
      d = retrieval::shared_neighbour_distances(matched, *lists, args->shared);
      neighbour_seconds = seconds_since(neighbour_start);
    }
    std::vector<int> order(d.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return d[a] < d[b]; });

    const std::size_t shown = args->k == 0 ? order.size() : std::min<std::size_t>(args->k, order.size());
    nlohmann::json j;
    j["query"] = args->input;
    j["db"] = args->db;
    j["match"] = args->match;
    if (matcher == retrieval::Matcher::cmbof) j["word_weights"] = args->word_weights;
    if (rerank) j["shared_neighbours"] = {{"k", args->shared.neighbours}, {"weight", args->shared.weight}};
    j["models"] = models.names.size();
    j["results"] = nlohmann::json::array();
    for (std::size_t r = 0; r < shown; ++r) {
      const int i = order[r];
      j["results"].push_back(
          {{"rank", r + 1}, {"name", models.names[i]}, {"class", models.labels[i]}, {"distance", d[i]}, {"source", models.sources[i]}});
      if (rerank) j["results"].back()["matching_distance"] = matched[i];
    }
    j["seconds"] = {{"load_database", load_seconds},
                    {"pose", pose_seconds},
                    {"match", match_seconds},
                    {"shared_neighbours", neighbour_seconds},
                    {"total", seconds_since(start)}};
    if (args->json) {
      std::printf("%s\n", json_text(j, 2).c_str());
    } else {
      std::printf("%-5s %-12s %-28s %s\n", "rank", "distance", "name", "class");
      for (const auto& row : j["results"])
        std::printf("%-5d %-12.6f %-28s %s\n", row["rank"].get<int>(), row["distance"].get<double>(),
                    row["name"].get<std::string>().c_str(), row["class"].get<std::string>().c_str());
    }
    // The report only once the data is out: a failed standard output leaves none.
    flush_standard_output();
    if (!args->report.empty()) write_json(args->report, j);
    if (!global_options().quiet) {
      const std::string neighbours =
          rerank ? fmt::format(", shared-neighbour re-ranking {:.3f} s", neighbour_seconds) : std::string();
      std::fprintf(stderr, "query: pose %.2f s, matching %zu shapes %.3f s (database load %.3f s)%s, total %.2f s\n",
                   pose_seconds, models.names.size(), match_seconds, load_seconds, neighbours.c_str(),
                   seconds_since(start));
    }
  });
}

}  // namespace unfold::cli

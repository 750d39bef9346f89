// unfold benchmark --db DB --out DIR: every indexed shape queried against all others; the
// Princeton Shape Benchmark measures, the distance matrix and the precision-recall plot.
#include <fmt/format.h>

#include <filesystem>
#include <set>

#include "cli_common.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/retrieval/benchmark_report.hpp"
#include "unfold/retrieval/database_neighbours.hpp"
#include "unfold/retrieval/shape_matching.hpp"
#include "unfold/retrieval/shared_neighbours.hpp"
#include "unfold/common/json_text.hpp"

namespace unfold::cli {

void add_benchmark_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("benchmark", "retrieval benchmark of a database: NN, tiers, E, DCG, precision-recall");
  struct Args {
    std::string db, match = "cmbof", word_weights = "idf", out, name;
    int min_class_size = 2;
    retrieval::SharedNeighbourOptions shared{0, 0.5};  // k = 0: off
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("--db", args->db, "shape database made by `unfold index` (class labels required)")->required();
  add_match_options(*cmd, args->match, args->word_weights);
  cmd->add_option("--out", args->out, "output folder: distances.matrix, models.tsv, metrics.json, ranks.tsv, "
                                      "precision_recall.csv, precision_recall.png")
      ->required();
  add_shared_neighbour_options(*cmd, args->shared);
  cmd->add_option("--name", args->name, "curve name in the plot (default: the database file name)");
  cmd->add_option("--min-class-size", args->min_class_size, "classes with fewer models are not used as queries")
      ->capture_default_str()
      ->check(count_within(2, 1000000));
  cmd->add_flag("--json", args->json, "print metrics.json to stdout instead of the table");
  cmd->callback([cmd, args] {
    check_match_options(*cmd, args->match, args->shared);
    const auto limit = apply_thread_limit();
    {
      // No report file may replace the database (a folder holding it: --out .).
      std::vector<std::string> outputs;
      for (const std::string& f : retrieval::kBenchmarkReportFiles) outputs.push_back((std::filesystem::path(args->out) / f).string());
      check_distinct_outputs(outputs, {args->db});
    }
    const retrieval::Matcher matcher = retrieval::matcher_from_string(args->match);
    const auto db = retrieval::ShapeDatabase::open(args->db, retrieval::ShapeDatabase::Mode::read_only);
    const retrieval::MatchableShapes shapes = retrieval::load_matchable_shapes(
        db, matcher, retrieval::word_weighting_from_string(args->word_weights));
    if (shapes.failed > 0) warn(fmt::format("{}: {} shapes failed to index and are left out", args->db, shapes.failed));
    const int n = static_cast<int>(shapes.names.size());
    if (n < 2) throw Error(args->db, fmt::format("{} matchable shapes; a benchmark needs at least 2", n));
    int unlabelled = 0;
    for (const auto& l : shapes.labels) unlabelled += l.empty();
    if (unlabelled == n) throw Error(args->db, "no shape has a class label (index with --labels)");
    if (unlabelled > 0) warn(fmt::format("{}: {} shapes have no class label (never relevant, not queries)", args->db, unlabelled));
    // With one class every other labelled shape is relevant to every query: each metric is 100
    // whatever the matcher does, which the table does not show.
    std::set<std::string> classes(shapes.labels.begin(), shapes.labels.end());
    classes.erase("");
    if (classes.size() == 1)
      warn(fmt::format("{}: all labelled shapes are of one class ('{}'): every metric is 100 by definition", args->db,
                       *classes.begin()));
    const bool rerank = args->shared.neighbours > 0;
    if (rerank) retrieval::check_options(args->shared);
    retrieval::RetrievalOptions options;
    options.min_class_size = args->min_class_size;
    // The output folder and the queries before the matching, which takes minutes on a large
    // database (the correspondence cost: 408 s for McGill's 255 shapes).
    retrieval::check_benchmark_report(args->out, shapes.labels, options, args->db);
    const auto start = std::chrono::steady_clock::now();
    // `unfold index` stores the matrix of the default matching (CM-BOF, idf) with its neighbour
    // lists: used when it is that of exactly these histograms, else the database is matched.
    std::optional<Eigen::MatrixXf> stored;
    if (matcher == retrieval::Matcher::cmbof && args->word_weights == "idf")
      stored = retrieval::stored_distance_matrix(db, shapes);
    Eigen::MatrixXf D = stored ? std::move(*stored)
                               : retrieval::distance_matrix(shapes.descriptors, matcher, shapes.word_weights,
                                                            pair_progress("matching"));
    end_progress();
    if (stored) info(fmt::format("{}: the distance matrix stored with the neighbour lists", args->db));
    if (rerank) D = retrieval::shared_neighbour_matrix(D, args->shared);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::string curve_name = args->name.empty() ? std::filesystem::path(args->db).stem().string() : args->name;
    nlohmann::json extra = {{"failed_left_out", shapes.failed}, {"match", args->match}, {"db", args->db},
                            {"seconds_matching", seconds}, {"stored_distance_matrix", stored.has_value()}};
    if (matcher == retrieval::Matcher::cmbof) extra["word_weights"] = args->word_weights;
    if (rerank) extra["shared_neighbours"] = {{"k", args->shared.neighbours}, {"weight", args->shared.weight}};
    const auto report = retrieval::benchmark_report(args->out, D, shapes.names, shapes.labels, curve_name, extra, options);
    const nlohmann::json& metrics = report.metrics;
    const auto& a = report.evaluation.average;
    if (args->json) {
      std::printf("%s\n", json_text(metrics, 2).c_str());
    } else {
      std::printf("%-8s %6s %6s %6s %6s %6s %6s\n", "match", "models", "NN", "1-tier", "2-tier", "E", "DCG");
      std::printf("%-8s %6d %6.1f %6.1f %6.1f %6.1f %6.1f\n", args->match.c_str(), n, a.nn, a.first_tier,
                  a.second_tier, a.e_measure, a.dcg);
    }
    // The folder's files only once the data is out: a failed standard output leaves none.
    flush_standard_output();
    io::create_output_folder(args->out);
    io::write_files_atomic(report.files);
    if (!stored) info(fmt::format("{} pairs matched in {:.1f} s", std::int64_t(n) * (n - 1) / 2, seconds));
  });
}

}  // namespace unfold::cli

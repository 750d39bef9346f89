#include "unfold/retrieval/benchmark_report.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <map>

#include "unfold/common/error.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/render/plot.hpp"
#include "unfold/render/render.hpp"
#include "unfold/common/json_text.hpp"

namespace unfold::retrieval {

namespace {
Error nothing_to_measure(const std::string& source, const RetrievalOptions& options) {
  return Error(source, fmt::format("nothing to measure: no class has {} or more labelled shapes, so there is no query",
                                         options.min_class_size));
}
// A name or label as one TSV field: a tab or line break in a file name would shift the columns or
// start a new row, so they are written as \t, \n, \r, and a backslash as \\ (the escapes of
// the "linear TSV" convention; any other name is written as it is).
std::string tsv_field(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) switch (c) {
      case '\\': out += "\\\\"; break;
      case '\t': out += "\\t"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      default: out += c;
    }
  return out;
}
}  // namespace

void check_benchmark_report(const std::filesystem::path& out, const std::vector<std::string>& labels,
                            const RetrievalOptions& options, const std::string& labels_source) {
  std::map<std::string, int> class_size;
  for (const std::string& l : labels)
    if (!l.empty()) ++class_size[l];
  if (std::none_of(class_size.begin(), class_size.end(), [&](const auto& c) { return c.second >= options.min_class_size; }))
    throw nothing_to_measure(labels_source.empty() ? out.string() : labels_source, options);
  io::check_output_folder(out, kBenchmarkReportFiles);
}

BenchmarkReport benchmark_report(const std::filesystem::path& out, const Eigen::MatrixXf& D,
                                 const std::vector<std::string>& names, const std::vector<std::string>& labels,
                                 const std::string& curve_name, const nlohmann::json& extra,
                                 const RetrievalOptions& options) {
  const int n = static_cast<int>(names.size());
  if (D.rows() != n) throw Error(out.string(), "benchmark report: the names do not match the distance matrix");
  BenchmarkReport report;
  report.evaluation = evaluate_retrieval(D, labels, options);
  const RetrievalEvaluation& e = report.evaluation;
  // All-zero metrics from no query at all would read as a result.
  if (e.queries.empty()) throw nothing_to_measure(out.string(), options);
  auto& files = report.files;
  files.emplace_back(out / "distances.matrix", distance_matrix_bytes(D, (out / "distances.matrix").string()));
  std::string models = "index\tfile\tclass\n", ranks = "query\tfile\tclass\tranked_indices\n";
  for (int i = 0; i < n; ++i) {
    models += fmt::format("{}\t{}\t{}\n", i, tsv_field(names[i]), tsv_field(labels[i]));
    ranks += fmt::format("{}\t{}\t{}\t{}\n", i, tsv_field(names[i]), tsv_field(labels[i]), fmt::join(e.ranks[i], " "));
  }
  files.emplace_back(out / "models.tsv", std::move(models));
  files.emplace_back(out / "ranks.tsv", std::move(ranks));
  std::string pr = "recall,precision,queries\n";
  render::PrCurve curve;
  curve.name = curve_name;
  for (std::size_t l = 0; l < e.recall.size(); ++l) {
    pr += fmt::format("{:.2f},{:.6f},{}\n", e.recall[l], e.precision[l], e.recall_queries[l]);
    if (e.recall_queries[l] > 0) {
      curve.recall.push_back(e.recall[l]);
      curve.precision.push_back(e.precision[l]);
    }
  }
  files.emplace_back(out / "precision_recall.csv", std::move(pr));
  // Every query reaches recall 1, so the curve has points (there is a query: checked above).
  files.emplace_back(out / "precision_recall.png", render::encode_png(render::render_precision_recall_plot({curve})));
  const auto& a = e.average;
  report.metrics = {{"NN", a.nn},    {"FT", a.first_tier}, {"ST", a.second_tier},         {"E", a.e_measure},
                    {"DCG", a.dcg}, {"models", n},        {"queries", e.queries.size()}};
  for (const auto& [key, value] : extra.items()) report.metrics[key] = value;
  files.emplace_back(out / "metrics.json", json_text(report.metrics, 2) + "\n");
  return report;
}

BenchmarkReport write_benchmark_report(const std::filesystem::path& out, const Eigen::MatrixXf& D,
                                       const std::vector<std::string>& names, const std::vector<std::string>& labels,
                                       const std::string& curve_name, const nlohmann::json& extra,
                                       const RetrievalOptions& options) {
  BenchmarkReport report = benchmark_report(out, D, names, labels, curve_name, extra, options);
  io::create_output_folder(out);
  // All files in one all-or-nothing write: a failure (a full disk, a bad name) leaves the folder
  // as it was, never one run's matrix beside another run's metrics.
  io::write_files_atomic(report.files);
  return report;
}

}  // namespace unfold::retrieval

#pragma once
// The files of a retrieval benchmark run (what `unfold benchmark` writes), from any distance
// matrix: the CLI's matchers and the descriptor-only baselines in bench/ report alike.
#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "unfold/retrieval/retrieval_metrics.hpp"

namespace unfold::retrieval {

/// What benchmark_report computed: the evaluation, the metrics and the files' contents.
struct BenchmarkReport {
  RetrievalEvaluation evaluation;
  nlohmann::json metrics;
  std::vector<std::pair<std::filesystem::path, std::string>> files;  ///< path in out_dir, content
};

/// The files write_benchmark_report writes into its folder.
inline const std::vector<std::string> kBenchmarkReportFiles = {
    "distances.matrix", "models.tsv", "ranks.tsv", "precision_recall.csv", "precision_recall.png", "metrics.json"};

/// Throws what write_benchmark_report would throw for out_dir and labels (N) before computing a
/// distance matrix: Error(labels_source, "nothing to measure: ...") when no class has
/// options.min_class_size labelled shapes (labels_source: where the labels come from, e.g. the
/// database; out_dir when empty), Error(out_dir or a file in it, ...) when the folder or a file
/// in it cannot be created (io::check_output_folder). Creates nothing.
void check_benchmark_report(const std::filesystem::path& out_dir, const std::vector<std::string>& labels,
                            const RetrievalOptions& options = {}, const std::string& labels_source = {});

/// Evaluates D (N x N) against labels (N, with names N) and returns the files of out_dir without
/// writing anything: distances.matrix, models.tsv (index, file, class; a tab, line break or
/// backslash in a name or label written as \t, \n, \r, \\), ranks.tsv (the same escapes),
/// precision_recall.csv (recall,precision,queries), precision_recall.png (one curve named
/// curve_name) and metrics.json = {"NN", "FT", "ST", "E", "DCG" (percent), "models", "queries"}
/// plus the entries of `extra` (which replace standard keys of the same name). Throws unfold::Error as evaluate_retrieval, and Error(out_dir,
/// "nothing to measure: ...") when no shape is a query (no class of options.min_class_size
/// labelled shapes).
BenchmarkReport benchmark_report(const std::filesystem::path& out_dir, const Eigen::MatrixXf& D,
                                 const std::vector<std::string>& names, const std::vector<std::string>& labels,
                                 const std::string& curve_name, const nlohmann::json& extra,
                                 const RetrievalOptions& options = {});

/// benchmark_report, then out_dir created and its files written in one step
/// (io::write_files_atomic): every content goes to a temp file before the first is renamed into
/// place, so a failed write (a full disk) leaves the folder's earlier files as they were. Throws
/// as benchmark_report (before writing anything), or on a bad or failed write.
BenchmarkReport write_benchmark_report(const std::filesystem::path& out_dir, const Eigen::MatrixXf& D,
                                       const std::vector<std::string>& names, const std::vector<std::string>& labels,
                                       const std::string& curve_name, const nlohmann::json& extra,
                                       const RetrievalOptions& options = {});

}  // namespace unfold::retrieval

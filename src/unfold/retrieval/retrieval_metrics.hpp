#pragma once
// Retrieval statistics of a distance matrix against a classification, as the Princeton Shape
// Benchmark defines them (Shilane et al. 2004; its psbTable and psbPlot programs): nearest
// neighbour, first tier, second tier, E-measure, discounted cumulative gain and the average
// precision-recall curve. The query itself is excluded from its own retrieval list.
//
// Conventions, for a query q of class size C (q included), R = C - 1 relevant models, and its
// retrieval list = the other N - 1 models by increasing D(q, j), ties by increasing j:
//   nearest neighbour  G_1 (1 if the first retrieved model is in q's class, else 0);
//   first tier         (relevant in the top R) / R;
//   second tier        (relevant in the top min(2R, N-1)) / R;
//   E-measure          over the top K = min(32, N-1): P = rel/K, Rc = rel/R, E = 2/(1/P + 1/Rc),
//                      0 when no relevant model is in the top K;
//   DCG                DCG_1 = G_1, DCG_i = DCG_{i-1} + G_i / log2(i) over the whole list (i = 1..N-1),
//                      divided by the ideal value 1 + sum_{i=2..R} 1/log2(i).
// Queries: every model whose label is not empty and whose class has at least
// `min_class_size` models (default 2: a class with a single model has nothing to retrieve and is
// skipped; psbTable itself also skips classes of 2, i.e. min_class_size = 3). Models with an empty
// label (unclassified, like PSB's "miscellaneous") are never queries but stay in the lists as
// irrelevant models. Averages are micro averages (over queries), in percent.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace unfold::retrieval {

/// Averages over the queries, in percent (0..100).
struct RetrievalScores {
  double nn = 0, first_tier = 0, second_tier = 0, e_measure = 0, dcg = 0;
};

/// Scores of one query, as fractions 0..1 (nn is 0 or 1).
struct QueryScores {
  int query = 0;  ///< row of D
  double nn = 0, first_tier = 0, second_tier = 0, e_measure = 0, dcg = 0;
};

/// Which models are queries.
struct RetrievalOptions {
  int min_class_size = 2;  ///< smallest class (query included) whose models are queries, >= 2
  int e_measure_cutoff = 32;  ///< K of the E-measure, >= 1
};

/// The benchmark's scores: averaged, per query and the precision-recall curve.
struct RetrievalEvaluation {
  RetrievalScores average;                   ///< percent; all 0 when there is no query
  std::vector<QueryScores> queries;          ///< the evaluated queries, in row order
  /// ranks[i] = the N - 1 models j != i by increasing D(i, j), ties by increasing j (every row,
  /// queries or not).
  std::vector<std::vector<int>> ranks;
  /// The average precision-recall curve: recall = 0.05, 0.10, ..., 1.00 (20 values) and the mean
  /// precision (0..1) at each. psbPlot's interpolation, with the query left out as everywhere here
  /// (psbPlot's USE_QUERY setting can count it as its own first match): query q has precision
  /// p_k = k / (rank of its k-th relevant model) at recall k/R; at recall r its precision is interpolated linearly between the
  /// neighbouring p_k (x = r R - 1, p = p_floor(x) (1 - frac x) + p_floor(x)+1 frac x, indices clamped
  /// to 0..R-1); a query only enters the mean at recall levels r >= 1/R, where its curve is
  /// defined (so low recalls average over the larger classes only). A level no query reaches is 0.
  std::vector<double> recall, precision;
  /// recall_queries[l] = how many queries entered the mean at recall[l] (0: precision[l] is 0 by
  /// convention and means "no data"; a plot may leave such levels out).
  std::vector<int> recall_queries;
};

/// Evaluates D (N x N, D(i, j) = distance from query i to model j, need not be symmetric; the
/// diagonal is ignored; +-infinity allowed) against labels (N class names, "" = unclassified).
/// Throws unfold::Error("retrieval metrics", "...") when D is not square, its size differs from the
/// label count, N < 2, an off-diagonal entry is NaN, or the options are out of range.
RetrievalEvaluation evaluate_retrieval(const Eigen::MatrixXd& D, const std::vector<std::string>& labels,
                                       const RetrievalOptions& options = {});
RetrievalEvaluation evaluate_retrieval(const Eigen::MatrixXf& D, const std::vector<std::string>& labels,
                                       const RetrievalOptions& options = {});

/// Writes D (N x N) in the PSB .matrix layout: N * N little-endian float32, row-major (entry i*N+j is
/// D(i, j)), no header; atomically (io::write_file_atomic). Throws unfold::Error(path, "...") when D
/// is not square or empty, holds NaN, or the write fails.
void write_distance_matrix(const std::filesystem::path& path, const Eigen::MatrixXf& D);
/// The bytes write_distance_matrix writes (context: the name for errors).
std::string distance_matrix_bytes(const Eigen::MatrixXf& D, const std::string& context);

/// Reads such a file; N is inferred from the size (must be 4 N^2 bytes, N >= 1) or, when
/// expected_size >= 0, must equal it. Throws unfold::Error(path, "...") on an unreadable file, a size
/// that fits no (or not the expected) N, or NaN entries.
Eigen::MatrixXf read_distance_matrix(const std::filesystem::path& path, int expected_size = -1);

/// The matrix of distance_matrix_bytes' layout, from bytes (context names their origin in errors);
/// checks and throws as read_distance_matrix.
Eigen::MatrixXf distance_matrix_from_bytes(std::string_view bytes, const std::string& context, int expected_size = -1);

}  // namespace unfold::retrieval

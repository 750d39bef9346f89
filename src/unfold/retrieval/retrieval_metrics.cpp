// PSB retrieval statistics and the PSB distance matrix file format.
#include "unfold/retrieval/retrieval_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <numeric>
#include <string>

#include "unfold/common/error.hpp"
#include "unfold/io/mesh_io.hpp"

namespace unfold::retrieval {
namespace {

constexpr const char* kContext = "retrieval metrics";
constexpr int kRecallLevels = 20;

}  // namespace

RetrievalEvaluation evaluate_retrieval(const Eigen::MatrixXd& D, const std::vector<std::string>& labels,
                                       const RetrievalOptions& options) {
  const Eigen::Index N = D.rows();
  if (D.rows() != D.cols())
    throw Error(kContext, "the distance matrix is " + std::to_string(D.rows()) + " x " + std::to_string(D.cols()) +
                              ", expected N x N");
  if (static_cast<std::size_t>(N) != labels.size())
    throw Error(kContext, "the distance matrix is " + std::to_string(N) + " x " + std::to_string(N) + " but there are " +
                              std::to_string(labels.size()) + " labels");
  if (N < 2) throw Error(kContext, "need at least 2 models, got " + std::to_string(N));
  if (options.min_class_size < 2) throw Error(kContext, "min_class_size must be at least 2");
  if (options.e_measure_cutoff < 1) throw Error(kContext, "e_measure_cutoff must be at least 1");
  for (Eigen::Index j = 0; j < N; ++j)
    for (Eigen::Index i = 0; i < N; ++i)
      if (i != j && std::isnan(D(i, j)))
        throw Error(kContext, "distance (" + std::to_string(i) + ", " + std::to_string(j) + ") is NaN");

  // Classes as integers; -1 = unclassified.
  std::map<std::string, int> class_index;
  std::vector<int> cls(N, -1);
  std::vector<int> class_size;
  for (Eigen::Index i = 0; i < N; ++i) {
    if (labels[i].empty()) continue;
    auto [it, inserted] = class_index.emplace(labels[i], static_cast<int>(class_size.size()));
    if (inserted) class_size.push_back(0);
    cls[i] = it->second;
    ++class_size[it->second];
  }

  RetrievalEvaluation out;
  out.ranks.resize(N);
  out.recall.resize(kRecallLevels);
  for (int l = 0; l < kRecallLevels; ++l) out.recall[l] = (l + 1) / static_cast<double>(kRecallLevels);
  std::vector<double> precision_sum(kRecallLevels, 0.0);
  std::vector<int> precision_count(kRecallLevels, 0);

  const int n_retrieved = static_cast<int>(N) - 1;
  for (Eigen::Index q = 0; q < N; ++q) {
    std::vector<int>& list = out.ranks[q];
    list.reserve(n_retrieved);
    for (int j = 0; j < N; ++j)
      if (j != q) list.push_back(j);
    std::stable_sort(list.begin(), list.end(), [&](int a, int b) { return D(q, a) < D(q, b); });

    if (cls[q] < 0 || class_size[cls[q]] < options.min_class_size) continue;
    const int R = class_size[cls[q]] - 1;
    std::vector<char> gain(n_retrieved);
    for (int k = 0; k < n_retrieved; ++k) gain[k] = cls[list[k]] == cls[q];

    QueryScores s;
    s.query = static_cast<int>(q);
    s.nn = gain[0];
    const int second = std::min(2 * R, n_retrieved);
    const int cutoff = std::min(options.e_measure_cutoff, n_retrieved);
    int first_count = 0, second_count = 0, e_count = 0;
    double dcg = 0;
    std::vector<double> p;  // p[k-1] = k / rank of the k-th relevant model
    p.reserve(R);
    for (int k = 0; k < n_retrieved; ++k) {
      if (!gain[k]) continue;
      if (k < R) ++first_count;
      if (k < second) ++second_count;
      if (k < cutoff) ++e_count;
      dcg += k == 0 ? 1.0 : 1.0 / std::log2(static_cast<double>(k + 1));
      p.push_back((p.size() + 1) / static_cast<double>(k + 1));
    }
    double ideal = 1;
    for (int i = 2; i <= R; ++i) ideal += 1.0 / std::log2(static_cast<double>(i));
    s.first_tier = first_count / static_cast<double>(R);
    s.second_tier = second_count / static_cast<double>(R);
    if (e_count > 0) {
      const double P = e_count / static_cast<double>(cutoff), Rc = e_count / static_cast<double>(R);
      s.e_measure = 2.0 / (1.0 / P + 1.0 / Rc);
    }
    s.dcg = dcg / ideal;
    out.queries.push_back(s);

    // Precision at recall (l+1)/20, psbPlot's interpolation, only where (l+1)/20 >= 1/R.
    for (int l = 0; l < kRecallLevels; ++l) {
      const int scaled = (l + 1) * R;  // x = scaled / 20 - 1
      if (scaled < kRecallLevels) continue;
      const int x1 = (scaled - kRecallLevels) / kRecallLevels;
      const double dx = ((scaled - kRecallLevels) % kRecallLevels) / static_cast<double>(kRecallLevels);
      const int a = std::min(x1, R - 1), b = std::min(x1 + 1, R - 1);
      precision_sum[l] += p[a] * (1 - dx) + p[b] * dx;
      ++precision_count[l];
    }
  }

  out.precision.resize(kRecallLevels, 0.0);
  for (int l = 0; l < kRecallLevels; ++l)
    if (precision_count[l] > 0) out.precision[l] = precision_sum[l] / precision_count[l];
  out.recall_queries = precision_count;
  if (!out.queries.empty()) {
    RetrievalScores& a = out.average;
    for (const QueryScores& s : out.queries) {
      a.nn += s.nn;
      a.first_tier += s.first_tier;
      a.second_tier += s.second_tier;
      a.e_measure += s.e_measure;
      a.dcg += s.dcg;
    }
    const double scale = 100.0 / out.queries.size();
    a.nn *= scale;
    a.first_tier *= scale;
    a.second_tier *= scale;
    a.e_measure *= scale;
    a.dcg *= scale;
  }
  return out;
}

RetrievalEvaluation evaluate_retrieval(const Eigen::MatrixXf& D, const std::vector<std::string>& labels,
                                       const RetrievalOptions& options) {
  // float -> double is exact, so the order (and ties) are those of the float matrix.
  return evaluate_retrieval(Eigen::MatrixXd(D.cast<double>()), labels, options);
}

void write_distance_matrix(const std::filesystem::path& path, const Eigen::MatrixXf& D) {
  io::write_file_atomic(path, distance_matrix_bytes(D, path.string()));
}

std::string distance_matrix_bytes(const Eigen::MatrixXf& D, const std::string& ctx) {
  if (D.rows() != D.cols() || D.rows() == 0)
    throw Error(ctx, "cannot write a " + std::to_string(D.rows()) + " x " + std::to_string(D.cols()) +
                         " distance matrix, expected N x N with N >= 1");
  const Eigen::Index N = D.rows();
  std::string bytes(static_cast<std::size_t>(N) * N * 4, '\0');
  for (Eigen::Index i = 0; i < N; ++i)
    for (Eigen::Index j = 0; j < N; ++j) {
      const float x = D(i, j);
      if (std::isnan(x))
        throw Error(ctx, "distance (" + std::to_string(i) + ", " + std::to_string(j) + ") is NaN");
      std::uint32_t bits;
      std::memcpy(&bits, &x, 4);
      char* p = bytes.data() + 4 * (i * N + j);
      for (int b = 0; b < 4; ++b) p[b] = static_cast<char>((bits >> (8 * b)) & 0xFF);
    }
  return bytes;
}

Eigen::MatrixXf read_distance_matrix(const std::filesystem::path& path, int expected_size) {
  return distance_matrix_from_bytes(io::read_file_bytes(path), path.string(), expected_size);
}

Eigen::MatrixXf distance_matrix_from_bytes(std::string_view bytes, const std::string& ctx, int expected_size) {
  const std::size_t entries = bytes.size() / 4;
  const auto N = static_cast<std::size_t>(std::llround(std::sqrt(static_cast<double>(entries))));
  if (bytes.size() % 4 != 0 || N == 0 || N * N != entries)
    throw Error(ctx, "size " + std::to_string(bytes.size()) + " bytes is not 4 N^2 (N x N float32) for any N >= 1");
  if (expected_size >= 0 && N != static_cast<std::size_t>(expected_size))
    throw Error(ctx, "holds a " + std::to_string(N) + " x " + std::to_string(N) + " distance matrix, expected " +
                         std::to_string(expected_size) + " x " + std::to_string(expected_size));
  Eigen::MatrixXf D(N, N);
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t j = 0; j < N; ++j) {
      const char* p = bytes.data() + 4 * (i * N + j);
      std::uint32_t bits = 0;
      for (int b = 0; b < 4; ++b) bits |= static_cast<std::uint32_t>(static_cast<unsigned char>(p[b])) << (8 * b);
      float x;
      std::memcpy(&x, &bits, 4);
      if (std::isnan(x)) throw Error(ctx, "distance (" + std::to_string(i) + ", " + std::to_string(j) + ") is NaN");
      D(i, j) = x;
    }
  return D;
}

}  // namespace unfold::retrieval

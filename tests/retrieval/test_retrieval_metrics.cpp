// Tests of the PSB retrieval statistics and the distance matrix file format
// (src/unfold/retrieval/retrieval_metrics), against values computed by hand.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <limits>
#include <string>
#include <vector>

#include "test_helpers.hpp"
#include "unfold/retrieval/benchmark_report.hpp"
#include "unfold/retrieval/retrieval_metrics.hpp"

namespace fs = std::filesystem;
using unfold::testing::error_of;
using unfold::retrieval::evaluate_retrieval;
using unfold::retrieval::RetrievalOptions;

namespace {

/// D(q, lists[q][k]) = k + 1: the retrieval list of q is exactly lists[q]. Diagonal 0.
Eigen::MatrixXd matrix_from_lists(const std::vector<std::vector<int>>& lists) {
  const int n = static_cast<int>(lists.size());
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(n, n);
  for (int q = 0; q < n; ++q)
    for (std::size_t k = 0; k < lists[q].size(); ++k) D(q, lists[q][k]) = k + 1.0;
  return D;
}

}  // namespace

TEST(RetrievalMetrics, PerfectMatrixScoresHundredEverywhere) {
  // Classes of 19, 7 and 2 models, interleaved (model 5i mod 28 gets the i-th label); distance 0
  // within a class, 1 across.
  std::vector<std::string> labels(28);
  for (int i = 0; i < 28; ++i) labels[(5 * i) % 28] = i < 19 ? "big" : (i < 26 ? "seven" : "pair");
  Eigen::MatrixXd D(28, 28);
  for (int i = 0; i < 28; ++i)
    for (int j = 0; j < 28; ++j) D(i, j) = labels[i] == labels[j] ? 0.0 : 1.0;
  const auto r = evaluate_retrieval(D, labels);
  EXPECT_EQ(r.queries.size(), 28u);
  EXPECT_DOUBLE_EQ(r.average.nn, 100);
  EXPECT_DOUBLE_EQ(r.average.first_tier, 100);
  EXPECT_DOUBLE_EQ(r.average.second_tier, 100);
  EXPECT_DOUBLE_EQ(r.average.dcg, 100);
  ASSERT_EQ(r.recall.size(), 20u);
  for (int l = 0; l < 20; ++l) {
    EXPECT_NEAR(r.recall[l], 0.05 * (l + 1), 1e-12);
    if (l == 0) {  // recall 0.05 < 1/R for every class (the largest has R = 18): no data
      EXPECT_EQ(r.recall_queries[l], 0);
      EXPECT_EQ(r.precision[l], 0);
      continue;
    }
    EXPECT_EQ(r.recall_queries[l], l + 1 >= 20 ? 28 : (l + 1) * 6 >= 20 ? 26 : 19) << l;  // R = 18, 6, 1
    EXPECT_DOUBLE_EQ(r.precision[l], 1.0) << l;
  }
  // E-measure of a perfect list is not 1 (it looks at 32 results): for the class of 19,
  // P = 18/27 (N - 1 = 27 < 32), R = 1.
  ASSERT_EQ(labels[0], "big");
  EXPECT_NEAR(r.queries[0].e_measure, 2.0 / (27.0 / 18 + 1), 1e-12);
}

TEST(RetrievalMetrics, HandComputedCase) {
  // Models 0 1 2 = class A (C = 3, R = 2), 3 4 = class B (R = 1), 5 = class C (a single model:
  // not a query, but retrievable and irrelevant to everyone).
  const std::vector<std::string> labels = {"A", "A", "A", "B", "B", "C"};
  const Eigen::MatrixXd D = matrix_from_lists({
      {3, 1, 5, 2, 4},  // q0: gains 0 1 0 1 0
      {0, 2, 3, 4, 5},  // q1: gains 1 1 0 0 0
      {4, 5, 3, 0, 1},  // q2: gains 0 0 0 1 1
      {4, 0, 1, 2, 5},  // q3: gains 1 0 0 0 0
      {5, 0, 1, 2, 3},  // q4: gains 0 0 0 0 1
      {},               // q5: all distances 0 -> ties, broken by index
  });
  // By hand (N - 1 = 5 retrieved, so the E-measure looks at K = 5):
  //  q  NN  FT            ST            E                          DCG
  //  0  0   1/2 (top 2)   2/2 (top 4)   P=2/5 R=1 -> 2/(5/2+1)=4/7  (1/log2 2 + 1/log2 4)/(1+1) = 1.5/2
  //  1  1   1             1             4/7                        (1 + 1)/2 = 1
  //  2  0   0             1/2           4/7                        (1/log2 4 + 1/log2 5)/2
  //  3  1   1             1 (top 2)     P=1/5 R=1 -> 2/(5+1)=1/3    1/1 = 1
  //  4  0   0             0             1/3                        (1/log2 5)/1
  // Averages over 5 queries: NN 2/5, FT 2.5/5, ST 3.5/5, E (3*4/7 + 2/3)/5 = 10/21.
  const auto r = evaluate_retrieval(D, labels);
  ASSERT_EQ(r.queries.size(), 5u);
  const double l5 = 1 / std::log2(5.0);
  const double dcg[5] = {0.75, 1.0, (0.5 + l5) / 2, 1.0, l5};
  const double nn[5] = {0, 1, 0, 1, 0}, ft[5] = {0.5, 1, 0, 1, 0}, st[5] = {1, 1, 0.5, 1, 0};
  const double e[5] = {4.0 / 7, 4.0 / 7, 4.0 / 7, 1.0 / 3, 1.0 / 3};
  for (int q = 0; q < 5; ++q) {
    EXPECT_EQ(r.queries[q].query, q);
    EXPECT_DOUBLE_EQ(r.queries[q].nn, nn[q]) << q;
    EXPECT_DOUBLE_EQ(r.queries[q].first_tier, ft[q]) << q;
    EXPECT_DOUBLE_EQ(r.queries[q].second_tier, st[q]) << q;
    EXPECT_NEAR(r.queries[q].e_measure, e[q], 1e-12) << q;
    EXPECT_NEAR(r.queries[q].dcg, dcg[q], 1e-12) << q;
  }
  EXPECT_NEAR(r.average.nn, 40, 1e-9);
  EXPECT_NEAR(r.average.first_tier, 50, 1e-9);
  EXPECT_NEAR(r.average.second_tier, 70, 1e-9);
  EXPECT_NEAR(r.average.e_measure, 100 * 10.0 / 21, 1e-9);
  EXPECT_NEAR(r.average.dcg, 100 * (0.75 + 1 + (0.5 + l5) / 2 + 1 + l5) / 5, 1e-9);

  // Ranks: the lists as given, query excluded; ties by index.
  EXPECT_EQ(r.ranks[0], (std::vector<int>{3, 1, 5, 2, 4}));
  EXPECT_EQ(r.ranks[5], (std::vector<int>{0, 1, 2, 3, 4}));

  // Precision-recall, psbPlot style. Per query p_k = k / rank of the k-th relevant:
  //  q0 {1/2, 2/4}, q1 {1, 1}, q2 {1/4, 2/5}, q3 {1}, q4 {1/5}.
  // R = 2 queries enter from recall 1/2, R = 1 queries only at recall 1; x = r R - 1.
  //  r = 0.50 (x = 0):   (1/2 + 1 + 1/4) / 3 = 0.583333
  //  r = 0.55 (x = 0.1): (1/2 + 1 + (0.9/4 + 0.1*2/5)) / 3 = 1.765 / 3
  //  r = 0.75 (x = 0.5): (1/2 + 1 + (1/4 + 2/5)/2) / 3 = 1.825 / 3
  //  r = 1.00:           (1/2 + 1 + 2/5 + 1 + 1/5) / 5 = 0.62
  for (int l = 0; l < 9; ++l) {
    EXPECT_EQ(r.recall_queries[l], 0);
    EXPECT_EQ(r.precision[l], 0);
  }
  EXPECT_EQ(r.recall_queries[9], 3);
  EXPECT_EQ(r.recall_queries[19], 5);
  EXPECT_NEAR(r.precision[9], 1.75 / 3, 1e-12);
  EXPECT_NEAR(r.precision[10], 1.765 / 3, 1e-12);
  EXPECT_NEAR(r.precision[14], 1.825 / 3, 1e-12);
  EXPECT_NEAR(r.precision[19], 0.62, 1e-12);

  // psbTable's convention of skipping classes of 2 as well: only q0..q2 remain.
  RetrievalOptions psb;
  psb.min_class_size = 3;
  const auto r3 = evaluate_retrieval(D, labels, psb);
  ASSERT_EQ(r3.queries.size(), 3u);
  EXPECT_NEAR(r3.average.nn, 100.0 / 3, 1e-9);
  EXPECT_NEAR(r3.average.second_tier, 250.0 / 3, 1e-9);

  // A shorter E-measure cutoff: q0 top 2 = {3, 1}: P = 1/2, R = 1/2 -> E = 1/2.
  RetrievalOptions k2;
  k2.e_measure_cutoff = 2;
  EXPECT_NEAR(evaluate_retrieval(D, labels, k2).queries[0].e_measure, 0.5, 1e-12);

  // float matrix: same answer; unclassified models ("") are not queries but stay in the lists.
  const auto rf = evaluate_retrieval(Eigen::MatrixXf(D.cast<float>()), labels);
  EXPECT_DOUBLE_EQ(rf.average.dcg, r.average.dcg);
  std::vector<std::string> unlabelled = labels;
  unlabelled[5] = "";
  EXPECT_EQ(evaluate_retrieval(D, unlabelled).queries.size(), 5u);
}

TEST(RetrievalMetrics, AsymmetricMatrixUsesRows) {
  // D(0, 1) small, D(1, 0) large: query 0 finds 1 first, query 1 finds 2 first.
  Eigen::MatrixXd D(3, 3);
  D << 0, 1, 5,  //
      9, 0, 2,   //
      4, 3, 0;
  const auto r = evaluate_retrieval(D, {"A", "A", "B"});
  ASSERT_EQ(r.queries.size(), 2u);
  EXPECT_EQ(r.queries[0].nn, 1);
  EXPECT_EQ(r.queries[1].nn, 0);
  EXPECT_EQ(r.ranks[1], (std::vector<int>{2, 0}));
}

TEST(RetrievalMetrics, BadInputThrows) {
  const Eigen::MatrixXd D = Eigen::MatrixXd::Ones(3, 3);
  EXPECT_EQ(error_of([&] { evaluate_retrieval(D, {"A", "B"}); }),
            "retrieval metrics: the distance matrix is 3 x 3 but there are 2 labels");
  EXPECT_NE(error_of([&] { evaluate_retrieval(Eigen::MatrixXd(Eigen::MatrixXd::Ones(3, 2)), {"A", "B", "C"}); }).find("expected N x N"),
            std::string::npos);
  Eigen::MatrixXd nan = D;
  nan(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(error_of([&] { evaluate_retrieval(nan, {"A", "A", "B"}); }), "retrieval metrics: distance (1, 2) is NaN");
  nan(1, 2) = 1;
  nan(1, 1) = std::numeric_limits<double>::quiet_NaN();  // the diagonal is ignored
  EXPECT_NO_THROW(evaluate_retrieval(nan, {"A", "A", "B"}));
  EXPECT_NE(error_of([&] { evaluate_retrieval(Eigen::MatrixXd(Eigen::MatrixXd::Ones(1, 1)), {"A"}); }).find("at least 2"),
            std::string::npos);
  // No query at all (only singletons): zeros, no error.
  const auto r = evaluate_retrieval(D, {"A", "B", "C"});
  EXPECT_TRUE(r.queries.empty());
  EXPECT_EQ(r.average.nn, 0);
}

TEST(RetrievalMetrics, DistanceMatrixFileRoundTrip) {
  const fs::path dir = fs::temp_directory_path() / ("unfold_retrieval_metrics_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Eigen::MatrixXf D(3, 3);
  D << 0, 1.5f, std::numeric_limits<float>::infinity(),  //
      2, -0.0f, 1e-40f,                                  //
      3.25f, 7, 0;
  const fs::path file = dir / "m.matrix";
  unfold::retrieval::write_distance_matrix(file, D);
  ASSERT_EQ(fs::file_size(file), 36u);
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  // Entry 1 is D(0, 1) = 1.5f = 0x3FC00000, little endian; entry 3 is D(1, 0) = 2 = 0x40000000.
  EXPECT_EQ(bytes.substr(4, 4), std::string("\x00\x00\xc0\x3f", 4));
  EXPECT_EQ(bytes.substr(12, 4), std::string("\x00\x00\x00\x40", 4));
  const Eigen::MatrixXf back = unfold::retrieval::read_distance_matrix(file);
  ASSERT_EQ(back.rows(), 3);
  EXPECT_EQ(std::memcmp(back.data(), D.data(), 36), 0);  // bit-exact (-0, denormal, inf)
  EXPECT_NO_THROW(unfold::retrieval::read_distance_matrix(file, 3));
  EXPECT_EQ(error_of([&] { unfold::retrieval::read_distance_matrix(file, 4); }),
            file.string() + ": holds a 3 x 3 distance matrix, expected 4 x 4");

  std::ofstream(dir / "bad.matrix", std::ios::binary) << std::string(20, 'x');
  EXPECT_EQ(error_of([&] { unfold::retrieval::read_distance_matrix(dir / "bad.matrix"); }),
            (dir / "bad.matrix").string() + ": size 20 bytes is not 4 N^2 (N x N float32) for any N >= 1");
  EXPECT_NE(error_of([&] { unfold::retrieval::read_distance_matrix(dir / "missing.matrix"); }).find("missing.matrix"),
            std::string::npos);
  EXPECT_NE(error_of([&] { unfold::retrieval::write_distance_matrix(dir / "x.matrix", Eigen::MatrixXf(2, 3)); })
                .find("expected N x N"),
            std::string::npos);
  fs::remove_all(dir);
}

// `unfold benchmark` checks its folder and its queries before the matching (minutes on a large
// database), not after; the check creates nothing.
TEST(RetrievalMetrics, BenchmarkReportIsCheckedBeforeTheMatching) {
  using unfold::retrieval::check_benchmark_report;
  const fs::path dir = fs::temp_directory_path() / ("unfold_benchmark_check_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::vector<std::string> labels = {"a", "a", "b", ""};
  EXPECT_NO_THROW(check_benchmark_report(dir / "new" / "deeper", labels));
  EXPECT_FALSE(fs::exists(dir / "new"));
  EXPECT_NO_THROW(check_benchmark_report(dir, labels));  // an existing folder
  std::ofstream(dir / "file") << "x";
  EXPECT_EQ(error_of([&] { check_benchmark_report(dir / "file", labels); }),
            (dir / "file").string() + ": cannot create folder (a file of that name is in the way)");
  EXPECT_EQ(error_of([&] { check_benchmark_report(dir / "file" / "sub", labels); }),
            (dir / "file" / "sub").string() + ": cannot create folder (" + (dir / "file").string() + " is not a folder)");
  EXPECT_EQ(error_of([&] { check_benchmark_report("/proc/unfold-bench/x", labels); }).find("/proc/unfold-bench/x: cannot create folder ("),
            0u);
  fs::create_symlink(dir / "nowhere", dir / "dangling");
  EXPECT_EQ(error_of([&] { check_benchmark_report(dir / "dangling", labels); }),
            (dir / "dangling").string() + ": cannot create folder (a broken symbolic link of that name is in the way)");
  fs::remove(dir / "dangling");
  unfold::retrieval::RetrievalOptions three;
  three.min_class_size = 3;
  EXPECT_EQ(error_of([&] { check_benchmark_report(dir / "new", labels, three); }),
            (dir / "new").string() + ": nothing to measure: no class has 3 or more labelled shapes, so there is no query");
  fs::create_directories(dir / "taken" / "metrics.json");  // a file's name taken by a folder
  EXPECT_NE(error_of([&] { check_benchmark_report(dir / "taken", labels); }).find("metrics.json: cannot create file (it is a directory)"),
            std::string::npos);
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir)) left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"file", "taken"}));
  fs::remove_all(dir);
}

// File names may hold tabs and line breaks; the TSV files escape them, so each model stays one
// row of three columns.
TEST(RetrievalMetrics, BenchmarkReportEscapesTabsAndLineBreaksInNames) {
  const fs::path dir = fs::temp_directory_path() / ("unfold_benchmark_tsv_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::vector<std::vector<int>> lists = {{1, 2, 3}, {0, 2, 3}, {3, 0, 1}, {2, 0, 1}};
  const Eigen::MatrixXf D = matrix_from_lists(lists).cast<float>();
  const std::vector<std::string> names = {"a\t0.off", "a\n1.off", "b\\0.off", "b1\r.off"}, labels = {"a", "a", "b\tx", "b\tx"};
  unfold::retrieval::write_benchmark_report(dir, D, names, labels, "test", {});
  std::ifstream in(dir / "models.tsv");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "index\tfile\tclass\n0\ta\\t0.off\ta\n1\ta\\n1.off\ta\n2\tb\\\\0.off\tb\\tx\n3\tb1\\r.off\tb\\tx\n");
  std::ifstream ranks(dir / "ranks.tsv");
  std::string line;
  int rows = 0;
  while (std::getline(ranks, line)) {
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), '\t'), 3) << line;
  }
  EXPECT_EQ(rows, 5);
  fs::remove_all(dir);
}

// A write that fails partway (here: a file-size limit that only the largest file exceeds, as a
// full disk would) leaves no report file behind: they were written one after another, so the
// files before the failing one stayed, from this run, beside none of the rest.
TEST(RetrievalMetrics, BenchmarkReportIsWrittenAllOrNothing) {
  const fs::path dir = fs::temp_directory_path() / ("unfold_benchmark_all_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::vector<std::vector<int>> lists = {{1, 2, 3}, {0, 2, 3}, {3, 0, 1}, {2, 0, 1}};
  const Eigen::MatrixXf D = matrix_from_lists(lists).cast<float>();
  const std::vector<std::string> names = {"a0", "a1", "b0", "b1"}, labels = {"a", "a", "b", "b"};
  unfold::retrieval::write_benchmark_report(dir / "full", D, names, labels, "test", {});
  std::uintmax_t largest = 0, others = 0;
  std::string largest_name;
  for (const std::string& f : unfold::retrieval::kBenchmarkReportFiles) {
    const std::uintmax_t size = fs::file_size(dir / "full" / f);
    if (size > largest) {
      others = std::max(others, largest);
      largest = size;
      largest_name = f;
    } else {
      others = std::max(others, size);
    }
  }
  ASSERT_NE(largest_name, unfold::retrieval::kBenchmarkReportFiles.front()) << "the first file must not fail";
  ASSERT_LT(others, largest);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::signal(SIGXFSZ, SIG_IGN);  // a write past the limit fails with EFBIG instead
    const rlimit limit{static_cast<rlim_t>(largest - 1), static_cast<rlim_t>(largest - 1)};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    try {
      unfold::retrieval::write_benchmark_report(dir / "partial", D, names, labels, "test", {});
      ::_exit(2);  // it should have failed
    } catch (const std::exception&) {
      ::_exit(0);
    }
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the write did not fail at the limit";
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir / "partial")) left.push_back(e.path().filename().string());
  EXPECT_TRUE(left.empty()) << left.size() << " files left, the first " << left.front();
  fs::remove_all(dir);
}

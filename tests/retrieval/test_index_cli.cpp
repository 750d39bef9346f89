// unfold index / merge / query / benchmark end to end on generated shapes: a run killed midway
// (SIGKILL) and resumed gives the same database as one clean run; shards merge to the same
// content; queries find their own class; bad uses fail with one line.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "test_helpers.hpp"
#include "unfold/common/error.hpp"
#include "unfold/energy/unfolding_problem.hpp"
#include "unfold/example/articulated_shape.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/retrieval/database_neighbours.hpp"
#include "unfold/retrieval/database_vocabulary.hpp"
#include "unfold/retrieval/shape_database.hpp"

namespace {

namespace fs = std::filesystem;
using unfold::retrieval::Columns;
using unfold::retrieval::ShapeDatabase;
using unfold::retrieval::ShapeRecord;
using unfold::testing::run_command;

const std::string cli = UNFOLD_CLI_PATH;

/// Two classes of generated shapes: humanoids (in three poses) and bumpy ellipsoid "pebbles".
struct Collection {
  fs::path dir;
  std::vector<std::string> files;
  std::string labels;
};

Collection make_collection(const std::string& name) {
  Collection c;
  c.dir = fs::temp_directory_path() / ("unfold-index-test-" + name + "-" + std::to_string(getpid()));
  fs::remove_all(c.dir);
  fs::create_directories(c.dir);
  std::ofstream labels(c.dir / "labels.tsv");
  for (int pose = 1; pose <= 3; ++pose) {
    unfold::example::ArticulatedShapeOptions o;
    o.target_vertices = 250;
    o.pose_seed = pose;
    Eigen::MatrixXd V;
    Eigen::MatrixXi F;
    unfold::example::articulated_shape(o, V, F);
    const fs::path f = c.dir / ("human" + std::to_string(pose) + ".off");
    unfold::io::write_surface(f, V, F);
    c.files.push_back(f.string());
    labels << "human" << pose << ".off\thuman\n";
  }
  for (int k = 1; k <= 3; ++k) {
    Eigen::MatrixXd V;
    Eigen::MatrixXi F;
    unfold::testing::unit_icosphere(2, V, F);
    for (Eigen::Index i = 0; i < V.rows(); ++i) {
      const double x = V(i, 0), y = V(i, 1), z = V(i, 2);
      V.row(i) = Eigen::RowVector3d(1.6 * x, (0.9 + 0.05 * k) * y, 0.6 * z) * (1 + 0.08 * std::sin(3 * x + k * y));
    }
    const fs::path f = c.dir / ("pebble" + std::to_string(k) + ".off");
    unfold::io::write_surface(f, V, F);
    c.files.push_back(f.string());
    labels << "pebble" << k << ".off\tpebble\n";
  }
  c.labels = (c.dir / "labels.tsv").string();
  return c;
}

std::string index_command(const Collection& c, const fs::path& db, const std::string& extra = "") {
  std::string cmd = cli + " -q --threads 1 index";
  for (const auto& f : c.files) cmd += " " + f;
  return cmd + " --db " + db.string() + " --labels " + c.labels + " --words 12 -j 1 " + extra;
}

/// Everything but the timings must agree.
void expect_same_content(const fs::path& a_path, const fs::path& b_path) {
  const ShapeDatabase a = ShapeDatabase::open(a_path, ShapeDatabase::Mode::read_only);
  const ShapeDatabase b = ShapeDatabase::open(b_path, ShapeDatabase::Mode::read_only);
  const auto ra = a.shapes(Columns::all), rb = b.shapes(Columns::all);
  ASSERT_EQ(ra.size(), rb.size());
  for (std::size_t i = 0; i < ra.size(); ++i) {
    SCOPED_TRACE(ra[i].name);
    EXPECT_EQ(ra[i].name, rb[i].name);
    EXPECT_EQ(ra[i].content_hash, rb[i].content_hash);
    EXPECT_EQ(ra[i].settings, rb[i].settings);
    EXPECT_EQ(ra[i].label, rb[i].label);
    EXPECT_EQ(ra[i].ok, rb[i].ok);
    EXPECT_TRUE(ra[i].ok) << ra[i].error;
    EXPECT_EQ(ra[i].V, rb[i].V);
    EXPECT_EQ(ra[i].F, rb[i].F);
    EXPECT_EQ(ra[i].features, rb[i].features);
    EXPECT_EQ(ra[i].histograms, rb[i].histograms);
  }
  EXPECT_EQ(a.meta(unfold::retrieval::kVocabularyMetaKey), b.meta(unfold::retrieval::kVocabularyMetaKey));
  EXPECT_TRUE(a.meta(unfold::retrieval::kNeighbourListsMetaKey));
  EXPECT_EQ(a.meta(unfold::retrieval::kNeighbourListsMetaKey), b.meta(unfold::retrieval::kNeighbourListsMetaKey));
  EXPECT_EQ(a.integrity_check(), "ok");
  EXPECT_EQ(b.integrity_check(), "ok");
}

std::size_t shapes_in(const fs::path& db) {
  try {
    return ShapeDatabase::open(db, ShapeDatabase::Mode::read_only).size();
  } catch (const unfold::Error&) {
    return 0;  // not created yet
  }
}

struct InterruptedRun {
  pid_t pid = 0;    // the indexer's (the shell execs it)
  int status = 0;   // its wait status
};

/// Runs the shell command `index` (an `unfold index` into db), sends it `signal` once `shapes`
/// shapes are committed (or after 120 s), and waits for it.
InterruptedRun interrupt_index_run(const std::string& index, const fs::path& db, std::size_t shapes, int signal) {
  InterruptedRun run;
  run.pid = fork();
  if (run.pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + index).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  if (run.pid < 0) return run;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (shapes_in(db) < shapes && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  kill(run.pid, signal);
  waitpid(run.pid, &run.status, 0);
  return run;
}

TEST(IndexCli, KilledAndResumedRunEqualsACleanRun) {
  const Collection c = make_collection("kill");
  const fs::path clean = c.dir / "clean.db", killed = c.dir / "killed.db";
  int status = 0;
  const std::string out = run_command(index_command(c, clean), status);
  ASSERT_EQ(status, 0) << out;

  // Start the same run, SIGKILL it once two shapes are committed, then run it again.
  const InterruptedRun run = interrupt_index_run(index_command(c, killed), killed, 2, SIGKILL);
  ASSERT_GT(run.pid, 0);
  ASSERT_TRUE(WIFSIGNALED(run.status)) << "the indexer finished before it could be killed";
  const std::size_t before = shapes_in(killed);
  EXPECT_GE(before, 2u);
  EXPECT_LT(before, c.files.size());

  const std::string resumed = run_command(index_command(c, killed, "--report " + (c.dir / "resume.json").string()), status);
  ASSERT_EQ(status, 0) << resumed;
  std::ifstream report(c.dir / "resume.json");
  const std::string text((std::istreambuf_iterator<char>(report)), {});
  EXPECT_NE(text.find("\"skipped\": " + std::to_string(before)), std::string::npos) << text;
  expect_same_content(clean, killed);

  // A third run has nothing left to do.
  const std::string again = run_command(index_command(c, killed, "--report " + (c.dir / "again.json").string()), status);
  ASSERT_EQ(status, 0) << again;
  std::ifstream again_report(c.dir / "again.json");
  const std::string again_text((std::istreambuf_iterator<char>(again_report)), {});
  EXPECT_NE(again_text.find("\"skipped\": 6"), std::string::npos) << again_text;

  // Shards merged give the same database.
  const fs::path s1 = c.dir / "s1.db", s2 = c.dir / "s2.db", merged = c.dir / "merged.db";
  // A shard trains no vocabulary, so it takes no --words (merge does).
  auto shard_command = [&](const fs::path& db, const std::string& shard) {
    std::string cmd = index_command(c, db, "--shard " + shard);
    return cmd.erase(cmd.find(" --words 12"), 11);
  };
  ASSERT_EQ((run_command(shard_command(s1, "1/2"), status), status), 0);
  ASSERT_EQ((run_command(shard_command(s2, "2/2"), status), status), 0);
  EXPECT_EQ(shapes_in(s1), 3u);
  const std::string m = run_command(cli + " -q --threads 1 merge " + s1.string() + " " + s2.string() + " --db " +
                                        merged.string() + " --words 12",
                                    status);
  ASSERT_EQ(status, 0) << m;
  expect_same_content(clean, merged);
  // Inputs are all opened before the output is created: a bad one leaves no database behind.
  const fs::path not_db = c.dir / "not_a.db", half = c.dir / "half.db";
  std::ofstream(not_db) << "not a database";
  const std::string bad_merge =
      run_command(cli + " -q merge " + s1.string() + " " + not_db.string() + " --db " + half.string(), status);
  EXPECT_EQ(status, 1) << bad_merge;
  EXPECT_NE(bad_merge.find(not_db.string() + ": not an SQLite database"), std::string::npos) << bad_merge;
  EXPECT_FALSE(fs::exists(half));
  // So does a vocabulary that cannot be trained (more words than descriptors) after the merge.
  const std::string bad_words =
      run_command(cli + " -q merge " + s1.string() + " --db " + half.string() + " --words 100000", status);
  EXPECT_EQ(status, 1) << bad_words;
  EXPECT_NE(bad_words.find("training descriptors for 100000 words"), std::string::npos) << bad_words;
  EXPECT_FALSE(fs::exists(half));
  // So does an index run with an input that cannot be read.
  const std::string bad_index =
      run_command(cli + " -q index " + (c.dir / "missing.off").string() + " --db " + half.string(), status);
  EXPECT_EQ(status, 1) << bad_index;
  EXPECT_NE(bad_index.find("missing.off: cannot open file (no such file or directory)"), std::string::npos) << bad_index;
  EXPECT_FALSE(fs::exists(half));

  // Retrieval on the clean database: every shape's nearest neighbour is of its class.
  const std::string bench = run_command(cli + " -q benchmark --db " + clean.string() + " --out " +
                                            (c.dir / "bench").string() + " --json",
                                        status, false);
  ASSERT_EQ(status, 0) << bench;
  EXPECT_NE(bench.find("\"NN\": 100.0"), std::string::npos) << bench;
  for (const char* f : {"distances.matrix", "models.tsv", "ranks.tsv", "metrics.json", "precision_recall.csv",
                        "precision_recall.png"})
    EXPECT_TRUE(fs::exists(c.dir / "bench" / f)) << f;
  EXPECT_EQ(fs::file_size(c.dir / "bench" / "distances.matrix"), 6u * 6u * 4u);
  EXPECT_NE(bench.find("\"word_weights\": \"idf\""), std::string::npos) << bench;
  // That matrix was the one index stored with the neighbour lists; matched again (the stored one
  // made unusable on a copy) it is the same to the bit.
  EXPECT_NE(bench.find("\"stored_distance_matrix\": true"), std::string::npos) << bench;
  const fs::path copy = c.dir / "copy.db";
  fs::copy_file(clean, copy);
  ShapeDatabase::open(copy, ShapeDatabase::Mode::read_write_create)
      .set_meta(unfold::retrieval::kDistanceMatrixMetaKey, "stale\n");
  const std::string again_bench = run_command(cli + " -q benchmark --db " + copy.string() + " --out " +
                                                  (c.dir / "bench-again").string() + " --json",
                                              status, false);
  ASSERT_EQ(status, 0) << again_bench;
  EXPECT_NE(again_bench.find("\"stored_distance_matrix\": false"), std::string::npos) << again_bench;
  EXPECT_EQ(unfold::io::read_file_bytes(c.dir / "bench-again" / "distances.matrix"),
            unfold::io::read_file_bytes(c.dir / "bench" / "distances.matrix"));
  // Lian et al.'s unweighted view distance ranks these shapes as well.
  const std::string plain = run_command(cli + " -q benchmark --db " + clean.string() + " --word-weights none --out " +
                                            (c.dir / "bench-plain").string() + " --json",
                                        status, false);
  ASSERT_EQ(status, 0) << plain;
  EXPECT_NE(plain.find("\"NN\": 100.0"), std::string::npos) << plain;
  EXPECT_NE(plain.find("\"word_weights\": \"none\""), std::string::npos) << plain;
  // The correspondence cost of Eq. 10 (Table II's matcher) from the same stored poses.
  const std::string corr = run_command(cli + " -q benchmark --db " + clean.string() + " --match corr --out " +
                                           (c.dir / "bench-corr").string() + " --json",
                                       status, false);
  ASSERT_EQ(status, 0) << corr;
  const nlohmann::json cj = nlohmann::json::parse(corr);
  EXPECT_EQ(cj.at("match"), "corr") << corr;
  EXPECT_EQ(cj.at("NN"), 100.0) << corr;
  EXPECT_EQ(cj.at("queries"), 6) << corr;
  EXPECT_EQ(fs::file_size(c.dir / "bench-corr" / "distances.matrix"), 6u * 6u * 4u);
  const std::string qc =
      run_command(cli + " -q query " + c.files[1] + " --db " + clean.string() + " -k 2 --match corr --json", status, false);
  ASSERT_EQ(status, 0) << qc;
  const nlohmann::json qcj = nlohmann::json::parse(qc);
  EXPECT_EQ(qcj.at("match"), "corr") << qc;
  ASSERT_EQ(qcj.at("results").size(), 2u) << qc;
  // The query is in the database: itself first at distance ~0, then another human.
  EXPECT_EQ(qcj["results"][0].at("name"), "human2.off") << qc;
  EXPECT_LT(qcj["results"][0].at("distance").get<double>(), 1e-9) << qc;
  EXPECT_EQ(qcj["results"][1].at("class"), "human") << qc;
  EXPECT_GT(qcj["results"][1].at("distance").get<double>(), 1e-6) << qc;
  // Shared-neighbour re-ranking (k = 1 among 6 shapes of 2 classes) keeps the nearest neighbours
  // and records itself.
  const std::string shared = run_command(cli + " -q benchmark --db " + clean.string() + " --shared-neighbours 1 --out " +
                                             (c.dir / "bench-shared").string() + " --json",
                                         status, false);
  ASSERT_EQ(status, 0) << shared;
  EXPECT_NE(shared.find("\"NN\": 100.0"), std::string::npos) << shared;
  EXPECT_NE(shared.find("\"shared_neighbours\""), std::string::npos) << shared;
  // Classes of 3 and --min-class-size 4: no query, so an error and no files, not zeros.
  const fs::path none_out = c.dir / "bench-none";
  const std::string none = run_command(cli + " -q benchmark --db " + clean.string() + " --min-class-size 4 --out " +
                                           none_out.string(), status);
  EXPECT_EQ(status, 1) << none;
  EXPECT_NE(none.find("nothing to measure"), std::string::npos) << none;
  EXPECT_FALSE(fs::exists(none_out));

  const std::string q = run_command(cli + " -q query " + c.files[1] + " --db " + clean.string() + " -k 3", status, false);
  ASSERT_EQ(status, 0) << q;
  // The query is itself in the database: its own entry comes first, at distance ~0.
  EXPECT_NE(q.find("1     0.0"), std::string::npos) << q;
  EXPECT_NE(q.find("human2.off"), std::string::npos) << q;
  const std::string qj = run_command(cli + " -q query " + c.files[1] + " --db " + clean.string() +
                                         " -k 1 --word-weights none --json",
                                     status, false);
  ASSERT_EQ(status, 0) << qj;
  EXPECT_NE(qj.find("\"word_weights\": \"none\""), std::string::npos) << qj;
  EXPECT_NE(qj.find("human2.off"), std::string::npos) << qj;
  // Re-ranked: the query's own entry still first (its distance ~0 only shrinks), the matching distance
  // reported beside the re-ranked one.
  const std::string qs = run_command(cli + " -q query " + c.files[1] + " --db " + clean.string() +
                                         " -k 2 --shared-neighbours 2 --json",
                                     status, false);
  ASSERT_EQ(status, 0) << qs;
  const nlohmann::json js = nlohmann::json::parse(qs);
  ASSERT_EQ(js["results"].size(), 2u) << qs;
  EXPECT_EQ(js["results"][0]["name"], "human2.off") << qs;
  EXPECT_LT(js["results"][0]["distance"].get<double>(), 1e-6) << qs;
  EXPECT_LE(js["results"][1]["distance"].get<double>(), js["results"][1]["matching_distance"].get<double>()) << qs;
  EXPECT_EQ(js["shared_neighbours"]["k"], 2) << qs;
  // The lists stored by `unfold index` are used (no warning) and give the ranking that matching
  // the database pairwise gives (a copy whose lists are unreadable: the warning, then pairwise).
  const fs::path unlisted = c.dir / "unlisted.db";
  fs::copy_file(clean, unlisted);
  ShapeDatabase::open(unlisted, ShapeDatabase::Mode::read_write_create)
      .set_meta(unfold::retrieval::kNeighbourListsMetaKey, "[1, 2]");
  const fs::path ru = c.dir / "unlisted.json", ra = c.dir / "listed.json";
  const std::string qu = run_command(cli + " query " + c.files[1] + " --db " + unlisted.string() +
                                         " -k 0 --shared-neighbours 2 --report " + ru.string(),
                                     status);
  ASSERT_EQ(status, 0) << qu;
  EXPECT_NE(qu.find("no usable stored neighbour lists: none are stored for these histograms"), std::string::npos) << qu;
  const std::string qa = run_command(cli + " query " + c.files[1] + " --db " + clean.string() +
                                         " -k 0 --shared-neighbours 2 --report " + ra.string(),
                                     status);
  ASSERT_EQ(status, 0) << qa;
  EXPECT_EQ(qa.find("no usable stored neighbour lists"), std::string::npos) << qa;
  // The warning says why the stored lists do not serve.
  const std::string qn = run_command(cli + " query " + c.files[1] + " --db " + clean.string() +
                                         " -k 1 --shared-neighbours 2 --word-weights none",
                                     status);
  ASSERT_EQ(status, 0) << qn;
  EXPECT_NE(qn.find("no usable stored neighbour lists: they are stored for --word-weights idf only"), std::string::npos)
      << qn;
  // A re-index repairs the unreadable lists.
  ASSERT_EQ((run_command(index_command(c, unlisted), status), status), 0);
  EXPECT_EQ(ShapeDatabase::open(unlisted, ShapeDatabase::Mode::read_only).meta(unfold::retrieval::kNeighbourListsMetaKey),
            ShapeDatabase::open(clean, ShapeDatabase::Mode::read_only).meta(unfold::retrieval::kNeighbourListsMetaKey));
  std::ifstream fu(ru), fa(ra);
  const nlohmann::json ju = nlohmann::json::parse(fu), ja = nlohmann::json::parse(fa);
  ASSERT_EQ(ju["results"].size(), 6u);
  for (std::size_t r = 0; r < 6; ++r) {
    EXPECT_EQ(ju["results"][r]["name"], ja["results"][r]["name"]) << r;
    EXPECT_DOUBLE_EQ(ju["results"][r]["distance"].get<double>(), ja["results"][r]["distance"].get<double>()) << r;
  }
  fs::remove_all(c.dir);
}

// A new descriptor version keeps the stored canonical poses: `unfold index` computes only the
// features again (no shape is posed) and the database ends as a clean run's, also when an earlier
// refresh was interrupted (settings already new, some rows still old).
TEST(IndexCli, NewDescriptorKeepsTheStoredPoses) {
  const Collection c = make_collection("descriptor");
  const fs::path clean = c.dir / "clean.db";
  int status = 0;
  const std::string out = run_command(index_command(c, clean), status);
  ASSERT_EQ(status, 0) << out;
  for (const bool interrupted : {false, true}) {
    SCOPED_TRACE(interrupted ? "interrupted refresh" : "old database");
    const fs::path old_db = c.dir / (interrupted ? "interrupted.db" : "old.db");
    fs::copy_file(clean, old_db, fs::copy_options::overwrite_existing);
    {
      ShapeDatabase d = ShapeDatabase::open(old_db, ShapeDatabase::Mode::read_write_create);
      nlohmann::json settings = nlohmann::json::parse(*d.meta("index_settings"));
      settings["descriptor"] = "cmbof-0: an older descriptor";
      if (!interrupted) d.set_meta("index_settings", settings.dump());
      int k = 0;
      for (ShapeRecord r : d.shapes(Columns::all)) {
        if (interrupted && k++ % 2 == 0) continue;  // already described again
        r.settings = settings.dump();
        r.features = "stale";
        r.histograms.clear();
        d.put(r);
      }
    }
    const fs::path report = c.dir / (old_db.stem().string() + ".json");
    const std::string again = run_command(index_command(c, old_db, "--report " + report.string()), status);
    ASSERT_EQ(status, 0) << again;
    const nlohmann::json j = nlohmann::json::parse(std::ifstream(report));
    EXPECT_EQ(j.at("indexed"), 0) << j.dump();  // no shape was posed again
    EXPECT_EQ(j.at("described_again"), interrupted ? 3 : 6) << j.dump();
    EXPECT_EQ(j.at("skipped"), interrupted ? 3 : 0) << j.dump();
    expect_same_content(clean, old_db);
    EXPECT_EQ(ShapeDatabase::open(old_db, ShapeDatabase::Mode::read_only).meta("index_settings"),
              ShapeDatabase::open(clean, ShapeDatabase::Mode::read_only).meta("index_settings"));
  }
  fs::remove_all(c.dir);
}

// A merge checks every input before it merges any: an input of other settings, or the output
// itself, named after good inputs used to fail only after those were merged into an existing
// output, whose vocabulary then did not describe them.
TEST(IndexCli, RefusedMergeLeavesTheOutputAsItWas) {
  const Collection c = make_collection("merge-refused");
  const fs::path a = c.dir / "a.db", b = c.dir / "b.db", other = c.dir / "other.db", fresh = c.dir / "fresh.db";
  int status = 0;
  // Whole databases (a shard has no vocabulary): a of the first three shapes, b and other of the rest.
  const auto index = [&](const fs::path& db, std::size_t first, const std::string& extra) {
    std::string cmd = cli + " -q --threads 1 index";
    for (std::size_t i = first; i < first + 3; ++i) cmd += " " + c.files[i];
    return run_command(cmd + " --db " + db.string() + " --labels " + c.labels + " --words 12 -j 1 --method input " + extra,
                       status);
  };
  ASSERT_EQ((index(a, 0, ""), status), 0);
  ASSERT_EQ((index(b, 3, ""), status), 0);
  ASSERT_EQ((index(other, 3, "--simplify 100"), status), 0);
  const auto vocabulary = [](const fs::path& db) {
    return ShapeDatabase::open(db, ShapeDatabase::Mode::read_only).meta(unfold::retrieval::kVocabularyMetaKey);
  };
  const auto before = vocabulary(a);
  ASSERT_TRUE(before.has_value());
  ASSERT_EQ(shapes_in(a), 3u);

  std::string out = run_command(cli + " -q merge " + b.string() + " " + other.string() + " --db " + a.string(), status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_NE(out.find("unfold: error: " + other.string() + ": indexed with other settings than " + a.string()),
            std::string::npos) << out;
  EXPECT_EQ(shapes_in(a), 3u);
  EXPECT_EQ(vocabulary(a), before);

  out = run_command(cli + " -q merge " + b.string() + " " + a.string() + " --db " + a.string(), status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_NE(out.find("unfold: error: " + a.string() + ": cannot merge a database into itself"), std::string::npos)
      << out;
  EXPECT_EQ(shapes_in(a), 3u);
  EXPECT_EQ(vocabulary(a), before);

  // What fails only while merging leaves the output as it was too (merge is one transaction):
  // here a vocabulary that cannot be trained, which left a with b's shapes and no histograms for
  // them, so that no query could use it (the same path as an input found corrupt or locked
  // after others were merged).
  out = run_command(cli + " -q merge " + b.string() + " --db " + a.string() + " --words 100000", status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_EQ(shapes_in(a), 3u);
  EXPECT_EQ(vocabulary(a), before);

  // Into a new output the inputs are checked against each other, and nothing is created.
  out = run_command(cli + " -q merge " + b.string() + " " + other.string() + " --db " + fresh.string(), status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_NE(out.find("unfold: error: " + other.string() + ": indexed with other settings than " + b.string()),
            std::string::npos) << out;
  EXPECT_FALSE(fs::exists(fresh));

  // An existing empty file (`--db $(mktemp)`) is a new database.
  const fs::path empty = c.dir / "empty.db";
  std::ofstream(empty).close();
  out = run_command(cli + " -q merge " + b.string() + " --db " + empty.string() + " --words 12", status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_EQ(shapes_in(empty), 3u);
  // Without --words the output's vocabulary keeps its size (12 here), instead of 1500 words,
  // which 6 shapes have too few descriptors for.
  out = run_command(cli + " -q merge " + b.string() + " --db " + a.string(), status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_EQ(shapes_in(a), 6u);
  EXPECT_EQ(unfold::retrieval::stored_vocabulary(ShapeDatabase::open(a, ShapeDatabase::Mode::read_only)).size(), 12);
  // A new output takes the inputs' size when they agree (it trained 1500 words).
  const fs::path fresh2 = c.dir / "fresh2.db";
  out = run_command(cli + " -q merge " + b.string() + " --db " + fresh2.string(), status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_EQ(unfold::retrieval::stored_vocabulary(ShapeDatabase::open(fresh2, ShapeDatabase::Mode::read_only)).size(), 12);
  fs::remove_all(c.dir);
}

// A report named like the database would replace it (query), or, for index, the database a mesh.
TEST(IndexCli, ReportsAreNotWrittenOverTheDatabase) {
  const Collection c = make_collection("report-over-db");
  const fs::path db = c.dir / "db.db";
  int status = 0;
  ASSERT_EQ((run_command(index_command(c, db, "--method input"), status), status), 0);
  const fs::path fresh = c.dir / "fresh.db";
  const std::string over_input = ": cannot write an output over an input of this command (";
  const std::string two_outputs = ": cannot write two outputs to one file (";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {" -q query " + c.files[0] + " --db " + db.string() + " --report " + db.string(), over_input},
      {" -q index " + c.files[0] + " --db " + db.string() + " --report " + db.string(), two_outputs},
      {" -q index " + c.files[0] + " --db " + fresh.string() + " --report " + fresh.string(), two_outputs},
      {" -q index " + c.files[0] + " --db " + db.string() + " --report " + c.files[0], over_input},
      {" -q index " + c.files[0] + " --db " + db.string() + " --labels " + c.labels + " --report " + c.labels, over_input},
      {" -q index " + c.files[0] + " --db " + c.files[0], over_input}};
  const std::string mesh_before = unfold::io::read_file_bytes(c.files[0]);
  for (const auto& [args, message] : cases) {
    SCOPED_TRACE(args);
    const std::string out = run_command(cli + args, status);
    EXPECT_EQ(status, 1) << out;
    EXPECT_NE(out.find(message), std::string::npos) << out;
    EXPECT_EQ(shapes_in(db), 6u);
    EXPECT_FALSE(fs::exists(fresh));
    EXPECT_EQ(unfold::io::read_file_bytes(c.files[0]), mesh_before);
  }
  fs::remove_all(c.dir);
}

// A pose stopped at the iteration limit is stored (its report says so), warned about once, and
// counted in the run's summary and report.
TEST(IndexCli, NotConvergedPosesAreCountedAndWarnedOnce) {
  const Collection c = make_collection("not-converged");
  const fs::path db = c.dir / "db.db", report = c.dir / "r.json";
  int status = 0;
  const std::string out = run_command(cli + " --threads 1 index " + c.files[0] + " --db " + db.string() +
                                          " --max-iterations 1 --words 12 --report " + report.string(),
                                      status);
  ASSERT_EQ(status, 0) << out;
  const std::string warning = c.files[0] + ": the solver did not converge";
  const auto first = out.find(warning);
  EXPECT_NE(first, std::string::npos) << out;
  EXPECT_EQ(out.find(warning, first + 1), std::string::npos) << out;
  EXPECT_NE(out.find("indexed 1 shapes (1 not converged)"), std::string::npos) << out;
  std::ifstream in(report);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("not_converged"), nlohmann::json::array({"human1.off"})) << j.dump();
  fs::remove_all(c.dir);
}

// Indexing again with other labels relabels the shapes it skips (they kept their old class).
TEST(IndexCli, NewLabelsReachShapesAlreadyIndexed) {
  const Collection c = make_collection("relabel");
  const fs::path db = c.dir / "db.db", labels = c.dir / "new-labels.tsv", report = c.dir / "r.json";
  int status = 0;
  ASSERT_EQ((run_command(index_command(c, db, "--method input"), status), status), 0);
  {
    // human2 changes class; human1 is left out and keeps its class (not cleared).
    std::ofstream out(labels);
    for (const auto& f : c.files) {
      const std::string name = fs::path(f).filename().string();
      if (name != "human1.off") out << name << "\t" << (name == "human2.off" ? "pebble" : name.substr(0, name.size() - 5)) << "\n";
    }
  }
  const std::string before =
      ShapeDatabase::open(db, ShapeDatabase::Mode::read_only).shape("human1.off", Columns::summary)->label;
  ASSERT_FALSE(before.empty());
  const std::string out = run_command(cli + " --threads 1 index " + c.files[0] + " " + c.files[1] + " --db " +
                                          db.string() + " --labels " + labels.string() + " --method input --words 12" +
                                          " --report " + report.string(),
                                      status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find(db.string() + ": 1 shape already indexed now has the class the labels give (human2.off)"),
            std::string::npos) << out;
  const ShapeDatabase d = ShapeDatabase::open(db, ShapeDatabase::Mode::read_only);
  EXPECT_EQ(d.shape("human2.off", Columns::summary)->label, "pebble");
  EXPECT_EQ(d.shape("human1.off", Columns::summary)->label, before);  // its class did not change
  std::ifstream in(report);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("relabelled"), nlohmann::json::array({"human2.off"})) << j.dump();
  EXPECT_EQ(j.at("skipped"), 2) << j.dump();
  fs::remove_all(c.dir);
}

// SIGTERM (a batch scheduler's time limit) or Ctrl-C stops an index run cleanly: the workers are
// stopped, their temp databases removed (they were left in the temp folder), the shapes indexed
// so far stay committed, none is stored as failed, the exit code is 128 + 15, and the same command
// finishes the rest.
TEST(IndexCli, SigtermStopsCleanlyAndTheRunResumes) {
  const Collection c = make_collection("sigterm");
  const fs::path db = c.dir / "db.db", err = c.dir / "stderr.txt";
  const InterruptedRun run = interrupt_index_run(index_command(c, db) + " 2> " + err.string(), db, 1, SIGTERM);
  ASSERT_GT(run.pid, 0);
  ASSERT_TRUE(WIFEXITED(run.status)) << "killed instead of stopping";
  const std::size_t committed = shapes_in(db);
  if (committed == c.files.size()) GTEST_SKIP() << "the run finished before the signal";
  EXPECT_EQ(WEXITSTATUS(run.status), 128 + SIGTERM);
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("unfold: error: " + db.string() + ": stopped by SIGTERM after "), std::string::npos) << text;
  const std::string prefix = "unfold-index-" + std::to_string(run.pid) + "-";
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
    EXPECT_NE(e.path().filename().string().rfind(prefix, 0), 0u) << "left behind: " << e.path();
  EXPECT_GE(committed, 1u);
  for (const auto& r : ShapeDatabase::open(db, ShapeDatabase::Mode::read_only).shapes(Columns::summary))
    EXPECT_TRUE(r.ok) << r.name << ": " << r.error;
  int status = 0;
  const std::string out = run_command(index_command(c, db), status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_EQ(shapes_in(db), c.files.size());
  fs::remove_all(c.dir);
}

// --labels takes one file each time: given before the inputs it took them all as labels files
// ("line 1: expected 'file<TAB>class'" about a mesh). And an input that replaces a stored shape
// of the same name but other content is announced (it was silent; merge warns of the same).
TEST(IndexCli, LabelsBeforeTheInputsAndReplacedShapes) {
  const Collection c = make_collection("labels-first");
  const fs::path db = c.dir / "db.db", humans = c.dir / "humans.tsv", pebbles = c.dir / "pebbles.tsv";
  std::ofstream(humans) << "human1.off\thuman\nhuman2.off\thuman\nhuman3.off\thuman\n";
  std::ofstream(pebbles) << "pebble1.off\tpebble\npebble2.off\tpebble\npebble3.off\tpebble\n";
  std::string cmd = cli + " --threads 1 index --db " + db.string() + " --method input --words 12 -j 1 --labels " +
                    humans.string() + " --labels " + pebbles.string();
  for (const auto& f : c.files) cmd += " " + f;
  int status = 0;
  std::string out = run_command(cmd, status);
  ASSERT_EQ(status, 0) << out;
  {
    const ShapeDatabase d = ShapeDatabase::open(db, ShapeDatabase::Mode::read_only);
    EXPECT_EQ(d.shape("human2.off", Columns::summary)->label, "human");
    EXPECT_EQ(d.shape("pebble3.off", Columns::summary)->label, "pebble");
  }
  const fs::path other = c.dir / "other";
  fs::create_directories(other);
  fs::copy_file(c.files[3], other / "human1.off");  // a pebble under a human's name
  out = run_command(cli + " --threads 1 index --db " + db.string() + " --method input --words 12 -j 1 " +
                        (other / "human1.off").string(),
                    status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("warning: " + db.string() + ": 1 stored shape is replaced by an input of the same name with " +
                     "other content: human1.off (stored from " + c.files[0] + ")"),
            std::string::npos)
      << out;
  fs::remove_all(c.dir);
}

// A database whose every shape failed has no vocabulary because there was nothing to train on;
// a query said to run the index "to completion", which it had.
TEST(IndexCli, QueryOnFailedShapesOnlySaysSo) {
  const Collection c = make_collection("all-failed");
  const fs::path broken = c.dir / "broken.off", db = c.dir / "db.db";
  std::ofstream(broken) << "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";  // one open triangle
  int status = 0;
  std::string out = run_command(cli + " -q --threads 1 index " + broken.string() + " --db " + db.string() + " -j 1", status);
  ASSERT_EQ(status, 3) << out;
  out = run_command(cli + " query " + c.files[0] + " --db " + db.string(), status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_NE(out.find("unfold: error: " + db.string() + ": no CM-BOF vocabulary: all 1 stored shapes failed to index"),
            std::string::npos)
      << out;
  fs::remove_all(c.dir);
}

// A benchmark of one class scores 100 whatever the matcher does: it says so.
TEST(IndexCli, OneClassBenchmarkIsAnnounced) {
  const Collection c = make_collection("one-class");
  const fs::path db = c.dir / "db.db", humans = c.dir / "humans.tsv", out_dir = c.dir / "bench";
  std::ofstream(humans) << "human1.off\thuman\nhuman2.off\thuman\nhuman3.off\thuman\n";
  int status = 0;
  std::string out = run_command(cli + " -q --threads 1 index " + c.files[0] + " " + c.files[1] + " " + c.files[2] +
                                    " --db " + db.string() + " --labels " + humans.string() + " --method input --words 12 -j 1",
                                status);
  ASSERT_EQ(status, 0) << out;
  out = run_command(cli + " benchmark --db " + db.string() + " --out " + out_dir.string() + " --json", status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_NE(out.find("warning: " + db.string() + ": all labelled shapes are of one class ('human'): every metric is 100 "
                     "by definition"),
            std::string::npos)
      << out;
  fs::remove_all(c.dir);
}

// --method input, the baseline without a canonical form: the stored pose is the input itself
// (vertex for vertex), the settings say so, and a query against it finds itself first.
TEST(IndexCli, InputMethodStoresTheInputPose) {
  const Collection c = make_collection("input");
  const fs::path db = c.dir / "input.db";
  int status = 0;
  const std::string out = run_command(index_command(c, db, "--method input"), status);
  ASSERT_EQ(status, 0) << out;
  const ShapeDatabase d = ShapeDatabase::open(db, ShapeDatabase::Mode::read_only);
  const auto stored = d.shape("human2.off", Columns::all);
  ASSERT_TRUE(stored.has_value());
  ASSERT_TRUE(stored->ok) << stored->error;
  const auto mesh = unfold::io::read_surface(c.files[1]);
  ASSERT_EQ(stored->V.rows(), mesh.V.rows());
  EXPECT_EQ(stored->V, mesh.V);  // unchanged, bit for bit (the database stores doubles)
  const nlohmann::json settings = nlohmann::json::parse(*d.meta("index_settings"));
  EXPECT_EQ(settings.at("method"), "input");
  EXPECT_FALSE(settings.contains("mds_samples"));
  EXPECT_FALSE(settings.contains("alpha"));
  const std::string q = run_command(cli + " -q query " + c.files[1] + " --db " + db.string() + " -k 3", status, false);
  ASSERT_EQ(status, 0) << q;
  EXPECT_NE(q.find("1     0.0"), std::string::npos) << q;
  fs::remove_all(c.dir);
}

// A kept pose guide gives different poses than a released one, so the settings must tell them
// apart (otherwise a resumed run would mix both in one database).
TEST(IndexCli, SettingsRecordAKeptGuide) {
  const Collection c = make_collection("guide");
  int status = 0;
  for (const bool keep : {false, true}) {
    const fs::path db = c.dir / (keep ? "kept.db" : "released.db");
    const std::string out = run_command(index_command(c, db, keep ? "--guide 1 --guide-keep" : "--guide 1"), status);
    ASSERT_EQ(status, 0) << out;
    const ShapeDatabase d = ShapeDatabase::open(db, ShapeDatabase::Mode::read_only);
    const nlohmann::json settings = nlohmann::json::parse(*d.meta("index_settings"));
    EXPECT_EQ(settings.at("guide"), 1.0);
    EXPECT_EQ(settings.contains("guide_keep"), keep) << settings.dump();
    if (keep) EXPECT_EQ(settings.at("guide_keep"), true);
  }
  fs::remove_all(c.dir);
}

// The log charge's kappa changed in session 12: its settings carry the calibration, and poses of
// the former one (settings without it) are refused instead of being matched against new ones.
TEST(IndexCli, SettingsRecordTheLogChargeCalibration) {
  const Collection c = make_collection("calibration");
  int status = 0;
  const fs::path db = c.dir / "log.db";
  const std::string out = run_command(index_command(c, db, "--charge log"), status);
  ASSERT_EQ(status, 0) << out;
  {
    ShapeDatabase d = ShapeDatabase::open(db, ShapeDatabase::Mode::read_write_create);
    nlohmann::json settings = nlohmann::json::parse(*d.meta("index_settings"));
    EXPECT_EQ(settings.at("charge"), "log");
    EXPECT_EQ(settings.at("alpha_calibration").get<double>(), unfold::energy::kAlphaCalibrationLog);
    ASSERT_EQ(settings.erase("alpha_calibration"), 1u);
    d.set_meta("index_settings", settings.dump());
  }
  const std::string refused = run_command(cli + " query " + c.files[0] + " --db " + db.string(), status);
  EXPECT_NE(status, 0);
  EXPECT_NE(refused.find("unfold: error: " + db.string() + ": canonical poses of the log charge calibrated at 0.033"),
            std::string::npos)
      << refused;
  fs::remove_all(c.dir);
}

TEST(IndexCli, BadUsesFailWithOneLine) {
  const Collection c = make_collection("bad");
  int status = 0;
  // A database indexed with other settings is not mixed with these.
  const fs::path db = c.dir / "a.db";
  ASSERT_EQ((run_command(index_command(c, db), status), status), 0);
  std::string out = run_command(index_command(c, db, "--alpha 100"), status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("unfold: error: " + db.string() + ": indexed with other settings"), std::string::npos) << out;
  // So is another path of the Newton solver: its poses differ too.
  out = run_command(index_command(c, db, "--no-projected-fallback"), status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("unfold: error: " + db.string() + ": indexed with other settings"), std::string::npos) << out;
  // Inputs the labels file does not name are warned about (here before a bad --db stops the run).
  const std::string stray = (c.dir / "stray.off").string();
  fs::copy_file(c.files[0], stray);
  out = run_command(cli + " --threads 1 index " + c.files[0] + " " + stray + " --labels " + c.labels + " --db " +
                        (c.dir / "no_such_dir" / "x.db").string(),
                    status);
  EXPECT_NE(out.find("unfold: warning: 1 of 2 inputs have no class in the labels (stray.off)"), std::string::npos) << out;
  // Poses from an older solver revision (here: one from before revisions were recorded) are not
  // matched against queries posed by this one.
  {
    ShapeDatabase d = ShapeDatabase::open(db, ShapeDatabase::Mode::read_write_create);
    nlohmann::json settings = nlohmann::json::parse(*d.meta("index_settings"));
    ASSERT_EQ(settings.erase("solver_revision"), 1u) << settings.dump();
    d.set_meta("index_settings", settings.dump());
  }
  out = run_command(cli + " query " + c.files[0] + " --db " + db.string(), status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("unfold: error: " + db.string() + ": canonical poses from solver revision '1 (not recorded)'"),
            std::string::npos)
      << out;
  // Missing database for query and benchmark.
  out = run_command(cli + " query " + c.files[0] + " --db " + (c.dir / "none.db").string(), status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("unfold: error: " + (c.dir / "none.db").string()), std::string::npos) << out;
  out = run_command(cli + " benchmark --db " + (c.dir / "none.db").string() + " --out " + (c.dir / "b").string(), status);
  EXPECT_NE(status, 0);
  EXPECT_FALSE(fs::exists(c.dir / "b"));
  out = run_command(cli + " benchmark --db " + db.string() + " --word-weights tfidf --out " + (c.dir / "b").string(),
                    status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("--word-weights"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(c.dir / "b"));
  out = run_command(cli + " benchmark --db " + db.string() + " --shared-neighbours 2 --shared-weight 1 --out " +
                        (c.dir / "b").string(),
                    status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("--shared-weight"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(c.dir / "b"));
  // A broken input is recorded as failed, the others are indexed.
  const fs::path broken = c.dir / "broken.off";
  std::ofstream(broken) << "OFF\n3 1 0\n0 0 0\n1 0 0\n";
  const fs::path db2 = c.dir / "b.db";
  out = run_command(cli + " --threads 1 index " + broken.string() + " " + c.files[0] + " " + c.files[3] + " --db " +
                        db2.string() + " --words 12",
                    status);
  EXPECT_EQ(status, 3) << out;  // the run finished, but a shape failed
  EXPECT_NE(out.find("broken.off"), std::string::npos) << out;
  EXPECT_NE(out.find("1 of 3 shapes failed"), std::string::npos) << out;
  const ShapeDatabase b = ShapeDatabase::open(db2, ShapeDatabase::Mode::read_only);
  const auto failed = b.shape("broken.off", Columns::summary);
  ASSERT_TRUE(failed.has_value());
  EXPECT_FALSE(failed->ok);
  EXPECT_NE(failed->error.find("broken.off"), std::string::npos) << failed->error;
  EXPECT_TRUE(b.shape("human1.off", Columns::summary)->ok);
  // Every input failing is the same outcome, not a vocabulary error: exit 3 and the count.
  const fs::path db3 = c.dir / "all-failed.db";
  out = run_command(cli + " --threads 1 index " + broken.string() + " --db " + db3.string() + " --words 12", status);
  EXPECT_EQ(status, 3) << out;
  EXPECT_NE(out.find("unfold: error: " + db3.string() + ": 1 of 1 shapes failed"), std::string::npos) << out;
  EXPECT_NE(out.find("unfold: warning: no vocabulary: "), std::string::npos) << out;
  // With some shapes indexed, a vocabulary that cannot be trained stays the run's error.
  const fs::path db4 = c.dir / "some-failed.db";
  out = run_command(cli + " --threads 1 index " + broken.string() + " " + c.files[0] + " --db " + db4.string() +
                        " --words 100000",
                    status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_NE(out.find("training descriptors for 100000 words"), std::string::npos) << out;
  // Bad shard and duplicate names.
  out = run_command(index_command(c, c.dir / "c.db", "--shard 3/2"), status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("--shard"), std::string::npos) << out;
  // Only digits: these were read as 1/2 (sign, blank, and a 32-bit wrap-around).
  for (const std::string bad : {"+1/2", "' 1/2'", "1/+2", "4294967297/4294967298", "1/2x", "1.0/2"}) {
    out = run_command(index_command(c, c.dir / "c.db", "--shard " + bad), status);
    EXPECT_EQ(status, 2) << bad << ": " << out;
    EXPECT_NE(out.find("is not K/N"), std::string::npos) << bad << ": " << out;
  }
  EXPECT_FALSE(fs::exists(c.dir / "c.db"));
  fs::remove_all(c.dir);
}

// unfold list shows every stored shape (failed ones with their errors), unfold export writes the
// stored poses as mesh files, exactly, and refuses unknown or failed names before writing.
TEST(IndexCli, ListAndExportShowTheStoredShapes) {
  const Collection c = make_collection("list");
  const fs::path broken = c.dir / "broken.off";
  std::ofstream(broken) << "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";  // one open triangle
  const fs::path db = c.dir / "list.db";
  int status = 0;
  std::string out = run_command(index_command(c, db, broken.string()), status);
  ASSERT_EQ(status, 3) << out;
  const ShapeDatabase d = ShapeDatabase::open(db, ShapeDatabase::Mode::read_only);

  out = run_command(cli + " list --json --db " + db.string(), status, false);
  ASSERT_EQ(status, 0) << out;
  const nlohmann::json rows = nlohmann::json::parse(out);
  ASSERT_EQ(rows.size(), 7u) << out;
  int failed = 0;
  for (const auto& row : rows) {
    SCOPED_TRACE(row.dump());
    const auto stored = d.shape(row.at("name").get<std::string>(), Columns::geometry | Columns::pose_report);
    ASSERT_TRUE(stored.has_value());
    EXPECT_EQ(row.at("ok").get<bool>(), stored->ok);
    EXPECT_EQ(row.at("class").get<std::string>(), stored->label);
    EXPECT_EQ(row.at("vertices").get<Eigen::Index>(), stored->V.rows());
    if (stored->ok) {
      EXPECT_EQ(row.at("converged"), nlohmann::json::parse(stored->pose_report).at("converged"));
      EXPECT_GT(row.at("iterations").get<int>(), 0);
    } else {
      ++failed;
      EXPECT_EQ(row.at("name"), "broken.off");
      EXPECT_EQ(row.at("error").get<std::string>(), stored->error);
    }
  }
  EXPECT_EQ(failed, 1);
  out = run_command(cli + " list --failed --db " + db.string(), status, false);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("broken.off"), std::string::npos) << out;
  EXPECT_EQ(out.find("human1.off"), std::string::npos) << out;

  // One shape to a file: the stored pose, bit for bit (shortest round-trip decimals).
  const fs::path one = c.dir / "human2-pose.obj";
  out = run_command(cli + " export human2.off -o " + one.string() + " --db " + db.string(), status);
  ASSERT_EQ(status, 0) << out;
  const auto human2 = d.shape("human2.off", Columns::geometry);
  const auto exported = unfold::io::read_surface(one);
  EXPECT_EQ(exported.V, human2->V);
  EXPECT_EQ(exported.F, human2->F);
  // Every successful shape into a folder, named after the stored name.
  const fs::path dir = c.dir / "poses";
  out = run_command(cli + " export --all --out-dir " + dir.string() + " --db " + db.string(), status);
  ASSERT_EQ(status, 0) << out;
  for (const auto& name : {"human1", "human2", "human3", "pebble1", "pebble2", "pebble3"}) {
    SCOPED_TRACE(name);
    const auto pose = unfold::io::read_surface(dir / (std::string(name) + ".off"));
    EXPECT_EQ(pose.V, d.shape(std::string(name) + ".off", Columns::geometry)->V);
  }
  EXPECT_FALSE(fs::exists(dir / "broken.off"));

  // Refusals, one line each, and nothing written.
  const fs::path none = c.dir / "none.off";
  out = run_command(cli + " export broken.off -o " + none.string() + " --db " + db.string(), status);
  EXPECT_EQ(status, 1);
  EXPECT_EQ(out, "unfold: error: " + db.string() + ": broken.off: indexing failed, no pose stored (" +
                     d.shape("broken.off", Columns::summary)->error + ")\n");
  out = run_command(cli + " export nope.off -o " + none.string() + " --db " + db.string(), status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(out.find("no shape named 'nope.off'"), std::string::npos) << out;
  out = run_command(cli + " export human1.off human2.off -o " + none.string() + " --db " + db.string(), status);
  EXPECT_EQ(status, 2) << out;
  out = run_command(cli + " export human1.off -o " + (c.dir / "x.png").string() + " --db " + db.string(), status);
  EXPECT_EQ(status, 1) << out;
  out = run_command(cli + " export human1.off nope.off --out-dir " + (c.dir / "partial").string() + " --db " +
                        db.string(), status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_FALSE(fs::exists(none));
  EXPECT_FALSE(fs::exists(c.dir / "partial"));
  // Two stored names that would give one file: refused before the folder is made.
  const fs::path obj = c.dir / "human1.obj";
  unfold::io::write_surface(obj, unfold::io::read_surface(c.files[0]).V, unfold::io::read_surface(c.files[0]).F);
  out = run_command(index_command(c, db, broken.string() + " " + obj.string()), status);
  // broken.off, stored as failed, is skipped (only human1.obj is new), and the exit code says it is
  // not indexed.
  ASSERT_EQ(status, 3) << out;
  EXPECT_NE(out.find("1 of the inputs are stored as failed by an earlier run (broken.off;"), std::string::npos) << out;
  out = run_command(cli + " export --all --out-dir " + (c.dir / "twice").string() + " --db " + db.string(), status);
  EXPECT_EQ(status, 1);
  EXPECT_EQ(out, "unfold: error: " + db.string() + ": human1.obj and human1.off would both be written to " +
                     (c.dir / "twice" / "human1.off").string() + "\n");
  EXPECT_FALSE(fs::exists(c.dir / "twice"));
  // A database of failed shapes only has nothing to export: an error, not an empty folder.
  const fs::path failed_db = c.dir / "failed.db";
  out = run_command(cli + " -q index " + broken.string() + " --db " + failed_db.string(), status);
  ASSERT_EQ(status, 3) << out;
  out = run_command(cli + " export --all --out-dir " + (c.dir / "none").string() + " --db " + failed_db.string(), status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_NE(out.find("unfold: error: " + failed_db.string() + ": no successfully indexed shape to export"),
            std::string::npos) << out;
  EXPECT_FALSE(fs::exists(c.dir / "none"));
  fs::remove_all(c.dir);
}


// A re-run that poses or describes a shape again keeps its stored class when no --labels names
// it (an edited file used to lose its class, and every class went with a descriptor change).
TEST(IndexCli, ShapesIndexedAgainKeepTheirClass) {
  const Collection c = make_collection("keep-class");
  const fs::path db = c.dir / "db.db";
  int status = 0;
  ASSERT_EQ((run_command(index_command(c, db, "--method input"), status), status), 0);
  std::ofstream(c.files[1], std::ios::app) << "# edited\n";  // new content: posed again
  std::string cmd = cli + " -q --threads 1 index";
  for (const auto& f : c.files) cmd += " " + f;
  const std::string out = run_command(cmd + " --db " + db.string() + " --method input --words 12 -j 1", status);
  ASSERT_EQ(status, 0) << out;
  const ShapeDatabase d = ShapeDatabase::open(db, ShapeDatabase::Mode::read_only);
  EXPECT_EQ(d.shape("human2.off", Columns::summary)->label, "human");
  for (const auto& r : d.shapes(Columns::summary)) EXPECT_FALSE(r.label.empty()) << r.name;
  fs::remove_all(c.dir);
}

// query, benchmark, export and merge against the output conventions: no output over the
// database, none when standard output fails, all or none of several files, a report for merge,
// errors that name the right file, and options the run would ignore refused (exit 2).
TEST(IndexCli, QueryBenchmarkExportAndMergeOutputs) {
  const Collection c = make_collection("outputs");
  const fs::path db = c.dir / "db.db";
  int status = 0;
  ASSERT_EQ((run_command(index_command(c, db, "--method input"), status), status), 0);
  const std::string db_bytes = unfold::io::read_file_bytes(db);
  // A benchmark folder holding the database under a report's name.
  const fs::path folder = c.dir / "bover";
  fs::create_directories(folder);
  fs::copy_file(db, folder / "metrics.json");
  std::string out = run_command(cli + " benchmark --db " + (folder / "metrics.json").string() + " --out " + folder.string(), status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_NE(out.find("cannot write an output over an input"), std::string::npos) << out;
  EXPECT_EQ(unfold::io::read_file_bytes(folder / "metrics.json"), db_bytes);
  if (fs::exists("/dev/full")) {
    out = run_command(cli + " query " + c.files[0] + " --db " + db.string() + " --json --report " +
                          (c.dir / "q.json").string() + " 2>&1 >/dev/full",
                      status, false);
    EXPECT_EQ(status, 1) << out;
    EXPECT_NE(out.find("unfold: error: standard output: cannot write"), std::string::npos) << out;
    EXPECT_FALSE(fs::exists(c.dir / "q.json"));
    out = run_command(cli + " benchmark --db " + db.string() + " --out " + (c.dir / "b").string() + " 2>&1 >/dev/full",
                      status, false);
    EXPECT_EQ(status, 1) << out;
    EXPECT_FALSE(fs::exists(c.dir / "b"));
    // export --out-dir: one file that cannot be written, and none is left.
    const fs::path exported = c.dir / "exported";
    fs::create_directories(exported);
    fs::create_symlink("/dev/full", exported / "human3.off");
    out = run_command(cli + " export --all --db " + db.string() + " --out-dir " + exported.string(), status);
    EXPECT_EQ(status, 1) << out;
    EXPECT_NE(out.find("human3.off: cannot write file"), std::string::npos) << out;
    for (const auto& f : c.files)
      if (fs::path(f).filename() != "human3.off") EXPECT_FALSE(fs::exists(exported / fs::path(f).filename())) << f;
  }
  // The precision-recall table is comma-separated, as its .csv name says.
  out = run_command(cli + " -q benchmark --db " + db.string() + " --out " + (c.dir / "b").string(), status);
  ASSERT_EQ(status, 0) << out;
  const std::string pr = unfold::io::read_file_bytes(c.dir / "b" / "precision_recall.csv");
  EXPECT_EQ(pr.rfind("recall,precision,queries\n0.05,", 0), 0u) << pr.substr(0, 80);
  EXPECT_EQ(pr.find('\t'), std::string::npos);
  // No query: the database's labels are the cause, so the database is named.
  out = run_command(cli + " benchmark --db " + db.string() + " --min-class-size 4 --out " + (c.dir / "b4").string(), status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_EQ(out, "unfold: error: " + db.string() +
                     ": nothing to measure: no class has 4 or more labelled shapes, so there is no query\n");
  // Options that would be ignored.
  for (const std::string& bad : {" query " + c.files[0] + " --db " + db.string() + " --match corr --word-weights none",
                                 " query " + c.files[0] + " --db " + db.string() + " --shared-weight 0.3",
                                 " benchmark --db " + db.string() + " --match corr --word-weights idf --out " + (c.dir / "b5").string(),
                                 " index " + c.files[0] + " --db " + (c.dir / "s.db").string() + " --shard 1/1 --words 12",
                                 " index " + c.files[0] + " --db " + (c.dir / "s.db").string() + " --no-vocabulary --seed 3"}) {
    out = run_command(cli + bad, status);
    EXPECT_EQ(status, 2) << bad << ": " << out;
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << bad << ": " << out;
  }
  EXPECT_FALSE(fs::exists(c.dir / "s.db"));
  EXPECT_FALSE(fs::exists(c.dir / "b5"));
  // merge --report: what each input brought.
  out = run_command(cli + " -q merge " + db.string() + " --db " + (c.dir / "m.db").string() + " --report " +
                        (c.dir / "m.json").string(),
                    status);
  ASSERT_EQ(status, 0) << out;
  std::ifstream in(c.dir / "m.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("shapes"), 6) << j.dump();
  EXPECT_EQ(j.at("inputs").at(0).at("added"), 6) << j.dump();
  EXPECT_EQ(j.at("inputs").at(0).at("db"), db.string()) << j.dump();
  // The report may replace no database.
  out = run_command(cli + " merge " + db.string() + " --db " + (c.dir / "m.db").string() + " --report " + db.string(), status);
  EXPECT_NE(status, 0);
  EXPECT_EQ(unfold::io::read_file_bytes(db), db_bytes);
  fs::remove_all(c.dir);
}

// A bad temp folder stops index before the database is created, naming the folder; a database
// whose shapes all failed in an earlier run gives exit 3 again, not a vocabulary error; list names
// the database for a stored report it cannot read.
TEST(IndexCli, TempFolderEarlierFailuresAndStoredReports) {
  const Collection c = make_collection("tmpdir");
  int status = 0;
  const fs::path missing = c.dir / "no-such-folder";
  std::string out = run_command("TMPDIR=" + missing.string() + " " + index_command(c, c.dir / "t.db", "--method input"), status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_EQ(out.rfind("unfold: error: " + missing.string() + ": no folder for temporary files", 0), 0u) << out;
  EXPECT_FALSE(fs::exists(c.dir / "t.db"));
  const fs::path broken = c.dir / "broken.off", failed = c.dir / "failed.db";
  std::ofstream(broken) << "OFF\n3 1 0\n0 0 0\n1 0 0\n";
  const std::string index_broken = cli + " -q --threads 1 index " + broken.string() + " --db " + failed.string() + " --words 12";
  out = run_command(index_broken, status);
  EXPECT_EQ(status, 3) << out;
  out = run_command(index_broken, status);
  EXPECT_EQ(status, 3) << out;
  EXPECT_NE(out.find("stored as failed by an earlier run"), std::string::npos) << out;
  const fs::path db = c.dir / "db.db";
  ASSERT_EQ((run_command(index_command(c, db, "--method input"), status), status), 0);
  for (const std::string report : {"{not json", "{\"converged\": \"maybe\"}"}) {
    {
      ShapeDatabase d = ShapeDatabase::open(db, ShapeDatabase::Mode::read_write_create);
      ShapeRecord r = d.shape("human1.off", Columns::all).value();
      r.pose_report = report;
      d.put(r);
    }
    out = run_command(cli + " list --db " + db.string(), status);
    EXPECT_EQ(status, 1) << out;
    EXPECT_EQ(out.rfind("unfold: error: " + db.string() + ": shape 'human1.off': the stored pose report", 0), 0u) << out;
  }
  fs::remove_all(c.dir);
}


// On a terminal index draws one progress line; a warning (a shape that fails) ends it first
// instead of being glued onto it, each redraw clears the old line, and nothing is left open after
// the last error line. `script` gives the run a terminal.
TEST(IndexCli, ProgressLineOnATerminalIsEndedByWarnings) {
  if (std::system("command -v script > /dev/null 2>&1") != 0) GTEST_SKIP() << "no `script` (bsdutils) here";
  const Collection c = make_collection("tty");
  const fs::path broken = c.dir / "broken.off";
  std::ofstream(broken) << "OFF\n3 1 0\n0 0 0\n1 0 0\n";
  std::string cmd = cli + " --threads 1 index " + c.files[0] + " " + broken.string() + " " + c.files[1] + " --db " +
                    (c.dir / "t.db").string() + " --method input --words 12 -j 1 2>&1 > /dev/null";
  int status = 0;
  const std::string out = run_command("script -qec '" + cmd + "' /dev/null", status);
  ASSERT_NE(out.find("indexing: "), std::string::npos) << out;
  EXPECT_NE(out.find("\r\033[Kindexing: "), std::string::npos) << out;
  // At a line start: after a line end, or (a worker's message) after clearing the line.
  auto at_line_starts = [](const std::string& text) {
    for (std::size_t at = text.find("unfold: "); at != std::string::npos; at = text.find("unfold: ", at + 1))
      EXPECT_TRUE(at == 0 || text[at - 1] == '\n' || (at >= 4 && text.compare(at - 4, 4, "\r\033[K") == 0))
          << "not at a line start: " << text.substr(at > 40 ? at - 40 : 0, 80);
  };
  at_line_starts(out);
  // The last line is the error count, and no blank line follows it.
  const std::size_t last = out.rfind("unfold: error: ");
  ASSERT_NE(last, std::string::npos) << out;
  EXPECT_EQ(out.find("\n\n", last), std::string::npos) << out.substr(last);
  EXPECT_EQ(out.find("\r\n\r\n", last), std::string::npos) << out.substr(last);
  // The workers' own warnings (here: poses stopped after 2 iterations) clear the line too.
  std::string stopped = cli + " --threads 1 index " + c.files[0] + " " + c.files[1] + " --db " +
                        (c.dir / "s.db").string() + " --max-iterations 2 --words 12 -j 1 2>&1 > /dev/null";
  const std::string workers = run_command("script -qec '" + stopped + "' /dev/null", status);
  ASSERT_NE(workers.find("did not converge"), std::string::npos) << workers;
  at_line_starts(workers);
  fs::remove_all(c.dir);
}

}  // namespace

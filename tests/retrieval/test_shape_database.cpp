// Tests of the shape database (src/unfold/retrieval/shape_database): hashing, round trip, contains
// and replace semantics, natural order, column selection, histograms and meta, merge, errors on
// foreign / missing / corrupt files, and crash safety (a child writer SIGKILLed mid-run).
#include <gtest/gtest.h>

#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <algorithm>
#include <string>
#include <thread>
#include <vector>

#include "test_helpers.hpp"
#include "unfold/common/error.hpp"
#include "unfold/retrieval/shape_database.hpp"

namespace fs = std::filesystem;
using unfold::testing::error_of;
using unfold::retrieval::Columns;
using unfold::retrieval::ShapeDatabase;
using unfold::retrieval::ShapeRecord;
using Mode = unfold::retrieval::ShapeDatabase::Mode;

namespace {

class ShapeDatabaseTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("unfold_shape_db_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

/// A record whose geometry is a deterministic function of `seed` (awkward doubles included).
ShapeRecord make_record(const std::string& name, int seed, int n = 7, int m = 5) {
  ShapeRecord r;
  r.name = name;
  r.source_path = "/data/" + name + ".xz";
  r.content_hash = "hash" + std::to_string(seed);
  r.settings = R"({"method":"unfold","alpha":0.5})";
  r.label = "class" + std::to_string(seed % 3);
  r.ok = true;
  r.V.resize(n, 3);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) r.V(i, c) = (seed + 1) * 0.1 * (i + 1) - c / 3.0 + 1e-300 * c;
  r.F.resize(m, 3);
  for (int i = 0; i < m; ++i) r.F.row(i) << i % n, (i + 1) % n, (i + 2 + seed) % n;
  r.pose_report = R"({"iterations":)" + std::to_string(seed) + "}";
  r.features = std::string("\0\1\2feat", 7) + std::to_string(seed);
  r.histograms = std::string("\0hist", 5) + std::to_string(seed);
  r.seconds = 1.25 * seed;
  return r;
}

void expect_same(const ShapeRecord& a, const ShapeRecord& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.source_path, b.source_path);
  EXPECT_EQ(a.content_hash, b.content_hash);
  EXPECT_EQ(a.settings, b.settings);
  EXPECT_EQ(a.label, b.label);
  EXPECT_EQ(a.ok, b.ok);
  EXPECT_EQ(a.error, b.error);
  ASSERT_EQ(a.V.rows(), b.V.rows());
  ASSERT_EQ(a.F.rows(), b.F.rows());
  EXPECT_TRUE((a.V.array() == b.V.array()).all());  // bit-exact
  EXPECT_TRUE((a.F.array() == b.F.array()).all());
  EXPECT_EQ(a.pose_report, b.pose_report);
  EXPECT_EQ(a.features, b.features);
  EXPECT_EQ(a.histograms, b.histograms);
  EXPECT_EQ(a.seconds, b.seconds);
}

/// Runs SQL on the file directly, bypassing ShapeDatabase.
void raw_sql(const fs::path& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* message = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message);
  const std::string text = message ? message : "";
  sqlite3_free(message);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << text;
}

}  // namespace

TEST(ShapeDatabaseHash, Sha256KnownValues) {
  using unfold::retrieval::sha256_hex;
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST_F(ShapeDatabaseTest, FileSha256MatchesInMemoryHashAndRejectsMissingFile) {
  std::string bytes;
  for (unsigned i = 0; i < 3000000u; ++i) bytes.push_back(static_cast<char>(i * 7919u % 251u));  // > 2 chunks
  const fs::path file = dir_ / "big.bin";
  std::ofstream(file, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  EXPECT_EQ(unfold::retrieval::file_sha256_hex(file), unfold::retrieval::sha256_hex(bytes));
  const std::string e = error_of([&] { unfold::retrieval::file_sha256_hex(dir_ / "nope.off"); });
  EXPECT_NE(e.find((dir_ / "nope.off").string() + ": cannot open"), std::string::npos) << e;
  EXPECT_NE(error_of([&] { unfold::retrieval::file_sha256_hex(dir_); }).find("is a directory"), std::string::npos);
}

TEST(ShapeDatabaseNames, NaturalOrderAndShapeName) {
  using unfold::retrieval::natural_less;
  std::vector<std::string> names = {"b10.obj", "b2.obj", "b1.obj", "a.obj", "b02.obj", "b100.obj", "b2a.obj", "b", "c1"};
  std::sort(names.begin(), names.end(), [](const std::string& a, const std::string& b) { return natural_less(a, b); });
  EXPECT_EQ(names, (std::vector<std::string>{"a.obj", "b", "b1.obj", "b02.obj", "b2.obj", "b2a.obj", "b10.obj",
                                             "b100.obj", "c1"}));
  EXPECT_FALSE(natural_less("b2", "b2"));
  EXPECT_TRUE(natural_less("b02", "b2") != natural_less("b2", "b02"));  // strict total order
  EXPECT_EQ(unfold::retrieval::shape_name("data/McGill/b0.obj.xz"), "b0.obj");
  EXPECT_EQ(unfold::retrieval::shape_name("x/y.off.gz"), "y.off");
  EXPECT_EQ(unfold::retrieval::shape_name("y.ply"), "y.ply");
}

TEST_F(ShapeDatabaseTest, RoundTripIsExactAndSurvivesReopen) {
  const fs::path path = dir_ / "shapes.db";
  ShapeRecord a = make_record("b0.obj", 1, 50, 40);
  ShapeRecord failed;
  failed.name = "b1.obj";
  failed.source_path = "b1.obj";
  failed.content_hash = "h";
  failed.settings = "{}";
  failed.ok = false;
  failed.error = "b1.obj: the surface is not closed";
  {
    ShapeDatabase db = ShapeDatabase::open(path, Mode::read_write_create);
    const std::int64_t id = db.put(a);
    EXPECT_GT(id, 0);
    db.put(failed);
    EXPECT_EQ(db.size(), 2u);
  }
  ShapeDatabase db = ShapeDatabase::open(path, Mode::read_only);
  EXPECT_TRUE(db.read_only());
  auto got = db.shape("b0.obj");
  ASSERT_TRUE(got);
  expect_same(*got, a);
  auto bad = db.shape("b1.obj");
  ASSERT_TRUE(bad);
  expect_same(*bad, failed);
  EXPECT_FALSE(db.shape("b2.obj"));
  EXPECT_EQ(db.integrity_check(), "ok");
  // Writing through a read-only handle is refused.
  EXPECT_NE(error_of([&] { db.put(a); }).find("read-only"), std::string::npos);
}

TEST_F(ShapeDatabaseTest, ContainsMatchesNameHashAndSettings) {
  ShapeDatabase db = ShapeDatabase::open(dir_ / "s.db", Mode::read_write_create);
  const ShapeRecord r = make_record("b3.off", 3);
  EXPECT_FALSE(db.contains(r.name, r.content_hash, r.settings));
  db.put(r);
  EXPECT_TRUE(db.contains(r.name, r.content_hash, r.settings));
  EXPECT_FALSE(db.contains(r.name, "otherhash", r.settings));
  EXPECT_FALSE(db.contains(r.name, r.content_hash, R"({"method":"cmds"})"));
  EXPECT_FALSE(db.contains("b4.off", r.content_hash, r.settings));
  // The same file indexed again with the same settings: still one row.
  db.put(r);
  EXPECT_EQ(db.size(), 1u);
  EXPECT_TRUE(db.contains(r.name, r.content_hash, r.settings, /*failed_too=*/false));
  // A failed row counts unless failed rows are excluded (`unfold index --retry-failed`).
  ShapeRecord failed = r;
  failed.name = "b7.off";
  failed.ok = false;
  failed.error = "b7.off: input tet 3 is degenerate";
  db.put(failed);
  EXPECT_TRUE(db.contains(failed.name, failed.content_hash, failed.settings));
  EXPECT_FALSE(db.contains(failed.name, failed.content_hash, failed.settings, /*failed_too=*/false));
}

TEST_F(ShapeDatabaseTest, PutReplacesTheRowOfTheSameNameKeepingItsId) {
  ShapeDatabase db = ShapeDatabase::open(dir_ / "s.db", Mode::read_write_create);
  const ShapeRecord old_record = make_record("b5.obj", 5);
  const std::int64_t id = db.put(old_record);
  db.put(make_record("b6.obj", 6));
  ShapeRecord changed = make_record("b5.obj", 9, 4, 2);  // new content hash, other geometry
  changed.histograms.clear();
  EXPECT_EQ(db.put(changed), id);
  EXPECT_EQ(db.size(), 2u);
  EXPECT_FALSE(db.contains("b5.obj", old_record.content_hash, old_record.settings));
  EXPECT_TRUE(db.contains("b5.obj", changed.content_hash, changed.settings));
  auto got = db.shape("b5.obj");
  ASSERT_TRUE(got);
  EXPECT_EQ(got->id, id);
  expect_same(*got, changed);
}

TEST_F(ShapeDatabaseTest, ShapesAreInNaturalOrderWithTheRequestedColumns) {
  ShapeDatabase db = ShapeDatabase::open(dir_ / "s.db", Mode::read_write_create);
  for (int i : {10, 2, 1, 100, 20}) db.put(make_record("b" + std::to_string(i) + ".obj", i));
  const auto summary = db.shapes();
  ASSERT_EQ(summary.size(), 5u);
  std::vector<std::string> names;
  for (const auto& r : summary) names.push_back(r.name);
  EXPECT_EQ(names, (std::vector<std::string>{"b1.obj", "b2.obj", "b10.obj", "b20.obj", "b100.obj"}));
  EXPECT_EQ(summary[2].content_hash, "hash10");
  EXPECT_EQ(summary[2].label, "class1");
  EXPECT_EQ(summary[2].seconds, 12.5);
  EXPECT_EQ(summary[2].V.size(), 0);
  // The counts come with the summary, without the geometry.
  EXPECT_EQ(summary[2].num_vertices, make_record("b10.obj", 10).V.rows());
  EXPECT_EQ(summary[2].num_faces, make_record("b10.obj", 10).F.rows());
  EXPECT_GT(summary[2].num_faces, 0);
  EXPECT_TRUE(summary[2].histograms.empty());
  EXPECT_TRUE(summary[2].pose_report.empty());

  const auto hist = db.shapes(Columns::histograms);
  EXPECT_EQ(hist[2].histograms, make_record("b10.obj", 10).histograms);
  EXPECT_TRUE(hist[2].features.empty());
  EXPECT_EQ(hist[2].V.size(), 0);

  const auto all = db.shapes(Columns::all);
  expect_same(all[3], make_record("b20.obj", 20));
  const auto geo = db.shapes(Columns::geometry | Columns::features);
  EXPECT_EQ(geo[0].V.rows(), 7);
  EXPECT_FALSE(geo[0].features.empty());
  EXPECT_TRUE(geo[0].histograms.empty());
}

// Labels set together are set in one transaction: all of them, or none when one names no shape.
TEST_F(ShapeDatabaseTest, SetLabelsIsAllOrNothing) {
  ShapeDatabase db = ShapeDatabase::open(dir_ / "s.db", Mode::read_write_create);
  for (int i : {1, 2, 3}) db.put(make_record("b" + std::to_string(i) + ".obj", i));
  db.set_labels({{"b1.obj", "cats"}, {"b3.obj", "dogs"}});
  EXPECT_EQ(db.shape("b1.obj", Columns::summary)->label, "cats");
  EXPECT_EQ(db.shape("b2.obj", Columns::summary)->label, make_record("b2.obj", 2).label);
  EXPECT_EQ(db.shape("b3.obj", Columns::summary)->label, "dogs");
  EXPECT_THROW(db.set_labels({{"b2.obj", "birds"}, {"none.obj", "fish"}}), unfold::Error);
  EXPECT_EQ(db.shape("b2.obj", Columns::summary)->label, make_record("b2.obj", 2).label);  // rolled back
  db.set_label("b2.obj", "");
  EXPECT_EQ(db.shape("b2.obj", Columns::summary)->label, "");
  db.set_labels({});
}

TEST_F(ShapeDatabaseTest, ReadersLeaveNoWalFilesBehind) {
  const fs::path p = dir_ / "r.db";
  { ShapeDatabase::open(p, Mode::read_write_create).put(make_record("b1.obj", 1)); }
  ASSERT_FALSE(fs::exists(p.string() + "-wal"));  // the writer's last close removes them
  {
    ShapeDatabase db = ShapeDatabase::open(p, Mode::read_only);
    EXPECT_EQ(db.shapes().size(), 1u);
    EXPECT_THROW(db.put(make_record("b2.obj", 2)), std::exception);
  }
  EXPECT_FALSE(fs::exists(p.string() + "-wal"));
  EXPECT_FALSE(fs::exists(p.string() + "-shm"));
}

namespace {
// Header bytes 18 and 19 of an SQLite file: 2 in WAL mode, 1 with the rollback journal.
int journal_format(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  char header[20] = {};
  in.read(header, sizeof header);
  return header[18] == header[19] ? header[18] : -1;
}
}  // namespace

// A database at rest (WAL mode, no -wal or -shm file) is read by a process that may not write it
// or its folder without either: SQLite's own read-only open needs the -shm file, so one in such a
// folder was unreadable ("attempt to write a readonly database"), and readers of a read-only
// file left -wal and -shm files behind. A database in rollback mode (made elsewhere) reads as
// before. The reader here is `nobody` (the tests run as root, which may write anywhere).
TEST_F(ShapeDatabaseTest, DatabasesAtRestCanBeReadWithoutWritingTheirFolder) {
  const fs::path ro = dir_ / "ro", rollback = ro / "rollback.db", wal = ro / "wal.db";
  fs::create_directories(ro);
  {
    ShapeDatabase::open(rollback, Mode::read_write_create).put(make_record("b1.obj", 1));
    raw_sql(rollback, "PRAGMA journal_mode = DELETE");
  }
  ASSERT_EQ(journal_format(rollback), 1);
  { ShapeDatabase::open(wal, Mode::read_write_create).put(make_record("b2.obj", 2)); }
  ASSERT_EQ(journal_format(wal), 2);
  ASSERT_FALSE(fs::exists(wal.string() + "-wal"));
  if (::geteuid() != 0 || !fs::exists("/usr/bin/setpriv")) GTEST_SKIP() << "needs root and setpriv to read as nobody";
  fs::permissions(dir_, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                            fs::perms::others_read | fs::perms::others_exec);
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read | fs::perms::group_exec |
                          fs::perms::others_read | fs::perms::others_exec);  // 0555: nobody may not write it
  for (const fs::path& db : {rollback, wal}) {
    int status = 0;
    const std::string out = unfold::testing::run_command(
        "/usr/bin/setpriv --reuid=65534 --regid=65534 --clear-groups " + std::string(UNFOLD_CLI_PATH) + " list --db " +
            db.string(),
        status);
    EXPECT_EQ(status, 0) << db << ": " << out;
    EXPECT_NE(out.find(db == rollback ? "b1.obj" : "b2.obj"), std::string::npos) << out;
  }
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(ro)) ++entries;
  EXPECT_EQ(entries, 2);  // no -wal, -shm or -journal files
  fs::permissions(ro, fs::perms::owner_all);
}

TEST_F(ShapeDatabaseTest, HistogramsAndMeta) {
  ShapeDatabase db = ShapeDatabase::open(dir_ / "s.db", Mode::read_write_create);
  const std::int64_t a = db.put(make_record("a.obj", 1)), b = db.put(make_record("b.obj", 2));
  db.set_histograms(a, std::string("\0\xff", 2));
  EXPECT_EQ(db.shape("a.obj", Columns::histograms)->histograms, std::string("\0\xff", 2));
  db.set_histograms({{a, "HA"}, {b, "HB"}});
  EXPECT_EQ(db.shape("a.obj")->histograms, "HA");
  EXPECT_EQ(db.shape("b.obj")->histograms, "HB");
  // A batch with an unknown id changes nothing.
  const std::string e = error_of([&] { db.set_histograms({{a, "XA"}, {987654, "X"}}); });
  EXPECT_NE(e.find("no shape with id 987654"), std::string::npos) << e;
  EXPECT_EQ(db.shape("a.obj")->histograms, "HA");

  EXPECT_FALSE(db.meta("codebook"));
  db.set_meta("codebook", std::string("\0\1\2", 3));
  db.set_meta("settings", "{}");
  db.set_meta("settings", R"({"k":1})");
  EXPECT_EQ(*db.meta("codebook"), std::string("\0\1\2", 3));
  EXPECT_EQ(*db.meta("settings"), R"({"k":1})");
  EXPECT_EQ(db.meta_keys(), (std::vector<std::string>{"codebook", "settings"}));

  // Histograms and meta values in one transaction (a vocabulary and the histograms made with it):
  // a failed batch writes neither.
  const std::string e2 = error_of([&] { db.set_histograms({{b, "YB"}, {987654, "Y"}}, {{"codebook", "new"}}); });
  EXPECT_NE(e2.find("no shape with id 987654"), std::string::npos) << e2;
  EXPECT_EQ(*db.meta("codebook"), std::string("\0\1\2", 3));
  EXPECT_EQ(db.shape("b.obj")->histograms, "HB");
  db.set_histograms({{b, "YB"}}, {{"codebook", "new"}, {"trained on", "b"}});
  EXPECT_EQ(*db.meta("codebook"), "new");
  EXPECT_EQ(*db.meta("trained on"), "b");
  EXPECT_EQ(db.shape("b.obj")->histograms, "YB");
}

// A reader's snapshot: what another connection commits while it lives is not seen, afterwards it is.
TEST_F(ShapeDatabaseTest, ReadSnapshotSeesOneCommittedState) {
  ShapeDatabase writer = ShapeDatabase::open(dir_ / "s.db", Mode::read_write_create);
  writer.set_meta("vocabulary", "old");
  const ShapeDatabase reader = ShapeDatabase::open(dir_ / "s.db", Mode::read_only);
  {
    const ShapeDatabase::ReadSnapshot snapshot(reader);
    writer.set_meta("vocabulary", "new");
    EXPECT_EQ(*reader.meta("vocabulary"), "old");
    writer.put(make_record("late.obj", 1));
    EXPECT_EQ(reader.size(), 0u);
  }
  EXPECT_EQ(*reader.meta("vocabulary"), "new");
  EXPECT_EQ(reader.size(), 1u);
}

TEST_F(ShapeDatabaseTest, PutRejectsBadRecordsAndWritesNothing) {
  ShapeDatabase db = ShapeDatabase::open(dir_ / "s.db", Mode::read_write_create);
  ShapeRecord r = make_record("x.obj", 1);
  r.F(0, 0) = 7;  // n = 7
  EXPECT_NE(error_of([&] { db.put(r); }).find("outside 0..6"), std::string::npos);
  r = make_record("x.obj", 1);
  r.V.resize(3, 2);
  EXPECT_NE(error_of([&] { db.put(r); }).find("expected n x 3"), std::string::npos);
  r = make_record("", 1);
  EXPECT_NE(error_of([&] { db.put(r); }).find("empty name"), std::string::npos);
  EXPECT_EQ(db.size(), 0u);
}

TEST_F(ShapeDatabaseTest, MergeCopiesShapesAndMetaWithDeterministicConflicts) {
  const fs::path pa = dir_ / "a.db", pb = dir_ / "b.db", pall = dir_ / "all.db";
  {
    ShapeDatabase a = ShapeDatabase::open(pa, Mode::read_write_create);
    a.put(make_record("b1.obj", 1));
    a.put(make_record("b2.obj", 2));
    ShapeRecord failed_in_a = make_record("b3.obj", 3);
    failed_in_a.ok = false;
    failed_in_a.error = "boom";
    a.put(failed_in_a);
    a.put(make_record("b4.obj", 4));
    a.set_meta("settings", "S");
    a.set_meta("codebook", "CA");
  }
  {
    ShapeDatabase b = ShapeDatabase::open(pb, Mode::read_write_create);
    b.put(make_record("b10.obj", 10));
    b.put(make_record("b2.obj", 2));          // identical input: kept
    b.put(make_record("b3.obj", 33));         // ok beats failed: replaces
    ShapeRecord failed_in_b = make_record("b4.obj", 44);
    failed_in_b.ok = false;
    b.put(failed_in_b);                        // failed loses against ok: kept
    ShapeRecord changed = make_record("b1.obj", 11);  // other hash: the other database wins
    b.put(changed);
    b.set_meta("settings", "S");
    b.set_meta("codebook", "CB");
    b.set_meta("extra", "E");
  }
  ShapeDatabase all = ShapeDatabase::open(pall, Mode::read_write_create);
  auto s1 = all.merge_from(pa);
  EXPECT_EQ(s1.added, 4);
  EXPECT_EQ(s1.meta_copied, 2);
  auto s2 = all.merge_from(pb);
  EXPECT_EQ(s2.added, 1);
  EXPECT_EQ(s2.replaced, 2);  // b1 (changed hash), b3 (ok beats failed)
  EXPECT_EQ(s2.kept, 2);      // b2 (same input), b4 (ok kept)
  EXPECT_TRUE(s1.other_inputs.empty());
  // The names whose two rows come from other files, one of them now gone, in b.db's order: b3, b4, b1 (b2 is equal).
  EXPECT_EQ(s2.other_inputs, (std::vector<std::string>{"b3.obj", "b4.obj", "b1.obj"}));
  EXPECT_EQ(s2.meta_copied, 1);
  EXPECT_EQ(s2.meta_conflicts, (std::vector<std::string>{"codebook"}));
  EXPECT_EQ(*all.meta("codebook"), "CA");
  EXPECT_EQ(*all.meta("extra"), "E");

  const auto rows = all.shapes(Columns::all);
  ASSERT_EQ(rows.size(), 5u);
  expect_same(rows[0], make_record("b1.obj", 11));
  expect_same(rows[1], make_record("b2.obj", 2));
  expect_same(rows[2], make_record("b3.obj", 33));
  expect_same(rows[3], make_record("b4.obj", 4));
  expect_same(rows[4], make_record("b10.obj", 10));

  // Merging again changes nothing.
  auto s3 = all.merge_from(pb);
  EXPECT_EQ(s3.added + s3.replaced, 0);
  EXPECT_EQ(all.size(), 5u);
  // Into itself / from a missing file: errors naming the other file.
  EXPECT_NE(error_of([&] { all.merge_from(pall); }).find("into itself"), std::string::npos);
  const std::string e = error_of([&] { all.merge_from(dir_ / "missing.db"); });
  EXPECT_EQ(e, (dir_ / "missing.db").string() + ": cannot open file (no such file or directory)");
}

TEST_F(ShapeDatabaseTest, OpenErrors) {
  // Missing file in read-only mode.
  const fs::path missing = dir_ / "missing.db";
  EXPECT_EQ(error_of([&] { ShapeDatabase::open(missing, Mode::read_only); }), missing.string() + ": cannot open file (no such file or directory)");
  EXPECT_FALSE(fs::exists(missing));
  // Not an SQLite file: rejected in both modes, and left untouched.
  const fs::path text = dir_ / "notes.db";
  const std::string content = "this is a text file, certainly not an SQLite database; it is long enough.\n";
  std::ofstream(text) << content;
  for (Mode mode : {Mode::read_only, Mode::read_write_create}) {
    const std::string e = error_of([&] { ShapeDatabase::open(text, mode); });
    EXPECT_EQ(e, text.string() + ": not an SQLite database (not a shape database)");
  }
  std::ifstream in(text);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), content);
  // An SQLite database of something else.
  const fs::path foreign = dir_ / "foreign.db";
  raw_sql(foreign, "CREATE TABLE t(x); INSERT INTO t VALUES(1);");
  EXPECT_NE(error_of([&] { ShapeDatabase::open(foreign, Mode::read_write_create); })
                .find("not an unfold shape database"),
            std::string::npos);
  // Another schema version.
  const fs::path future = dir_ / "future.db";
  ShapeDatabase::open(future, Mode::read_write_create);
  raw_sql(future, "PRAGMA user_version = 7;");
  EXPECT_EQ(error_of([&] { ShapeDatabase::open(future, Mode::read_only); }),
            future.string() + ": shape database schema version 7, this build reads version 1");
  // A directory, a missing folder.
  EXPECT_NE(error_of([&] { ShapeDatabase::open(dir_, Mode::read_only); }).find("is a directory"), std::string::npos);
  EXPECT_NE(error_of([&] { ShapeDatabase::open(dir_ / "no" / "s.db", Mode::read_write_create); }).find("does not exist"),
            std::string::npos);
}

TEST_F(ShapeDatabaseTest, CorruptGeometryIsReported) {
  const fs::path path = dir_ / "s.db";
  ShapeDatabase::open(path, Mode::read_write_create).put(make_record("b1.obj", 1));
  // A face index out of range (blob length still right: the CHECK constraint guards lengths).
  raw_sql(path, "UPDATE shapes SET faces = x'" + std::string(2 * (12 * 5 - 4), '0') + "E8030000'");
  ShapeDatabase db = ShapeDatabase::open(path, Mode::read_only);
  const std::string e = error_of([&] { db.shapes(Columns::geometry); });
  EXPECT_EQ(e, path.string() + ": shape 'b1.obj': corrupt geometry: face 4 has vertex index 1000 outside 0..6");
  EXPECT_NO_THROW(db.shapes());  // the summary does not read the geometry
  // A blob whose length disagrees with the count cannot even be written.
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  EXPECT_NE(sqlite3_exec(raw, "UPDATE shapes SET vertices = x'00'", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(raw);
}

TEST_F(ShapeDatabaseTest, SurvivesSigkillOfAWriter) {
  const fs::path path = dir_ / "crash.db";
  ShapeDatabase::open(path, Mode::read_write_create);  // schema exists before the child starts
  constexpr int kVertices = 4000;                      // ~100 KB per row: kills land mid-write

  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      ShapeDatabase db = ShapeDatabase::open(path, Mode::read_write_create);
      for (int i = 0; i < 100000; ++i) {
        const std::int64_t id = db.put(make_record("s" + std::to_string(i), i, kVertices, kVertices));
        if (i % 5 == 4) db.set_histograms({{id, "H" + std::to_string(i)}, {1, "H0"}});
      }
    } catch (...) {
      _exit(2);
    }
    _exit(0);
  }

  // Wait until a good number of rows is committed, then kill the writer without warning.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  std::size_t seen = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    seen = ShapeDatabase::open(path, Mode::read_only).size();
    if (seen >= 25) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(3));
  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the writer ended on its own with status " << status;
  ASSERT_GE(seen, 25u) << "the writer was too slow";

  // Reopen: every row complete and exactly what was written, names 0..k-1 without gaps.
  ShapeDatabase db = ShapeDatabase::open(path, Mode::read_write_create);
  EXPECT_EQ(db.integrity_check(), "ok");
  const auto rows = db.shapes(Columns::all);
  ASSERT_GE(rows.size(), seen);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ShapeRecord expected = make_record("s" + std::to_string(i), static_cast<int>(i), kVertices, kVertices);
    if (i == 0 && rows.size() > 5) expected.histograms = "H0";
    if (i % 5 == 4 && i + 1 < rows.size()) expected.histograms = "H" + std::to_string(i);
    ASSERT_EQ(rows[i].name, expected.name);
    if (i % 5 == 4 && i + 1 == rows.size()) {
      // Killed between the put and its histogram update: either state is consistent.
      if (rows[i].histograms != expected.histograms) expected.histograms = "H" + std::to_string(i);
    }
    expect_same(rows[i], expected);
  }
  // The database stays usable.
  db.put(make_record("after", 1));
  EXPECT_TRUE(db.shape("after"));
}

#pragma once
// The shape database: one SQLite file holding the indexed shapes of a retrieval collection (their
// canonical poses, pose reports, features, histograms) plus free-form metadata (a codebook, the
// index settings, ...). Written by `unfold index` (resumable: one transaction per shape, so a
// killed run loses nothing that was committed) and `unfold merge`, read by `unfold query` and
// `unfold benchmark`.
//
// File format (schema version 1, `PRAGMA user_version = 1`, `PRAGMA application_id = 0x554E4644`
// "UNFD"; WAL journal, synchronous = FULL, busy timeout 30 s):
//   shapes(id INTEGER PRIMARY KEY, name TEXT UNIQUE, source_path, content_hash, settings, label,
//          ok, error, num_vertices, num_faces, vertices BLOB, faces BLOB, pose_report, features
//          BLOB, histograms BLOB, seconds)
//   meta(key TEXT PRIMARY KEY, value BLOB)
// `vertices` is num_vertices x 3 little-endian float64, row-major (x0 y0 z0 x1 ...); `faces` is
// num_faces x 3 little-endian int32, row-major. CHECK constraints tie the blob lengths to the counts.
//
// One row per shape *name* (the file name without .gz/.xz): a database is one collection indexed
// with one set of settings. put() of a name that exists replaces that row (keeping its id), whatever
// its hash or settings were; contains() tells whether the stored row already matches a file's
// content hash and settings, so `unfold index` can skip it.
//
// Thread safety: a ShapeDatabase (one SQLite connection whose transactions are per call) must be
// used by one thread at a time, const methods included (calls from two threads would interleave
// their transactions). Separate ShapeDatabase objects on the same file, in one
// process or several, may be used concurrently: SQLite's locking serializes writers (waiting up to
// the busy timeout) and WAL lets readers run during a write. Do not carry an open ShapeDatabase
// across fork(); open a new one in the child.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace unfold::retrieval {

/// SHA-256 of the bytes as 64 lower-case hex digits.
std::string sha256_hex(std::string_view bytes);

/// SHA-256 of a file's raw bytes (not decompressed: a .xz file hashes as stored), read in 1 MiB
/// chunks. Throws unfold::Error(path, "...") when the file cannot be opened or read.
std::string file_sha256_hex(const std::filesystem::path& path);

/// Natural order of names: runs of decimal digits compare as numbers ("b2" < "b10" < "b10a"),
/// everything else bytewise. Names that differ only in leading zeros ("b01", "b1") are ordered
/// bytewise, so this is a strict total order (equal only for equal strings).
bool natural_less(std::string_view a, std::string_view b);

/// The shape name used as the database key: the file name without directories and without a
/// trailing .gz or .xz, e.g. "data/McGill/b0.obj.xz" -> "b0.obj".
std::string shape_name(const std::filesystem::path& path);

/// One indexed shape (one row of the database).
struct ShapeRecord {
  std::int64_t id = 0;        ///< row id, assigned by put(); ignored by put()
  std::string name;           ///< the key: file name without .xz/.gz, e.g. "b0.obj"; not empty
  std::string source_path;    ///< the file that was indexed, as given
  std::string content_hash;   ///< file_sha256_hex of the source file
  std::string settings;       ///< JSON text of the index settings (method, alpha, solver, ...)
  std::string label;          ///< class of the shape; empty = unclassified
  bool ok = false;            ///< false: indexing failed, `error` says why, V/F/blobs usually empty
  std::string error;          ///< the error message of a failed shape, empty when ok
  Eigen::MatrixXd V;          ///< canonical pose, n x 3 (or empty)
  Eigen::MatrixXi F;          ///< its faces, m x 3, indices 0..n-1 (or empty)
  std::string pose_report;    ///< JSON text
  std::string features;       ///< opaque blob (e.g. local descriptors)
  std::string histograms;     ///< opaque blob (e.g. bag-of-features histograms)
  double seconds = 0;         ///< wall-clock time spent indexing, finite
  /// Stored vertex and face counts of the pose, loaded with the summary (so a listing needs no
  /// geometry); put() ignores them and stores V.rows() and F.rows().
  std::int64_t num_vertices = 0, num_faces = 0;
};

/// Which columns shapes() and shape() load, as flags. The summary (id, name, source_path,
/// content_hash, settings, label, ok, error, seconds, num_vertices, num_faces) is always loaded; the rest stays empty
/// unless asked for.
enum class Columns : unsigned {
  summary = 0,
  geometry = 1u << 0,     ///< V and F
  pose_report = 1u << 1,
  features = 1u << 2,
  histograms = 1u << 3,
  all = 0xFu,
};
constexpr Columns operator|(Columns a, Columns b) {
  return static_cast<Columns>(static_cast<unsigned>(a) | static_cast<unsigned>(b));
}
/// true when `set` includes every flag of `flag`.
constexpr bool has(Columns set, Columns flag) {
  return (static_cast<unsigned>(set) & static_cast<unsigned>(flag)) == static_cast<unsigned>(flag);
}

/// What merge_from did.
struct MergeSummary {
  int added = 0;     ///< shapes whose name was new
  int replaced = 0;  ///< existing rows overwritten by the other database's row
  int kept = 0;      ///< existing rows kept (the other database's row lost the conflict)
  /// Names in both whose rows come from different files (other content hashes): one of the two
  /// shapes is gone from the result (replaced or kept as above), so callers should say so.
  std::vector<std::string> other_inputs;
  int meta_copied = 0;                     ///< meta keys copied (absent here before)
  std::vector<std::string> meta_conflicts; ///< meta keys present in both with different values (ours kept)
};

/// One open shape database file (the format above): shapes, metadata and their transactions.
class ShapeDatabase {
 public:
  enum class Mode { read_only, read_write_create };
  static constexpr int schema_version = 1;

  /// Opens (read_write_create: creates when missing or empty) a shape database. Throws
  /// unfold::Error(path, "...") for a missing file in read_only mode, a directory, a file that is
  /// not an SQLite database, an SQLite database that is not a shape database, another schema
  /// version, or any SQLite failure. Never modifies a file it rejects.
  static ShapeDatabase open(const std::filesystem::path& path, Mode mode);

  ShapeDatabase(ShapeDatabase&&) noexcept;
  ShapeDatabase& operator=(ShapeDatabase&&) noexcept;
  ~ShapeDatabase();

  const std::filesystem::path& path() const;
  bool read_only() const;

  /// true when a row named `name` exists with this content hash and these settings (exact string
  /// comparison), failed rows included (they record that this input fails with these settings)
  /// unless `failed_too` is false.
  bool contains(std::string_view name, std::string_view content_hash, std::string_view settings,
                bool failed_too = true) const;

  /// Inserts the record, or replaces the row with the same name (all columns, id kept), in one
  /// transaction; returns the row id. Throws unfold::Error(path, "...") on an empty name, V not
  /// n x 3, F not m x 3 or with indices outside 0..n-1, non-finite seconds, a read-only database or
  /// an SQLite failure (nothing is written then).
  std::int64_t put(const ShapeRecord& record);

  /// All shapes in natural order of their names (natural_less), with the requested columns.
  /// Throws unfold::Error(path, "shape 'NAME': ...") on corrupt geometry.
  std::vector<ShapeRecord> shapes(Columns which = Columns::summary) const;

  /// The shape with this name, or nullopt.
  std::optional<ShapeRecord> shape(std::string_view name, Columns which = Columns::all) const;

  /// Number of shapes (rows), failed ones included.
  std::size_t size() const;

  /// Replaces the histograms blob of row `id` (one transaction). Throws when there is no such row.
  void set_histograms(std::int64_t id, std::string blob);
  /// Same for many rows, and sets the metadata values `meta` (key, value), in one transaction: all
  /// are written or none, and no reader sees some of them without the others.
  void set_histograms(const std::vector<std::pair<std::int64_t, std::string>>& blobs,
                      const std::vector<std::pair<std::string, std::string>>& meta = {});

  /// Sets the class label of the shape `name` (empty = unclassified); one statement. A label
  /// enters no pose, descriptor or vocabulary, so nothing else changes. Throws when there is no
  /// such shape.
  void set_label(std::string_view name, std::string_view label);
  /// The same for (name, label) pairs, all in one transaction: all are set or, when one names no
  /// shape (which throws), none.
  void set_labels(const std::vector<std::pair<std::string, std::string>>& name_labels);

  /// Sets (inserts or replaces) a metadata value; one transaction.
  void set_meta(std::string_view key, std::string_view value);
  /// The metadata value of `key`, or nullopt.
  std::optional<std::string> meta(std::string_view key) const;
  /// All metadata keys, sorted bytewise.
  std::vector<std::string> meta_keys() const;

  /// Copies every shape and metadata entry of the database at `other` (opened read-only, so it is
  /// validated like open()) into this one, in one transaction (all or nothing). Conflicts, resolved
  /// the same way whatever the rows' ids or order:
  ///  - a name present in both: an ok row beats a failed one; otherwise, when content hash and
  ///    settings are equal, our row is kept (so merging twice changes nothing); otherwise the other
  ///    database's row replaces ours, like put() (the later merge wins). Ids are not copied.
  ///  - a meta key present in both with different values: ours is kept and the key is listed in
  ///    MergeSummary::meta_conflicts (the caller decides whether that is an error, e.g. two
  ///    different codebooks make the histograms incomparable). Absent keys are copied.
  /// Throws unfold::Error(other, "...") when `other` is this database's own file or cannot be opened.
  MergeSummary merge_from(const std::filesystem::path& other);

  /// SQLite's `PRAGMA integrity_check`: "ok", or the problems found, one per line.
  std::string integrity_check() const;

  /// Keeps one read transaction open while it lives: every read of this database in that time
  /// sees the same committed state, whatever another process commits meanwhile (a vocabulary and
  /// the histograms made with it, read one after the other, belong together). Not for use
  /// around writes of this connection.
  class ReadSnapshot {
   public:
    explicit ReadSnapshot(const ShapeDatabase& db);
    ~ReadSnapshot();
    ReadSnapshot(const ReadSnapshot&) = delete;
    ReadSnapshot& operator=(const ReadSnapshot&) = delete;

   private:
    const ShapeDatabase& db_;
    bool owns_ = false;  // false inside a Batch, whose transaction already gives one view
  };

  /// Makes every change of this connection until commit() one transaction: when the Batch ends
  /// without commit() (an exception), the database is as it was before it began. For commands
  /// that must not leave a database half-changed (merge: an input found corrupt after others were
  /// merged, or a vocabulary that cannot be trained, left shapes without histograms, which no
  /// query could use). The write lock is held from the start to the commit.
  class Batch {
   public:
    explicit Batch(ShapeDatabase& db);
    ~Batch();
    Batch(const Batch&) = delete;
    Batch& operator=(const Batch&) = delete;
    /// Commits every change since the Batch began; later writes are their own transactions again.
    void commit();

   private:
    ShapeDatabase& db_;
    bool done_ = false;
  };

 private:
  struct Impl;
  explicit ShapeDatabase(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace unfold::retrieval

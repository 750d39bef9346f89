// The shape database on top of the SQLite C API; SHA-256 through OpenSSL EVP.
#include "unfold/retrieval/shape_database.hpp"

#include <openssl/evp.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <system_error>

#include "unfold/common/error.hpp"

namespace fs = std::filesystem;

namespace unfold::retrieval {

// ---------------------------------------------------------------------------------------------
// Hashing and names
// ---------------------------------------------------------------------------------------------
namespace {

struct DigestContext {
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  DigestContext() {
    if (!ctx || EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr) != 1)
      throw Error("sha256", "cannot initialize OpenSSL SHA-256");
  }
  ~DigestContext() { EVP_MD_CTX_free(ctx); }
  DigestContext(const DigestContext&) = delete;
  DigestContext& operator=(const DigestContext&) = delete;

  void update(const void* data, std::size_t size) {
    if (size > 0 && EVP_DigestUpdate(ctx, data, size) != 1) throw Error("sha256", "OpenSSL SHA-256 update failed");
  }
  std::string hex() {
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int length = 0;
    if (EVP_DigestFinal_ex(ctx, digest, &length) != 1) throw Error("sha256", "OpenSSL SHA-256 final failed");
    static const char* digits = "0123456789abcdef";
    std::string out(2 * length, '0');
    for (unsigned int i = 0; i < length; ++i) {
      out[2 * i] = digits[digest[i] >> 4];
      out[2 * i + 1] = digits[digest[i] & 15];
    }
    return out;
  }
};

}  // namespace

std::string sha256_hex(std::string_view bytes) {
  DigestContext digest;
  digest.update(bytes.data(), bytes.size());
  return digest.hex();
}

std::string file_sha256_hex(const fs::path& path) {
  std::error_code ec;
  // The messages of io's readers, so every command reports an unreadable input alike.
  if (fs::is_directory(path, ec)) throw Error(path.string(), "cannot open file (it is a directory)");
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) {
    std::string why = std::strerror(errno);
    if (!why.empty()) why[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(why[0])));
    throw Error(path.string(), "cannot open file (" + why + ")");
  }
  struct Closer {
    std::FILE* f;
    ~Closer() { std::fclose(f); }
  } closer{file};
  DigestContext digest;
  std::vector<char> buffer(1 << 20);
  for (;;) {
    const std::size_t got = std::fread(buffer.data(), 1, buffer.size(), file);
    digest.update(buffer.data(), got);
    if (got < buffer.size()) {
      if (std::ferror(file)) throw Error(path.string(), std::string("cannot read: ") + std::strerror(errno));
      break;
    }
  }
  return digest.hex();
}

bool natural_less(std::string_view a, std::string_view b) {
  auto is_digit = [](char c) { return c >= '0' && c <= '9'; };
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (is_digit(a[i]) && is_digit(b[j])) {
      std::size_t i_end = i, j_end = j;
      while (i_end < a.size() && is_digit(a[i_end])) ++i_end;
      while (j_end < b.size() && is_digit(b[j_end])) ++j_end;
      std::size_t i_sig = i, j_sig = j;  // skip leading zeros
      while (i_sig + 1 < i_end && a[i_sig] == '0') ++i_sig;
      while (j_sig + 1 < j_end && b[j_sig] == '0') ++j_sig;
      const std::string_view na = a.substr(i_sig, i_end - i_sig), nb = b.substr(j_sig, j_end - j_sig);
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      i = i_end;
      j = j_end;
    } else {
      if (a[i] != b[j]) return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
      ++i;
      ++j;
    }
  }
  if (i < a.size() || j < b.size()) return i == a.size();  // a proper prefix (in tokens) comes first
  return a < b;  // numerically equal (leading zeros differ) or identical: bytewise
}

std::string shape_name(const fs::path& path) {
  std::string name = path.filename().string();
  for (const char* suffix : {".gz", ".xz", ".GZ", ".XZ"}) {
    const std::size_t n = std::strlen(suffix);
    if (name.size() > n && name.compare(name.size() - n, n, suffix) == 0) {
      name.resize(name.size() - n);
      break;
    }
  }
  return name;
}

// ---------------------------------------------------------------------------------------------
// SQLite helpers
// ---------------------------------------------------------------------------------------------
namespace {

constexpr int kApplicationId = 0x554E4644;  // "UNFD"

const char* kSchema = R"sql(
CREATE TABLE shapes(
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  source_path TEXT NOT NULL,
  content_hash TEXT NOT NULL,
  settings TEXT NOT NULL,
  label TEXT NOT NULL,
  ok INTEGER NOT NULL CHECK (ok IN (0, 1)),
  error TEXT NOT NULL,
  num_vertices INTEGER NOT NULL CHECK (num_vertices >= 0),
  num_faces INTEGER NOT NULL CHECK (num_faces >= 0),
  vertices BLOB NOT NULL CHECK (length(vertices) = 24 * num_vertices),
  faces BLOB NOT NULL CHECK (length(faces) = 12 * num_faces),
  pose_report TEXT NOT NULL,
  features BLOB NOT NULL,
  histograms BLOB NOT NULL,
  seconds REAL NOT NULL
);
CREATE TABLE meta(key TEXT PRIMARY KEY, value BLOB NOT NULL) WITHOUT ROWID;
)sql";

// Columns in the order every SELECT of a whole row uses.
const char* kAllColumns =
    "id, name, source_path, content_hash, settings, label, ok, error, seconds, num_vertices, num_faces, "
    "vertices, faces, pose_report, features, histograms";

const char* kUpsert =
    "INSERT INTO shapes(name, source_path, content_hash, settings, label, ok, error, num_vertices, "
    "num_faces, vertices, faces, pose_report, features, histograms, seconds) "
    "VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15) "
    "ON CONFLICT(name) DO UPDATE SET source_path = excluded.source_path, content_hash = "
    "excluded.content_hash, settings = excluded.settings, label = excluded.label, ok = excluded.ok, "
    "error = excluded.error, num_vertices = excluded.num_vertices, num_faces = excluded.num_faces, "
    "vertices = excluded.vertices, faces = excluded.faces, pose_report = excluded.pose_report, "
    "features = excluded.features, histograms = excluded.histograms, seconds = excluded.seconds";

/// A prepared statement; reset on destruction so that a cached statement never holds a read lock.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& context, const char* sql) : db_(db), context_(context) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK)
      throw Error(context_, std::string("SQLite error: ") + sqlite3_errmsg(db));
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  void bind_text(int i, std::string_view text) {
    check(sqlite3_bind_text(stmt_, i, text.empty() ? "" : text.data(), static_cast<int>(text.size()),
                            SQLITE_TRANSIENT));
  }
  void bind_blob(int i, std::string_view blob) {
    // A null pointer would bind NULL; "" binds a zero-length blob.
    check(sqlite3_bind_blob(stmt_, i, blob.empty() ? "" : blob.data(), static_cast<int>(blob.size()),
                            SQLITE_TRANSIENT));
  }
  void bind_int(int i, std::int64_t value) { check(sqlite3_bind_int64(stmt_, i, value)); }
  void bind_double(int i, double value) { check(sqlite3_bind_double(stmt_, i, value)); }

  /// true: a row is available; false: done.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    const std::string message = sqlite3_errmsg(db_);
    sqlite3_reset(stmt_);
    throw Error(context_, "SQLite error: " + message);
  }
  void run() {
    while (step()) {
    }
  }
  void reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }

  std::int64_t column_int(int i) const { return sqlite3_column_int64(stmt_, i); }
  double column_double(int i) const { return sqlite3_column_double(stmt_, i); }
  int column_type(int i) const { return sqlite3_column_type(stmt_, i); }
  std::string column_text(int i) const {
    const auto* p = sqlite3_column_text(stmt_, i);
    const int n = sqlite3_column_bytes(stmt_, i);
    return p ? std::string(reinterpret_cast<const char*>(p), n) : std::string();
  }
  std::string column_blob(int i) const {
    const void* p = sqlite3_column_blob(stmt_, i);
    const int n = sqlite3_column_bytes(stmt_, i);
    return p ? std::string(static_cast<const char*>(p), n) : std::string();
  }
  std::string_view column_blob_view(int i) const {
    const void* p = sqlite3_column_blob(stmt_, i);
    const int n = sqlite3_column_bytes(stmt_, i);
    return p ? std::string_view(static_cast<const char*>(p), n) : std::string_view();
  }

 private:
  void check(int rc) {
    if (rc != SQLITE_OK) throw Error(context_, std::string("SQLite error: ") + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  std::string context_;
  sqlite3_stmt* stmt_ = nullptr;
};

void exec(sqlite3* db, const std::string& context, const char* sql) {
  char* message = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &message) != SQLITE_OK) {
    const std::string text = message ? message : sqlite3_errmsg(db);
    sqlite3_free(message);
    throw Error(context, "SQLite error: " + text);
  }
}

std::int64_t pragma_int(sqlite3* db, const std::string& context, const char* sql) {
  Statement s(db, context, sql);
  return s.step() ? s.column_int(0) : 0;
}

/// BEGIN IMMEDIATE ... COMMIT, rolled back unless commit() was reached.
// Inside a ShapeDatabase::Batch (in_batch) it is a savepoint instead: its commit then becomes
// part of the batch's, and its rollback undoes only its own changes.
class Transaction {
 public:
  Transaction(sqlite3* db, const std::string& context, bool in_batch)
      : db_(db), context_(context), outermost_(!in_batch) {
    // SQLite ends a transaction itself on some errors (a full disk): what follows must not
    // commit on its own as if the batch were still open.
    if (in_batch && sqlite3_get_autocommit(db_) != 0)
      throw Error(context_, "the batch's transaction was ended by an earlier error");
    exec(db_, context_, outermost_ ? "BEGIN IMMEDIATE" : "SAVEPOINT unfold_tx");
  }
  ~Transaction() {
    if (!done_)
      sqlite3_exec(db_, outermost_ ? "ROLLBACK" : "ROLLBACK TO unfold_tx; RELEASE unfold_tx", nullptr, nullptr, nullptr);
  }
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit() {
    exec(db_, context_, outermost_ ? "COMMIT" : "RELEASE unfold_tx");
    done_ = true;
  }

 private:
  sqlite3* db_;
  std::string context_;
  bool outermost_;
  bool done_ = false;
};

// Little-endian encoding of the geometry blobs.
template <typename T>
void append_le(std::string& out, T value) {
  static_assert(sizeof(T) == 8 || sizeof(T) == 4);
  using U = std::conditional_t<sizeof(T) == 8, std::uint64_t, std::uint32_t>;
  U bits;
  std::memcpy(&bits, &value, sizeof(T));
  for (std::size_t b = 0; b < sizeof(T); ++b) out.push_back(static_cast<char>((bits >> (8 * b)) & 0xFF));
}

template <typename T>
T read_le(const char* p) {
  using U = std::conditional_t<sizeof(T) == 8, std::uint64_t, std::uint32_t>;
  U bits = 0;
  for (std::size_t b = 0; b < sizeof(T); ++b) bits |= static_cast<U>(static_cast<unsigned char>(p[b])) << (8 * b);
  T value;
  std::memcpy(&value, &bits, sizeof(T));
  return value;
}

std::string encode_vertices(const Eigen::MatrixXd& V) {
  std::string out;
  out.reserve(static_cast<std::size_t>(V.rows()) * 24);
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int c = 0; c < 3; ++c) append_le<double>(out, V(i, c));
  return out;
}

std::string encode_faces(const Eigen::MatrixXi& F) {
  std::string out;
  out.reserve(static_cast<std::size_t>(F.rows()) * 12);
  for (Eigen::Index i = 0; i < F.rows(); ++i)
    for (int c = 0; c < 3; ++c) append_le<std::int32_t>(out, F(i, c));
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// ShapeDatabase
// ---------------------------------------------------------------------------------------------
struct ShapeDatabase::Impl {
  fs::path path;
  std::string context;  // path as text, the context of every error
  bool read_only = false;
  bool in_batch = false;  // a ShapeDatabase::Batch is open: writes are its savepoints
  sqlite3* db = nullptr;

  ~Impl() {
    if (db) sqlite3_close_v2(db);
  }

  /// Fills `r` from a row selected with kAllColumns (or its summary prefix).
  void read_row(const Statement& s, Columns which, ShapeRecord& r) const {
    r.id = s.column_int(0);
    r.name = s.column_text(1);
    r.source_path = s.column_text(2);
    r.content_hash = s.column_text(3);
    r.settings = s.column_text(4);
    r.label = s.column_text(5);
    r.ok = s.column_int(6) != 0;
    r.error = s.column_text(7);
    r.seconds = s.column_double(8);
    r.num_vertices = s.column_int(9);
    r.num_faces = s.column_int(10);
    if (has(which, Columns::geometry)) {
      const std::int64_t n = r.num_vertices, m = r.num_faces;
      const std::string_view vb = s.column_blob_view(11);
      const std::string_view fb = s.column_blob_view(12);
      const std::string where = "shape '" + r.name + "'";
      if (n < 0 || m < 0 || vb.size() != static_cast<std::size_t>(n) * 24 || fb.size() != static_cast<std::size_t>(m) * 12)
        throw Error(context, where + ": corrupt geometry: " + std::to_string(vb.size()) + " vertex bytes for " +
                                 std::to_string(n) + " vertices, " + std::to_string(fb.size()) +
                                 " face bytes for " + std::to_string(m) + " faces");
      r.V.resize(n, 3);
      for (std::int64_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) {
          const double x = read_le<double>(vb.data() + 24 * i + 8 * c);
          if (!std::isfinite(x))
            throw Error(context, where + ": corrupt geometry: vertex " + std::to_string(i) + " is not finite");
          r.V(i, c) = x;
        }
      r.F.resize(m, 3);
      for (std::int64_t i = 0; i < m; ++i)
        for (int c = 0; c < 3; ++c) {
          const std::int32_t v = read_le<std::int32_t>(fb.data() + 12 * i + 4 * c);
          if (v < 0 || v >= n)
            throw Error(context, where + ": corrupt geometry: face " + std::to_string(i) + " has vertex index " +
                                     std::to_string(v) + " outside 0.." + std::to_string(n - 1));
          r.F(i, c) = v;
        }
    }
    if (has(which, Columns::pose_report)) r.pose_report = s.column_text(13);
    if (has(which, Columns::features)) r.features = s.column_blob(14);
    if (has(which, Columns::histograms)) r.histograms = s.column_blob(15);
  }

  /// SELECT list loading only what `which` needs (unused columns selected as NULL / 0).
  static std::string select_list(Columns which) {
    std::string list = "id, name, source_path, content_hash, settings, label, ok, error, seconds, num_vertices, num_faces, ";
    list += has(which, Columns::geometry) ? "vertices, faces, " : "NULL, NULL, ";
    list += has(which, Columns::pose_report) ? "pose_report, " : "NULL, ";
    list += has(which, Columns::features) ? "features, " : "NULL, ";
    list += has(which, Columns::histograms) ? "histograms" : "NULL";
    return list;
  }

  void require_writable(const char* what) const {
    if (read_only) throw Error(context, std::string(what) + ": the database was opened read-only");
  }

  void validate(const ShapeRecord& r) const {
    const std::string where = "shape '" + r.name + "'";
    if (r.name.empty()) throw Error(context, "cannot store a shape with an empty name");
    if (r.V.size() > 0 && r.V.cols() != 3)
      throw Error(context, where + ": V is " + std::to_string(r.V.rows()) + " x " + std::to_string(r.V.cols()) +
                               ", expected n x 3");
    if (r.F.size() > 0 && r.F.cols() != 3)
      throw Error(context, where + ": F is " + std::to_string(r.F.rows()) + " x " + std::to_string(r.F.cols()) +
                               ", expected m x 3");
    if (!r.V.allFinite()) throw Error(context, where + ": V has non-finite coordinates");
    const Eigen::Index n = r.V.size() > 0 ? r.V.rows() : 0;
    if (r.F.size() > 0 && (r.F.minCoeff() < 0 || r.F.maxCoeff() >= n))
      throw Error(context, where + ": F has vertex indices outside 0.." + std::to_string(n - 1));
    if (!std::isfinite(r.seconds)) throw Error(context, where + ": seconds is not finite");
  }

  /// The upsert, inside the caller's transaction.
  std::int64_t write(const ShapeRecord& r) {
    const std::string ctx = context;
    Statement s(db, ctx, kUpsert);
    const Eigen::Index n = r.V.size() > 0 ? r.V.rows() : 0;
    const Eigen::Index m = r.F.size() > 0 ? r.F.rows() : 0;
    s.bind_text(1, r.name);
    s.bind_text(2, r.source_path);
    s.bind_text(3, r.content_hash);
    s.bind_text(4, r.settings);
    s.bind_text(5, r.label);
    s.bind_int(6, r.ok ? 1 : 0);
    s.bind_text(7, r.error);
    s.bind_int(8, n);
    s.bind_int(9, m);
    s.bind_blob(10, n > 0 ? encode_vertices(r.V) : std::string());
    s.bind_blob(11, m > 0 ? encode_faces(r.F) : std::string());
    s.bind_text(12, r.pose_report);
    s.bind_blob(13, r.features);
    s.bind_blob(14, r.histograms);
    s.bind_double(15, r.seconds);
    s.run();
    Statement id(db, ctx, "SELECT id FROM shapes WHERE name = ?1");
    id.bind_text(1, r.name);
    if (!id.step()) throw Error(context, "shape '" + r.name + "': the row vanished after writing it");
    return id.column_int(0);
  }

  void write_histograms(std::int64_t row, std::string_view blob) {
    Statement s(db, context, "UPDATE shapes SET histograms = ?1 WHERE id = ?2");
    s.bind_blob(1, blob);
    s.bind_int(2, row);
    s.run();
    if (sqlite3_changes(db) != 1) throw Error(context, "set_histograms: no shape with id " + std::to_string(row));
  }
  void write_meta(std::string_view key, std::string_view value) {
    Statement s(db, context, "INSERT OR REPLACE INTO meta(key, value) VALUES(?1, ?2)");
    s.bind_text(1, key);
    s.bind_blob(2, value);
    s.run();
  }
};

ShapeDatabase::ShapeDatabase(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ShapeDatabase::ShapeDatabase(ShapeDatabase&&) noexcept = default;
ShapeDatabase& ShapeDatabase::operator=(ShapeDatabase&&) noexcept = default;
ShapeDatabase::~ShapeDatabase() = default;

const fs::path& ShapeDatabase::path() const { return impl_->path; }
bool ShapeDatabase::read_only() const { return impl_->read_only; }

namespace {

// Whether the SQLite file at path is in WAL mode: header bytes 18 and 19 (read and write format
// versions) are 2 for WAL, 1 for the rollback journal.
bool in_wal_mode(const fs::path& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) return false;
  unsigned char header[20] = {};
  const bool read = std::fread(header, 1, sizeof header, file) == sizeof header;
  std::fclose(file);
  return read && header[18] == 2 && header[19] == 2;
}

// An absolute path as the path part of an SQLite file: URI (every byte but unreserved characters
// and '/' percent-encoded).
std::string uri_path(const fs::path& absolute) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (const unsigned char c : absolute.string()) {
    if (std::isalnum(c) || c == '/' || c == '-' || c == '_' || c == '.' || c == '~') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

}  // namespace

ShapeDatabase ShapeDatabase::open(const fs::path& path, Mode mode) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->context = path.string();
  impl->read_only = mode == Mode::read_only;
  const std::string& ctx = impl->context;

  std::error_code ec;
  const bool exists = fs::exists(path, ec);
  if (fs::is_directory(path, ec)) throw Error(ctx, "is a directory, not a shape database");
  if (!exists && impl->read_only) throw Error(ctx, "cannot open file (no such file or directory)");
  if (!exists && !path.parent_path().empty() && !fs::is_directory(path.parent_path(), ec))
    throw Error(ctx, "cannot create the database: the folder " + path.parent_path().string() + " does not exist");

  // A reader opens a writable file read-write but query-only: SQLite removes a WAL database's -wal
  // and -shm files when its last connection closes, which a SQLITE_OPEN_READONLY connection may
  // not do, so every `unfold list` or `query` left both behind. Files it may not write are
  // opened read-only.
  const bool writable =
      impl->read_only && ::access(path.c_str(), R_OK | W_OK) == 0 &&
      ::access((path.has_parent_path() ? path.parent_path() : fs::path(".")).c_str(), W_OK | X_OK) == 0;
  int flags = !impl->read_only ? (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE)
              : writable        ? SQLITE_OPEN_READWRITE
                                : SQLITE_OPEN_READONLY;
  std::string name = path.string();
  // A WAL database (every one at rest) that this process may not write, or whose folder it may
  // not write: SQLite would create its -shm file to read it, which failed in a read-only folder
  // ("attempt to write a readonly database": a shared database could not be listed or queried)
  // and left -wal and -shm files behind a read-only file. With no writer at work (no -wal or -shm
  // file: the last connection removes both) the main file is the whole database, and it is
  // opened as immutable, which needs neither file nor any lock.
  if (impl->read_only && !writable && in_wal_mode(path)) {
    if (fs::exists(path.string() + "-wal", ec) || fs::exists(path.string() + "-shm", ec)) {
      if (::access((path.has_parent_path() ? path.parent_path() : fs::path(".")).c_str(), W_OK | X_OK) != 0)
        throw Error(ctx, "cannot read it now: another process is writing it (its -wal and -shm files exist) and this "
                         "process may not write its folder; read it once that process has finished");
    } else {
      name = "file:" + uri_path(fs::absolute(path, ec)) + "?immutable=1";
      flags |= SQLITE_OPEN_URI;
    }
  }
  if (sqlite3_open_v2(name.c_str(), &impl->db, flags, nullptr) != SQLITE_OK) {
    const std::string message = impl->db ? sqlite3_errmsg(impl->db) : "out of memory";
    throw Error(ctx, "cannot open the database: " + message);
  }
  if (writable) exec(impl->db, ctx, "PRAGMA query_only = 1");  // writable implies a reader
  sqlite3_extended_result_codes(impl->db, 1);
  sqlite3_busy_timeout(impl->db, 30000);

  // Identify the file before changing anything in it. The first read of the header is where
  // SQLite notices a file that is not a database.
  std::int64_t version = 0, application = 0, tables = 0;
  try {
    version = pragma_int(impl->db, ctx, "PRAGMA user_version");
    application = pragma_int(impl->db, ctx, "PRAGMA application_id");
    tables = pragma_int(impl->db, ctx, "SELECT count(*) FROM sqlite_master");
  } catch (const Error&) {
    const int code = sqlite3_errcode(impl->db) & 0xFF;
    if (code == SQLITE_NOTADB) throw Error(ctx, "not an SQLite database (not a shape database)");
    if (code == SQLITE_CORRUPT) throw Error(ctx, "corrupt SQLite database");
    throw;
  }
  const bool fresh = version == 0 && application == 0 && tables == 0;
  if (fresh && impl->read_only) throw Error(ctx, "empty SQLite database, not a shape database");
  if (!fresh && application != kApplicationId) throw Error(ctx, "an SQLite database but not an unfold shape database");
  if (!fresh && version != schema_version)
    throw Error(ctx, "shape database schema version " + std::to_string(version) + ", this build reads version " +
                         std::to_string(schema_version));

  if (!impl->read_only) {
    {
      Statement wal(impl->db, ctx, "PRAGMA journal_mode = WAL");
      if (!wal.step() || wal.column_text(0) != "wal")
        throw Error(ctx, "cannot switch the database to WAL journal mode");
    }
    exec(impl->db, ctx, "PRAGMA synchronous = FULL");
    if (fresh) {
      Transaction tx(impl->db, ctx, impl->in_batch);
      // Another process may have created the schema since the check above.
      if (pragma_int(impl->db, ctx, "SELECT count(*) FROM sqlite_master") == 0) {
        exec(impl->db, ctx, kSchema);
        exec(impl->db, ctx, ("PRAGMA application_id = " + std::to_string(kApplicationId)).c_str());
        exec(impl->db, ctx, ("PRAGMA user_version = " + std::to_string(schema_version)).c_str());
      }
      tx.commit();
      if (pragma_int(impl->db, ctx, "PRAGMA application_id") != kApplicationId ||
          pragma_int(impl->db, ctx, "PRAGMA user_version") != schema_version)
        throw Error(ctx, "an SQLite database but not an unfold shape database");
    }
  }
  return ShapeDatabase(std::move(impl));
}

bool ShapeDatabase::contains(std::string_view name, std::string_view content_hash, std::string_view settings,
                             bool failed_too) const {
  Statement s(impl_->db, impl_->context,
              failed_too ? "SELECT 1 FROM shapes WHERE name = ?1 AND content_hash = ?2 AND settings = ?3"
                         : "SELECT 1 FROM shapes WHERE name = ?1 AND content_hash = ?2 AND settings = ?3 AND ok = 1");
  s.bind_text(1, name);
  s.bind_text(2, content_hash);
  s.bind_text(3, settings);
  return s.step();
}

std::int64_t ShapeDatabase::put(const ShapeRecord& record) {
  impl_->require_writable("put");
  impl_->validate(record);
  Transaction tx(impl_->db, impl_->context, impl_->in_batch);
  const std::int64_t id = impl_->write(record);
  tx.commit();
  return id;
}

std::vector<ShapeRecord> ShapeDatabase::shapes(Columns which) const {
  Statement s(impl_->db, impl_->context, ("SELECT " + Impl::select_list(which) + " FROM shapes").c_str());
  std::vector<ShapeRecord> out;
  while (s.step()) {
    out.emplace_back();
    impl_->read_row(s, which, out.back());
  }
  std::sort(out.begin(), out.end(), [](const ShapeRecord& a, const ShapeRecord& b) { return natural_less(a.name, b.name); });
  return out;
}

std::optional<ShapeRecord> ShapeDatabase::shape(std::string_view name, Columns which) const {
  Statement s(impl_->db, impl_->context,
              ("SELECT " + Impl::select_list(which) + " FROM shapes WHERE name = ?1").c_str());
  s.bind_text(1, name);
  if (!s.step()) return std::nullopt;
  ShapeRecord r;
  impl_->read_row(s, which, r);
  return r;
}

std::size_t ShapeDatabase::size() const {
  return static_cast<std::size_t>(pragma_int(impl_->db, impl_->context, "SELECT count(*) FROM shapes"));
}

ShapeDatabase::ReadSnapshot::ReadSnapshot(const ShapeDatabase& db) : db_(db) {
  owns_ = !db_.impl_->in_batch;
  if (!owns_) return;
  exec(db_.impl_->db, db_.impl_->context, "BEGIN");
  // A deferred transaction takes its snapshot at its first read: take it now.
  try {
    exec(db_.impl_->db, db_.impl_->context, "SELECT count(*) FROM meta");
  } catch (...) {
    sqlite3_exec(db_.impl_->db, "ROLLBACK", nullptr, nullptr, nullptr);  // no destructor will end it
    throw;
  }
}

ShapeDatabase::ReadSnapshot::~ReadSnapshot() {
  if (owns_) sqlite3_exec(db_.impl_->db, "COMMIT", nullptr, nullptr, nullptr);  // a read: nothing to lose
}

ShapeDatabase::Batch::Batch(ShapeDatabase& db) : db_(db) {
  db_.impl_->require_writable("batch");
  if (db_.impl_->in_batch) throw Error(db_.impl_->context, "a batch is already open");
  exec(db_.impl_->db, db_.impl_->context, "BEGIN IMMEDIATE");
  db_.impl_->in_batch = true;
}

ShapeDatabase::Batch::~Batch() {
  if (!done_) sqlite3_exec(db_.impl_->db, "ROLLBACK", nullptr, nullptr, nullptr);
  db_.impl_->in_batch = false;
}

void ShapeDatabase::Batch::commit() {
  exec(db_.impl_->db, db_.impl_->context, "COMMIT");
  done_ = true;
  db_.impl_->in_batch = false;
}

void ShapeDatabase::set_histograms(std::int64_t id, std::string blob) {
  impl_->require_writable("set_histograms");
  Transaction tx(impl_->db, impl_->context, impl_->in_batch);
  impl_->write_histograms(id, blob);
  tx.commit();
}

void ShapeDatabase::set_histograms(const std::vector<std::pair<std::int64_t, std::string>>& blobs,
                                   const std::vector<std::pair<std::string, std::string>>& meta) {
  impl_->require_writable("set_histograms");
  Transaction tx(impl_->db, impl_->context, impl_->in_batch);
  for (const auto& [id, blob] : blobs) impl_->write_histograms(id, blob);
  for (const auto& [key, value] : meta) impl_->write_meta(key, value);
  tx.commit();
}

void ShapeDatabase::set_label(std::string_view name, std::string_view label) {
  set_labels({{std::string(name), std::string(label)}});
}

void ShapeDatabase::set_labels(const std::vector<std::pair<std::string, std::string>>& name_labels) {
  impl_->require_writable("set_label");
  if (name_labels.empty()) return;
  Transaction tx(impl_->db, impl_->context, impl_->in_batch);  // one commit (one fsync) for all of them
  Statement s(impl_->db, impl_->context, "UPDATE shapes SET label = ?1 WHERE name = ?2");
  for (const auto& [name, label] : name_labels) {
    s.reset();
    s.bind_text(1, label);
    s.bind_text(2, name);
    s.run();
    if (sqlite3_changes(impl_->db) != 1) throw Error(impl_->context, "set_label: no shape named '" + name + "'");
  }
  tx.commit();
}

void ShapeDatabase::set_meta(std::string_view key, std::string_view value) {
  impl_->require_writable("set_meta");
  impl_->write_meta(key, value);  // a single statement is its own transaction
}

std::optional<std::string> ShapeDatabase::meta(std::string_view key) const {
  Statement s(impl_->db, impl_->context, "SELECT value FROM meta WHERE key = ?1");
  s.bind_text(1, key);
  if (!s.step()) return std::nullopt;
  return s.column_blob(0);
}

std::vector<std::string> ShapeDatabase::meta_keys() const {
  Statement s(impl_->db, impl_->context, "SELECT key FROM meta ORDER BY key");
  std::vector<std::string> keys;
  while (s.step()) keys.push_back(s.column_text(0));
  return keys;
}

MergeSummary ShapeDatabase::merge_from(const fs::path& other_path) {
  impl_->require_writable("merge");
  std::error_code ec;
  if (fs::equivalent(other_path, impl_->path, ec))
    throw Error(other_path.string(), "cannot merge a database into itself");
  ShapeDatabase other = open(other_path, Mode::read_only);
  MergeSummary summary;

  Transaction tx(impl_->db, impl_->context, impl_->in_batch);
  Statement rows(other.impl_->db, other.impl_->context,
                 (std::string("SELECT ") + kAllColumns + " FROM shapes ORDER BY id").c_str());
  Statement existing(impl_->db, impl_->context, "SELECT ok, content_hash, settings FROM shapes WHERE name = ?1");
  while (rows.step()) {
    ShapeRecord r;
    other.impl_->read_row(rows, Columns::all, r);  // validates the other database's geometry
    existing.reset();
    existing.bind_text(1, r.name);
    if (existing.step()) {
      const bool ours_ok = existing.column_int(0) != 0;
      const bool same_input = existing.column_text(1) == r.content_hash && existing.column_text(2) == r.settings;
      const bool take = ours_ok != r.ok ? r.ok : !same_input;
      if (existing.column_text(1) != r.content_hash) summary.other_inputs.push_back(r.name);
      existing.reset();
      if (!take) {
        ++summary.kept;
        continue;
      }
      ++summary.replaced;
    } else {
      existing.reset();
      ++summary.added;
    }
    impl_->write(r);
  }

  Statement meta_rows(other.impl_->db, other.impl_->context, "SELECT key, value FROM meta ORDER BY key");
  while (meta_rows.step()) {
    const std::string key = meta_rows.column_text(0);
    const std::string value = meta_rows.column_blob(1);
    Statement mine(impl_->db, impl_->context, "SELECT value FROM meta WHERE key = ?1");
    mine.bind_text(1, key);
    if (mine.step()) {
      if (mine.column_blob(0) != value) summary.meta_conflicts.push_back(key);
      continue;
    }
    Statement insert(impl_->db, impl_->context, "INSERT INTO meta(key, value) VALUES(?1, ?2)");
    insert.bind_text(1, key);
    insert.bind_blob(2, value);
    insert.run();
    ++summary.meta_copied;
  }
  tx.commit();
  return summary;
}

std::string ShapeDatabase::integrity_check() const {
  Statement s(impl_->db, impl_->context, "PRAGMA integrity_check");
  std::string out;
  while (s.step()) {
    if (!out.empty()) out += '\n';
    out += s.column_text(0);
  }
  return out;
}

}  // namespace unfold::retrieval

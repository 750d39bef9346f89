// unfold index INPUTS --db DB: canonical poses and CM-BOF features of many shapes into a shape
// database (resumable, parallel, shardable); unfold merge: combine shard databases.
#include <fmt/format.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <charconv>
#include <cstdlib>
#include <csignal>
#include <cstring>
#include <map>
#include <set>
#include <optional>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <thread>

#include "cli_common.hpp"
#include "index_settings.hpp"
#include "pose_settings.hpp"
#include "unfold/descriptor/sift_features.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/retrieval/database_neighbours.hpp"
#include "unfold/retrieval/database_vocabulary.hpp"
#include "unfold/retrieval/shape_database.hpp"
#include "unfold/retrieval/shape_labels.hpp"
#include "unfold/common/json_text.hpp"

extern char** environ;

namespace unfold::cli {
namespace {

using retrieval::ShapeDatabase;
using retrieval::ShapeRecord;
using Clock = std::chrono::steady_clock;

/// "K/N" with 1 <= K <= N, or nothing.
// The signal that asked a running `unfold index` to stop (SIGTERM from a batch scheduler's time
// limit, SIGINT from a terminal), 0 while none has.
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void note_stop_signal(int signal) { g_stop_signal = signal; }

/// While it lives, SIGTERM and SIGINT are noted in g_stop_signal instead of ending the process,
/// and they interrupt a waitpid (no SA_RESTART), so the indexer can stop its workers, remove
/// their temp databases and leave the committed shapes as they are; the old handlers come back
/// after it.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction action {};
    action.sa_handler = note_stop_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = 0;
    ::sigaction(SIGTERM, &action, &old_term_);
    ::sigaction(SIGINT, &action, &old_int_);
  }
  ~StopSignals() {
    ::sigaction(SIGTERM, &old_term_, nullptr);
    ::sigaction(SIGINT, &old_int_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_term_ {}, old_int_ {};
};

/// Removes an SQLite database and the journal files SQLite may have left beside it.
void remove_database_files(const std::filesystem::path& db) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::filesystem::remove(db.string() + suffix, ec);
}

std::optional<std::pair<int, int>> parse_shard(const std::string& s) {
  // Digits only on both sides, in range: sscanf("%d") took " 1/2" and "+1/2", and wrapped
  // 4294967297/4294967298 around to 1/2.
  const auto slash = s.find('/');
  if (slash == std::string::npos) return std::nullopt;
  int k = 0, n = 0;
  auto whole_number = [](std::string_view t, int& v) {
    if (t.empty() || t.front() == '+' || t.front() == '-') return false;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    return ec == std::errc() && end == t.data() + t.size();
  };
  if (!whole_number(std::string_view(s).substr(0, slash), k) || !whole_number(std::string_view(s).substr(slash + 1), n) ||
      n < 1 || k < 1 || k > n)
    return std::nullopt;
  return std::pair{k, n};
}

/// One line of progress on a terminal: shapes done, failures, ETA.
class IndexProgress {
 public:
  explicit IndexProgress(int total) : total_(total), start_(Clock::now()) {}
  void update(int done, int failed, const std::string& last) {
    if (!show_progress()) return;
    const double elapsed = seconds_since(start_);
    const double eta = done > 0 ? elapsed / done * (total_ - done) : 0;
    progress_line(fmt::format("indexing: {}/{} shapes, {} failed, {:.0f} s elapsed, ETA {:.0f} s  {}", done, total_,
                              failed, elapsed, eta, last));
  }
  ~IndexProgress() { end_progress(); }

 private:
  int total_;
  Clock::time_point start_;
};

/// The CM-BOF features of a shape's canonical pose (V, F), as stored.
std::string cmbof_feature_bytes(const std::string& path, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  return descriptor::to_bytes(with_file_context(path, [&] { return descriptor::cmbof_features(V, F); }));
}

/// A stored shape whose settings differ in the descriptor alone: its canonical pose is kept and
/// its features computed again (its histograms are left to the vocabulary update). Returns the
/// stored record; a shape whose features fail is recorded as failed.
ShapeRecord refresh_features(ShapeDatabase& db, const std::string& path, const std::string& name,
                             const std::string& label, const std::string& settings_json) {
  ShapeRecord r = db.shape(name, retrieval::Columns::geometry | retrieval::Columns::pose_report).value();
  r.source_path = path;
  r.label = label;
  r.settings = settings_json;
  r.histograms.clear();
  try {
    r.features = cmbof_feature_bytes(path, r.V, r.F);
  } catch (const Error& e) {
    r.ok = false;
    r.error = e.what();
    r.features.clear();
  }
  db.put(r);
  return r;
}

ShapeRecord index_one_shape(const std::string& path, const std::string& name, const std::string& hash,
                            const std::string& settings_json, const std::string& label, IndexSettings settings) {
  const auto start = Clock::now();
  ShapeRecord r;
  r.name = name;
  r.source_path = path;
  r.content_hash = hash;
  r.settings = settings_json;
  r.label = label;
  try {
    int input_vertices = 0;
    io::SurfaceMesh mesh = read_indexed_surface(path, settings, &input_vertices);
    PoseOutput pose = compute_pose(path, mesh, settings.pose);
    pose.report["index"] = {{"input_vertices", input_vertices}, {"indexed_vertices", mesh.V.rows()}};
    r.features = cmbof_feature_bytes(path, pose.V, mesh.F);
    r.V = std::move(pose.V);
    r.F = std::move(mesh.F);
    r.pose_report = json_text(pose.report);
    r.ok = true;  // a pose that did not converge is stored as such (its report says so; compute_pose warned)
  } catch (const Error& e) {
    r.ok = false;
    r.error = e.what();
    r.V.resize(0, 3);
    r.F.resize(0, 3);
  }
  r.seconds = seconds_since(start);
  return r;
}

// With --words left out, a database's vocabulary keeps its size: a re-run or merge without the
// option used to retrain it at the default 1500 words, silently (or fail for too few descriptors).
void keep_stored_word_count(const ShapeDatabase& db, const CLI::Option* words_option, int& words) {
  if (words_option->count() > 0 || !db.meta(retrieval::kVocabularyMetaKey)) return;
  try {
    words = retrieval::stored_vocabulary(db).size();
  } catch (const Error&) {
    // An unreadable stored vocabulary is retrained at the default size.
  }
}

void print_vocabulary_update(const retrieval::VocabularyUpdate& u, int words) {
  if (u.trained)
    info(fmt::format("vocabulary: {} words trained on {} shapes, {} histograms in {:.1f} s", words, u.shapes,
                     u.histograms, u.seconds));
  else
    info(fmt::format("vocabulary: unchanged, {} new histograms in {:.1f} s", u.histograms, u.seconds));
}

/// The stored CM-BOF neighbour lists brought in step with the histograms (after the vocabulary),
/// with a progress line on a terminal; their JSON report entry.
nlohmann::json update_neighbour_lists_with_progress(retrieval::ShapeDatabase& db) {
  const auto u = retrieval::update_neighbour_lists(db, pair_progress("neighbour lists"));
  end_progress();
  if (u.computed)
    info(fmt::format("neighbour lists: {} shapes matched pairwise in {:.1f} s", u.shapes, u.seconds));
  else
    info("neighbour lists: unchanged");
  return {{"computed", u.computed}, {"shapes", u.shapes}, {"seconds", u.seconds}};
}

}  // namespace

void add_index_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("index", "index shapes into a shape database (canonical pose, CM-BOF features)");
  cmd->footer(
      "Resumable: shapes already stored with the same content hash and settings are skipped. Shapes stored by an "
      "older descriptor version keep their canonical poses; only their CM-BOF features are computed again. "
      "A shape that fails is recorded with its error and the run goes on; the exit code is then 3 (0: all "
      "indexed, 1: the run itself failed).");
  struct Args {
    std::vector<std::string> inputs, labels;
    std::string db, shard, report;
    int jobs = 0;
    bool no_vocabulary = false;
    bool retry_failed = false;
    IndexSettings settings;
    retrieval::VocabularyOptions vocabulary;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("inputs", args->inputs, "surface meshes (.off .obj .ply .stl, optionally .gz/.xz)")->required();
  cmd->add_option("--db", args->db, "shape database (SQLite file, created if missing)")->required();
  // One file per --labels, so that the inputs after it stay inputs (a vector option takes every
  // following argument by default: `--labels l.tsv a.off b.off` read the meshes as labels files).
  cmd->add_option("--labels", args->labels, "class labels: file<TAB>class TSV or PSB .cla (repeat for several)")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_option("-j,--jobs", args->jobs, "shapes indexed in parallel (0 = one per core)")
      ->capture_default_str()
      ->check(non_negative());
  cmd->add_option("--shard", args->shard,
                  "K/N: index only every N-th input starting at the K-th (for batch schedulers; combine the "
                  "shard databases with `unfold merge`, which trains the vocabulary)")
      ->check(CLI::Validator(
          [](std::string& s) -> std::string {
            return parse_shard(s) ? std::string() : fmt::format("'{}' is not K/N with 1 <= K <= N", s);
          },
          "K/N"));
  auto* words = cmd->add_option("--words", args->vocabulary.words,
                                 "CM-BOF visual vocabulary size (default: the database's, else 1500)")
                    ->capture_default_str()
                    ->check(count_within(2, 100000));
  cmd->add_option("--seed", args->vocabulary.seed, "seed of the vocabulary's k-means")->capture_default_str();
  cmd->add_flag("--no-vocabulary", args->no_vocabulary, "do not train the vocabulary (implied by --shard)");
  cmd->add_flag("--retry-failed", args->retry_failed,
                "index again the shapes stored as failed with the same settings (after a fix in unfold); "
                "without it a re-run skips them");
  cmd->add_option("--report", args->report, "write a JSON report of this run");
  add_index_settings_options(*cmd, args->settings);
  cmd->callback([cmd, args, words] {
    check_pose_settings(*cmd, args->settings.pose);
    // The vocabulary options configure a training this run does not do.
    if (!args->shard.empty() || args->no_vocabulary)
      for (const char* name : {"--words", "--seed"})
        if (cmd->count(name) > 0)
          throw CLI::ValidationError(name, fmt::format("trains the vocabulary, which {} leaves out (`unfold merge` "
                                                       "or a later `unfold index` trains it)",
                                                       args->no_vocabulary ? "--no-vocabulary" : "--shard"));
    const auto start = Clock::now();
    const auto limit = apply_thread_limit();
    auto& s = args->settings;
    const std::string settings_json = json_text(index_settings_json(s));

    retrieval::ShapeLabels labels;
    for (const auto& file : args->labels)
      retrieval::add_shape_labels(labels, file);

    std::vector<std::string> inputs = args->inputs;
    if (!args->shard.empty()) {
      const auto [k, n] = *parse_shard(args->shard);  // checked by the option's validator
      std::vector<std::string> mine;
      for (std::size_t i = 0; i < inputs.size(); ++i)
        if (static_cast<int>(i % n) == k - 1) mine.push_back(inputs[i]);
      inputs = std::move(mine);
    }
    // Names are the database keys: two inputs with one name would overwrite each other.
    {
      std::map<std::string, std::string> seen;
      for (const auto& in : inputs) {
        const auto [it, fresh] = seen.emplace(retrieval::shape_name(in), in);
        if (!fresh) throw Error(in, fmt::format("has the same name as {} (shapes are keyed by file name)", it->second));
      }
    }
    // A labels file that misses inputs (or is another folder's) would store them unclassified,
    // and a benchmark would then leave them out of every query without a word here.
    if (!args->labels.empty()) {
      std::vector<std::string> unlabelled;
      for (const auto& in : inputs)
        if (retrieval::label_of(labels, retrieval::shape_name(in)).empty()) unlabelled.push_back(retrieval::shape_name(in));
      if (!unlabelled.empty())
        warn(fmt::format("{} of {} inputs have no class in the labels ({}): they are stored unclassified",
                         unlabelled.size(), inputs.size(), first_of(unlabelled)));
    }

    // Every input is read (hashed) and every output checked before the database is touched, so a
    // missing input or a bad path leaves no new database behind.
    check_output(args->report);
    io::check_output_path(args->db);
    {
      // The report must not replace the database (also one not created yet), a mesh or a labels
      // file, nor the database a mesh.
      std::vector<std::string> read = inputs;
      read.insert(read.end(), args->labels.begin(), args->labels.end());
      check_distinct_outputs({args->report, args->db}, read);
    }
    std::vector<std::string> hashes;
    for (const auto& in : inputs) hashes.push_back(retrieval::file_sha256_hex(in));

    // The workers' one-shape databases go to the temp folder: a bad TMPDIR fails here, before the
    // database is created, and names the folder.
    std::filesystem::path tmp_dir;
    try {
      tmp_dir = std::filesystem::temp_directory_path();
    } catch (const std::filesystem::filesystem_error& e) {
      const char* tmpdir = std::getenv("TMPDIR");
      throw Error(tmpdir ? tmpdir : "TMPDIR", fmt::format("no folder for temporary files ({})", e.code().message()));
    }
    ShapeDatabase db = ShapeDatabase::open(args->db, ShapeDatabase::Mode::read_write_create);
    keep_stored_word_count(db, words, args->vocabulary.words);
    // A new descriptor version keeps the stored canonical poses (the costly part): only their
    // features are computed again, here and in the rows an interrupted refresh left behind.
    if (check_index_settings(db, settings_json, "", true))
      info(fmt::format("{}: the descriptor changed; stored canonical poses are kept, their features recomputed",
                       args->db));

    struct Todo {
      std::string path, name, hash, label;
    };
    std::vector<Todo> todo, refresh;
    int skipped = 0;
    std::vector<std::string> stored_failed;  // skipped, but stored as failed by an earlier run
    std::vector<std::string> relabelled;     // skipped, stored with another class than --labels gives
    std::vector<std::pair<std::string, std::string>> new_labels;  // theirs, set in one transaction below
    std::vector<std::string> replaced;       // stored shapes an input of the same name replaces
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      const std::string& in = inputs[i];
      Todo t{in, retrieval::shape_name(in), hashes[i], retrieval::label_of(labels, retrieval::shape_name(in))};
      if (db.contains(t.name, t.hash, settings_json, !args->retry_failed)) {
        ++skipped;
        if (!db.contains(t.name, t.hash, settings_json, false)) stored_failed.push_back(t.name);
        // The labels given now hold for the shapes skipped too (they kept their old class, silently);
        // a label enters no pose or descriptor, so it is set in place. A shape the labels leave out
        // keeps its stored class (the warning above names such shapes).
        if (!args->labels.empty() && !t.label.empty())
          if (const auto stored = db.shape(t.name, retrieval::Columns::summary); stored && stored->label != t.label) {
            new_labels.emplace_back(t.name, t.label);
            relabelled.push_back(t.name);
          }
        continue;
      }
      const auto stored = db.shape(t.name, retrieval::Columns::summary);
      // Shapes are keyed by file name: another file of that name replaces the stored shape. A
      // run refuses two such inputs and merge warns of them; a later run did it silently. (The
      // same file, edited, replaces its shape as expected.)
      const bool other_file = stored && stored->content_hash != t.hash && stored->source_path != t.path;
      // A shape posed or described again keeps its stored class when the labels leave it out (or
      // no --labels is given): a re-run after an edit or a descriptor change used to erase it.
      // Another file of that name does not inherit it.
      if (stored && t.label.empty() && !other_file) t.label = stored->label;
      if (stored && stored->ok && stored->content_hash == t.hash &&
          same_poses_other_descriptor(stored->settings, settings_json)) {
        refresh.push_back(std::move(t));
        continue;
      }
      if (other_file)
        replaced.push_back(fmt::format("{} (stored from {})", t.name, stored->source_path));
      todo.push_back(std::move(t));
    }
    if (!replaced.empty())
      warn(fmt::format("{}: {} stored shape{} replaced by an input of the same name with other content: {}", args->db,
                       replaced.size(), replaced.size() == 1 ? " is" : "s are", fmt::join(replaced, ", ")));
    db.set_labels(new_labels);
    info(fmt::format("{} shapes to index, {} to describe again, {} already in {}", todo.size(), refresh.size(),
                     skipped, args->db));
    // Shown without -v: stored data changed.
    if (!relabelled.empty() && !global_options().quiet)
      std::fprintf(stderr, "%s: %zu shape%s already indexed now ha%s the class the labels give (%s)\n",
                   args->db.c_str(), relabelled.size(), relabelled.size() == 1 ? "" : "s",
                   relabelled.size() == 1 ? "s" : "ve", first_of(relabelled).c_str());
    int refreshed = 0;
    std::vector<std::string> failures;
    auto record_failure = [&](const std::string& error) {
      failures.push_back(error);
      warn(fmt::format("{} (recorded as failed, the run goes on)", error));
    };
    {
      IndexProgress progress(static_cast<int>(refresh.size()));
      for (const Todo& t : refresh) {
        const ShapeRecord r = refresh_features(db, t.path, t.name, t.label, settings_json);
        if (r.ok)
          ++refreshed;
        else
          record_failure(r.error);
        progress.update(refreshed + static_cast<int>(failures.size()), static_cast<int>(failures.size()), t.name);
      }
    }

    int jobs = args->jobs > 0 ? args->jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    jobs = std::min<int>(jobs, std::max<std::size_t>(1, todo.size()));

    // Every shape is posed in a worker process of its own (`unfold index-shape`): MUMPS, which
    // both solvers factorize with, is not thread-safe, and a crash in one shape (a CGAL assertion,
    // memory) must not take the run down. The worker writes its record into a one-shape database
    // that this process merges (one transaction) and deletes.
    const std::string exe = std::filesystem::read_symlink("/proc/self/exe").string();
    std::vector<std::string> env;
    for (char** e = environ; *e; ++e)
      if (std::string_view(*e).substr(0, 21) != "OPENBLAS_NUM_THREADS=") env.emplace_back(*e);
    // One BLAS thread per worker when the workers fill the cores.
    if (jobs > 1) env.emplace_back("OPENBLAS_NUM_THREADS=1");
    // The workers share this terminal: their messages clear the progress line first (the next
    // update draws it again) instead of being glued onto it.
    if (show_progress()) env.emplace_back(std::string(kClearProgressLineEnv) + "=1");
    std::vector<char*> envp;
    for (auto& e : env) envp.push_back(e.data());
    envp.push_back(nullptr);

    struct Running {
      std::size_t task;
      std::filesystem::path db;
    };
    std::map<pid_t, Running> running;
    int done = 0, failed = 0;
    std::vector<std::string> not_converged;  // indexed in this run, solver not converged
    double shape_seconds = 0;
    IndexProgress progress(static_cast<int>(todo.size()));
    std::size_t next = 0;
    auto spawn = [&](std::size_t task) {
      const Todo& t = todo[task];
      const std::filesystem::path part = tmp_dir / fmt::format("unfold-index-{}-{}.db", getpid(), task);
      std::filesystem::remove(part);
      std::vector<std::string> argv = {exe};
      if (global_options().quiet) argv.push_back("-q");
      for (int v = 0; v < global_options().verbose; ++v) argv.push_back("-v");
      if (global_options().threads > 0) argv.push_back(fmt::format("--threads={}", global_options().threads));
      for (const std::string& a : {std::string("index-shape"), t.path, std::string("--part"), part.string(),
                                   std::string("--name"), t.name, std::string("--hash"), t.hash,
                                   std::string("--settings"), settings_json})
        argv.push_back(a);
      if (!t.label.empty()) argv.insert(argv.end(), {"--label", t.label});
      std::vector<char*> cargv;
      for (auto& a : argv) cargv.push_back(a.data());
      cargv.push_back(nullptr);
      pid_t pid = 0;
      if (const int rc = posix_spawn(&pid, exe.c_str(), nullptr, nullptr, cargv.data(), envp.data()); rc != 0)
        throw Error(exe, fmt::format("cannot start a worker: {}", std::strerror(rc)));
      running[pid] = {task, part};
    };
    // When the run stops on an error (the database locked or unwritable, a worker that cannot
    // start), the workers still running are stopped and every worker's one-shape database is
    // removed: they were left in the temp folder.
    // SIGKILL: their work is thrown away anyway, and a SIGTERM the spawning shell ignores would
    // be ignored by them too, leaving this wait on every running shape.
    struct StopWorkers {
      std::map<pid_t, Running>& running;
      ~StopWorkers() {
        for (const auto& [pid, job] : running) ::kill(pid, SIGKILL);
        for (const auto& [pid, job] : running) {
          int status = 0;
          while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
          }
          remove_database_files(job.db);
        }
      }
    } stop_workers{running};
    auto finish = [&](const Running& job, int status) {
      const Todo& t = todo[job.task];
      // A worker the same stop request ended (Ctrl-C reaches the whole process group) did not
      // fail: its shape stays to do, not stored as failed (which a re-run would skip).
      if (g_stop_signal != 0 && WIFSIGNALED(status)) {
        remove_database_files(job.db);
        return;
      }
      bool merged = false;
      if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && std::filesystem::exists(job.db)) {
        try {
          db.merge_from(job.db);
        } catch (...) {
          remove_database_files(job.db);
          throw;
        }
        merged = true;
      }
      remove_database_files(job.db);
      ShapeRecord r;
      if (merged) {
        r = db.shape(t.name, retrieval::Columns::summary | retrieval::Columns::pose_report).value_or(ShapeRecord{});
        // Stored and matched like the others, but counted: the run's summary and report say how
        // many poses are last iterates rather than solutions.
        if (r.ok && !r.pose_report.empty()) {
          const nlohmann::json pose = nlohmann::json::parse(r.pose_report, nullptr, false);
          if (pose.is_object() && pose.contains("converged") && pose["converged"] == false) not_converged.push_back(t.name);
        }
      } else {
        r.name = t.name;
        r.source_path = t.path;
        r.content_hash = t.hash;
        r.settings = settings_json;
        r.label = t.label;
        r.V.resize(0, 3);
        r.F.resize(0, 3);
        r.error = WIFSIGNALED(status) ? fmt::format("{}: the worker was killed by signal {} ({})", t.path,
                                                    WTERMSIG(status), strsignal(WTERMSIG(status)))
                                      : fmt::format("{}: the worker failed (exit code {})", t.path, WEXITSTATUS(status));
        db.put(r);
      }
      ++done;
      shape_seconds += r.seconds;
      if (!r.ok) {
        ++failed;
        record_failure(r.error);
      }
      progress.update(done, failed, t.name);
    };
    auto stop_if_asked = [&] {
      if (g_stop_signal == 0) return;
      const int signal = g_stop_signal;
      print_error(fmt::format("{}: stopped by SIG{} after {} of {} shapes (each one indexed is committed; the same "
                              "command finishes the rest)",
                              args->db, sigabbrev_np(signal), done, todo.size()));
      throw CLI::RuntimeError(128 + signal);  // the workers are stopped by stop_workers on the way out
    };
    {
      // Only while shapes are posed: later steps (the vocabulary) are single transactions, which
      // SIGTERM's default action cannot leave half done.
      const StopSignals stop_signals;
      while (next < todo.size() || !running.empty()) {
        stop_if_asked();
        while (running.size() < static_cast<std::size_t>(jobs) && next < todo.size()) spawn(next++);
        int status = 0;
        const pid_t pid = waitpid(-1, &status, 0);
        if (pid < 0) {
          if (errno == EINTR) continue;
          throw Error(args->db, fmt::format("waiting for workers: {}", std::strerror(errno)));
        }
        const auto it = running.find(pid);
        if (it == running.end()) continue;
        const Running job = it->second;
        running.erase(it);
        finish(job, status);
      }
      stop_if_asked();  // a request that came with the last shape
    }

    nlohmann::json report = {{"db", args->db},
                             {"inputs", inputs.size()},
                             {"indexed", done - failed},
                             {"described_again", refreshed},
                             {"failed", static_cast<int>(failures.size())},
                             {"skipped", skipped},
                             {"skipped_failed", stored_failed},
                             {"relabelled", relabelled},
                             {"not_converged", not_converged},
                             {"failures", failures},
                             {"jobs", jobs},
                             {"settings", nlohmann::json::parse(settings_json)}};
    if (!args->no_vocabulary && args->shard.empty()) {
      try {
        const auto u = retrieval::update_vocabulary(db, args->vocabulary);
        print_vocabulary_update(u, args->vocabulary.words);
        report["vocabulary"] = {{"trained", u.trained}, {"shapes", u.shapes}, {"words", args->vocabulary.words},
                                {"histograms", u.histograms}, {"seconds", u.seconds}};
        report["neighbour_lists"] = update_neighbour_lists_with_progress(db);
      } catch (const Error& e) {
        // With every shape failed (in this run or an earlier one) the run's outcome is their count
        // and exit code 3, which the
        // vocabulary's "no indexed shape" would hide; otherwise the vocabulary's error is the run's.
        const auto stored = db.shapes(retrieval::Columns::summary);
        // The shapes are committed one by one (so that a killed run loses none); what the run
        // could not do is say how to finish the database, which no query can use until then.
        if ((failures.empty() && stored_failed.empty()) || std::any_of(stored.begin(), stored.end(), [](const ShapeRecord& r) { return r.ok; }))
          throw Error(fmt::format("{}; the shapes of this run are stored, but queries need the vocabulary: run the "
                                  "same `unfold index` again once the cause is fixed (e.g. with fewer --words)",
                                  e.what()));
        warn(fmt::format("no vocabulary: {}", e.what()));
        report["vocabulary"] = {{"error", e.what()}};
      }
    }
    report["seconds"] = {{"shapes", shape_seconds}, {"total", seconds_since(start)}};
    if (!args->report.empty()) write_json(args->report, report);
    if (!global_options().quiet)
      std::fprintf(stderr,
                   "indexed %d shapes (%zu not converged), described %d again, %zu failed, %d already present, %zu "
                   "in %s, %.1f s\n",
                   done - failed, not_converged.size(), refreshed, failures.size(), skipped, db.size(),
                   args->db.c_str(), seconds_since(start));
    if (!failures.empty()) {
      print_error(fmt::format("{}: {} of {} shapes failed (stored with their errors; --retry-failed tries them again)",
                              args->db, failures.size(), todo.size() + refresh.size()));
      throw CLI::RuntimeError(kExitSomeShapesFailed);
    }
    // Inputs an earlier run stored as failed are not indexed either: the exit code says so, so a
    // re-run in a script does not report the database complete.
    if (!stored_failed.empty()) {
      print_error(fmt::format("{}: {} of the inputs are stored as failed by an earlier run ({}; --retry-failed tries "
                              "them again)",
                              args->db, stored_failed.size(), first_of(stored_failed)));
      throw CLI::RuntimeError(kExitSomeShapesFailed);
    }
  });

  // The worker of `unfold index` (one shape into a one-shape database); not for direct use.
  auto* worker = app.add_subcommand("index-shape", "");
  worker->group("");
  struct WorkerArgs {
    std::string input, part, name, hash, label, settings;
  };
  auto wargs = std::make_shared<WorkerArgs>();
  worker->add_option("input", wargs->input)->required();
  worker->add_option("--part", wargs->part)->required();
  worker->add_option("--name", wargs->name)->required();
  worker->add_option("--hash", wargs->hash)->required();
  worker->add_option("--label", wargs->label);
  worker->add_option("--settings", wargs->settings)->required();
  worker->callback([wargs] {
    // Die with the indexer: a killed run leaves no orphan computing for nobody.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() == 1) return;
    const auto limit = apply_thread_limit();
    IndexSettings s = index_settings_from_json(nlohmann::json::parse(wargs->settings), wargs->part);
    s.pose.solver_progress = false;
    const ShapeRecord r = index_one_shape(wargs->input, wargs->name, wargs->hash, wargs->settings, wargs->label, s);
    ShapeDatabase part = ShapeDatabase::open(wargs->part, ShapeDatabase::Mode::read_write_create);
    part.put(r);
  });

  auto* merge = app.add_subcommand("merge", "combine shape databases (e.g. shards of `unfold index --shard`)");
  struct MergeArgs {
    std::vector<std::string> inputs;
    std::string db, report;
    retrieval::VocabularyOptions vocabulary;
  };
  auto margs = std::make_shared<MergeArgs>();
  merge->add_option("inputs", margs->inputs, "shape databases to merge into --db")->required();
  merge->add_option("--db", margs->db, "the combined database (created if missing)")->required();
  auto* merge_words = merge->add_option("--words", margs->vocabulary.words,
                                        "CM-BOF visual vocabulary size (default: --db's, else the inputs' when they "
                                        "agree, else 1500)")
                          ->capture_default_str()
                          ->check(count_within(2, 100000));
  merge->add_option("--seed", margs->vocabulary.seed, "seed of the vocabulary's k-means")->capture_default_str();
  merge->add_option("--report", margs->report, "write a JSON report: per input the shapes added, replaced and kept");
  merge->callback([margs, merge_words] {
    const auto start = Clock::now();
    const auto limit = apply_thread_limit();
    check_output(margs->report);
    {
      // The report must replace no database (merging into an input is refused below, by name).
      std::vector<std::string> read = margs->inputs;
      read.push_back(margs->db);
      check_distinct_outputs({margs->report}, read);
    }
    // Every input must open as a shape database before the output is created or changed; their
    // settings are read then, for the check against the output's below.
    std::vector<std::optional<std::string>> input_settings;
    for (const auto& in : margs->inputs)
      input_settings.push_back(ShapeDatabase::open(in, ShapeDatabase::Mode::read_only).meta(kIndexSettingsMetaKey));
    io::check_output_path(margs->db);
    std::error_code ec;
    const bool created = !std::filesystem::exists(margs->db, ec);
    // Every input is checked against the output and the others before anything is merged: one
    // refused half-way used to leave the output with the earlier inputs' shapes, described by
    // their own vocabularies instead of a common one (rankings wrong, and no warning).
    {
      std::optional<std::string> reference;
      std::string reference_name;
      // An existing empty file (`--db $(mktemp)`) is a new database, which has no settings yet.
      if (!created && std::filesystem::file_size(margs->db, ec) > 0) {
        reference = ShapeDatabase::open(margs->db, ShapeDatabase::Mode::read_only).meta(kIndexSettingsMetaKey);
        reference_name = margs->db;
      }
      for (std::size_t i = 0; i < margs->inputs.size(); ++i) {
        const std::string& in = margs->inputs[i];
        if (!created && std::filesystem::equivalent(in, margs->db, ec))
          throw Error(in, "cannot merge a database into itself");
        if (!input_settings[i]) continue;
        if (!reference) {
          reference = input_settings[i];
          reference_name = in;
        }
        check_mergeable_settings(*input_settings[i], *reference, in, reference_name);
      }
    }
    std::optional<ShapeDatabase> opened(ShapeDatabase::open(margs->db, ShapeDatabase::Mode::read_write_create));
    ShapeDatabase& db = *opened;
    keep_stored_word_count(db, merge_words, margs->vocabulary.words);
    // A new output takes the inputs' vocabulary size when they agree (shards have none): 1500
    // words for a few shapes' descriptors was a vocabulary no run had asked for.
    if (merge_words->count() == 0 && !db.meta(retrieval::kVocabularyMetaKey)) {
      std::set<int> sizes;
      for (const auto& in : margs->inputs) {
        int words = 0;
        keep_stored_word_count(ShapeDatabase::open(in, ShapeDatabase::Mode::read_only), merge_words, words);
        if (words > 0) sizes.insert(words);
      }
      if (sizes.size() == 1) margs->vocabulary.words = *sizes.begin();
    }
    nlohmann::json report = {{"db", margs->db}, {"inputs", nlohmann::json::array()}};
    try {
      // All or nothing: an input found corrupt, locked or of other settings after earlier ones
      // were merged, or a vocabulary that cannot be trained, left an existing database with
      // shapes that had no histograms (no query could use it) until a later run succeeded.
      ShapeDatabase::Batch batch(db);
      for (std::size_t i = 0; i < margs->inputs.size(); ++i) {
        const std::string& in = margs->inputs[i];
        if (input_settings[i]) check_index_settings(db, *input_settings[i], in);
        const auto m = db.merge_from(in);
        info(fmt::format("{}: {} added, {} replaced, {} kept", in, m.added, m.replaced, m.kept));
        report["inputs"].push_back({{"db", in},
                                    {"added", m.added},
                                    {"replaced", m.replaced},
                                    {"kept", m.kept},
                                    {"same_name_other_file", m.other_inputs}});
        if (!m.other_inputs.empty())
          warn(fmt::format("{}: {} shape name{} already in {} but from another file ({}): one shape per name is kept "
                           "(an indexed one over a failed one, else the later database's)",
                           in, m.other_inputs.size(), m.other_inputs.size() == 1 ? " is" : "s are", margs->db,
                           first_of(m.other_inputs)));
      }
      const auto u = retrieval::update_vocabulary(db, margs->vocabulary);
      print_vocabulary_update(u, margs->vocabulary.words);
      report["vocabulary"] = {{"trained", u.trained}, {"shapes", u.shapes}, {"words", margs->vocabulary.words},
                              {"histograms", u.histograms}, {"seconds", u.seconds}};
      report["neighbour_lists"] = update_neighbour_lists_with_progress(db);
      batch.commit();
    } catch (...) {
      // The batch is rolled back: an existing database is as it was; one this run created is
      // removed again.
      if (created) {
        opened.reset();
        remove_database_files(margs->db);
      }
      throw;
    }
    report["shapes"] = db.size();
    report["seconds"] = seconds_since(start);
    if (!margs->report.empty()) write_json(margs->report, report);
    if (!global_options().quiet) std::fprintf(stderr, "%zu shapes in %s\n", db.size(), margs->db.c_str());
  });
}

}  // namespace unfold::cli

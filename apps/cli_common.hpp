#pragma once
// Conventions shared by every command: verbosity, terminal progress, JSON reports, errors.
#include <CLI/CLI.hpp>
#include <chrono>
#include <nlohmann/json.hpp>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "unfold/common/error.hpp"
#include "unfold/common/timing.hpp"
#include "unfold/retrieval/shared_neighbours.hpp"
#include "unfold/solve/solve_options.hpp"
#include "unfold/tet/tetrahedralize.hpp"

namespace unfold::cli {

// Exit codes besides 0 (success), 1 (an error, one line on stderr) and 2 (bad command line).
/// `unfold index`: the run finished but some shapes failed (each recorded with its error).
constexpr int kExitSomeShapesFailed = 3;
/// `unfold pose` and `unfold example`: the outputs are written, but the solver stopped without
/// converging (a warning says why; the report says "converged": false), so the pose is its last
/// iterate, not a canonical pose. Scripts that want such poses anyway accept 4.
constexpr int kExitNotConverged = 4;
/// The error text of a failed allocation (std::bad_alloc): one line instead of "internal:
/// std::bad_alloc".
inline constexpr const char* kOutOfMemory =
    "out of memory (the input or the options ask for more than this machine has)";

struct GlobalOptions {
  bool quiet = false;
  int verbose = 0;
  int threads = 0;  ///< 0 = all cores
};
GlobalOptions& global_options();

/// True when progress may be drawn: stderr is a terminal and -q was not given.
bool show_progress();

/// "warning: ..." on stderr unless -q.
void warn(const std::string& message);
/// The message with control characters escaped (a file name holding a line break stays on one line).
std::string one_line(const std::string& message);
/// "unfold: error: MESSAGE" on stderr, as one line (one_line), after ending a progress line.
void print_error(const std::string& message);
/// Informational line on stderr with -v.
void info(const std::string& message);


/// Peak resident set size in MiB of this process or of its largest finished child (TetGen runs in
/// one), whichever is larger.
double peak_rss_mb();

/// Writes a JSON document atomically (pretty-printed).
void write_json(const std::string& path, const nlohmann::json& doc);

/// Solver iteration callback: a one-line progress display on a terminal, a line per iteration with
/// -v unless the solver prints its own (solver_prints_iterations: the Newton solver does at -v).
std::function<bool(const solve::IterationInfo&)> solver_progress(int max_iterations, bool solver_prints_iterations = false);
/// A pairwise-matching progress callback: "\rLABEL: done/total pairs" on a terminal.
std::function<void(std::int64_t, std::int64_t)> pair_progress(const std::string& label);
/// Set (to 1) in the environment of a process whose parent draws a progress line on the same
/// terminal (index's workers): warn and info then clear that line before their message.
inline constexpr const char* kClearProgressLineEnv = "UNFOLD_CLEAR_PROGRESS_LINE";
/// Draws TEXT as the progress line (over the previous one) when show_progress(); warn, info and
/// end_progress end it.
void progress_line(const std::string& text);
/// Ends the progress line, if one is drawn.
void end_progress();

/// Applies --threads for the lifetime of the returned object.
std::unique_ptr<tbb::global_control> apply_thread_limit();


/// Checks the surface read from `path` before any work (io::check_surface). Open surfaces,
/// non-manifold edges, several components, faces repeating a vertex, zero-area and duplicate
/// faces throw Error(path, ...) unless `repair` (--repair), which lets the tetrahedralization
/// close holes, drop those faces and unfold every component, and says so on stderr. Defects that
/// do not matter to a tet mesh built from the faces (non-manifold vertices, inconsistent
/// orientation, duplicate or unused vertices) are named in a warning.
void check_input_surface(const std::string& path, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, bool repair);

/// Flushes stdout; throws Error("standard output", "cannot write (REASON)") when the data could not
/// be written, now or at an earlier flush (a full disk, a closed pipe's EPIPE). Data on stdout that
/// was lost is a failure, not a success with nothing to show.
void flush_standard_output();

/// Throws Error(path, "the bounding-box diagonal is D, outside the supported ...: rescale the
/// surface") when the surface's size (of its finite vertices, F m x 3 non-empty) lies outside
/// [kMinSupportedExtent, kMaxSupportedExtent] (common/coordinate_range.hpp). Commands that
/// measure, align, draw or simplify call it after reading: geodesics, principal axes and
/// projections leave doubles' range there, and came out as garbage or an error naming no file.
void check_surface_extent(const std::string& path, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

/// Option checks with one short message each ("--quality: must be >= 0, got -1"). CLI11's own
/// print the whole range of a double in 300 digits and let "nan" through.
/// non_negative: a number >= 0; positive: a number > 0; within: a number in [lo, hi];
/// count_within: an integer in [lo, hi]. Infinity and NaN fail them all.
CLI::Validator non_negative();
CLI::Validator positive();
CLI::Validator within(double lo, double hi);
/// 0 (off) or a value >= lo, e.g. a vertex count to simplify to.
CLI::Validator zero_or_at_least(double lo);
/// --max-tet-volume F (a fraction of the enclosed volume, 0 = no limit), of `pose` and
/// `tetrahedralize`: at least 1e-6, as TetGen then makes up to about a million tets.
void add_max_tet_volume_option(CLI::App& cmd, double& max_volume_fraction);
CLI::Validator count_within(long long lo, long long hi);

/// --repair (sets repair_topology, see check_input_surface) and --no-repair (tet.repair = false:
/// fail on self-intersections instead of moving the few folded vertices apart).
void add_repair_flags(CLI::App& cmd, bool& repair_topology, tet::TetrahedralizeOptions& tet);

/// --match (cmbof or corr) and --word-weights (idf or none) of `benchmark` and `query`.
void add_match_options(CLI::App& cmd, std::string& match, std::string& word_weights);

/// --shared-neighbours K (0 = off) and --shared-weight W of `benchmark` and `query`: the
/// shared-nearest-neighbour re-ranking of retrieval/shared_neighbours.hpp.
void add_shared_neighbour_options(CLI::App& cmd, retrieval::SharedNeighbourOptions& options);
/// Usage errors (CLI::ValidationError, exit 2) for match options the run would ignore:
/// --word-weights with --match corr, --shared-weight without a positive --shared-neighbours.
void check_match_options(const CLI::App& cmd, const std::string& match, const retrieval::SharedNeighbourOptions& shared);

/// Runs f(); an unfold::Error from a stage that does not know the file (tetrahedralization, a
/// solver) is rethrown as "PATH: message", so every error line names the input.
template <class F>
decltype(auto) with_file_context(const std::string& path, F&& f) {
  try {
    return f();
  } catch (const Error& e) {
    throw Error(path, e.what());
  } catch (const std::bad_alloc&) {
    throw Error(path, kOutOfMemory);
  }
}

/// Throws unless PATH names a format the writer knows and can be written (io::check_output_path);
/// checked before long computations, and before any other output is written.
void check_surface_output(const std::string& path);
/// Warns when PATH's format (STL) cannot keep the vertex order of a pose.
void warn_if_vertex_order_is_lost(const std::string& path);

/// The largest tet's share of the whole tet mesh's volume (V n x 3, T k x 4); 0 for no tets.
double largest_tet_volume_fraction(const Eigen::MatrixXd& V, const Eigen::MatrixXi& T);
/// Warns when --max-tet-volume (a fraction of the enclosed volume, 0 = none) is below the largest
/// tet's share (largest_tet_volume_fraction) of `input`'s tet mesh: TetGen adds no points on the
/// surface (-Y), so it cannot split a tet whose split point would lie there, and it ignores the
/// bound then without saying so.
void warn_if_tet_volume_bound_unmet(const std::string& input, double max_volume_fraction, double largest_fraction);
/// Warns when the tetrahedralization's repair of self-intersections or degenerate faces moved
/// `moved` input vertices, at most `displacement` (file units, against the bounding-box diagonal):
/// the output no longer has the input's exact vertex positions (check_input_surface cannot see
/// self-intersections).
void warn_if_repair_moved_vertices(const std::string& input, int moved, double displacement, double bbox_diagonal);
void check_volume_output(const std::string& path);
/// io::check_output_path for an optional output (--report FILE and the like; empty = none).
void check_output(const std::string& path);
/// The first of `names` and ", ..." when there are more: a list named in a one-line message.
/// Precondition: names is not empty.
std::string first_of(const std::vector<std::string>& names);
/// Throws when two of a command's outputs (empty = not given) name one file, or one names an
/// input (a file the command reads: a mesh, the database). A .node output stands for its .ele too.
void check_distinct_outputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs = {});

/// Adds the commands; each file in apps/commands defines one.
void add_pose_command(CLI::App& app);
void add_tetrahedralize_command(CLI::App& app);
void add_example_command(CLI::App& app);
void add_evaluate_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_correspond_command(CLI::App& app);
void add_check_command(CLI::App& app);
void add_index_command(CLI::App& app);
void add_simplify_command(CLI::App& app);
void add_query_command(CLI::App& app);
void add_benchmark_command(CLI::App& app);
void add_list_command(CLI::App& app);
void add_export_command(CLI::App& app);

}  // namespace unfold::cli

#pragma once
// Conventions shared by every command: verbosity, terminal progress, JSON reports, errors.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <memory>
#include <string>

#include <tbb/global_control.h>

#include "unfold/solve/solve_options.hpp"

namespace unfold::cli {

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
/// Informational line on stderr with -v.
void info(const std::string& message);

/// Peak resident set size of this process in MiB.
double peak_rss_mb();

/// Writes a JSON document atomically (pretty-printed).
void write_json(const std::string& path, const nlohmann::json& doc);

/// Solver iteration callback: a one-line progress display on a terminal, a line per iteration with -v.
std::function<bool(const solve::IterationInfo&)> solver_progress(int max_iterations);
/// Ends a progress line started by solver_progress.
void end_progress();

/// Applies --threads for the lifetime of the returned object.
std::unique_ptr<tbb::global_control> apply_thread_limit();


/// Throws unless PATH names a format the writer knows (checked before long computations).
void check_surface_output(const std::string& path);
void check_volume_output(const std::string& path);

/// Adds the commands; each file in apps/commands defines one.
void add_pose_command(CLI::App& app);
void add_tetrahedralize_command(CLI::App& app);
void add_example_command(CLI::App& app);
void add_evaluate_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_correspond_command(CLI::App& app);

}  // namespace unfold::cli

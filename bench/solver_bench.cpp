// Solver benchmark (issue 9): runs the dedicated Newton solver and the Ipopt reference side by side
// on generated articulated shapes of about 3K, 9K, 20K and 45K tets, on SCAPE mesh000 and on
// McGill b60 (a hand), one `unfold pose` process per mesh and solver so that each peak RSS is its
// own, and prints one Markdown row per mesh and solver plus the fitted time exponent.
//   solver_bench [--cli build/unfold] [--data ../shared/data] [--out build/solver-bench]
//                [--solvers newton,ipopt] [--generated-only] [--cached] [--repeat N] [--meshes A,B]
// With --repeat N every mesh's solvers run in turn N times (A B A B ...) and the seconds are the
// median, with the range beside it: this machine's speed drifts by 20 % within minutes, and taking
// the solvers in turn lets the drift hit all of them alike.
// A --solvers entry is a solver name (run with --solver NAME) or LABEL=OPTIONS, a labelled
// configuration run with those `unfold pose` options, e.g. "coarse=--solver newton --coarse-start 2000".
#include <CLI/CLI.hpp>
#include <sys/wait.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "unfold/example/articulated_shape.hpp"
#include "unfold/io/mesh_io.hpp"

namespace fs = std::filesystem;

namespace {

struct Mesh {
  std::string name;
  fs::path path;
  bool generated = false;
};

struct Run {
  bool ok = false;
  long tets = 0;
  double seconds = 0, energy = 0, volume_error = 0, min_vol_over_eps = 0, rss_mb = 0;
  int iterations = 0, factorizations = 0;
  bool converged = false;
  std::string status;
};

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// A --solvers entry: its label and the `unfold pose` options that select it.
struct SolverConfig {
  std::string label, options;
};

SolverConfig solver_config(const std::string& entry) {
  const size_t eq = entry.find('=');
  if (eq == std::string::npos) return {entry, "--solver " + entry};
  return {entry.substr(0, eq), entry.substr(eq + 1)};
}

Run run_pose(const std::string& cli, const Mesh& mesh, const SolverConfig& solver, const std::string& pose_options,
             const fs::path& out, bool cached) {
  const fs::path report = out / fmt::format("{}-{}.json", mesh.name, solver.label);
  const fs::path pose = out / fmt::format("{}-{}.off", mesh.name, solver.label);
  // What the report was made from: the options and the input's content (the binary may differ, as
  // when one solver's reports are copied in and only the other runs). --cached reuses a report
  // only when this key, stored beside it, is the same: a report of other options or of another
  // version of a generated mesh used to stand in silently.
  const fs::path key_file = out / fmt::format("{}-{}.key", mesh.name, solver.label);
  const std::string key =
      fmt::format("pose {} {}\ninput {} {:016x}\n", solver.options, pose_options, mesh.path.string(),
                  std::hash<std::string>{}(unfold::io::read_file_bytes(mesh.path)));
  auto stored_key = [&] {
    std::ifstream in(key_file);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  if (cached && fs::exists(report) && stored_key() != key)
    std::fprintf(stderr, "solver_bench: %s made with other options or input: running again\n", report.string().c_str());
  if (!cached || !fs::exists(report) || stored_key() != key) {
    // An earlier run's files must not stand in for a run that fails now.
    fs::remove(report);
    fs::remove(pose);
    fs::remove(key_file);
    const std::string cmd = fmt::format("{} -q pose {} {} {} -o {} --report {}", shell_quote(cli),
                                        shell_quote(mesh.path.string()), solver.options, pose_options,
                                        shell_quote(pose.string()), shell_quote(report.string()));
    std::fprintf(stderr, "solver_bench: %s\n", cmd.c_str());
    // Exit code 4: the solver did not converge; the report says so and the row shows it.
    const int status = std::system(cmd.c_str());
    if (status != 0 && !(WIFEXITED(status) && WEXITSTATUS(status) == 4)) {
      std::fprintf(stderr, "solver_bench: %s with %s failed\n", mesh.name.c_str(), solver.label.c_str());
      return {};
    }
    unfold::io::write_file_atomic(key_file, key);
  }
  Run r;
  std::ifstream in(report);
  if (!in) return r;
  nlohmann::json j;
  in >> j;
  r.ok = true;
  r.tets = j["volume"]["tets"].get<long>();
  r.seconds = j["seconds"]["solve"].get<double>();
  r.iterations = j["iterations"].get<int>();
  r.factorizations = j.value("factorizations", 0);
  r.energy = j["energy"]["final"].get<double>();
  r.volume_error = j["constraints"]["max_relative_volume_error"].get<double>();
  r.min_vol_over_eps = j["constraints"]["min_tet_volume_over_eps"].get<double>();
  r.rss_mb = j.value("peak_rss_mb", 0.0);
  r.converged = j["converged"].get<bool>();
  r.status = j["status"].get<std::string>();
  return r;
}

// Comma-separated entries of `list`, empty ones dropped.
std::vector<std::string> split_commas(const std::string& list) {
  std::vector<std::string> out;
  for (size_t start = 0; start <= list.size();) {
    const size_t comma = std::min(list.find(',', start), list.size());
    if (comma > start) out.push_back(list.substr(start, comma - start));
    start = comma + 1;
  }
  return out;
}

// Least-squares slope of log(seconds) against log(tets).
double fitted_exponent(const std::vector<std::pair<double, double>>& tets_seconds) {
  if (tets_seconds.size() < 2) return NAN;
  Eigen::MatrixXd A(tets_seconds.size(), 2);
  Eigen::VectorXd b(tets_seconds.size());
  for (size_t i = 0; i < tets_seconds.size(); ++i) {
    A(i, 0) = std::log(tets_seconds[i].first);
    A(i, 1) = 1.0;
    b[i] = std::log(tets_seconds[i].second);
  }
  return A.colPivHouseholderQr().solve(b)[0];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Newton solver against the Ipopt reference, side by side"};
  std::string cli = "build/unfold", data = "../shared/data", out = "build/solver-bench", solver_list = "newton,ipopt";
  // The README's table: TetGen -pY meshes (the paper's tet counts, issue 9) and the linear charge,
  // the pose defaults before session 12.
  std::string pose_options = "--quality 0 --charge linear";
  bool generated_only = false, cached = false;
  int repeat = 1;
  std::string mesh_list;
  app.add_option("--cli", cli, "the unfold executable")->capture_default_str();
  app.add_option("--data", data, "the shared benchmark data")->capture_default_str();
  app.add_option("--out", out, "directory for generated meshes, poses and reports")->capture_default_str();
  app.add_option("--solvers", solver_list, "comma-separated solvers (NAME, or LABEL=pose options); the last is the reference for the speed-up")
      ->capture_default_str();
  app.add_flag("--generated-only", generated_only, "skip SCAPE mesh000 and McGill b60");
  auto* cached_flag = app.add_flag("--cached", cached, "reuse reports already in --out");
  app.add_option("--repeat", repeat, "run every mesh's solvers in turn this many times; seconds = the median (range beside it)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100))
      ->excludes(cached_flag);
  app.add_option("--meshes", mesh_list, "comma-separated mesh labels to run (gen-3k, gen-9k, gen-20k, gen-45k, scape-mesh000, mcgill-b60-hand; default all)");
  app.add_option("--pose-options", pose_options, "more `unfold pose` options for every run (\"\" = its defaults)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  std::vector<SolverConfig> solvers;
  for (const std::string& entry : split_commas(solver_list)) solvers.push_back(solver_config(entry));
  // Surface vertex targets that give about 3K, 9K, 20K and 45K tets with TetGen -pY, and the
  // benchmark's two meshes from the shared data.
  const std::vector<std::pair<std::string, int>> generated = {
      {"gen-3k", 1000}, {"gen-9k", 2100}, {"gen-20k", 4650}, {"gen-45k", 10500}};
  const std::vector<std::pair<std::string, std::string>> shared = {
      {"scape-mesh000", "scape/mesh000.off.xz"}, {"mcgill-b60-hand", "mcgill_articulated/b60.obj.xz"}};
  const std::vector<std::string> wanted = split_commas(mesh_list);
  for (const std::string& w : wanted) {
    auto named = [&](const auto& entry) { return entry.first == w; };
    if (std::none_of(generated.begin(), generated.end(), named) && std::none_of(shared.begin(), shared.end(), named)) {
      std::fprintf(stderr, "solver_bench: error: --meshes: unknown mesh '%s'\n", w.c_str());
      return 2;
    }
  }
  auto is_wanted = [&](const std::string& label) {
    return wanted.empty() || std::find(wanted.begin(), wanted.end(), label) != wanted.end();
  };
  fs::create_directories(out);

  std::vector<Mesh> meshes;
  for (const auto& [label, vertices] : generated) {
    if (!is_wanted(label)) continue;
    Mesh m{label, fs::path(out) / (label + ".off"), true};
    // Generated every run (well under a second): a file from an older generator must not stand in.
    // It is rewritten only when it changed, and the reports' keys hold its content.
    Eigen::MatrixXd V;
    Eigen::MatrixXi F;
    unfold::example::ArticulatedShapeOptions o;
    o.target_vertices = vertices;
    unfold::example::articulated_shape(o, V, F);
    const fs::path fresh = fs::path(out) / (label + ".new.off");
    unfold::io::write_surface(fresh, V, F);
    if (fs::exists(m.path) && unfold::io::read_file_bytes(m.path) == unfold::io::read_file_bytes(fresh)) fs::remove(fresh);
    else fs::rename(fresh, m.path);
    meshes.push_back(m);
  }
  if (!generated_only) {
    for (const auto& [label, rel] : shared) {
      if (!is_wanted(label)) continue;
      const fs::path p = fs::path(data) / rel;
      if (fs::exists(p)) meshes.push_back({label, p, false});
      else std::fprintf(stderr, "solver_bench: skipping %s: %s not found\n", label.c_str(), p.string().c_str());
    }
  }

  std::map<std::string, std::vector<std::pair<double, double>>> series;
  std::printf("| mesh | solver | tets | seconds | iterations | factorizations | converged | final energy | max rel. volume error | min vol/eps | peak RSS MB | speed-up |\n");
  std::printf("|---|---|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|\n");
  for (const Mesh& m : meshes) {
    std::vector<Run> runs(solvers.size());
    std::vector<std::vector<double>> seconds(solvers.size());
    for (int round = 0; round < repeat; ++round)
      for (size_t k = 0; k < solvers.size(); ++k) {
        if (round > 0 && !runs[k].ok) continue;  // a failed run fails the row: not run again
        Run r = run_pose(cli, m, solvers[k], pose_options, out, cached);
        seconds[k].push_back(r.seconds);
        runs[k] = r;
      }
    std::vector<std::string> seconds_cell(solvers.size());
    for (size_t k = 0; k < solvers.size(); ++k) {
      std::vector<double>& s = seconds[k];
      std::sort(s.begin(), s.end());
      if (s.empty()) continue;
      runs[k].seconds = s.size() % 2 ? s[s.size() / 2] : 0.5 * (s[s.size() / 2 - 1] + s[s.size() / 2]);
      seconds_cell[k] = s.size() == 1 ? fmt::format("{:.2f}", runs[k].seconds)
                                      : fmt::format("{:.2f} ({:.2f}-{:.2f})", runs[k].seconds, s.front(), s.back());
    }
    const Run& ref = runs.back();
    for (size_t k = 0; k < solvers.size(); ++k) {
      const Run& r = runs[k];
      if (!r.ok) {
        std::printf("| %s | %s | failed | | | | | | | | | |\n", m.name.c_str(), solvers[k].label.c_str());
        continue;
      }
      // The fit takes converged runs only: a run stopped at the iteration limit says nothing of growth.
      if (m.generated && r.converged && r.seconds > 0) series[solvers[k].label].push_back({static_cast<double>(r.tets), r.seconds});
      const std::string speedup = ref.ok && r.seconds > 0 ? fmt::format("{:.1f}x", ref.seconds / r.seconds) : "";
      std::printf("%s\n", fmt::format("| {} | {} | {} | {} | {} | {} | {} | {:.7f} | {:.1e} | {:.3f} | {:.0f} | {} |", m.name,
                                      solvers[k].label, r.tets, seconds_cell[k], r.iterations,
                                      r.factorizations > 0 ? std::to_string(r.factorizations) : "n/a", r.converged ? "yes" : "**no**",
                                      r.energy, r.volume_error, r.min_vol_over_eps, r.rss_mb, speedup)
                              .c_str());
    }
  }
  std::printf("\n");
  for (const SolverConfig& s : solvers) {
    const auto& points = series[s.label];
    if (points.size() < 2) {
      std::printf("%s: fewer than 2 converged generated meshes, no exponent\n", s.label.c_str());
      continue;
    }
    std::printf("%s: seconds grow as tets^%.2f over the generated series (%zu converged meshes)\n", s.label.c_str(),
                fitted_exponent(points), points.size());
  }
  return 0;
}

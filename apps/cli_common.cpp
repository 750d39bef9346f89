#include "cli_common.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>

#include "unfold/common/coordinate_range.hpp"
#include "unfold/common/error.hpp"
#include "unfold/energy/tet_volume.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/io/surface_check.hpp"
#include "unfold/common/json_text.hpp"

namespace unfold::cli {

GlobalOptions& global_options() {
  static GlobalOptions options;
  return options;
}

bool show_progress() { return !global_options().quiet && isatty(STDERR_FILENO); }

namespace {
// "\r\033[K" in a worker whose parent's progress line may be open on the same terminal.
const char* line_start() {
  static const bool clear = std::getenv(kClearProgressLineEnv) != nullptr;
  return clear ? "\r\033[K" : "";
}
}  // namespace

std::string one_line(const std::string& message) {
  std::string out;
  out.reserve(message.size());
  for (const char c : message) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n') out += "\\n";
    else if (c == '\r') out += "\\r";
    else if ((u < 0x20 && c != '\t') || u == 0x7f) out += fmt::format("\\x{:02x}", u);
    else out += c;
  }
  return out;
}

void print_error(const std::string& message) {
  end_progress();
  std::fprintf(stderr, "unfold: error: %s\n", one_line(message).c_str());
}

void warn(const std::string& message) {
  if (global_options().quiet) return;
  end_progress();  // a message glued onto a progress line was hard to read
  std::fprintf(stderr, "%sunfold: warning: %s\n", line_start(), one_line(message).c_str());
}

void info(const std::string& message) {
  if (global_options().verbose == 0 || global_options().quiet) return;
  end_progress();
  std::fprintf(stderr, "%s%s\n", line_start(), one_line(message).c_str());
}

double peak_rss_mb() {
  // TetGen runs in a forked child (tet/tetgen_process), whose peak is not the process's own.
  rusage self{}, children{};
  getrusage(RUSAGE_SELF, &self);
  getrusage(RUSAGE_CHILDREN, &children);
  return std::max(self.ru_maxrss, children.ru_maxrss) / 1024.0;  // Linux reports KiB
}

void flush_standard_output() {
  // The error may come from an earlier flush, when errno says nothing more.
  errno = 0;
  const bool flush_failed = std::fflush(stdout) != 0;
  if (flush_failed || std::ferror(stdout))
    throw Error("standard output", flush_failed && errno != 0
                                       ? "cannot write (" + std::string(std::strerror(errno)) + ")"
                                       : std::string("cannot write"));
}

void check_surface_extent(const std::string& path, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  if (F.rows() == 0) return;  // the readers refuse such files; nothing to measure
  const double diagonal = finite_bounding_box_diagonal(V);
  if (!extent_is_supported(diagonal)) throw Error(path, unsupported_extent_message(diagonal));
}

void check_input_surface(const std::string& path, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, bool repair) {
  const io::SurfaceDefects d = io::check_surface(V, F);
  // A double keeps 16 digits of a coordinate: a surface a million times its size away from the
  // origin keeps 10 at its own scale, and its tets' volumes fewer still (at 1e15 the solve moved
  // no vertex and reported convergence).
  if (d.bbox_diagonal > 0 && V.allFinite()) {
    const double offset = V.cwiseAbs().maxCoeff();
    if (offset > 1e6 * d.bbox_diagonal)
      warn(fmt::format("{}: the surface lies {:.2g} times its size away from the origin, so its coordinates keep "
                       "about {:.0f} digits at its own scale: translate it near the origin for exact results",
                       path, offset / d.bbox_diagonal, std::max(0.0, 16.0 - std::log10(offset / d.bbox_diagonal))));
  }
  if (d.clean()) return;
  if (d.faces > 0 && !extent_is_supported(d.bbox_diagonal))  // no repair changes a size
    throw Error(path, unsupported_extent_message(d.bbox_diagonal));
  io::SurfaceDefects blocking, tolerated;
  blocking.faces = tolerated.faces = d.faces;
  blocking.bbox_diagonal = tolerated.bbox_diagonal = d.bbox_diagonal;  // a supported size (checked above)
  tolerated.components = 1;
  blocking.boundary_edges = d.boundary_edges;
  blocking.non_manifold_edges = d.non_manifold_edges;
  blocking.components = d.components;
  blocking.repeated_index_faces = d.repeated_index_faces;
  blocking.zero_area_faces = d.zero_area_faces;
  blocking.duplicate_faces = d.duplicate_faces;
  tolerated.non_manifold_vertices = d.non_manifold_vertices;
  tolerated.misoriented_edges = d.misoriented_edges;
  tolerated.duplicate_vertices = d.duplicate_vertices;
  tolerated.unreferenced_vertices = d.unreferenced_vertices;
  if (!tolerated.clean())
    warn(fmt::format("{}: {} (tolerated: the tet mesh is built from the faces{})", path, tolerated.describe(),
                     tolerated.unreferenced_vertices > 0 ? "; unused vertices stay in place" : ""));
  if (blocking.clean()) return;
  if (!repair)
    throw Error(path, blocking.describe() +
                          "; rerun with --repair to close holes, drop degenerate or duplicate faces and unfold every "
                          "component");
  warn(fmt::format("{}: repairing {}", path, blocking.describe()));
}

void add_repair_flags(CLI::App& cmd, bool& repair_topology, tet::TetrahedralizeOptions& tet) {
  auto* repair = cmd.add_flag("--repair", repair_topology,
                              "repair open, non-manifold, multi-component or degenerate input (close holes, drop "
                              "degenerate and duplicate faces, unfold every component) instead of failing");
  cmd.add_flag("--no-repair", [&tet](std::int64_t) { tet.repair = false; },
               "fail on self-intersecting or open input instead of repairing it in the tetrahedralization (moving "
               "the few folded vertices apart, closing holes)")
      ->excludes(repair);
}

namespace {

// A finite number (the whole text), or nullopt.
std::optional<double> parse_number(const std::string& s) {
  double v = 0;
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, v);
  if (r.ec != std::errc() || r.ptr != end || !std::isfinite(v)) return std::nullopt;
  return v;
}

CLI::Validator number_check(std::function<bool(double)> ok, const std::string& rule, const std::string& desc) {
  return CLI::Validator(
      [ok, rule](std::string& s) -> std::string {
        const auto v = parse_number(s);
        if (!v) return "not a finite number: '" + s + "'";
        return ok(*v) ? std::string() : "must be " + rule + ", got " + s;
      },
      desc);
}

}  // namespace

CLI::Validator non_negative() { return number_check([](double v) { return v >= 0; }, ">= 0", "NONNEGATIVE"); }

CLI::Validator positive() { return number_check([](double v) { return v > 0; }, "> 0", "POSITIVE"); }

CLI::Validator zero_or_at_least(double lo) {
  const std::string rule = fmt::format("0 or >= {}", lo);
  return number_check([lo](double v) { return v == 0 || v >= lo; }, rule, rule);
}

CLI::Validator within(double lo, double hi) {
  const std::string range = fmt::format("in [{}, {}]", lo, hi);
  return number_check([lo, hi](double v) { return v >= lo && v <= hi; }, range, range);
}

void add_max_tet_volume_option(CLI::App& cmd, double& max_volume_fraction) {
  cmd.add_option("--max-tet-volume", max_volume_fraction,
                 "largest tet volume as a fraction of the enclosed volume (0 = no limit; at least 1e-6, about a "
                 "million tets)")
      ->capture_default_str()
      ->check(zero_or_at_least(1e-6));
}

CLI::Validator count_within(long long lo, long long hi) {
  const std::string range = fmt::format("an integer in [{}, {}]", lo, hi);
  return CLI::Validator(
      [lo, hi, range](std::string& s) -> std::string {
        long long v = 0;
        const char* end = s.data() + s.size();
        const auto r = std::from_chars(s.data(), end, v);
        if (r.ec != std::errc() || r.ptr != end) return "not an integer: '" + s + "'";
        return v >= lo && v <= hi ? std::string() : "must be " + range + ", got " + s;
      },
      fmt::format("INT in [{} - {}]", lo, hi));
}

double largest_tet_volume_fraction(const Eigen::MatrixXd& V, const Eigen::MatrixXi& T) {
  if (T.rows() == 0) return 0.0;
  const Eigen::VectorXd volumes = energy::tet_volumes(V, T);
  const double total = volumes.sum();
  return total > 0 ? volumes.maxCoeff() / total : 0.0;
}

void warn_if_tet_volume_bound_unmet(const std::string& input, double max_volume_fraction, double largest) {
  if (max_volume_fraction > 0 && largest > max_volume_fraction * (1 + 1e-9))
    warn(fmt::format("{}: the largest tet holds {:.3g} of the volume, above --max-tet-volume {:g}: TetGen adds no "
                     "points on the surface, so it could not split it",
                     input, largest, max_volume_fraction));
}

void warn_if_repair_moved_vertices(const std::string& input, int moved, double displacement, double bbox_diagonal) {
  if (moved == 0) return;
  warn(fmt::format("{}: the surface intersects itself or has degenerate faces; the repair moved {} vertices, at most "
                   "{:.3g} ({:.1f} % of the bounding-box diagonal)",
                   input, moved, displacement, bbox_diagonal > 0 ? 100.0 * displacement / bbox_diagonal : 0.0));
}

void add_match_options(CLI::App& cmd, std::string& match, std::string& word_weights) {
  cmd.add_option("--match", match, "cmbof (CM-BOF histograms) or corr (correspondence cost, Eq. 10)")
      ->capture_default_str()
      ->check(CLI::IsMember({"cmbof", "corr"}));
  cmd.add_option("--word-weights", word_weights,
                 "CM-BOF view distance: idf (words weighted by the database's inverse view frequency) or "
                 "none (every word 1, as Lian et al. 2010)")
      ->capture_default_str()
      ->check(CLI::IsMember({"idf", "none"}));
}

void add_shared_neighbour_options(CLI::App& cmd, retrieval::SharedNeighbourOptions& options) {
  auto* k = cmd.add_option("--shared-neighbours", options.neighbours,
                           "re-rank by shared nearest neighbours: a model's distance shrinks by up to --shared-weight "
                           "when it is among the query's K nearest database shapes and shares them (0 = off, the "
                           "paper's ranking; a query uses the lists `unfold index` stored for CM-BOF with idf weights "
                           "up to K = 32, else it matches the database pairwise)")
                ->capture_default_str()
                ->check(count_within(0, 1000000));
  const CLI::Validator half_open(
      [](std::string& s) -> std::string {
        double w = -1;
        try {
          w = std::stod(s);
        } catch (const std::exception&) {
        }
        return w >= 0 && w < 1 ? std::string() : "must be in [0, 1), got " + s;
      },
      "in [0, 1)");
  cmd.add_option("--shared-weight", options.weight, "how far a full shared-neighbour vote shrinks a distance")
      ->capture_default_str()
      ->check(half_open)
      ->needs(k);
}

void check_match_options(const CLI::App& cmd, const std::string& match, const retrieval::SharedNeighbourOptions& shared) {
  if (match == "corr" && cmd.count("--word-weights") > 0)
    throw CLI::ValidationError("--word-weights", "applies to --match cmbof only (the correspondence cost has no words)");
  if (shared.neighbours == 0 && cmd.count("--shared-weight") > 0)
    throw CLI::ValidationError("--shared-weight", "needs --shared-neighbours K with K > 0 (0 turns the re-ranking off)");
}

void write_json(const std::string& path, const nlohmann::json& doc) {
  io::write_file_atomic(path, json_text(doc, 2) + "\n");
}

std::unique_ptr<tbb::global_control> apply_thread_limit() {
  if (global_options().threads <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                               global_options().threads);
}

void check_surface_output(const std::string& path) {
  if (path.empty()) throw Error("the output file name is empty");
  const std::string ext = io::mesh_extension(path);
  if (ext.empty())
    throw Error(path, "the output file name has no mesh extension (expected .off, .obj, .ply, .stl, optionally .gz/.xz)");
  if (ext != ".off" && ext != ".obj" && ext != ".ply" && ext != ".stl")
    throw Error(path, fmt::format("unsupported output format '{}' (expected .off, .obj, .ply, .stl)", ext));
  io::check_output_path(path);
}

void warn_if_vertex_order_is_lost(const std::string& path) {
  if (io::mesh_extension(path) == ".stl")
    warn(fmt::format("{}: STL stores every triangle's corners, not shared vertices: the file keeps the shape, but "
                     "not the vertex order (vertex i of the input is vertex i of the pose) that evaluate, correspond "
                     "and the ground truth rely on; write .off, .obj or .ply to keep it",
                     path));
}

void check_volume_output(const std::string& path) {
  const std::string ext = io::mesh_extension(path);
  if (ext.empty()) throw Error(path, "the output file name has no volume mesh extension (expected .mesh or .node)");
  if (ext != ".mesh" && ext != ".node")
    throw Error(path, fmt::format("unsupported volume mesh format '{}' (expected .mesh or .node)", ext));
  io::check_output_path(path);
  if (ext == ".node") io::check_output_path(io::tetgen_ele_path(path));
}

void check_output(const std::string& path) {
  if (!path.empty()) io::check_output_path(path);
}

std::string first_of(const std::vector<std::string>& names) {
  return names.front() + (names.size() > 1 ? ", ..." : "");
}

void check_distinct_outputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs) {
  std::vector<std::filesystem::path> given, read;
  for (const std::string& p : outputs) {
    if (p.empty()) continue;
    given.emplace_back(p);
    if (io::mesh_extension(p) == ".node") given.push_back(io::tetgen_ele_path(p));
  }
  for (const std::string& p : inputs)
    if (!p.empty()) read.emplace_back(p);
  io::check_distinct_outputs(given, read);
}

namespace {
bool progress_line_open = false;
}

void progress_line(const std::string& text) {
  if (!show_progress()) return;
  // Clear to the end of the line: a shorter line over a longer one left the old text visible.
  std::fprintf(stderr, "\r\033[K%s", text.c_str());
  std::fflush(stderr);
  progress_line_open = true;
}

std::function<bool(const solve::IterationInfo&)> solver_progress(int max_iterations, bool solver_prints_iterations) {
  return [max_iterations, solver_prints_iterations](const solve::IterationInfo& it) {
    if (global_options().quiet) return true;
    if (global_options().verbose > 0) {
      if (solver_prints_iterations) return true;  // its own line already says all of this
      std::fprintf(stderr, "iter %4d  energy %.10g  violation %.2e  optimality %.2e  %.1f s\n", it.iteration,
                   it.energy, it.constraint_violation, it.optimality, it.seconds);
    } else {
      progress_line(fmt::format("solving: iteration {}/{}  energy {:.8g}  violation {:.1e}  {:.1f} s", it.iteration,
                                max_iterations, it.energy, it.constraint_violation, it.seconds));
    }
    return true;
  };
}

std::function<void(std::int64_t, std::int64_t)> pair_progress(const std::string& label) {
  return [label](std::int64_t done, std::int64_t total) {
    progress_line(fmt::format("{}: {}/{} pairs", label, done, total));
  };
}

void end_progress() {
  if (progress_line_open) std::fprintf(stderr, "\n");
  progress_line_open = false;
}

}  // namespace unfold::cli

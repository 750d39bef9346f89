// unfold list --db DB: what a shape database holds, one row per shape; unfold export --db DB NAME
// -o OUT: a stored canonical pose as a mesh file. Without them a database's poses and errors were
// reachable only through SQL.
#include <fmt/format.h>

#include <filesystem>
#include <map>
#include <set>

#include "cli_common.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/retrieval/shape_database.hpp"
#include "unfold/common/json_text.hpp"

namespace unfold::cli {
namespace {

using retrieval::ShapeDatabase;
using retrieval::ShapeRecord;

/// The fields of a stored pose report that `list` shows (absent ones stay null: MDS methods and
/// `--method input` have no solver).
nlohmann::json list_row(const std::string& db, const ShapeRecord& r) {
  nlohmann::json row = {{"name", r.name},     {"class", r.label}, {"ok", r.ok},
                        {"source", r.source_path}, {"seconds", r.seconds}, {"vertices", r.num_vertices},
                        {"faces", r.num_faces}};
  if (!r.ok) row["error"] = r.error;
  if (r.ok && !r.pose_report.empty()) {
    const nlohmann::json report = nlohmann::json::parse(r.pose_report, nullptr, false);
    if (!report.is_object()) throw Error(db, fmt::format("shape '{}': the stored pose report is not a JSON object", r.name));
    for (const char* key : {"method", "converged", "iterations", "stretch_percent"})
      if (report.contains(key)) row[key] = report[key];
    // A hand-edited or foreign report: its fields are shown as they are, but "converged" is counted.
    if (row.contains("converged") && !row["converged"].is_boolean())
      throw Error(db, fmt::format("shape '{}': the stored pose report's \"converged\" is not true or false", r.name));
  }
  return row;
}

/// A table cell: "-" for an absent, null or empty value.
std::string cell(const nlohmann::json& row, const char* key, const char* format) {
  if (!row.contains(key) || row[key].is_null() || (row[key].is_string() && row[key].get<std::string>().empty()))
    return "-";
  const nlohmann::json& v = row[key];
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number_integer()) return fmt::format(fmt::runtime(format), v.get<long long>());
  if (v.is_number()) return fmt::format(fmt::runtime(format), v.get<double>());
  return v.get<std::string>();
}

/// Output file of shape `name` in folder `dir`: its name with the extension replaced ("b0.obj" ->
/// "b0.off"). Two stored names can give one file (b0.obj and b0.off); the caller refuses that.
std::filesystem::path export_path(const std::filesystem::path& dir, const std::string& name, const std::string& ext) {
  std::filesystem::path file(name);
  file.replace_extension(ext);
  return dir / file.filename();
}

}  // namespace

void add_list_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("list", "list the shapes of a database: class, status, vertices, convergence");
  struct Args {
    std::string db;
    bool failed = false, json = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("--db", args->db, "shape database made by `unfold index`")->required();
  cmd->add_flag("--failed", args->failed, "only the shapes whose indexing failed, with their errors");
  cmd->add_flag("--json", args->json, "print a JSON array instead of a table");
  cmd->callback([args] {
    const auto db = ShapeDatabase::open(args->db, ShapeDatabase::Mode::read_only);
    nlohmann::json rows = nlohmann::json::array();
    // The counts are over the whole database, whatever --failed shows.
    int shapes = 0, failed = 0, not_converged = 0;
    for (const ShapeRecord& r : db.shapes(retrieval::Columns::pose_report)) {
      nlohmann::json row = list_row(args->db, r);
      ++shapes;
      failed += !r.ok;
      not_converged += row.contains("converged") && !row["converged"].get<bool>();
      if (!args->failed || !r.ok) rows.push_back(std::move(row));
    }
    if (args->json) {
      std::printf("%s\n", json_text(rows, 2).c_str());
    } else {
      std::printf("%-28s %-12s %-6s %9s %9s %-9s %10s %9s %9s  %s\n", "name", "class", "ok", "vertices", "faces",
                  "converged", "iterations", "stretch%", "seconds", "error");
      for (const auto& row : rows)
        std::printf("%-28s %-12s %-6s %9s %9s %-9s %10s %9s %9s  %s\n", cell(row, "name", "{}").c_str(),
                    cell(row, "class", "{}").c_str(),
                    cell(row, "ok", "{}").c_str(), cell(row, "vertices", "{}").c_str(), cell(row, "faces", "{}").c_str(),
                    cell(row, "converged", "{}").c_str(), cell(row, "iterations", "{}").c_str(),
                    cell(row, "stretch_percent", "{:.1f}").c_str(), cell(row, "seconds", "{:.1f}").c_str(),
                    cell(row, "error", "{}").c_str());
    }
    info(fmt::format("{}: {} shapes, {} failed, {} not converged", args->db, shapes, failed, not_converged));
  });
}

void add_export_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("export", "write stored canonical poses of a database as mesh files");
  struct Args {
    std::string db, output, out_dir, format = "off";
    std::vector<std::string> names;
    bool all = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("names", args->names, "stored shape names (as `unfold list` prints them, e.g. b0.obj)");
  cmd->add_option("--db", args->db, "shape database made by `unfold index`")->required();
  cmd->add_option("-o,--output", args->output, "the pose of the one named shape (.off .obj .ply .stl, optionally .gz/.xz)");
  cmd->add_option("--out-dir", args->out_dir,
                  "write every named shape (or with --all every indexed one) into this folder as NAME.FORMAT");
  cmd->add_flag("--all", args->all, "every successfully indexed shape (with --out-dir)");
  auto* format = cmd->add_option("--format", args->format, "file format in --out-dir")
                     ->capture_default_str()
                     ->check(CLI::IsMember({"off", "obj", "ply", "stl"}));
  cmd->callback([args, format] {
    const bool to_folder = !args->out_dir.empty();
    if (to_folder == !args->output.empty()) throw CLI::ValidationError("export", "give exactly one of -o and --out-dir");
    // With -o the file name's extension is the format; a --format beside it was ignored.
    if (!to_folder && format->count() > 0)
      throw CLI::ValidationError("--format", "applies to --out-dir only; with -o the extension of the file name is the format");
    if (!to_folder && (args->all || args->names.size() != 1))
      throw CLI::ValidationError("export", "-o writes one shape: name exactly one (or use --out-dir)");
    if (args->all && !args->names.empty()) throw CLI::ValidationError("export", "--all takes no shape names");
    if (!args->all && args->names.empty()) throw CLI::ValidationError("export", "name the shapes to export (or --all)");
    if (!to_folder) check_surface_output(args->output);
    if (!to_folder) check_distinct_outputs({args->output}, {args->db});

    const auto db = ShapeDatabase::open(args->db, ShapeDatabase::Mode::read_only);
    // Every requested shape is found and usable before the first file is written.
    std::vector<ShapeRecord> records;
    if (args->all) {
      for (ShapeRecord& r : db.shapes(retrieval::Columns::geometry))
        if (r.ok) records.push_back(std::move(r));
      // An empty folder and exit 0 would read as a successful export.
      if (records.empty())
        throw Error(args->db, "no successfully indexed shape to export (`unfold list --db " + args->db + "` lists them)");
    } else {
      std::set<std::string> seen;
      for (const std::string& name : args->names) {
        if (!seen.insert(name).second) continue;
        std::optional<ShapeRecord> r = db.shape(name, retrieval::Columns::geometry);
        if (!r) throw Error(args->db, fmt::format("no shape named '{}' (`unfold list --db {}` lists them)", name, args->db));
        if (!r->ok) throw Error(args->db, fmt::format("{}: indexing failed, no pose stored ({})", name, r->error));
        records.push_back(std::move(*r));
      }
    }
    for (const ShapeRecord& r : records)
      if (r.V.rows() == 0 || r.F.rows() == 0) throw Error(args->db, fmt::format("{}: no pose stored", r.name));

    if (!to_folder) {
      warn_if_vertex_order_is_lost(args->output);
      io::write_surface(args->output, records.front().V, records.front().F);
      info(fmt::format("{}: {} -> {}", args->db, records.front().name, args->output));
      return;
    }
    std::vector<std::filesystem::path> paths;
    std::map<std::filesystem::path, std::string> taken;  // file -> the shape written there
    for (const ShapeRecord& r : records) {
      paths.push_back(export_path(args->out_dir, r.name, "." + args->format));
      if (const auto [at, fresh] = taken.emplace(paths.back(), r.name); !fresh)
        throw Error(args->db, fmt::format("{} and {} would both be written to {}", at->second, r.name, paths.back().string()));
    }
    io::create_output_folder(args->out_dir);
    if (!paths.empty()) warn_if_vertex_order_is_lost(paths.front().string());
    for (const std::filesystem::path& path : paths) {
      check_surface_output(path.string());
      check_distinct_outputs({path.string()}, {args->db});
    }
    // All files in one all-or-nothing step: a failed write (a full disk) used to leave the
    // shapes before it exported and the rest not.
    std::vector<std::pair<std::filesystem::path, std::string>> files;
    for (std::size_t i = 0; i < records.size(); ++i)
      for (auto& f : io::surface_files(paths[i], records[i].V, records[i].F)) files.push_back(std::move(f));
    io::write_files_atomic(files);
    info(fmt::format("{}: {} poses -> {}", args->db, records.size(), args->out_dir));
  });
}

}  // namespace unfold::cli

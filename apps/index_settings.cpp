#include "index_settings.hpp"

#include <fmt/format.h>

#include <set>

#include "cli_common.hpp"
#include "unfold/common/error.hpp"
#include "unfold/common/json_text.hpp"
#include "unfold/mesh/simplify_surface.hpp"

namespace unfold::cli {

// Bumped whenever the descriptor computation changes, so old databases are not mixed with new.
static constexpr const char* kDescriptorVersion =
    "cmbof-3: 66 views of 256 x 256 depth, each framed on the surface's bounding square (5 % border), OpenCV SIFT "
    "(contrast threshold 0, edge threshold 5)";
// Bumped whenever a solver change moves the canonical poses it returns (another iterate, another
// minimum), for the same reason: a database's poses come from one solver revision.
static constexpr const char* kSolverRevision = "3: newton projected barrier fallback";

std::string version_text() {
  return std::string("unfold ") + UNFOLD_VERSION + "\nsolver revision " + kSolverRevision + "\ndescriptor " +
         kDescriptorVersion;
}

io::SurfaceMesh read_indexed_surface(const std::string& input, const IndexSettings& settings, int* input_vertices) {
  io::SurfaceMesh mesh = io::read_surface(input);
  if (input_vertices) *input_vertices = static_cast<int>(mesh.V.rows());
  if (settings.simplify_vertices <= 0) return mesh;
  io::SurfaceMesh simplified;
  with_file_context(input, [&] {
    mesh::simplify_surface(mesh.V, mesh.F, settings.simplify_vertices, simplified.V, simplified.F);
  });
  return simplified;
}

void add_index_settings_options(CLI::App& cmd, IndexSettings& s) {
  s.pose.options.solver = "newton";
  s.pose.repair_topology = true;
  cmd.add_option("--method", s.pose.method,
                 "canonical form: unfold (this paper), cmds (classical MDS), lsmds (least-squares MDS), lmds "
                 "(landmark MDS), or input (none: the descriptors of the input pose, the baseline that shows what "
                 "a canonical form adds)")
      ->capture_default_str()
      ->check(CLI::IsMember({"unfold", "cmds", "lsmds", "lmds", "input"}));
  cmd.add_option("--samples", s.pose.mds_samples, "MDS methods: points embedded by MDS (default 1000; lmds 100; at most 10000)")
      ->check(count_within(4, 10000));
  cmd.add_option("--simplify", s.simplify_vertices,
                 "simplify inputs with more vertices to about this many before posing (0 = full resolution)")
      ->capture_default_str()
      ->check(zero_or_at_least(mesh::kMinSimplifiedVertices));
  add_pose_options(cmd, s.pose);
  // A database holds every shape it is given, so indexing always repairs (repair_topology above);
  // the flag stays accepted (the same pose options as `unfold pose`) but its help says so.
  cmd.get_option("--repair")->description(
      "always on for index (unless --no-repair): open, non-manifold, multi-component or degenerate inputs are "
      "repaired (holes closed, degenerate and duplicate faces dropped, every component unfolded), with a warning");
}

nlohmann::json index_settings_json(const IndexSettings& s) {
  const auto& o = s.pose.options;
  nlohmann::json j = {{"method", s.pose.method},
                      {"simplify_vertices", s.simplify_vertices},
                      {"descriptor", kDescriptorVersion}};
  if (s.pose.method == "unfold") {
    j["alpha"] = o.alpha;
    j["solver"] = o.solver;
    j["solver_revision"] = kSolverRevision;
    j["max_iterations"] = o.solve.max_iterations;
    j["tolerance"] = o.solve.optimality_tolerance;
    j["quality"] = o.tet.quality;
    j["max_tet_volume"] = o.tet.max_volume_fraction;
    j["repair_topology"] = s.pose.repair_topology;
    j["repair_self_intersections"] = o.tet.repair;
  } else if (s.pose.method != "input") {
    j["mds_samples"] = s.pose.mds_samples;
  }
  // Only when used, so databases indexed before the options existed keep their settings text.
  if (s.pose.method == "unfold" && o.charge != energy::ChargeForm::linear) {
    j["charge"] = energy::charge_form_name(o.charge);
    // The log charge's calibration changed in session 12: record it, so that poses of another
    // calibration are never resumed as or mixed with this one's.
    j["alpha_calibration"] = energy::alpha_calibration(o.charge);
  }
  if (s.pose.method == "unfold" && o.region.weight > 0)
    j["region_charge"] = {{"weight", o.region.weight}, {"regions", o.region.regions}, {"width", o.region.width}};
  if (s.pose.method == "unfold" && o.guide > 0) j["guide"] = o.guide;
  if (s.pose.method == "unfold" && o.guide > 0 && o.guide_keep) j["guide_keep"] = true;
  // The Newton solver's path options, only when not the default: each one changes the poses
  // (another iterate, at times another minimum), so they must not be resumed as or mixed with
  // the default path's.
  if (s.pose.method == "unfold" && !o.solve.projected_fallback) j["projected_fallback"] = false;
  if (s.pose.method == "unfold" && o.solve.convex_first_stage) j["convex_first_stage"] = true;
  if (s.pose.method == "unfold" && o.coarse_start > 0)
    j["coarse_start"] = {{"vertices", o.coarse_start}, {"barrier", o.coarse_start_barrier}};
  if (s.pose.virtual_edges > 0) {
    j["virtual_edges"] = s.pose.virtual_edges;
    j["noise_seed"] = s.pose.noise_seed;
  }
  return j;  // nlohmann::json objects keep their keys sorted
}

IndexSettings index_settings_from_json(const nlohmann::json& j, const std::string& context) {
  IndexSettings s;
  try {
    s.pose.method = j.at("method").get<std::string>();
    s.simplify_vertices = j.at("simplify_vertices").get<int>();
    if (j.at("descriptor").get<std::string>() != kDescriptorVersion)
      throw Error(context, fmt::format("indexed with descriptor '{}', this unfold computes '{}'; re-index",
                                       j.at("descriptor").get<std::string>(), kDescriptorVersion));
    auto& o = s.pose.options;
    if (s.pose.method == "unfold") {
      const std::string revision = j.contains("solver_revision") ? j.at("solver_revision").get<std::string>()
                                                                 : "1 (not recorded)";
      if (revision != kSolverRevision)
        throw Error(context, fmt::format("canonical poses from solver revision '{}', this unfold has '{}'; re-index",
                                         revision, kSolverRevision));
      o.alpha = j.at("alpha").get<double>();
      o.solver = j.at("solver").get<std::string>();
      o.solve.max_iterations = j.at("max_iterations").get<int>();
      o.solve.optimality_tolerance = j.at("tolerance").get<double>();
      o.tet.quality = j.at("quality").get<double>();
      o.tet.max_volume_fraction = j.at("max_tet_volume").get<double>();
      s.pose.repair_topology = j.at("repair_topology").get<bool>();
      o.tet.repair = j.at("repair_self_intersections").get<bool>();
    } else if (s.pose.method != "input") {
      s.pose.mds_samples = j.at("mds_samples").get<int>();
    }
    if (j.contains("charge")) {
      const std::string charge = j.at("charge").get<std::string>();
      const auto form = energy::charge_form_from_name(charge);
      if (!form) throw Error(context, fmt::format("unknown charge form '{}'", charge));
      o.charge = *form;
      // Not recorded before session 12, when the log charge had the factor 1 of kAlphaCalibrationLog.
      const double calibration =
          j.contains("alpha_calibration") ? j.at("alpha_calibration").get<double>() : 0.08 / 2.4217;
      if (calibration != energy::alpha_calibration(*form))
        throw Error(context, fmt::format("canonical poses of the {} charge calibrated at {:.6g}, this unfold has "
                                         "{:.6g}; re-index",
                                         charge, calibration, energy::alpha_calibration(*form)));
    }
    if (j.contains("region_charge")) {
      const auto& r = j.at("region_charge");
      o.region.weight = r.at("weight").get<double>();
      o.region.regions = r.at("regions").get<int>();
      o.region.width = r.at("width").get<double>();
    }
    if (j.contains("guide")) o.guide = j.at("guide").get<double>();
    if (j.contains("guide_keep")) o.guide_keep = j.at("guide_keep").get<bool>();
    if (j.contains("projected_fallback")) o.solve.projected_fallback = j.at("projected_fallback").get<bool>();
    if (j.contains("convex_first_stage")) o.solve.convex_first_stage = j.at("convex_first_stage").get<bool>();
    if (j.contains("coarse_start")) {
      o.coarse_start = j.at("coarse_start").at("vertices").get<int>();
      o.coarse_start_barrier = j.at("coarse_start").at("barrier").get<double>();
    }
    if (j.contains("virtual_edges")) {
      s.pose.virtual_edges = j.at("virtual_edges").get<int>();
      s.pose.noise_seed = j.at("noise_seed").get<std::uint64_t>();
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(context, fmt::format("malformed index settings: {}", e.what()));
  }
  return s;
}

bool same_poses_other_descriptor(const std::string& a, const std::string& b) {
  nlohmann::json ja, jb;
  try {
    ja = nlohmann::json::parse(a);
    jb = nlohmann::json::parse(b);
  } catch (const nlohmann::json::exception&) {
    return false;
  }
  if (!ja.is_object() || !jb.is_object() || ja.value("descriptor", "") == jb.value("descriptor", "")) return false;
  ja.erase("descriptor");
  jb.erase("descriptor");
  return ja == jb;
}

namespace {

/// The settings that differ between two settings documents, "key: A here, B there; ..." (values
/// as compact JSON, cut at 40 characters), or both documents whole when one is not a JSON object.
std::string settings_difference(const std::string& here, const std::string& there, const std::string& there_name) {
  nlohmann::json a, b;
  try {
    a = nlohmann::json::parse(here);
    b = nlohmann::json::parse(there);
  } catch (const nlohmann::json::exception&) {
  }
  if (!a.is_object() || !b.is_object()) return fmt::format("{} here, {} in {}", here, there, there_name);
  auto shown = [](const nlohmann::json& j, const std::string& key) {
    if (!j.contains(key)) return std::string("absent");
    std::string s = json_text(j.at(key));
    return s.size() > 40 ? s.substr(0, 37) + "..." : s;
  };
  std::set<std::string> keys;
  for (const auto& [k, v] : a.items()) keys.insert(k);
  for (const auto& [k, v] : b.items()) keys.insert(k);
  std::string out;
  for (const std::string& k : keys) {
    if (a.contains(k) && b.contains(k) && a.at(k) == b.at(k)) continue;
    if (!out.empty()) out += "; ";
    out += fmt::format("{}: {} here, {} in {}", k, shown(a, k), shown(b, k), there_name);
  }
  return out;
}

}  // namespace

bool check_index_settings(retrieval::ShapeDatabase& db, const std::string& settings_json, const std::string& context,
                          bool new_descriptor_ok) {
  const auto stored = db.meta(kIndexSettingsMetaKey);
  if (!stored) {
    db.set_meta(kIndexSettingsMetaKey, settings_json);
    return false;
  }
  if (*stored == settings_json) return false;
  if (new_descriptor_ok && same_poses_other_descriptor(*stored, settings_json)) {
    db.set_meta(kIndexSettingsMetaKey, settings_json);
    return true;
  }
  // Index: the stored settings against this run's; merge (context = an input database): the
  // input's against the output's.
  if (context.empty())
    throw Error(db.path().string(), fmt::format("indexed with other settings than this run's ({}); use another database",
                                                settings_difference(settings_json, *stored, "the database")));
  check_mergeable_settings(settings_json, *stored, context, db.path().string());
  return false;
}

void check_mergeable_settings(const std::string& settings_json, const std::string& reference_json,
                              const std::string& context, const std::string& reference_name) {
  if (settings_json == reference_json) return;
  throw Error(context, fmt::format("indexed with other settings than {} ({}); merge only databases of one setting",
                                   reference_name, settings_difference(settings_json, reference_json, reference_name)));
}

IndexSettings stored_index_settings(const retrieval::ShapeDatabase& db) {
  const auto stored = db.meta(kIndexSettingsMetaKey);
  if (!stored) throw Error(db.path().string(), "no index settings: not a database made by `unfold index`");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(*stored);
  } catch (const nlohmann::json::exception& e) {
    throw Error(db.path().string(), "malformed index settings");
  }
  return index_settings_from_json(j, db.path().string());
}

}  // namespace unfold::cli

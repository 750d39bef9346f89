#pragma once
// The settings a shape database is indexed with: how each shape is simplified, posed and
// described. Stored as JSON in every row and in the database's meta table, so `unfold query`
// treats a query exactly like the indexed shapes and a database never mixes settings.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>

#include "pose_settings.hpp"
#include "unfold/retrieval/shape_database.hpp"

namespace unfold::cli {

struct IndexSettings {
  PoseSettings pose;
  /// Simplify inputs with more vertices to about this many before posing (0 = full resolution).
  int simplify_vertices = 3000;
};

/// The surface `input` is indexed (or queried) as: read, then simplified to
/// settings.simplify_vertices when it has more vertices (errors name `input`). The input's vertex
/// count goes to *input_vertices when given.
io::SurfaceMesh read_indexed_surface(const std::string& input, const IndexSettings& settings,
                                     int* input_vertices = nullptr);

/// What `unfold --version` prints: the program version, then the solver revision and the
/// descriptor version an index records (their first words, "3:" and "cmbof-3:", name them), one
/// per line. Scripts name pose caches after the solver revision.
std::string version_text();

/// Meta key of the settings JSON.
inline constexpr const char* kIndexSettingsMetaKey = "index_settings";

/// --method, --samples, --simplify and the pose options (add_pose_options). Indexing defaults:
/// --solver newton, --repair (real collections have open and non-manifold models).
void add_index_settings_options(CLI::App& cmd, IndexSettings& settings);

/// Every setting that changes a stored pose or descriptor, as JSON (keys sorted: equal settings
/// give equal text).
nlohmann::json index_settings_json(const IndexSettings& settings);

/// The inverse of index_settings_json. Throws unfold::Error(context, ...) on a key missing or of
/// the wrong type.
IndexSettings index_settings_from_json(const nlohmann::json& json, const std::string& context);

/// true when two settings JSON texts differ in the descriptor version alone: their canonical
/// poses are the same, only the CM-BOF features have to be computed again.
bool same_poses_other_descriptor(const std::string& a, const std::string& b);

/// Records `settings_json` as the database's settings when it has none; throws
/// unfold::Error(context or the db path, "...") when it has different ones, unless
/// `new_descriptor_ok` and they differ in the descriptor alone: then `settings_json` replaces
/// them and the result is true (the caller recomputes the stored shapes' features).
bool check_index_settings(retrieval::ShapeDatabase& db, const std::string& settings_json,
                          const std::string& context = "", bool new_descriptor_ok = false);

/// Throws unfold::Error(context, "indexed with other settings than REFERENCE_NAME (the
/// difference); merge only databases of one setting") unless the two settings JSON texts are equal.
void check_mergeable_settings(const std::string& settings_json, const std::string& reference_json,
                              const std::string& context, const std::string& reference_name);

/// The database's settings (throws when it has none: not an index made by `unfold index`).
IndexSettings stored_index_settings(const retrieval::ShapeDatabase& db);

}  // namespace unfold::cli

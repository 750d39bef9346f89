#pragma once
// Class labels of benchmark shapes, from a two-column TSV (`file<TAB>class`) or a Princeton Shape
// Benchmark classification file (.cla).
#include <filesystem>
#include <map>
#include <string>

namespace unfold::retrieval {

/// Key -> class. TSV keys are file names (as shape_name gives them: "b0.obj"; a path or a .gz/.xz
/// name in the file is keyed by its shape_name); .cla keys are the file's model ids ("0"). Lines
/// starting with '#' (after blanks) and blank lines are skipped in a TSV, a UTF-8 byte order mark
/// and spaces around a field are dropped.
using ShapeLabels = std::map<std::string, std::string>;

/// Reads PATH (.cla: PSB format "PSB 1", "numClasses numModels", then per class "name parent count"
/// and count model ids; anything else: TSV). Throws unfold::Error(path, ...): "line N: ..." on a
/// malformed TSV line, and errors naming the class or the header on a malformed .cla file, a
/// model listed twice with different classes, or counts that do not add up.
ShapeLabels read_shape_labels(const std::filesystem::path& path);

/// Adds the labels read from `path` to `labels` (several --labels files): throws
/// unfold::Error(path, "'KEY' is labelled both ...") where they give one key two classes, instead
/// of the later file silently winning.
void add_shape_labels(ShapeLabels& labels, const std::filesystem::path& path);

/// The class of the shape named `name` (e.g. "b12.obj"): the entry for the name itself, else for
/// its stem ("b12"), else for the stem's trailing digits ("12", how .cla files number models);
/// empty when none matches.
std::string label_of(const ShapeLabels& labels, const std::string& name);

}  // namespace unfold::retrieval

#include "unfold/retrieval/shape_labels.hpp"

#include <fmt/format.h>

#include <cctype>
#include <sstream>
#include <vector>

#include "unfold/common/error.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/retrieval/shape_database.hpp"

namespace unfold::retrieval {
namespace {

void add_label(ShapeLabels& labels, const std::string& key, const std::string& label, const std::string& where) {
  const auto [it, inserted] = labels.emplace(key, label);
  if (!inserted && it->second != label)
    throw Error(where, fmt::format("'{}' is labelled both '{}' and '{}'", key, it->second, label));
}

ShapeLabels read_cla(const std::string& path, const std::string& text) {
  std::istringstream in(text);
  std::string magic;
  int version = 0, classes = 0, models = 0;
  if (!(in >> magic >> version) || magic != "PSB") throw Error(path, "not a PSB classification file (no 'PSB 1' header)");
  if (!(in >> classes >> models) || classes < 0 || models < 0) throw Error(path, "missing 'numClasses numModels'");
  ShapeLabels labels;
  int listed = 0;
  for (int c = 0; c < classes; ++c) {
    std::string name, parent;
    int count = -1;
    if (!(in >> name >> parent >> count) || count < 0)
      throw Error(path, fmt::format("class {} of {}: expected 'name parent count'", c + 1, classes));
    for (int k = 0; k < count; ++k) {
      std::string id;
      if (!(in >> id)) throw Error(path, fmt::format("class '{}': {} model ids expected, file ends after {}", name, count, k));
      add_label(labels, id, name, path);
    }
    listed += count;
  }
  if (listed != models) throw Error(path, fmt::format("the header says {} models, the classes list {}", models, listed));
  // More after the declared classes means the header's class count is wrong: the rest was
  // dropped silently (a second class of a file declaring one).
  if (std::string extra; in >> extra)
    throw Error(path, fmt::format("more data after the {} classes the header declares ('{}')", classes, extra));
  return labels;
}

// Spaces around a field are an editor's, not part of a name or a class ("ants " made a class of
// its own).
std::string trimmed(std::string_view s) {
  const auto first = s.find_first_not_of(' ');
  if (first == std::string_view::npos) return {};
  return std::string(s.substr(first, s.find_last_not_of(' ') - first + 1));
}

ShapeLabels read_tsv(const std::string& path, const std::string& text) {
  ShapeLabels labels;
  // A UTF-8 byte order mark (spreadsheet exports) is not part of the first file name.
  std::istringstream in(text.starts_with("\xEF\xBB\xBF") ? text.substr(3) : text);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    const auto tab = line.find('\t');
    const std::string file = tab == std::string::npos ? "" : trimmed(std::string_view(line).substr(0, tab));
    const std::string label = tab == std::string::npos ? "" : trimmed(std::string_view(line).substr(tab + 1));
    if (file.empty() || label.empty() || line.find('\t', tab + 1) != std::string::npos)
      throw Error(path, fmt::format("line {}: expected 'file<TAB>class'", number));
    // Shapes are keyed by file name: a path (a list made with `find`) or a compressed file's name
    // labels the shape it names ("meshes/b3.obj.xz" is b3.obj); such lines matched nothing.
    const bool path_like = file.find('/') != std::string::npos || shape_name(file) != file;
    add_label(labels, path_like ? shape_name(file) : file, label, path);
  }
  return labels;
}

}  // namespace

ShapeLabels read_shape_labels(const std::filesystem::path& path) {
  const std::string text = io::read_file_bytes(path);
  // By the extension before any .gz/.xz, in any case: "labels.cla.gz" and "X.CLA" are .cla files.
  return io::mesh_extension(path) == ".cla" ? read_cla(path.string(), text) : read_tsv(path.string(), text);
}

void add_shape_labels(ShapeLabels& labels, const std::filesystem::path& path) {
  for (const auto& [key, label] : read_shape_labels(path)) add_label(labels, key, label, path.string());
}

std::string label_of(const ShapeLabels& labels, const std::string& name) {
  if (auto it = labels.find(name); it != labels.end()) return it->second;
  const std::string stem = std::filesystem::path(name).stem().string();
  if (auto it = labels.find(stem); it != labels.end()) return it->second;
  std::size_t first_digit = stem.size();
  while (first_digit > 0 && std::isdigit(static_cast<unsigned char>(stem[first_digit - 1]))) --first_digit;
  if (first_digit < stem.size() && first_digit > 0)
    if (auto it = labels.find(stem.substr(first_digit)); it != labels.end()) return it->second;
  return {};
}

}  // namespace unfold::retrieval

// Class labels from TSV and PSB .cla files, and how shape names find them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "test_helpers.hpp"
#include "unfold/common/error.hpp"
#include "unfold/retrieval/shape_labels.hpp"

namespace {

namespace fs = std::filesystem;
using unfold::retrieval::label_of;
using unfold::retrieval::read_shape_labels;

fs::path write_temp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("unfold-labels-" + std::to_string(getpid()) + "-" + name);
  std::ofstream(p) << text;
  return p;
}

// The labels read from a temp file `name` holding `text`; the file is removed again, also when
// reading throws.
unfold::retrieval::ShapeLabels labels_of_text(const std::string& name, const std::string& text) {
  struct RemoveOnExit {
    fs::path p;
    ~RemoveOnExit() {
      std::error_code ec;
      fs::remove(p, ec);
    }
  } file{write_temp(name, text)};
  return read_shape_labels(file.p);
}

TEST(ShapeLabels, TsvAndClaGiveTheSameClasses) {
  const fs::path tsv = write_temp("a.tsv", "# comment\nb0.obj\tants\nb1.obj\tants\r\n\nb10.obj\tcrabs\n");
  const fs::path cla = write_temp("a.cla", "PSB 1\n2 3\n\nants 0 2\n0\n1\n\ncrabs 0 1\n10\n");
  for (const fs::path& p : {tsv, cla}) {
    const auto labels = read_shape_labels(p);
    EXPECT_EQ(label_of(labels, "b0.obj"), "ants") << p;
    EXPECT_EQ(label_of(labels, "b1.obj"), "ants") << p;
    EXPECT_EQ(label_of(labels, "b10.obj"), "crabs") << p;
    EXPECT_EQ(label_of(labels, "b2.obj"), "") << p;
    fs::remove(p);
  }
}

// What editors and spreadsheets leave in a TSV: a byte order mark, spaces around a field (which
// made "ants " a class of its own), a line of spaces.
TEST(ShapeLabels, BomAndSpacesAreNotPartOfNamesOrClasses) {
  const auto labels = labels_of_text("bom.tsv", "\xEF\xBB\xBF" "b0.obj\tants\nb1.obj \t ants \n   \nb2.obj\tcrabs\n");
  EXPECT_EQ(labels.size(), 3u);
  EXPECT_EQ(label_of(labels, "b0.obj"), "ants");
  EXPECT_EQ(label_of(labels, "b1.obj"), "ants");
  EXPECT_EQ(label_of(labels, "b2.obj"), "crabs");
}

// Lists made with `find` name paths, and compressed files by their .xz/.gz names: such keys
// label the shape of that file name (they matched nothing). An indented comment is a comment,
// and a .cla file is found by its extension before .gz and in any case.
TEST(ShapeLabels, PathsAndCompressedNamesLabelTheirShapes) {
  const auto labels = labels_of_text("paths.tsv", "../data/mcgill/b0.obj.xz\tants\n/abs/b1.obj\tants\n  # note\n./b2.obj\tcrabs\n"
                                                  "b3.off.gz\tcrabs\n");
  EXPECT_EQ(labels.size(), 4u);
  EXPECT_EQ(label_of(labels, "b0.obj"), "ants");
  EXPECT_EQ(label_of(labels, "b1.obj"), "ants");
  EXPECT_EQ(label_of(labels, "b2.obj"), "crabs");
  EXPECT_EQ(label_of(labels, "b3.off"), "crabs");
  EXPECT_EQ(label_of(labels_of_text("A.CLA", "PSB 1\n1 1\nants 0 1\n0\n"), "b0.obj"), "ants");
  // Two paths to one file name with different classes are the conflict they are.
  EXPECT_THROW(labels_of_text("clash.tsv", "a/b0.obj\tants\nb/b0.obj\tcrabs\n"), unfold::Error);
}

// Two label files that give one shape two classes are an error (the later one won, silently).
TEST(ShapeLabels, FilesThatDisagreeAreAnError) {
  const fs::path a = write_temp("one.tsv", "b0.obj\tants\nb1.obj\tants\n");
  const fs::path b = write_temp("two.tsv", "b1.obj\tants\nb2.obj\tcrabs\n");
  const fs::path c = write_temp("three.tsv", "b0.obj\tspiders\n");
  unfold::retrieval::ShapeLabels labels;
  unfold::retrieval::add_shape_labels(labels, a);
  unfold::retrieval::add_shape_labels(labels, b);  // agrees where it overlaps
  EXPECT_EQ(labels.size(), 3u);
  EXPECT_EQ(unfold::testing::error_of([&] { unfold::retrieval::add_shape_labels(labels, c); }),
            c.string() + ": 'b0.obj' is labelled both 'ants' and 'spiders'");
  for (const fs::path& p : {a, b, c}) fs::remove(p);
}

TEST(ShapeLabels, MalformedFilesNameTheProblem) {
  const auto error = [](const std::string& name, const std::string& text) {
    return unfold::testing::error_of([&] { labels_of_text(name, text); });
  };
  EXPECT_NE(error("b.tsv", "b0.obj ants\n").find("line 1: expected 'file<TAB>class'"), std::string::npos);
  EXPECT_NE(error("c.tsv", "b0.obj\tants\nb0.obj\tcrabs\n").find("labelled both"), std::string::npos);
  EXPECT_NE(error("d.cla", "PSB 1\n1 3\nants 0 2\n0\n1\n").find("the header says 3 models"), std::string::npos);
  EXPECT_NE(error("e.cla", "PSB 1\n1 2\nants 0 2\n0\n").find("file ends"), std::string::npos);
  EXPECT_NE(error("f.cla", "hello\n").find("not a PSB classification file"), std::string::npos);
  // A class beyond the declared count was dropped silently.
  EXPECT_NE(error("g.cla", "PSB 1\n1 1\nants 0 1\n0\ncrabs 0 1\n1\n").find("more data after the 1 classes the header declares ('crabs')"),
            std::string::npos);
  EXPECT_THROW(read_shape_labels("/nonexistent/labels.tsv"), unfold::Error);
}

}  // namespace

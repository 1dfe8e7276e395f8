// Copyright poseinit authors.
#include "poseinit/core/json_io.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace poseinit {
namespace {

/// Runs `parse` and succeeds when it throws std::invalid_argument whose
/// message starts with "<source>: " and contains every one of `parts`.
template <typename Parse>
::testing::AssertionResult ThrowsWith(Parse parse, const std::string& source,
                                      const std::vector<std::string>& parts) {
  try {
    parse();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    if (what.rfind(source + ": ", 0) != 0) {
      return ::testing::AssertionFailure()
             << "message \"" << what << "\" does not start with \"" << source
             << ": \"";
    }
    for (const std::string& part : parts) {
      if (what.find(part) == std::string::npos) {
        return ::testing::AssertionFailure()
               << "message \"" << what << "\" lacks \"" << part << "\"";
      }
    }
    return ::testing::AssertionSuccess();
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure()
           << "threw something else than std::invalid_argument: " << e.what();
  }
  return ::testing::AssertionFailure() << "did not throw";
}

::testing::AssertionResult TreeRejected(const std::string& text,
                                        const std::vector<std::string>& parts) {
  return ThrowsWith([&] { ParseTreeJson(text, "bad_tree.json"); },
                    "bad_tree.json", parts);
}

::testing::AssertionResult CertificateRejected(
    const std::string& text, const std::vector<std::string>& parts) {
  return ThrowsWith([&] { ParseAlignmentJson(text, "bad_cert.json"); },
                    "bad_cert.json", parts);
}

/// A tree with everything the format can carry.
WeightedTree FullTree() {
  WeightedTree tree;
  tree.AddVertex(3, "head", std::array<double, 3>{0.1, -2.5, 1e-7});
  tree.AddVertex(-4, "torso");
  tree.AddVertex(17, "", std::array<double, 3>{1.0 / 3.0, 0, 12345.678});
  tree.AddVertex(0);
  tree.AddEdge(3, -4, 0.1);
  tree.AddEdge(-4, 17, 1.0 / 3.0);
  tree.AddEdge(0, -4, 0.0);
  tree.SetRoot(-4);
  return tree;
}

void ExpectSameTree(const WeightedTree& a, const WeightedTree& b) {
  ASSERT_EQ(a.NumVertices(), b.NumVertices());
  ASSERT_EQ(a.NumEdges(), b.NumEdges());
  EXPECT_EQ(a.Root(), b.Root());
  for (int i = 0; i < a.NumVertices(); ++i) {
    EXPECT_EQ(a.Vertex(i).id, b.Vertex(i).id) << i;
    EXPECT_EQ(a.Vertex(i).label, b.Vertex(i).label) << i;
    EXPECT_EQ(a.Vertex(i).position, b.Vertex(i).position) << i;
  }
  for (int e = 0; e < a.NumEdges(); ++e) {
    EXPECT_EQ(a.Edge(e).u, b.Edge(e).u) << e;
    EXPECT_EQ(a.Edge(e).v, b.Edge(e).v) << e;
    EXPECT_EQ(a.Edge(e).weight, b.Edge(e).weight) << e;  // bit for bit
  }
}

/// The certificate of the spec's example, as a struct.
Alignment ExampleAlignment() {
  Alignment alignment;
  alignment.mode = AlignmentMode::kRootedUnrooted;
  alignment.cost = CostFunction::kAbs;
  alignment.distance = 0.35;
  alignment.pattern_root = 1;
  alignment.data_root = 12;
  alignment.kept_data_vertices = {4, 7, 12, 15};
  alignment.deleted_pattern_edges = {{1, 0}};
  alignment.deleted_data_edges = {{7, 12}};
  alignment.matches = {{{{1, 2}}, {{12, 15}, {15, 4}}, 0.05}};
  alignment.vertex_map = {{0, 12}, {1, 12}, {2, 4}};
  return alignment;
}

void ExpectSameAlignment(const Alignment& a, const Alignment& b) {
  EXPECT_EQ(a.mode, b.mode);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.distance, b.distance);
  EXPECT_EQ(a.pattern_root, b.pattern_root);
  EXPECT_EQ(a.data_root, b.data_root);
  EXPECT_EQ(a.kept_data_vertices, b.kept_data_vertices);
  EXPECT_EQ(a.deleted_pattern_edges, b.deleted_pattern_edges);
  EXPECT_EQ(a.deleted_data_edges, b.deleted_data_edges);
  ASSERT_EQ(a.matches.size(), b.matches.size());
  for (size_t i = 0; i < a.matches.size(); ++i) {
    EXPECT_EQ(a.matches[i].pattern_edges, b.matches[i].pattern_edges) << i;
    EXPECT_EQ(a.matches[i].data_edges, b.matches[i].data_edges) << i;
    EXPECT_EQ(a.matches[i].cost, b.matches[i].cost) << i;
  }
  EXPECT_EQ(a.vertex_map, b.vertex_map);
}

const char kExampleCertificate[] = R"({
  "schema_version": 1,
  "mode": "rooted-unrooted",
  "cost": "abs",
  "distance": 0.35,
  "pattern_root": 1,
  "data_root": 12,
  "kept_data_vertices": [4, 7, 12, 15],
  "deleted_pattern_edges": [[1, 0]],
  "deleted_data_edges": [[7, 12]],
  "matches": [
    {"pattern_edges": [[1, 2]], "data_edges": [[12, 15], [15, 4]], "cost": 0.05}
  ],
  "vertex_map": {"0": 12, "1": 12, "2": 4}
})";

/// A file under the test's temporary folder, removed at destruction.
class TempFile {
 public:
  TempFile(const std::string& name, const std::string& content)
      : path_(::testing::TempDir() + "/poseinit_json_io_test_" + std::to_string(::getpid()) +
              "_" + name) {
    std::ofstream(path_) << content;
  }
  ~TempFile() { std::remove(path_.c_str()); }
  const std::string& Path() const { return path_; }

 private:
  std::string path_;
};

// --- ParseJsonText: depth limit, positions, key paths ----------------------

std::string Nested(int depth, const std::string& open, const std::string& inner,
                   const std::string& close) {
  std::string text;
  for (int i = 0; i < depth; ++i) text += open;
  text += inner;
  for (int i = 0; i < depth; ++i) text += close;
  return text;
}

::testing::AssertionResult JsonRejected(const std::string& text,
                                        const std::vector<std::string>& parts) {
  auto result = ThrowsWith([&] { ParseJsonText(text, "doc.json"); }, "doc.json", parts);
  if (!result) return result;
  try {
    ParseJsonText(text, "doc.json");
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    if (what.find("json.exception") != std::string::npos ||
        what.find('\n') != std::string::npos) {
      return ::testing::AssertionFailure() << "message carries a tag or a newline: " << what;
    }
  }
  return ::testing::AssertionSuccess();
}

TEST(ParseJsonTextTest, AcceptsNestingUpToTheLimit) {
  // 64 arrays, then 63 objects around an array: both exactly kMaxJsonDepth.
  EXPECT_EQ(kMaxJsonDepth, 64);
  nlohmann::json arrays = ParseJsonText(Nested(64, "[", "", "]"), "a.json");
  int depth = 0;
  const nlohmann::json* value = &arrays;
  while (value->is_array()) {
    ++depth;
    if (value->empty()) break;
    value = &(*value)[0];
  }
  EXPECT_EQ(depth, 64);
  const nlohmann::json objects =
      ParseJsonText(Nested(63, "{\"a\": ", "[1]", "}"), "o.json");
  EXPECT_TRUE(objects.is_object());
  // A smaller limit is honoured too.
  EXPECT_NO_THROW(ParseJsonText("[[1]]", "x", 2));
  EXPECT_TRUE(ThrowsWith([] { ParseJsonText("[[[1]]]", "x", 2); }, "x",
                         {"nested deeper than 2 levels"}));
}

TEST(ParseJsonTextTest, RefusesNestingPastTheLimit) {
  EXPECT_TRUE(JsonRejected(Nested(65, "[", "", "]"),
                           {"JSON nested deeper than 64 levels", "line 1, column 65"}));
  EXPECT_TRUE(JsonRejected(Nested(65, "{\"a\":", "1", "}"),
                           {"JSON nested deeper than 64 levels"}));
  // A document a few hundred thousand levels deep: refused at level 65, no
  // crash (the test itself would overflow its stack otherwise).
  EXPECT_TRUE(JsonRejected(Nested(300000, "[", "", "]"), {"nested deeper than 64"}));
  EXPECT_TRUE(JsonRejected(Nested(300000, "{\"a\":", "1", "}"), {"nested deeper than 64"}));
  // Unbalanced too: only opening brackets.
  EXPECT_TRUE(JsonRejected(std::string(300000, '['), {"nested deeper than 64"}));
  // Brackets inside strings do not count.
  EXPECT_NO_THROW(ParseJsonText("[\"" + std::string(1000, '[') + "\"]", "s.json"));
}

TEST(ParseJsonTextTest, OverflowingNumbersNameTheKeyPath) {
  EXPECT_TRUE(JsonRejected(R"({"a": [1, 2, {"b": 1e400}]})",
                           {"a[2].b: 1e400 is not a finite number", "line 1, column 20"}));
  EXPECT_TRUE(JsonRejected("{\n  \"pose\": {\"knee\": -1e400}\n}",
                           {"pose.knee: -1e400 is not a finite number", "line 2"}));
  EXPECT_TRUE(JsonRejected("[0, 1E+999]", {"[1]: 1E+999 is not a finite number"}));
  // A large integer that fits a double is a number, not an error.
  EXPECT_DOUBLE_EQ(ParseJsonText("[123456789012345678901234567890]", "x")[0].get<double>(),
                   1.2345678901234568e29);
}

TEST(ParseJsonTextTest, MalformedTextGivesPositionWithoutTags) {
  EXPECT_TRUE(JsonRejected("", {"malformed JSON: the text is empty"}));
  EXPECT_TRUE(JsonRejected(" \n\t", {"malformed JSON: the text is empty"}));
  EXPECT_TRUE(JsonRejected("{\"a\":\n 1,}", {"malformed JSON at line 2, column", "object key"}));
  EXPECT_TRUE(JsonRejected("[1, 2", {"malformed JSON at line 1", "end of input"}));
  EXPECT_TRUE(JsonRejected("{\"a\": tru}", {"malformed JSON", "invalid literal"}));
  // Binary garbage: one printable line.
  std::string garbage = "\x89PNG\r\n\x1a\n";
  garbage += std::string(1, '\0') + "\xff\xfe";
  EXPECT_TRUE(JsonRejected(garbage, {"malformed JSON at line 1, column 1"}));
  EXPECT_TRUE(JsonRejected("[\"\xff\"]", {"malformed JSON", "UTF-8"}));
}

TEST(ParseJsonTextTest, DuplicateKeysKeepTheLastAsNlohmannDoes) {
  const nlohmann::json doc = ParseJsonText(R"({"a": 1, "a": [2]})", "d.json");
  EXPECT_EQ(doc.size(), 1u);
  EXPECT_EQ(doc["a"], nlohmann::json::array({2}));
}

// --- ReadTextFile: only regular files, bounded ------------------------------

TEST(ReadTextFileTest, RefusesWhatIsNotARegularFile) {
  const std::string dir = ::testing::TempDir() + "/poseinit_read_dir_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  EXPECT_TRUE(ThrowsWith([&] { ReadTextFile(dir); }, dir, {"not a regular file (a directory)"}));
  std::filesystem::remove_all(dir);
  // A FIFO with no writer: refused at once, never waited on.
  const std::string fifo = ::testing::TempDir() + "/poseinit_read_fifo_" + std::to_string(::getpid());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_TRUE(ThrowsWith([&] { ReadTextFile(fifo); }, fifo, {"not a regular file (a FIFO)"}));
  EXPECT_TRUE(ThrowsWith([&] { ReadTreeJson(fifo); }, fifo, {"not a regular file (a FIFO)"}));
  std::remove(fifo.c_str());
  EXPECT_TRUE(ThrowsWith([] { ReadTextFile("/dev/zero"); }, "/dev/zero",
                         {"not a regular file (a character device)"}));
  const std::string missing = ::testing::TempDir() + "/poseinit_no_such_file.json";
  EXPECT_TRUE(ThrowsWith([&] { ReadTextFile(missing); }, missing, {"cannot open"}));
}

TEST(ReadTextFileTest, RefusesFilesPastTheLimit) {
  const TempFile file("big.txt", std::string(5000, 'x'));
  EXPECT_EQ(ReadTextFile(file.Path(), 5000).size(), 5000u);
  EXPECT_TRUE(ThrowsWith([&] { ReadTextFile(file.Path(), 4999, "an option raises it"); },
                         file.Path(), {"5000 bytes, more than the 4999", "an option raises it"}));
}

TEST(ReadTreeJsonTest, RefusesTreesPastMaxVertices) {
  // A chain of 6 vertices, written by hand.
  std::string text = "{\"vertices\": [";
  for (int i = 0; i < 6; ++i) text += (i ? ", " : "") + std::string("{\"id\": ") + std::to_string(i) + "}";
  text += "], \"edges\": [";
  for (int i = 0; i < 5; ++i) {
    text += (i ? ", " : "") + std::string("{\"u\": ") + std::to_string(i) +
            ", \"v\": " + std::to_string(i + 1) + ", \"weight\": 1}";
  }
  text += "]}";
  EXPECT_EQ(ParseTreeJson(text, "chain.json", 6).NumVertices(), 6);
  EXPECT_TRUE(ThrowsWith([&] { ParseTreeJson(text, "chain.json", 5); }, "chain.json",
                         {"6 vertices, more than the 5", "--max-tree-vertices"}));
  const TempFile file("chain6.json", text);
  EXPECT_EQ(ReadTreeJson(file.Path(), 6).NumVertices(), 6);
  EXPECT_TRUE(ThrowsWith([&] { ReadTreeJson(file.Path(), 5); }, file.Path(),
                         {"6 vertices, more than the 5"}));
  // The default is the aligner's 5,000; the byte limit follows it.
  EXPECT_EQ(TreeFileMaxBytes(5000), 5000u * 2048u);
  EXPECT_EQ(TreeFileMaxBytes(10), size_t{1} << 20);
  EXPECT_EQ(TreeFileMaxBytes(std::numeric_limits<int>::max()), kMaxTextFileBytes);
  const TempFile padded("padded.json", text + std::string((1 << 20) + 1 - text.size(), ' '));
  EXPECT_TRUE(ThrowsWith([&] { ReadTreeJson(padded.Path(), 10); }, padded.Path(),
                         {"1048577 bytes, more than the 1048576", "--max-tree-vertices"}));
}

TEST(JsonIoTest, DeepValuesInTreesAreRefusedBeforeAnyMessageDumpsThem) {
  // A deep value where a number is expected: the old reader crashed
  // printing it; now the parse refuses it.
  EXPECT_TRUE(TreeRejected("{\"vertices\": [{\"id\": " + Nested(100000, "[", "", "]") +
                               "}], \"edges\": []}",
                           {"nested deeper than 64 levels"}));
  // Within the limit, the message shows a short excerpt.
  EXPECT_TRUE(TreeRejected("{\"vertices\": [{\"id\": " + Nested(60, "[", "", "]") +
                               "}], \"edges\": []}",
                           {"vertices[0].id is not an integer: [[[[", "..."}));
}

// --- Trees -----------------------------------------------------------------

TEST(JsonIoTest, TreeRoundTripKeepsEverything) {
  const WeightedTree tree = FullTree();
  for (const int indent : {-1, 0, 2, 4}) {
    const std::string text = TreeToJson(tree, indent);
    ExpectSameTree(tree, ParseTreeJson(text, "round_trip"));
  }
  EXPECT_EQ(TreeToJson(tree, -1).find('\n'), std::string::npos);
  EXPECT_NE(TreeToJson(tree, 2).find('\n'), std::string::npos);
}

TEST(JsonIoTest, TreeJsonHasVersionAndOmitsAbsentFields) {
  WeightedTree tree;
  tree.AddVertex(1);
  tree.AddVertex(2, "hand");
  tree.AddEdge(1, 2, 0.5);
  const std::string text = TreeToJson(tree, -1);
  EXPECT_NE(text.find("\"schema_version\":1"), std::string::npos) << text;
  EXPECT_EQ(text.find("\"root\""), std::string::npos) << text;
  EXPECT_EQ(text.find("\"position\""), std::string::npos) << text;
  EXPECT_EQ(text.find("\"label\":\"\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"label\":\"hand\""), std::string::npos) << text;
  const WeightedTree back = ParseTreeJson(text, "t");
  ExpectSameTree(tree, back);
  EXPECT_FALSE(back.Root().has_value());
}

TEST(JsonIoTest, ParsesTheDocumentedTreeFormat) {
  const WeightedTree tree = ParseTreeJson(R"({
    "schema_version": 1, "root": 1, "comment": "unknown keys are ignored",
    "vertices": [{"id": 0, "label": "head", "position": [0, 0, 1.7]},
                 {"id": 1, "label": "torso", "extra": true},
                 {"id": 2}],
    "edges": [{"u": 0, "v": 1, "weight": 0.3}, {"u": 2, "v": 1, "weight": 1}]})",
                                          "doc");
  ASSERT_EQ(tree.NumVertices(), 3);
  ASSERT_EQ(tree.NumEdges(), 2);
  EXPECT_EQ(*tree.Root(), 1);
  EXPECT_EQ(tree.Vertex(0).label, "head");
  EXPECT_EQ((*tree.Vertex(0).position)[2], 1.7);
  EXPECT_FALSE(tree.Vertex(1).position.has_value());
  EXPECT_EQ(tree.Edge(1).u, 2);
  EXPECT_EQ(tree.Edge(1).weight, 1.0);
  // schema_version may be left out; a single vertex is a tree.
  const WeightedTree single =
      ParseTreeJson(R"({"vertices": [{"id": 5}], "edges": []})", "single");
  EXPECT_EQ(single.NumVertices(), 1);
}

TEST(JsonIoTest, ReadTreeJsonReadsAFile) {
  const TempFile file("tree.json", TreeToJson(FullTree()));
  ExpectSameTree(FullTree(), ReadTreeJson(file.Path()));
  EXPECT_EQ(ReadTextFile(file.Path()), TreeToJson(FullTree()));
}

TEST(JsonIoTest, RejectsMalformedJsonWithPosition) {
  EXPECT_TRUE(TreeRejected("{\"vertices\": [", {"malformed JSON", "line 1"}));
  EXPECT_TRUE(TreeRejected("{\n  \"vertices\": [],\n  \"edges\": [,]\n}",
                           {"malformed JSON", "line 3", "column"}));
  EXPECT_TRUE(TreeRejected("", {"malformed JSON"}));
  EXPECT_TRUE(TreeRejected("{\"vertices\": []} trailing", {"malformed JSON"}));
}

TEST(JsonIoTest, RejectsDocumentThatIsNotAnObject) {
  EXPECT_TRUE(TreeRejected("[1, 2]", {"not a JSON object"}));
  EXPECT_TRUE(TreeRejected("3", {"not a JSON object"}));
}

TEST(JsonIoTest, RejectsMissingOrMistypedTopLevelFields) {
  EXPECT_TRUE(TreeRejected(R"({"edges": []})", {"missing \"vertices\""}));
  EXPECT_TRUE(
      TreeRejected(R"({"vertices": [{"id": 1}]})", {"missing \"edges\""}));
  EXPECT_TRUE(TreeRejected(R"({"vertices": {"id": 1}, "edges": []})",
                           {"\"vertices\" is not an array"}));
  EXPECT_TRUE(TreeRejected(R"({"vertices": [{"id": 1}], "edges": 0})",
                           {"\"edges\" is not an array"}));
  EXPECT_TRUE(
      TreeRejected(R"({"schema_version": 2, "vertices": [], "edges": []})",
                   {"schema_version 2 is not supported"}));
  EXPECT_TRUE(TreeRejected(
      R"({"schema_version": "1", "vertices": [{"id": 1}], "edges": []})",
      {"schema_version \"1\" is not supported"}));
  EXPECT_TRUE(
      TreeRejected(R"({"root": "a", "vertices": [{"id": 1}], "edges": []})",
                   {"root is not an integer"}));
}

TEST(JsonIoTest, RejectsMistypedVertices) {
  EXPECT_TRUE(TreeRejected(R"({"vertices": [{"id": 0}, 7], "edges": []})",
                           {"vertices[1] is not an object"}));
  EXPECT_TRUE(TreeRejected(R"({"vertices": [{"label": "x"}], "edges": []})",
                           {"vertices[0] has no \"id\""}));
  EXPECT_TRUE(
      TreeRejected(R"({"vertices": [{"id": 0}, {"id": "1"}], "edges": []})",
                   {"vertices[1].id is not an integer"}));
  EXPECT_TRUE(TreeRejected(R"({"vertices": [{"id": 1.5}], "edges": []})",
                           {"vertices[0].id is not an integer", "1.5"}));
  EXPECT_TRUE(TreeRejected(R"({"vertices": [{"id": 3000000000}], "edges": []})",
                           {"vertices[0].id", "out of the range of int"}));
  EXPECT_TRUE(
      TreeRejected(R"({"vertices": [{"id": 0, "label": 4}], "edges": []})",
                   {"vertices[0].label is not a string"}));
  EXPECT_TRUE(TreeRejected(
      R"({"vertices": [{"id": 0, "position": [1, 2]}], "edges": []})",
      {"vertices[0].position is not an array of 3 numbers"}));
  EXPECT_TRUE(TreeRejected(
      R"({"vertices": [{"id": 0, "position": "here"}], "edges": []})",
      {"vertices[0].position is not an array of 3 numbers"}));
  EXPECT_TRUE(TreeRejected(
      R"({"vertices": [{"id": 0, "position": [1, "x", 3]}], "edges": []})",
      {"vertices[0].position[1] is not a number"}));
}

TEST(JsonIoTest, RejectsMistypedEdges) {
  const std::string two = R"({"vertices": [{"id": 0}, {"id": 1}], "edges": )";
  EXPECT_TRUE(
      TreeRejected(two + R"([[0, 1, 0.5]]})", {"edges[0] is not an object"}));
  EXPECT_TRUE(TreeRejected(two + R"([{"u": 0, "weight": 1}]})",
                           {"edges[0] has no \"v\""}));
  EXPECT_TRUE(TreeRejected(two + R"([{"u": "0", "v": 1, "weight": 1}]})",
                           {"edges[0].u is not an integer"}));
  EXPECT_TRUE(TreeRejected(two + R"([{"u": 0, "v": 1}]})",
                           {"edges[0] (0, 1) has no \"weight\""}));
  EXPECT_TRUE(TreeRejected(two + R"([{"u": 0, "v": 1, "weight": "heavy"}]})",
                           {"edges[0] (0, 1) weight is not a number"}));
  EXPECT_TRUE(TreeRejected(two + R"([{"u": 0, "v": 1, "weight": null}]})",
                           {"edges[0] (0, 1) weight is not a number"}));
  EXPECT_TRUE(TreeRejected(two + R"([{"u": 0, "v": 1, "weight": true}]})",
                           {"edges[0] (0, 1) weight is not a number"}));
  // JSON has no infinity; a number too large for a double is refused.
  EXPECT_TRUE(
      TreeRejected(two + R"([{"u": 0, "v": 1, "weight": 1e400}]})", {"1e400"}));
}

TEST(JsonIoTest, RejectsGraphsThatAreNotTrees) {
  const std::string three =
      R"({"vertices": [{"id": 0}, {"id": 1}, {"id": 2}], "edges": [)";
  EXPECT_TRUE(TreeRejected(three + R"({"u": 0, "v": 1, "weight": 1},
      {"u": 1, "v": 2, "weight": 1}, {"u": 2, "v": 0, "weight": 1}]})",
                           {"edge 2 (2, 0) closes a cycle"}));
  EXPECT_TRUE(TreeRejected(three + R"({"u": 0, "v": 1, "weight": -0.5},
      {"u": 1, "v": 2, "weight": 1}]})",
                           {"edge 0 (0, 1) has negative weight"}));
  EXPECT_TRUE(TreeRejected(three + R"({"u": 0, "v": 1, "weight": 1},
      {"u": 1, "v": 2, "weight": 1}], "root": 9})",
                           {"root 9 is not a vertex"}));
  EXPECT_TRUE(TreeRejected(
      R"({"vertices": [{"id": 0}, {"id": 0}], "edges": [{"u": 0, "v": 0, "weight": 1}]})",
      {"duplicate vertex id 0"}));
  EXPECT_TRUE(TreeRejected(three + R"({"u": 0, "v": 1, "weight": 1},
      {"u": 1, "v": 7, "weight": 1}]})",
                           {"edge 1 (1, 7) names missing vertex 7"}));
  EXPECT_TRUE(TreeRejected(three + R"({"u": 0, "v": 1, "weight": 1},
      {"u": 2, "v": 2, "weight": 1}]})",
                           {"edge 1 (2, 2) is a self-loop"}));
  EXPECT_TRUE(TreeRejected(three + R"({"u": 0, "v": 1, "weight": 1},
      {"u": 1, "v": 0, "weight": 2}]})",
                           {"edge 1 (1, 0) duplicates an earlier edge"}));
  EXPECT_TRUE(TreeRejected(three + R"({"u": 0, "v": 1, "weight": 1}]})",
                           {"disconnected", "vertex 2"}));
  EXPECT_TRUE(TreeRejected(R"({"vertices": [], "edges": []})", {"no vertex"}));
}

TEST(JsonIoTest, MissingOrUnreadableFileThrows) {
  const std::string missing =
      ::testing::TempDir() + "/poseinit_no_such_file.json";
  EXPECT_TRUE(
      ThrowsWith([&] { ReadTreeJson(missing); }, missing, {"cannot open"}));
  EXPECT_TRUE(
      ThrowsWith([&] { ReadTextFile(missing); }, missing, {"cannot open"}));
  const std::string folder = ::testing::TempDir();
  EXPECT_TRUE(ThrowsWith([&] { ReadTextFile(folder); }, folder, {"directory"}));
}

TEST(JsonIoTest, FileErrorsNameThePath) {
  const TempFile file("broken.json", R"({"vertices": [{"id": 0}], "edges": [)");
  EXPECT_TRUE(ThrowsWith([&] { ReadTreeJson(file.Path()); }, file.Path(),
                         {"malformed JSON"}));
  const TempFile cyclic("cyclic.json", R"({"vertices": [{"id": 0}, {"id": 1}],
      "edges": [{"u": 0, "v": 1, "weight": 1}, {"u": 1, "v": 0, "weight": 1}]})");
  EXPECT_TRUE(ThrowsWith([&] { ReadTreeJson(cyclic.Path()); }, cyclic.Path(),
                         {"duplicates an earlier edge"}));
}

// --- Certificates ----------------------------------------------------------

TEST(JsonIoTest, ParsesTheSpecExample) {
  ExpectSameAlignment(ParseAlignmentJson(kExampleCertificate, "spec"),
                      ExampleAlignment());
}

TEST(JsonIoTest, CertificateRoundTrip) {
  Alignment alignment = ExampleAlignment();
  for (const AlignmentMode mode : AllAlignmentModes()) {
    for (const CostFunction cost :
         {CostFunction::kAbs, CostFunction::kSquared}) {
      alignment.mode = mode;
      alignment.cost = cost;
      alignment.distance = 1.0 / 3.0;
      alignment.matches.push_back({{{-3, 5}, {5, 6}}, {{100, 200}}, 0.1 + 0.2});
      alignment.vertex_map[-3] = 100;
      for (const int indent : {-1, 2}) {
        ExpectSameAlignment(
            ParseAlignmentJson(AlignmentToJson(alignment, indent),
                               "round_trip"),
            alignment);
      }
    }
  }
  // An alignment with nothing in it survives too.
  Alignment empty;
  ExpectSameAlignment(ParseAlignmentJson(AlignmentToJson(empty), "empty"),
                      empty);
}

TEST(JsonIoTest, CertificateJsonHasTheSpecLayout) {
  const std::string text = AlignmentToJson(ExampleAlignment(), -1);
  EXPECT_NE(text.find("\"mode\":\"rooted-unrooted\""), std::string::npos)
      << text;
  EXPECT_NE(text.find("\"cost\":\"abs\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"deleted_pattern_edges\":[[1,0]]"), std::string::npos);
  EXPECT_NE(text.find("\"kept_data_vertices\":[4,7,12,15]"), std::string::npos);
  EXPECT_NE(text.find("\"data_edges\":[[12,15],[15,4]]"), std::string::npos);
  EXPECT_NE(text.find("\"vertex_map\":{\"0\":12,\"1\":12,\"2\":4}"),
            std::string::npos)
      << text;
  // Keys in the order of the spec.
  const std::vector<std::string> keys = {"schema_version",
                                         "mode",
                                         "cost",
                                         "distance",
                                         "pattern_root",
                                         "data_root",
                                         "kept_data_vertices",
                                         "deleted_pattern_edges",
                                         "deleted_data_edges",
                                         "matches",
                                         "vertex_map"};
  size_t last = 0;
  for (const std::string& key : keys) {
    const size_t at = text.find("\"" + key + "\"");
    ASSERT_NE(at, std::string::npos) << key;
    EXPECT_GE(at, last) << key;
    last = at;
  }
  EXPECT_EQ(text.rfind("{\"schema_version\":1,", 0), 0u) << text;
}

TEST(JsonIoTest, RejectsBadCertificates) {
  EXPECT_TRUE(CertificateRejected("{\"mode\": ", {"malformed JSON", "line 1"}));
  EXPECT_TRUE(CertificateRejected("[]", {"not a JSON object"}));

  // Each case edits one field of the spec's example.
  auto edited = [](const std::string& from, const std::string& to) {
    std::string text = kExampleCertificate;
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  };
  EXPECT_TRUE(CertificateRejected(
      edited("\"schema_version\": 1", "\"schema_version\": 3"),
      {"schema_version 3 is not supported"}));
  EXPECT_TRUE(
      CertificateRejected(edited("\"rooted-unrooted\"", "\"sideways\""),
                          {"mode \"sideways\" is not one of", "rooted"}));
  EXPECT_TRUE(CertificateRejected(edited("\"mode\": \"rooted-unrooted\",", ""),
                                  {"missing \"mode\""}));
  EXPECT_TRUE(
      CertificateRejected(edited("\"abs\"", "\"cubic\""),
                          {"cost \"cubic\" is not one of abs, squared"}));
  EXPECT_TRUE(CertificateRejected(edited("0.35", "\"0.35\""),
                                  {"distance is not a number"}));
  EXPECT_TRUE(CertificateRejected(edited("0.35", "1e999"), {"1e999"}));
  EXPECT_TRUE(CertificateRejected(
      edited("\"pattern_root\": 1", "\"pattern_root\": 1.5"),
      {"pattern_root is not an integer"}));
  EXPECT_TRUE(CertificateRejected(edited("\"data_root\": 12,", ""),
                                  {"missing \"data_root\""}));
  EXPECT_TRUE(CertificateRejected(edited("[4, 7, 12, 15]", "[4, \"7\"]"),
                                  {"kept_data_vertices[1] is not an integer"}));
  EXPECT_TRUE(CertificateRejected(edited("[4, 7, 12, 15]", "4"),
                                  {"kept_data_vertices is not an array"}));
  EXPECT_TRUE(CertificateRejected(edited("[[1, 0]]", "[[1, 0, 2]]"),
                                  {"deleted_pattern_edges[0] is not a pair"}));
  EXPECT_TRUE(CertificateRejected(edited("[[7, 12]]", "[[7], [1, 2]]"),
                                  {"deleted_data_edges[0] is not a pair"}));
  EXPECT_TRUE(
      CertificateRejected(edited("[[7, 12]]", "[[7, \"x\"]]"),
                          {"deleted_data_edges[0][1] is not an integer"}));
  EXPECT_TRUE(CertificateRejected(edited("\"matches\"", "\"match\""),
                                  {"missing \"matches\""}));
  EXPECT_TRUE(CertificateRejected(edited(", \"cost\": 0.05", ""),
                                  {"matches[0] has no \"cost\""}));
  EXPECT_TRUE(CertificateRejected(edited("\"cost\": 0.05", "\"cost\": \"low\""),
                                  {"matches[0].cost is not a number"}));
  EXPECT_TRUE(
      CertificateRejected(edited("[[12, 15], [15, 4]]", "[[12, 15], 4]"),
                          {"matches[0].data_edges[1] is not a pair"}));
  EXPECT_TRUE(CertificateRejected(edited("\"pattern_edges\": [[1, 2]], ", ""),
                                  {"matches[0] has no \"pattern_edges\""}));
  EXPECT_TRUE(
      CertificateRejected(edited("\"0\": 12", "\"head\": 12"),
                          {"vertex_map key \"head\" is not an integer"}));
  EXPECT_TRUE(CertificateRejected(edited("\"0\": 12", "\"0x\": 12"),
                                  {"vertex_map key \"0x\""}));
  EXPECT_TRUE(CertificateRejected(edited("\"0\": 12", "\"\": 12"),
                                  {"vertex_map key \"\""}));
  EXPECT_TRUE(CertificateRejected(edited("\"0\": 12", "\"0\": \"12\""),
                                  {"vertex_map[\"0\"] is not an integer"}));
  EXPECT_TRUE(CertificateRejected(edited("\"0\": 12", "\"00\": 12, \"0\": 3"),
                                  {"repeats pattern vertex 0"}));
  EXPECT_TRUE(
      CertificateRejected(edited("{\"0\": 12, \"1\": 12, \"2\": 4}", "[]"),
                          {"vertex_map is not an object"}));
}

}  // namespace
}  // namespace poseinit

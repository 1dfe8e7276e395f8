// Copyright poseinit authors. Limits on what the readers and the aligner
// accept: tree sizes, alignment work, and the errors of the pose-file and
// ground-truth readers (every one names the file and the key path).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "poseinit/core/alignment.h"
#include "poseinit/core/body_model.h"
#include "poseinit/core/json_io.h"
#include "poseinit/core/json_reader.h"
#include "poseinit/pipeline/score.h"
#include "poseinit/visualhull/synthetic_human.h"

namespace poseinit {
namespace {

/// Runs `call`; succeeds when it throws std::invalid_argument whose message
/// starts with `source` + ": ", is one line without nlohmann's tags, and
/// contains every one of `parts`.
template <typename Call>
::testing::AssertionResult Refused(Call call, const std::string& source,
                                   const std::vector<std::string>& parts) {
  try {
    call();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    if (what.rfind(source + ": ", 0) != 0) {
      return ::testing::AssertionFailure() << "\"" << what << "\" does not start with " << source;
    }
    if (what.find("json.exception") != std::string::npos ||
        what.find('\n') != std::string::npos) {
      return ::testing::AssertionFailure() << "tag or newline in \"" << what << "\"";
    }
    for (const std::string& part : parts) {
      if (what.find(part) == std::string::npos) {
        return ::testing::AssertionFailure() << "\"" << what << "\" lacks \"" << part << "\"";
      }
    }
    return ::testing::AssertionSuccess();
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw another exception: " << e.what();
  }
  return ::testing::AssertionFailure() << "did not throw";
}

WeightedTree Chain(int n, double weight = 0.1) {
  WeightedTree tree;
  for (int i = 0; i < n; ++i) tree.AddVertex(i);
  for (int i = 0; i + 1 < n; ++i) tree.AddEdge(i, i + 1, weight);
  tree.SetRoot(0);
  return tree;
}

WeightedTree Star(int n, double weight = 0.3) {
  WeightedTree tree;
  for (int i = 0; i < n; ++i) tree.AddVertex(i);
  for (int i = 1; i < n; ++i) tree.AddEdge(0, i, weight);
  tree.SetRoot(0);
  return tree;
}

// --- Alignment limits ------------------------------------------------------

TEST(AlignmentLimits, DefaultsAreDocumented) {
  const AlignmentOptions options;
  EXPECT_EQ(options.max_tree_vertices, 5000);
  EXPECT_EQ(options.max_alignment_work, 1.5e9);
  EXPECT_TRUE(options.Check());
  AlignmentOptions bad;
  bad.max_tree_vertices = 0;
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("max_tree_vertices"), std::string::npos);
  bad = AlignmentOptions();
  bad.max_alignment_work = 0;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("max_alignment_work"), std::string::npos);
}

TEST(AlignmentLimits, DataTreePastMaxTreeVerticesIsRefusedByCount) {
  AlignmentOptions options;
  options.max_tree_vertices = 100;
  Aligner aligner(BodyModel(1.75), options);
  // 100 vertices: aligned (the body model's 6 edges, all deleted at most).
  const Alignment ok = aligner.Align(Chain(100), "chain100.json");
  EXPECT_GE(ok.distance, 0.0);
  EXPECT_LE(ok.distance, TotalDeletionCost(BodyModel(1.75), options.cost) + 1e-12);
  EXPECT_TRUE(Refused([&] { aligner.Align(Chain(101), "chain101.json"); }, "chain101.json",
                      {"101 vertices, more than the 100", "max_tree_vertices",
                       "--max-tree-vertices"}));
  // The default refuses a 1,000,000-vertex star at once, by its count.
  Aligner defaults(BodyModel(1.75), AlignmentOptions());
  EXPECT_TRUE(Refused([&] { defaults.Align(Star(1000000), "star.json"); }, "star.json",
                      {"1000000 vertices, more than the 5000"}));
  // The pattern too.
  EXPECT_TRUE(Refused([&] { Aligner(Chain(101), options); }, "pattern",
                      {"101 vertices, more than the 100"}));
}

TEST(AlignmentLimits, WorkPastTheBoundIsRefusedBeforeTheTables) {
  // Within max_tree_vertices, but the unrooted views of a 5,000-vertex star
  // hold 25 million child links and its chains 25 million ends: refused.
  Aligner aligner(BodyModel(1.75), AlignmentOptions());
  EXPECT_TRUE(Refused([&] { aligner.Align(Star(5000), "star5000.json"); }, "star5000.json",
                      {"would take about", "max_alignment_work", "--max-alignment-work"}));
  // The squared cost keeps every middle edge of every chain: n^3 / 6 for a
  // chain, refused at 1,000 vertices.
  AlignmentOptions squared;
  squared.cost = CostFunction::kSquared;
  Aligner squared_aligner(BodyModel(1.75), squared);
  EXPECT_TRUE(Refused([&] { squared_aligner.Align(Chain(1000), "chain1000.json"); },
                      "chain1000.json", {"max_alignment_work"}));
  // A long pattern multiplies the data chain ends: a 100-vertex chain into a
  // 2,000-vertex chain is refused, though each tree alone is small.
  Aligner long_pattern(Chain(100), AlignmentOptions());
  EXPECT_TRUE(Refused([&] { long_pattern.Align(Chain(2000), "chain2000.json"); },
                      "chain2000.json", {"max_alignment_work"}));
  // Raising the bound lets a refused tree through: the same answer as with
  // no bound at all (a chain of 40 into itself costs nothing).
  AlignmentOptions tight;
  tight.max_alignment_work = 1000;
  Aligner tight_aligner(Chain(40), tight);
  EXPECT_TRUE(Refused([&] { tight_aligner.Align(Chain(40), "c.json"); }, "c.json",
                      {"more than the 1e+03 allowed"}));
  AlignmentOptions loose;
  loose.max_alignment_work = 1e12;
  EXPECT_NEAR(Aligner(Chain(40), loose).Align(Chain(40), "c.json").distance, 0.0, 1e-9);
}

TEST(AlignmentLimits, ABodyIntoARealisticTreeFitsTheDefaults) {
  // A skeleton's data tree has tens of vertices; a 2,000-vertex chain (far
  // more than any skeleton) still aligns with the default bounds.
  Aligner aligner(BodyModel(1.75), AlignmentOptions());
  EXPECT_NO_THROW(aligner.Align(Chain(2000), "chain2000.json"));
  EXPECT_NO_THROW(aligner.Align(Star(1000), "star1000.json"));
  EXPECT_NEAR(aligner.Align(BodyModel(1.75), "body.json").distance, 0.0, 1e-12);
}

// --- Pose files --------------------------------------------------------------

::testing::AssertionResult PoseRefused(const std::string& text,
                                       const std::vector<std::string>& parts) {
  return Refused([&] { ParsePoseJson(text, "pose.json"); }, "pose.json", parts);
}

TEST(PoseFileLimits, EveryErrorNamesTheFileAndTheKey) {
  EXPECT_TRUE(PoseRefused(R"({"joints": {"left_knee": {"flexion": 1e400}}})",
                          {"joints.left_knee.flexion: 1e400 is not a finite number"}));
  EXPECT_TRUE(PoseRefused(R"({"height": -1e999})", {"height: -1e999 is not a finite number"}));
  EXPECT_TRUE(PoseRefused(R"({"joints": {"left_knee": {"flexion": "30"}}})",
                          {"joints.left_knee.flexion: must be a number, got \"30\""}));
  EXPECT_TRUE(PoseRefused(R"({"joints": {"left_knee": {"flexion": [30]}}})",
                          {"joints.left_knee.flexion: must be a number, got [30]"}));
  EXPECT_TRUE(PoseRefused(R"({"joints": {"left_knee": [30]}})",
                          {"joints.left_knee: must be an object"}));
  EXPECT_TRUE(PoseRefused(R"({"joints": [1]})", {"joints: must be an object"}));
  EXPECT_TRUE(PoseRefused(R"({"name": 3})", {"name: must be a string"}));
  EXPECT_TRUE(PoseRefused(R"({"base": {"a": 1}})", {"base: must be a string"}));
  EXPECT_TRUE(PoseRefused(R"({"base": "random", "seed": 99999999999999999999})",
                          {"seed: must be an integer"}));
  EXPECT_TRUE(PoseRefused(R"({"base": "random", "seed": -1})", {"seed: must be an integer"}));
  EXPECT_TRUE(PoseRefused(R"({"proportions": {"head": "big"}})",
                          {"proportions.head: must be a number"}));
  EXPECT_TRUE(PoseRefused(R"({"schema_version": "1"})", {"schema_version: must be 1"}));
  EXPECT_TRUE(PoseRefused("[]", {"a pose file is a JSON object"}));
  EXPECT_TRUE(PoseRefused("", {"malformed JSON"}));
  EXPECT_TRUE(PoseRefused("{\"joints\": {", {"malformed JSON at line 1"}));
  // A deep value where a number is expected: the old reader overflowed its
  // stack printing it in the message.
  EXPECT_TRUE(PoseRefused("{\"height\": " + std::string(300000, '[') + std::string(300000, ']') +
                              "}",
                          {"nested deeper than 64 levels"}));
  // A long value is shown short.
  std::string long_array = "[";
  for (int i = 0; i < 10000; ++i) long_array += (i ? "," : "") + std::to_string(i);
  long_array += "]";
  try {
    ParsePoseJson("{\"height\": " + long_array + "}", "pose.json");
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_LT(std::string(e.what()).size(), 200u) << e.what();
  }
  // Inside a ground-truth file the path starts at "pose".
  EXPECT_TRUE(PoseRefused(R"({"extremities": {}, "pose": {"joints": {"neck": {"twist": 1e400}}}})",
                          {"pose.joints.neck.twist: 1e400 is not a finite number"}));
}

TEST(PoseFileLimits, ReadPoseFileRefusesWhatIsNotAPoseFile) {
  EXPECT_TRUE(Refused([] { ReadPoseFile("/dev/zero"); }, "/dev/zero", {"not a regular file"}));
  const std::string big = ::testing::TempDir() + "/poseinit_limits_pose_" +
                          std::to_string(::getpid()) + ".json";
  std::ofstream(big) << "{\"name\": \"" << std::string((1 << 20) + 10, 'a') << "\"}";
  EXPECT_TRUE(Refused([&] { ReadPoseFile(big); }, big, {"bytes, more than the 1048576"}));
  std::remove(big.c_str());
}

// --- Ground truth --------------------------------------------------------------

/// A valid ground_truth.json (the format GroundTruthToJson writes), with
/// `edit` applied: {from, to} replaced once.
std::string Truth(const std::string& from = "", const std::string& to = "") {
  std::string text = R"({"schema_version": 1, "units": "metres", "height": 1.75,
  "up": [0, 1, 0], "facing": [0, 0, 1], "left": [1, 0, 0],
  "extremities": {
    "head": {"tip": [0, 1.75, 0], "base": [0, 1.5, 0]},
    "left_hand": {"tip": [0.8, 1.4, 0], "base": [0.6, 1.4, 0]},
    "right_hand": {"tip": [-0.8, 1.4, 0], "base": [-0.6, 1.4, 0]},
    "left_foot": {"tip": [0.1, 0, 0.2], "base": [0.1, 0.08, 0]},
    "right_foot": {"tip": [-0.1, 0, 0.2], "base": [-0.1, 0.08, 0]}},
  "source": "hand-written"})";
  if (!from.empty()) {
    const size_t at = text.find(from);
    if (at == std::string::npos) throw std::logic_error("no \"" + from + "\" in the truth");
    text.replace(at, from.size(), to);
  }
  return text;
}

::testing::AssertionResult TruthRefused(const std::string& text,
                                        const std::vector<std::string>& parts) {
  return Refused([&] { ParseGroundTruth(text, "ground_truth.json"); }, "ground_truth.json",
                 parts);
}

TEST(GroundTruthLimits, EveryErrorNamesTheFileAndTheKey) {
  const GroundTruth truth = ParseGroundTruth(Truth(), "ground_truth.json");
  EXPECT_EQ(truth.parts.size(), 5u);
  EXPECT_EQ(truth.height, 1.75);
  EXPECT_TRUE(TruthRefused(Truth("1.75,", "1e400,"), {"height: 1e400 is not a finite number"}));
  EXPECT_TRUE(TruthRefused(Truth("1.75,", "\"tall\","), {"height"}));
  EXPECT_TRUE(TruthRefused(Truth("[0, 1.75, 0]", "[0, 1e999, 0]"),
                           {"extremities.head.tip[1]: 1e999 is not a finite number"}));
  EXPECT_TRUE(TruthRefused(Truth("[0, 1.75, 0]", "[0, \"x\", 0]"),
                           {"extremities.head.tip", "expected an array of 3 numbers"}));
  EXPECT_TRUE(TruthRefused(Truth("[0, 1.75, 0]", "{\"x\": 0}"), {"extremities.head.tip"}));
  EXPECT_TRUE(TruthRefused(Truth("\"left_hand\": {\"tip\"", "\"left_hand\": {\"top\""),
                           {"extremities.left_hand.tip: missing"}));
  EXPECT_TRUE(TruthRefused(Truth("\"up\": [0, 1, 0]", "\"up\": 3"), {"up"}));
  EXPECT_TRUE(TruthRefused("[1, 2]", {"expected a JSON object"}));
  EXPECT_TRUE(TruthRefused("", {"malformed JSON"}));
  EXPECT_TRUE(TruthRefused("{\"extremities\": " + std::string(100000, '['), {"nested deeper"}));
}

TEST(GroundTruthLimits, JointsFilesAreBounded) {
  // A glTF-style joints file whose "joints" array is longer than any real
  // one (the shared data have at most 163): refused by its count.
  std::string joints = "[";
  for (int i = 0; i < 2001; ++i) {
    joints += std::string(i ? "," : "") + "{\"name\": \"j" + std::to_string(i) +
              "\", \"parent\": null, \"world_position\": [0, 0, 0]}";
  }
  joints += "]";
  const std::string text = "{\"mesh_stats\": {\"bbox_min\": [0, 0, 0], \"bbox_max\": [1, 1.8, 1]}, "
                           "\"labels\": {}, \"joints\": " + joints + "}";
  EXPECT_TRUE(Refused([&] { ParseGroundTruth(text, "big_joints.json"); }, "big_joints.json",
                      {"joints: 2001 joints, more than the 2000"}));
}

}  // namespace
}  // namespace poseinit

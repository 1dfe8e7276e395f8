// Copyright poseinit authors. Ground truth reading and conversion, and the
// scoring rule of issue 7 on hand-made predictions whose answers are known
// by construction.
#include "poseinit/pipeline/score.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "stick_figure.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector3d;

// Expects `call` to throw std::invalid_argument whose one-line message holds
// every string of `parts`.
template <typename Call>
void ExpectInvalidArgument(Call call, const std::vector<std::string>& parts) {
  try {
    call();
    ADD_FAILURE() << "no exception; expected one mentioning " << parts.front();
  } catch (const std::invalid_argument& error) {
    const std::string what = error.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    for (const std::string& part : parts) {
      EXPECT_NE(what.find(part), std::string::npos) << "'" << part << "' not in: " << what;
    }
  }
}

using testing_util::StickFigure;

using Predictions = std::map<std::string, PredictedPoint>;

PredictedPoint At(const Vector3d& p) { return PredictedPoint{true, p}; }

// Every label at its true tip (or base, `at_base`).
Predictions AtTruth(const GroundTruth& truth, bool at_base = false) {
  Predictions predictions;
  for (const TruePart& part : truth.parts) predictions[part.name] = At(at_base ? part.base : part.tip);
  return predictions;
}

TEST(ScoreTest, ExtremityNamesAndTypes) {
  EXPECT_EQ(ScoredExtremities(),
            (std::vector<std::string>{"head", "left_hand", "right_hand", "left_foot", "right_foot"}));
  EXPECT_EQ(ExtremityType("head"), "head");
  EXPECT_EQ(ExtremityType("right_hand"), "hand");
  EXPECT_EQ(ExtremityType("left_foot"), "foot");
  ExpectInvalidArgument([] { ExtremityType("torso"); }, {"torso"});
}

TEST(ScoreTest, DistanceToSegment) {
  const Vector3d a(0, 0, 0), b(2, 0, 0);
  EXPECT_DOUBLE_EQ(DistanceToSegment({1, 3, 0}, a, b), 3.0);   // beside the middle
  EXPECT_DOUBLE_EQ(DistanceToSegment({-3, 4, 0}, a, b), 5.0);  // beyond a
  EXPECT_DOUBLE_EQ(DistanceToSegment({5, 0, 4}, a, b), 5.0);   // beyond b
  EXPECT_DOUBLE_EQ(DistanceToSegment({3, 4, 0}, a, a), 5.0);   // a point
}

TEST(ScoreTest, PerfectPrediction) {
  const GroundTruth truth = StickFigure();
  Predictions middle;
  for (const TruePart& part : truth.parts) middle[part.name] = At((part.base + part.tip) / 2);
  // Extra labels (torso, crotch) are ignored.
  middle["torso"] = At({0, 1.2, 0});
  const FrameScore frame = ScoreFrame(truth, middle);
  EXPECT_TRUE(frame.success);
  EXPECT_TRUE(frame.side_correct);
  EXPECT_EQ(frame.num_correct, 5);
  EXPECT_EQ(frame.num_side_correct, 5);
  EXPECT_DOUBLE_EQ(frame.tolerance, 0.2);
  ASSERT_EQ(frame.extremities.size(), 5u);
  for (size_t i = 0; i < 5; ++i) {
    const ExtremityScore& score = frame.extremities[i];
    EXPECT_EQ(score.name, ScoredExtremities()[i]);
    EXPECT_TRUE(score.found);
    EXPECT_EQ(score.nearest_part, score.name);
    EXPECT_EQ(score.assigned_part, score.name);
    EXPECT_TRUE(score.correct);
    EXPECT_TRUE(score.side_correct);
    EXPECT_NEAR(score.error, 0.0, 1e-12);
    EXPECT_NEAR(score.type_error, 0.0, 1e-12);
  }
}

TEST(ScoreTest, PointsAtTipsAndBases) {
  const GroundTruth truth = StickFigure();
  for (const bool at_base : {false, true}) {
    const FrameScore frame = ScoreFrame(truth, AtTruth(truth, at_base));
    EXPECT_TRUE(frame.success) << at_base;
    EXPECT_TRUE(frame.side_correct) << at_base;
    for (const ExtremityScore& score : frame.extremities) EXPECT_DOUBLE_EQ(score.error, 0.0);
  }
}

TEST(ScoreTest, SwappedHandsAreCorrectButNotSideCorrect) {
  const GroundTruth truth = StickFigure();
  Predictions predictions = AtTruth(truth);
  std::swap(predictions["left_hand"], predictions["right_hand"]);
  const FrameScore frame = ScoreFrame(truth, predictions);
  EXPECT_TRUE(frame.success);
  EXPECT_FALSE(frame.side_correct);
  EXPECT_EQ(frame.num_correct, 5);
  EXPECT_EQ(frame.num_side_correct, 3);
  const ExtremityScore& left = *frame.Find("left_hand");
  EXPECT_EQ(left.assigned_part, "right_hand");
  EXPECT_TRUE(left.correct);
  EXPECT_FALSE(left.side_correct);
  EXPECT_FALSE(frame.Find("right_hand")->side_correct);
  EXPECT_TRUE(frame.Find("head")->side_correct);
  // 1 m from the own-named hand, on the other one.
  EXPECT_DOUBLE_EQ(left.error, 1.0);
  EXPECT_DOUBLE_EQ(left.type_error, 0.0);
  EXPECT_DOUBLE_EQ(frame.Find("right_hand")->type_error, 0.0);
}

TEST(ScoreTest, BothHandsOnOneTrueHandAreNotCorrect) {
  const GroundTruth truth = StickFigure();
  Predictions predictions = AtTruth(truth);
  predictions["right_hand"] = At({0.5, 0.9, 0});  // on the true left hand
  const FrameScore frame = ScoreFrame(truth, predictions);
  EXPECT_FALSE(frame.success);
  EXPECT_FALSE(frame.side_correct);
  EXPECT_EQ(frame.num_correct, 3);
  for (const std::string name : {"left_hand", "right_hand"}) {
    const ExtremityScore& score = *frame.Find(name);
    EXPECT_EQ(score.assigned_part, "left_hand") << name;
    EXPECT_FALSE(score.correct) << name;
    EXPECT_FALSE(score.side_correct) << name;
  }
  // Side-agnostic: one of the two must still be 1 m off.
  EXPECT_DOUBLE_EQ(frame.Find("left_hand")->type_error, 0.0);
  EXPECT_DOUBLE_EQ(frame.Find("right_hand")->type_error, 1.0);
  // The same for the feet.
  predictions = AtTruth(truth);
  predictions["left_foot"] = predictions["right_foot"];
  const FrameScore feet = ScoreFrame(truth, predictions);
  EXPECT_FALSE(feet.success);
  EXPECT_FALSE(feet.Find("left_foot")->correct);
  EXPECT_FALSE(feet.Find("right_foot")->correct);
  EXPECT_TRUE(feet.Find("left_hand")->side_correct);
}

TEST(ScoreTest, HandOffItsPartDoesNotSpoilThePartner) {
  const GroundTruth truth = StickFigure();
  Predictions predictions = AtTruth(truth);
  // The right hand placed on the head: wrong; the left hand stays correct.
  predictions["right_hand"] = At({0, 1.9, 0});
  const FrameScore frame = ScoreFrame(truth, predictions);
  EXPECT_FALSE(frame.success);
  EXPECT_EQ(frame.Find("right_hand")->nearest_part, "head");
  EXPECT_TRUE(frame.Find("right_hand")->assigned_part.empty());
  EXPECT_FALSE(frame.Find("right_hand")->correct);
  EXPECT_TRUE(frame.Find("left_hand")->side_correct);
  EXPECT_TRUE(frame.Find("head")->correct);
}

TEST(ScoreTest, HeadPlacedOnAFoot) {
  const GroundTruth truth = StickFigure();
  Predictions predictions = AtTruth(truth);
  predictions["head"] = At({0.15, 0.0, 0.25});  // the left foot's tip
  const FrameScore frame = ScoreFrame(truth, predictions);
  EXPECT_FALSE(frame.success);
  EXPECT_FALSE(frame.side_correct);
  const ExtremityScore& head = *frame.Find("head");
  EXPECT_EQ(head.nearest_part, "left_foot");
  EXPECT_DOUBLE_EQ(head.nearest_distance, 0.0);
  EXPECT_FALSE(head.correct);
  EXPECT_DOUBLE_EQ(head.error, std::sqrt(0.15 * 0.15 + 1.6 * 1.6 + 0.25 * 0.25));
  EXPECT_DOUBLE_EQ(head.type_error, head.error);
  // The head does not take the foot away from the left foot's label.
  EXPECT_TRUE(frame.Find("left_foot")->side_correct);
  EXPECT_EQ(frame.num_correct, 4);
}

TEST(ScoreTest, MissingOrNotFoundLabelIsIncorrect) {
  const GroundTruth truth = StickFigure();
  Predictions predictions = AtTruth(truth);
  predictions.erase("right_foot");
  predictions["left_hand"].found = false;  // its position is ignored
  const FrameScore frame = ScoreFrame(truth, predictions);
  EXPECT_FALSE(frame.success);
  EXPECT_FALSE(frame.side_correct);
  EXPECT_EQ(frame.num_correct, 3);
  for (const std::string name : {"left_hand", "right_foot"}) {
    const ExtremityScore& score = *frame.Find(name);
    EXPECT_FALSE(score.found) << name;
    EXPECT_FALSE(score.correct) << name;
    EXPECT_TRUE(score.nearest_part.empty()) << name;
    EXPECT_TRUE(std::isnan(score.error)) << name;
    EXPECT_TRUE(std::isnan(score.type_error)) << name;
  }
  EXPECT_TRUE(frame.Find("right_hand")->side_correct);
  EXPECT_TRUE(frame.Find("left_foot")->side_correct);
  EXPECT_FALSE(ScoreFrame(truth, {}).success);
}

TEST(ScoreTest, PartnerMissingTypeErrorTakesTheNearerOfItsType) {
  const GroundTruth truth = StickFigure();
  Predictions predictions = AtTruth(truth);
  predictions.erase("right_hand");
  predictions["left_hand"] = At({-0.5, 0.7, 0});  // 0.1 beyond the right hand's tip
  const FrameScore frame = ScoreFrame(truth, predictions);
  const ExtremityScore& left = *frame.Find("left_hand");
  EXPECT_TRUE(left.correct);
  EXPECT_FALSE(left.side_correct);
  EXPECT_NEAR(left.type_error, 0.1, 1e-12);
  EXPECT_NEAR(left.error, std::sqrt(1.0 + 0.01), 1e-12);
}

TEST(ScoreTest, ToleranceIsAFractionOfHeight) {
  const GroundTruth truth = StickFigure();  // 0.1 x 2 m = 0.2 m
  const double eps = 1e-9;
  Predictions predictions = AtTruth(truth);
  predictions["head"] = At({0, 2.2 - eps, 0});  // above the head's tip
  predictions["left_hand"] = At({0.7 - eps, 0.9, 0});  // beside the hand
  FrameScore frame = ScoreFrame(truth, predictions);
  EXPECT_TRUE(frame.Find("head")->correct);
  EXPECT_TRUE(frame.Find("left_hand")->correct);
  EXPECT_TRUE(frame.success);

  predictions["head"] = At({0, 2.2 + eps, 0});
  predictions["left_hand"] = At({0.7 + eps, 0.9, 0});
  frame = ScoreFrame(truth, predictions);
  EXPECT_EQ(frame.Find("head")->nearest_part, "head");
  EXPECT_FALSE(frame.Find("head")->correct);
  EXPECT_FALSE(frame.Find("left_hand")->correct);
  EXPECT_FALSE(frame.success);
  // A wider tolerance takes them back.
  EXPECT_TRUE(ScoreFrame(truth, predictions, 0.15).success);
  EXPECT_DOUBLE_EQ(ScoreFrame(truth, predictions, 0.15).tolerance, 0.3);
}

TEST(ScoreTest, BadScoringInput) {
  GroundTruth truth = StickFigure();
  ExpectInvalidArgument([&] { ScoreFrame(truth, {}, 0.0); }, {"tolerance"});
  GroundTruth flat = truth;
  flat.height = 0.0;
  ExpectInvalidArgument([&] { ScoreFrame(flat, {}); }, {"stick figure", "height"});
  truth.parts.pop_back();
  ExpectInvalidArgument([&] { ScoreFrame(truth, {}); }, {"stick figure", "right_foot"});
}

TEST(ScoreTest, Percentile) {
  std::vector<double> twenty;
  for (int i = 20; i >= 1; --i) twenty.push_back(i);
  EXPECT_DOUBLE_EQ(Percentile(twenty, 0.95), 19.0);  // ceil(0.95 x 20) = 19th
  EXPECT_DOUBLE_EQ(Percentile(twenty, 1.0), 20.0);
  EXPECT_DOUBLE_EQ(Percentile(twenty, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Percentile({4, 1, 3, 2}, 0.5), 2.0);  // ceil(2) = 2nd
  EXPECT_DOUBLE_EQ(Percentile({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, 0.95), 10.0);  // ceil(9.5)
  EXPECT_DOUBLE_EQ(Percentile({3, std::nan(""), 1}, 0.5), 1.0);  // NaN dropped
  EXPECT_TRUE(std::isnan(Percentile({}, 0.95)));
  ExpectInvalidArgument([] { Percentile({1}, 1.5); }, {"percentile"});
}

TEST(ScoreTest, SummaryOfHandMadeFrames) {
  const GroundTruth truth = StickFigure();
  const Predictions perfect = AtTruth(truth);
  Predictions swapped = perfect;
  std::swap(swapped["left_hand"], swapped["right_hand"]);
  Predictions head_on_foot = perfect;
  head_on_foot["head"] = At({0.15, 0.0, 0.25});
  Predictions missing = perfect;
  missing.erase("right_foot");
  const std::vector<FrameScore> frames = {
      ScoreFrame(truth, perfect), ScoreFrame(truth, swapped), ScoreFrame(truth, head_on_foot),
      ScoreFrame(truth, missing)};
  const ScoreSummary summary = Summarize(frames);
  EXPECT_EQ(summary.num_frames, 4);
  EXPECT_DOUBLE_EQ(summary.success_rate, 0.5);         // perfect, swapped
  EXPECT_DOUBLE_EQ(summary.side_correct_rate, 0.25);   // perfect
  ASSERT_EQ(summary.extremities.size(), 5u);
  const ExtremitySummary& head = *summary.Find("head");
  EXPECT_DOUBLE_EQ(head.correct_rate, 0.75);
  EXPECT_DOUBLE_EQ(head.side_correct_rate, 0.75);
  EXPECT_EQ(head.num_found, 4);
  const ExtremitySummary& left_hand = *summary.Find("left_hand");
  EXPECT_DOUBLE_EQ(left_hand.correct_rate, 1.0);
  EXPECT_DOUBLE_EQ(left_hand.side_correct_rate, 0.75);
  EXPECT_DOUBLE_EQ(left_hand.mean_error, 0.25);  // 0, 1, 0, 0
  EXPECT_DOUBLE_EQ(left_hand.p95_error, 1.0);    // ceil(0.95 x 4) = 4th
  EXPECT_DOUBLE_EQ(left_hand.mean_type_error, 0.0);
  const ExtremitySummary& right_foot = *summary.Find("right_foot");
  EXPECT_EQ(right_foot.num_found, 3);
  EXPECT_DOUBLE_EQ(right_foot.correct_rate, 0.75);
  EXPECT_DOUBLE_EQ(right_foot.mean_error, 0.0);
  // Pooled: 19 found points; errors 16 x 0, 1, 1 (swapped hands) and the
  // head on the foot; p95 is the ceil(0.95 x 19) = 19th, the largest.
  const double head_error = std::sqrt(0.15 * 0.15 + 1.6 * 1.6 + 0.25 * 0.25);
  EXPECT_EQ(summary.num_found, 19);
  EXPECT_DOUBLE_EQ(summary.mean_error, (2.0 + head_error) / 19.0);
  EXPECT_DOUBLE_EQ(summary.p95_error, head_error);
  EXPECT_DOUBLE_EQ(summary.mean_type_error, head_error / 19.0);
  EXPECT_DOUBLE_EQ(summary.p95_type_error, head_error);
  EXPECT_DOUBLE_EQ(head.mean_error, head_error / 4.0);

  const ScoreSummary empty = Summarize({});
  EXPECT_EQ(empty.num_frames, 0);
  EXPECT_DOUBLE_EQ(empty.success_rate, 0.0);
  EXPECT_TRUE(std::isnan(empty.mean_error));
  EXPECT_TRUE(std::isnan(empty.p95_error));
}

// ---- Reading ground truth ----

// A folder of its own for files written by one test.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name)
      : path_(fs::temp_directory_path() /
              ("poseinit_score_test_" + std::to_string(::getpid()) + "_" + name)) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code error;
    fs::remove_all(path_, error);
  }
  std::string Write(const std::string& name, const std::string& text) const {
    const std::string file = (path_ / name).string();
    std::ofstream(file) << text;
    return file;
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// The shape of `poseinit synth`'s ground_truth.json, trimmed (values made up).
const char kSynthTruth[] = R"({
  "schema_version": 1, "mesh": "subject.ply", "units": "metres",
  "height": 1.75, "extent_along_up": 1.76,
  "up": [0.0, 1.0, 0.0], "facing": [0.0, 0.0, 1.0], "left": [1.0, 0.0, 0.0],
  "extremities": {
    "head": {"tip": [0.0, 1.75, 0.04], "centre": [0.0, 1.65, 0.03], "base": [0.0, 1.45, 0.0], "base_joint": "neck"},
    "left_hand": {"tip": [0.39, 0.71, -0.17], "centre": [0.36, 0.79, -0.16], "base": [0.34, 0.88, -0.14], "base_joint": "left_wrist"},
    "right_hand": {"tip": [-0.36, 0.88, 0.48], "centre": [-0.34, 0.93, 0.41], "base": [-0.32, 0.98, 0.33], "base_joint": "right_wrist"},
    "left_foot": {"tip": [0.09, 0.17, 0.49], "centre": [0.09, 0.13, 0.37], "base": [0.09, 0.13, 0.28], "base_joint": "left_ankle"},
    "right_foot": {"tip": [-0.09, 0.005, -0.29], "centre": [-0.09, 0.11, -0.36], "base": [-0.09, 0.2, -0.39], "base_joint": "right_ankle"}
  },
  "joints": {"pelvis": [0.0, 0.94, 0.0]},
  "topology": {"vertices": 13217, "faces": 26430},
  "source": {"pose": "walking"}
})";

void ExpectSameTruth(const GroundTruth& a, const GroundTruth& b) {
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.up, b.up);
  EXPECT_EQ(a.facing, b.facing);
  EXPECT_EQ(a.left, b.left);
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.mesh, b.mesh);
  ASSERT_EQ(a.parts.size(), b.parts.size());
  for (size_t i = 0; i < a.parts.size(); ++i) {
    EXPECT_EQ(a.parts[i].name, b.parts[i].name);
    EXPECT_EQ(a.parts[i].type, b.parts[i].type);
    EXPECT_EQ(a.parts[i].base, b.parts[i].base);
    EXPECT_EQ(a.parts[i].tip, b.parts[i].tip);
    EXPECT_EQ(a.parts[i].base_joint, b.parts[i].base_joint);
  }
}

TEST(GroundTruthTest, ReadsSynthGroundTruth) {
  const GroundTruth truth = ParseGroundTruth(kSynthTruth, "/data/s1/ground_truth.json");
  EXPECT_DOUBLE_EQ(truth.height, 1.75);
  EXPECT_EQ(truth.up, Vector3d(0, 1, 0));
  EXPECT_EQ(truth.facing, Vector3d(0, 0, 1));
  EXPECT_EQ(truth.left, Vector3d(1, 0, 0));
  EXPECT_EQ(truth.mesh, "/data/s1/subject.ply");
  EXPECT_EQ(truth.source, R"({"pose":"walking"})");
  ASSERT_EQ(truth.parts.size(), 5u);
  for (size_t i = 0; i < 5; ++i) EXPECT_EQ(truth.parts[i].name, ScoredExtremities()[i]);
  const TruePart& right_hand = *truth.Find("right_hand");
  EXPECT_EQ(right_hand.type, "hand");
  EXPECT_EQ(right_hand.base, Vector3d(-0.32, 0.98, 0.33));
  EXPECT_EQ(right_hand.tip, Vector3d(-0.36, 0.88, 0.48));
  EXPECT_EQ(right_hand.base_joint, "right_wrist");
  EXPECT_EQ(truth.Find("head")->base_joint, "neck");
  EXPECT_EQ(truth.Find("torso"), nullptr);
}

TEST(GroundTruthTest, JsonRoundTripAndConverter) {
  const ScratchDir dir("roundtrip");
  const std::string in = dir.Write("ground_truth.json", kSynthTruth);
  const GroundTruth truth = ReadGroundTruth(in);
  ExpectSameTruth(ParseGroundTruth(GroundTruthToJson(truth), "elsewhere/x.json"), truth);
  ExpectSameTruth(ParseGroundTruth(GroundTruthToJson(truth, -1), "x.json"), truth);
  EXPECT_EQ(GroundTruthToJson(truth, -1).find('\n'), std::string::npos);
  const std::string out = (dir.path() / "converted.json").string();
  ExpectSameTruth(ConvertGroundTruth(in, out), truth);
  ExpectSameTruth(ReadGroundTruth(out), truth);
  ExpectInvalidArgument([&] { ConvertGroundTruth(in, (dir.path() / "no/such/dir.json").string()); },
                        {"no/such/dir.json", "cannot open"});
}

TEST(GroundTruthTest, MalformedFiles) {
  const ScratchDir dir("malformed");
  ExpectInvalidArgument([&] { ReadGroundTruth((dir.path() / "absent.json").string()); },
                        {"absent.json", "no such file"});
  ExpectInvalidArgument([&] { ReadGroundTruth(dir.path().string()); }, {"directory"});
  ExpectInvalidArgument([&] { ReadGroundTruth(dir.Write("broken.json", "{\"height\": 1.7,")); },
                        {"broken.json", "malformed JSON"});
  ExpectInvalidArgument([] { ParseGroundTruth("[1, 2]", "list.json"); },
                        {"list.json", "object"});
  ExpectInvalidArgument([] { ParseGroundTruth(R"({"height": 1.7})", "other.json"); },
                        {"other.json", "neither"});

  auto edit = [](const std::string& from, const std::string& to) {
    std::string text = kSynthTruth;
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  };
  ExpectInvalidArgument(
      [&] { ParseGroundTruth(edit(R"("height": 1.75,)", ""), "g.json"); }, {"g.json", "height", "missing"});
  ExpectInvalidArgument(
      [&] { ParseGroundTruth(edit(R"("height": 1.75)", R"("height": -1)"), "g.json"); },
      {"g.json", "height", "positive"});
  ExpectInvalidArgument(
      [&] { ParseGroundTruth(edit(R"("up": [0.0, 1.0, 0.0])", R"("up": [0.0, 1.0])"), "g.json"); },
      {"g.json", "up", "3 numbers", "2 elements"});
  ExpectInvalidArgument(
      [&] { ParseGroundTruth(edit(R"("left": [1.0, 0.0, 0.0])", R"("left": [0, 0, 0])"), "g.json"); },
      {"g.json", "left", "zero"});
  ExpectInvalidArgument(
      [&] { ParseGroundTruth(edit(R"("tip": [0.39, 0.71, -0.17])", R"("tip": [0.39, "a", -0.17])"), "g.json"); },
      {"g.json", "extremities.left_hand.tip", "3 numbers"});
  ExpectInvalidArgument(
      [&] {
        ParseGroundTruth(edit(R"("base": [-0.09, 0.2, -0.39], )", ""), "g.json");
      },
      {"g.json", "extremities.right_foot.base", "missing"});
  ExpectInvalidArgument(
      [&] { ParseGroundTruth(edit(R"("right_hand")", R"("right_paw")"), "g.json"); },
      {"g.json", "extremities.right_hand", "missing"});
}

// A glTF-style joints file (as ../shared/data's): the feet list the toe
// joint first, the head label is absent and a leaf "hat" stands in for it.
const char kGltfJoints[] = R"({
  "name": "tiny", "coordinate_system": "glTF: +Y up, metres; character faces +Z, its left is +X",
  "root_joint": "hips",
  "mesh_stats": {"bbox_min": [-0.8, -0.02, -0.1], "bbox_max": [0.8, 1.98, 0.3]},
  "labels": {
    "left_hand": {"joints": ["hand_L"], "joint_positions": [[0.6, 1.0, 0.0]], "extremity_position": [0.75, 1.0, 0.0]},
    "right_hand": {"joints": ["hand_R"], "extremity_position": [-0.75, 1.0, 0.0]},
    "left_foot": {"joints": ["toe_L", "ankle_L"], "extremity_position": [0.1, 0.0, 0.25]},
    "right_foot": {"joints": ["ankle_R", "toe_R"], "extremity_position": [-0.1, 0.0, 0.25]}
  },
  "joints": [
    {"name": "hips", "parent": "Armature", "world_position": [0.0, 1.0, 0.0]},
    {"name": "chest", "parent": "hips", "world_position": [0.0, 1.3, 0.0]},
    {"name": "hat", "parent": "chest", "world_position": [0.0, 1.9, 0.0]},
    {"name": "hand_L", "parent": "chest", "world_position": [0.6, 1.0, 0.0]},
    {"name": "hand_R", "parent": "chest", "world_position": [-0.6, 1.0, 0.0]},
    {"name": "socket_L", "parent": "Armature", "world_position": [0.7, 2.5, 0.0]},
    {"name": "ankle_L", "parent": "hips", "world_position": [0.1, 0.1, 0.0]},
    {"name": "toe_L", "parent": "ankle_L", "world_position": [0.1, 0.02, 0.15]},
    {"name": "ankle_R", "parent": "hips", "world_position": [-0.1, 0.1, 0.0]},
    {"name": "toe_R", "parent": "ankle_R", "world_position": [-0.1, 0.02, 0.15]}
  ]
})";

TEST(GroundTruthTest, ReadsGltfJointsFile) {
  const ScratchDir dir("gltf");
  dir.Write("tiny.obj", "v 0 0 0\n");
  dir.Write("other.obj", "v 0 0 0\n");
  const GroundTruth truth = ReadGroundTruth(dir.Write("tiny_joints.json", kGltfJoints));
  EXPECT_DOUBLE_EQ(truth.height, 2.0);
  EXPECT_EQ(truth.up, Vector3d(0, 1, 0));
  EXPECT_EQ(truth.facing, Vector3d(0, 0, 1));
  EXPECT_EQ(truth.left, Vector3d(1, 0, 0));
  EXPECT_EQ(truth.mesh, (dir.path() / "tiny.obj").lexically_normal().string());
  EXPECT_NE(truth.source.find("tiny from "), std::string::npos) << truth.source;
  ASSERT_EQ(truth.parts.size(), 5u);
  // Head: the highest unlabelled leaf with a joint for a parent (the
  // socket parented to the armature is no joint of the body).
  const TruePart& head = *truth.Find("head");
  EXPECT_EQ(head.tip, Vector3d(0, 1.9, 0));
  EXPECT_EQ(head.base, Vector3d(0, 1.3, 0));
  EXPECT_EQ(head.base_joint, "chest");
  EXPECT_EQ(truth.Find("left_hand")->base, Vector3d(0.6, 1.0, 0));
  EXPECT_EQ(truth.Find("left_hand")->tip, Vector3d(0.75, 1.0, 0));
  // The ankle, not the toe listed first.
  EXPECT_EQ(truth.Find("left_foot")->base_joint, "ankle_L");
  EXPECT_EQ(truth.Find("left_foot")->base, Vector3d(0.1, 0.1, 0));
  EXPECT_EQ(truth.Find("right_foot")->base_joint, "ankle_R");
  EXPECT_EQ(truth.Find("right_foot")->tip, Vector3d(-0.1, 0.0, 0.25));
  // Its own tips score perfectly.
  EXPECT_TRUE(ScoreFrame(truth, AtTruth(truth)).side_correct);

  // Without NAME.obj, and two .obj files: the mesh is unknown.
  EXPECT_EQ(ReadGroundTruth(dir.Write("renamed_joints.json", kGltfJoints)).mesh, "");
}

TEST(GroundTruthTest, MalformedJointsFiles) {
  auto edit = [](const std::string& from, const std::string& to) {
    std::string text = kGltfJoints;
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  };
  ExpectInvalidArgument(
      [&] { ParseGroundTruth(edit(R"(["hand_R"])", R"(["hand_X"])"), "j.json"); },
      {"j.json", "labels.right_hand.joints", "hand_X"});
  ExpectInvalidArgument(
      [&] { ParseGroundTruth(edit(R"("extremity_position": [-0.75, 1.0, 0.0])", R"("extremity_position": [1])"), "j.json"); },
      {"j.json", "labels.right_hand.extremity_position", "3 numbers"});
  ExpectInvalidArgument(
      [&] { ParseGroundTruth(edit(R"("left_foot")", R"("left_paw")"), "j.json"); },
      {"j.json", "labels.left_foot", "missing"});
  ExpectInvalidArgument(
      [&] { ParseGroundTruth(edit(R"("bbox_max": [0.8, 1.98, 0.3])", R"("bbox_max": [0.8, -0.02, 0.3])"), "j.json"); },
      {"j.json", "mesh_stats", "extent"});
  ExpectInvalidArgument(
      [&] { ParseGroundTruth(edit(R"("mesh_stats")", R"("stats")"), "j.json"); },
      {"j.json", "mesh_stats", "missing"});
  ExpectInvalidArgument(
      [&] { ParseGroundTruth(edit(R"("world_position": [0.0, 1.3, 0.0])", R"("position": [0.0, 1.3, 0.0])"), "j.json"); },
      {"j.json", "joints[1].world_position", "missing"});
}

// A MakeHuman-style joints file: joints by name, labels naming joints, and
// bones with heads and tails.
const char kMakeHumanJoints[] = R"({
  "up": "+Y", "front": "+Z", "left": "+X",
  "mesh_stats": {"bbox_min": [-0.5, -0.8, -0.1], "bbox_max": [0.5, 0.85, 0.3]},
  "labels": {"head": "head", "head_top_ref": "head-2", "left_hand": "l-hand", "right_hand": "r-hand",
             "left_foot": "l-ankle", "right_foot": "r-ankle"},
  "joints": {"head": [0, 0.7, 0], "head-2": [0, 0.84, 0], "l-hand": [0.43, 0.25, 0.18],
             "r-hand": [-0.43, 0.25, 0.18], "l-ankle": [0.22, -0.74, 0], "r-ankle": [-0.22, -0.74, 0]},
  "skeleton": {"bones": {
    "head": {"parent": "neck", "head": [0, 0.7, 0], "tail": [0, 0.84, 0]},
    "eye.L": {"parent": "head", "head": [0.03, 0.73, 0.12], "tail": [0.03, 0.73, 0.3]},
    "wrist.L": {"parent": "lowerarm.L", "head": [0.43, 0.25, 0.18], "tail": [0.43, 0.22, 0.2]},
    "finger1.L": {"parent": "wrist.L", "head": [0.43, 0.22, 0.2], "tail": [0.45, 0.15, 0.3]},
    "finger2.L": {"parent": "finger1.L", "head": [0.45, 0.15, 0.3], "tail": [0.48, 0.13, 0.3]},
    "wrist.R": {"parent": "lowerarm.R", "head": [-0.43, 0.25, 0.18], "tail": [-0.48, 0.13, 0.3]},
    "foot.L": {"parent": "lowerleg.L", "head": [0.22, -0.74, 0], "tail": [0.22, -0.78, 0.06]},
    "toe.L": {"parent": "foot.L", "head": [0.2, -0.8, 0.13], "tail": [0.2, -0.8, 0.19]},
    "foot.R": {"parent": "lowerleg.R", "head": [-0.22, -0.74, 0], "tail": [-0.2, -0.8, 0.19]}
  }}
})";

TEST(GroundTruthTest, ReadsMakeHumanJointsFile) {
  const GroundTruth truth = ParseGroundTruth(kMakeHumanJoints, "/nowhere/mh_joints.json");
  EXPECT_DOUBLE_EQ(truth.height, 1.65);
  EXPECT_EQ(truth.mesh, "");
  // The head top reference, not the farther eye tail.
  EXPECT_EQ(truth.Find("head")->base, Vector3d(0, 0.7, 0));
  EXPECT_EQ(truth.Find("head")->tip, Vector3d(0, 0.84, 0));
  EXPECT_EQ(truth.Find("left_hand")->base_joint, "l-hand");
  EXPECT_EQ(truth.Find("left_hand")->tip, Vector3d(0.48, 0.13, 0.3));
  EXPECT_EQ(truth.Find("right_hand")->tip, Vector3d(-0.48, 0.13, 0.3));
  EXPECT_EQ(truth.Find("left_foot")->tip, Vector3d(0.2, -0.8, 0.19));
  EXPECT_TRUE(ScoreFrame(truth, AtTruth(truth)).side_correct);

  std::string text = kMakeHumanJoints;
  text.replace(text.find(R"("r-ankle"})"), 10, R"("r-heel"})");
  ExpectInvalidArgument([&] { ParseGroundTruth(text, "mh.json"); },
                        {"mh.json", "labels.right_foot", "r-heel"});
  text = kMakeHumanJoints;
  text.replace(text.find(R"("head": [-0.22, -0.74, 0])"), 25, R"("head": [-0.3, -0.74, 0])");
  ExpectInvalidArgument([&] { ParseGroundTruth(text, "mh.json"); },
                        {"mh.json", "labels.right_foot", "no bone"});
  text = kMakeHumanJoints;
  text.replace(text.find(R"("front": "+Z")"), 13, R"("front": "Q")");
  ExpectInvalidArgument([&] { ParseGroundTruth(text, "mh.json"); }, {"mh.json", "front", "axis"});
}

// Every joints file of ../shared/data reads, is self-consistent, and goes
// through the converter unchanged.
TEST(GroundTruthTest, SharedDataJointsFilesConvert) {
  const fs::path data(POSEINIT_SHARED_DATA);
  if (!fs::is_directory(data)) {
    GTEST_SKIP() << "shared data folder " << data << " is absent; joints files not checked";
  }
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(data)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 12 && name.substr(name.size() - 12) == "_joints.json") {
      files.push_back(entry.path());
    }
  }
  if (files.empty()) GTEST_SKIP() << "no *_joints.json under " << data;
  const ScratchDir dir("shared");
  int upright = 0;
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    const GroundTruth truth = ReadGroundTruth(file.string());
    EXPECT_GT(truth.height, 0.5);
    EXPECT_LT(truth.height, 2.5);
    ASSERT_EQ(truth.parts.size(), 5u);
    EXPECT_FALSE(truth.mesh.empty());
    EXPECT_TRUE(fs::is_regular_file(truth.mesh)) << truth.mesh;
    for (const TruePart& part : truth.parts) {
      EXPECT_GT((part.tip - part.base).norm(), 0.01 * truth.height) << part.name;
      EXPECT_FALSE(part.base_joint.empty()) << part.name;
    }
    // Points at the true tips and bases are right.
    EXPECT_TRUE(ScoreFrame(truth, AtTruth(truth)).side_correct);
    EXPECT_TRUE(ScoreFrame(truth, AtTruth(truth, true)).side_correct);
    const std::string out = (dir.path() / (file.stem().string() + "_truth.json")).string();
    ConvertGroundTruth(file.string(), out);
    ExpectSameTruth(ReadGroundTruth(out), truth);
    // Of an upright subject (the head's tip in the top quarter of the
    // height, both feet's in the bottom quarter): left is left, and the head
    // is on top. Other poses of the corpus (a floor split with the hands
    // overhead, a high kick, crossed legs in the air) hold neither.
    const auto height_of = [&](const std::string& name) {
      return truth.Find(name)->tip.dot(truth.up) / truth.height;
    };
    if (height_of("head") < 0.75 || height_of("left_foot") > 0.25 ||
        height_of("right_foot") > 0.25) {
      continue;
    }
    ++upright;
    for (const std::string type : {"hand", "foot"}) {
      const Vector3d left = truth.Find("left_" + type)->tip;
      const Vector3d right = truth.Find("right_" + type)->tip;
      EXPECT_GT((left - right).dot(truth.left), 0.0) << type;
    }
    for (const TruePart& part : truth.parts) {
      if (part.name != "head") {
        EXPECT_GT(truth.Find("head")->tip.dot(truth.up), part.tip.dot(truth.up)) << part.name;
      }
    }
  }
  // The 8 upright rest and walking meshes at least.
  EXPECT_GE(upright, std::min<int>(8, static_cast<int>(files.size())));
}

}  // namespace
}  // namespace poseinit

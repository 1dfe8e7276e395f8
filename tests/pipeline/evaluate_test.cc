// Copyright poseinit authors. The evaluation harness: its grid, its checks,
// the failure classifier on hand-made frames, and tiny evaluations whose
// report agrees with ScoreFrame and parses.
#include "poseinit/pipeline/evaluate.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "poseinit/visualhull/mesh_io.h"
#include "stick_figure.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector3d;

// A fresh folder under the temporary folder, removed at the end.
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(fs::temp_directory_path() /
              ("poseinit_evaluate_test_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code error;
    fs::remove_all(path_, error);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

template <typename Call>
void ExpectInvalidArgument(Call call, const std::string& part) {
  try {
    call();
    ADD_FAILURE() << "no exception; expected one mentioning " << part;
  } catch (const std::invalid_argument& error) {
    const std::string what = error.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_NE(what.find(part), std::string::npos) << "'" << part << "' not in: " << what;
  }
}

// Splits CSV text (RFC 4180: quoted fields with doubled quotes) into rows.
std::vector<std::vector<std::string>> ParseCsv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string field;
  bool quoted = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      row.push_back(field);
      field.clear();
    } else if (c == '\n') {
      row.push_back(field);
      field.clear();
      rows.push_back(row);
      row.clear();
    } else {
      field += c;
    }
  }
  EXPECT_FALSE(quoted) << "unterminated quote";
  EXPECT_TRUE(field.empty() && row.empty()) << "last row without a newline";
  return rows;
}

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

using testing_util::StickFigure;

std::map<std::string, PredictedPoint> Perfect() {
  return {{"head", {true, {0, 1.9, 0}}},
          {"left_hand", {true, {0.5, 0.85, 0}}},
          {"right_hand", {true, {-0.5, 0.85, 0}}},
          {"left_foot", {true, {0.15, 0.05, 0.2}}},
          {"right_foot", {true, {-0.15, 0.05, 0.2}}}};
}

FrameFacts Facts(const std::map<std::string, PredictedPoint>& predictions, double ratio,
                 int leaves) {
  FrameFacts facts;
  facts.score = ScoreFrame(StickFigure(), predictions);
  facts.hull_volume_ratio = ratio;
  facts.num_leaves = leaves;
  return facts;
}

TEST(EvaluateTest, NoiseLevels) {
  EXPECT_EQ(NoiseLevelNames(), (std::vector<std::string>{"none", "mild", "strong"}));
  EXPECT_TRUE(NoiseLevel("none", 3).IsNoiseFree());
  for (const std::string level : {"mild", "strong"}) {
    const SilhouetteNoiseOptions noise = NoiseLevel(level, 3);
    EXPECT_FALSE(noise.IsNoiseFree()) << level;
    EXPECT_TRUE(noise.Check()) << level;
    EXPECT_EQ(noise.seed, 3u);
  }
  EXPECT_GT(NoiseLevel("strong", 0).salt_pepper, NoiseLevel("mild", 0).salt_pepper);
  ExpectInvalidArgument([] { NoiseLevel("loud", 0); }, "loud");
}

TEST(EvaluateTest, GridIsTheCrossProductViewsOutermost) {
  EvaluateOptions options;
  EXPECT_EQ(options.Conditions().size(), 1u);  // the default run: one condition
  EXPECT_EQ(options.Conditions().front().Name(), "v8_none_r128_rooted-unrooted_abs_on");
  options.views = {4, 8};
  options.noise = {"none", "mild"};
  options.costs = {CostFunction::kAbs, CostFunction::kSquared};
  options.cleanup = {true, false};
  const std::vector<EvaluationCondition> conditions = options.Conditions();
  ASSERT_EQ(conditions.size(), 16u);
  EXPECT_EQ(conditions[0].views, 4);
  EXPECT_EQ(conditions[7].views, 4);
  EXPECT_EQ(conditions[8].views, 8);
  EXPECT_FALSE(conditions[1].cleanup);  // the last list varies fastest
  std::set<std::string> names;
  for (const EvaluationCondition& c : conditions) names.insert(c.Name());
  EXPECT_EQ(names.size(), conditions.size());

  const LabelOptions applied = conditions[1].Apply(LabelOptions());
  EXPECT_EQ(applied.tree.spur_radius_factor, 0.0);
  EXPECT_EQ(applied.tree.merge_radius_factor, 0.0);
  EXPECT_GT(conditions[0].Apply(LabelOptions()).tree.spur_radius_factor, 0.0);

  options.meshes_dir = "/somewhere";
  ASSERT_EQ(options.Conditions().size(), 4u);  // views and noise do not apply
  EXPECT_EQ(options.Conditions().front().Name(), "mesh_rooted-unrooted_abs_on");
}

TEST(EvaluateTest, OptionsCheckNamesTheOption) {
  const auto expect = [](const std::function<void(EvaluateOptions*)>& change,
                         const std::string& part) {
    EvaluateOptions options;
    change(&options);
    std::string why;
    EXPECT_FALSE(options.Check(&why)) << part;
    EXPECT_NE(why.find(part), std::string::npos) << why;
    ExpectInvalidArgument([&] { RunEvaluation(options, ""); }, part);
  };
  EXPECT_TRUE(EvaluateOptions().Check());
  expect([](EvaluateOptions* o) { o->num_subjects = 0; }, "--subjects");
  expect([](EvaluateOptions* o) { o->views = {1}; }, "--views");
  expect([](EvaluateOptions* o) { o->views = {}; }, "--views");
  expect([](EvaluateOptions* o) { o->views = {8, 8}; }, "--views");
  expect([](EvaluateOptions* o) {
    o->views = {4, 8};
    o->label.hull.max_misses = 4;
  }, "--max-misses");
  expect([](EvaluateOptions* o) { o->noise = {"loud"}; }, "--noise");
  expect([](EvaluateOptions* o) { o->resolutions = {2}; }, "--resolution");
  expect([](EvaluateOptions* o) { o->modes = {}; }, "--modes");
  expect([](EvaluateOptions* o) { o->costs = {CostFunction::kAbs, CostFunction::kAbs}; },
         "--costs");
  expect([](EvaluateOptions* o) { o->cleanup = {}; }, "--cleanup");
  expect([](EvaluateOptions* o) { o->num_threads = -1; }, "--threads");
  expect([](EvaluateOptions* o) { o->tolerance_fraction = 0; }, "--tolerance");
  expect([](EvaluateOptions* o) { o->gallery_size = -1; }, "--gallery");
  expect([](EvaluateOptions* o) {
    o->rule.min_hull_ratio = 2;
    o->rule.max_hull_ratio = 1;
  }, "--hull-ratio");
  expect([](EvaluateOptions* o) { o->label.num_threads = -1; }, "label options");
}

TEST(EvaluateTest, ClassifierOnHandMadeFrames) {
  const FailureRule rule;
  // Right, whatever the hull and tree look like.
  EXPECT_EQ(ClassifyFailure(Facts(Perfect(), 1.3, 5), rule), FailureClass::kNone);
  EXPECT_EQ(ClassifyFailure(Facts(Perfect(), 3.0, 4), rule), FailureClass::kNone);

  auto head_on_foot = Perfect();
  head_on_foot["head"].position = {0.15, 0.05, 0.1};
  EXPECT_EQ(ClassifyFailure(Facts(head_on_foot, 1.3, 5), rule), FailureClass::kAlignment);
  EXPECT_EQ(ClassifyFailure(Facts(head_on_foot, 1.3, 4), rule), FailureClass::kSkeleton);
  EXPECT_EQ(ClassifyFailure(Facts(head_on_foot, 1.3, 6), rule), FailureClass::kSkeleton);
  EXPECT_EQ(ClassifyFailure(Facts(head_on_foot, 3.0, 4), rule), FailureClass::kHull);
  EXPECT_EQ(ClassifyFailure(Facts(head_on_foot, 0.5, 5), rule), FailureClass::kHull);
  // Extra handles in the hull are reported, not blamed.
  FrameFacts tunnel = Facts(head_on_foot, 1.3, 7);
  tunnel.hull_genus = 2;
  tunnel.true_genus = 1;
  EXPECT_EQ(ClassifyFailure(tunnel, rule), FailureClass::kSkeleton);
  // Five leaves, but none at the head (absorbed into the torso; a spur
  // elsewhere): the skeleton.
  FrameFacts headless = Facts(head_on_foot, 1.3, 5);
  headless.parts_without_leaf = {"head"};
  EXPECT_EQ(ClassifyFailure(headless, rule), FailureClass::kSkeleton);
  // Unknown ratio or leaves do not blame their stage.
  EXPECT_EQ(ClassifyFailure(Facts(head_on_foot, std::nan(""), -1), rule),
            FailureClass::kAlignment);

  auto swapped = Perfect();
  std::swap(swapped["left_hand"], swapped["right_hand"]);
  EXPECT_EQ(ClassifyFailure(Facts(swapped, 1.3, 5), rule), FailureClass::kSide);
  // Only the sides wrong: side, even with a fat hull or a spurious leaf.
  EXPECT_EQ(ClassifyFailure(Facts(swapped, 2.5, 5), rule), FailureClass::kSide);
  EXPECT_EQ(ClassifyFailure(Facts(swapped, 1.3, 6), rule), FailureClass::kSide);

  auto missing = Perfect();
  missing["left_foot"].found = false;
  EXPECT_EQ(ClassifyFailure(Facts(missing, 1.3, 5), rule), FailureClass::kAlignment);

  // The pipeline threw: its stage, before anything else.
  FrameFacts thrown = Facts({}, std::nan(""), -1);
  thrown.error_stage = "hull";
  EXPECT_EQ(ClassifyFailure(thrown, rule), FailureClass::kHull);
  thrown.error_stage = "skeleton";
  EXPECT_EQ(ClassifyFailure(thrown, rule), FailureClass::kSkeleton);

  FailureRule loose;
  loose.max_hull_ratio = 4.0;
  EXPECT_EQ(ClassifyFailure(Facts(head_on_foot, 3.0, 5), loose), FailureClass::kAlignment);
  EXPECT_EQ(ToString(FailureClass::kSkeleton), "skeleton");
  EXPECT_EQ(FailureClasses().size(), 4u);
}

TEST(EvaluateTest, MeshGenus) {
  const SyntheticHuman standing = MakeSyntheticHuman(NamedPose("standing"), BodyShape());
  EXPECT_EQ(MeshGenus(standing.mesh), 0);
  const SyntheticHuman hips = MakeSyntheticHuman(NamedPose("hands_on_hips"), BodyShape());
  EXPECT_EQ(MeshGenus(hips.mesh), 2);  // two hands touching: two handles
  TriangleMesh open = standing.mesh;
  open.faces.conservativeResize(open.faces.rows() - 1, 3);
  EXPECT_EQ(MeshGenus(open), -1);
}

TEST(EvaluateTest, CountLeaves) {
  WeightedTree star;
  for (int i = 0; i < 6; ++i) star.AddVertex(i);
  for (int i = 1; i < 6; ++i) star.AddEdge(0, i, 1.0);
  EXPECT_EQ(CountLeaves(star), 5);
  star.AddVertex(6);
  star.AddEdge(5, 6, 1.0);  // a chain: 5 is no longer a leaf, 6 is
  EXPECT_EQ(CountLeaves(star), 5);
  WeightedTree single;
  single.AddVertex(0);
  EXPECT_EQ(CountLeaves(single), 0);
}

TEST(EvaluateTest, PartsWithoutLeaf) {
  // The stick figure's skeleton with its head branch missing: a spur at the
  // crotch instead.
  WeightedTree tree;
  tree.AddVertex(0, "", std::array<double, 3>{0, 1.4, 0});    // chest
  tree.AddVertex(1, "", std::array<double, 3>{0, 0.5, 0});    // crotch
  tree.AddVertex(2, "", std::array<double, 3>{0.5, 0.8, 0});  // hands
  tree.AddVertex(3, "", std::array<double, 3>{-0.5, 0.8, 0});
  tree.AddVertex(4, "", std::array<double, 3>{0.15, 0.0, 0.2});  // feet
  tree.AddVertex(5, "", std::array<double, 3>{-0.15, 0.0, 0.2});
  tree.AddVertex(6, "", std::array<double, 3>{0.0, 0.4, 0.1});  // spur
  tree.AddEdge(0, 1, 0.9);
  tree.AddEdge(0, 2, 0.8);
  tree.AddEdge(0, 3, 0.8);
  tree.AddEdge(1, 4, 0.5);
  tree.AddEdge(1, 5, 0.5);
  tree.AddEdge(1, 6, 0.1);
  EXPECT_EQ(CountLeaves(tree), 5);
  EXPECT_EQ(PartsWithoutLeaf(StickFigure(), tree, 0.2), (std::vector<std::string>{"head"}));
  tree.AddVertex(7, "", std::array<double, 3>{0.0, 1.9, 0});
  tree.AddEdge(0, 7, 0.5);
  EXPECT_TRUE(PartsWithoutLeaf(StickFigure(), tree, 0.2).empty());
}

TEST(EvaluateTest, SubjectShapesAndTruth) {
  const SubjectShape fixed = ShapeOfSubject(5, false);
  EXPECT_EQ(fixed.kind, "default");
  EXPECT_DOUBLE_EQ(fixed.height, 1.75);
  const SubjectShape a = ShapeOfSubject(5, true);
  const SubjectShape b = ShapeOfSubject(5, true);
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.shape.thigh, b.shape.thigh);
  EXPECT_TRUE(a.shape.Check());
  std::set<std::string> kinds;
  for (uint32_t seed = 1; seed <= 60; ++seed) kinds.insert(ShapeOfSubject(seed, true).kind);
  EXPECT_GE(kinds.size(), 3u);
}

// Three generated subjects, one condition, low resolution: the frames agree
// with ScoreFrame on their own predictions and against regenerated truth,
// the CSV has a row per frame and parses, the report files are written.
TEST(EvaluateTest, TinyEvaluation) {
  TempDir dir("tiny");
  EvaluateOptions options;
  options.num_subjects = 3;
  options.seed = 11;
  options.resolutions = {96};
  options.num_threads = 2;
  options.gallery_size = 2;
  int calls = 0;
  int last_done = 0;
  const EvaluationReport report =
      RunEvaluation(options, dir.path().string(), [&](int done, int total, int) {
        ++calls;
        EXPECT_EQ(total, 3);
        EXPECT_GT(done, last_done);
        last_done = done;
      });
  EXPECT_EQ(calls, 3);
  ASSERT_EQ(report.frames.size(), 3u);
  ASSERT_EQ(report.conditions.size(), 1u);
  EXPECT_TRUE(report.skipped.empty());
  int successes = 0;
  int sides = 0;
  for (size_t i = 0; i < report.frames.size(); ++i) {
    const EvaluationFrame& frame = report.frames[i];
    EXPECT_EQ(frame.subject_index, static_cast<int>(i));
    EXPECT_EQ(frame.seed, 11u + i);
    // The truth, rebuilt from the seed alone.
    const SubjectShape shape = ShapeOfSubject(frame.seed, true);
    SyntheticHumanOptions human_options;
    human_options.height = shape.height;
    const GroundTruth truth = TruthOfSubject(
        MakeSyntheticHuman(RandomPose(frame.seed, shape.shape), shape.shape, human_options));
    const FrameScore rescored = ScoreFrame(truth, frame.predictions);
    EXPECT_EQ(rescored.success, frame.facts.score.success) << frame.subject;
    EXPECT_EQ(rescored.side_correct, frame.facts.score.side_correct) << frame.subject;
    EXPECT_EQ(rescored.num_correct, frame.facts.score.num_correct) << frame.subject;
    EXPECT_EQ(frame.failure, ClassifyFailure(frame.facts, options.rule));
    EXPECT_EQ(frame.kind, shape.kind);
    if (frame.labelled) {
      EXPECT_GT(frame.tree_vertices, 0);
      EXPECT_GT(frame.facts.hull_volume_ratio, 0.8);  // a visual hull holds the subject
      EXPECT_FALSE(frame.timings_ms.empty());
      EXPECT_GE(frame.facts.true_genus, 0);  // generated subjects are closed, one piece
      EXPECT_GE(frame.facts.hull_genus, 0);
    }
    successes += frame.facts.score.success;
    sides += frame.facts.score.side_correct;
  }
  const std::vector<ConditionSummary> summaries = SummarizeConditions(report);
  ASSERT_EQ(summaries.size(), 1u);
  EXPECT_EQ(summaries[0].num_frames, 3);
  EXPECT_EQ(summaries[0].num_success, successes);
  EXPECT_EQ(summaries[0].num_side_correct, sides);
  EXPECT_DOUBLE_EQ(summaries[0].scores.success_rate, successes / 3.0);
  int failures = 0;
  for (const auto& [failure, count] : summaries[0].failures) failures += count;
  EXPECT_EQ(failures, 3 - sides);
  // Poor fits: the labelled frames above the bound, with those not
  // side-correct among them.
  {
    EvaluationReport flagged = report;
    for (EvaluationFrame& frame : flagged.frames) frame.relative_cost = 0.1;
    flagged.frames[0].labelled = true;
    flagged.frames[0].relative_cost = kPoorFitRelativeCost + 0.1;
    flagged.frames[0].facts.score.side_correct = false;
    flagged.frames[1].labelled = true;
    flagged.frames[1].relative_cost = kPoorFitRelativeCost + 0.2;
    flagged.frames[1].facts.score.side_correct = true;
    flagged.frames[2].labelled = false;  // not labelled: not counted
    flagged.frames[2].relative_cost = kPoorFitRelativeCost + 0.3;
    const ConditionSummary summary = SummarizeConditions(flagged)[0];
    EXPECT_EQ(summary.num_poor_fit, 2);
    EXPECT_EQ(summary.num_poor_fit_failed, 1);
    // Feet at ground contacts: the labelled frames with such leaves.
    EXPECT_EQ(summary.num_grounded, 0);
    flagged.frames[0].contact_leaves = 2;
    flagged.frames[1].contact_leaves = 2;
    flagged.frames[2].contact_leaves = 2;  // not labelled: not counted
    const ConditionSummary grounded = SummarizeConditions(flagged)[0];
    EXPECT_EQ(grounded.num_grounded, 2);
    EXPECT_EQ(grounded.num_grounded_failed, 1);
    const std::vector<std::vector<std::string>> rows = ParseCsv(EvaluationCsv(flagged));
    const auto at = std::find(rows[0].begin(), rows[0].end(), "contact_leaves");
    ASSERT_NE(at, rows[0].end());
    EXPECT_EQ(rows[1][at - rows[0].begin()], "2");
    EXPECT_NE(EvaluationMarkdown(flagged).find("feet at ground contacts (of them failed) |"),
              std::string::npos);
  }

  // The CSV: a header and one row per frame, every row as wide as it.
  const std::vector<std::vector<std::string>> rows = ParseCsv(EvaluationCsv(report));
  ASSERT_EQ(rows.size(), 4u);
  const std::vector<std::string>& header = rows[0];
  std::map<std::string, size_t> column;
  for (size_t i = 0; i < header.size(); ++i) column[header[i]] = i;
  for (const std::string name :
       {"seed", "condition", "views", "noise", "success", "side_correct", "failure",
        "hull_volume_ratio", "leaves", "parts_without_leaf", "head_correct", "right_foot_type_error", "skeleton_ms",
        "total_ms", "error"}) {
    EXPECT_TRUE(column.count(name)) << name;
  }
  int csv_successes = 0;
  for (size_t r = 1; r < rows.size(); ++r) {
    ASSERT_EQ(rows[r].size(), header.size()) << "row " << r;
    EXPECT_EQ(rows[r][column["seed"]], std::to_string(11 + r - 1));
    EXPECT_EQ(rows[r][column["views"]], "8");
    EXPECT_EQ(rows[r][column["condition"]], "v8_none_r96_rooted-unrooted_abs_on");
    EXPECT_EQ(rows[r][column["failure"]], ToString(report.frames[r - 1].failure));
    csv_successes += std::stoi(rows[r][column["success"]]);
    if (report.frames[r - 1].labelled) {
      EXPECT_GT(std::stod(rows[r][column["total_ms"]]), 0.0);
      // The label pipeline's hull: at the voxels' faces, or padded.
      const double offset = std::stod(rows[r][column["hull_surface_offset"]]);
      EXPECT_TRUE(offset == 0.5 || offset == 1.0) << offset;
    }
  }
  EXPECT_EQ(csv_successes, successes);

  const std::vector<std::string> written = WriteEvaluationReport(report, dir.path().string());
  for (const std::string name : {"report.md", "report.csv", "report.json",
                                 "success_vs_views.png", "success_vs_noise.png",
                                 "stage_times.png"}) {
    EXPECT_TRUE(fs::is_regular_file(dir.path() / name)) << name;
    EXPECT_GT(fs::file_size(dir.path() / name), 100u) << name;
  }
  EXPECT_EQ(ReadAll(dir.path() / "report.csv"), EvaluationCsv(report));
  const std::string md = ReadAll(dir.path() / "report.md");
  EXPECT_NE(md.find("## Failures by stage"), std::string::npos);
  EXPECT_NE(md.find("8 views, noise none"), std::string::npos);
  EXPECT_NE(md.find("flagged poor fit"), std::string::npos);
  EXPECT_NE(md.find("of the silhouettes uncovered ("), std::string::npos);
}

// A tolerance no labelling meets: every frame fails, so the worst are
// written with their contact sheets and the gallery is drawn.
TEST(EvaluateTest, GalleryOfFailures) {
  TempDir dir("gallery");
  EvaluateOptions options;
  options.num_subjects = 1;
  options.seed = 3;
  options.views = {6};
  options.resolutions = {64};
  options.tolerance_fraction = 1e-4;
  options.gallery_size = 3;
  const EvaluationReport report = RunEvaluation(options, dir.path().string());
  ASSERT_EQ(report.frames.size(), 1u);
  EXPECT_FALSE(report.frames[0].facts.score.success);
  EXPECT_NE(report.frames[0].failure, FailureClass::kNone);
  ASSERT_EQ(report.gallery.size(), 1u);
  const fs::path folder = report.frames[0].output_dir;
  EXPECT_EQ(folder.filename().string(), "3_v6_none_r64_rooted-unrooted_abs_on");
  EXPECT_TRUE(fs::is_regular_file(folder / "contact_sheet.png"));
  WriteEvaluationReport(report, dir.path().string());
  EXPECT_TRUE(fs::is_regular_file(dir.path() / "gallery.png"));
  EXPECT_NE(ReadAll(dir.path() / "report.md").find("## Worst failures"), std::string::npos);
}

// Meshes with ground-truth files: found in both layouts, labelled through
// LabelMesh and scored.
TEST(EvaluateTest, MeshFolder) {
  TempDir dir("meshes");
  ExpectInvalidArgument([&] { FindGroundTruthMeshes(dir.path().string()); }, "no ground-truth");
  ExpectInvalidArgument([&] { FindGroundTruthMeshes((dir.path() / "nope").string()); },
                        "not a folder");
  const SyntheticHuman human = MakeSyntheticHuman(NamedPose("standing"), BodyShape());
  GroundTruth truth = TruthOfSubject(human);
  truth.source = "standing";
  // NAME.ground_truth.json beside NAME.ply.
  WriteMesh((dir.path() / "standing.ply").string(), human.mesh);
  std::ofstream(dir.path() / "standing.ground_truth.json") << GroundTruthToJson(truth);
  // ground_truth.json beside the folder's only mesh.
  fs::create_directories(dir.path() / "sub");
  WriteMesh((dir.path() / "sub" / "body.ply").string(), human.mesh);
  std::ofstream(dir.path() / "sub" / "ground_truth.json") << GroundTruthToJson(truth);
  const std::vector<TruthMesh> meshes = FindGroundTruthMeshes(dir.path().string());
  ASSERT_EQ(meshes.size(), 2u);
  EXPECT_EQ(meshes[0].name, "standing");
  EXPECT_EQ(fs::path(meshes[0].mesh_path).filename(), "standing.ply");
  EXPECT_EQ(meshes[1].name, "sub");
  EXPECT_EQ(fs::path(meshes[1].mesh_path).filename(), "body.ply");

  fs::remove(dir.path() / "sub" / "body.ply");
  ExpectInvalidArgument([&] { FindGroundTruthMeshes(dir.path().string()); }, "no mesh found");
  fs::remove_all(dir.path() / "sub");

  EvaluateOptions options;
  options.meshes_dir = dir.path().string();
  options.gallery_size = 0;
  const EvaluationReport report = RunEvaluation(options, "");
  ASSERT_EQ(report.frames.size(), 1u);
  const EvaluationFrame& frame = report.frames[0];
  EXPECT_EQ(frame.subject, "standing");
  EXPECT_TRUE(frame.labelled) << frame.error;
  EXPECT_TRUE(frame.facts.score.success);
  EXPECT_TRUE(frame.facts.score.side_correct);
  EXPECT_EQ(frame.facts.num_leaves, 5);
  EXPECT_TRUE(frame.facts.parts_without_leaf.empty());
  EXPECT_NEAR(frame.facts.hull_volume_ratio, 1.0, 0.2);  // the re-extracted mesh
  const std::vector<std::vector<std::string>> rows = ParseCsv(EvaluationCsv(report));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].size(), rows[1].size());
}


// ---------------------------------------------------------------------------
// Orientations.

// The rotation's action on the axes, from the orientations' definitions in
// the issue (not from the matrices under test).
TEST(EvaluateOrientationTest, EightProperRotationsAsNamed) {
  std::vector<std::string> names;
  for (const SubjectOrientation& o : SubjectOrientations()) {
    names.push_back(o.name);
    const Eigen::Matrix3d& r = o.rotation;
    EXPECT_TRUE((r.transpose() * r).isIdentity(1e-12)) << o.name;
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12) << o.name;
    EXPECT_FALSE(o.description.empty()) << o.name;
    EXPECT_EQ(&FindOrientation(o.name), &o);
  }
  EXPECT_EQ(names, (std::vector<std::string>{"given", "zup", "upside-down", "yaw90", "yaw180",
                                             "yaw270", "tilt30", "lying"}));
  EXPECT_EQ(OrientationNames(), "given,zup,upside-down,yaw90,yaw180,yaw270,tilt30,lying");
  const Vector3d x = Vector3d::UnitX(), y = Vector3d::UnitY(), z = Vector3d::UnitZ();
  const auto r = [](const std::string& name) { return FindOrientation(name).rotation; };
  EXPECT_TRUE(r("given").isIdentity(0));
  // Blender's default export: the mesh's +Y becomes +Z.
  EXPECT_TRUE((r("zup") * y).isApprox(z, 1e-12));
  EXPECT_NEAR((r("upside-down") * y).dot(y), -1.0, 1e-12);
  for (const auto& [name, facing] : std::vector<std::pair<std::string, Vector3d>>{
           {"yaw90", x}, {"yaw180", -z}, {"yaw270", -x}}) {
    EXPECT_TRUE((r(name) * y).isApprox(y, 1e-12)) << name << ": turned about up";
    EXPECT_TRUE((r(name) * z).isApprox(facing, 1e-12)) << name;
  }
  // Tilted 30 degrees about a horizontal axis: up 30 degrees off +Y.
  const Vector3d tilted = r("tilt30") * y;
  EXPECT_NEAR(std::acos(tilted.dot(y)) * 180 / M_PI, 30.0, 1e-9);
  EXPECT_NEAR((r("tilt30") * x - x).norm(), 0.0, 1e-12) << "about the left-right axis";
  // Lying on its back: up horizontal, the face towards the sky.
  EXPECT_NEAR((r("lying") * y).dot(y), 0.0, 1e-12);
  EXPECT_TRUE((r("lying") * z).isApprox(y, 1e-12));

  ExpectInvalidArgument([] { FindOrientation("sideways"); },
                        "--orientations: unknown orientation 'sideways' (given, zup,");
}

// A generated subject's mesh and truth turn together: the head stays at the
// mesh's top as given and goes to its bottom upside-down; every distance
// between a truth point and a mesh vertex is kept; the frame stays
// right-handed; scoring turned labels against the turned truth is scoring
// the originals.
TEST(EvaluateOrientationTest, MeshAndTruthTurnTogether) {
  const SyntheticHuman human = MakeSyntheticHuman(NamedPose("standing"), BodyShape());
  const GroundTruth truth = TruthOfSubject(human);
  const TriangleMesh& mesh = human.mesh;
  const Vector3d y = Vector3d::UnitY();
  const auto extent = [](const TriangleMesh& m, const Vector3d& axis) {
    double lo = 1e300, hi = -1e300;
    for (Eigen::Index i = 0; i < m.vertices.rows(); ++i) {
      const double h = m.vertices.row(i).dot(axis);
      lo = std::min(lo, h);
      hi = std::max(hi, h);
    }
    return std::make_pair(lo, hi);
  };
  {
    const OrientedSubject given = OrientSubject(mesh, truth, "given");
    EXPECT_TRUE(given.mesh.vertices == mesh.vertices);  // bit for bit
    const auto [lo, hi] = extent(given.mesh, y);
    EXPECT_NEAR(given.truth.Find("head")->tip.dot(y), hi, 0.03 * truth.height) << "at the top";
  }
  {
    const OrientedSubject down = OrientSubject(mesh, truth, "upside-down");
    const auto [lo, hi] = extent(down.mesh, y);
    const Vector3d tip = down.truth.Find("head")->tip;
    EXPECT_NEAR(tip.dot(y), lo, 0.03 * truth.height) << "at the bottom";
    for (const std::string foot : {"left_foot", "right_foot"}) {
      EXPECT_GT(down.truth.Find(foot)->base.dot(y), lo + 0.8 * (hi - lo)) << foot << " on top";
    }
    EXPECT_NEAR(down.truth.up.dot(y), -1.0, 1e-12);
  }
  // Z-up: the head at the largest z; lying: at the least z, the face up.
  {
    const OrientedSubject zup = OrientSubject(mesh, truth, "zup");
    EXPECT_NEAR(zup.truth.Find("head")->tip.z(), extent(zup.mesh, Vector3d::UnitZ()).second,
                0.03 * truth.height);
    const OrientedSubject lying = OrientSubject(mesh, truth, "lying");
    EXPECT_NEAR(lying.truth.Find("head")->tip.z(), extent(lying.mesh, Vector3d::UnitZ()).first,
                0.03 * truth.height);
    EXPECT_NEAR(lying.truth.facing.dot(y), 1.0, 1e-12);
  }
  // Perturbed "labels": each tip moved 3 cm along x, with the hands
  // exchanged, so that the score has errors and a side failure to keep.
  std::map<std::string, PredictedPoint> labels;
  for (const TruePart& part : truth.parts) {
    std::string name = part.name;
    if (name == "left_hand") name = "right_hand";
    else if (name == "right_hand") name = "left_hand";
    labels[name] = {true, part.tip + Vector3d(0.03, 0, 0)};
  }
  const FrameScore original = ScoreFrame(truth, labels);
  ASSERT_TRUE(original.success);
  ASSERT_FALSE(original.side_correct);
  const std::vector<int> sample = {0, 7, mesh.NumVertices() / 2, mesh.NumVertices() - 1};
  for (const SubjectOrientation& o : SubjectOrientations()) {
    const OrientedSubject turned = OrientSubject(mesh, truth, o.name);
    ASSERT_EQ(turned.mesh.NumVertices(), mesh.NumVertices()) << o.name;
    EXPECT_TRUE(turned.mesh.faces == mesh.faces) << o.name;
    EXPECT_EQ(turned.truth.height, truth.height) << o.name;
    EXPECT_NEAR(turned.rotation.determinant(), 1.0, 1e-12) << o.name;
    // A right-handed frame stays right-handed: left = up x facing.
    EXPECT_TRUE(turned.truth.left.isApprox(turned.truth.up.cross(turned.truth.facing), 1e-9))
        << o.name;
    // Rigid: truth points keep their distances to the mesh's vertices.
    for (size_t p = 0; p < truth.parts.size(); ++p) {
      for (const int v : sample) {
        const Vector3d a = mesh.vertices.row(v).transpose();
        const Vector3d b = turned.mesh.vertices.row(v).transpose();
        EXPECT_NEAR((turned.truth.parts[p].tip - b).norm(), (truth.parts[p].tip - a).norm(),
                    1e-9)
            << o.name << " " << truth.parts[p].name;
        EXPECT_NEAR((turned.truth.parts[p].base - b).norm(), (truth.parts[p].base - a).norm(),
                    1e-9)
            << o.name << " " << truth.parts[p].name;
      }
    }
    // The up of the truth points from the feet to the head as before.
    const Vector3d feet = 0.5 * (turned.truth.Find("left_foot")->tip +
                                 turned.truth.Find("right_foot")->tip);
    EXPECT_GT((turned.truth.Find("head")->tip - feet).normalized().dot(turned.truth.up), 0.9)
        << o.name;
    // The same score for the labels turned as the mesh was.
    std::map<std::string, PredictedPoint> moved;
    for (const auto& [name, point] : labels) {
      moved[name] = {true, turned.centre + turned.rotation * (point.position - turned.centre)};
    }
    const FrameScore score = ScoreFrame(turned.truth, moved);
    EXPECT_EQ(score.success, original.success) << o.name;
    EXPECT_EQ(score.side_correct, original.side_correct) << o.name;
    for (size_t e = 0; e < score.extremities.size(); ++e) {
      EXPECT_NEAR(score.extremities[e].error, original.extremities[e].error, 1e-9) << o.name;
      EXPECT_EQ(score.extremities[e].nearest_part, original.extremities[e].nearest_part);
    }
  }
  TriangleMesh empty;
  ExpectInvalidArgument([&] { OrientSubject(empty, truth, "zup"); }, "empty mesh");
  ExpectInvalidArgument([&] { OrientSubject(mesh, truth, "twisted"); }, "'twisted'");
}

// A subject in another frame (Z up, facing -Y, as Blender has it) is
// turned in its own frame: upside-down puts its head down along its up,
// lying puts its face towards its up.
TEST(EvaluateOrientationTest, RotationInTheSubjectsOwnFrame) {
  GroundTruth truth = StickFigure();
  truth.up = Vector3d::UnitZ();
  truth.facing = -Vector3d::UnitY();
  truth.left = truth.up.cross(truth.facing);
  EXPECT_TRUE(OrientationRotation("given", truth).isIdentity(1e-12));
  for (const SubjectOrientation& o : SubjectOrientations()) {
    const Eigen::Matrix3d r = OrientationRotation(o.name, truth);
    EXPECT_TRUE((r.transpose() * r).isIdentity(1e-12)) << o.name;
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12) << o.name;
  }
  EXPECT_NEAR((OrientationRotation("upside-down", truth) * truth.up).dot(truth.up), -1, 1e-12);
  EXPECT_TRUE((OrientationRotation("lying", truth) * truth.facing).isApprox(truth.up, 1e-12));
  EXPECT_TRUE((OrientationRotation("yaw90", truth) * truth.up).isApprox(truth.up, 1e-12));
  EXPECT_TRUE(
      (OrientationRotation("yaw90", truth) * truth.facing).isApprox(truth.left, 1e-12));
  // The shared data's frame: the rotations as listed.
  EXPECT_TRUE(OrientationRotation("tilt30", StickFigure())
                  .isApprox(FindOrientation("tilt30").rotation, 1e-15));
  GroundTruth bad = truth;
  bad.facing = truth.up;
  ExpectInvalidArgument([&] { OrientationRotation("zup", bad); }, "parallel");
  bad.up = Vector3d::Zero();
  ExpectInvalidArgument([&] { OrientationRotation("zup", bad); }, "up is zero");
}

TEST(EvaluateOrientationTest, GridAndOptions) {
  // Meshes are labelled as label-mesh with no options: no up, repair on.
  EXPECT_FALSE(EvaluateOptions().label.up.has_value());
  EXPECT_TRUE(EvaluateOptions().label.mesh_prep.repair);
  EvaluateOptions options;
  options.meshes_dir = "/somewhere";
  options.orientations = {"given", "zup"};
  options.via_silhouettes = true;
  const std::vector<EvaluationCondition> conditions = options.Conditions();
  ASSERT_EQ(conditions.size(), 4u);  // orientation outermost, the mesh before its views
  EXPECT_EQ(conditions[0].Name(), "mesh_rooted-unrooted_abs_on");
  EXPECT_EQ(conditions[1].Name(), "v8_none_r128_rooted-unrooted_abs_on");
  EXPECT_EQ(conditions[2].Name(), "mesh_rooted-unrooted_abs_on_zup");
  EXPECT_EQ(conditions[3].Name(), "v8_none_r128_rooted-unrooted_abs_on_zup");
  EXPECT_EQ(conditions[3].orientation, "zup");
  EXPECT_EQ(conditions[3].views, 8);
  EXPECT_EQ(conditions[2].views, 0);
  EXPECT_TRUE(options.Check());
  options.via_silhouettes = false;
  EXPECT_EQ(options.Conditions().size(), 2u);

  const auto expect = [](const std::function<void(EvaluateOptions*)>& change,
                         const std::string& part) {
    EvaluateOptions options;
    change(&options);
    std::string why;
    EXPECT_FALSE(options.Check(&why)) << part;
    EXPECT_NE(why.find(part), std::string::npos) << why;
    ExpectInvalidArgument([&] { RunEvaluation(options, ""); }, part);
  };
  expect([](EvaluateOptions* o) { o->orientations = {"given", "sideways"}; },
         "--orientations: unknown orientation 'sideways'");
  expect([](EvaluateOptions* o) { o->orientations = {}; }, "--orientations: no orientation");
  expect([](EvaluateOptions* o) { o->orientations = {"zup", "zup"}; }, "repeated");
  expect([](EvaluateOptions* o) { o->via_silhouettes = true; }, "--via-silhouettes");
  expect([](EvaluateOptions* o) {
    o->meshes_dir = "/somewhere";
    o->via_silhouettes = true;
    o->views = {1};
  }, "--views");
}

// A mesh in two orientations, directly and through views, twice: the CSV
// names the orientation, the per-case table has the subject by orientation,
// the JSON the conditions' orientations, and the runs agree but for times.
TEST(EvaluateOrientationTest, MeshFolderInOrientations) {
  TempDir dir("orientations");
  const SyntheticHuman human = MakeSyntheticHuman(NamedPose("standing"), BodyShape());
  GroundTruth truth = TruthOfSubject(human);
  truth.source = "standing";
  WriteMesh((dir.path() / "standing.ply").string(), human.mesh);
  std::ofstream(dir.path() / "standing.ground_truth.json") << GroundTruthToJson(truth);
  EvaluateOptions options;
  options.meshes_dir = dir.path().string();
  options.orientations = {"given", "upside-down"};
  options.via_silhouettes = true;
  options.resolutions = {96};
  options.gallery_size = 0;
  const EvaluationReport report = RunEvaluation(options, "");
  ASSERT_EQ(report.frames.size(), 4u);
  std::vector<std::string> seen;
  for (const EvaluationFrame& frame : report.frames) {
    const EvaluationCondition& c = report.conditions[frame.condition];
    seen.push_back(c.orientation + "/" + std::to_string(c.views));
    EXPECT_TRUE(frame.labelled) << c.Name() << ": " << frame.error;
    EXPECT_FALSE(frame.up_source.empty()) << c.Name();
    // Mesh input: no up given, by option or camera file.
    EXPECT_NE(frame.up_source, "option") << c.Name();
    EXPECT_NE(frame.up_source, "camera file") << c.Name();
    EXPECT_TRUE(std::isfinite(frame.up_error_deg)) << c.Name();
    EXPECT_EQ(frame.preparation.empty(), c.views > 0) << c.Name();
  }
  EXPECT_EQ(seen, (std::vector<std::string>{"given/0", "given/8", "upside-down/0",
                                            "upside-down/8"}));
  // Standing as given, the whole mesh: right (the truth's up is the default).
  EXPECT_TRUE(report.frames[0].facts.score.side_correct) << report.frames[0].facts.score.num_correct;

  const std::string csv = EvaluationCsv(report);
  const std::vector<std::vector<std::string>> rows = ParseCsv(csv);
  ASSERT_EQ(rows.size(), 5u);
  std::map<std::string, size_t> column;
  for (size_t i = 0; i < rows[0].size(); ++i) column[rows[0][i]] = i;
  for (const std::string name : {"orientation", "up_source", "up_error_deg", "preparation"}) {
    ASSERT_TRUE(column.count(name)) << name;
  }
  EXPECT_EQ(column["orientation"], column["condition"] + 1);
  EXPECT_EQ(rows[1][column["orientation"]], "given");
  EXPECT_EQ(rows[3][column["orientation"]], "upside-down");
  EXPECT_EQ(rows[4][column["condition"]], "v8_none_r96_rooted-unrooted_abs_on_upside-down");
  for (size_t r = 1; r < rows.size(); ++r) EXPECT_EQ(rows[r].size(), rows[0].size());

  const std::string md = EvaluationMarkdown(report);
  EXPECT_NE(md.find("with no options: up estimated"), std::string::npos) << md.substr(0, 600);
  EXPECT_NE(md.find("## Per case"), std::string::npos);
  EXPECT_NE(md.find("| subject | given | upside-down | ok |"), std::string::npos);
  EXPECT_NE(md.find("### mesh rooted-unrooted abs cleanup on"), std::string::npos);
  EXPECT_NE(md.find("### 8 views, noise none, res 96"), std::string::npos);
  EXPECT_NE(md.find("| standing | ok |"), std::string::npos);
  EXPECT_NE(md.find("| upside-down: mesh rooted-unrooted abs cleanup on |"), std::string::npos);
  EXPECT_NE(md.find("- **upside-down**: head down"), std::string::npos);

  WriteEvaluationReport(report, (dir.path() / "out").string());
  EXPECT_EQ(ReadAll(dir.path() / "out" / "report.csv"), csv);
  const nlohmann::json json = nlohmann::json::parse(ReadAll(dir.path() / "out" / "report.json"));
  ASSERT_EQ(json["conditions"].size(), 4u);
  EXPECT_EQ(json["conditions"][2]["orientation"], "upside-down");
  EXPECT_EQ(json["options"]["orientations"], (nlohmann::json{"given", "upside-down"}));
  EXPECT_EQ(json["options"]["up"], "estimated");
  EXPECT_EQ(json["options"]["via_silhouettes"], true);

  // Again: the same rows but for the times.
  const EvaluationReport again = RunEvaluation(options, "");
  const std::vector<std::vector<std::string>> rows_again = ParseCsv(EvaluationCsv(again));
  ASSERT_EQ(rows_again.size(), rows.size());
  for (size_t r = 0; r < rows.size(); ++r) {
    for (size_t i = 0; i < rows[0].size(); ++i) {
      const std::string& name = rows[0][i];
      if (name.size() > 3 && name.compare(name.size() - 3, 3, "_ms") == 0) continue;
      EXPECT_EQ(rows_again[r][i], rows[r][i]) << "row " << r << ", " << name;
    }
  }
}

}  // namespace
}  // namespace poseinit

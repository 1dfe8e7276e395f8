// Copyright poseinit authors. The evaluation harness: its grid, its checks,
// the failure classifier on hand-made frames, and tiny evaluations whose
// report agrees with ScoreFrame and parses.
#include "poseinit/pipeline/evaluate.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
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

}  // namespace
}  // namespace poseinit

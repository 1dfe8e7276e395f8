// Copyright poseinit authors. The whole pipeline on generated subjects whose
// extremities are known: silhouettes (rendered from a camera ring) and the
// mesh itself, every named pose, scored against the generator's ground truth
// with the scoring of issue 7 (within 0.1 of the height, left and right).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "poseinit/core/alignment_check.h"
#include "poseinit/core/body_model.h"
#include "poseinit/pipeline/label.h"
#include "poseinit/pipeline/labels_io.h"
#include "poseinit/pipeline/score.h"
#include "poseinit/pipeline/subject.h"
#include "poseinit/visualhull/mesh_io.h"
#include "poseinit/visualhull/render.h"
#include "poseinit/visualhull/rig.h"
#include "poseinit/visualhull/synthetic_human.h"
#include "../lobed_blob.h"
#include "../visualhull/test_meshes.h"

namespace poseinit {
namespace {

GroundTruth TruthOf(const SyntheticHuman& human) {
  GroundTruth truth;
  truth.height = human.height;
  truth.up = human.up;
  truth.facing = human.facing;
  truth.left = human.left;
  for (const Extremity& e : human.extremities) {
    TruePart part;
    part.name = e.name;
    part.type = ExtremityType(e.name);
    part.base = e.base;
    part.tip = e.tip;
    part.base_joint = e.base_joint;
    truth.parts.push_back(part);
  }
  return truth;
}

std::map<std::string, PredictedPoint> PredictionsOf(const LabelResult& result) {
  std::map<std::string, PredictedPoint> predictions;
  for (const PartLabel& label : result.labels) {
    predictions[label.name] = {label.found, label.position};
  }
  return predictions;
}

std::string Describe(const FrameScore& score) {
  std::string text;
  for (const ExtremityScore& e : score.extremities) {
    text += e.name + (e.correct ? (e.side_correct ? " ok" : " side-wrong") : " WRONG") +
            " (nearest " + e.nearest_part + ", " + std::to_string(e.nearest_distance) + "); ";
  }
  return text;
}

SilhouetteSet RenderRing(const TriangleMesh& mesh, int num_cameras) {
  RigOptions rig;
  rig.cameras = num_cameras;
  SilhouetteSet set;
  set.cameras = MakeRing(rig);
  set.masks = RenderSilhouettes(mesh, set.cameras);
  return set;
}

// The result's own consistency: labels agree with the certificate, which
// passes the checker; found labels sit on data tree vertices (a head within
// or hand within its leaf's radius of it: CutLeafPosition).
void ExpectConsistent(const LabelResult& result) {
  std::string why;
  EXPECT_TRUE(CheckAlignment(result.pattern, result.tree.tree, result.alignment, &why)) << why;
  for (const PartLabel& label : result.labels) {
    const auto it = result.alignment.vertex_map.find(label.pattern_vertex);
    if (!label.found) continue;
    ASSERT_NE(it, result.alignment.vertex_map.end()) << label.name;
    EXPECT_EQ(label.data_vertex, it->second) << label.name;
    const int index = result.tree.tree.IndexOf(label.data_vertex);
    ASSERT_GE(index, 0);
    const auto& p = *result.tree.tree.Vertex(index).position;
    const double off = (label.position - Eigen::Vector3d(p[0], p[1], p[2])).norm();
    if (label.name == "head" || label.name == "left_hand" || label.name == "right_hand") {
      ASSERT_LT(index, static_cast<int>(result.tree.radius.size()));
      EXPECT_LE(off, result.tree.radius[index] + 1e-12);
    } else {
      EXPECT_NEAR(off, 0.0, 1e-12) << label.name;
    }
  }
  // Leaves at ground contacts are added leaves, carry feet only, and the
  // feet found are on them.
  const std::vector<int>& contacts = result.contact_leaves;
  for (const int leaf : contacts) {
    EXPECT_NE(std::find(result.tree.added_leaves.begin(), result.tree.added_leaves.end(), leaf),
              result.tree.added_leaves.end());
  }
  for (const PartLabel& label : result.labels) {
    if (!label.found || contacts.empty()) continue;
    const bool foot = label.name == "left_foot" || label.name == "right_foot";
    const bool on_contact =
        std::find(contacts.begin(), contacts.end(), label.data_vertex) != contacts.end();
    EXPECT_EQ(foot, on_contact) << label.name;
  }
  EXPECT_GE(result.confidence.margin, 0.0);
  EXPECT_NEAR(result.confidence.relative_cost,
              result.confidence.cost / result.confidence.pattern_weight, 1e-12);
  EXPECT_EQ(result.confidence.poor_fit,
            result.confidence.relative_cost > kPoorFitRelativeCost);
}

class NamedPoseTest : public ::testing::TestWithParam<std::string> {};

// CGAL's flow orders some sets by pointer, so the skeleton, and with it the
// labelling, varies from run to run within a process. Each input is labelled
// until two runs succeed or two fail; it must succeed twice (two of three).
// Measured: 6 of 6 in-process runs right for every pose but hands_on_hips
// through silhouettes, 4 of 6 (its loops are cut differently), 8 of 8 as
// separate processes.
void ExpectTwoOfThree(const std::string& what, const GroundTruth& truth,
                      const Eigen::Vector3d& true_facing,
                      const std::function<LabelResult()>& label) {
  int successes = 0;
  int failures = 0;
  std::string failed;
  while (successes < 2 && failures < 2) {
    const LabelResult result = label();
    ExpectConsistent(result);
    const FrameScore score = ScoreFrame(truth, PredictionsOf(result));
    // A generated subject's skeleton has legs: feet at its ground contacts
    // count as a failed run.
    const bool ok = score.success && score.side_correct &&
                    result.subject.facing.dot(true_facing) > 0.9 &&
                    result.contact_leaves.empty();
    if (ok) {
      ++successes;
    } else {
      ++failures;
      failed += Describe(score) + "facing " + std::to_string(result.subject.facing.dot(true_facing)) +
                " along the truth's (" + result.subject.facing_source + "), agreement " +
                std::to_string(result.confidence.facing_agreement) +
                (result.contact_leaves.empty() ? "" : ", feet at ground contacts") + "\n";
    }
  }
  EXPECT_EQ(successes, 2) << what << ":\n" << failed;
}

TEST_P(NamedPoseTest, SilhouettesAndMeshLabelEveryExtremityOnItsSide) {
  const std::string pose = GetParam();
  const SyntheticHuman human = MakeSyntheticHuman(NamedPose(pose), BodyShape());
  const GroundTruth truth = TruthOf(human);
  const SilhouetteSet views = RenderRing(human.mesh, 8);
  const LabelOptions options;
  ExpectTwoOfThree("silhouettes", truth, human.facing, [&]() {
    LabelResult result = LabelSilhouettes(views, pose, options);
    EXPECT_TRUE(result.hull.has_value());
    return result;
  });
  ExpectTwoOfThree("mesh", truth, human.facing,
                   [&]() { return LabelMesh(human.mesh, pose + " mesh", options); });
}

INSTANTIATE_TEST_SUITE_P(Poses, NamedPoseTest, ::testing::ValuesIn(NamedPoseNames()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

// A generated subject turned as exporters and scanners leave meshes: its up
// comes out of the fit (up_source "estimated") within the tilt of the axes
// it was turned to, and the labels are right, sides included.
struct Turn {
  std::string name;
  Eigen::Matrix3d rotation;
};

std::vector<Turn> Turns() {
  const auto about = [](const Eigen::Vector3d& axis, double degrees) {
    return Eigen::AngleAxisd(degrees * M_PI / 180.0, axis).toRotationMatrix();
  };
  return {{"zup", about(Eigen::Vector3d::UnitX(), 90)},
          {"upside_down", about(Eigen::Vector3d::UnitX(), 180)},
          {"lying_on_back", about(Eigen::Vector3d::UnitX(), -90)},
          {"lying_on_side", about(Eigen::Vector3d::UnitZ(), 90)},
          {"tilt30", about(Eigen::Vector3d(1, 0, 1).normalized(), 30)}};
}

GroundTruth Turned(GroundTruth truth, const Eigen::Matrix3d& r) {
  truth.up = r * truth.up;
  truth.facing = r * truth.facing;
  truth.left = r * truth.left;
  for (TruePart& part : truth.parts) {
    part.base = r * part.base;
    part.tip = r * part.tip;
  }
  return truth;
}

class TurnedSubjectTest : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

TEST_P(TurnedSubjectTest, UpIsEstimatedAndTheLabelsAreRight) {
  const auto& [pose, turn_index] = GetParam();
  const Turn turn = Turns()[turn_index];
  SyntheticHuman human = MakeSyntheticHuman(NamedPose(pose), BodyShape());
  const GroundTruth truth = Turned(TruthOf(human), turn.rotation);
  TriangleMesh mesh = human.mesh;
  mesh.vertices = (mesh.vertices * turn.rotation.transpose()).eval();
  const LabelResult result = LabelMesh(mesh, pose + " " + turn.name, LabelOptions());
  ExpectConsistent(result);
  EXPECT_EQ(result.subject.up_source, "estimated");
  const double degrees =
      std::acos(std::clamp(result.subject.up.dot(truth.up), -1.0, 1.0)) * 180.0 / M_PI;
  EXPECT_LT(degrees, 31.0) << "up " << result.subject.up.transpose();
  EXPECT_TRUE(std::isfinite(result.subject.up_runner_up_relative_cost));
  // The runner-up (another up, more than kOtherUpDegrees away) fits no
  // better than the fit kept, up to what the trunk's rounds may add to the
  // best fit's cost (kTrunkUpMargin).
  EXPECT_GE(result.subject.up_runner_up_relative_cost,
            result.confidence.relative_cost - kTrunkUpMargin);
  const FrameScore score = ScoreFrame(truth, PredictionsOf(result));
  EXPECT_TRUE(score.success && score.side_correct) << Describe(score);
}

TEST(LabelTest, EstimatedUpIsTheSameOnOneThreadOrSeveral) {
  // The candidate ups run on several threads; the fits are chosen in the
  // candidates' order, so the answer is the same bytes.
  SyntheticHuman human = MakeSyntheticHuman(NamedPose("walking"), BodyShape());
  TriangleMesh mesh = human.mesh;
  mesh.vertices = (mesh.vertices * Turns()[0].rotation.transpose()).eval();  // Z-up
  LabelOptions one;
  one.num_threads = 1;
  LabelOptions several;
  several.num_threads = 3;
  const LabelResult a = LabelMesh(mesh, "walking zup", one);
  const LabelResult b = LabelMesh(mesh, "walking zup", several);
  EXPECT_EQ(a.subject.up, b.subject.up);
  EXPECT_EQ(a.subject.facing, b.subject.facing);
  ASSERT_EQ(a.subject.up_fits.size(), b.subject.up_fits.size());
  for (size_t i = 0; i < a.subject.up_fits.size(); ++i) {
    EXPECT_EQ(a.subject.up_fits[i].up, b.subject.up_fits[i].up);
    EXPECT_EQ(a.subject.up_fits[i].relative_cost, b.subject.up_fits[i].relative_cost);
  }
  EXPECT_EQ(a.subject.up_runner_up_relative_cost, b.subject.up_runner_up_relative_cost);
  ASSERT_EQ(a.labels.size(), b.labels.size());
  for (size_t i = 0; i < a.labels.size(); ++i) {
    EXPECT_EQ(a.labels[i].found, b.labels[i].found) << a.labels[i].name;
    EXPECT_EQ(a.labels[i].position, b.labels[i].position) << a.labels[i].name;
  }
  EXPECT_EQ(a.confidence.cost, b.confidence.cost);
}

INSTANTIATE_TEST_SUITE_P(
    Turns, TurnedSubjectTest,
    ::testing::Combine(::testing::Values("apose", "walking", "tpose"), ::testing::Range(0, 5)),
    [](const ::testing::TestParamInfo<std::tuple<std::string, int>>& info) {
      return std::get<0>(info.param) + "_" + Turns()[std::get<1>(info.param)].name;
    });

TEST(LabelTest, GivenUpIsUsedAsIs) {
  const SyntheticHuman human = MakeSyntheticHuman(NamedPose("apose"), BodyShape());
  LabelOptions options;
  options.up = Eigen::Vector3d(0, 2, 0);
  const LabelResult result = LabelMesh(human.mesh, "apose", options);
  EXPECT_EQ(result.subject.up_source, "given");
  EXPECT_NEAR((result.subject.up - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-12);
  EXPECT_FALSE(std::isfinite(result.subject.up_runner_up_relative_cost));
}

TEST(LabelTest, GivenFacingDecidesTheSides) {
  // Facing -Z instead of the true +Z makes the subject's left the world's
  // -X: every left and right label must swap, and the certificate follow.
  const SyntheticHuman human = MakeSyntheticHuman(NamedPose("apose"), BodyShape());
  LabelOptions options;
  const LabelResult natural = LabelMesh(human.mesh, "apose", options);
  options.facing = Eigen::Vector3d(0, 0, -1);
  const LabelResult mirrored = LabelMesh(human.mesh, "apose", options);
  ExpectConsistent(mirrored);
  for (const auto& [a, b] : {std::pair<std::string, std::string>{"left_hand", "right_hand"},
                             {"left_foot", "right_foot"}}) {
    ASSERT_TRUE(natural.Find(a)->found && mirrored.Find(b)->found);
    // The same place up to the flow's run-to-run variation (CGAL orders
    // some sets by pointer).
    EXPECT_LT((natural.Find(a)->position - mirrored.Find(b)->position).norm(), 0.03) << a;
  }
  EXPECT_EQ(mirrored.subject.facing_source, "option");
  EXPECT_NEAR(mirrored.subject.left.x(), -1.0, 1e-9);
}

TEST(LabelTest, TheHullIsCarvedToTheVoxelsFaces) {
  // HullOptions' defaults but the surface offset (0.5: the occupied voxels'
  // faces, not half a voxel beyond them) and the padding of noisy
  // silhouettes' surface (to 1).
  const HullOptions defaults;
  const HullOptions label = LabelOptions().hull;
  EXPECT_EQ(defaults.surface_offset, 1.0);
  EXPECT_EQ(label.surface_offset, 0.5);
  EXPECT_EQ(defaults.noisy_surface_offset, 0.0);
  EXPECT_EQ(label.noisy_surface_offset, 1.0);  // padded where the silhouettes disagree
  EXPECT_EQ(label.noisy_uncovered, defaults.noisy_uncovered);
  EXPECT_EQ(label.resolution, defaults.resolution);
  EXPECT_EQ(label.fill_holes_area, defaults.fill_holes_area);
  EXPECT_EQ(label.max_misses, defaults.max_misses);
  EXPECT_EQ(label.max_vertices, defaults.max_vertices);
  EXPECT_EQ(label.keep_largest_component, defaults.keep_largest_component);
  std::string why;
  EXPECT_TRUE(LabelOptions().Check(&why)) << why;
}

TEST(LabelTest, GivenHeightIsUsedAsIs) {
  const SyntheticHuman human = MakeSyntheticHuman(NamedPose("standing"), BodyShape());
  LabelOptions options;
  options.height = 1.75;
  const LabelResult result = LabelMesh(human.mesh, "standing", options);
  EXPECT_DOUBLE_EQ(result.subject.height, 1.75);
  EXPECT_FALSE(result.subject.height_estimated);
  // A good fit: no warning in labels.json or from inspect.
  EXPECT_FALSE(result.confidence.poor_fit);
  const std::string json = LabelsJson(result);
  EXPECT_NE(json.find("\"poor_fit\": false"), std::string::npos);
  EXPECT_EQ(InspectLabelsJson(json, "standing").find("poor fit"), std::string::npos);
  EXPECT_NEAR(result.pattern.TotalWeight(), BodyModel(1.75).TotalWeight(), 1e-12);
}

// Legs pressed together (thighs 2 degrees inwards, toes turned out) join in
// the mesh down to the ankles: the skeleton's crotch is 0.15 m above the
// floor, with a short branch to each foot. The body model deletes a leg
// rather than stretch both over those stubs; the short-legged model labels
// both feet, and wins.
TEST(LabelTest, LegsJoinedToTheAnklesTakeTheShortLeggedModel) {
  const SubjectSpec spec = ParsePoseJson(
      R"({"schema_version": 1, "base": "tpose", "proportions": {"girth": 1.2},
          "joints": {"left_hip": {"abduction": -2, "twist": -40},
                     "right_hip": {"abduction": -2, "twist": -40}}})",
      "legs together");
  const SyntheticHuman human = MakeSyntheticHuman(spec.pose, spec.shape);
  const GroundTruth truth = TruthOf(human);
  // The voxel re-extraction to 5000 vertices joins these legs down to the
  // ankles, as a scan of legs pressed together is (at full size the
  // skeleton keeps them apart and the default model fits). On 3 of 27
  // placements of its grid, the shape's frame among them, it also shaves
  // the tip off a foot: this tests the choice of model, so the grid stays
  // on the mesh's own axes.
  LabelOptions options;
  options.mesh_prep.shape_frame = false;
  const LabelResult result = LabelMesh(human.mesh, "legs together", options);
  ExpectConsistent(result);
  const FrameScore score = ScoreFrame(truth, PredictionsOf(result));
  EXPECT_TRUE(score.success && score.side_correct) << Describe(score);
  // The pattern used is the short-legged one, and both kinds were fitted.
  const WeightedTree model = BodyModel(result.subject.height);
  const std::vector<std::vector<TreeNeighbor>> used = result.pattern.Adjacency();
  const int crotch = result.pattern.IndexOf(kCrotch);
  const int foot = result.pattern.IndexOf(kLeftFoot);
  double leg = 0;
  for (const TreeNeighbor& n : used[crotch]) {
    if (n.vertex == foot) leg = result.pattern.Edge(n.edge).weight;
  }
  EXPECT_NEAR(leg, BodyProportions().leg / 3 * result.subject.height, 1e-9);
  EXPECT_NEAR(result.pattern.TotalWeight(), model.TotalWeight() - 2 * leg, 1e-9);
  bool default_fitted = false;
  bool short_fitted = false;
  for (const ModelFit& fit : result.height_fits) {
    default_fitted |= std::abs(fit.leg - BodyProportions().leg) < 1e-12;
    short_fitted |= std::abs(fit.leg - BodyProportions().leg / 3) < 1e-12;
  }
  EXPECT_TRUE(default_fitted && short_fitted);
}

TEST(LabelTest, ToesLostFromTheSilhouettesLeaveTheFacingToTheKnees) {
  // Knees bent, feet flat; every view loses the front of both feet (a disc
  // of 0.03 x height around each toe tip), as background subtraction often
  // does on the floor. The heels left behind point the feet backwards and
  // turn the ankles' corners round (without the knees' rule the subject
  // came out facing 150 degrees off, left and right swapped); the knees,
  // bent forward, decide.
  BodyPose pose = NamedPose("standing");
  for (LegPose* leg : {&pose.left_leg, &pose.right_leg}) {
    leg->hip_flexion = 25;
    leg->knee_flexion = 45;
    leg->ankle_flexion = 20;
  }
  const SyntheticHuman human = MakeSyntheticHuman(pose, BodyShape());
  const GroundTruth truth = TruthOf(human);
  SilhouetteSet views = RenderRing(human.mesh, 8);
  {
    // With the whole feet, the ankles' corners decide (AnkleBend).
    const LabelResult whole = LabelSilhouettes(views, "whole feet", LabelOptions());
    EXPECT_EQ(whole.subject.facing_source, "ankles");
    EXPECT_GT(whole.subject.facing.dot(truth.facing), std::cos(30 * M_PI / 180));
    const FrameScore score = ScoreFrame(truth, PredictionsOf(whole));
    EXPECT_TRUE(score.success && score.side_correct) << Describe(score);
  }
  for (size_t v = 0; v < views.masks.size(); ++v) {
    const Camera& camera = views.cameras.cameras[v];
    for (const Extremity& e : human.extremities) {
      if (ExtremityType(e.name) != "foot") continue;
      const Eigen::Vector2d centre = camera.Project(e.tip);
      const double radius =
          (camera.Project(e.tip + 0.03 * human.height * human.up) - centre).norm();
      Mask& mask = views.masks[v];
      for (int y = 0; y < mask.height; ++y) {
        for (int x = 0; x < mask.width; ++x) {
          if ((Eigen::Vector2d(x + 0.5, y + 0.5) - centre).norm() <= radius) {
            mask.Set(x, y, false);
          }
        }
      }
    }
  }
  const LabelResult result = LabelSilhouettes(views, "toes lost", LabelOptions());
  ExpectConsistent(result);
  EXPECT_EQ(result.subject.facing_source, "knees");
  EXPECT_GT(result.subject.facing.dot(truth.facing), std::cos(30 * M_PI / 180))
      << result.subject.facing.transpose();
  const FrameScore score = ScoreFrame(truth, PredictionsOf(result));
  EXPECT_TRUE(score.success && score.side_correct) << Describe(score);
}

TEST(LabelTest, AHandOnTheHeadLeavesTheHeadItsLeafAtTheCrown) {
  // Generated subject 39 of `evaluate` (an adult, 1.64 m): the left hand
  // held on the back of the head. The flow runs the skeleton from the neck
  // into the hand and gives the head no branch; without the peaks' leaves
  // the head's label went to the hand (0.17 x height from the head) and
  // the left hand was not found.
  const uint32_t seed = 39;
  const RandomShape shape = RandomBodyShape(seed);
  SyntheticHumanOptions human_options;
  human_options.height = shape.suggested_height;
  const SyntheticHuman human =
      MakeSyntheticHuman(RandomPose(seed, shape.shape), shape.shape, human_options);
  const GroundTruth truth = TruthOf(human);
  RigOptions rig;  // evaluate's ring, scaled to the subject's height
  const double scale = human.height / 1.75;
  rig.cameras = 8;
  rig.radius *= scale;
  rig.height *= scale;
  rig.target *= scale;
  SilhouetteSet views;
  views.cameras = MakeRing(rig);
  views.masks = RenderSilhouettes(human.mesh, views.cameras);
  // The hull as the case was found and measured, half a voxel beyond the
  // voxels' faces (at the label pipeline's 0.5 this subject's skeleton
  // varies more from run to run: right in a cached evaluate run, head 0.07
  // x height off in another, wrong in two runs in-process).
  LabelOptions options;
  options.hull.surface_offset = 1.0;
  std::optional<LabelResult> last;
  ExpectTwoOfThree("hand on the head", truth, human.facing, [&]() {
    last = LabelSilhouettes(views, "hand on the head", options);
    return *last;
  });
  ASSERT_TRUE(last.has_value());
  const LabelResult& result = *last;
  const PartLabel* head = result.Find("head");
  ASSERT_NE(head, nullptr);
  ASSERT_TRUE(head->found);
  // The head is at the top of the head: on a leaf the peaks added, or on
  // a leaf of the skeleton's own that reaches the crown (CGAL's skeleton
  // depends on memory layout, and some runs give the head its branch).
  const Eigen::VectorXd along_up = result.skeleton_mesh.vertices * human.up;
  Eigen::Index top = 0;
  along_up.maxCoeff(&top);
  const Eigen::Vector3d crown = result.skeleton_mesh.vertices.row(top).transpose();
  const double measured = along_up.maxCoeff() - along_up.minCoeff();
  const std::vector<int>& added = result.tree.added_leaves;
  const int index = result.tree.tree.IndexOf(head->data_vertex);
  ASSERT_GE(index, 0);
  if (std::find(added.begin(), added.end(), head->data_vertex) == added.end()) {
    std::cout << "note: this run's skeleton gave the head a leaf of its own\n";
    EXPECT_LE((ToEigen(*result.tree.tree.Vertex(index).position) - crown).norm(),
              result.tree.radius[index] + 0.03 * measured);
  } else {
    const std::vector<ShapePeak> peaks =
        FindPeaks(result.skeleton, result.skeleton_mesh.vertices, result.skeleton_mesh.faces,
                  human.up, measured, 0.05 * measured);
    ASSERT_FALSE(peaks.empty());
    EXPECT_TRUE(peaks.front().point.isApprox(crown));
    EXPECT_TRUE(head->position.isApprox(peaks.front().leaf)) << head->position.transpose();
  }
  // labels.json lists the added leaves, and inspect names them.
  const std::string inspected = InspectLabelsJson(LabelsJson(result), "labels.json");
  EXPECT_NE(inspected.find("leaf(s) added at the shape's peaks"), std::string::npos) << inspected;
  if (std::find(added.begin(), added.end(), head->data_vertex) != added.end()) {
    EXPECT_NE(inspected.find("(a peak's leaf)"), std::string::npos) << inspected;
  }
  const nlohmann::json json = nlohmann::json::parse(LabelsJson(result));
  const nlohmann::json& listed = json["candidates"]["added_leaves"];
  ASSERT_EQ(listed.size(), added.size());
  for (size_t i = 0; i < added.size(); ++i) {
    EXPECT_EQ(listed[i]["id"].get<int>(), added[i]);
    const auto& p = *result.tree.tree.Vertex(result.tree.tree.IndexOf(added[i])).position;
    EXPECT_EQ(listed[i]["position"].get<std::vector<double>>(),
              (std::vector<double>{p[0], p[1], p[2]}));
  }
  // Without the up prior (whose upright subject the peaks assume) no leaf
  // is added.
  LabelOptions no_prior;
  no_prior.up_prior = false;
  EXPECT_TRUE(LabelSilhouettes(views, "no prior", no_prior).tree.added_leaves.empty());
}

// A cartoon blob whose legs are lobes of its body (testing_blob): the curve
// skeleton has the head and the arms but no legs, and the body model alone
// fits it poorly; the feet then go to leaves at the two ground contacts.
TEST(LabelTest, ABlobWhoseLegsAreLobesStandsOnItsFeet) {
  using testing_meshes::Concatenate;
  using testing_meshes::MakeBox;
  TriangleMesh blob;
  for (const auto& b : testing_blob::kLobedBlobBoxes) {
    blob = Concatenate(blob, MakeBox({b[0], b[1], b[2]}, {b[3], b[4], b[5]}));
  }
  LabelOptions options;
  options.mesh_prep.repair = true;         // overlapping boxes: one closed surface
  options.facing = Eigen::Vector3d(0, 0, 1);  // left is +x
  const LabelResult result = LabelMesh(blob, "blob", options);
  ExpectConsistent(result);
  // The chosen tree is one with leaves at the ground contacts, added after
  // the candidates as the skeleton gave them.
  ASSERT_EQ(result.contact_leaves.size(), 2u);
  const auto at = [&](const std::string& name) {
    const PartLabel* label = result.Find(name);
    EXPECT_TRUE(label && label->found) << name;
    return label && label->found ? label->position : Eigen::Vector3d(0, -10, 0);
  };
  for (const double side : {1.0, -1.0}) {
    const std::string name = side > 0 ? "left" : "right";
    // The foot in its lobe, above its sole, on its leaf.
    const Eigen::Vector3d foot = at(name + "_foot");
    EXPECT_GT(side * foot.x(), 0.12) << name << " foot " << foot.transpose();
    EXPECT_LT(side * foot.x(), 0.6) << name << " foot " << foot.transpose();
    EXPECT_GT(foot.y(), 0.05) << name << " foot " << foot.transpose();
    EXPECT_LT(foot.y(), 0.45) << name << " foot " << foot.transpose();
    const int data_vertex = result.Find(name + "_foot")->data_vertex;
    EXPECT_NE(std::find(result.contact_leaves.begin(), result.contact_leaves.end(), data_vertex),
              result.contact_leaves.end());
    // The hand at its arm's end.
    const Eigen::Vector3d hand = at(name + "_hand");
    EXPECT_GT(side * hand.x(), 0.9) << name << " hand " << hand.transpose();
    EXPECT_NEAR(hand.y(), 0.72, 0.15) << name << " hand " << hand.transpose();
  }
  EXPECT_GT(at("head").y(), 1.3);
  // labels.json says where the leaves came from, and inspect names them.
  const std::string json = LabelsJson(result);
  EXPECT_NE(json.find("\"ground contact\""), std::string::npos);
  const std::string inspected = InspectLabelsJson(json, "blob");
  EXPECT_NE(inspected.find("(a ground contact's leaf)"), std::string::npos) << inspected;
  EXPECT_NE(inspected.find("2 at its ground contacts (the feet)"), std::string::npos)
      << inspected;
  // Without the up prior, whose upright subject standing on its feet the
  // contacts assume, no leaf is added.
  LabelOptions no_prior = options;
  no_prior.up_prior = false;
  EXPECT_TRUE(LabelMesh(blob, "blob", no_prior).contact_leaves.empty());
}

TEST(LabelTest, EmptyHullIsOneClearError) {
  const SyntheticHuman human = MakeSyntheticHuman(NamedPose("standing"), BodyShape());
  SilhouetteSet set = RenderRing(human.mesh, 4);
  // View 2 sees the subject only in a corner far from where the others do.
  Mask& mask = set.masks[2];
  std::fill(mask.pixels.begin(), mask.pixels.end(), 0);
  for (int y = 0; y < 5; ++y) {
    for (int x = 0; x < 5; ++x) mask.Set(x, y, true);
  }
  try {
    LabelSilhouettes(set, "broken set", LabelOptions());
    FAIL() << "no error";
  } catch (const std::invalid_argument& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("broken set"), std::string::npos) << message;
    EXPECT_NE(message.find("empty"), std::string::npos) << message;
  }
}

TEST(LabelTest, ShapeWithoutJunctionIsOneClearError) {
  // A capsule (a single limb) has a skeleton without a junction.
  const SyntheticHuman human = MakeSyntheticHuman(NamedPose("standing"), BodyShape());
  TriangleMesh capsule;
  const int rings = 24, segments = 24;
  const double radius = 0.1, half = 0.4;
  std::vector<Eigen::Vector3d> points = {{0, -half - radius, 0}};
  for (int i = 1; i < rings; ++i) {
    const double theta = M_PI * i / rings;
    const double y = -std::cos(theta) * radius + (i < rings / 2 ? -half : half);
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * M_PI * j / segments;
      points.push_back({std::sin(theta) * radius * std::cos(phi), y,
                        std::sin(theta) * radius * std::sin(phi)});
    }
  }
  points.push_back({0, half + radius, 0});
  capsule.vertices.resize(points.size(), 3);
  for (size_t i = 0; i < points.size(); ++i) capsule.vertices.row(i) = points[i];
  std::vector<std::array<int, 3>> faces;
  const auto at = [&](int ring, int j) { return 1 + (ring - 1) * segments + (j % segments); };
  const int top = static_cast<int>(points.size()) - 1;
  for (int j = 0; j < segments; ++j) {
    faces.push_back({0, at(1, j), at(1, j + 1)});
    for (int i = 1; i + 1 < rings; ++i) {
      faces.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      faces.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
    faces.push_back({at(rings - 1, j), top, at(rings - 1, j + 1)});
  }
  capsule.faces.resize(faces.size(), 3);
  for (size_t f = 0; f < faces.size(); ++f) {
    capsule.faces.row(f) << faces[f][0], faces[f][1], faces[f][2];
  }
  try {
    LabelMesh(capsule, "capsule.ply", LabelOptions());
    FAIL() << "no error";
  } catch (const std::invalid_argument& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("capsule.ply"), std::string::npos) << message;
    EXPECT_NE(message.find("no junction"), std::string::npos) << message;
  }
}

TEST(SubjectTest, SidesFromLeftDirection) {
  const Eigen::Vector3d left(1, 0, 0);
  const SideDecision keep = DecideSides({0.3, 1, 0}, {-0.3, 1, 0}, left, 2.0);
  EXPECT_FALSE(keep.swap);
  EXPECT_NEAR(keep.margin, 0.3, 1e-12);
  const SideDecision swap = DecideSides({-0.1, 1, 0}, {0.1, 1, 0}, left, 1.0);
  EXPECT_TRUE(swap.swap);
  EXPECT_NEAR(swap.margin, 0.2, 1e-12);
}

// Two feet of a subject 2 tall (ankle 0.1 up, legs straight up to 0.6,
// reach 0.3): each sole's vertices centred 0.05 ahead (+Z) of its leg.
struct TwoFeet {
  SkeletonTree tree;
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> mesh;

  TwoFeet(double second_leaf_height, double second_sole_z) {
    tree.tree.AddVertex(0, "junction", std::array<double, 3>{0, 1, 0});
    tree.tree.AddVertex(1, "leaf", std::array<double, 3>{0.1, 0.02, 0});
    tree.tree.AddVertex(2, "leaf", std::array<double, 3>{-0.1, second_leaf_height, 0});
    tree.tree.AddVertex(3, "leaf", std::array<double, 3>{0, 1.8, 0});
    tree.tree.AddEdge(0, 1, 1.0);
    tree.tree.AddEdge(2, 0, 1.0);
    tree.tree.AddEdge(0, 3, 0.8);
    tree.polylines = {{{0, 1, 0}, {0.1, 0.6, 0}, {0.1, 0.1, 0}, {0.1, 0.02, 0}},
                      {{-0.1, second_leaf_height, 0}, {-0.1, std::max(0.1, second_leaf_height), 0},
                       {-0.1, 0.6, 0}, {0, 1, 0}},
                      {{0, 1, 0}, {0, 1.8, 0}}};
    mesh.resize(9, 3);
    mesh << 0.1, 0, -0.05, 0.1, 0, 0.15, 0.12, 0, 0.05, 0.08, 0, 0.05,  // first sole
        -0.1, 0, second_sole_z - 0.1, -0.1, 0, second_sole_z + 0.1, -0.12, 0, second_sole_z,
        -0.08, 0, second_sole_z,  // second sole
        0, 2, 0;                  // the top of the head
  }
};

TEST(SubjectTest, FacingFromTheSoles) {
  const TwoFeet feet(0.02, 0.05);
  const FacingEstimate facing =
      EstimateFacingFromFeet(feet.tree, {1, 2}, feet.mesh, {0, 1, 0}, 2.0);
  ASSERT_TRUE(facing.found);
  EXPECT_NEAR(facing.facing.z(), 1.0, 1e-12);
  EXPECT_NEAR(facing.agreement, 1.0, 1e-12);
  // Both soles reach from 0.1 behind their centroid to 0.1 ahead.
  EXPECT_NEAR(facing.longest_sole, 0.2, 1e-9);
  // Junctions with long branches and out-of-range ids are skipped.
  EXPECT_FALSE(EstimateFacingFromFeet(feet.tree, {0, 7}, feet.mesh, {0, 1, 0}, 2.0).found);
}

TEST(SubjectTest, FeetAreTreeIndicesWhateverTheIds) {
  // The same two feet in a tree whose vertex ids are not its indices.
  const TwoFeet feet(0.02, 0.05);
  SkeletonTree renamed;
  renamed.polylines = feet.tree.polylines;
  for (const TreeVertex& v : feet.tree.tree.Vertices()) {
    renamed.tree.AddVertex(v.id + 10, v.label, *v.position);
  }
  for (int e = 0; e < feet.tree.tree.NumEdges(); ++e) {
    const TreeEdge& edge = feet.tree.tree.Edge(e);
    renamed.tree.AddEdge(edge.u + 10, edge.v + 10, edge.weight);
  }
  const FacingEstimate facing =
      EstimateFacingFromFeet(renamed, {1, 2}, feet.mesh, {0, 1, 0}, 2.0);
  ASSERT_TRUE(facing.found);
  EXPECT_NEAR(facing.facing.z(), 1.0, 1e-12);
  EXPECT_NEAR(facing.longest_sole, 0.2, 1e-9);
}

TEST(SubjectTest, FootOnAJunctionWithToeSpursFollowsItsLeg) {
  // The alignment placed the first foot on a junction at its ankle, cutting
  // a toe spur (0.05 long, under 0.1 x height) off it: the foot still
  // counts, along its leg, the junction's longest edge. A spur as long as
  // 0.25 (over 0.1 x height) makes it a junction of limbs: skipped.
  for (const double spur : {0.05, 0.25}) {
    TwoFeet feet(0.3, -0.05);  // the second foot swings, only the first counts
    feet.tree.tree.AddVertex(4, "leaf", std::array<double, 3>{0.1, 0.02, spur});
    feet.tree.tree.AddEdge(1, 4, spur);
    feet.tree.polylines.push_back({{0.1, 0.02, 0}, {0.1, 0.02, spur}});
    const FacingEstimate facing =
        EstimateFacingFromFeet(feet.tree, {1, 2}, feet.mesh, {0, 1, 0}, 2.0);
    if (spur < 0.1 * 2.0) {
      ASSERT_TRUE(facing.found);
      EXPECT_NEAR(facing.facing.z(), 1.0, 1e-12);
    } else {
      // Only the swinging foot is left, pointing back (-Z).
      EXPECT_FALSE(facing.found && facing.facing.z() > 0) << facing.facing.transpose();
      EXPECT_FALSE(EstimateFacingFromFeet(feet.tree, {1}, feet.mesh, {0, 1, 0}, 2.0).found);
    }
  }
}

TEST(SubjectTest, FeetPointingOppositeWaysGiveNothing) {
  const TwoFeet feet(0.02, -0.05);
  const FacingEstimate facing =
      EstimateFacingFromFeet(feet.tree, {1, 2}, feet.mesh, {0, 1, 0}, 2.0);
  EXPECT_FALSE(facing.found && facing.agreement > 1e-9);
}

TEST(SubjectTest, RaisedFootDoesNotCount) {
  // The second foot swings 0.3 up, its "sole" behind: only the first counts.
  const TwoFeet feet(0.3, -0.05);
  const FacingEstimate facing =
      EstimateFacingFromFeet(feet.tree, {1, 2}, feet.mesh, {0, 1, 0}, 2.0);
  ASSERT_TRUE(facing.found);
  EXPECT_NEAR(facing.facing.z(), 1.0, 1e-12);
}

// A subject 1 tall standing on two box feet (0.15 long, 0.05 wide, 0.04
// thick, from 0.035 behind the ankle to 0.115 ahead, facing +Z) under leg
// columns, both feet pitched by `pitch` degrees about their ankles
// (positive: toes up, on the heels; negative: on the toes).
struct PitchedFeet {
  SkeletonTree tree;
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> mesh;

  explicit PitchedFeet(double pitch) {
    const double angle = pitch * M_PI / 180.0;
    // In the ankle's frame (ankle at the origin), rotated about +X.
    auto pitched = [angle](double x, double y, double z) {
      return Eigen::Vector3d(x, y * std::cos(angle) + z * std::sin(angle),
                             -y * std::sin(angle) + z * std::cos(angle));
    };
    std::vector<Eigen::Vector3d> points;
    const std::array<double, 2> sides = {0.1, -0.1};
    for (const double x0 : sides) {
      for (double z = -0.035; z <= 0.1151; z += 0.01) {
        for (double x = -0.025; x <= 0.0251; x += 0.01) {
          for (double y = -0.05; y <= -0.0099; y += 0.01) {
            points.push_back(pitched(x, y, z) + Eigen::Vector3d(x0, 0, 0));
          }
        }
      }
      for (double y = 0.0; y <= 0.4; y += 0.01) {
        for (int k = 0; k < 8; ++k) {
          points.emplace_back(x0 + 0.03 * std::cos(k * M_PI / 4), y,
                              0.03 * std::sin(k * M_PI / 4));
        }
      }
    }
    double low = 1e9;
    for (const Eigen::Vector3d& p : points) low = std::min(low, p.y());
    mesh.resize(static_cast<Eigen::Index>(points.size()) + 1, 3);
    for (size_t i = 0; i < points.size(); ++i) {
      mesh.row(static_cast<Eigen::Index>(i)) = (points[i] - Eigen::Vector3d(0, low, 0)).transpose();
    }
    mesh.row(mesh.rows() - 1) << 0, 1 - low, 0;  // the top of the head
    const Eigen::Vector3d shift(0, -low, 0);
    tree.tree.AddVertex(0, "junction", std::array<double, 3>{0, 0.5 - low, 0});
    tree.tree.AddVertex(3, "leaf", std::array<double, 3>{0, 1 - low, 0});
    for (int side = 0; side < 2; ++side) {
      const Eigen::Vector3d offset = Eigen::Vector3d(sides[side], 0, 0) + shift;
      const Eigen::Vector3d toe = pitched(0, -0.03, 0.1) + offset;
      tree.tree.AddVertex(1 + side, "leaf", std::array<double, 3>{toe.x(), toe.y(), toe.z()});
      tree.tree.AddEdge(1 + side, 0, 1.0);
      tree.polylines.push_back({toe, offset, offset + Eigen::Vector3d(0, 0.1, 0),
                                offset + Eigen::Vector3d(0, 0.3, 0),
                                Eigen::Vector3d(0, 0.5 - low, 0)});
    }
    tree.tree.AddEdge(0, 3, 0.5);
    tree.polylines.push_back({Eigen::Vector3d(0, 0.5 - low, 0), Eigen::Vector3d(0, 1 - low, 0)});
  }
};

TEST(SubjectTest, FacingFromFeetFlatOnTheHeelsOrOnTheToes) {
  for (const double pitch : {0.0, 15.0, 25.0, -20.0, -40.0}) {
    const PitchedFeet feet(pitch);
    const FacingEstimate facing =
        EstimateFacingFromFeet(feet.tree, {2, 3}, feet.mesh, {0, 1, 0}, 1.0);  // ids 1 and 2
    ASSERT_TRUE(facing.found) << "pitch " << pitch;
    EXPECT_GT(facing.facing.z(), 0.99) << "pitch " << pitch;
    EXPECT_GT(facing.agreement, 0.99) << "pitch " << pitch;
    // A flat box foot's whole sole, 0.15 long, is its bottom slab.
    if (pitch == 0.0) {
      EXPECT_NEAR(facing.longest_sole, 0.15, 1e-9);
    }
  }
}

TEST(SubjectTest, ShortSolesPointingAwayFromBentKneesGiveWayToThem) {
  // Two feet of a subject 1 tall pointing back (-Z), knees bent forward.
  FacingEstimate feet;
  feet.found = true;
  feet.facing = Eigen::Vector3d(0, 0, -1);
  feet.agreement = 1.0;
  feet.longest_sole = 0.05;  // the toes lost: the heels are left
  const Eigen::Vector3d knees(0.01, 0, 0.04);
  LegsFacing legs = FacingFromFeetAndKnees(feet, 2, knees, 1.0);
  EXPECT_TRUE(legs.knees_over_feet);
  ASSERT_TRUE(legs.estimate.found);
  EXPECT_NEAR((legs.estimate.facing - knees.normalized()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(legs.estimate.agreement, 1.0, 1e-12);  // the feet's, kept
  // Whole soles (0.15) keep their say: 2 x 0.04 back against 0.04 ahead.
  feet.longest_sole = 0.15;
  legs = FacingFromFeetAndKnees(feet, 2, knees, 1.0);
  EXPECT_FALSE(legs.knees_over_feet);
  EXPECT_LT(legs.estimate.facing.z(), -0.9);
  // Nor do nearly straight knees (under 0.02) overrule short soles.
  feet.longest_sole = 0.05;
  legs = FacingFromFeetAndKnees(feet, 2, Eigen::Vector3d(0, 0, 0.015), 1.0);
  EXPECT_FALSE(legs.knees_over_feet);
  EXPECT_LT(legs.estimate.facing.z(), -0.9);
  // Short soles and knees bent the same way: nothing to overrule.
  legs = FacingFromFeetAndKnees(feet, 2, Eigen::Vector3d(0, 0, -0.04), 1.0);
  EXPECT_FALSE(legs.knees_over_feet);
  EXPECT_NEAR(legs.estimate.facing.z(), -1.0, 1e-12);
  // Feet and knees agreeing add up; the threshold scales with the height.
  legs = FacingFromFeetAndKnees(feet, 2, Eigen::Vector3d(0, 0, -0.03), 2.0);
  EXPECT_FALSE(legs.knees_over_feet);
  EXPECT_NEAR(legs.estimate.facing.z(), -1.0, 1e-12);
  legs = FacingFromFeetAndKnees(feet, 2, Eigen::Vector3d(0, 0, 0.03), 2.0);
  EXPECT_FALSE(legs.knees_over_feet);  // 0.03 is under 0.02 x 2
  EXPECT_NEAR(legs.estimate.facing.z(), -1.0, 1e-12);
  // Without feet, the knees alone (not overruling anything); with neither,
  // nothing.
  legs = FacingFromFeetAndKnees(FacingEstimate(), 0, knees, 1.0);
  EXPECT_FALSE(legs.knees_over_feet);
  ASSERT_TRUE(legs.estimate.found);
  EXPECT_NEAR((legs.estimate.facing - knees.normalized()).norm(), 0.0, 1e-12);
  EXPECT_FALSE(FacingFromFeetAndKnees(FacingEstimate(), 0, Eigen::Vector3d::Zero(), 1.0)
                   .estimate.found);
}

TEST(SubjectTest, PointsAlongPathFollowTheSkeleton) {
  // A junction at the origin, an arm along +X bending up at x = 0.3.
  SkeletonTree tree;
  tree.tree.AddVertex(0, "junction", std::array<double, 3>{0, 0, 0});
  tree.tree.AddVertex(1, "leaf", std::array<double, 3>{0.3, 0.3, 0});
  tree.tree.AddVertex(2, "leaf", std::array<double, 3>{-0.5, 0, 0});
  tree.tree.AddVertex(3, "leaf", std::array<double, 3>{0, -0.5, 0});
  tree.tree.AddEdge(1, 0, 0.6);  // polyline from the leaf to the junction
  tree.tree.AddEdge(0, 2, 0.5);
  tree.tree.AddEdge(0, 3, 0.5);
  tree.polylines = {{{0.3, 0.3, 0}, {0.3, 0, 0}, {0, 0, 0}},
                    {{0, 0, 0}, {-0.5, 0, 0}},
                    {{0, 0, 0}, {0, -0.5, 0}}};
  // From the junction: 0.1 to 0.2 along +X, mean 0.15.
  EXPECT_TRUE(PointsAlongPath(tree, 0, 1, 0.1, 0.2).isApprox(Eigen::Vector3d(0.15, 0, 0)));
  // Past the bend: 0.4 along is (0.3, 0.1, 0).
  EXPECT_TRUE(PointsAlongPath(tree, 0, 1, 0.4, 0.4).isApprox(Eigen::Vector3d(0.3, 0.1, 0)));
  // Across the junction, from leaf 2 to leaf 1: 0.6 along is (0.1, 0, 0).
  EXPECT_TRUE(PointsAlongPath(tree, 2, 1, 0.6, 0.6).isApprox(Eigen::Vector3d(0.1, 0, 0)));
  // Clamped at the far end; the path to itself is the vertex.
  EXPECT_TRUE(PointsAlongPath(tree, 0, 3, 2.0, 3.0).isApprox(Eigen::Vector3d(0, -0.5, 0)));
  EXPECT_TRUE(PointsAlongPath(tree, 1, 1, 0.1, 0.2).isApprox(Eigen::Vector3d(0.3, 0.3, 0)));
  EXPECT_THROW(PointsAlongPath(tree, 0, 4, 0.1, 0.2), std::invalid_argument);
}

TEST(SubjectTest, BranchVertexIsWhereTwoPathsPart) {
  // 0 - 1 - 2, and 2 forks to 3 and 4 (ids 10 + index: indices are used).
  SkeletonTree tree;
  for (int i = 0; i < 5; ++i) {
    tree.tree.AddVertex(10 + i, i == 2 ? "junction" : "leaf",
                        std::array<double, 3>{static_cast<double>(i), 0, 0});
  }
  tree.tree.AddEdge(10, 11, 1.0);
  tree.tree.AddEdge(11, 12, 1.0);
  tree.tree.AddEdge(12, 13, 1.0);
  tree.tree.AddEdge(12, 14, 1.0);
  EXPECT_EQ(BranchVertex(tree, 0, 3, 4), 2);  // a torso above the junction
  EXPECT_EQ(BranchVertex(tree, 2, 3, 4), 2);  // at it
  EXPECT_EQ(BranchVertex(tree, 0, 3, 1), 1);
  EXPECT_EQ(BranchVertex(tree, 0, 3, 3), 3);
  EXPECT_EQ(BranchVertex(tree, 3, 0, 4), 2);
  EXPECT_THROW(BranchVertex(tree, 0, 5, 4), std::invalid_argument);
  EXPECT_THROW(BranchVertex(tree, -1, 3, 4), std::invalid_argument);
}

TEST(SubjectTest, FacingAcrossHipsIsSignedByTheLegsAndTheHands) {
  // Torso junction 0 above crotch junction 1; the legs leave the crotch
  // along +X and -X (the hips 0.14 apart at 0.04 to 0.16 along), the hands
  // reach ahead (+Z) of their shoulders. Height 1.
  SkeletonTree tree;
  tree.tree.AddVertex(0, "junction", std::array<double, 3>{0, 1, 0});
  tree.tree.AddVertex(1, "junction", std::array<double, 3>{0, 0.5, 0});
  tree.tree.AddVertex(2, "leaf", std::array<double, 3>{0.1, -0.4, 0});
  tree.tree.AddVertex(3, "leaf", std::array<double, 3>{-0.1, -0.4, 0});
  tree.tree.AddVertex(4, "leaf", std::array<double, 3>{0.3, 0.8, 0.3});
  tree.tree.AddVertex(5, "leaf", std::array<double, 3>{-0.3, 0.8, 0.3});
  tree.tree.AddEdge(0, 1, 0.5);
  tree.tree.AddEdge(1, 2, 0.94);
  tree.tree.AddEdge(1, 3, 0.94);
  tree.tree.AddEdge(0, 4, 0.6);
  tree.tree.AddEdge(0, 5, 0.6);
  tree.polylines = {{{0, 1, 0}, {0, 0.5, 0}},
                    {{0, 0.5, 0}, {0.1, 0.4, 0}, {0.1, -0.4, 0}},
                    {{0, 0.5, 0}, {-0.1, 0.4, 0}, {-0.1, -0.4, 0}},
                    {{0, 1, 0}, {0.2, 1, 0}, {0.3, 0.8, 0.3}},
                    {{0, 1, 0}, {-0.2, 1, 0}, {-0.3, 0.8, 0.3}}};
  const Eigen::Vector3d up(0, 1, 0);
  const Eigen::Vector3d none = Eigen::Vector3d::Zero();
  // The hands alone: ahead is +Z.
  EXPECT_TRUE(FacingAcrossHips(tree, 1, 2, 3, 0, {4, 5}, up, 1.0, none)
                  .isApprox(Eigen::Vector3d(0, 0, 1)));
  // The feet's order does not matter.
  EXPECT_TRUE(FacingAcrossHips(tree, 1, 3, 2, 0, {4, 5}, up, 1.0, none)
                  .isApprox(Eigen::Vector3d(0, 0, 1)));
  // Legs that say -Z count 1; the hands, 3 x 0.3 each, outvote them.
  EXPECT_TRUE(FacingAcrossHips(tree, 1, 2, 3, 0, {4, 5}, up, 1.0, Eigen::Vector3d(0, 0, -1))
                  .isApprox(Eigen::Vector3d(0, 0, 1)));
  // Without hands the legs decide, and the result is across the hips, not
  // along the legs' hint; skipped hands (-1) do not count.
  EXPECT_TRUE(FacingAcrossHips(tree, 1, 2, 3, 0, {-1}, up, 1.0, Eigen::Vector3d(0.6, 0, -0.8))
                  .isApprox(Eigen::Vector3d(0, 0, -1)));
  // No vote, or hips closer than 0.05 x height (a height of 10): nothing.
  EXPECT_EQ(FacingAcrossHips(tree, 1, 2, 3, 0, {}, up, 1.0, none), none);
  EXPECT_EQ(FacingAcrossHips(tree, 1, 2, 3, 0, {4, 5}, up, 10.0, none), none);
  EXPECT_THROW(FacingAcrossHips(tree, 1, 2, 9, 0, {4, 5}, up, 1.0, none), std::invalid_argument);
  EXPECT_THROW(FacingAcrossHips(tree, 1, 2, 3, 0, {7}, up, 1.0, none), std::invalid_argument);
}

TEST(SubjectTest, PeaksAreTheHighestPointsOfTheirPartOfTheSurface) {
  // A strip of vertices 0..6 along x (faces joining each pair to a vertex
  // 7 far below), heights 0.5 0.9 0.6 1.0 0.7 0.8 0.3: the crown is vertex
  // 3 (prominence 1.0 - (-1) = 2: the mesh's extent), vertex 1 rises 0.3
  // above the pass at vertex 2 (0.6), vertex 5 0.1 above vertex 4.
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> mesh(8, 3);
  const double heights[] = {0.5, 0.9, 0.6, 1.0, 0.7, 0.8, 0.3};
  for (int i = 0; i < 7; ++i) mesh.row(i) << i, heights[i], 0;
  mesh.row(7) << 3, -1, 0;
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> faces(6, 3);
  for (int i = 0; i < 6; ++i) faces.row(i) << i, i + 1, 7;
  // Each mesh vertex collapsed into its own skeleton vertex, 0.2 below it.
  CurveSkeleton skeleton;
  for (int i = 0; i < 8; ++i) {
    skeleton.positions.push_back(mesh.row(i).transpose() - Eigen::Vector3d(0, 0.2, 0));
    skeleton.radius.push_back(0.2);
    skeleton.mesh_vertices.push_back({i});
  }
  const Eigen::Vector3d up(0, 1, 0);
  const std::vector<ShapePeak> all = FindPeaks(skeleton, mesh, faces, up, 1.0, 0.05);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_TRUE(all[0].point.isApprox(Eigen::Vector3d(3, 1, 0)));
  EXPECT_NEAR(all[0].prominence, 2.0, 1e-12);
  EXPECT_TRUE(all[1].point.isApprox(Eigen::Vector3d(1, 0.9, 0)));
  EXPECT_NEAR(all[1].prominence, 0.3, 1e-12);
  EXPECT_TRUE(all[2].point.isApprox(Eigen::Vector3d(5, 0.8, 0)));
  EXPECT_NEAR(all[2].prominence, 0.1, 1e-12);
  // The leaf 0.04 x height below (towards the skeleton vertex), the
  // skeleton vertex and its radius.
  EXPECT_TRUE(all[0].leaf.isApprox(Eigen::Vector3d(3, 0.96, 0)));
  EXPECT_TRUE(all[0].at.isApprox(Eigen::Vector3d(3, 0.8, 0)));
  EXPECT_DOUBLE_EQ(all[0].at_radius, 0.2);
  // The bound leaves out the lesser ones; the crown always stays.
  EXPECT_EQ(FindPeaks(skeleton, mesh, faces, up, 1.0, 0.2).size(), 2u);
  EXPECT_EQ(FindPeaks(skeleton, mesh, faces, up, 1.0, 5.0).size(), 1u);
  // A peak that no skeleton vertex took is left out.
  skeleton.mesh_vertices[3].clear();
  const std::vector<ShapePeak> untaken = FindPeaks(skeleton, mesh, faces, up, 1.0, 0.05);
  ASSERT_EQ(untaken.size(), 2u);
  EXPECT_TRUE(untaken[0].point.isApprox(Eigen::Vector3d(1, 0.9, 0)));
  EXPECT_TRUE(FindPeaks(skeleton, Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>(),
                        Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>(), up, 1.0, 0.05)
                  .empty());
  // Two summits of the same height: the crown is one of them, and the
  // other rises 0.5 above the pass between them.
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> twin(4, 3);
  twin << 0, 1, 0, 1, 0.5, 0, 2, 1, 0, 1, -1, 0;
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> twin_faces(2, 3);
  twin_faces << 1, 2, 3, 0, 1, 3;  // the pass meets the crown's region last
  CurveSkeleton twin_skeleton;
  for (int i = 0; i < 4; ++i) {
    twin_skeleton.positions.push_back(twin.row(i).transpose());
    twin_skeleton.radius.push_back(0.1);
    twin_skeleton.mesh_vertices.push_back({i});
  }
  const std::vector<ShapePeak> twins = FindPeaks(twin_skeleton, twin, twin_faces, up, 1.0, 0.05);
  ASSERT_EQ(twins.size(), 2u);
  EXPECT_NEAR(twins[0].prominence, 2.0, 1e-12);
  EXPECT_NEAR(twins[1].prominence, 0.5, 1e-12);
  faces(2, 1) = 9;
  EXPECT_THROW(FindPeaks(skeleton, mesh, faces, up, 1.0, 0.05), std::invalid_argument);
}

TEST(SubjectTest, APeakGetsALeafOnlyWhereNoLeafReachesIt) {
  // Height 1, up +Y. A neck junction at (0, 0.8) with a hand's branch to
  // (0.15, 0.95) (radius 0.03) and the body down to (0, 0.2); the crown,
  // (0, 1, 0), collapsed into the skeleton point (0, 0.85) of the hand's
  // branch, radius 0.1: a head with no leaf of its own.
  ShapePeak crown;
  crown.point = {0, 1, 0};
  crown.at = {0, 0.85, 0};
  crown.at_radius = 0.1;
  crown.leaf = {0, 0.96, 0};
  SkeletonTree tree;
  tree.tree.AddVertex(0, "junction", std::array<double, 3>{0, 0.8, 0});
  tree.tree.AddVertex(1, "leaf", std::array<double, 3>{0.15, 0.95, 0});
  tree.tree.AddVertex(2, "leaf", std::array<double, 3>{0, 0.2, 0});
  tree.tree.AddEdge(0, 1, 0.2);
  tree.tree.AddEdge(0, 2, 0.6);
  tree.polylines = {{{0, 0.8, 0}, {0, 0.85, 0}, {0.15, 0.95, 0}}, {{0, 0.8, 0}, {0, 0.2, 0}}};
  tree.radius = {0.12, 0.03, 0.05};
  // The hand's leaf is 0.16 from the crown, more than its radius + 0.03.
  SkeletonTree grown = tree;
  ASSERT_TRUE(AddPeakLeaf(crown, 1.0, &grown));
  ASSERT_EQ(grown.added_leaves.size(), 1u);
  const int leaf = grown.tree.IndexOf(grown.added_leaves[0]);
  ASSERT_GE(leaf, 0);
  EXPECT_TRUE(ToEigen(*grown.tree.Vertex(leaf).position).isApprox(crown.leaf));
  EXPECT_DOUBLE_EQ(grown.radius[leaf], 0.0);
  EXPECT_TRUE(grown.tree.Check());
  EXPECT_EQ(grown.tree.NumVertices(), 5);  // a junction at (0, 0.85) and the leaf
  // Once added, the leaf reaches the peak: a second call adds nothing.
  EXPECT_FALSE(AddPeakLeaf(crown, 1.0, &grown));
  // A leaf within its radius + 0.03 of the crown reaches it: nothing added.
  tree.tree = WeightedTree();
  tree.tree.AddVertex(0, "junction", std::array<double, 3>{0, 0.8, 0});
  tree.tree.AddVertex(1, "leaf", std::array<double, 3>{0, 0.93, 0});
  tree.tree.AddVertex(2, "leaf", std::array<double, 3>{0, 0.2, 0});
  tree.tree.AddEdge(0, 1, 0.13);
  tree.tree.AddEdge(0, 2, 0.6);
  tree.polylines = {{{0, 0.8, 0}, {0, 0.93, 0}}, {{0, 0.8, 0}, {0, 0.2, 0}}};
  tree.radius = {0.12, 0.05, 0.05};  // 0.07 from the crown, radius 0.05
  SkeletonTree kept = tree;
  EXPECT_FALSE(AddPeakLeaf(crown, 1.0, &kept));
  EXPECT_EQ(kept.tree.NumVertices(), 3);
  EXPECT_TRUE(kept.added_leaves.empty());
}

TEST(SubjectTest, AGroundContactsLeafIsTheCentreOfTheBallOnItsSole) {
  // A sphere of radius 0.5 resting on y = 0 on one of its vertices: the
  // largest ball resting there is the sphere itself.
  TriangleMesh sphere = testing_meshes::MakeIcosphere(3, 0.5);
  const Eigen::Matrix3d turn =
      Eigen::Quaterniond::FromTwoVectors(sphere.vertices.row(0).transpose(),
                                         -Eigen::Vector3d::UnitY())
          .toRotationMatrix();
  for (Eigen::Index v = 0; v < sphere.vertices.rows(); ++v) {
    sphere.vertices.row(v) =
        (turn * sphere.vertices.row(v).transpose() + Eigen::Vector3d(0, 0.5, 0)).transpose();
  }
  CurveSkeleton skeleton;  // one vertex at the centre took the whole surface
  skeleton.positions = {Eigen::Vector3d(0, 0.5, 0)};
  skeleton.radius = {0.5};
  skeleton.mesh_vertices.resize(1);
  for (int v = 0; v < sphere.NumVertices(); ++v) skeleton.mesh_vertices[0].push_back(v);
  for (const Eigen::Vector3d& up : {Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 2, 0)}) {
    const std::vector<ShapePeak> contacts =
        FindGroundContacts(skeleton, sphere.vertices, sphere.faces, up, 1.2, 0.05);
    ASSERT_EQ(contacts.size(), 1u);
    EXPECT_EQ(contacts[0].vertex, 0);
    EXPECT_LT(contacts[0].point.norm(), 1e-12);
    EXPECT_NEAR(contacts[0].prominence, 1.0, 1e-12);
    EXPECT_NEAR(contacts[0].leaf_radius, 0.5, 1e-9);
    EXPECT_LT((contacts[0].leaf - Eigen::Vector3d(0, 0.5, 0)).norm(), 1e-9);
    EXPECT_TRUE(contacts[0].at.isApprox(Eigen::Vector3d(0, 0.5, 0)));
  }
  // The ball is at most the height across.
  const std::vector<ShapePeak> small =
      FindGroundContacts(skeleton, sphere.vertices, sphere.faces, Eigen::Vector3d::UnitY(), 0.6,
                         0.05);
  ASSERT_EQ(small.size(), 1u);
  EXPECT_NEAR(small[0].leaf_radius, 0.3, 1e-12);
  EXPECT_LT((small[0].leaf - Eigen::Vector3d(0, 0.3, 0)).norm(), 1e-12);
  sphere.faces(5, 2) = sphere.NumVertices();
  EXPECT_THROW(FindGroundContacts(skeleton, sphere.vertices, sphere.faces,
                                  Eigen::Vector3d::UnitY(), 1.2, 0.05),
               std::invalid_argument);
}

TEST(SubjectTest, AStandingSubjectsGroundContactsAreInItsFeet) {
  const SyntheticHuman human = MakeSyntheticHuman(NamedPose("standing"), BodyShape());
  CurveSkeleton skeleton;  // one vertex took the whole surface
  skeleton.positions = {Eigen::Vector3d(0, 0.5 * human.height, 0)};
  skeleton.radius = {0.1};
  skeleton.mesh_vertices.resize(1);
  for (int v = 0; v < human.mesh.NumVertices(); ++v) skeleton.mesh_vertices[0].push_back(v);
  const std::vector<ShapePeak> contacts =
      FindGroundContacts(skeleton, human.mesh.vertices, human.mesh.faces, human.up,
                         human.height, 0.05 * human.height);
  // The two soles first (the lowest point, then the other foot, a leg's
  // length up to the crotch); each leaf inside its own foot: within 0.03 x
  // height of its ankle-to-toe segment, its ball as thick as a foot.
  ASSERT_GE(contacts.size(), 2u);
  std::set<std::string> feet;
  for (int c = 0; c < 2; ++c) {
    const ShapePeak& contact = contacts[c];
    std::string nearest;
    double distance = std::numeric_limits<double>::infinity();
    for (const Extremity& e : human.extremities) {
      const Eigen::Vector3d axis = e.tip - e.base;
      const double t = std::clamp((contact.leaf - e.base).dot(axis) / axis.squaredNorm(), 0.0, 1.0);
      const double d = (contact.leaf - (e.base + t * axis)).norm();
      if (d < distance) {
        distance = d;
        nearest = e.name;
      }
    }
    EXPECT_EQ(ExtremityType(nearest), "foot") << c << ": " << contact.leaf.transpose();
    EXPECT_LT(distance, 0.03 * human.height) << nearest;
    EXPECT_GT(contact.leaf_radius, 0.005 * human.height);
    EXPECT_LT(contact.leaf_radius, 0.05 * human.height);
    EXPECT_NEAR((contact.leaf - contact.point).dot(human.up), contact.leaf_radius, 1e-9);
    EXPECT_GT(contact.prominence, 0.3 * human.height);
    feet.insert(nearest);
  }
  EXPECT_EQ(feet.size(), 2u);
}

TEST(SubjectTest, GroundContactLeavesHangFromTheGivenPoint) {
  // A junction at (0, 1) with a head above and two arms; two contacts.
  SkeletonTree tree;
  tree.tree.AddVertex(0, "junction", std::array<double, 3>{0, 1, 0});
  tree.tree.AddVertex(1, "leaf", std::array<double, 3>{0, 1.5, 0});
  tree.tree.AddVertex(2, "leaf", std::array<double, 3>{1, 1, 0});
  tree.tree.AddVertex(3, "leaf", std::array<double, 3>{-1, 1, 0});
  for (int leaf = 1; leaf <= 3; ++leaf) tree.tree.AddEdge(0, leaf, leaf == 1 ? 0.5 : 1.0);
  tree.polylines = {{{0, 1, 0}, {0, 1.5, 0}}, {{0, 1, 0}, {1, 1, 0}}, {{0, 1, 0}, {-1, 1, 0}}};
  tree.radius = {0.4, 0.2, 0.1, 0.1};
  std::vector<ShapePeak> contacts(2);
  contacts[0].point = {0.5, 0, 0};
  contacts[0].leaf = {0.5, 0.3, 0};
  contacts[0].leaf_radius = 0.3;
  contacts[1].point = {-0.5, 0, 0};
  contacts[1].leaf = {-0.5, 0.25, 0};
  contacts[1].leaf_radius = 0.25;
  SkeletonTree grounded = tree;
  const std::vector<int> added =
      AddGroundContactLeaves(contacts, Eigen::Vector3d(0, 1, 0), 0.4, &grounded);
  ASSERT_EQ(added.size(), 2u);
  EXPECT_EQ(grounded.added_leaves, added);
  EXPECT_EQ(grounded.tree.NumVertices(), 6);
  const std::vector<std::vector<TreeNeighbor>> adjacency = grounded.tree.Adjacency();
  EXPECT_EQ(adjacency[grounded.tree.IndexOf(0)].size(), 5u);  // hung from the junction
  for (int c = 0; c < 2; ++c) {
    const int index = grounded.tree.IndexOf(added[c]);
    ASSERT_GE(index, 0);
    ASSERT_EQ(adjacency[index].size(), 1u);
    EXPECT_EQ(grounded.tree.Vertex(adjacency[index][0].vertex).id, 0);
    EXPECT_TRUE(ToEigen(*grounded.tree.Vertex(index).position).isApprox(contacts[c].leaf));
    EXPECT_DOUBLE_EQ(grounded.radius[index], contacts[c].leaf_radius);
    EXPECT_NEAR(grounded.tree.Edge(adjacency[index][0].edge).weight,
                (contacts[c].leaf - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);
  }
  // The tree's own vertices stay as they were.
  for (int id = 0; id <= 3; ++id) {
    EXPECT_EQ(grounded.tree.Vertex(grounded.tree.IndexOf(id)).position,
              tree.tree.Vertex(tree.tree.IndexOf(id)).position);
  }
  // A tree without edges is left alone.
  SkeletonTree lone;
  lone.tree.AddVertex(0, "isolated", std::array<double, 3>{0, 0, 0});
  lone.radius = {0.1};
  EXPECT_TRUE(AddGroundContactLeaves(contacts, Eigen::Vector3d::Zero(), 0.1, &lone).empty());
  EXPECT_EQ(lone.tree.NumVertices(), 1);
}

TEST(SubjectTest, LeavesNearCuts) {
  // A loop cut at (0, 1.5, 0) left leaves at 0.02 and 0.03 from it; another
  // leaf is 0.2 away, and the junction (not a leaf) sits on the cut.
  SkeletonTree tree;
  tree.tree.AddVertex(4, "junction", std::array<double, 3>{0, 1.5, 0});
  tree.tree.AddVertex(7, "leaf", std::array<double, 3>{0.02, 1.5, 0});
  tree.tree.AddVertex(5, "leaf", std::array<double, 3>{0, 1.53, 0});
  tree.tree.AddVertex(6, "leaf", std::array<double, 3>{0, 1.3, 0});
  tree.tree.AddEdge(4, 7, 0.02);
  tree.tree.AddEdge(4, 5, 0.03);
  tree.tree.AddEdge(4, 6, 0.2);
  EXPECT_TRUE(LeavesNearCuts(tree, 0.07).empty());  // no cut, nothing
  tree.cuts = {{0, 1.5, 0}};
  EXPECT_EQ(LeavesNearCuts(tree, 0.07), (std::vector<int>{7, 5}));
  EXPECT_EQ(LeavesNearCuts(tree, 0.025), (std::vector<int>{7}));
  EXPECT_EQ(LeavesNearCuts(tree, 0.25), (std::vector<int>{7, 5, 6}));
}

TEST(SubjectTest, SpursBesideCutLeaves) {
  // The torso's junction 10 carries the head, the crotch, one free hand and
  // a folded arm forking at junction 11 into a thick elbow point (14), the
  // hand (15, which a loop cut opened: the cut is at it) and a thin twig
  // (17).
  SkeletonTree tree;
  tree.tree.AddVertex(10, "junction", std::array<double, 3>{0, 1.3, 0});
  tree.tree.AddVertex(11, "junction", std::array<double, 3>{-0.2, 1.3, 0});
  tree.tree.AddVertex(12, "leaf", std::array<double, 3>{0, 1.7, 0});
  tree.tree.AddVertex(13, "leaf", std::array<double, 3>{0, 0.8, 0});
  tree.tree.AddVertex(14, "leaf", std::array<double, 3>{-0.35, 1.3, 0});
  tree.tree.AddVertex(15, "leaf", std::array<double, 3>{-0.1, 1.25, 0.1});
  tree.tree.AddVertex(16, "leaf", std::array<double, 3>{0.5, 1.3, 0});
  tree.tree.AddVertex(17, "leaf", std::array<double, 3>{-0.2, 1.1, 0});
  for (const auto& [u, v] : std::vector<std::pair<int, int>>{
           {10, 11}, {10, 12}, {10, 13}, {10, 16}, {11, 14}, {11, 15}, {11, 17}}) {
    tree.tree.AddEdge(u, v, 0.2);
  }
  tree.radius = {0.1, 0.06, 0.1, 0.1, 0.05, 0.04, 0.02, 0.01};
  EXPECT_TRUE(SpursBesideCutLeaves(tree, 0.04, 0.03).empty());  // no cut
  tree.cuts = {{-0.1, 1.25, 0.11}};
  EXPECT_EQ(SpursBesideCutLeaves(tree, 0.04, 0.03), (std::vector<int>{14}));
  EXPECT_EQ(SpursBesideCutLeaves(tree, 0.04, 0.005), (std::vector<int>{14, 17}));
  EXPECT_TRUE(SpursBesideCutLeaves(tree, 0.04, 0.06).empty());  // the elbow too thin
  EXPECT_TRUE(SpursBesideCutLeaves(tree, 0.005, 0.03).empty());  // the hand off the cut
  // A cut at the free hand instead: the thick leaves beside it on junction
  // 10 (head, crotch) count, the hand itself (at the cut) never does.
  tree.cuts = {{0.5, 1.31, 0}};
  EXPECT_EQ(SpursBesideCutLeaves(tree, 0.04, 0.03), (std::vector<int>{12, 13}));
}

TEST(SubjectTest, CutLeafPositionStepsBackFromACut) {
  // The torso's vertex at (0, 1), the head's leaf at (0, 1.3) with radius
  // 0.1, its branch straight down; a hand elsewhere. Ids differ from
  // indices (index i has id 10 + i).
  SkeletonTree tree;
  tree.tree.AddVertex(10, "junction", std::array<double, 3>{0, 1, 0});
  tree.tree.AddVertex(11, "leaf", std::array<double, 3>{0, 1.3, 0});
  tree.tree.AddVertex(12, "leaf", std::array<double, 3>{0.5, 1, 0});
  tree.tree.AddVertex(13, "leaf", std::array<double, 3>{0, 0, 0});
  tree.tree.AddEdge(11, 10, 0.3);  // polyline from the head down
  tree.tree.AddEdge(10, 12, 0.5);
  tree.tree.AddEdge(10, 13, 1.0);
  tree.polylines = {{{0, 1.3, 0}, {0, 1.15, 0}, {0, 1, 0}},
                    {{0, 1, 0}, {0.5, 1, 0}},
                    {{0, 1, 0}, {0, 0, 0}}};
  tree.radius = {0.15, 0.1, 0.02, 0.03};
  EXPECT_TRUE(CutLeafPosition(tree, 1, 0, 0.08).isApprox(Eigen::Vector3d(0, 1.3, 0)));  // no cut
  tree.cuts = {{0.5, 1, 0}};  // a cut at the hand
  EXPECT_TRUE(CutLeafPosition(tree, 1, 0, 0.08).isApprox(Eigen::Vector3d(0, 1.3, 0)));
  // ... where the hand's label steps back by the hand's radius, towards
  // the torso.
  EXPECT_TRUE(CutLeafPosition(tree, 2, 0, 0.08).isApprox(Eigen::Vector3d(0.48, 1, 0)));
  tree.cuts = {{0.05, 1.32, 0}};  // a cut at the head: one radius back
  EXPECT_TRUE(CutLeafPosition(tree, 1, 0, 0.08).isApprox(Eigen::Vector3d(0, 1.2, 0)));
  EXPECT_TRUE(CutLeafPosition(tree, 1, 0, 0.03).isApprox(Eigen::Vector3d(0, 1.3, 0)));
  // A radius longer than the branch: no further than the torso's vertex.
  tree.radius[1] = 0.5;
  EXPECT_TRUE(CutLeafPosition(tree, 1, 0, 0.08).isApprox(Eigen::Vector3d(0, 1, 0)));
  EXPECT_THROW(CutLeafPosition(tree, 7, 0, 0.08), std::invalid_argument);
}

TEST(SubjectTest, KneeBendPointsWhereTheKneeGoes) {
  // Crotch at (0, 1, 0); one leg bends its knee forward (+Z) by 0.1, the
  // other runs straight to its foot. Height 2: hip 0.1 along, ankle 0.12
  // before the end.
  SkeletonTree tree;
  tree.tree.AddVertex(0, "junction", std::array<double, 3>{0, 1, 0});
  tree.tree.AddVertex(1, "leaf", std::array<double, 3>{0.1, 0, 0});
  tree.tree.AddVertex(2, "leaf", std::array<double, 3>{-0.1, 0, 0});
  tree.tree.AddVertex(3, "leaf", std::array<double, 3>{0, 2, 0});
  tree.tree.AddEdge(0, 1, 1.03);
  tree.tree.AddEdge(2, 0, 1.0);  // polyline from the foot up
  tree.tree.AddEdge(0, 3, 1.0);
  tree.polylines = {{{0, 1, 0}, {0.1, 0.9, 0}, {0.1, 0.5, 0.1}, {0.1, 0.1, 0}, {0.1, 0, 0}},
                    {{-0.1, 0, 0}, {-0.05, 0.5, 0}, {0, 1, 0}},
                    {{0, 1, 0}, {0, 2, 0}}};
  const Eigen::Vector3d bent = KneeBend(tree, 0, 1, {0, 1, 0}, 2.0);
  EXPECT_NEAR(bent.y(), 0.0, 1e-12);
  EXPECT_GT(bent.z(), 0.09);
  EXPECT_NEAR(bent.x(), 0.0, 0.02);
  EXPECT_LT(KneeBend(tree, 0, 2, {0, 1, 0}, 2.0).norm(), 1e-9);
  // Too short a path for a leg (the head's, 1 long: under 0.31 x 4).
  EXPECT_LT(KneeBend(tree, 0, 3, {0, 1, 0}, 4.0).norm(), 1e-12);
  EXPECT_THROW(KneeBend(tree, 0, 9, {0, 1, 0}, 2.0), std::invalid_argument);
}

TEST(SubjectTest, AnkleBendGivesTheLeftHoweverTheLegIsPitched) {
  // Height 1, up +Y, facing +Z: the subject's left is +X. Three legs from
  // a crotch at (0, 0.5, 0), each polyline from the toe up to the crotch:
  // standing (foot flat, toes ahead); the front leg of the splits (the leg
  // along +Z on the floor, the foot pointed, its toes 30 degrees up
  // from the shin's line); the back leg (along -Z, toes 30 degrees down
  // from its line: a foot turns towards the front of its shin).
  // Truth: the left is the axis the shin and the foot turn about, +X in
  // all three, whichever way the foot points on the floor.
  const auto rotate_about_x = [](const Eigen::Vector3d& v, double degrees) {
    return Eigen::Vector3d(Eigen::AngleAxisd(degrees * M_PI / 180, Eigen::Vector3d::UnitX()) * v);
  };
  const Eigen::Vector3d crotch(0, 0.5, 0);
  const auto leg = [&](const Eigen::Vector3d& ankle, double foot_turn) {
    const Eigen::Vector3d shin = (ankle - crotch).normalized();
    const Eigen::Vector3d toe = ankle + 0.12 * rotate_about_x(shin, foot_turn);
    return std::vector<Eigen::Vector3d>{toe, ankle, 0.5 * (ankle + crotch), crotch};
  };
  SkeletonTree tree;
  tree.tree.AddVertex(0, "junction", std::array<double, 3>{0, 0.5, 0});
  const std::vector<std::vector<Eigen::Vector3d>> legs = {
      leg({0, 0.05, 0}, -90),     // standing: the foot 90 degrees forward of the shin
      leg({0, 0.05, 0.45}, -30),  // splits, front leg: toes up
      leg({0, 0.05, -0.45}, -30),  // splits, back leg: toes down
      {{0, 0.4, 0.05}, {0, 0.45, 0}, {0, 0.5, 0}}};  // a stub 0.12 long
  for (int i = 0; i < static_cast<int>(legs.size()); ++i) {
    const Eigen::Vector3d toe = legs[i].front();
    tree.tree.AddVertex(i + 1, "leaf", std::array<double, 3>{toe.x(), toe.y(), toe.z()});
    tree.tree.AddEdge(i + 1, 0, 1.0);
    tree.polylines.push_back(legs[i]);
  }
  for (int foot = 1; foot <= 3; ++foot) {
    const Eigen::Vector3d bend = AnkleBend(tree, foot, 0, {0, 1, 0}, 1.0);
    EXPECT_NEAR(bend.y(), 0.0, 1e-12) << "leg " << foot;
    EXPECT_GT(bend.x(), 0.004) << "leg " << foot;
    EXPECT_NEAR(bend.z() / bend.x(), 0.0, 1e-9) << "leg " << foot;
    // The other way round (a right-handed mirror: the subject faces -Z)
    // gives the other left.
    SkeletonTree mirrored = tree;
    for (std::vector<Eigen::Vector3d>& polyline : mirrored.polylines) {
      for (Eigen::Vector3d& p : polyline) p.z() = -p.z();
    }
    EXPECT_LT(AnkleBend(mirrored, foot, 0, {0, 1, 0}, 1.0).x(), -0.004) << "leg " << foot;
  }
  // A foot whose toes continue the shin's line gives nothing; a path under
  // 0.3 x height is no leg.
  SkeletonTree straight = tree;
  straight.polylines[0] = leg({0, 0.05, 0}, 0);
  EXPECT_LT(AnkleBend(straight, 1, 0, {0, 1, 0}, 1.0).norm(), 1e-12);
  EXPECT_LT(AnkleBend(tree, 4, 0, {0, 1, 0}, 1.0).norm(), 1e-12);
  EXPECT_THROW(AnkleBend(tree, 9, 0, {0, 1, 0}, 1.0), std::invalid_argument);
}

TEST(SubjectTest, ExtentAlongUp) {
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> points(3, 3);
  points << 0, 0.1, 0, 1, 1.9, 0, 0, 0.5, 3;
  EXPECT_NEAR(ExtentAlong(points, {0, 2, 0}), 1.8, 1e-12);
  EXPECT_NEAR(ExtentAlong(points, {0, 0, 1}), 3.0, 1e-12);
}

TEST(LabelsIoTest, InspectRejectsWhatIsNotLabelsJson) {
  EXPECT_THROW(InspectLabelsJson("{", "a.json"), std::invalid_argument);
  EXPECT_THROW(InspectLabelsJson("{\"schema_version\": 2}", "a.json"), std::invalid_argument);
  EXPECT_THROW(InspectLabelsJson("[1, 2]", "a.json"), std::invalid_argument);
  try {
    InspectLabelsJson("{\"schema_version\": 1}", "b.json");
    FAIL();
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("b.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace poseinit

namespace poseinit {
namespace {

// The real meshes of ../shared/data through LabelMesh, scored against their
// joints files (ReadGroundTruth). Skips where the folder is absent.
class SharedMeshTest : public ::testing::TestWithParam<std::string> {};

// Blobs, with why: their left and right are a guess, so the test asserts
// success (every extremity of its type) but only prints whether the sides
// came out right; and their flow may end without a junction, one clear
// error.
const std::map<std::string, std::string>& Blobs() {
  static const std::map<std::string, std::string> blobs = {
      {"greenman/greenman_joints.json",
       "a cartoon blob, its feet lobes of its body that are as long front to back as they "
       "are wide: the facing comes out 70-80 degrees off, so the sides are a guess (give "
       "--facing)"},
  };
  return blobs;
}

TEST_P(SharedMeshTest, LabelledCorrectlyWithSides) {
  const std::string joints = std::string(POSEINIT_SHARED_DATA) + "/" + GetParam();
  if (!std::filesystem::exists(joints)) {
    GTEST_SKIP() << joints << " is absent (../shared/data is only beside the repository "
                 << "for development and CI)";
  }
  const GroundTruth truth = ReadGroundTruth(joints);
  const TriangleMesh mesh = ReadMesh(truth.mesh);
  LabelOptions options;
  options.mesh_prep.repair = true;
  const auto blob = Blobs().find(GetParam());
  LabelResult result;
  try {
    result = LabelMesh(mesh, truth.mesh, options);
  } catch (const std::invalid_argument& error) {
    // Greenman's flow can end in 2 or 3 end points (MeshPrepTest): with no
    // junction, one clear error (not seen in about 200 evaluate runs).
    ASSERT_NE(blob, Blobs().end()) << error.what();
    EXPECT_NE(std::string(error.what()).find("no junction"), std::string::npos)
        << error.what();
    std::cout << GetParam() << ": this run's skeleton has no junction: " << error.what() << "\n";
    return;
  }
  ExpectConsistent(result);
  const FrameScore score = ScoreFrame(truth, PredictionsOf(result));
  EXPECT_FALSE(result.confidence.poor_fit) << result.confidence.relative_cost;
  const std::string facing = "; facing " + std::to_string(result.subject.facing.x()) + "," +
                             std::to_string(result.subject.facing.z()) + " agreement " +
                             std::to_string(result.confidence.facing_agreement);
  EXPECT_TRUE(score.success) << Describe(score) << facing;
  if (blob != Blobs().end()) {
    std::cout << GetParam() << ": sides " << (score.side_correct ? "right" : "wrong")
              << " (not asserted: " << blob->second << ")\n";
    return;
  }
  EXPECT_TRUE(score.side_correct) << Describe(score) << facing;
}

INSTANTIATE_TEST_SUITE_P(
    Shared, SharedMeshTest,
    ::testing::Values("makehuman/makehuman_joints.json", "cesium_man/cesium_man_joints.json",
                      "cesium_man/cesium_man_t0.50_joints.json",
                      "cesium_man/cesium_man_t1.00_joints.json",
                      "cesium_man/cesium_man_t1.50_joints.json",
                      "rigged_figure/rigged_figure_joints.json",
                      "rigged_figure/rigged_figure_t0.60_joints.json",
                      "greenman/greenman_joints.json"),
    [](const ::testing::TestParamInfo<std::string>& info) {
      std::string name = info.param.substr(info.param.find('/') + 1);
      name = name.substr(0, name.find("_joints"));
      for (char& c : name) {
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      }
      return name;
    });

}  // namespace
}  // namespace poseinit

// Copyright poseinit authors.
#include "poseinit/visualhull/synthetic_human.h"

#include <gtest/gtest.h>

#include <limits>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "poseinit/visualhull/mesh_check.h"

namespace poseinit {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kHeight = 1.75;
constexpr int kNumRandomSeeds = 20;

// Generalised winding number of the closed mesh around p (Van Oosterom and
// Strackee's solid angles): 1 inside, 0 outside.
double WindingNumber(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double total = 0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d a = Eigen::Vector3d(mesh.vertices.row(mesh.faces(f, 0))) - p;
    const Eigen::Vector3d b = Eigen::Vector3d(mesh.vertices.row(mesh.faces(f, 1))) - p;
    const Eigen::Vector3d c = Eigen::Vector3d(mesh.vertices.row(mesh.faces(f, 2))) - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double numerator = a.dot(b.cross(c));
    const double denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    total += 2 * std::atan2(numerator, denominator);
  }
  return total / (4 * kPi);
}

// Every directed edge once and its reverse once.
bool ConsistentlyOriented(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    for (int c = 0; c < 3; ++c) ++directed[{mesh.faces(f, c), mesh.faces(f, (c + 1) % 3)}];
  }
  for (const auto& [edge, count] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    if (count != 1 || reverse == directed.end() || reverse->second != 1) return false;
  }
  return true;
}

// Subjects are generated once per name ("tpose", "random7") and shared.
const SyntheticHuman& Subject(const std::string& name) {
  static std::map<std::string, std::unique_ptr<SyntheticHuman>> cache;
  auto& slot = cache[name];
  if (!slot) {
    const BodyPose pose = name.rfind("random", 0) == 0
                              ? RandomPose(static_cast<uint32_t>(std::stoul(name.substr(6))))
                              : NamedPose(name);
    slot = std::make_unique<SyntheticHuman>(MakeSyntheticHuman(pose, BodyShape()));
  }
  return *slot;
}

std::vector<std::string> AllSubjects() {
  std::vector<std::string> names = NamedPoseNames();
  for (int seed = 1; seed <= kNumRandomSeeds; ++seed) {
    names.push_back("random" + std::to_string(seed));
  }
  return names;
}

TEST(SyntheticHuman, EverySubjectIsAClosedManifoldOfOneComponent) {
  for (const std::string& name : AllSubjects()) {
    const SyntheticHuman& human = Subject(name);
    const MeshTopology topology = AnalyzeMesh(human.mesh);
    EXPECT_TRUE(topology.IsClosedManifold()) << name << ": " << topology.Describe();
    EXPECT_EQ(topology.num_components, 1) << name << ": " << topology.Describe();
    EXPECT_EQ(topology.num_degenerate_faces, 0) << name << ": " << topology.Describe();
    EXPECT_TRUE(ConsistentlyOriented(human.mesh)) << name;
    EXPECT_GT(MeshVolume(human.mesh), 0.03) << name;  // m^3, outward faces
    EXPECT_GE(human.mesh.NumVertices(), 3000) << name;
    EXPECT_LE(human.mesh.NumVertices(), 20000) << name;
  }
}

TEST(SyntheticHuman, UprightPosesAreAsTallAsRequested) {
  for (const char* name : {"tpose", "apose", "standing", "hands_on_hips"}) {
    const SyntheticHuman& human = Subject(name);
    EXPECT_NEAR(human.extent_along_up, kHeight, 0.01 * kHeight) << name;
    const Eigen::VectorXd along = human.mesh.vertices * human.up;
    EXPECT_NEAR(along.minCoeff(), 0.0, 1e-12) << name << ": soles on the floor";
    EXPECT_NEAR(along.maxCoeff() - along.minCoeff(), human.extent_along_up, 1e-12);
    EXPECT_EQ(human.height, kHeight);
  }
  // Other heights and proportions: the standing height is still the request.
  BodyShape long_legs;
  long_legs.thigh = 0.30;
  long_legs.shin = 0.29;
  long_legs.girth = 1.2;
  for (double height : {1.2, 2.0}) {
    SyntheticHumanOptions options;
    options.height = height;
    const SyntheticHuman human = MakeSyntheticHuman(NamedPose("standing"), long_legs, options);
    EXPECT_NEAR(human.extent_along_up, height, 0.01 * height);
    EXPECT_EQ(AnalyzeMesh(human.mesh).num_components, 1);
  }
}

TEST(SyntheticHuman, EveryPoseRestsOnTheFloorBelowItsHeight) {
  for (const std::string& name : AllSubjects()) {
    const SyntheticHuman& human = Subject(name);
    const Eigen::VectorXd along = human.mesh.vertices * human.up;
    EXPECT_NEAR(along.minCoeff(), 0.0, 1e-12) << name;
    // Crown height: at most the standing height, at least a deep crouch.
    const double crown = human.FindExtremity("head").tip.dot(human.up);
    EXPECT_LE(crown, 1.01 * kHeight) << name;
    EXPECT_GE(crown, 0.6 * kHeight) << name;
  }
}

TEST(SyntheticHuman, ExtremitiesAndJointsLieInsideTheMesh) {
  for (const std::string& name : AllSubjects()) {
    const SyntheticHuman& human = Subject(name);
    ASSERT_EQ(human.extremities.size(), 5u);
    const char* expected[] = {"head", "left_hand", "right_hand", "left_foot", "right_foot"};
    const char* bases[] = {"neck", "left_wrist", "right_wrist", "left_ankle", "right_ankle"};
    for (int e = 0; e < 5; ++e) {
      const Extremity& extremity = human.extremities[e];
      EXPECT_EQ(extremity.name, expected[e]);
      EXPECT_EQ(extremity.base_joint, bases[e]);
      EXPECT_EQ(extremity.base, human.FindJoint(bases[e]));
      for (const auto& [what, point] :
           {std::pair<const char*, Eigen::Vector3d>{"tip", extremity.tip},
            {"centre", extremity.centre},
            {"base", extremity.base}}) {
        EXPECT_GT(WindingNumber(human.mesh, point), 0.5)
            << name << " " << extremity.name << " " << what << " is outside";
      }
      // The tip is the far end of the part, on (just inside) its surface.
      EXPECT_GT((extremity.tip - extremity.base).norm(),
                (extremity.centre - extremity.base).norm())
          << name << " " << extremity.name;
    }
    EXPECT_EQ(human.joints.size(), 16u);
    for (const auto& [joint, position] : human.joints) {
      EXPECT_GT(WindingNumber(human.mesh, position), 0.5) << name << " joint " << joint;
    }
  }
}

TEST(SyntheticHuman, LeftIsTheSubjectsLeftAndFeetPointForward) {
  const SyntheticHuman& tpose = Subject("tpose");
  EXPECT_EQ(tpose.up, Eigen::Vector3d::UnitY());
  EXPECT_EQ(tpose.facing, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(tpose.left, Eigen::Vector3d::UnitX());
  EXPECT_GT(tpose.FindExtremity("left_hand").tip.x(), 0.45 * kHeight);
  EXPECT_LT(tpose.FindExtremity("right_hand").tip.x(), -0.45 * kHeight);
  EXPECT_GT(tpose.FindExtremity("left_foot").centre.x(), 0.0);
  EXPECT_LT(tpose.FindExtremity("right_foot").centre.x(), 0.0);
  // Arm span of the T-pose: fingertip to fingertip about the height.
  const double span =
      (tpose.FindExtremity("left_hand").tip - tpose.FindExtremity("right_hand").tip).norm();
  EXPECT_NEAR(span, 1.05 * kHeight, 0.07 * kHeight);
  // The mesh extends to the fingertips.
  EXPECT_NEAR(tpose.mesh.vertices.col(0).maxCoeff(), tpose.FindExtremity("left_hand").tip.x(),
              0.01);
  // Seen from above, the ankle-to-toe directions: each foot within 20
  // degrees of the facing direction in the named poses and 60 in the random
  // ones (a turned-out hip), their sum within 30 degrees.
  for (const std::string& name : AllSubjects()) {
    const SyntheticHuman& human = Subject(name);
    const bool named = name.rfind("random", 0) != 0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const char* foot : {"left_foot", "right_foot"}) {
      const Extremity& extremity = human.FindExtremity(foot);
      const Eigen::Vector3d toward_toe = extremity.tip - extremity.base;
      const Eigen::Vector3d flat = toward_toe - toward_toe.dot(human.up) * human.up;
      EXPECT_GT(flat.normalized().dot(human.facing), std::cos((named ? 20 : 60) * kPi / 180))
          << name << " " << foot;
      sum += flat.normalized();
    }
    EXPECT_GT(sum.normalized().dot(human.facing), std::cos(30 * kPi / 180)) << name;
  }
  // The face is in front: the head's centre is ahead of the neck axis.
  const SyntheticHuman& standing = Subject("standing");
  EXPECT_GT(standing.FindExtremity("head").centre.z(), standing.FindJoint("neck").z());
}

TEST(SyntheticHuman, NamedPosesLookTheirPart) {
  const double h = kHeight;
  auto tip = [](const std::string& pose, const char* part) {
    return Subject(pose).FindExtremity(part).tip;
  };
  EXPECT_GT(tip("arms_up", "left_hand").y(), 1.1 * h);
  EXPECT_GT(tip("arms_up", "right_hand").y(), 1.1 * h);
  EXPECT_NEAR(tip("tpose", "left_hand").y(), Subject("tpose").FindJoint("left_shoulder").y(),
              0.02 * h);
  EXPECT_LT(tip("standing", "left_hand").y(), 0.45 * h);
  EXPECT_LT(Subject("crouch").extent_along_up, 0.8 * h);
  // Walking: the feet are apart along the facing direction.
  EXPECT_GT(std::abs(tip("walking", "left_foot").z() - tip("walking", "right_foot").z()),
            0.2 * h);
  // Hands on hips: the hand centres near the pelvis, and each hand closes
  // a loop (genus 2).
  const SyntheticHuman& hips = Subject("hands_on_hips");
  for (const char* hand : {"left_hand", "right_hand"}) {
    EXPECT_LT((hips.FindExtremity(hand).centre - hips.FindJoint("pelvis")).norm(), 0.2 * h);
  }
  EXPECT_EQ(AnalyzeMesh(hips.mesh).euler_characteristic, -2);
  // The T-pose has no loop.
  EXPECT_EQ(AnalyzeMesh(Subject("tpose").mesh).euler_characteristic, 2);
}

TEST(SyntheticHuman, RandomPosesSometimesTouchTheBody) {
  int loops = 0;
  for (int seed = 1; seed <= kNumRandomSeeds; ++seed) {
    loops += AnalyzeMesh(Subject("random" + std::to_string(seed)).mesh).euler_characteristic < 2;
  }
  EXPECT_GE(loops, 1);
  EXPECT_LE(loops, kNumRandomSeeds / 2);
}

TEST(SyntheticHuman, TouchingHandsAreNotInsideTheBody) {
  // A hand touches with its fingertips, sunk 0.8% of the height: its tip
  // stays within a couple of grid spacings of the surface. (Placing the
  // hand's centre on the body with the hand coming at it head-on put the
  // fingers 3-5% of the height inside the head or the trunk.)
  int touching = 0;
  for (uint32_t seed = 1; seed <= 60; ++seed) {
    const SyntheticHuman human = MakeSyntheticHuman(RandomPose(seed), BodyShape());
    const double h = human.height;
    for (const char* hand : {"left_hand", "right_hand"}) {
      const Eigen::Vector3d tip = human.FindExtremity(hand).tip;
      double nearest = std::numeric_limits<double>::infinity();
      for (int v = 0; v < human.mesh.NumVertices(); ++v) {
        nearest = std::min(nearest, (Eigen::Vector3d(human.mesh.vertices.row(v)) - tip).norm());
      }
      EXPECT_LT(nearest, 0.02 * h) << "seed " << seed << " " << hand;
      touching += nearest > 0.005 * h;
    }
  }
  EXPECT_GE(touching, 1);  // some fingertips are in contact (below the surface)
}

TEST(SyntheticHuman, AnotherUpRotatesEverythingConsistently) {
  const BodyPose pose = RandomPose(3);
  const SyntheticHuman reference = MakeSyntheticHuman(pose, BodyShape());
  for (const Eigen::Vector3d& up :
       {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(0, -1, 0),
        Eigen::Vector3d(-0.3, 0.2, -2)}) {
    SyntheticHumanOptions options;
    options.up = up;
    const SyntheticHuman human = MakeSyntheticHuman(pose, BodyShape(), options);
    EXPECT_NEAR((human.up - up.normalized()).norm(), 0, 1e-12);
    EXPECT_NEAR(human.facing.dot(human.up), 0, 1e-12);
    EXPECT_NEAR((human.left.cross(human.up) - human.facing).norm(), 0, 1e-12);
    // The rotation taking the reference frame to this one.
    Eigen::Matrix3d rotation;
    rotation.col(0) = human.left;
    rotation.col(1) = human.up;
    rotation.col(2) = human.facing;
    EXPECT_NEAR((rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
    EXPECT_NEAR(rotation.determinant(), 1, 1e-12);
    ASSERT_EQ(human.mesh.NumVertices(), reference.mesh.NumVertices());
    ASSERT_EQ(human.mesh.faces, reference.mesh.faces);
    for (int v = 0; v < human.mesh.NumVertices(); ++v) {
      ASSERT_NEAR((Eigen::Vector3d(human.mesh.vertices.row(v)) -
                   rotation * Eigen::Vector3d(reference.mesh.vertices.row(v)))
                      .norm(),
                  0, 1e-9);
    }
    for (size_t j = 0; j < human.joints.size(); ++j) {
      EXPECT_EQ(human.joints[j].first, reference.joints[j].first);
      EXPECT_NEAR((human.joints[j].second - rotation * reference.joints[j].second).norm(), 0,
                  1e-9);
    }
    for (size_t e = 0; e < 5; ++e) {
      EXPECT_NEAR((human.extremities[e].tip - rotation * reference.extremities[e].tip).norm(),
                  0, 1e-9);
    }
    const Eigen::VectorXd along = human.mesh.vertices * human.up;
    EXPECT_NEAR(along.minCoeff(), 0, 1e-9);
    EXPECT_NEAR(human.extent_along_up, reference.extent_along_up, 1e-9);
  }
  // Upside down: a half turn about the facing direction.
  SyntheticHumanOptions down;
  down.up = Eigen::Vector3d(0, -1, 0);
  const SyntheticHuman flipped = MakeSyntheticHuman(pose, BodyShape(), down);
  EXPECT_NEAR((flipped.facing - Eigen::Vector3d::UnitZ()).norm(), 0, 1e-12);
  EXPECT_NEAR((flipped.left + Eigen::Vector3d::UnitX()).norm(), 0, 1e-12);
}

TEST(SyntheticHuman, TheSameSeedGivesTheSameSubject) {
  const BodyPose a = RandomPose(7), b = RandomPose(7), c = RandomPose(8);
  const std::string ja = PoseToJson({BodyShape(), a, 0, ""});
  EXPECT_EQ(ja, PoseToJson({BodyShape(), b, 0, ""}));
  EXPECT_NE(ja, PoseToJson({BodyShape(), c, 0, ""}));
  std::string why;
  EXPECT_TRUE(CheckPose(a, &why)) << why;
  const SyntheticHuman first = MakeSyntheticHuman(a, BodyShape());
  const SyntheticHuman second = MakeSyntheticHuman(b, BodyShape());
  EXPECT_EQ(first.mesh.vertices, second.mesh.vertices);
  EXPECT_EQ(first.mesh.faces, second.mesh.faces);
  // Every random pose keeps to the joint limits.
  for (uint32_t seed = 0; seed < 200; ++seed) {
    EXPECT_TRUE(CheckPose(RandomPose(seed), &why)) << "seed " << seed << ": " << why;
  }
}

// The message of the std::invalid_argument thrown by parsing `text`.
std::string PoseError(const std::string& text) {
  try {
    ParsePoseJson(text, "pose.json");
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "(no error)";
}

TEST(PoseFile, RoundTripsExactly) {
  SubjectSpec spec;
  spec.pose = RandomPose(11);
  spec.shape.thigh = 0.26;
  spec.shape.girth = 1.15;
  spec.height = 1.62;
  spec.name = "random seed 11";
  const std::string text = PoseToJson(spec);
  const SubjectSpec back = ParsePoseJson(text, "pose.json");
  EXPECT_EQ(PoseToJson(back), text);
  EXPECT_EQ(back.height, 1.62);
  EXPECT_EQ(back.shape.thigh, 0.26);
  EXPECT_EQ(back.pose.left_arm.shoulder_twist, spec.pose.left_arm.shoulder_twist);
  EXPECT_EQ(ParsePoseJson(PoseToJson(spec, -1), "x").pose.right_leg.knee_flexion,
            spec.pose.right_leg.knee_flexion);
}

TEST(PoseFile, BaseSeedAndOverrides) {
  const SubjectSpec spec = ParsePoseJson(
      R"({"schema_version": 1, "base": "tpose",
          "joints": {"left_elbow": {"flexion": 90}, "spine": {"twist": -10.5}}})",
      "pose.json");
  EXPECT_EQ(spec.pose.left_arm.shoulder_abduction, 90);
  EXPECT_EQ(spec.pose.right_arm.shoulder_abduction, 90);
  EXPECT_EQ(spec.pose.left_arm.elbow_flexion, 90);
  EXPECT_EQ(spec.pose.spine_twist, -10.5);
  EXPECT_EQ(spec.height, 0);
  const SubjectSpec random = ParsePoseJson(R"({"base": "random", "seed": 7})", "r.json");
  EXPECT_EQ(PoseToJson(random), PoseToJson({BodyShape(), RandomPose(7), 0, ""}));
  const SubjectSpec empty = ParsePoseJson("{}", "empty.json");
  EXPECT_EQ(PoseToJson(empty), PoseToJson(SubjectSpec()));
  // A ground-truth file reads as the pose file under its "pose".
  const std::string truth = R"({"schema_version": 1, "extremities": {}, "pose": )" +
                            PoseToJson({BodyShape(), RandomPose(5), 1.6, "r5"}) + "}";
  const SubjectSpec from_truth = ParsePoseJson(truth, "ground_truth.json");
  EXPECT_EQ(PoseToJson(from_truth), PoseToJson({BodyShape(), RandomPose(5), 1.6, "r5"}));
  EXPECT_EQ(PoseError(R"({"extremities": {}, "pose": {"joints": {"hip": {}}}})"),
            "pose.json: pose: joints.hip: unknown joint (known: " +
                std::string("spine, neck, left_shoulder, left_elbow, right_shoulder, "
                            "right_elbow, left_hip, left_knee, left_ankle, right_hip, "
                            "right_knee, right_ankle)"));
}

TEST(PoseFile, ErrorsNameTheFileTheKeyAndTheProblem) {
  struct Case {
    const char* text;
    const char* expected;
  };
  const Case cases[] = {
      {R"({"joints": {"left_elbw": {"flexion": 10}}})",
       "pose.json: joints.left_elbw: unknown joint (known: spine, neck, left_shoulder"},
      {R"({"joints": {"left_elbow": {"abduction": 10}}})",
       "pose.json: joints.left_elbow.abduction: unknown angle (left_elbow has: flexion)"},
      {R"({"joints": {"left_elbow": {"flexion": 200}}})",
       "pose.json: joints.left_elbow.flexion: 200 is outside [0, 150] degrees"},
      {R"({"joints": {"neck": {"twist": "left"}}})",
       "pose.json: joints.neck.twist: must be a number, got \"left\""},
      {R"({"joints": {"neck": 10}})", "pose.json: joints.neck: must be an object"},
      {R"({"joints": []})", "pose.json: joints: must be an object"},
      {R"({"proportions": {"thigh": 0.9}})",
       "pose.json: proportions.thigh: 0.9 is outside [0.1225, 0.3675]"},
      {R"({"proportions": {"legs": 0.5}})",
       "pose.json: proportions.legs: unknown proportion (known: head, neck"},
      {R"({"height": -1})", "pose.json: height: -1 is outside [0.1, 3] metres"},
      {R"({"hieght": 1.8})", "pose.json: hieght: unknown key"},
      {R"({"schema_version": 2})", "pose.json: schema_version: must be 1, got 2"},
      {R"({"base": "dancing"})", "pose.json: base: unknown pose 'dancing' (known: tpose"},
      {R"({"seed": 3})", "pose.json: seed: only applies to \"base\": \"random\""},
      {R"({"base": "random", "seed": -3})", "pose.json: seed: must be an integer"},
      {R"({"joints": {"spine": {"flexion": 10},)", "pose.json: malformed JSON at line 1"},
      {R"([1, 2])", "pose.json: a pose file is a JSON object, got array"},
  };
  for (const Case& c : cases) {
    const std::string message = PoseError(c.text);
    EXPECT_EQ(message.rfind(c.expected, 0), 0u) << "for " << c.text << "\n got " << message;
  }
  try {
    ReadPoseFile("/nonexistent/pose.json");
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& error) {
    EXPECT_EQ(std::string(error.what()),
              "/nonexistent/pose.json: cannot open: No such file or directory");
  }
}

TEST(SyntheticHuman, BadInputIsAClearError) {
  SyntheticHumanOptions options;
  std::string why;
  EXPECT_TRUE(options.Check(&why)) << why;
  options.height = 0;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("height"), std::string::npos) << why;
  EXPECT_THROW(MakeSyntheticHuman(BodyPose(), BodyShape(), options), std::invalid_argument);
  options = SyntheticHumanOptions();
  options.up = Eigen::Vector3d::Zero();
  EXPECT_THROW(MakeSyntheticHuman(BodyPose(), BodyShape(), options), std::invalid_argument);

  BodyPose pose;
  pose.left_leg.knee_flexion = -5;
  EXPECT_FALSE(CheckPose(pose, &why));
  EXPECT_NE(why.find("left_knee.flexion = -5 degrees is outside [0, 150]"), std::string::npos)
      << why;
  EXPECT_THROW(MakeSyntheticHuman(pose, BodyShape()), std::invalid_argument);
  BodyShape shape;
  shape.girth = 3;
  EXPECT_FALSE(shape.Check(&why));
  EXPECT_NE(why.find("girth = 3 is outside [0.6, 1.6]"), std::string::npos) << why;
  try {
    NamedPose("tposee");
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("unknown pose 'tposee' (known: tpose, apose"),
              std::string::npos)
        << error.what();
  }
  EXPECT_NE(JointAngle(&pose, "left_knee", "flexion"), nullptr);
  EXPECT_EQ(JointAngle(&pose, "left_knee", "twist"), nullptr);
  EXPECT_EQ(ShapeParameter(&shape, "tail"), nullptr);
}

// ---------------------------------------------------------------- shapes

// Every BodyShape field of `shape`, in table order.
std::vector<double> Fields(BodyShape shape) {
  std::vector<double> values;
  for (const ShapeParameterInfo& info : ShapeParameterTable()) {
    values.push_back(*ShapeParameter(&shape, info.name));
  }
  return values;
}

RandomShape DrawKind(uint32_t seed, const std::string& kind) {
  RandomShapeOptions options;
  options.kind = kind;
  return RandomBodyShape(seed, options);
}

double HipHeight(const BodyShape& shape) { return shape.ankle_height + shape.shin + shape.thigh; }
double Arms(const BodyShape& shape) { return shape.upper_arm + shape.forearm + shape.hand; }

TEST(RandomBodyShape, TheSameSeedGivesTheSameShape) {
  for (uint32_t seed : {0u, 1u, 7u, 4000000000u}) {
    const RandomShape a = RandomBodyShape(seed), b = RandomBodyShape(seed);
    EXPECT_EQ(Fields(a.shape), Fields(b.shape)) << seed;
    EXPECT_EQ(a.kind, b.kind) << seed;
    EXPECT_EQ(a.suggested_height, b.suggested_height) << seed;
  }
  EXPECT_NE(Fields(RandomBodyShape(1).shape), Fields(RandomBodyShape(2).shape));
  for (const std::string& kind : BodyKindNames()) {
    EXPECT_EQ(Fields(DrawKind(3, kind).shape), Fields(DrawKind(3, kind).shape)) << kind;
  }
}

TEST(RandomBodyShape, EveryKindPassesTheCheckAndKeepsTheHeight) {
  for (const std::string& kind : BodyKindNames()) {
    for (uint32_t seed = 0; seed < 200; ++seed) {
      const RandomShape drawn = DrawKind(seed, kind);
      std::string why;
      EXPECT_TRUE(drawn.shape.Check(&why)) << kind << " seed " << seed << ": " << why;
      EXPECT_EQ(drawn.kind, kind);
      EXPECT_GE(drawn.suggested_height, drawn.min_height) << kind;
      EXPECT_LE(drawn.suggested_height, drawn.max_height) << kind;
      const BodyShape& s = drawn.shape;
      EXPECT_NEAR(HipHeight(s) + s.trunk + s.neck + s.head, 1.0, 0.02)
          << kind << " seed " << seed;
    }
  }
}

TEST(RandomBodyShape, KindsDifferAsDocumented) {
  struct Means {
    double head = 0, hip = 0, arms = 0, girth = 0, height = 0, min_girth_gap = 1;
  };
  std::map<std::string, Means> means;
  constexpr int kSeeds = 200;
  for (const std::string& kind : BodyKindNames()) {
    Means& m = means[kind];
    for (uint32_t seed = 0; seed < kSeeds; ++seed) {
      const RandomShape drawn = DrawKind(seed, kind);
      m.head += drawn.shape.head / kSeeds;
      m.hip += HipHeight(drawn.shape) / kSeeds;
      m.arms += Arms(drawn.shape) / kSeeds;
      m.girth += drawn.shape.girth / kSeeds;
      m.height += drawn.suggested_height / kSeeds;
      m.min_girth_gap = std::min(m.min_girth_gap, std::abs(drawn.shape.girth - 1));
    }
  }
  const BodyShape defaults;
  const Means& adult = means["adult"];
  // Adults scatter around the Drillis-Contini defaults.
  EXPECT_NEAR(adult.head, defaults.head, 0.003);
  EXPECT_NEAR(adult.hip, HipHeight(defaults), 0.005);
  EXPECT_NEAR(adult.arms, Arms(defaults), 0.005);
  EXPECT_NEAR(adult.girth, 1.0, 0.02);
  // Children: a bigger head (about 1/6), slightly shorter legs, shorter.
  EXPECT_GT(means["child"].head, 0.155);
  EXPECT_LT(means["child"].hip, adult.hip - 0.01);
  EXPECT_LT(means["child"].height, 1.4);
  EXPECT_GT(means["long_arms"].arms, 1.08 * adult.arms);
  EXPECT_NEAR(means["long_arms"].hip, adult.hip, 0.005);
  EXPECT_LT(means["short_legs"].hip, 0.88 * adult.hip);
  EXPECT_NEAR(means["short_legs"].head, adult.head, 0.003);
  // Cartoons: the biggest heads and the shortest legs of all.
  EXPECT_GT(means["cartoon"].head, 0.22);
  for (const auto& [kind, m] : means) {
    if (kind == "cartoon") continue;
    EXPECT_GT(means["cartoon"].head, m.head + 0.04) << kind;
    EXPECT_LT(means["cartoon"].hip, m.hip - 0.05) << kind;
  }
  // Builds are clearly slim or heavy, never medium.
  EXPECT_GE(means["build"].min_girth_gap, 0.149);
}

TEST(RandomBodyShape, TheDefaultMixIsHalfAdults) {
  std::map<std::string, int> counts;
  constexpr int kSeeds = 4000;
  for (uint32_t seed = 0; seed < kSeeds; ++seed) ++counts[RandomBodyShape(seed).kind];
  EXPECT_EQ(counts.size(), BodyKindNames().size());
  EXPECT_NEAR(counts["adult"] / double(kSeeds), 0.5, 0.03);
  for (const std::string& kind : BodyKindNames()) {
    if (kind == "adult") continue;
    EXPECT_NEAR(counts[kind] / double(kSeeds), 0.1, 0.02) << kind;
  }
  // Weights are relative; a zero weight never draws its kind.
  RandomShapeOptions options;
  options.adult = 0;
  options.child = 3;
  options.long_arms = options.short_legs = options.build = 0;
  options.cartoon = 1;
  for (uint32_t seed = 0; seed < 200; ++seed) {
    const std::string kind = RandomBodyShape(seed, options).kind;
    EXPECT_TRUE(kind == "child" || kind == "cartoon") << kind;
  }
}

TEST(RandomBodyShape, BadOptionsAreAClearError) {
  RandomShapeOptions options;
  std::string why;
  EXPECT_TRUE(options.Check(&why)) << why;
  options.child = -1;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("child weight"), std::string::npos) << why;
  EXPECT_THROW(RandomBodyShape(1, options), std::invalid_argument);
  options = RandomShapeOptions();
  options.adult = options.child = options.long_arms = options.short_legs = options.cartoon =
      options.build = 0;
  EXPECT_FALSE(options.Check(&why));
  options.kind = "child";  // a forced kind needs no weights
  EXPECT_TRUE(options.Check(&why)) << why;
  options.kind = "giant";
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("unknown kind 'giant' (known: adult, child"), std::string::npos) << why;
}

TEST(RandomBodyShape, EveryKindMakesOneClosedSubjectInRandomPoses) {
  for (const std::string& kind : BodyKindNames()) {
    for (uint32_t seed : {1u, 2u, 3u}) {
      const RandomShape drawn = DrawKind(seed, kind);
      const BodyPose pose = RandomPose(seed + 100, drawn.shape);
      std::string why;
      ASSERT_TRUE(CheckPose(pose, &why)) << kind << ": " << why;
      SyntheticHumanOptions options;
      options.height = drawn.suggested_height;
      const SyntheticHuman human = MakeSyntheticHuman(pose, drawn.shape, options);
      const MeshTopology topology = AnalyzeMesh(human.mesh);
      const std::string what = kind + " seed " + std::to_string(seed);
      EXPECT_TRUE(topology.IsClosedManifold()) << what << ": " << topology.Describe();
      EXPECT_EQ(topology.num_components, 1) << what << ": " << topology.Describe();
      EXPECT_TRUE(ConsistentlyOriented(human.mesh)) << what;
      for (const Extremity& extremity : human.extremities) {
        EXPECT_GT(WindingNumber(human.mesh, extremity.centre), 0.5)
            << what << ": " << extremity.name;
        EXPECT_GT(WindingNumber(human.mesh, extremity.tip), 0.5) << what << ": " << extremity.name;
      }
      // The rest pose of the same shape is as tall as asked.
      if (seed == 1) {
        const SyntheticHuman rest = MakeSyntheticHuman(BodyPose(), drawn.shape, options);
        EXPECT_NEAR(rest.extent_along_up, drawn.suggested_height, 0.02 * drawn.suggested_height)
            << what;
      }
    }
  }
}

TEST(RandomBodyShape, TheSubjectsPoseFileReproducesIt) {
  const RandomShape drawn = DrawKind(5, "cartoon");
  SyntheticHumanOptions options;
  options.height = drawn.suggested_height;
  const SyntheticHuman human =
      MakeSyntheticHuman(RandomPose(5, drawn.shape), drawn.shape, options);
  const SubjectSpec back = ParsePoseJson(PoseToJson(human.spec), "ground_truth.json");
  EXPECT_EQ(Fields(back.shape), Fields(drawn.shape));
  EXPECT_EQ(back.height, drawn.suggested_height);
  options.height = back.height;
  const SyntheticHuman again = MakeSyntheticHuman(back.pose, back.shape, options);
  EXPECT_EQ(again.mesh.vertices, human.mesh.vertices);
  EXPECT_EQ(again.mesh.faces, human.mesh.faces);
}

TEST(SyntheticHuman, GeneratesASubjectInUnderHalfASecond) {
  std::vector<double> milliseconds;
  for (const std::string& name : NamedPoseNames()) {
    const auto start = std::chrono::steady_clock::now();
    const SyntheticHuman human = MakeSyntheticHuman(NamedPose(name), BodyShape());
    milliseconds.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
  }
  std::sort(milliseconds.begin(), milliseconds.end());
  EXPECT_LT(milliseconds[milliseconds.size() / 2], 500.0);
}

}  // namespace
}  // namespace poseinit

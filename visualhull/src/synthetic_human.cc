// Copyright poseinit authors.
//
// The body is a kinematic tree (all lengths in units of s = height / (sum
// of the stacked BodyShape lengths), which is the height for the defaults):
//
//   pelvis (root, hip-joint midpoint; pelvis ellipsoid)
//   +- left_hip / right_hip -> thigh -> knee -> shin -> ankle -> foot
//   +- spine (0.28 trunk above the hips) = chest frame (abdomen, chest,
//      shoulder girdle)
//      +- neck (base of the neck, at shoulder level) -> neck -> head
//      +- left_shoulder / right_shoulder -> upper arm -> elbow -> forearm
//         -> wrist -> hand
//
// Radii and the few offsets that the Drillis-Contini table does not give
// (fractions of s, times BodyShape::girth for radii), for a medium adult:
//   head ellipsoid semi-axes 0.047 (across) x head/2 x 0.058 (front-back),
//     centred 0.012 in front of the neck axis, the across, front-back and
//     forward sizes times head / 0.130 (a longer head is bigger all round);
//     neck capsule radius 0.033;
//   chest ellipsoid chest_width/2 x 0.115 x 0.062, centred 0.10 below the
//     shoulder line; abdomen ellipsoid 0.40 chest_width x 0.09 x 0.056 at
//     the spine joint; shoulder girdle capsule radius 0.034 between the
//     shoulder joints; pelvis ellipsoid hip_width/2 x 0.065 x 0.066, 0.015
//     above the hip joints;
//   shoulder joints 0.02 below the shoulder line and 0.02 inside
//     shoulder_width/2; hip joints at +-0.27 hip_width;
//   upper arm cone radius 0.027 to 0.021, forearm 0.021 to 0.016; hand
//     ellipsoid 0.014 (thickness) x hand/2 x 0.026 (palm width);
//   thigh cone 0.047 to 0.031, shin 0.031 to 0.019; foot ellipsoid
//     foot_width/2 x 0.021 x foot_length/2, heel 0.18 foot_length behind the
//     ankle, sole at ankle_height below it.
// The union is a polynomial smooth minimum over all primitives, order
// independent: f = m - (k / 4) min(1, sum_i max(0, 1 - (d_i - m) / k)^2),
// m = min_i d_i, the sum over all but the minimum (for two primitives this
// is the usual polynomial smin). Primitives more than k above the minimum
// do not contribute, which lets the grid sampler drop them per block.
//
// Pose file (JSON, every key optional, unknown keys are errors):
//   schema_version  1
//   name            free text
//   base            a named pose or "random": the starting angles
//                   (default: the rest pose, all angles 0)
//   seed            for base "random" (default 1)
//   height          metres, > 0 and <= 3
//   proportions     {"thigh": 0.25, ...}: BodyShape fields
//   joints          {"left_elbow": {"flexion": 30}, ...}: degrees,
//                   overriding the base
#include "poseinit/visualhull/synthetic_human.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <stdexcept>

#include "poseinit/core/json_io.h"
#include "poseinit/core/json_reader.h"
#include "poseinit/visualhull/surface.h"

namespace poseinit {
namespace {

using Json = nlohmann::json;
using OrderedJson = nlohmann::ordered_json;
using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

std::string Number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// ---------------------------------------------------------------- tables

const std::vector<ShapeParameterInfo>& ShapeTableImpl() {
  static const std::vector<ShapeParameterInfo> table = [] {
    const BodyShape defaults;
    const std::vector<std::pair<std::string, double>> fields = {
        {"head", defaults.head},
        {"neck", defaults.neck},
        {"trunk", defaults.trunk},
        {"shoulder_width", defaults.shoulder_width},
        {"chest_width", defaults.chest_width},
        {"hip_width", defaults.hip_width},
        {"upper_arm", defaults.upper_arm},
        {"forearm", defaults.forearm},
        {"hand", defaults.hand},
        {"thigh", defaults.thigh},
        {"shin", defaults.shin},
        {"ankle_height", defaults.ankle_height},
        {"foot_length", defaults.foot_length},
        {"foot_width", defaults.foot_width},
    };
    std::vector<ShapeParameterInfo> rows;
    for (const auto& [name, value] : fields) {
      rows.push_back({name, value, 0.5 * value, 1.5 * value});
    }
    rows.front().max = 0.33;  // the head: cartoon heads (RandomBodyShape)
    rows.push_back({"girth", 1.0, 0.6, 1.6});
    return rows;
  }();
  return table;
}

struct AngleRow {
  JointAngleInfo info;
  double& (*get)(BodyPose&);
};

// One row per angle, in pose file order.
const std::vector<AngleRow>& AngleTableImpl() {
  static const std::vector<AngleRow> table = {
      {{"spine", "flexion", -30, 90}, [](BodyPose& p) -> double& { return p.spine_flexion; }},
      {{"spine", "lateral", -40, 40}, [](BodyPose& p) -> double& { return p.spine_lateral; }},
      {{"spine", "twist", -45, 45}, [](BodyPose& p) -> double& { return p.spine_twist; }},
      {{"neck", "flexion", -60, 70}, [](BodyPose& p) -> double& { return p.neck_flexion; }},
      {{"neck", "lateral", -45, 45}, [](BodyPose& p) -> double& { return p.neck_lateral; }},
      {{"neck", "twist", -80, 80}, [](BodyPose& p) -> double& { return p.neck_twist; }},
      {{"left_shoulder", "flexion", -60, 180},
       [](BodyPose& p) -> double& { return p.left_arm.shoulder_flexion; }},
      {{"left_shoulder", "abduction", -30, 180},
       [](BodyPose& p) -> double& { return p.left_arm.shoulder_abduction; }},
      {{"left_shoulder", "twist", -90, 90},
       [](BodyPose& p) -> double& { return p.left_arm.shoulder_twist; }},
      {{"left_elbow", "flexion", 0, 150},
       [](BodyPose& p) -> double& { return p.left_arm.elbow_flexion; }},
      {{"right_shoulder", "flexion", -60, 180},
       [](BodyPose& p) -> double& { return p.right_arm.shoulder_flexion; }},
      {{"right_shoulder", "abduction", -30, 180},
       [](BodyPose& p) -> double& { return p.right_arm.shoulder_abduction; }},
      {{"right_shoulder", "twist", -90, 90},
       [](BodyPose& p) -> double& { return p.right_arm.shoulder_twist; }},
      {{"right_elbow", "flexion", 0, 150},
       [](BodyPose& p) -> double& { return p.right_arm.elbow_flexion; }},
      {{"left_hip", "flexion", -30, 130},
       [](BodyPose& p) -> double& { return p.left_leg.hip_flexion; }},
      {{"left_hip", "abduction", -30, 70},
       [](BodyPose& p) -> double& { return p.left_leg.hip_abduction; }},
      {{"left_hip", "twist", -45, 45},
       [](BodyPose& p) -> double& { return p.left_leg.hip_twist; }},
      {{"left_knee", "flexion", 0, 150},
       [](BodyPose& p) -> double& { return p.left_leg.knee_flexion; }},
      {{"left_ankle", "flexion", -50, 30},
       [](BodyPose& p) -> double& { return p.left_leg.ankle_flexion; }},
      {{"right_hip", "flexion", -30, 130},
       [](BodyPose& p) -> double& { return p.right_leg.hip_flexion; }},
      {{"right_hip", "abduction", -30, 70},
       [](BodyPose& p) -> double& { return p.right_leg.hip_abduction; }},
      {{"right_hip", "twist", -45, 45},
       [](BodyPose& p) -> double& { return p.right_leg.hip_twist; }},
      {{"right_knee", "flexion", 0, 150},
       [](BodyPose& p) -> double& { return p.right_leg.knee_flexion; }},
      {{"right_ankle", "flexion", -50, 30},
       [](BodyPose& p) -> double& { return p.right_leg.ankle_flexion; }},
  };
  return table;
}

// ---------------------------------------------------------------- geometry

Matrix3d Rot(int axis, double degrees) {
  return Eigen::AngleAxisd(degrees * kDeg, Vector3d::Unit(axis)).toRotationMatrix();
}
Matrix3d Rx(double degrees) { return Rot(0, degrees); }
Matrix3d Ry(double degrees) { return Rot(1, degrees); }
Matrix3d Rz(double degrees) { return Rot(2, degrees); }

// Spine and neck: flexion about X (+Y towards +Z), lateral bend towards +X,
// then twist about the vertical.
Matrix3d TrunkRotation(double flexion, double lateral, double twist) {
  return Ry(twist) * Rz(-lateral) * Rx(flexion);
}
// side = +1 left, -1 right.
Matrix3d ShoulderRotation(const ArmPose& arm, double side) {
  return Rz(side * arm.shoulder_abduction) * Rx(-arm.shoulder_flexion) *
         Ry(-side * arm.shoulder_twist);
}
Matrix3d HipRotation(const LegPose& leg, double side) {
  return Rz(side * leg.hip_abduction) * Rx(-leg.hip_flexion) * Ry(-side * leg.hip_twist);
}

enum Part {
  kHeadPart,
  kNeckPart,
  kChestPart,
  kAbdomenPart,
  kGirdlePart,
  kPelvisPart,
  kLeftUpperArm,
  kLeftForearm,
  kLeftHand,
  kRightUpperArm,
  kRightForearm,
  kRightHand,
  kLeftThigh,
  kLeftShin,
  kLeftFoot,
  kRightThigh,
  kRightShin,
  kRightFoot,
  kNumParts,
};

// A rounded cone (sphere r1 at a, sphere r2 at b, and their tangent cone) or
// an ellipsoid (centre, axes = columns of `rotation`, semi-axes `radii`).
struct Primitive {
  Part part = kHeadPart;
  bool ellipsoid = false;
  Vector3d a = Vector3d::Zero();
  Vector3d b = Vector3d::Zero();
  double r1 = 0;
  double r2 = 0;
  Matrix3d rotation = Matrix3d::Identity();
  Vector3d radii = Vector3d::Ones();
  // Derived.
  Vector3d ba = Vector3d::Zero();
  double l2 = 0, rr = 0, a2 = 0, il2 = 0;
  Vector3d inv_radii = Vector3d::Ones();
  Vector3d inv_radii2 = Vector3d::Ones();

  static Primitive Cone(Part part, const Vector3d& a, const Vector3d& b, double r1,
                        double r2) {
    Primitive p;
    p.part = part;
    p.a = a;
    p.b = b;
    p.r1 = r1;
    p.r2 = r2;
    p.ba = b - a;
    p.l2 = p.ba.squaredNorm();
    p.rr = r1 - r2;
    p.a2 = p.l2 - p.rr * p.rr;
    p.il2 = 1.0 / p.l2;
    return p;
  }
  static Primitive Ellipsoid(Part part, const Vector3d& centre, const Matrix3d& rotation,
                             const Vector3d& radii) {
    Primitive p;
    p.part = part;
    p.ellipsoid = true;
    p.a = centre;
    p.rotation = rotation;
    p.radii = radii;
    p.inv_radii = radii.cwiseInverse();
    p.inv_radii2 = p.inv_radii.cwiseProduct(p.inv_radii);
    return p;
  }

  // Signed distance (exact for cones, Quilez's close bound for ellipsoids).
  double Distance(const Vector3d& p) const {
    if (ellipsoid) {
      const Vector3d local = rotation.transpose() * (p - a);
      const double k0 = local.cwiseProduct(inv_radii).norm();
      const double k1 = local.cwiseProduct(inv_radii2).norm();
      if (k1 < 1e-12) return -radii.minCoeff();
      return k0 * (k0 - 1.0) / k1;
    }
    // Quilez's exact rounded cone.
    const Vector3d pa = p - a;
    const double y = pa.dot(ba);
    const double z = y - l2;
    const double x2 = (pa * l2 - ba * y).squaredNorm();
    const double y2 = y * y * l2;
    const double z2 = z * z * l2;
    const double k = (rr > 0 ? 1.0 : rr < 0 ? -1.0 : 0.0) * rr * rr * x2;
    if ((z > 0 ? 1.0 : z < 0 ? -1.0 : 0.0) * a2 * z2 > k) {
      return std::sqrt(x2 + z2) * il2 - r2;
    }
    if ((y > 0 ? 1.0 : y < 0 ? -1.0 : 0.0) * a2 * y2 < k) {
      return std::sqrt(x2 + y2) * il2 - r1;
    }
    return (std::sqrt(x2 * a2 * il2) + y * rr) * il2 - r1;
  }
  // Lowest and highest coordinate along axis `axis`.
  std::pair<double, double> Extent(int axis) const {
    if (ellipsoid) {
      const double half = rotation.row(axis).cwiseProduct(radii.transpose()).norm();
      return {a[axis] - half, a[axis] + half};
    }
    return {std::min(a[axis] - r1, b[axis] - r2), std::max(a[axis] + r1, b[axis] + r2)};
  }
};

// Where an extremity's part is, before the final rotation.
struct ExtremityAxis {
  Vector3d centre = Vector3d::Zero();
  Vector3d axis = Vector3d::UnitY();  // unit, from the centre to the tip
  double half_length = 0;             // centre to the analytic tip
  std::string base_joint;
};

struct PosedBody {
  double unit = 1;  // s
  std::vector<Primitive> primitives;
  std::vector<std::pair<std::string, Vector3d>> joints;
  std::array<ExtremityAxis, 5> extremities;
  // Frames the random poses anchor targets to.
  Matrix3d chest_rotation = Matrix3d::Identity();
  Vector3d spine = Vector3d::Zero();
  Matrix3d neck_rotation = Matrix3d::Identity();
  Vector3d neck = Vector3d::Zero();
  std::array<Vector3d, 2> shoulders;  // left, right
  std::array<Matrix3d, 2> hip_rotations;
  std::array<Vector3d, 2> hips;
  Vector3d pelvis = Vector3d::Zero();

  const Vector3d& Joint(const std::string& name) const {
    for (const auto& [joint, position] : joints) {
      if (joint == name) return position;
    }
    throw std::logic_error("synthetic human: no joint " + name);
  }
  // Distance to the union of the primitives not in `excluded`.
  double DistanceExcluding(const Vector3d& p, const std::array<bool, kNumParts>& excluded) const {
    double best = std::numeric_limits<double>::infinity();
    for (const Primitive& primitive : primitives) {
      if (!excluded[primitive.part]) best = std::min(best, primitive.Distance(p));
    }
    return best;
  }
};

// The chest-frame constants shared by posing and inverse kinematics.
struct ChestLayout {
  Vector3d spine_in_pelvis;
  Vector3d neck_in_chest;
  std::array<Vector3d, 2> shoulder_in_chest;
};

// Head width, depth and forward offset grow with the head's length; exactly
// 1 for the default head.
double HeadScale(const BodyShape& shape) { return shape.head / BodyShape().head; }

double StackedHeight(const BodyShape& shape) {
  return shape.ankle_height + shape.shin + shape.thigh + shape.trunk + shape.neck +
         shape.head;
}

ChestLayout Layout(const BodyShape& shape, double s) {
  ChestLayout layout;
  layout.spine_in_pelvis = Vector3d(0, 0.28 * shape.trunk, 0) * s;
  const double shoulder_line = 0.72 * shape.trunk;  // above the spine joint
  layout.neck_in_chest = Vector3d(0, shoulder_line, -0.01) * s;
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? 1.0 : -1.0;
    layout.shoulder_in_chest[side] =
        Vector3d(sign * (shape.shoulder_width / 2 - 0.02), shoulder_line - 0.02, -0.005) * s;
  }
  return layout;
}

// Poses the body with the hip-joint midpoint at `pelvis` (then not moved).
PosedBody PoseBodyAt(const BodyShape& shape, const BodyPose& pose, double height,
                     const Vector3d& pelvis) {
  PosedBody body;
  const double s = height / StackedHeight(shape);
  const double g = shape.girth * s;  // radius unit
  body.unit = s;
  body.pelvis = pelvis;
  const ChestLayout layout = Layout(shape, s);
  auto& prims = body.primitives;
  auto& joints = body.joints;
  joints.emplace_back("pelvis", pelvis);

  prims.push_back(Primitive::Ellipsoid(kPelvisPart, pelvis + Vector3d(0, 0.015, -0.004) * s,
                                       Matrix3d::Identity(),
                                       Vector3d(shape.hip_width / 2 * shape.girth * s,
                                                0.065 * g, 0.066 * g)));

  // Upper body.
  const Vector3d spine = pelvis + layout.spine_in_pelvis;
  const Matrix3d chest = TrunkRotation(pose.spine_flexion, pose.spine_lateral, pose.spine_twist);
  body.spine = spine;
  body.chest_rotation = chest;
  joints.emplace_back("spine", spine);
  const double shoulder_line = 0.72 * shape.trunk * s;
  prims.push_back(Primitive::Ellipsoid(kAbdomenPart, spine + chest * Vector3d(0, 0, 0.004 * s),
                                       chest,
                                       Vector3d(0.40 * shape.chest_width * shape.girth * s,
                                                0.09 * s, 0.056 * g)));
  prims.push_back(Primitive::Ellipsoid(
      kChestPart, spine + chest * Vector3d(0, shoulder_line - 0.10 * s, 0), chest,
      Vector3d(shape.chest_width / 2 * shape.girth * s, 0.115 * s, 0.062 * g)));
  std::array<Vector3d, 2> shoulders;
  for (int side = 0; side < 2; ++side) {
    shoulders[side] = spine + chest * layout.shoulder_in_chest[side];
  }
  body.shoulders = shoulders;
  prims.push_back(Primitive::Cone(kGirdlePart, shoulders[0], shoulders[1], 0.034 * g, 0.034 * g));

  const Vector3d neck = spine + chest * layout.neck_in_chest;
  const Matrix3d neck_rotation =
      chest * TrunkRotation(pose.neck_flexion, pose.neck_lateral, pose.neck_twist);
  body.neck = neck;
  body.neck_rotation = neck_rotation;
  joints.emplace_back("neck", neck);
  const Vector3d head_joint = neck + neck_rotation * Vector3d(0, shape.neck * s, 0);
  joints.emplace_back("head", head_joint);
  prims.push_back(Primitive::Cone(kNeckPart, neck,
                                  neck + neck_rotation * Vector3d(0, shape.neck * s + 0.035 * s, 0),
                                  0.033 * g, 0.033 * g));
  const Vector3d head_centre =
      neck + neck_rotation *
                 Vector3d(0, (shape.neck + shape.head / 2) * s, 0.012 * HeadScale(shape) * s);
  prims.push_back(Primitive::Ellipsoid(
      kHeadPart, head_centre, neck_rotation,
      Vector3d(0.047 * HeadScale(shape) * g, shape.head / 2 * s,
               0.058 * HeadScale(shape) * g)));
  body.extremities[0] = {head_centre, neck_rotation.col(1), shape.head / 2 * s, "neck"};

  // Arms.
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? 1.0 : -1.0;
    const std::string prefix = side == 0 ? "left_" : "right_";
    const ArmPose& arm = side == 0 ? pose.left_arm : pose.right_arm;
    const Matrix3d upper = chest * ShoulderRotation(arm, sign);
    const Vector3d elbow = shoulders[side] + upper * Vector3d(0, -shape.upper_arm * s, 0);
    const Matrix3d lower = upper * Rx(-arm.elbow_flexion);
    const Vector3d wrist = elbow + lower * Vector3d(0, -shape.forearm * s, 0);
    const Vector3d hand_centre = wrist + lower * Vector3d(0, -shape.hand / 2 * s, 0);
    const Part upper_part = side == 0 ? kLeftUpperArm : kRightUpperArm;
    const Part fore_part = side == 0 ? kLeftForearm : kRightForearm;
    const Part hand_part = side == 0 ? kLeftHand : kRightHand;
    prims.push_back(Primitive::Cone(upper_part, shoulders[side], elbow, 0.027 * g, 0.021 * g));
    prims.push_back(Primitive::Cone(fore_part, elbow, wrist, 0.021 * g, 0.016 * g));
    prims.push_back(Primitive::Ellipsoid(hand_part, hand_centre, lower,
                                         Vector3d(0.014 * g, shape.hand / 2 * s, 0.026 * g)));
    joints.emplace_back(prefix + "shoulder", shoulders[side]);
    joints.emplace_back(prefix + "elbow", elbow);
    joints.emplace_back(prefix + "wrist", wrist);
    body.extremities[1 + side] = {hand_centre, -lower.col(1), shape.hand / 2 * s,
                                  prefix + "wrist"};
  }

  // Legs.
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? 1.0 : -1.0;
    const std::string prefix = side == 0 ? "left_" : "right_";
    const LegPose& leg = side == 0 ? pose.left_leg : pose.right_leg;
    const Vector3d hip = pelvis + Vector3d(sign * 0.27 * shape.hip_width * s, 0, 0);
    const Matrix3d thigh = HipRotation(leg, sign);
    const Vector3d knee = hip + thigh * Vector3d(0, -shape.thigh * s, 0);
    const Matrix3d shin = thigh * Rx(leg.knee_flexion);
    const Vector3d ankle = knee + shin * Vector3d(0, -shape.shin * s, 0);
    const Matrix3d foot = shin * Rx(-leg.ankle_flexion);
    const double foot_half_height = 0.021 * g;
    const Vector3d foot_centre =
        ankle + foot * Vector3d(0, -shape.ankle_height * s + foot_half_height,
                                (0.5 - 0.18) * shape.foot_length * s);
    body.hips[side] = hip;
    body.hip_rotations[side] = thigh;
    const Part thigh_part = side == 0 ? kLeftThigh : kRightThigh;
    const Part shin_part = side == 0 ? kLeftShin : kRightShin;
    const Part foot_part = side == 0 ? kLeftFoot : kRightFoot;
    prims.push_back(Primitive::Cone(thigh_part, hip, knee, 0.047 * g, 0.031 * g));
    prims.push_back(Primitive::Cone(shin_part, knee, ankle, 0.031 * g, 0.019 * g));
    prims.push_back(Primitive::Ellipsoid(
        foot_part, foot_centre, foot,
        Vector3d(shape.foot_width / 2 * shape.girth * s, foot_half_height,
                 shape.foot_length / 2 * s)));
    joints.emplace_back(prefix + "hip", hip);
    joints.emplace_back(prefix + "knee", knee);
    joints.emplace_back(prefix + "ankle", ankle);
    body.extremities[3 + side] = {foot_centre, foot.col(2), shape.foot_length / 2 * s,
                                  prefix + "ankle"};
  }
  // Joints in a fixed order: pelvis, spine, neck, head, then per side.
  std::vector<std::pair<std::string, Vector3d>> ordered;
  for (const char* name : {"pelvis", "spine", "neck", "head"}) {
    ordered.emplace_back(name, body.Joint(name));
  }
  for (const char* side : {"left_", "right_"}) {
    for (const char* name : {"shoulder", "elbow", "wrist", "hip", "knee", "ankle"}) {
      const std::string joint = std::string(side) + name;
      ordered.emplace_back(joint, body.Joint(joint));
    }
  }
  body.joints = std::move(ordered);
  return body;
}

double LowestPoint(const PosedBody& body) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const Primitive& primitive : body.primitives) {
    lowest = std::min(lowest, primitive.Extent(1).first);
  }
  return lowest;
}

// Poses the body standing on y = 0, hip-joint midpoint at x = z = 0.
PosedBody PoseBody(const BodyShape& shape, const BodyPose& pose, double height) {
  const double s = height / StackedHeight(shape);
  const double nominal = (shape.ankle_height + shape.shin + shape.thigh) * s;
  const PosedBody trial = PoseBodyAt(shape, pose, height, Vector3d(0, nominal, 0));
  return PoseBodyAt(shape, pose, height, Vector3d(0, nominal - LowestPoint(trial), 0));
}

// ---------------------------------------------------------------- field

// Order-independent polynomial smooth union of the values d (see top).
double SmoothUnion(const double* d, int n, double k) {
  int arg = 0;
  for (int i = 1; i < n; ++i) {
    if (d[i] < d[arg]) arg = i;
  }
  const double m = d[arg];
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    if (i == arg) continue;
    const double h = 1.0 - (d[i] - m) / k;
    if (h > 0) sum += h * h;
  }
  return m - 0.25 * k * std::min(sum, 1.0);
}

// Samples the smooth union on a grid covering the body, evaluating exactly
// only the blocks of 8^3 samples near the surface, and only the primitives
// that can matter there.
ScalarGrid SampleBody(const PosedBody& body, double spacing, double blend) {
  Vector3d lo = Vector3d::Constant(std::numeric_limits<double>::infinity());
  Vector3d hi = -lo;
  for (const Primitive& primitive : body.primitives) {
    for (int axis = 0; axis < 3; ++axis) {
      const auto [a, b] = primitive.Extent(axis);
      lo[axis] = std::min(lo[axis], a);
      hi[axis] = std::max(hi[axis], b);
    }
  }
  const double pad = 2 * spacing + blend;
  lo.array() -= pad;
  hi.array() += pad;
  ScalarGrid grid;
  grid.spacing = spacing;
  grid.origin = lo;
  grid.nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / spacing)) + 1;
  grid.ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / spacing)) + 1;
  grid.nz = static_cast<int>(std::ceil((hi.z() - lo.z()) / spacing)) + 1;
  grid.values.assign(static_cast<size_t>(grid.nx) * grid.ny * grid.nz, 0.0f);

  constexpr int kBlock = 8;
  const int n_primitives = static_cast<int>(body.primitives.size());
  std::vector<double> at_centre(n_primitives);
  std::vector<int> active;
  std::vector<double> d(n_primitives);
  // Block centre to its farthest sample, with slack for the ellipsoid bound
  // (not exactly 1-Lipschitz) and the smooth union's slope.
  const double reach = 1.25 * std::sqrt(3.0) * 0.5 * (kBlock - 1) * spacing;
  const double sure = 2.0 * spacing;  // farther than this: no crossing nearby
  for (int bk = 0; bk < grid.nz; bk += kBlock) {
    for (int bj = 0; bj < grid.ny; bj += kBlock) {
      for (int bi = 0; bi < grid.nx; bi += kBlock) {
        const int ei = std::min(bi + kBlock, grid.nx);
        const int ej = std::min(bj + kBlock, grid.ny);
        const int ek = std::min(bk + kBlock, grid.nz);
        const Vector3d centre =
            grid.origin + spacing * Vector3d(0.5 * (bi + ei - 1), 0.5 * (bj + ej - 1),
                                             0.5 * (bk + ek - 1));
        double m = std::numeric_limits<double>::infinity();
        for (int p = 0; p < n_primitives; ++p) {
          at_centre[p] = body.primitives[p].Distance(centre);
          m = std::min(m, at_centre[p]);
        }
        float fill = 0;
        bool skip = false;
        if (m - reach - 0.25 * blend > sure) {
          skip = true;
          fill = static_cast<float>(m - reach);
        } else if (m + reach < -sure) {
          skip = true;
          fill = static_cast<float>(m + reach);
        }
        if (skip) {
          for (int k = bk; k < ek; ++k) {
            for (int j = bj; j < ej; ++j) {
              float* row = grid.values.data() + grid.Index(0, j, k);
              std::fill(row + bi, row + ei, fill);
            }
          }
          continue;
        }
        active.clear();
        for (int p = 0; p < n_primitives; ++p) {
          if (at_centre[p] < m + 2 * reach + blend) active.push_back(p);
        }
        const int n_active = static_cast<int>(active.size());
        for (int k = bk; k < ek; ++k) {
          for (int j = bj; j < ej; ++j) {
            for (int i = bi; i < ei; ++i) {
              const Vector3d p = grid.Position(i, j, k);
              for (int a = 0; a < n_active; ++a) d[a] = body.primitives[active[a]].Distance(p);
              grid.values[grid.Index(i, j, k)] =
                  static_cast<float>(SmoothUnion(d.data(), n_active, blend));
            }
          }
        }
      }
    }
  }
  return grid;
}

// First hit of the ray origin + t * direction (t > 0) with the mesh, or
// infinity (Moeller-Trumbore).
double RayHit(const TriangleMesh& mesh, const Vector3d& origin, const Vector3d& direction) {
  double best = std::numeric_limits<double>::infinity();
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Vector3d v0 = mesh.vertices.row(mesh.faces(f, 0));
    const Vector3d e1 = Vector3d(mesh.vertices.row(mesh.faces(f, 1))) - v0;
    const Vector3d e2 = Vector3d(mesh.vertices.row(mesh.faces(f, 2))) - v0;
    const Vector3d p = direction.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-18) continue;
    const double inv = 1.0 / det;
    const Vector3d tv = origin - v0;
    const double u = tv.dot(p) * inv;
    if (u < 0 || u > 1) continue;
    const Vector3d q = tv.cross(e1);
    const double v = direction.dot(q) * inv;
    if (v < 0 || u + v > 1) continue;
    const double t = e2.dot(q) * inv;
    if (t > 0 && t < best) best = t;
  }
  return best;
}

// The smallest rotation taking +Y to `up` (a half turn about +Z for -Y).
Matrix3d RotationToUp(const Vector3d& up) {
  const Vector3d u = up.normalized();
  const Vector3d y = Vector3d::UnitY();
  if (u.dot(y) < -1.0 + 1e-12) return Rz(180);
  return Eigen::Quaterniond::FromTwoVectors(y, u).toRotationMatrix();
}

// ---------------------------------------------------------------- poses

// Uniform in [lo, hi) from the raw 32-bit output (the same everywhere).
double Uniform(std::mt19937& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng()) / 4294967296.0);
}

bool InRange(const BodyPose& pose) { return CheckPose(pose, nullptr); }

std::array<bool, kNumParts> Excluding(std::initializer_list<Part> parts) {
  std::array<bool, kNumParts> excluded{};
  for (Part part : parts) excluded[part] = true;
  return excluded;
}

// How far the parts of one arm keep from the rest of the body (the arm's
// own segments excluded; the upper arm's also the shoulder girdle), less
// their radii (for the hand its half width, the larger of its radii).
struct ArmClearance {
  double upper = 0;    // the upper arm beyond a quarter of its length
  double forearm = 0;  // elbow to three quarters of the forearm
  double hand = 0;     // wrist to fingertip
};

ArmClearance MeasureArm(const PosedBody& body, int side, const BodyShape& shape) {
  const double g = shape.girth * body.unit;
  const std::string prefix = side == 0 ? "left_" : "right_";
  const Vector3d shoulder = body.Joint(prefix + "shoulder");
  const Vector3d elbow = body.Joint(prefix + "elbow");
  const Vector3d wrist = body.Joint(prefix + "wrist");
  const ExtremityAxis& hand = body.extremities[1 + side];
  const Vector3d tip = hand.centre + hand.axis * hand.half_length;
  const auto arm = side == 0 ? Excluding({kLeftUpperArm, kLeftForearm, kLeftHand})
                             : Excluding({kRightUpperArm, kRightForearm, kRightHand});
  auto upper_excluded = arm;
  upper_excluded[kGirdlePart] = true;
  ArmClearance clearance;
  auto lowest = [&body](const Vector3d& a, const Vector3d& b, double t0, double t1, double r0,
                        double r1, const std::array<bool, kNumParts>& excluded) {
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= 4; ++i) {
      const double t = t0 + (t1 - t0) * i / 4.0;
      const double radius = r0 + (r1 - r0) * t;
      best = std::min(best, body.DistanceExcluding(a + t * (b - a), excluded) - radius);
    }
    return best;
  };
  clearance.upper = lowest(shoulder, elbow, 0.25, 1.0, 0.027 * g, 0.021 * g, upper_excluded);
  clearance.forearm = lowest(elbow, wrist, 0.0, 0.75, 0.021 * g, 0.016 * g, arm);
  // The hand also keeps clear of its own upper arm (a folded elbow).
  auto hand_excluded = arm;
  hand_excluded[side == 0 ? kLeftUpperArm : kRightUpperArm] = false;
  clearance.hand = lowest(wrist, tip, 0.0, 1.0, 0.026 * g, 0.026 * g, hand_excluded);
  return clearance;
}

// A free arm: its forearm and upper arm clear of the body, its hand far.
bool ArmIsFree(const PosedBody& body, int side, const BodyShape& shape, double height) {
  const ArmClearance clearance = MeasureArm(body, side, shape);
  return clearance.upper > 0.01 * height && clearance.forearm > 0.02 * height &&
         clearance.hand > 0.05 * height;
}

// Decomposes a shoulder rotation R = Rz(c) Rx(b) Ry(a) into the arm angles.
ArmPose ArmFromRotation(const Matrix3d& rotation, double side, double elbow_flexion) {
  const double beta = std::asin(std::clamp(rotation(2, 1), -1.0, 1.0));
  const double gamma = std::atan2(-rotation(0, 1), rotation(1, 1));
  const Matrix3d rest = (Rz(gamma / kDeg) * Rx(beta / kDeg)).transpose() * rotation;
  const double alpha = std::atan2(rest(0, 2), rest(0, 0));
  ArmPose arm;
  arm.shoulder_abduction = side * gamma / kDeg;
  arm.shoulder_flexion = -beta / kDeg;
  arm.shoulder_twist = -side * alpha / kDeg;
  arm.elbow_flexion = elbow_flexion;
  return arm;
}

// Places the point `hand_fraction` along the hand of arm `side` (0.5 its
// centre, 1 its fingertip) at `target` (world) with the elbow towards
// `pole` (a world direction), by two-bone inverse kinematics in the chest
// frame. False when out of reach or out of the joint limits.
bool SolveArm(const PosedBody& body, const BodyShape& shape, int side, const Vector3d& target,
              const Vector3d& pole, ArmPose* arm, double hand_fraction = 0.5) {
  const double s = body.unit;
  const Matrix3d& chest = body.chest_rotation;
  const Vector3d shoulder = chest.transpose() * (body.shoulders[side] - body.spine);
  const Vector3d goal = chest.transpose() * (target - body.spine);
  const Vector3d pole_local = chest.transpose() * pole;
  const double a = shape.upper_arm * s;
  const double b = (shape.forearm + shape.hand * hand_fraction) * s;
  const Vector3d to_goal = goal - shoulder;
  const double length = to_goal.norm();
  if (length > 0.995 * (a + b) || length < std::abs(a - b) + 0.01 * s) return false;
  const Vector3d n = to_goal / length;
  const double along = (a * a - b * b + length * length) / (2 * length);
  const double radius = std::sqrt(std::max(0.0, a * a - along * along));
  Vector3d out = pole_local - pole_local.dot(n) * n;
  if (out.norm() < 1e-6) return false;
  out.normalize();
  const Vector3d elbow = shoulder + along * n + radius * out;
  const Vector3d u = (elbow - shoulder).normalized();
  const Vector3d f = (goal - elbow).normalized();
  Vector3d z = f - f.dot(u) * u;
  if (z.norm() < 1e-9) return false;
  z.normalize();
  const double elbow_flexion = std::atan2(f.cross(u).norm(), f.dot(u)) / kDeg;
  Matrix3d rotation;
  rotation.col(1) = -u;
  rotation.col(2) = z;
  rotation.col(0) = rotation.col(1).cross(rotation.col(2));
  const double sign = side == 0 ? 1.0 : -1.0;
  *arm = ArmFromRotation(rotation, sign, elbow_flexion);
  BodyPose check;
  (side == 0 ? check.left_arm : check.right_arm) = *arm;
  return InRange(check);
}

// A point on the body surface for a hand to touch, its outward normal and
// where the elbow should point.
struct Anchor {
  Vector3d point;
  Vector3d normal;
  Vector3d pole;
};

Anchor TouchAnchor(const PosedBody& body, const BodyShape& shape, int side, int which) {
  const double s = body.unit;
  const double g = shape.girth * s;
  const double sign = side == 0 ? 1.0 : -1.0;
  const Matrix3d& chest = body.chest_rotation;
  const Matrix3d& head = body.neck_rotation;
  const double shoulder_line = 0.72 * shape.trunk * s;
  switch (which) {
    case 0:  // own hip, from the side, elbow out and back
      return {body.pelvis + Vector3d(sign * shape.hip_width / 2 * shape.girth * s, 0.035 * s, 0),
              Vector3d(sign, 0, 0), Vector3d(sign, 0.2, -0.8)};
    case 1:  // belly, from the front, elbow forward and out
      return {body.spine + chest * Vector3d(sign * 0.02 * s, 0, 0.056 * g),
              chest * Vector3d(0, 0, 1), chest * Vector3d(sign * 0.7, -0.5, 1)};
    case 2:  // opposite side of the chest, from the front
      return {body.spine + chest * Vector3d(-sign * 0.05 * s, shoulder_line - 0.09 * s, 0.062 * g),
              chest * Vector3d(0, 0, 1), chest * Vector3d(sign * 0.3, -0.6, 1)};
    case 3:  // front of the opposite shoulder
      return {body.shoulders[1 - side] + chest * Vector3d(0, 0, 0.034 * g),
              chest * Vector3d(0, 0, 1), chest * Vector3d(0, -1, 1)};
    case 4:  // top of the head, from above, elbow up and out
      return {body.neck + head * Vector3d(0, (shape.neck + shape.head) * s,
                                          0.012 * HeadScale(shape) * s),
              head * Vector3d(0, 1, 0), Vector3d(sign, 1, 0)};
    case 5:  // side of the head, elbow out
      return {body.neck + head * Vector3d(sign * 0.047 * HeadScale(shape) * g,
                                          (shape.neck + shape.head / 2) * s, 0),
              head * Vector3d(sign, 0, 0), Vector3d(sign, 0, 0.3)};
    default: {  // front of the own thigh, elbow forward
      const Matrix3d& thigh = body.hip_rotations[side];
      return {body.hips[side] + thigh * Vector3d(0, -0.45 * shape.thigh * s, 0.040 * g),
              thigh * Vector3d(0, 0, 1), Vector3d(sign * 0.5, 0, 1)};
    }
  }
}

constexpr int kNumAnchors = 7;

BodyPose RandomPoseImpl(uint32_t seed, const BodyShape& shape) {
  std::mt19937 rng(seed);
  const double height = 1.0;  // poses do not depend on the scale
  BodyPose pose;
  pose.spine_flexion = Uniform(rng, -8, 25);
  pose.spine_lateral = Uniform(rng, -12, 12);
  pose.spine_twist = Uniform(rng, -25, 25);
  pose.neck_flexion = Uniform(rng, -20, 35);
  pose.neck_lateral = Uniform(rng, -20, 20);
  pose.neck_twist = Uniform(rng, -50, 50);
  // Arms down and out of the way while the legs are drawn.
  pose.left_arm.shoulder_abduction = pose.right_arm.shoulder_abduction = 90;

  const auto left_leg = Excluding({kLeftThigh, kLeftShin, kLeftFoot, kLeftUpperArm,
                                   kLeftForearm, kLeftHand, kRightUpperArm, kRightForearm,
                                   kRightHand, kPelvisPart});
  BodyPose legs_pose = pose;
  bool legs_ok = false;
  for (int attempt = 0; attempt < 200 && !legs_ok; ++attempt) {
    BodyPose trial = pose;
    const int raised = Uniform(rng, 0, 1) < 0.3 ? (Uniform(rng, 0, 1) < 0.5 ? 0 : 1) : -1;
    for (int side = 0; side < 2; ++side) {
      LegPose& leg = side == 0 ? trial.left_leg : trial.right_leg;
      if (side == raised) {
        leg.hip_flexion = Uniform(rng, 40, 95);
        leg.knee_flexion = Uniform(rng, 20, 110);
      } else {
        leg.hip_flexion = Uniform(rng, -20, 35);
        leg.knee_flexion = Uniform(rng, 0, 45);
      }
      leg.hip_abduction = Uniform(rng, -5, 30);
      leg.hip_twist = Uniform(rng, -20, 25);
      leg.ankle_flexion = Uniform(rng, -25, 20);
    }
    // The left leg keeps clear of the right leg, the right of the trunk.
    const PosedBody body = PoseBody(shape, trial, height);
    const double g = shape.girth * body.unit;
    legs_ok = true;
    for (int side = 0; side < 2 && legs_ok; ++side) {
      const std::string prefix = side == 0 ? "left_" : "right_";
      const Vector3d hip = body.Joint(prefix + "hip");
      const Vector3d knee = body.Joint(prefix + "knee");
      const Vector3d ankle = body.Joint(prefix + "ankle");
      const ExtremityAxis& foot = body.extremities[3 + side];
      const Vector3d toe = foot.centre + foot.axis * foot.half_length;
      const auto excluded =
          side == 0 ? left_leg
                    : Excluding({kRightThigh, kRightShin, kRightFoot, kLeftUpperArm,
                                 kLeftForearm, kLeftHand, kRightUpperArm, kRightForearm,
                                 kRightHand, kPelvisPart});
      std::vector<std::pair<Vector3d, double>> samples;
      for (int i = 3; i <= 6; ++i) {
        const double t = i / 6.0;
        samples.emplace_back(hip + t * (knee - hip), (0.047 + t * (0.031 - 0.047)) * g);
      }
      for (int i = 1; i <= 6; ++i) {
        const double t = i / 6.0;
        samples.emplace_back(knee + t * (ankle - knee), (0.031 + t * (0.019 - 0.031)) * g);
      }
      samples.emplace_back(foot.centre, 0.02 * g);
      samples.emplace_back(toe, 0.0);
      for (const auto& [point, radius] : samples) {
        if (body.DistanceExcluding(point, excluded) - radius < 0.005 * height) {
          legs_ok = false;
          break;
        }
      }
    }
    if (legs_ok) legs_pose = trial;
  }
  pose = legs_pose;  // the rest pose's legs if no draw passed (never seen)
  // The right arm stays out to the side while the left one is placed.
  pose.left_arm = pose.right_arm = ArmPose();
  pose.right_arm.shoulder_abduction = 90;

  // Each arm: touching (0.15), close (0.1) or free (0.75). The right arm,
  // placed second, must leave a free left arm free.
  bool left_free = false;
  for (int side = 0; side < 2; ++side) {
    ArmPose& arm = side == 0 ? pose.left_arm : pose.right_arm;
    const double mode = Uniform(rng, 0, 1);
    bool placed = false;
    auto left_still_free = [&](const PosedBody& posed) {
      return side == 0 || !left_free || ArmIsFree(posed, 0, shape, height);
    };
    if (mode >= 0.75) {
      const bool touch = mode >= 0.85;
      for (int attempt = 0; attempt < 60 && !placed; ++attempt) {
        BodyPose trial = pose;
        const PosedBody body = PoseBody(shape, trial, height);
        const int which = std::min(kNumAnchors - 1,
                                   static_cast<int>(Uniform(rng, 0, kNumAnchors)));
        const Anchor anchor = TouchAnchor(body, shape, side, which);
        // The fingertips come to the anchor: a touching hand sinks in by
        // 0.8% of the height, so that the contact is one solid patch rather
        // than a grazing film, and no deeper (a hand is not inside the
        // body it touches).
        const double gap = touch ? -0.008 * height : Uniform(rng, 0.015, 0.03) * height;
        const Vector3d target = anchor.point + anchor.normal * gap;
        ArmPose solved;
        if (!SolveArm(body, shape, side, target, anchor.pole.normalized(), &solved,
                      /*hand_fraction=*/1.0)) {
          continue;
        }
        (side == 0 ? trial.left_arm : trial.right_arm) = solved;
        const PosedBody posed = PoseBody(shape, trial, height);
        // The hand comes at the body within about 70 degrees of head-on: a
        // forearm grazing the body would touch it in several places.
        if (posed.extremities[1 + side].axis.dot(-anchor.normal) < 0.35) continue;
        const ArmClearance clearance = MeasureArm(posed, side, shape);
        // Only the hand touches: the rest of the arm keeps clear, so that
        // the contact is one patch.
        if (clearance.upper < 0.01 * height || clearance.forearm < 0.01 * height) continue;
        if (!touch && clearance.hand < 0.01 * height) continue;
        if (!left_still_free(posed)) continue;
        arm = solved;
        placed = true;
      }
    }
    for (int attempt = 0; attempt < 400 && !placed; ++attempt) {
      BodyPose trial = pose;
      ArmPose candidate;
      candidate.shoulder_flexion = Uniform(rng, -30, 150);
      candidate.shoulder_abduction = Uniform(rng, 0, 150);
      candidate.shoulder_twist = Uniform(rng, -30, 70);
      candidate.elbow_flexion = Uniform(rng, 0, 120);
      (side == 0 ? trial.left_arm : trial.right_arm) = candidate;
      const PosedBody posed = PoseBody(shape, trial, height);
      if (!ArmIsFree(posed, side, shape, height) || !left_still_free(posed)) continue;
      arm = candidate;
      placed = true;
      if (side == 0) left_free = true;
    }
    if (!placed) {  // out to the side, clear of everything
      arm = ArmPose();
      arm.shoulder_abduction = 80;
    }
  }
  return pose;
}

// ---------------------------------------------------------------- json

[[noreturn]] void PoseError(const std::string& source, const std::string& key,
                            const std::string& problem) {
  throw std::invalid_argument(source + ": " + key + ": " + problem);
}

double ReadNumber(const Json& value, const std::string& source, const std::string& key,
                  double min, double max, const char* unit) {
  if (!value.is_number()) {
    PoseError(source, key, "must be a number, got " + JsonReader::Show(value));
  }
  const double number = value.get<double>();
  if (!std::isfinite(number) || number < min || number > max) {
    PoseError(source, key,
              Number(number) + " is outside [" + Number(min) + ", " + Number(max) + "]" + unit);
  }
  return number;
}

std::string JointNames() {
  std::string names;
  for (const AngleRow& row : AngleTableImpl()) {
    if (names.find(row.info.joint) != std::string::npos) continue;
    names += (names.empty() ? "" : ", ") + row.info.joint;
  }
  return names;
}

}  // namespace

// ---------------------------------------------------------------- public

bool BodyShape::Check(std::string* why) const {
  BodyShape copy = *this;
  for (const ShapeParameterInfo& info : ShapeParameterTable()) {
    const double value = *ShapeParameter(&copy, info.name);
    if (!std::isfinite(value) || value < info.min || value > info.max) {
      if (why != nullptr) {
        *why = "body shape: " + info.name + " = " + Number(value) + " is outside [" +
               Number(info.min) + ", " + Number(info.max) + "]";
      }
      return false;
    }
  }
  return true;
}

const std::vector<ShapeParameterInfo>& ShapeParameterTable() { return ShapeTableImpl(); }

double* ShapeParameter(BodyShape* shape, const std::string& name) {
  if (name == "head") return &shape->head;
  if (name == "neck") return &shape->neck;
  if (name == "trunk") return &shape->trunk;
  if (name == "shoulder_width") return &shape->shoulder_width;
  if (name == "chest_width") return &shape->chest_width;
  if (name == "hip_width") return &shape->hip_width;
  if (name == "upper_arm") return &shape->upper_arm;
  if (name == "forearm") return &shape->forearm;
  if (name == "hand") return &shape->hand;
  if (name == "thigh") return &shape->thigh;
  if (name == "shin") return &shape->shin;
  if (name == "ankle_height") return &shape->ankle_height;
  if (name == "foot_length") return &shape->foot_length;
  if (name == "foot_width") return &shape->foot_width;
  if (name == "girth") return &shape->girth;
  return nullptr;
}

const std::vector<JointAngleInfo>& JointAngleTable() {
  static const std::vector<JointAngleInfo> table = [] {
    std::vector<JointAngleInfo> rows;
    for (const AngleRow& row : AngleTableImpl()) rows.push_back(row.info);
    return rows;
  }();
  return table;
}

double* JointAngle(BodyPose* pose, const std::string& joint, const std::string& angle) {
  for (const AngleRow& row : AngleTableImpl()) {
    if (row.info.joint == joint && row.info.angle == angle) return &row.get(*pose);
  }
  return nullptr;
}

bool CheckPose(const BodyPose& pose, std::string* why) {
  BodyPose copy = pose;
  for (const AngleRow& row : AngleTableImpl()) {
    const double value = row.get(copy);
    if (!std::isfinite(value) || value < row.info.min || value > row.info.max) {
      if (why != nullptr) {
        *why = "pose: " + row.info.joint + "." + row.info.angle + " = " + Number(value) +
               " degrees is outside [" + Number(row.info.min) + ", " + Number(row.info.max) +
               "]";
      }
      return false;
    }
  }
  return true;
}

const std::vector<std::string>& NamedPoseNames() {
  static const std::vector<std::string> names = {
      "tpose", "apose", "standing", "walking", "arms_up", "hands_on_hips", "crouch"};
  return names;
}

BodyPose NamedPose(const std::string& name, const BodyShape& shape) {
  BodyPose pose;
  auto both_arms = [&pose](const ArmPose& arm) { pose.left_arm = pose.right_arm = arm; };
  if (name == "tpose") {
    ArmPose arm;
    arm.shoulder_abduction = 90;
    both_arms(arm);
  } else if (name == "apose") {
    ArmPose arm;
    arm.shoulder_abduction = 45;
    both_arms(arm);
    pose.left_leg.hip_abduction = pose.right_leg.hip_abduction = 5;
  } else if (name == "standing") {
    ArmPose arm;
    arm.shoulder_abduction = 12;
    arm.elbow_flexion = 12;
    arm.shoulder_twist = 10;
    both_arms(arm);
    pose.left_leg.hip_abduction = pose.right_leg.hip_abduction = 2;
  } else if (name == "walking") {
    // Mid-stride: the left leg swings forward, the right pushes off; the arms
    // swing opposite to the legs.
    pose.left_leg.hip_flexion = 25;
    pose.left_leg.knee_flexion = 12;
    pose.left_leg.ankle_flexion = 5;
    pose.right_leg.hip_flexion = -15;
    pose.right_leg.knee_flexion = 25;
    pose.right_leg.ankle_flexion = -15;
    pose.left_arm.shoulder_flexion = -22;
    pose.left_arm.shoulder_abduction = 14;
    pose.left_arm.elbow_flexion = 15;
    pose.right_arm.shoulder_flexion = 28;
    pose.right_arm.shoulder_abduction = 14;
    pose.right_arm.elbow_flexion = 30;
    pose.spine_twist = -5;
    pose.spine_flexion = 3;
  } else if (name == "arms_up") {
    ArmPose arm;
    arm.shoulder_abduction = 160;
    arm.elbow_flexion = 5;
    both_arms(arm);
  } else if (name == "hands_on_hips") {
    const PosedBody body = PoseBody(shape, pose, 1.0);
    for (int side = 0; side < 2; ++side) {
      const Anchor anchor = TouchAnchor(body, shape, side, 0);
      const Vector3d target =
          anchor.point + anchor.normal * (0.014 * shape.girth * body.unit) +
          Vector3d(0, 0, 0.01 * body.unit);
      ArmPose arm;
      if (!SolveArm(body, shape, side, target, anchor.pole.normalized(), &arm)) {
        throw std::invalid_argument(
            "hands_on_hips: the hands cannot reach the hips with these proportions");
      }
      (side == 0 ? pose.left_arm : pose.right_arm) = arm;
    }
  } else if (name == "crouch") {
    // Knees deep, feet flat (ankle = knee - hip), trunk leaning forward,
    // arms forward for balance.
    for (LegPose* leg : {&pose.left_leg, &pose.right_leg}) {
      leg->hip_flexion = 95;
      leg->knee_flexion = 115;
      leg->ankle_flexion = 20;
      leg->hip_abduction = 14;
      leg->hip_twist = -8;
    }
    pose.spine_flexion = 25;
    pose.neck_flexion = -20;
    ArmPose arm;
    arm.shoulder_flexion = 70;
    arm.shoulder_abduction = 12;
    arm.elbow_flexion = 25;
    both_arms(arm);
  } else {
    std::string names;
    for (const std::string& known : NamedPoseNames()) names += (names.empty() ? "" : ", ") + known;
    throw std::invalid_argument("unknown pose '" + name + "' (known: " + names + ", random)");
  }
  return pose;
}

BodyPose RandomPose(uint32_t seed, const BodyShape& shape) {
  std::string why;
  if (!shape.Check(&why)) throw std::invalid_argument("RandomPose: " + why);
  return RandomPoseImpl(seed, shape);
}

const std::vector<std::string>& BodyKindNames() {
  static const std::vector<std::string> names = {"adult",      "child",   "long_arms",
                                                 "short_legs", "cartoon", "build"};
  return names;
}

bool RandomShapeOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = "random shape options: " + message;
    return false;
  };
  const std::vector<std::pair<std::string, double>> weights = {
      {"adult", adult},           {"child", child},     {"long_arms", long_arms},
      {"short_legs", short_legs}, {"cartoon", cartoon}, {"build", build}};
  double total = 0;
  for (const auto& [name, weight] : weights) {
    if (!std::isfinite(weight) || weight < 0) {
      return fail(name + " weight must be finite and >= 0, got " + Number(weight));
    }
    total += weight;
  }
  if (!kind.empty()) {
    const std::vector<std::string>& names = BodyKindNames();
    if (std::find(names.begin(), names.end(), kind) == names.end()) {
      std::string known;
      for (const std::string& name : names) known += (known.empty() ? "" : ", ") + name;
      return fail("unknown kind '" + kind + "' (known: " + known + ")");
    }
  } else if (!(total > 0)) {
    return fail("the weights are all zero");
  }
  return true;
}

RandomShape RandomBodyShape(uint32_t seed, const RandomShapeOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("RandomBodyShape: " + why);
  // A stream of its own, so that shape seed n and pose seed n are unrelated
  // (std::seed_seq's algorithm is fixed by the standard).
  std::seed_seq sequence{seed, 0x5a4e5eedu};
  std::mt19937 rng(sequence);
  // Approximately standard normal (Irwin-Hall of 4, |z| < 3.47): arithmetic
  // and sqrt only, so the same on every platform.
  auto normal = [&rng] {
    double sum = 0;
    for (int i = 0; i < 4; ++i) sum += Uniform(rng, 0, 1);
    return (sum - 2) * std::sqrt(3.0);
  };

  const double u = Uniform(rng, 0, 1);  // drawn even for a forced kind
  std::string kind = options.kind;
  if (kind.empty()) {
    const std::vector<double> weights = {options.adult,      options.child,
                                         options.long_arms,  options.short_legs,
                                         options.cartoon,    options.build};
    double total = 0;
    for (const double weight : weights) total += weight;
    double cumulative = 0;
    for (size_t i = 0; i < weights.size(); ++i) {
      if (weights[i] <= 0) continue;
      cumulative += weights[i] / total;
      kind = BodyKindNames()[i];
      if (u < cumulative) break;
    }
  }

  // Individual spread, for every kind.
  BodyShape shape;
  for (double* length : {&shape.head, &shape.neck, &shape.trunk, &shape.upper_arm,
                         &shape.forearm, &shape.hand, &shape.thigh, &shape.shin,
                         &shape.ankle_height, &shape.foot_length}) {
    *length *= 1 + 0.035 * normal();
  }
  for (double* width : {&shape.shoulder_width, &shape.chest_width, &shape.hip_width,
                        &shape.foot_width}) {
    *width *= 1 + 0.05 * normal();
  }
  shape.girth *= 1 + 0.07 * normal();

  auto scale_legs = [&shape](double factor) {
    shape.thigh *= factor;
    shape.shin *= factor;
    shape.ankle_height *= factor;
  };
  auto scale_arms = [&shape](double factor) {
    shape.upper_arm *= factor;
    shape.forearm *= factor;
    shape.hand *= factor;
  };
  auto scale_widths = [&shape](double factor) {
    shape.shoulder_width *= factor;
    shape.chest_width *= factor;
    shape.hip_width *= factor;
  };
  // The head's own spread is kept, around the kind's value.
  const double head_spread = shape.head / BodyShape().head;
  RandomShape result;
  result.min_height = 1.55;
  result.max_height = 1.95;
  if (kind == "child") {
    shape.head = Uniform(rng, 0.150, 0.175) * head_spread;
    scale_legs(Uniform(rng, 0.93, 0.98));
    scale_arms(Uniform(rng, 0.95, 1.0));
    scale_widths(Uniform(rng, 0.88, 0.96));
    shape.girth *= Uniform(rng, 0.85, 1.0);
    result.min_height = 1.10;
    result.max_height = 1.40;
  } else if (kind == "long_arms") {
    scale_arms(Uniform(rng, 1.07, 1.18));
    result.min_height = 1.60;
    result.max_height = 2.00;
  } else if (kind == "short_legs") {
    scale_legs(Uniform(rng, 0.78, 0.90));
    result.min_height = 1.50;
    result.max_height = 1.80;
  } else if (kind == "cartoon") {
    shape.head = Uniform(rng, 0.20, 0.30) * head_spread;
    scale_legs(Uniform(rng, 0.60, 0.80));
    scale_arms(Uniform(rng, 0.75, 0.95));
    const double extremities = Uniform(rng, 1.0, 1.3);
    shape.hand *= extremities;
    shape.foot_length *= extremities;
    shape.foot_width *= extremities;
    scale_widths(Uniform(rng, 1.0, 1.2));
    shape.girth *= Uniform(rng, 1.0, 1.35);
    result.min_height = 0.90;
    result.max_height = 1.60;
  } else if (kind == "build") {
    const bool heavy = Uniform(rng, 0, 1) < 0.5;
    shape.girth = heavy ? Uniform(rng, 1.20, 1.50) : Uniform(rng, 0.70, 0.85);
  }
  // Neck and trunk take what the head and legs leave of the height.
  const double legs = shape.ankle_height + shape.shin + shape.thigh;
  const double rest = 1 - shape.head - legs;
  const double upper = shape.neck + shape.trunk;
  shape.neck *= rest / upper;
  shape.trunk *= rest / upper;
  for (const ShapeParameterInfo& info : ShapeParameterTable()) {
    double* value = ShapeParameter(&shape, info.name);
    *value = std::clamp(*value, info.min, info.max);
  }
  result.shape = shape;
  result.kind = kind;
  result.suggested_height = Uniform(rng, result.min_height, result.max_height);
  return result;
}

SubjectSpec ParsePoseJson(const std::string& text, const std::string& source) {
  // Depth-limited (kMaxJsonDepth); errors name the file, the position and,
  // for a number like 1e400, the key path.
  Json root = ParseJsonText(text, source);
  if (!root.is_object()) {
    throw std::invalid_argument(source + ": a pose file is a JSON object, got " +
                                std::string(root.type_name()));
  }
  // A ground-truth file of `poseinit synth` holds its pose file under "pose".
  std::string where = source;
  if (root.contains("extremities") && root.contains("pose") && root["pose"].is_object()) {
    Json pose = root["pose"];
    root = std::move(pose);
    where = source + ": pose";
  }
  static const std::vector<std::string> kTopKeys = {
      "schema_version", "name", "base", "seed", "height", "proportions", "joints"};
  for (const auto& [key, value] : root.items()) {
    if (std::find(kTopKeys.begin(), kTopKeys.end(), key) == kTopKeys.end()) {
      PoseError(where, key,
                "unknown key (known: schema_version, name, base, seed, height, proportions, "
                "joints)");
    }
  }
  SubjectSpec spec;
  if (root.contains("schema_version")) {
    const Json& version = root["schema_version"];
    if (!version.is_number_integer() || version.get<int64_t>() != 1) {
      PoseError(where, "schema_version", "must be 1, got " + JsonReader::Show(version));
    }
  }
  if (root.contains("name")) {
    if (!root["name"].is_string()) PoseError(where, "name", "must be a string");
    spec.name = root["name"].get<std::string>();
  }
  if (root.contains("height")) {
    spec.height = ReadNumber(root["height"], where, "height", 0.1, 3.0, " metres");
  }
  if (root.contains("proportions")) {
    const Json& proportions = root["proportions"];
    if (!proportions.is_object()) PoseError(where, "proportions", "must be an object");
    for (const auto& [key, value] : proportions.items()) {
      const ShapeParameterInfo* info = nullptr;
      for (const ShapeParameterInfo& row : ShapeParameterTable()) {
        if (row.name == key) info = &row;
      }
      if (info == nullptr) {
        std::string names;
        for (const ShapeParameterInfo& row : ShapeParameterTable()) {
          names += (names.empty() ? "" : ", ") + row.name;
        }
        PoseError(where, "proportions." + key, "unknown proportion (known: " + names + ")");
      }
      *ShapeParameter(&spec.shape, key) =
          ReadNumber(value, where, "proportions." + key, info->min, info->max, "");
    }
  }
  uint32_t seed = 1;
  if (root.contains("seed")) {
    const Json& value = root["seed"];
    if (!value.is_number_integer() || value.get<int64_t>() < 0 ||
        value.get<int64_t>() > 4294967295LL) {
      PoseError(where, "seed",
                "must be an integer in [0, 4294967295], got " + JsonReader::Show(value));
    }
    seed = static_cast<uint32_t>(value.get<int64_t>());
  }
  if (root.contains("base")) {
    const Json& base = root["base"];
    if (!base.is_string()) PoseError(where, "base", "must be a string");
    const std::string name = base.get<std::string>();
    if (name == "random") {
      spec.pose = RandomPose(seed, spec.shape);
    } else {
      try {
        spec.pose = NamedPose(name, spec.shape);
      } catch (const std::invalid_argument& error) {
        PoseError(where, "base", error.what());
      }
    }
  } else if (root.contains("seed")) {
    PoseError(where, "seed", "only applies to \"base\": \"random\"");
  }
  if (root.contains("joints")) {
    const Json& joints = root["joints"];
    if (!joints.is_object()) PoseError(where, "joints", "must be an object");
    for (const auto& [joint, angles] : joints.items()) {
      std::string angle_names;
      for (const AngleRow& row : AngleTableImpl()) {
        if (row.info.joint != joint) continue;
        angle_names += (angle_names.empty() ? "" : ", ") + row.info.angle;
      }
      if (angle_names.empty()) {
        PoseError(where, "joints." + joint, "unknown joint (known: " + JointNames() + ")");
      }
      if (!angles.is_object()) {
        PoseError(where, "joints." + joint,
                  "must be an object of angles in degrees (" + angle_names + ")");
      }
      for (const auto& [angle, value] : angles.items()) {
        const AngleRow* found = nullptr;
        for (const AngleRow& row : AngleTableImpl()) {
          if (row.info.joint == joint && row.info.angle == angle) found = &row;
        }
        const std::string key = "joints." + joint + "." + angle;
        if (found == nullptr) {
          PoseError(where, key, "unknown angle (" + joint + " has: " + angle_names + ")");
        }
        found->get(spec.pose) =
            ReadNumber(value, where, key, found->info.min, found->info.max, " degrees");
      }
    }
  }
  return spec;
}

SubjectSpec ReadPoseFile(const std::string& path) {
  // A regular file (a directory, FIFO or /dev/zero is refused) of at most
  // 1 MiB: a pose file or a ground_truth.json is a few kilobytes.
  return ParsePoseJson(ReadTextFile(path, size_t{1} << 20), path);
}

std::string PoseToJson(const SubjectSpec& spec, int indent) {
  OrderedJson root;
  root["schema_version"] = 1;
  if (!spec.name.empty()) root["name"] = spec.name;
  if (spec.height > 0) root["height"] = spec.height;
  OrderedJson proportions = OrderedJson::object();
  BodyShape shape = spec.shape;
  for (const ShapeParameterInfo& info : ShapeParameterTable()) {
    proportions[info.name] = *ShapeParameter(&shape, info.name);
  }
  root["proportions"] = proportions;
  OrderedJson joints = OrderedJson::object();
  BodyPose pose = spec.pose;
  for (const AngleRow& row : AngleTableImpl()) {
    joints[row.info.joint][row.info.angle] = row.get(pose);
  }
  root["joints"] = joints;
  return root.dump(indent);
}

bool SyntheticHumanOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = "synthetic human options: " + message;
    return false;
  };
  if (!std::isfinite(height) || height <= 0) {
    return fail("height must be positive, got " + Number(height));
  }
  if (!up.allFinite() || up.norm() < 1e-9) return fail("up must be a nonzero finite vector");
  if (!std::isfinite(grid_spacing) || grid_spacing < 0.003 || grid_spacing > 0.05) {
    return fail("grid_spacing must be in [0.003, 0.05] of the height, got " +
                Number(grid_spacing));
  }
  if (!std::isfinite(blend) || blend <= 0 || blend > 0.05) {
    return fail("blend must be in (0, 0.05] of the height, got " + Number(blend));
  }
  if (!std::isfinite(collapse_edges) || collapse_edges < 0 || collapse_edges > 1) {
    return fail("collapse_edges must be in [0, 1], got " + Number(collapse_edges));
  }
  if (smoothing_iterations < 0 || smoothing_iterations > 100) {
    return fail("smoothing_iterations must be in [0, 100]");
  }
  return true;
}

const Extremity& SyntheticHuman::FindExtremity(const std::string& name) const {
  for (const Extremity& extremity : extremities) {
    if (extremity.name == name) return extremity;
  }
  throw std::invalid_argument("synthetic human: no extremity '" + name + "'");
}

const Eigen::Vector3d& SyntheticHuman::FindJoint(const std::string& name) const {
  for (const auto& [joint, position] : joints) {
    if (joint == name) return position;
  }
  throw std::invalid_argument("synthetic human: no joint '" + name + "'");
}

SyntheticHuman MakeSyntheticHuman(const BodyPose& pose, const BodyShape& shape,
                                  const SyntheticHumanOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("MakeSyntheticHuman: " + why);
  if (!shape.Check(&why)) throw std::invalid_argument("MakeSyntheticHuman: " + why);
  if (!CheckPose(pose, &why)) throw std::invalid_argument("MakeSyntheticHuman: " + why);

  const double height = options.height;
  const PosedBody body = PoseBody(shape, pose, height);
  SurfaceOptions surface;
  surface.smoothing_iterations = options.smoothing_iterations;
  surface.collapse_edges_below = options.collapse_edges;
  double spacing = options.grid_spacing * height;
  TriangleMesh mesh;
  // Where two parts nearly touch, the smooth union makes a thin bridge that
  // the grid may catch only in pieces: a few tens of faces apart from the
  // body, which are dropped. A bigger piece would be a part the grid does
  // not resolve; then the grid is refined.
  for (int attempt = 0;; ++attempt) {
    const ScalarGrid grid = SampleBody(body, spacing, options.blend * height);
    mesh = ExtractSurface(grid, surface);
    int num_components = 0;
    const std::vector<int> component = FaceComponents(mesh, &num_components);
    if (num_components <= 1) break;
    std::vector<int> size(num_components, 0);
    for (int id : component) ++size[id];
    const int largest =
        static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
    if (size[largest] >= 0.995 * mesh.NumFaces() || attempt == 2) {
      std::vector<bool> keep(component.size());
      for (size_t f = 0; f < component.size(); ++f) keep[f] = component[f] == largest;
      mesh = KeepFaces(mesh, keep);
      break;
    }
    spacing *= 0.8;
  }

  SyntheticHuman human;
  human.height = height;
  human.grid_spacing = spacing;
  human.spec.shape = shape;
  human.spec.pose = pose;
  human.spec.height = height;

  static const char* kNames[5] = {"head", "left_hand", "right_hand", "left_foot",
                                  "right_foot"};
  std::array<Vector3d, 5> tips;
  for (int e = 0; e < 5; ++e) {
    const ExtremityAxis& axis = body.extremities[e];
    const double hit = RayHit(mesh, axis.centre, axis.axis);
    const double inset = 0.1 * spacing;
    double reach = axis.half_length - inset;  // the analytic tip, inside
    if (hit < axis.half_length + 2 * spacing) reach = hit - inset;
    tips[e] = axis.centre + reach * axis.axis;
  }

  // The soles on the floor: the mesh's lowest point at 0 (the analytic
  // lowest point already is; extraction and smoothing move it by < 1 mm).
  const double floor = mesh.NumVertices() > 0 ? mesh.vertices.col(1).minCoeff() : 0.0;
  const Vector3d shift(0, -floor, 0);
  mesh.vertices.col(1).array() -= floor;
  for (Vector3d& tip : tips) tip += shift;

  const Matrix3d rotation = RotationToUp(options.up);
  human.up = rotation.col(1);
  human.facing = rotation.col(2);
  human.left = rotation.col(0);
  for (int v = 0; v < mesh.NumVertices(); ++v) {
    mesh.vertices.row(v) = (rotation * Vector3d(mesh.vertices.row(v))).transpose();
  }
  for (int e = 0; e < 5; ++e) {
    const ExtremityAxis& axis = body.extremities[e];
    Extremity extremity;
    extremity.name = kNames[e];
    extremity.tip = rotation * tips[e];
    extremity.centre = rotation * (axis.centre + shift);
    extremity.base_joint = axis.base_joint;
    extremity.base = rotation * (body.Joint(axis.base_joint) + shift);
    human.extremities.push_back(extremity);
  }
  for (const auto& [name, position] : body.joints) {
    human.joints.emplace_back(name, rotation * (position + shift));
  }
  const Eigen::VectorXd along = mesh.vertices * human.up;
  human.extent_along_up = mesh.NumVertices() > 0 ? along.maxCoeff() - along.minCoeff() : 0;
  human.mesh = std::move(mesh);
  return human;
}

}  // namespace poseinit

// Copyright poseinit authors. Ground truth reading and conversion, and the
// scoring of labelled extremities.
#include "poseinit/pipeline/score.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <stdexcept>
#include <utility>

#include "poseinit/core/json_io.h"
#include "poseinit/core/json_reader.h"

namespace poseinit {
namespace {

using Json = nlohmann::json;
using OrderedJson = nlohmann::ordered_json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Bounds on a joints file, so that its quadratic walks stay short (the
// files of ../shared/data have at most 163 joints and 2 joints a label).
constexpr size_t kMaxJoints = 2000;
constexpr size_t kMaxLabelJoints = 32;
// Ground truth and joints files are tens of kilobytes.
constexpr size_t kMaxTruthFileBytes = size_t{4} << 20;

[[noreturn]] void Fail(const std::string& path, const std::string& where,
                       const std::string& problem) {
  throw std::invalid_argument(path + ": " + (where.empty() ? "" : where + ": ") + problem);
}

const Json& Field(const Json& object, const std::string& key, const std::string& where,
                  const std::string& path) {
  if (!object.is_object()) Fail(path, where, "expected an object");
  const auto it = object.find(key);
  if (it == object.end()) {
    Fail(path, where.empty() ? key : where + "." + key, "missing");
  }
  return *it;
}

std::string Join(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
}

Eigen::Vector3d Vec3(const Json& value, const std::string& where, const std::string& path) {
  if (!value.is_array()) Fail(path, where, "expected an array of 3 numbers");
  if (value.size() != 3) {
    Fail(path, where,
         "expected an array of 3 numbers, got " + std::to_string(value.size()) + " elements");
  }
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!value[i].is_number()) Fail(path, where, "expected an array of 3 numbers");
    v[i] = value[i].get<double>();
  }
  if (!v.allFinite()) Fail(path, where, "not finite");
  return v;
}

Eigen::Vector3d FieldVec3(const Json& object, const std::string& key, const std::string& where,
                          const std::string& path) {
  return Vec3(Field(object, key, where, path), Join(where, key), path);
}

std::string FieldString(const Json& object, const std::string& key, const std::string& where,
                        const std::string& path) {
  const Json& value = Field(object, key, where, path);
  if (!value.is_string()) Fail(path, Join(where, key), "expected a string");
  return value.get<std::string>();
}

Eigen::Vector3d Direction(const Eigen::Vector3d& v, const std::string& where,
                          const std::string& path) {
  const double norm = v.norm();
  if (!(norm > 1e-12)) Fail(path, where, "zero direction");
  return std::abs(norm - 1.0) < 1e-12 ? v : Eigen::Vector3d(v / norm);
}

/// "+Y", "-x", "Z" -> unit axis; false when it is none of these.
bool ParseAxis(std::string text, Eigen::Vector3d* axis) {
  text.erase(std::remove_if(text.begin(), text.end(),
                            [](unsigned char c) { return std::isspace(c) != 0; }),
             text.end());
  double sign = 1.0;
  if (!text.empty() && (text[0] == '+' || text[0] == '-')) {
    sign = text[0] == '-' ? -1.0 : 1.0;
    text.erase(0, 1);
  }
  if (text.size() != 1) return false;
  const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(text[0])));
  if (c < 'X' || c > 'Z') return false;
  *axis = sign * Eigen::Vector3d::Unit(c - 'X');
  return true;
}

TruePart MakePart(const std::string& name, const Eigen::Vector3d& base, const Eigen::Vector3d& tip,
                  const std::string& base_joint) {
  TruePart part;
  part.name = name;
  part.type = ExtremityType(name);
  part.base = base;
  part.tip = tip;
  part.base_joint = base_joint;
  return part;
}

std::string AbsoluteNormal(const std::filesystem::path& p) {
  std::error_code error;
  std::filesystem::path absolute = std::filesystem::absolute(p, error);
  if (error) absolute = p;
  return absolute.lexically_normal().string();
}

// ---- poseinit synth's ground_truth.json (and GroundTruthToJson) ----

GroundTruth ParseSynthTruth(const Json& doc, const std::string& path) {
  GroundTruth truth;
  const Json& height = Field(doc, "height", "", path);
  if (!height.is_number()) Fail(path, "height", "expected a number");
  truth.height = height.get<double>();
  if (!(truth.height > 0.0) || !std::isfinite(truth.height)) {
    Fail(path, "height", "must be positive");
  }
  truth.up = Direction(FieldVec3(doc, "up", "", path), "up", path);
  truth.facing = Direction(FieldVec3(doc, "facing", "", path), "facing", path);
  truth.left = Direction(FieldVec3(doc, "left", "", path), "left", path);
  const Json& extremities = Field(doc, "extremities", "", path);
  if (!extremities.is_object()) Fail(path, "extremities", "expected an object");
  for (const std::string& name : ScoredExtremities()) {
    const std::string where = "extremities." + name;
    const Json& entry = Field(extremities, name, "extremities", path);
    if (!entry.is_object()) Fail(path, where, "expected an object");
    std::string base_joint;
    if (entry.contains("base_joint")) base_joint = FieldString(entry, "base_joint", where, path);
    truth.parts.push_back(MakePart(name, FieldVec3(entry, "base", where, path),
                                   FieldVec3(entry, "tip", where, path), base_joint));
  }
  if (doc.contains("source")) {
    const Json& source = doc["source"];
    truth.source = source.is_string() ? source.get<std::string>() : source.dump();
  } else {
    truth.source = path;
  }
  if (doc.contains("mesh")) {
    const std::string mesh = FieldString(doc, "mesh", "", path);
    if (!mesh.empty()) {
      const std::filesystem::path mesh_path(mesh);
      truth.mesh = AbsoluteNormal(mesh_path.is_absolute()
                                      ? mesh_path
                                      : std::filesystem::path(path).parent_path() / mesh_path);
    }
  }
  return truth;
}

// ---- ../shared/data joints files ----

/// The frame of a joints file: its up/front/left fields, else its
/// coordinate_system sentence, else the data README's +Y, +Z, +X.
void ReadJointsFrame(const Json& doc, const std::string& path, GroundTruth* truth) {
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  Eigen::Vector3d facing = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d left = Eigen::Vector3d::UnitX();
  if (doc.contains("coordinate_system") && doc["coordinate_system"].is_string()) {
    const std::string text = doc["coordinate_system"].get<std::string>();
    std::smatch match;
    Eigen::Vector3d axis;
    if (std::regex_search(text, match, std::regex("([+-][XYZxyz])\\s+up")) &&
        ParseAxis(match[1].str(), &axis)) {
      up = axis;
    }
    if (std::regex_search(text, match, std::regex("faces\\s+([+-][XYZxyz])")) &&
        ParseAxis(match[1].str(), &axis)) {
      facing = axis;
    }
    if (std::regex_search(text, match, std::regex("left is\\s+([+-][XYZxyz])")) &&
        ParseAxis(match[1].str(), &axis)) {
      left = axis;
    }
  }
  const std::pair<const char*, Eigen::Vector3d*> fields[] = {
      {"up", &up}, {"front", &facing}, {"left", &left}};
  for (const auto& [key, target] : fields) {
    if (!doc.contains(key)) continue;
    const Json& value = doc[key];
    if (value.is_string()) {
      if (!ParseAxis(value.get<std::string>(), target)) {
        Fail(path, key, "expected an axis such as \"+Y\", got \"" + value.get<std::string>() + "\"");
      }
    } else {
      *target = Direction(Vec3(value, key, path), key, path);
    }
  }
  truth->up = up;
  truth->facing = facing;
  truth->left = left;
}

double JointsHeight(const Json& doc, const Eigen::Vector3d& up, const std::string& path) {
  const Json& stats = Field(doc, "mesh_stats", "", path);
  const Eigen::Vector3d low = FieldVec3(stats, "bbox_min", "mesh_stats", path);
  const Eigen::Vector3d high = FieldVec3(stats, "bbox_max", "mesh_stats", path);
  const double height = std::abs((high - low).dot(up));
  if (!(height > 0.0)) Fail(path, "mesh_stats", "the bounding box has no extent along up");
  return height;
}

/// NAME_joints.json -> NAME.obj beside it, else the folder's only .obj.
std::string JointsMesh(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path file(path);
  const std::string filename = file.filename().string();
  const std::string suffix = "_joints.json";
  std::error_code error;
  if (filename.size() > suffix.size() &&
      filename.compare(filename.size() - suffix.size(), suffix.size(), suffix) == 0) {
    const fs::path beside =
        file.parent_path() / (filename.substr(0, filename.size() - suffix.size()) + ".obj");
    if (fs::is_regular_file(beside, error)) return AbsoluteNormal(beside);
  }
  const fs::path folder = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  std::vector<fs::path> objs;
  for (fs::directory_iterator it(folder, error), end; !error && it != end; it.increment(error)) {
    if (it->path().extension() == ".obj" && it->is_regular_file(error)) objs.push_back(it->path());
  }
  return objs.size() == 1 ? AbsoluteNormal(objs[0]) : std::string();
}

struct Joint {
  std::string parent;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

/// glTF style: "joints" [{name, parent, world_position}], labels[part] =
/// {joints: [...], extremity_position: [x, y, z]}.
void ParseGltfJointsParts(const Json& doc, const std::string& path, GroundTruth* truth) {
  const Json& joints_json = Field(doc, "joints", "", path);
  if (joints_json.size() > kMaxJoints) {
    Fail(path, "joints",
         std::to_string(joints_json.size()) + " joints, more than the " +
             std::to_string(kMaxJoints) + " a joints file may have");
  }
  std::map<std::string, Joint> joints;
  std::vector<std::string> order;
  for (size_t i = 0; i < joints_json.size(); ++i) {
    const std::string where = "joints[" + std::to_string(i) + "]";
    const Json& entry = joints_json[i];
    const std::string name = FieldString(entry, "name", where, path);
    Joint joint;
    const Json& parent = Field(entry, "parent", where, path);
    if (parent.is_string()) joint.parent = parent.get<std::string>();
    joint.position = FieldVec3(entry, "world_position", where, path);
    if (!joints.emplace(name, joint).second) Fail(path, where, "joint \"" + name + "\" repeated");
    order.push_back(name);
  }
  std::set<std::string> has_children;
  for (const auto& [name, joint] : joints) has_children.insert(joint.parent);

  const Json& labels = Field(doc, "labels", "", path);
  if (!labels.is_object()) Fail(path, "labels", "expected an object");
  std::set<std::string> labelled;
  for (const auto& [name, entry] : labels.items()) {
    if (!entry.is_object() || !entry.contains("joints") || !entry["joints"].is_array()) continue;
    for (const Json& joint : entry["joints"]) {
      if (joint.is_string()) labelled.insert(joint.get<std::string>());
    }
  }
  auto is_ancestor = [&](const std::string& ancestor, std::string joint) {
    for (size_t steps = 0; steps <= joints.size(); ++steps) {
      const auto it = joints.find(joint);
      if (it == joints.end()) return false;
      joint = it->second.parent;
      if (joint == ancestor) return true;
    }
    return false;
  };

  for (const std::string& name : ScoredExtremities()) {
    const std::string where = "labels." + name;
    if (!labels.contains(name)) {
      if (name != "head") Fail(path, where, "missing");
      // No head bone: the highest unlabelled leaf joint stands for the top of
      // the head, its parent for the base.
      const std::string* best = nullptr;
      for (const std::string& joint : order) {
        const Joint& j = joints.at(joint);
        if (has_children.count(joint) || labelled.count(joint) || !joints.count(j.parent)) continue;
        if (best == nullptr || j.position.dot(truth->up) > joints.at(*best).position.dot(truth->up)) {
          best = &joint;
        }
      }
      if (best == nullptr) {
        Fail(path, "labels", "no \"head\" label and no unlabelled leaf joint to stand for it");
      }
      const Joint& tip = joints.at(*best);
      truth->parts.push_back(
          MakePart(name, joints.at(tip.parent).position, tip.position, tip.parent));
      continue;
    }
    const Json& entry = labels[name];
    const Json& names = Field(entry, "joints", where, path);
    if (!names.is_array() || names.empty()) {
      Fail(path, where + ".joints", "expected a non-empty array of joint names");
    }
    if (names.size() > kMaxLabelJoints) {
      Fail(path, where + ".joints",
           std::to_string(names.size()) + " joints, more than the " +
               std::to_string(kMaxLabelJoints) + " a label may name");
    }
    std::vector<std::string> part_joints;
    for (const Json& joint : names) {
      if (!joint.is_string()) Fail(path, where + ".joints", "expected joint names");
      const std::string joint_name = joint.get<std::string>();
      if (!joints.count(joint_name)) {
        Fail(path, where + ".joints", "unknown joint \"" + joint_name + "\"");
      }
      part_joints.push_back(joint_name);
    }
    std::string base = part_joints.front();
    for (const std::string& candidate : part_joints) {
      const bool below_another = std::any_of(
          part_joints.begin(), part_joints.end(), [&](const std::string& other) {
            return other != candidate && is_ancestor(other, candidate);
          });
      if (!below_another) {
        base = candidate;
        break;
      }
    }
    truth->parts.push_back(MakePart(name, joints.at(base).position,
                                    FieldVec3(entry, "extremity_position", where, path), base));
  }
}

struct Bone {
  std::string parent;
  Eigen::Vector3d head = Eigen::Vector3d::Zero();
  Eigen::Vector3d tail = Eigen::Vector3d::Zero();
};

/// MakeHuman style: "joints" {name: [x, y, z]}, labels[part] = joint name,
/// skeleton.bones {name: {parent, head, tail}}.
void ParseMakeHumanParts(const Json& doc, const std::string& path, GroundTruth* truth) {
  const Json& joints_json = Field(doc, "joints", "", path);
  const Json& labels = Field(doc, "labels", "", path);
  const Json& bones_json = Field(Field(doc, "skeleton", "", path), "bones", "skeleton", path);
  if (!bones_json.is_object()) Fail(path, "skeleton.bones", "expected an object");
  if (!joints_json.is_object()) Fail(path, "joints", "expected an object");
  if (bones_json.size() > kMaxJoints || joints_json.size() > kMaxJoints) {
    Fail(path, bones_json.size() > kMaxJoints ? "skeleton.bones" : "joints",
         std::to_string(std::max(bones_json.size(), joints_json.size())) +
             " entries, more than the " + std::to_string(kMaxJoints) +
             " a joints file may have");
  }
  std::map<std::string, Bone> bones;
  for (const auto& [name, entry] : bones_json.items()) {
    const std::string where = "skeleton.bones." + name;
    Bone bone;
    const Json& parent = Field(entry, "parent", where, path);
    if (parent.is_string()) bone.parent = parent.get<std::string>();
    bone.head = FieldVec3(entry, "head", where, path);
    bone.tail = FieldVec3(entry, "tail", where, path);
    bones.emplace(name, bone);
  }
  auto joint = [&](const std::string& label_key) {
    const std::string name = FieldString(labels, label_key, "labels", path);
    if (!joints_json.contains(name)) {
      Fail(path, "labels." + label_key, "unknown joint \"" + name + "\"");
    }
    return std::make_pair(name, Vec3(joints_json[name], "joints." + name, path));
  };
  // Bones that start at `base` (within a millimetre at human scale), and all
  // bones below them.
  auto bones_from = [&](const Eigen::Vector3d& base, const std::string& where) {
    const double eps = 1e-3 * truth->height;
    std::set<std::string> chain;
    for (const auto& [name, bone] : bones) {
      if ((bone.head - base).norm() <= eps) chain.insert(name);
    }
    if (chain.empty()) Fail(path, where, "no bone of skeleton.bones starts at its joint");
    for (bool grew = true; grew;) {
      grew = false;
      for (const auto& [name, bone] : bones) {
        if (!chain.count(name) && chain.count(bone.parent)) grew = chain.insert(name).second;
      }
    }
    return chain;
  };

  for (const std::string& name : ScoredExtremities()) {
    const std::string where = "labels." + name;
    const auto [base_name, base] = joint(name);
    Eigen::Vector3d tip = base;
    if (name == "head" && labels.contains("head_top_ref")) {
      tip = joint("head_top_ref").second;
    } else {
      double farthest = -1.0;
      for (const std::string& bone : bones_from(base, where)) {
        const double distance = (bones.at(bone).tail - base).norm();
        if (distance > farthest) {
          farthest = distance;
          tip = bones.at(bone).tail;
        }
      }
    }
    truth->parts.push_back(MakePart(name, base, tip, base_name));
  }
}

GroundTruth ParseJointsTruth(const Json& doc, const std::string& path) {
  GroundTruth truth;
  ReadJointsFrame(doc, path, &truth);
  truth.height = JointsHeight(doc, truth.up, path);
  const Json& joints = Field(doc, "joints", "", path);
  if (joints.is_array()) {
    ParseGltfJointsParts(doc, path, &truth);
  } else if (joints.is_object()) {
    ParseMakeHumanParts(doc, path, &truth);
  } else {
    Fail(path, "joints", "expected an array of joints or an object of joint positions");
  }
  std::string name = std::filesystem::path(path).stem().string();
  if (doc.contains("name") && doc["name"].is_string()) name = doc["name"].get<std::string>();
  truth.source = name + " from " + path + " (joints file)";
  truth.mesh = JointsMesh(path);
  return truth;
}

OrderedJson Point(const Eigen::Vector3d& p) { return OrderedJson::array({p.x(), p.y(), p.z()}); }

double Mean(const std::vector<double>& values) {
  double sum = 0.0;
  int count = 0;
  for (const double v : values) {
    if (std::isnan(v)) continue;
    sum += v;
    ++count;
  }
  return count == 0 ? kNaN : sum / count;
}

}  // namespace

const std::vector<std::string>& ScoredExtremities() {
  static const std::vector<std::string> kNames = {"head", "left_hand", "right_hand", "left_foot",
                                                  "right_foot"};
  return kNames;
}

std::string ExtremityType(const std::string& name) {
  if (name == "head") return "head";
  if (name == "left_hand" || name == "right_hand") return "hand";
  if (name == "left_foot" || name == "right_foot") return "foot";
  throw std::invalid_argument("extremity \"" + name +
                              "\": not one of head, left_hand, right_hand, left_foot, right_foot");
}

const TruePart* GroundTruth::Find(const std::string& name) const {
  for (const TruePart& part : parts) {
    if (part.name == name) return &part;
  }
  return nullptr;
}

GroundTruth ParseGroundTruth(const std::string& text, const std::string& path) {
  // Depth-limited; malformed JSON and numbers like 1e400 are reported with
  // their position (and key path).
  const JsonReader reader(path);
  const Json doc = reader.ParseAny(text);
  if (!doc.is_object()) Fail(path, "", "expected a JSON object");
  try {
    if (doc.contains("extremities")) return ParseSynthTruth(doc, path);
    if (doc.contains("labels") && doc.contains("joints")) return ParseJointsTruth(doc, path);
  } catch (const Json::exception& error) {
    // A field read this file's checks missed: no "[json.exception...]" tag.
    throw reader.Error("unexpected content", error);
  }
  Fail(path, "",
       "neither a ground truth (no \"extremities\") nor a joints file (no \"labels\" and "
       "\"joints\")");
}

GroundTruth ReadGroundTruth(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::exists(path, error)) Fail(path, "", "no such file");
  return ParseGroundTruth(ReadTextFile(path, kMaxTruthFileBytes), path);
}

std::string GroundTruthToJson(const GroundTruth& truth, int indent) {
  OrderedJson doc;
  doc["schema_version"] = 1;
  if (!truth.mesh.empty()) doc["mesh"] = truth.mesh;
  doc["units"] = "metres";
  doc["height"] = truth.height;
  doc["up"] = Point(truth.up);
  doc["facing"] = Point(truth.facing);
  doc["left"] = Point(truth.left);
  OrderedJson extremities = OrderedJson::object();
  for (const TruePart& part : truth.parts) {
    OrderedJson entry = {{"tip", Point(part.tip)}, {"base", Point(part.base)}};
    if (!part.base_joint.empty()) entry["base_joint"] = part.base_joint;
    extremities[part.name] = entry;
  }
  doc["extremities"] = extremities;
  doc["source"] = truth.source;
  return doc.dump(indent < 0 ? -1 : indent) + (indent < 0 ? "" : "\n");
}

GroundTruth ConvertGroundTruth(const std::string& in_path, const std::string& out_path) {
  const GroundTruth truth = ReadGroundTruth(in_path);
  std::ofstream out(out_path, std::ios::binary);
  if (!out) Fail(out_path, "", "cannot open for writing");
  out << GroundTruthToJson(truth);
  if (!out) Fail(out_path, "", "cannot write");
  return truth;
}

double DistanceToSegment(const Eigen::Vector3d& point, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double length2 = ab.squaredNorm();
  if (length2 <= 0.0) return (point - a).norm();
  const double t = std::clamp((point - a).dot(ab) / length2, 0.0, 1.0);
  return (point - (a + t * ab)).norm();
}

const ExtremityScore* FrameScore::Find(const std::string& name) const {
  for (const ExtremityScore& score : extremities) {
    if (score.name == name) return &score;
  }
  return nullptr;
}

FrameScore ScoreFrame(const GroundTruth& truth,
                      const std::map<std::string, PredictedPoint>& predictions,
                      double tolerance_fraction) {
  if (!(tolerance_fraction > 0.0) || !std::isfinite(tolerance_fraction)) {
    throw std::invalid_argument("scoring: tolerance fraction must be positive, got " +
                                std::to_string(tolerance_fraction));
  }
  const std::string source = truth.source.empty() ? "ground truth" : truth.source;
  if (!(truth.height > 0.0) || !std::isfinite(truth.height)) {
    throw std::invalid_argument(source + ": height must be positive");
  }
  const std::vector<std::string>& names = ScoredExtremities();
  std::vector<const TruePart*> parts;
  for (const std::string& name : names) {
    const TruePart* part = truth.Find(name);
    if (part == nullptr) throw std::invalid_argument(source + ": no true " + name);
    parts.push_back(part);
  }
  auto distance = [](const Eigen::Vector3d& p, const TruePart& part) {
    return DistanceToSegment(p, part.base, part.tip);
  };

  FrameScore frame;
  frame.tolerance = tolerance_fraction * truth.height;
  std::vector<Eigen::Vector3d> positions(names.size(), Eigen::Vector3d::Zero());
  for (size_t i = 0; i < names.size(); ++i) {
    ExtremityScore score;
    score.name = names[i];
    score.nearest_distance = kNaN;
    score.error = kNaN;
    score.type_error = kNaN;
    const auto it = predictions.find(names[i]);
    score.found = it != predictions.end() && it->second.found;
    if (score.found) {
      positions[i] = it->second.position;
      double best = std::numeric_limits<double>::infinity();
      for (const TruePart* part : parts) {
        const double d = distance(positions[i], *part);
        if (d < best) {
          best = d;
          score.nearest_part = part->name;
        }
      }
      score.nearest_distance = best;
      if (ExtremityType(score.nearest_part) == ExtremityType(names[i]) &&
          best <= frame.tolerance) {
        score.assigned_part = score.nearest_part;
      }
      score.error = distance(positions[i], *parts[i]);
      score.type_error = score.error;
    }
    frame.extremities.push_back(score);
  }
  // Pairs (indices into names): the hands and the feet.
  const std::pair<size_t, size_t> pairs[] = {{1, 2}, {3, 4}};
  frame.extremities[0].correct = !frame.extremities[0].assigned_part.empty();
  for (const auto& [l, r] : pairs) {
    ExtremityScore& left = frame.extremities[l];
    ExtremityScore& right = frame.extremities[r];
    const bool same = !left.assigned_part.empty() && left.assigned_part == right.assigned_part;
    left.correct = !left.assigned_part.empty() && !same;
    right.correct = !right.assigned_part.empty() && !same;
    if (left.found && right.found) {
      const double swapped_left = distance(positions[l], *parts[r]);
      const double swapped_right = distance(positions[r], *parts[l]);
      if (swapped_left + swapped_right < left.error + right.error) {
        left.type_error = swapped_left;
        right.type_error = swapped_right;
      }
    } else if (left.found) {
      left.type_error = std::min(left.error, distance(positions[l], *parts[r]));
    } else if (right.found) {
      right.type_error = std::min(right.error, distance(positions[r], *parts[l]));
    }
  }
  for (ExtremityScore& score : frame.extremities) {
    score.side_correct = score.correct && score.assigned_part == score.name;
    frame.num_correct += score.correct ? 1 : 0;
    frame.num_side_correct += score.side_correct ? 1 : 0;
  }
  frame.success = frame.num_correct == static_cast<int>(names.size());
  frame.side_correct = frame.num_side_correct == static_cast<int>(names.size());
  return frame;
}

const ExtremitySummary* ScoreSummary::Find(const std::string& name) const {
  for (const ExtremitySummary& summary : extremities) {
    if (summary.name == name) return &summary;
  }
  return nullptr;
}

double Percentile(std::vector<double> values, double fraction) {
  if (!(fraction >= 0.0 && fraction <= 1.0)) {
    throw std::invalid_argument("percentile: fraction must be in [0, 1], got " +
                                std::to_string(fraction));
  }
  values.erase(std::remove_if(values.begin(), values.end(),
                              [](double v) { return std::isnan(v); }),
               values.end());
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  // The small slack keeps 0.95 x 20 from rounding up past 19.
  const double rank = std::ceil(fraction * static_cast<double>(values.size()) - 1e-9);
  const size_t index = rank < 1.0 ? 0 : static_cast<size_t>(rank) - 1;
  return values[std::min(index, values.size() - 1)];
}

ScoreSummary Summarize(const std::vector<FrameScore>& frames) {
  ScoreSummary summary;
  summary.num_frames = static_cast<int>(frames.size());
  const double n = frames.empty() ? 1.0 : static_cast<double>(frames.size());
  int successes = 0;
  int side_correct = 0;
  for (const FrameScore& frame : frames) {
    successes += frame.success ? 1 : 0;
    side_correct += frame.side_correct ? 1 : 0;
  }
  summary.success_rate = successes / n;
  summary.side_correct_rate = side_correct / n;
  std::vector<double> all_errors;
  std::vector<double> all_type_errors;
  for (const std::string& name : ScoredExtremities()) {
    ExtremitySummary extremity;
    extremity.name = name;
    int correct = 0;
    int side = 0;
    std::vector<double> errors;
    std::vector<double> type_errors;
    for (const FrameScore& frame : frames) {
      const ExtremityScore* score = frame.Find(name);
      if (score == nullptr) continue;
      correct += score->correct ? 1 : 0;
      side += score->side_correct ? 1 : 0;
      if (!score->found) continue;
      ++extremity.num_found;
      errors.push_back(score->error);
      type_errors.push_back(score->type_error);
    }
    extremity.correct_rate = correct / n;
    extremity.side_correct_rate = side / n;
    extremity.mean_error = Mean(errors);
    extremity.p95_error = Percentile(errors, 0.95);
    extremity.mean_type_error = Mean(type_errors);
    extremity.p95_type_error = Percentile(type_errors, 0.95);
    summary.num_found += extremity.num_found;
    all_errors.insert(all_errors.end(), errors.begin(), errors.end());
    all_type_errors.insert(all_type_errors.end(), type_errors.begin(), type_errors.end());
    summary.extremities.push_back(extremity);
  }
  summary.mean_error = Mean(all_errors);
  summary.p95_error = Percentile(all_errors, 0.95);
  summary.mean_type_error = Mean(all_type_errors);
  summary.p95_type_error = Percentile(all_type_errors, 0.95);
  return summary;
}

}  // namespace poseinit

// Copyright poseinit authors.
#include "poseinit/pipeline/evaluate.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <mutex>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <tuple>

#include "poseinit/core/file_write.h"
#include "poseinit/pipeline/labels_io.h"
#include "poseinit/pipeline/overlay.h"
#include "poseinit/pipeline/plot.h"
#include "poseinit/visualhull/mesh_check.h"
#include "poseinit/visualhull/mesh_io.h"
#include "poseinit/visualhull/render.h"
#include "poseinit/visualhull/rig.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Fixed(double value, int digits) {
  if (!std::isfinite(value)) return std::isnan(value) ? "-" : (value > 0 ? "inf" : "-inf");
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << value;
  return out.str();
}

std::string Percent(int count, int total) {
  if (total <= 0) return "-";
  return Fixed(100.0 * count / total, 1) + "%";
}

// The 1-minute load average (Linux /proc/loadavg); NaN where unknown.
double LoadAverage() {
  std::ifstream in("/proc/loadavg");
  double load = kNaN;
  if (!(in >> load)) return kNaN;
  return load;
}

double Median(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(),
                              [](double v) { return !std::isfinite(v); }),
               values.end());
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// Severity of a failure, for the gallery: fewer correct extremities first,
// then a larger summed side-agnostic error (a missing extremity counts as
// one body height).
struct Severity {
  int num_correct = 5;
  double error = 0.0;
};

Severity SeverityOf(const EvaluationFrame& frame) {
  Severity severity;
  severity.num_correct = frame.facts.score.num_correct;
  const double height = frame.height > 0 ? frame.height : 1.0;
  for (const ExtremityScore& e : frame.facts.score.extremities) {
    severity.error += std::isfinite(e.type_error) ? e.type_error / height : 1.0;
  }
  return severity;
}

bool Worse(const Severity& a, const Severity& b) {
  if (a.num_correct != b.num_correct) return a.num_correct < b.num_correct;
  return a.error > b.error;
}

// The views and (when the pipeline ran) the result of a failed frame,
// kept for the gallery.
struct KeptFrame {
  int frame = 0;
  Severity severity;
  std::optional<LabelResult> result;
  std::vector<OverlayView> views;
};

// The worst failures of each class, at most `capacity` per class.
class FailureKeeper {
 public:
  explicit FailureKeeper(int capacity) : capacity_(capacity) {}

  // Whether a failure of this severity would be kept (cheap, to skip the
  // views' cost).
  bool WouldKeep(FailureClass failure, const Severity& severity) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::vector<KeptFrame>& kept = kept_[failure];
    return capacity_ > 0 &&
           (static_cast<int>(kept.size()) < capacity_ || Worse(severity, kept.back().severity));
  }

  void Offer(FailureClass failure, KeptFrame frame) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (capacity_ <= 0) return;
    std::vector<KeptFrame>& kept = kept_[failure];
    const auto at = std::upper_bound(
        kept.begin(), kept.end(), frame,
        [](const KeptFrame& a, const KeptFrame& b) { return Worse(a.severity, b.severity); });
    kept.insert(at, std::move(frame));
    if (static_cast<int>(kept.size()) > capacity_) kept.pop_back();
  }

  // The gallery: the worst of each class in turn, `count` in all.
  std::vector<KeptFrame> Take(int count) {
    std::vector<KeptFrame> taken;
    std::map<FailureClass, size_t> next;
    bool any = true;
    while (static_cast<int>(taken.size()) < count && any) {
      any = false;
      for (const FailureClass failure : FailureClasses()) {
        std::vector<KeptFrame>& kept = kept_[failure];
        size_t& i = next[failure];
        if (i < kept.size() && static_cast<int>(taken.size()) < count) {
          taken.push_back(std::move(kept[i++]));
          any = true;
        }
      }
    }
    return taken;
  }

 private:
  int capacity_ = 0;
  std::mutex mutex_;
  std::map<FailureClass, std::vector<KeptFrame>> kept_;
};

std::map<std::string, PredictedPoint> PredictionsOf(const LabelResult& result) {
  std::map<std::string, PredictedPoint> predictions;
  for (const PartLabel& label : result.labels) {
    predictions[label.name] = {label.found, label.position};
  }
  return predictions;
}

std::string ErrorStage(const std::string& message) {
  return message.find("visual hull") != std::string::npos ||
                 message.find("hull is empty") != std::string::npos
             ? "hull"
             : "skeleton";
}

std::string Join(const std::vector<std::string>& items, const std::string& separator) {
  std::string text;
  for (const std::string& item : items) text += (text.empty() ? "" : separator) + item;
  return text;
}

// Fills the frame from a finished (or failed) pipeline run.
void Finish(const GroundTruth& truth, int true_genus, const LabelResult* result,
            const std::string& error, const FailureRule& rule, double tolerance_fraction,
            EvaluationFrame* frame) {
  frame->height = truth.height;
  frame->labelled = result != nullptr;
  frame->error = error;
  if (result) frame->predictions = PredictionsOf(*result);
  frame->facts.score = ScoreFrame(truth, frame->predictions, tolerance_fraction);
  if (result) {
    // The hull, or for mesh input the prepared mesh the skeleton was made of.
    frame->hull_volume = MeshVolume(result->input_kind == "mesh" || !result->hull
                                        ? result->skeleton_mesh
                                        : *result->hull);
    frame->facts.hull_volume_ratio = frame->true_volume > 0 && frame->hull_volume > 0
                                         ? frame->hull_volume / frame->true_volume
                                         : kNaN;
    frame->facts.hull_genus = MeshGenus(result->input_kind == "mesh" || !result->hull
                                            ? result->skeleton_mesh
                                            : *result->hull);
    frame->facts.true_genus = true_genus;
    frame->facts.num_leaves = CountLeaves(result->tree.tree);
    frame->facts.parts_without_leaf =
        PartsWithoutLeaf(truth, result->tree.tree, frame->facts.score.tolerance);
    frame->tree_vertices = result->tree.tree.NumVertices();
    frame->loops_broken = result->tree.num_loops_broken;
    const Eigen::Vector3d up = truth.up.normalized();
    const Eigen::Vector3d used = result->subject.facing - result->subject.facing.dot(up) * up;
    const Eigen::Vector3d real = truth.facing - truth.facing.dot(up) * up;
    if (used.norm() > 1e-9 && real.norm() > 1e-9) {
      const double c = std::clamp(used.normalized().dot(real.normalized()), -1.0, 1.0);
      frame->facing_error_deg = std::acos(c) * 180.0 / M_PI;
    }
    frame->up_source = result->subject.up_source;
    if (result->subject.up.norm() > 1e-12) {
      const double c = std::clamp(result->subject.up.normalized().dot(up), -1.0, 1.0);
      frame->up_error_deg = std::acos(c) * 180.0 / M_PI;
    }
    if (result->preparation) {
      const PreparedMesh& prep = *result->preparation;
      std::vector<std::string> done;
      if (prep.repaired) done.push_back("repaired");
      if (prep.reduced) done.push_back("reduced");
      if (prep.refined) done.push_back("refined");
      frame->preparation = done.empty() ? "as is" : Join(done, " ");
    }
    frame->hull_surface_offset = result->hull_surface_offset.value_or(0.0);
    frame->contact_leaves = static_cast<int>(result->contact_leaves.size());
    frame->relative_cost = result->confidence.relative_cost;
    frame->relative_margin = result->confidence.relative_margin;
    frame->timings_ms = result->timings_ms;
    frame->total_ms = 0;
    for (const auto& [stage, ms] : result->timings_ms) frame->total_ms += ms;
  } else {
    frame->facts.error_stage = ErrorStage(error);
    frame->total_ms = kNaN;
  }
  frame->failure = ClassifyFailure(frame->facts, rule);
}

// The camera ring of MakeRing's defaults, scaled for a subject `height`
// tall (the defaults suit 1.75 m).
CameraSet RingFor(int views, double height, int width, int height_px) {
  RigOptions rig;
  const double scale = height / 1.75;
  rig.cameras = views;
  rig.radius *= scale;
  rig.height *= scale;
  rig.target *= scale;
  rig.width = width;
  rig.height_px = height_px;
  return MakeRing(rig);
}

// Everything every frame of one subject shares.
struct Subject {
  GroundTruth truth;
  TriangleMesh mesh;
  double true_volume = 0.0;
  int true_genus = -1;
  std::string kind;
  std::string name;
};

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

std::string CsvNumber(double value, int digits = 6) {
  if (!std::isfinite(value)) return "";
  std::ostringstream out;
  out << std::setprecision(digits) << value;
  return out.str();
}

// Every stage that occurs in the frames, in pipeline order (the order of
// first appearance, a stage seen later inserted after its predecessor).
std::vector<std::string> StageNames(const std::vector<EvaluationFrame>& frames) {
  std::vector<std::string> names;
  for (const EvaluationFrame& frame : frames) {
    size_t at = 0;
    for (const auto& [stage, ms] : frame.timings_ms) {
      const auto found = std::find(names.begin(), names.end(), stage);
      if (found == names.end()) {
        names.insert(names.begin() + static_cast<std::ptrdiff_t>(std::min(at, names.size())),
                     stage);
        ++at;
      } else {
        at = static_cast<size_t>(found - names.begin()) + 1;
      }
    }
  }
  return names;
}

double StageMs(const EvaluationFrame& frame, const std::string& stage) {
  for (const auto& [name, ms] : frame.timings_ms) {
    if (name == stage) return ms;
  }
  return kNaN;
}

// One short phrase per extremity: "ok", "wrong side", "not found", or
// where it went.
std::string DescribeExtremity(const ExtremityScore& e, double tolerance) {
  if (e.side_correct) return "ok";
  if (e.correct) return "wrong side";
  if (!e.found) return "not found";
  if (!e.assigned_part.empty()) return "same part as the other";
  if (ExtremityType(e.nearest_part) != ExtremityType(e.name)) {
    return "on " + e.nearest_part;
  }
  return Fixed(e.nearest_distance, 2) + " m off (tol " + Fixed(tolerance, 2) + ")";
}

std::string DescribeFrame(const EvaluationFrame& frame) {
  std::string text;
  for (const ExtremityScore& e : frame.facts.score.extremities) {
    if (e.side_correct) continue;
    text += (text.empty() ? "" : "; ") + e.name + " " +
            DescribeExtremity(e, frame.facts.score.tolerance);
  }
  return text.empty() ? "all right" : text;
}

// Whether the run turns its subjects (the labels then name the orientation,
// "given" included).
bool Oriented(const EvaluateOptions& o) {
  return o.orientations.size() != 1 || o.orientations.front() != "given";
}

std::string ConditionLabel(const EvaluationCondition& c, bool orientation) {
  const std::string prefix = orientation ? c.orientation + ": " : "";
  if (c.views == 0) {
    return prefix + "mesh " + ToString(c.mode) + " " + ToString(c.cost) + " cleanup " +
           (c.cleanup ? "on" : "off");
  }
  return prefix + std::to_string(c.views) + " views, noise " + c.noise + ", res " +
         std::to_string(c.resolution) + ", " + ToString(c.mode) + ", " + ToString(c.cost) +
         ", cleanup " + (c.cleanup ? "on" : "off");
}

// The condition without its orientation, for the per-case table.
std::string InputLabel(const EvaluationCondition& c) { return ConditionLabel(c, false); }

// Fields of the condition that differ across the grid, for legends.
std::string VaryingLabel(const EvaluationCondition& c, const std::vector<EvaluationCondition>& all,
                         const std::string& skip) {
  const auto varies = [&](auto get) {
    for (const EvaluationCondition& other : all) {
      if (get(other) != get(all.front())) return true;
    }
    return false;
  };
  std::vector<std::string> parts;
  if (varies([](const EvaluationCondition& x) { return x.orientation; })) {
    parts.push_back(c.orientation);
  }
  if (skip != "views" && varies([](const EvaluationCondition& x) { return x.views; })) {
    parts.push_back(std::to_string(c.views) + " views");
  }
  if (skip != "noise" && varies([](const EvaluationCondition& x) { return x.noise; })) {
    parts.push_back("noise " + c.noise);
  }
  if (varies([](const EvaluationCondition& x) { return x.resolution; })) {
    parts.push_back("res " + std::to_string(c.resolution));
  }
  if (varies([](const EvaluationCondition& x) { return ToString(x.mode); })) {
    parts.push_back(ToString(c.mode));
  }
  if (varies([](const EvaluationCondition& x) { return ToString(x.cost); })) {
    parts.push_back(ToString(c.cost));
  }
  if (varies([](const EvaluationCondition& x) { return x.cleanup; })) {
    parts.push_back(std::string("cleanup ") + (c.cleanup ? "on" : "off"));
  }
  std::string label;
  for (const std::string& part : parts) label += (label.empty() ? "" : ", ") + part;
  return label;
}

}  // namespace

// ---------------------------------------------------------------------------
// Noise, conditions, classification.

const std::vector<std::string>& NoiseLevelNames() {
  static const std::vector<std::string> names = {"none", "mild", "strong"};
  return names;
}

SilhouetteNoiseOptions NoiseLevel(const std::string& name, uint32_t seed) {
  SilhouetteNoiseOptions noise;
  noise.seed = seed;
  if (name == "none") return noise;
  if (name == "mild") {
    noise.erode_pixels = 1;
    noise.num_holes = 2;
    noise.hole_radius = 2.0;
    noise.salt_pepper = 0.0002;
    return noise;
  }
  if (name == "strong") {
    noise.erode_pixels = 2;
    noise.missed_tips = 1;
    noise.tip_radius = 12.0;
    noise.num_holes = 6;
    noise.hole_radius = 3.0;
    noise.salt_pepper = 0.001;
    return noise;
  }
  throw std::invalid_argument("noise level '" + name + "' is unknown (none, mild, strong)");
}

// ---------------------------------------------------------------------------
// Orientations.

const std::vector<SubjectOrientation>& SubjectOrientations() {
  static const std::vector<SubjectOrientation> orientations = [] {
    // Quarter turns written exactly (no 6e-17 from cos(pi/2)).
    const auto about = [](int axis, int quarter_turns) {
      const int q = ((quarter_turns % 4) + 4) % 4;
      const double c = q == 0 ? 1 : q == 2 ? -1 : 0;
      const double s = q == 1 ? 1 : q == 3 ? -1 : 0;
      Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      r(a, a) = c;
      r(a, b) = -s;
      r(b, a) = s;
      r(b, b) = c;
      return r;
    };
    const Eigen::Matrix3d tilt =
        Eigen::AngleAxisd(30.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
    return std::vector<SubjectOrientation>{
        {"given", "as the file has it", Eigen::Matrix3d::Identity()},
        {"zup", "Z-up export, Blender's default: +Y becomes +Z, +Z becomes -Y", about(0, 1)},
        {"upside-down", "head down, still facing +Z: 180 degrees about the front-back axis",
         about(2, 2)},
        {"yaw90", "turned 90 degrees about up, facing +X", about(1, 1)},
        {"yaw180", "turned 180 degrees about up, facing -Z", about(1, 2)},
        {"yaw270", "turned 270 degrees about up, facing -X", about(1, 3)},
        {"tilt30", "leaning 30 degrees forward, about the left-right axis", tilt},
        {"lying", "lying on its back, face up towards +Y, head towards -Z", about(0, -1)},
    };
  }();
  return orientations;
}

std::string OrientationNames() {
  std::string names;
  for (const SubjectOrientation& o : SubjectOrientations()) {
    names += (names.empty() ? "" : ",") + o.name;
  }
  return names;
}

const SubjectOrientation& FindOrientation(const std::string& name) {
  for (const SubjectOrientation& o : SubjectOrientations()) {
    if (o.name == name) return o;
  }
  std::string listed;
  for (const SubjectOrientation& o : SubjectOrientations()) {
    listed += (listed.empty() ? "" : ", ") + o.name;
  }
  throw std::invalid_argument("--orientations: unknown orientation '" + name + "' (" + listed +
                              ")");
}

Eigen::Matrix3d OrientationRotation(const std::string& name, const GroundTruth& truth) {
  const Eigen::Matrix3d& rotation = FindOrientation(name).rotation;
  const double up_norm = truth.up.norm();
  if (!(up_norm > 1e-12) || !std::isfinite(up_norm)) {
    throw std::invalid_argument(truth.source + ": the ground truth's up is zero");
  }
  const Eigen::Vector3d up = truth.up / up_norm;
  const Eigen::Vector3d along = truth.facing - truth.facing.dot(up) * up;
  if (!(along.norm() > 1e-9 * std::max(1.0, truth.facing.norm()))) {
    throw std::invalid_argument(truth.source +
                                ": the ground truth's facing is parallel to its up");
  }
  const Eigen::Vector3d facing = along.normalized();
  Eigen::Matrix3d frame;
  frame.col(0) = up.cross(facing);
  frame.col(1) = up;
  frame.col(2) = facing;
  if (frame.isIdentity(1e-12)) return rotation;
  return frame * rotation * frame.transpose();
}

OrientedSubject OrientSubject(const TriangleMesh& mesh, const GroundTruth& truth,
                              const std::string& name) {
  if (mesh.NumVertices() == 0) {
    throw std::invalid_argument(truth.source + ": cannot turn an empty mesh");
  }
  OrientedSubject out;
  out.rotation = OrientationRotation(name, truth);
  const Eigen::Vector3d lo = mesh.vertices.colwise().minCoeff().transpose();
  const Eigen::Vector3d hi = mesh.vertices.colwise().maxCoeff().transpose();
  out.centre = 0.5 * (lo + hi);
  out.mesh = mesh;
  out.truth = truth;
  if (name == "given") return out;  // bit for bit as read
  const Eigen::Matrix3d& r = out.rotation;
  const auto point = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d {
    return out.centre + r * (p - out.centre);
  };
  for (Eigen::Index i = 0; i < out.mesh.vertices.rows(); ++i) {
    const Eigen::Vector3d p = mesh.vertices.row(i).transpose();
    out.mesh.vertices.row(i) = point(p).transpose();
  }
  for (TruePart& part : out.truth.parts) {
    part.base = point(part.base);
    part.tip = point(part.tip);
  }
  out.truth.up = r * truth.up;
  out.truth.facing = r * truth.facing;
  out.truth.left = r * truth.left;
  return out;
}

std::string EvaluationCondition::Name() const {
  const std::string tail = ToString(mode) + "_" + ToString(cost) + "_" + (cleanup ? "on" : "off") +
                           (orientation == "given" ? "" : "_" + orientation);
  if (views == 0) return "mesh_" + tail;
  return "v" + std::to_string(views) + "_" + noise + "_r" + std::to_string(resolution) + "_" +
         tail;
}

LabelOptions EvaluationCondition::Apply(const LabelOptions& base) const {
  LabelOptions options = base;
  if (resolution > 0) options.hull.resolution = resolution;
  options.mode = mode;
  options.cost = cost;
  if (!cleanup) {
    options.tree.spur_radius_factor = 0.0;
    options.tree.merge_radius_factor = 0.0;
  }
  return options;
}

std::string ToString(FailureClass failure) {
  switch (failure) {
    case FailureClass::kNone: return "none";
    case FailureClass::kHull: return "hull";
    case FailureClass::kSkeleton: return "skeleton";
    case FailureClass::kAlignment: return "alignment";
    case FailureClass::kSide: return "side";
  }
  return "none";
}

const std::vector<FailureClass>& FailureClasses() {
  static const std::vector<FailureClass> classes = {
      FailureClass::kHull, FailureClass::kSkeleton, FailureClass::kAlignment,
      FailureClass::kSide};
  return classes;
}

bool FailureRule::Check(std::string* why) const {
  const auto fail = [why](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  if (!(std::isfinite(min_hull_ratio) && std::isfinite(max_hull_ratio) && min_hull_ratio > 0 &&
        min_hull_ratio < max_hull_ratio)) {
    return fail("hull ratio bounds must satisfy 0 < min < max (got " +
                Fixed(min_hull_ratio, 3) + ", " + Fixed(max_hull_ratio, 3) + ")");
  }
  if (limbs < 1) return fail("limbs must be >= 1");
  return true;
}

FailureClass ClassifyFailure(const FrameFacts& facts, const FailureRule& rule) {
  if (facts.score.side_correct) return FailureClass::kNone;
  // Every extremity on its part: only left and right are wrong, whatever
  // the hull and the tree look like (they did not stop the labelling).
  if (facts.score.success) return FailureClass::kSide;
  if (facts.error_stage == "hull") return FailureClass::kHull;
  if (!facts.error_stage.empty()) return FailureClass::kSkeleton;
  const double ratio = facts.hull_volume_ratio;
  if (std::isfinite(ratio) && (ratio < rule.min_hull_ratio || ratio > rule.max_hull_ratio)) {
    return FailureClass::kHull;
  }
  if (facts.num_leaves >= 0 &&
      (facts.num_leaves != rule.limbs || !facts.parts_without_leaf.empty())) {
    return FailureClass::kSkeleton;
  }
  return FailureClass::kAlignment;
}

std::vector<std::string> PartsWithoutLeaf(const GroundTruth& truth, const WeightedTree& tree,
                                          double tolerance) {
  std::map<int, int> degree;
  for (const TreeEdge& edge : tree.Edges()) {
    ++degree[edge.u];
    ++degree[edge.v];
  }
  std::vector<Eigen::Vector3d> leaves;
  for (const TreeVertex& vertex : tree.Vertices()) {
    if (degree[vertex.id] == 1 && vertex.position) {
      leaves.emplace_back((*vertex.position)[0], (*vertex.position)[1], (*vertex.position)[2]);
    }
  }
  std::vector<std::string> missing;
  for (const std::string& name : ScoredExtremities()) {
    const TruePart* part = truth.Find(name);
    if (!part) continue;
    bool near = false;
    for (const Eigen::Vector3d& leaf : leaves) {
      near |= DistanceToSegment(leaf, part->base, part->tip) <= tolerance;
    }
    if (!near) missing.push_back(name);
  }
  return missing;
}

int MeshGenus(const TriangleMesh& mesh) {
  const MeshTopology topology = AnalyzeMesh(mesh);
  if (!topology.IsClosedManifold() || topology.num_components != 1) return -1;
  return (2 - topology.euler_characteristic) / 2;
}

int CountLeaves(const WeightedTree& tree) {
  std::map<int, int> degree;
  for (const TreeEdge& edge : tree.Edges()) {
    ++degree[edge.u];
    ++degree[edge.v];
  }
  int leaves = 0;
  for (const auto& [id, d] : degree) leaves += d == 1;
  return leaves;
}

GroundTruth TruthOfSubject(const SyntheticHuman& human) {
  GroundTruth truth;
  truth.height = human.height;
  truth.up = human.up;
  truth.facing = human.facing;
  truth.left = human.left;
  for (const std::string& name : ScoredExtremities()) {
    const Extremity& e = human.FindExtremity(name);
    truth.parts.push_back({e.name, ExtremityType(e.name), e.base, e.tip, e.base_joint});
  }
  truth.source = human.spec.name;
  return truth;
}

SubjectShape ShapeOfSubject(uint32_t seed, bool random_shapes) {
  SubjectShape subject;
  if (!random_shapes) return subject;
  const RandomShape drawn = RandomBodyShape(seed);
  subject.shape = drawn.shape;
  subject.kind = drawn.kind;
  subject.height = drawn.suggested_height;
  return subject;
}

std::vector<EvaluationCondition> EvaluateOptions::Conditions() const {
  std::vector<EvaluationCondition> conditions;
  const bool mesh = !meshes_dir.empty();
  // (views, noise, resolution) of the inputs: mesh input labels the mesh
  // itself (0, "-", 0), and with via_silhouettes the grid of views after it.
  std::vector<std::tuple<int, std::string, int>> inputs;
  if (mesh) inputs.emplace_back(0, "-", 0);
  if (!mesh || via_silhouettes) {
    for (const int v : views) {
      for (const std::string& n : noise) {
        for (const int r : resolutions) inputs.emplace_back(v, n, r);
      }
    }
  }
  for (const std::string& orientation : orientations) {
    for (const auto& [v, n, r] : inputs) {
      for (const AlignmentMode m : modes) {
        for (const CostFunction c : costs) {
          for (const bool clean : cleanup) {
            EvaluationCondition condition;
            condition.orientation = orientation;
            condition.views = v;
            condition.noise = n;
            condition.resolution = r;
            condition.mode = m;
            condition.cost = c;
            condition.cleanup = clean;
            conditions.push_back(condition);
          }
        }
      }
    }
  }
  return conditions;
}

bool EvaluateOptions::Check(std::string* why) const {
  const auto fail = [why](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  const auto duplicates = [](auto list) {
    std::sort(list.begin(), list.end());
    return std::adjacent_find(list.begin(), list.end()) != list.end();
  };
  if (via_silhouettes && meshes_dir.empty()) {
    return fail("--via-silhouettes: only with --meshes (generated subjects are always seen "
                "through views)");
  }
  if (orientations.empty()) return fail("--orientations: no orientation");
  for (const std::string& o : orientations) {
    try {
      FindOrientation(o);
    } catch (const std::invalid_argument& error) {
      return fail(error.what());
    }
  }
  if (duplicates(orientations)) return fail("--orientations: an orientation is repeated");
  if (meshes_dir.empty() && num_subjects < 1) return fail("--subjects: must be >= 1");
  if (meshes_dir.empty() || via_silhouettes) {
    if (views.empty()) return fail("--views: no view count");
    for (const int v : views) {
      if (v < 2 || v > 64) {
        return fail("--views: " + std::to_string(v) + " is outside [2, 64]");
      }
    }
    if (duplicates(views)) return fail("--views: a view count is repeated");
    for (const int v : views) {
      if (label.hull.max_misses >= v) {
        return fail("--max-misses: " + std::to_string(label.hull.max_misses) +
                    " would let every one of " + std::to_string(v) + " views miss a voxel");
      }
    }
    if (noise.empty()) return fail("--noise: no noise level");
    for (const std::string& n : noise) {
      if (std::find(NoiseLevelNames().begin(), NoiseLevelNames().end(), n) ==
          NoiseLevelNames().end()) {
        return fail("--noise: '" + n + "' is unknown (none, mild, strong)");
      }
    }
    if (duplicates(noise)) return fail("--noise: a level is repeated");
    if (resolutions.empty()) return fail("--resolution: no resolution");
    for (const int r : resolutions) {
      if (r < 4 || r > 2048) {
        return fail("--resolution: " + std::to_string(r) + " is outside [4, 2048]");
      }
    }
    if (duplicates(resolutions)) return fail("--resolution: a resolution is repeated");
    if (width <= 0 || height <= 0) return fail("image size must be positive");
  }
  if (modes.empty()) return fail("--modes: no mode");
  std::vector<std::string> mode_names;
  for (const AlignmentMode m : modes) mode_names.push_back(ToString(m));
  if (duplicates(mode_names)) return fail("--modes: a mode is repeated");
  if (costs.empty()) return fail("--costs: no cost");
  std::vector<std::string> cost_names;
  for (const CostFunction c : costs) cost_names.push_back(ToString(c));
  if (duplicates(cost_names)) return fail("--costs: a cost is repeated");
  if (cleanup.empty()) return fail("--cleanup: no value");
  if (duplicates(std::vector<int>(cleanup.begin(), cleanup.end()))) {
    return fail("--cleanup: a value is repeated");
  }
  if (num_threads < 0) return fail("--threads: must be >= 0");
  if (!(tolerance_fraction > 0 && std::isfinite(tolerance_fraction))) {
    return fail("--tolerance: must be positive");
  }
  if (gallery_size < 0) return fail("--gallery: must be >= 0");
  std::string reason;
  if (!rule.Check(&reason)) return fail("--hull-ratio: " + reason);
  for (const EvaluationCondition& condition : Conditions()) {
    if (!condition.Apply(label).Check(&reason)) return fail("label options: " + reason);
  }
  return true;
}

// ---------------------------------------------------------------------------
// Meshes with ground truth.

std::vector<TruthMesh> FindGroundTruthMeshes(const std::string& dir) {
  std::error_code error;
  if (!fs::is_directory(dir, error)) throw std::invalid_argument(dir + ": not a folder");
  const auto ends_with = [](const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  const auto is_mesh = [](const fs::path& p) {
    std::string ext = p.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    return ext == ".ply" || ext == ".obj" || ext == ".off" || ext == ".stl";
  };
  const auto is_gltf = [](const fs::path& p) {
    std::string ext = p.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    return ext == ".glb" || ext == ".gltf";
  };
  std::vector<fs::path> files;
  for (fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied,
                                           error),
       end;
       it != end; it.increment(error)) {
    if (error) break;
    if (!it->is_regular_file(error)) continue;
    const std::string name = it->path().filename().string();
    if (ends_with(name, "_joints.json") || ends_with(name, ".ground_truth.json") ||
        name == "ground_truth.json") {
      files.push_back(it->path());
    }
  }
  if (error) throw std::invalid_argument(dir + ": " + error.message());
  std::sort(files.begin(), files.end());
  std::vector<TruthMesh> meshes;
  for (const fs::path& file : files) {
    const std::string name = file.filename().string();
    TruthMesh entry;
    entry.truth_path = file.string();
    std::string stem = fs::relative(file, dir, error).string();
    if (error || stem.empty()) stem = file.string();
    for (const std::string suffix : {"_joints.json", ".ground_truth.json", "ground_truth.json"}) {
      if (ends_with(stem, suffix)) {
        stem = stem.substr(0, stem.size() - suffix.size());
        break;
      }
    }
    while (!stem.empty() && (stem.back() == '/' || stem.back() == '.')) stem.pop_back();
    entry.name = stem.empty() ? name : stem;
    const GroundTruth truth = ReadGroundTruth(file.string());
    if (!truth.mesh.empty() && fs::exists(truth.mesh, error)) {
      entry.mesh_path = truth.mesh;
    } else if (ends_with(name, ".ground_truth.json")) {
      const std::string base = name.substr(0, name.size() - std::string(".ground_truth.json").size());
      for (const std::string ext : {".ply", ".obj", ".off", ".stl", ".glb", ".gltf"}) {
        const fs::path candidate = file.parent_path() / (base + ext);
        if (fs::exists(candidate, error)) {
          entry.mesh_path = candidate.string();
          break;
        }
      }
    } else if (name == "ground_truth.json") {
      // The folder's only mesh; a glTF (.glb, .gltf) only when there is no
      // other, so that a folder with NAME.obj and the NAME.glb it came from
      // keeps its .obj.
      std::vector<fs::path> candidates, gltf;
      for (const fs::directory_entry& e : fs::directory_iterator(file.parent_path(), error)) {
        if (!e.is_regular_file(error)) continue;
        if (is_mesh(e.path())) candidates.push_back(e.path());
        if (is_gltf(e.path())) gltf.push_back(e.path());
      }
      if (candidates.empty()) candidates = gltf;
      if (candidates.size() == 1) entry.mesh_path = candidates.front().string();
    }
    if (entry.mesh_path.empty()) {
      throw std::invalid_argument(file.string() + ": no mesh found for this ground truth" +
                                  (truth.mesh.empty() ? "" : " (it names " + truth.mesh + ")"));
    }
    meshes.push_back(entry);
  }
  if (meshes.empty()) {
    throw std::invalid_argument(dir + ": no ground-truth file (*_joints.json, "
                                "*.ground_truth.json, ground_truth.json) under it");
  }
  return meshes;
}

// ---------------------------------------------------------------------------
// The run.

EvaluationReport RunEvaluation(const EvaluateOptions& options, const std::string& out_dir,
                               const std::function<void(int, int, int)>& progress) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);
  EvaluationReport report;
  report.options = options;
  report.conditions = options.Conditions();
  const bool mesh_input = !options.meshes_dir.empty();
  std::vector<TruthMesh> meshes;
  if (mesh_input) meshes = FindGroundTruthMeshes(options.meshes_dir);
  const int num_subjects = mesh_input ? static_cast<int>(meshes.size()) : options.num_subjects;
  const int num_conditions = static_cast<int>(report.conditions.size());
  const int total = num_subjects * num_conditions;
  std::vector<EvaluationFrame> frames(static_cast<size_t>(total));
  std::vector<char> present(static_cast<size_t>(total), 0);
  std::vector<std::string> skipped(static_cast<size_t>(num_subjects));
  const int hardware = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  report.num_workers =
      std::max(1, std::min(num_subjects, options.num_threads > 0 ? options.num_threads : hardware));
  FailureKeeper keeper(options.gallery_size);
  std::atomic<int> next{0};
  std::atomic<int> done{0};
  std::atomic<int> failed{0};
  std::mutex progress_mutex;
  const auto tick = [&](int frames_done, bool frame_failed) {
    done += frames_done;
    if (frame_failed) ++failed;
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(done, total, failed);
    }
  };

  LabelOptions base = options.label;
  base.num_threads = 1;
  RenderOptions render;
  render.num_threads = 1;

  const auto run_subject = [&](int s) {
    Subject subject;
    try {
      if (mesh_input) {
        subject.truth = ReadGroundTruth(meshes[s].truth_path);
        subject.mesh = ReadMesh(meshes[s].mesh_path);
        subject.kind = "mesh";
        subject.name = meshes[s].name;
        if (AnalyzeMesh(subject.mesh).IsClosedManifold()) {
          subject.true_volume = std::abs(MeshVolume(subject.mesh));
        }
        subject.true_genus = MeshGenus(subject.mesh);
      } else {
        const uint32_t seed = options.seed + static_cast<uint32_t>(s);
        const SubjectShape shape = ShapeOfSubject(seed, options.random_shapes);
        SyntheticHumanOptions human_options;
        human_options.height = shape.height;
        const SyntheticHuman human =
            MakeSyntheticHuman(RandomPose(seed, shape.shape), shape.shape, human_options);
        subject.truth = TruthOfSubject(human);
        subject.truth.source = "seed " + std::to_string(seed);
        subject.mesh = human.mesh;
        subject.true_volume = MeshVolume(human.mesh);
        subject.true_genus = MeshGenus(human.mesh);
        subject.kind = shape.kind;
        subject.name = "seed " + std::to_string(seed);
      }
    } catch (const std::exception& error) {
      skipped[s] = (mesh_input ? meshes[s].name : "seed " + std::to_string(options.seed + s)) +
                   ": " + error.what();
      tick(num_conditions, false);
      return;
    }
    // The subject turned to the condition's orientation, and silhouettes,
    // cached across the conditions that share them (conditions are ordered
    // by orientation first).
    std::string oriented_as;
    Subject oriented;
    int cached_views = -1;
    std::string cached_noise;
    CameraSet cameras;
    std::vector<Mask> clean;
    SilhouetteSet set;
    for (int c = 0; c < num_conditions; ++c) {
      const EvaluationCondition& condition = report.conditions[c];
      EvaluationFrame& frame = frames[static_cast<size_t>(s) * num_conditions + c];
      present[static_cast<size_t>(s) * num_conditions + c] = 1;
      frame.subject_index = s;
      frame.seed = mesh_input ? 0 : options.seed + static_cast<uint32_t>(s);
      frame.subject = subject.name;
      frame.kind = subject.kind;
      frame.condition = c;
      frame.true_volume = subject.true_volume;
      std::optional<LabelResult> result;
      std::string error;
      if (condition.orientation != oriented_as) {
        oriented = subject;
        try {
          OrientedSubject turned =
              OrientSubject(subject.mesh, subject.truth, condition.orientation);
          oriented.mesh = std::move(turned.mesh);
          oriented.truth = std::move(turned.truth);
          oriented_as = condition.orientation;
        } catch (const std::exception& e) {
          oriented_as.clear();
          error = e.what();
        }
        cached_views = -1;
        cached_noise.clear();
      }
      // Mesh input as `label-mesh MESH` with no options: no up (estimated),
      // the default preparation; the views' camera set has no up either.
      const LabelOptions label_options = condition.Apply(base);
      try {
        if (!error.empty()) throw std::invalid_argument(error);
        if (mesh_input && condition.views == 0) {
          result = LabelMesh(oriented.mesh, meshes[s].mesh_path, label_options);
        } else {
          if (condition.views != cached_views) {
            cameras = mesh_input ? RingAroundMesh(oriented.mesh, Eigen::Vector3d::UnitY(),
                                                  condition.views, options.width,
                                                  options.height)
                                 : RingFor(condition.views, oriented.truth.height,
                                           options.width, options.height);
            if (mesh_input || options.estimate_up) cameras.up.reset();
            clean = RenderSilhouettes(oriented.mesh, cameras, render);
            cached_views = condition.views;
            cached_noise.clear();
          }
          if (condition.noise != cached_noise) {
            set.cameras = cameras;
            set.camera_file = mesh_input ? meshes[s].mesh_path : subject.name;
            set.masks = clean;
            const SilhouetteNoiseOptions noise = NoiseLevel(condition.noise, frame.seed);
            if (!noise.IsNoiseFree()) {
              for (size_t v = 0; v < set.masks.size(); ++v) {
                set.masks[v] = AddSilhouetteNoise(clean[v], noise, static_cast<uint32_t>(v));
              }
            }
            cached_noise = condition.noise;
          }
          result = LabelSilhouettes(
              set, (mesh_input ? meshes[s].mesh_path : subject.name) + " " + condition.Name(),
              label_options);
        }
      } catch (const std::exception& e) {
        result.reset();
        error = e.what();
      }
      Finish(oriented.truth, subject.true_genus, result ? &*result : nullptr, error,
             options.rule, options.tolerance_fraction, &frame);
      const bool frame_failed = frame.failure != FailureClass::kNone;
      if (frame_failed) {
        const Severity severity = SeverityOf(frame);
        if (keeper.WouldKeep(frame.failure, severity)) {
          KeptFrame kept;
          kept.frame = static_cast<int>(&frame - frames.data());
          kept.severity = severity;
          if (mesh_input && condition.views == 0 && oriented.mesh.NumVertices() > 0) {
            SilhouetteSet views;
            views.cameras = RingAroundMesh(oriented.mesh, oriented.truth.up, 8);
            views.masks = RenderSilhouettes(oriented.mesh, views.cameras, render);
            kept.views = ViewsOf(views);
          } else if (!set.masks.empty()) {
            kept.views = ViewsOf(set);
          }
          kept.result = std::move(result);
          keeper.Offer(frame.failure, std::move(kept));
        }
      }
      tick(1, frame_failed);
    }
  };

  report.load_before = LoadAverage();
  const auto start = Clock::now();
  std::vector<std::thread> workers;
  for (int w = 0; w < report.num_workers; ++w) {
    workers.emplace_back([&]() {
      for (int s = next++; s < num_subjects; s = next++) run_subject(s);
    });
  }
  for (std::thread& worker : workers) worker.join();
  report.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  report.load_after = LoadAverage();

  // Keep the frames of subjects that were generated; remember the gallery.
  std::vector<int> new_index(frames.size(), -1);
  for (size_t i = 0; i < frames.size(); ++i) {
    if (!present[i]) continue;
    new_index[i] = static_cast<int>(report.frames.size());
    report.frames.push_back(std::move(frames[i]));
  }
  for (const std::string& s : skipped) {
    if (!s.empty()) report.skipped.push_back(s);
  }
  std::vector<KeptFrame> gallery = keeper.Take(options.gallery_size);
  for (KeptFrame& kept : gallery) {
    const int index = new_index[kept.frame];
    if (index < 0) continue;
    EvaluationFrame& frame = report.frames[index];
    report.gallery.push_back(index);
    if (out_dir.empty()) continue;
    const std::string who = mesh_input ? frame.subject : std::to_string(frame.seed);
    std::string folder = who + "_" + report.conditions[frame.condition].Name();
    for (char& ch : folder) {
      if (ch == '/' || ch == ' ') ch = '_';
    }
    const fs::path dir = fs::path(out_dir) / "failures" / folder;
    frame.output_dir = dir.string();
    if (kept.result) {
      WriteLabelOutputs(dir.string(), &*kept.result, kept.views, true);
    } else {
      std::error_code error;
      fs::create_directories(dir, error);
      std::vector<RgbImage> views;
      for (const OverlayView& view : kept.views) views.push_back(MaskToRgb(view.silhouette));
      if (!views.empty()) WritePng((dir / "contact_sheet.png").string(), ContactSheet(views));
      WriteFileBytes((dir / "error.txt").string(), frame.error + "\n");
    }
  }
  return report;
}

// ---------------------------------------------------------------------------
// Summaries and reports.

std::vector<ConditionSummary> SummarizeConditions(const EvaluationReport& report) {
  std::vector<ConditionSummary> summaries(report.conditions.size());
  std::vector<std::vector<FrameScore>> scores(report.conditions.size());
  std::vector<std::vector<const EvaluationFrame*>> by_condition(report.conditions.size());
  for (const EvaluationFrame& frame : report.frames) {
    by_condition.at(frame.condition).push_back(&frame);
  }
  const std::vector<std::string> stages = StageNames(report.frames);
  for (size_t c = 0; c < report.conditions.size(); ++c) {
    ConditionSummary& summary = summaries[c];
    summary.condition = report.conditions[c];
    std::map<FailureClass, int> failures;
    std::vector<double> totals;
    std::vector<double> ratios;
    std::map<std::string, std::vector<double>> stage_ms;
    for (const EvaluationFrame* frame : by_condition[c]) {
      ++summary.num_frames;
      summary.num_labelled += frame->labelled;
      summary.num_success += frame->facts.score.success;
      summary.num_side_correct += frame->facts.score.side_correct;
      scores[c].push_back(frame->facts.score);
      if (frame->failure != FailureClass::kNone) ++failures[frame->failure];
      if (frame->labelled && frame->relative_cost > kPoorFitRelativeCost) {
        ++summary.num_poor_fit;
        summary.num_poor_fit_failed += !frame->facts.score.side_correct;
      }
      if (frame->labelled && frame->contact_leaves > 0) {
        ++summary.num_grounded;
        summary.num_grounded_failed += !frame->facts.score.side_correct;
      }
      if (frame->labelled) {
        totals.push_back(frame->total_ms);
        for (const auto& [stage, ms] : frame->timings_ms) stage_ms[stage].push_back(ms);
      }
      if (frame->facts.score.success && std::isfinite(frame->facts.hull_volume_ratio)) {
        ratios.push_back(frame->facts.hull_volume_ratio);
      }
    }
    summary.scores = Summarize(scores[c]);
    for (const FailureClass failure : FailureClasses()) {
      summary.failures.push_back({failure, failures[failure]});
    }
    for (const std::string& stage : stages) {
      if (stage_ms.count(stage)) summary.median_stage_ms.push_back({stage, Median(stage_ms[stage])});
    }
    summary.median_total_ms = Median(totals);
    if (ratios.empty()) {
      summary.hull_ratio_min = summary.hull_ratio_p05 = summary.hull_ratio_median =
          summary.hull_ratio_p95 = summary.hull_ratio_max = kNaN;
    } else {
      summary.hull_ratio_min = *std::min_element(ratios.begin(), ratios.end());
      summary.hull_ratio_max = *std::max_element(ratios.begin(), ratios.end());
      summary.hull_ratio_p05 = Percentile(ratios, 0.05);
      summary.hull_ratio_p95 = Percentile(ratios, 0.95);
      summary.hull_ratio_median = Median(ratios);
    }
  }
  return summaries;
}

std::string EvaluationCsv(const EvaluationReport& report) {
  const std::vector<std::string> stages = StageNames(report.frames);
  std::ostringstream out;
  out << "subject,seed,kind,height,condition,orientation,views,noise,resolution,mode,cost,"
         "cleanup,labelled,success,side_correct,num_correct,num_side_correct,failure,"
         "hull_volume_ratio,hull_genus,true_genus,leaves,parts_without_leaf,tree_vertices,"
         "loops_broken,facing_error_deg,relative_cost,relative_margin,hull_surface_offset,"
         "contact_leaves,up_source,up_error_deg,preparation";
  for (const std::string& name : ScoredExtremities()) {
    out << "," << name << "_correct," << name << "_side_correct," << name << "_nearest," << name
        << "_error," << name << "_type_error";
  }
  for (const std::string& stage : stages) out << "," << stage << "_ms";
  out << ",total_ms,error\n";
  for (const EvaluationFrame& frame : report.frames) {
    const EvaluationCondition& c = report.conditions.at(frame.condition);
    const FrameScore& score = frame.facts.score;
    out << CsvField(frame.subject) << "," << (report.options.meshes_dir.empty() ? std::to_string(frame.seed) : "")
        << "," << CsvField(frame.kind) << "," << CsvNumber(frame.height) << "," << c.Name() << ","
        << c.orientation << "," << c.views << "," << c.noise << "," << c.resolution << "," << ToString(c.mode) << ","
        << ToString(c.cost) << "," << (c.cleanup ? "on" : "off") << "," << frame.labelled << ","
        << score.success << "," << score.side_correct << "," << score.num_correct << ","
        << score.num_side_correct << "," << ToString(frame.failure) << ","
        << CsvNumber(frame.facts.hull_volume_ratio, 4) << ","
        << (frame.facts.hull_genus >= 0 ? std::to_string(frame.facts.hull_genus) : "") << ","
        << (frame.facts.true_genus >= 0 ? std::to_string(frame.facts.true_genus) : "") << ","
        << (frame.facts.num_leaves >= 0 ? std::to_string(frame.facts.num_leaves) : "") << ","
        << Join(frame.facts.parts_without_leaf, " ") << "," << frame.tree_vertices << ","
        << frame.loops_broken << "," << CsvNumber(frame.facing_error_deg, 4) << ","
        << CsvNumber(frame.relative_cost, 4) << "," << CsvNumber(frame.relative_margin, 4) << ","
        << frame.hull_surface_offset << "," << frame.contact_leaves << ","
        << CsvField(frame.up_source) << "," << CsvNumber(frame.up_error_deg, 4) << ","
        << CsvField(frame.preparation);
    for (const std::string& name : ScoredExtremities()) {
      const ExtremityScore* e = score.Find(name);
      if (!e) {
        out << ",0,0,,,";
        continue;
      }
      out << "," << e->correct << "," << e->side_correct << "," << e->nearest_part << ","
          << CsvNumber(e->error, 5) << "," << CsvNumber(e->type_error, 5);
    }
    for (const std::string& stage : stages) out << "," << CsvNumber(StageMs(frame, stage), 5);
    out << "," << CsvNumber(frame.total_ms, 6) << "," << CsvField(frame.error) << "\n";
  }
  return out.str();
}

namespace {

// One cell of the per-case table: "ok", "side", or the failure class with
// the extremities correct ("(threw)" when the pipeline did).
std::string CaseCell(const EvaluationFrame& frame) {
  if (frame.facts.score.side_correct) return "ok";
  if (frame.failure == FailureClass::kSide) return "side";
  return ToString(frame.failure) + " " + std::to_string(frame.facts.score.num_correct) + "/5" +
         (frame.labelled ? "" : " (threw)");
}

// Subject by orientation, one table per condition but the orientation
// (the mesh itself; each set of views), then the errors.
std::string PerCaseTables(const EvaluationReport& report) {
  std::vector<std::string> inputs;
  for (const EvaluationCondition& c : report.conditions) {
    if (std::find(inputs.begin(), inputs.end(), InputLabel(c)) == inputs.end()) {
      inputs.push_back(InputLabel(c));
    }
  }
  std::vector<std::string> subjects;
  for (const EvaluationFrame& frame : report.frames) {
    if (std::find(subjects.begin(), subjects.end(), frame.subject) == subjects.end()) {
      subjects.push_back(frame.subject);
    }
  }
  const std::vector<std::string>& orientations = report.options.orientations;
  // (input, subject, orientation) -> frame.
  std::map<std::tuple<std::string, std::string, std::string>, const EvaluationFrame*> at;
  for (const EvaluationFrame& frame : report.frames) {
    const EvaluationCondition& c = report.conditions.at(frame.condition);
    at[{InputLabel(c), frame.subject, c.orientation}] = &frame;
  }
  std::ostringstream out;
  out << "## Per case\n\n"
         "Each subject in each orientation: **ok** (side-correct), **side** (every extremity "
         "right but left and right exchanged), or the failure's stage with the extremities "
         "correct of 5 (`(threw)`: the pipeline stopped with an error, listed below).\n\n";
  for (const std::string& input : inputs) {
    if (inputs.size() > 1) out << "### " << input << "\n\n";
    out << "| subject |";
    for (const std::string& o : orientations) out << " " << o << " |";
    out << " ok |\n|---|";
    for (size_t i = 0; i <= orientations.size(); ++i) out << "---|";
    out << "\n";
    std::vector<int> ok_by_orientation(orientations.size(), 0);
    std::vector<int> n_by_orientation(orientations.size(), 0);
    for (const std::string& subject : subjects) {
      out << "| " << subject << " |";
      int ok = 0, n = 0;
      for (size_t i = 0; i < orientations.size(); ++i) {
        const auto found = at.find({input, subject, orientations[i]});
        if (found == at.end()) {
          out << " - |";
          continue;
        }
        const EvaluationFrame& frame = *found->second;
        out << " " << CaseCell(frame) << " |";
        ++n;
        ++n_by_orientation[i];
        ok += frame.facts.score.side_correct;
        ok_by_orientation[i] += frame.facts.score.side_correct;
      }
      out << " " << ok << "/" << n << " |\n";
    }
    out << "| **side-correct** |";
    int ok = 0, n = 0;
    for (size_t i = 0; i < orientations.size(); ++i) {
      out << " " << ok_by_orientation[i] << "/" << n_by_orientation[i] << " |";
      ok += ok_by_orientation[i];
      n += n_by_orientation[i];
    }
    out << " **" << ok << "/" << n << " (" << Percent(ok, n) << ")** |\n\n";
  }
  // Errors, each message once per subject with the cases it stopped.
  std::vector<std::pair<std::string, std::vector<std::string>>> errors;
  for (const EvaluationFrame& frame : report.frames) {
    if (frame.labelled) continue;
    const EvaluationCondition& c = report.conditions.at(frame.condition);
    const std::string key = frame.subject + ": " + frame.error;
    auto found = std::find_if(errors.begin(), errors.end(),
                              [&](const auto& e) { return e.first == key; });
    if (found == errors.end()) {
      errors.push_back({key, {}});
      found = errors.end() - 1;
    }
    found->second.push_back(c.orientation + (inputs.size() > 1 ? " (" + InputLabel(c) + ")" : ""));
  }
  if (!errors.empty()) {
    out << "Errors:\n\n";
    for (const auto& [message, cases] : errors) {
      out << "- " << message << " [" << Join(cases, ", ") << "]\n";
    }
    out << "\n";
  }
  return out.str();
}

}  // namespace

std::string EvaluationMarkdown(const EvaluationReport& report) {
  const std::vector<ConditionSummary> summaries = SummarizeConditions(report);
  const EvaluateOptions& o = report.options;
  const bool mesh_input = !o.meshes_dir.empty();
  const bool oriented = Oriented(o);
  std::vector<std::string> stages;
  for (const ConditionSummary& s : summaries) {
    for (const auto& [stage, ms] : s.median_stage_ms) {
      if (std::find(stages.begin(), stages.end(), stage) == stages.end()) stages.push_back(stage);
    }
  }
  std::ostringstream out;
  out << "# poseinit evaluation\n\n";
  if (!report.command.empty()) out << "```\n" << report.command << "\n```\n\n";
  std::set<std::string> subjects;
  std::map<std::string, int> kinds;
  for (const EvaluationFrame& frame : report.frames) {
    if (subjects.insert(frame.subject).second) ++kinds[frame.kind];
  }
  if (mesh_input) {
    const MeshPrepOptions& prep = o.label.mesh_prep;
    out << subjects.size() << " meshes with ground truth under `" << o.meshes_dir
        << "`, labelled as `label-mesh MESH` with no options: up "
        << (o.label.up ? "given" : "estimated (not given)") << ", repair "
        << (prep.repair ? "on (a mesh failing the skeleton's preconditions is rebuilt)"
                        : "off (a mesh failing the skeleton's preconditions is refused)")
        << ", reduced above " << prep.target_vertices << " vertices, refined below "
        << prep.min_vertices;
    if (o.via_silhouettes) {
      out << "; and through views rendered around each (`label-mesh --via-silhouettes`: a ring "
             "at 30 degrees elevation about world +Y, "
          << o.width << "x" << o.height << ", the camera set's up left out)";
    }
  } else {
    out << subjects.size() << " generated subjects (seeds " << o.seed << " to "
        << o.seed + static_cast<uint32_t>(o.num_subjects) - 1 << ", random poses, "
        << (o.random_shapes ? "random body proportions" : "default proportions") << ": ";
    bool first = true;
    for (const auto& [kind, count] : kinds) {
      out << (first ? "" : ", ") << kind << " " << count;
      first = false;
    }
    out << "), " << o.width << "x" << o.height << " silhouettes from a ring of cameras";
    if (o.label.hull.fill_holes_area > 0) {
      out << " (holes up to " << o.label.hull.fill_holes_area << " pixels filled before carving)";
    } else {
      out << " (holes not filled)";
    }
    if (o.label.hull.max_misses > 0) {
      out << ", voxels kept when at most " << o.label.hull.max_misses
          << " view(s) reject them";
    }
    out << ", the hull's surface " << o.label.hull.surface_offset
        << " voxel outside the occupied voxels' centres";
    if (o.label.hull.noisy_surface_offset > o.label.hull.surface_offset) {
      int64_t padded = 0;
      for (const EvaluationFrame& frame : report.frames) {
        padded += frame.labelled && frame.hull_surface_offset == o.label.hull.noisy_surface_offset;
      }
      out << ", " << o.label.hull.noisy_surface_offset << " where drawn back into the views it left "
          << "more than " << 100 * o.label.hull.noisy_uncovered
          << "% of the silhouettes uncovered (" << padded << " of " << report.frames.size()
          << " frames)";
    }
  }
  if (oriented) {
    out << "; each turned to " << o.orientations.size()
        << " orientation(s) (listed below), mesh and ground truth together about the mesh's "
           "bounding-box centre";
    if (!mesh_input) {
      out << (o.estimate_up ? ", the camera set's up left out" : ", the camera set's up +Y");
    }
  }
  {
    // How the pipeline came by its up.
    std::map<std::string, int> sources;
    for (const EvaluationFrame& frame : report.frames) {
      if (frame.labelled) ++sources[frame.up_source.empty() ? "-" : frame.up_source];
    }
    out << "; up as the pipeline took it:";
    bool first = true;
    for (const auto& [source, count] : sources) {
      out << (first ? " " : ", ") << source << " " << count;
      first = false;
    }
    if (sources.empty()) out << " -";
    out << " frame(s)";
  }
  out << "; " << report.conditions.size() << " condition(s), " << report.frames.size()
      << " frames in " << Fixed(report.wall_s, 1) << " s on " << report.num_workers
      << " worker thread(s) (one pipeline thread each; load average " << Fixed(report.load_before, 1)
      << " before, " << Fixed(report.load_after, 1) << " after, on "
      << std::thread::hardware_concurrency() << " cores). A frame **succeeds** when all five "
         "extremities are correct (within "
      << Fixed(o.tolerance_fraction, 2)
      << " of the height of the right type of part, the two hands and the two feet on "
         "different parts); **side-correct** when left and right are right too.\n\n";
  if (oriented) {
    out << "Orientations (for a subject standing with up +Y, facing +Z, its left +X; in its own "
           "frame otherwise):\n\n";
    for (const std::string& name : o.orientations) {
      out << "- **" << name << "**: " << FindOrientation(name).description << "\n";
    }
    out << "\n";
  }
  if (!report.skipped.empty()) {
    out << "Skipped (not generated or not readable): ";
    for (size_t i = 0; i < report.skipped.size(); ++i) out << (i ? "; " : "") << report.skipped[i];
    out << "\n\n";
  }

  out << "## Success and time by condition\n\n";
  out << "| condition | frames | success | side-correct | error mean / p95 (m) | side-agnostic "
         "mean / p95 (m) |";
  for (const std::string& stage : stages) out << " " << stage << " |";
  out << " total (ms, median) |\n|---|---|---|---|---|---|";
  for (size_t i = 0; i < stages.size(); ++i) out << "---|";
  out << "---|\n";
  for (const ConditionSummary& s : summaries) {
    out << "| " << ConditionLabel(s.condition, oriented) << " | " << s.num_frames << " | **"
        << Percent(s.num_success, s.num_frames) << "** | " << Percent(s.num_side_correct, s.num_frames)
        << " | " << Fixed(s.scores.mean_error, 3) << " / " << Fixed(s.scores.p95_error, 3) << " | "
        << Fixed(s.scores.mean_type_error, 3) << " / " << Fixed(s.scores.p95_type_error, 3) << " |";
    for (const std::string& stage : stages) {
      double ms = kNaN;
      for (const auto& [name, value] : s.median_stage_ms) {
        if (name == stage) ms = value;
      }
      out << " " << Fixed(ms, 1) << " |";
    }
    out << " " << Fixed(s.median_total_ms, 1) << " |\n";
  }
  out << "\nTimes are per frame on one thread while " << report.num_workers
      << " frames run at once; errors are over the extremities found.\n\n";
  if (mesh_input) out << PerCaseTables(report);

  out << "## Failures by stage\n\n"
         "Each frame that is not side-correct is given a stage: **side** when every extremity "
         "is correct but left and right are not; otherwise the first stage that looks wrong: "
         "**hull** when the pipeline threw in the hull stage or the hull's volume is outside ["
      << Fixed(o.rule.min_hull_ratio, 2) << ", " << Fixed(o.rule.max_hull_ratio, 2)
      << "] times the true mesh's; **skeleton** when it threw later (no junction) or the data "
         "tree does not have "
      << o.rule.limbs
      << " leaves (head, hands, feet; loops broken count their cut ends) or some true "
         "extremity has no leaf within the tolerance (a limb lost or merged, as a head "
         "absorbed into the torso); else **alignment** "
         "(the tree has the limbs but some extremity is mislabelled).\n\n";
  out << "| condition | failed | hull | skeleton | alignment | side | of them, pipeline errors | "
         "flagged poor fit (of them failed) | feet at ground contacts (of them failed) |\n"
         "|---|---|---|---|---|---|---|---|---|\n";
  for (size_t c = 0; c < summaries.size(); ++c) {
    const ConditionSummary& s = summaries[c];
    int num_failed = 0;
    for (const auto& [failure, count] : s.failures) num_failed += count;
    out << "| " << ConditionLabel(s.condition, oriented) << " | " << num_failed;
    for (const auto& [failure, count] : s.failures) out << " | " << count;
    out << " | " << s.num_frames - s.num_labelled << " | " << s.num_poor_fit << " ("
        << s.num_poor_fit_failed << ") | " << s.num_grounded << " (" << s.num_grounded_failed
        << ") |\n";
  }
  out << "\nA fit is flagged poor (`confidence.poor_fit` in labels.json, a warning from "
         "`label`) when its relative cost is above "
      << Fixed(kPoorFitRelativeCost, 2)
      << ". When it is poor, or the tree has no leaf within 0.15 x height of the floor, the "
         "feet may go to leaves added at the shape's ground contacts (a blob whose legs are "
         "lobes of its body), when that labels more extremities or fits better.\n";
  {
    int side = 0, side_facing = 0, facing_wrong = 0, labelled = 0;
    for (const EvaluationFrame& frame : report.frames) {
      if (!std::isfinite(frame.facing_error_deg)) continue;
      ++labelled;
      const bool wrong = frame.facing_error_deg > 90;
      facing_wrong += wrong;
      if (frame.failure == FailureClass::kSide) {
        ++side;
        side_facing += wrong;
      }
    }
    out << "\nThe facing estimate (from the legs) was more than 90 degrees off in " << facing_wrong
        << " of " << labelled << " labelled frames, and in " << side_facing << " of the " << side
        << " side failures (`facing_error_deg` in report.csv).\n";
  }
  out << "\n## Hull handles\n\nFrames whose hull has more handles (genus) than the subject "
         "(tunnels carved by holes and salt-and-pepper, bridges between parts that the views "
         "cannot separate), and the side-correct rate of frames with and without them. The "
         "classifier does not use the genus (extra handles are common even where frames "
         "succeed); this shows where they matter.\n\n"
         "| condition | frames with extra handles | side-correct with | side-correct without |\n"
         "|---|---|---|---|\n";
  for (size_t c = 0; c < report.conditions.size(); ++c) {
    int with = 0, with_ok = 0, without = 0, without_ok = 0;
    for (const EvaluationFrame& frame : report.frames) {
      if (frame.condition != static_cast<int>(c) || frame.facts.hull_genus < 0 ||
          frame.facts.true_genus < 0) {
        continue;
      }
      if (frame.facts.hull_genus > frame.facts.true_genus) {
        ++with;
        with_ok += frame.facts.score.side_correct;
      } else {
        ++without;
        without_ok += frame.facts.score.side_correct;
      }
    }
    out << "| " << ConditionLabel(report.conditions[c], oriented) << " | " << with << " of "
        << with + without << " | " << Percent(with_ok, with) << " | "
        << Percent(without_ok, without) << " |\n";
  }

  if (!mesh_input && o.random_shapes) {
    out << "\n## Success by body kind\n\n| condition |";
    for (const auto& [kind, count] : kinds) out << " " << kind << " (" << count << ") |";
    out << "\n|---|";
    for (size_t i = 0; i < kinds.size(); ++i) out << "---|";
    out << "\n";
    for (size_t c = 0; c < report.conditions.size(); ++c) {
      out << "| " << ConditionLabel(report.conditions[c], oriented) << " |";
      for (const auto& [kind, count] : kinds) {
        int n = 0, ok = 0, side = 0;
        for (const EvaluationFrame& frame : report.frames) {
          if (frame.condition != static_cast<int>(c) || frame.kind != kind) continue;
          ++n;
          ok += frame.facts.score.success;
          side += frame.facts.score.side_correct;
        }
        out << " " << Percent(ok, n) << " / " << Percent(side, n) << " |";
      }
      out << "\n";
    }
    out << "\nSuccess / side-correct.\n";
  }

  out << "\n## Per extremity\n\nCorrect / side-correct rate, side-agnostic error mean / p95 "
         "(m).\n\n| condition |";
  for (const std::string& name : ScoredExtremities()) out << " " << name << " |";
  out << "\n|---|";
  for (size_t i = 0; i < ScoredExtremities().size(); ++i) out << "---|";
  out << "\n";
  for (const ConditionSummary& s : summaries) {
    out << "| " << ConditionLabel(s.condition, oriented) << " |";
    for (const ExtremitySummary& e : s.scores.extremities) {
      out << " " << Fixed(100 * e.correct_rate, 1) << "% / " << Fixed(100 * e.side_correct_rate, 1)
          << "%, " << Fixed(e.mean_type_error, 3) << " / " << Fixed(e.p95_type_error, 3) << " |";
    }
    out << "\n";
  }

  out << "\n## Hull volume over the true volume, frames that succeed\n\n"
         "| condition | min | p5 | median | p95 | max |\n|---|---|---|---|---|---|\n";
  for (const ConditionSummary& s : summaries) {
    out << "| " << ConditionLabel(s.condition, oriented) << " | " << Fixed(s.hull_ratio_min, 3) << " | "
        << Fixed(s.hull_ratio_p05, 3) << " | " << Fixed(s.hull_ratio_median, 3) << " | "
        << Fixed(s.hull_ratio_p95, 3) << " | " << Fixed(s.hull_ratio_max, 3) << " |\n";
  }

  if (!report.gallery.empty()) {
    out << "\n## Worst failures\n\nThe worst of each failure class in turn (fewest correct "
           "extremities, then largest error); their outputs are in `failures/` and their "
           "contact sheets in `gallery.png`.\n\n"
           "| # | subject | kind | condition | class | leaves | hull ratio | what went wrong | "
           "folder |\n|---|---|---|---|---|---|---|---|---|\n";
    for (size_t i = 0; i < report.gallery.size(); ++i) {
      const EvaluationFrame& f = report.frames[report.gallery[i]];
      std::string what = f.labelled ? DescribeFrame(f) : "error: " + f.error;
      std::replace(what.begin(), what.end(), '|', '/');
      out << "| " << i + 1 << " | " << f.subject << " | " << f.kind << " | "
          << ConditionLabel(report.conditions[f.condition], oriented) << " | " << ToString(f.failure)
          << " | " << (f.facts.num_leaves >= 0 ? std::to_string(f.facts.num_leaves) : "-")
          << (f.facts.parts_without_leaf.empty()
                  ? ""
                  : " (none at " + Join(f.facts.parts_without_leaf, ", ") + ")")
          << " | " << Fixed(f.facts.hull_volume_ratio, 2) << " | " << what << " | "
          << (f.output_dir.empty() ? "-" : "`failures/" + fs::path(f.output_dir).filename().string() + "/`")
          << " |\n";
    }
  }

  if (!mesh_input) {
    out << "\n## Noise levels\n\n"
           "- none: the exact silhouettes.\n"
           "- mild: erosion by 1 pixel, 2 holes of radius 2 px, salt-and-pepper 0.0002.\n"
           "- strong: erosion by 2 pixels, one missed limb tip (radius 12 px), 6 holes of "
           "radius 3 px, salt-and-pepper 0.001.\n\n"
           "Each subject's noise is seeded with its seed, each view with its index.\n";
  }
  return out.str();
}

namespace {

nlohmann::ordered_json ReportJson(const EvaluationReport& report) {
  const EvaluateOptions& o = report.options;
  nlohmann::ordered_json options;
  if (o.meshes_dir.empty()) {
    options["subjects"] = o.num_subjects;
    options["seed"] = o.seed;
    options["random_shapes"] = o.random_shapes;
    options["views"] = o.views;
    options["noise"] = o.noise;
    options["resolutions"] = o.resolutions;
    options["image_size"] = {o.width, o.height};
    options["fill_holes_area"] = o.label.hull.fill_holes_area;
    options["max_misses"] = o.label.hull.max_misses;
    options["surface_offset"] = o.label.hull.surface_offset;
    options["noisy_surface_offset"] = o.label.hull.noisy_surface_offset;
    options["noisy_uncovered"] = o.label.hull.noisy_uncovered;
  } else {
    options["meshes"] = o.meshes_dir;
    options["up"] = o.label.up ? "given" : "estimated";
    options["repair"] = o.label.mesh_prep.repair;
    options["target_vertices"] = o.label.mesh_prep.target_vertices;
    options["min_vertices"] = o.label.mesh_prep.min_vertices;
    options["via_silhouettes"] = o.via_silhouettes;
    if (o.via_silhouettes) {
      options["views"] = o.views;
      options["noise"] = o.noise;
      options["resolutions"] = o.resolutions;
      options["image_size"] = {o.width, o.height};
    }
  }
  options["orientations"] = o.orientations;
  if (o.meshes_dir.empty()) options["estimate_up"] = o.estimate_up;
  std::vector<std::string> modes, costs, cleanup;
  for (const AlignmentMode m : o.modes) modes.push_back(ToString(m));
  for (const CostFunction c : o.costs) costs.push_back(ToString(c));
  for (const bool c : o.cleanup) cleanup.push_back(c ? "on" : "off");
  options["modes"] = modes;
  options["costs"] = costs;
  options["cleanup"] = cleanup;
  options["tolerance_fraction"] = o.tolerance_fraction;
  options["hull_ratio"] = {o.rule.min_hull_ratio, o.rule.max_hull_ratio};
  options["limbs"] = o.rule.limbs;
  options["gallery"] = o.gallery_size;
  options["threads"] = o.num_threads;
  // With a cache the skeleton times are mostly those of reading it.
  options["skeleton_cache"] = o.label.skeleton_cache;
  const auto number = [](double v) -> nlohmann::ordered_json {
    if (std::isfinite(v)) return v;
    return nullptr;
  };
  nlohmann::ordered_json conditions = nlohmann::ordered_json::array();
  for (const ConditionSummary& s : SummarizeConditions(report)) {
    nlohmann::ordered_json c;
    c["name"] = s.condition.Name();
    c["orientation"] = s.condition.orientation;
    c["views"] = s.condition.views;
    c["noise"] = s.condition.noise;
    c["resolution"] = s.condition.resolution;
    c["mode"] = ToString(s.condition.mode);
    c["cost"] = ToString(s.condition.cost);
    c["cleanup"] = s.condition.cleanup;
    c["frames"] = s.num_frames;
    c["labelled"] = s.num_labelled;
    c["success"] = s.num_success;
    c["side_correct"] = s.num_side_correct;
    c["success_rate"] = s.scores.success_rate;
    c["side_correct_rate"] = s.scores.side_correct_rate;
    c["mean_error"] = number(s.scores.mean_error);
    c["p95_error"] = number(s.scores.p95_error);
    c["mean_type_error"] = number(s.scores.mean_type_error);
    c["p95_type_error"] = number(s.scores.p95_type_error);
    nlohmann::ordered_json failures;
    for (const auto& [failure, count] : s.failures) failures[ToString(failure)] = count;
    c["failures"] = failures;
    c["poor_fits"] = s.num_poor_fit;
    c["poor_fits_failed"] = s.num_poor_fit_failed;
    c["feet_at_ground_contacts"] = s.num_grounded;
    c["feet_at_ground_contacts_failed"] = s.num_grounded_failed;
    nlohmann::ordered_json stages;
    for (const auto& [stage, ms] : s.median_stage_ms) stages[stage] = number(ms);
    stages["total"] = number(s.median_total_ms);
    c["median_ms"] = stages;
    c["hull_ratio_of_successes"] = {number(s.hull_ratio_min), number(s.hull_ratio_median),
                                    number(s.hull_ratio_max)};
    conditions.push_back(c);
  }
  nlohmann::ordered_json json;
  json["schema_version"] = 1;
  json["command"] = report.command;
  json["options"] = options;
  json["frames"] = report.frames.size();
  json["wall_s"] = report.wall_s;
  json["workers"] = report.num_workers;
  json["load_average"] = {number(report.load_before), number(report.load_after)};
  json["skipped"] = report.skipped;
  json["conditions"] = conditions;
  return json;
}

void WriteFile(const std::string& path, const std::string& text) {
  WriteFileBytes(path, text);
}

// Success and side-correct rates against one field of the conditions
// (views or noise), one pair of series per value of the other fields.
void WriteRatePlot(const EvaluationReport& report, const std::vector<ConditionSummary>& summaries,
                   const std::string& field, const std::string& path) {
  std::map<std::string, std::pair<std::vector<double>, std::vector<std::pair<double, double>>>>
      groups;  // label -> (x, (success, side))
  std::vector<std::string> order;
  for (const ConditionSummary& s : summaries) {
    const std::string label = VaryingLabel(s.condition, report.conditions, field);
    if (!groups.count(label)) order.push_back(label);
    double x = s.condition.views;
    if (field == "noise") {
      x = static_cast<double>(std::find(NoiseLevelNames().begin(), NoiseLevelNames().end(),
                                        s.condition.noise) -
                              NoiseLevelNames().begin());
    }
    groups[label].first.push_back(x);
    groups[label].second.push_back(
        {100.0 * s.scores.success_rate, 100.0 * s.scores.side_correct_rate});
  }
  std::vector<PlotSeries> series;
  for (size_t g = 0; g < order.size(); ++g) {
    auto& [xs, ys] = groups[order[g]];
    std::vector<size_t> idx(xs.size());
    for (size_t i = 0; i < idx.size(); ++i) idx[i] = i;
    std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return xs[a] < xs[b]; });
    PlotSeries success, side;
    for (const size_t i : idx) {
      success.x.push_back(xs[i]);
      success.y.push_back(ys[i].first);
      side.x.push_back(xs[i]);
      side.y.push_back(ys[i].second);
    }
    const std::string prefix = order[g].empty() ? "" : order[g] + ": ";
    success.name = prefix + "success";
    side.name = prefix + "side-correct";
    success.auto_color = side.auto_color = false;
    success.rgb = side.rgb = PaletteColor(static_cast<int>(g));
    side.open_markers = true;
    series.push_back(success);
    series.push_back(side);
  }
  LinePlotOptions plot;
  plot.title = field == "views" ? "Success rate against the number of views"
                                : "Success rate against silhouette noise";
  plot.x_label = field == "views" ? "views (cameras on the ring)"
                                  : "noise (0 none, 1 mild, 2 strong)";
  plot.y_label = "frames (%)";
  plot.integer_x = true;
  // 0 to 100, with the legend beside the plot so that it covers no point.
  plot.y_include_low = 0.0;
  plot.y_include_high = 100.0;
  plot.legend_outside = true;
  plot.width = 1250;
  int n = 0;
  for (const ConditionSummary& s : summaries) n = std::max(n, s.num_frames);
  plot.note = std::to_string(n) + " frames per point\nfilled: success, open: side-correct";
  WriteLinePlotPng(series, plot, path);
}

cv::Scalar Bgr(const std::array<uint8_t, 3>& rgb) { return cv::Scalar(rgb[2], rgb[1], rgb[0]); }

void PutText(cv::Mat& image, const std::string& text, cv::Point at, double scale,
             const cv::Scalar& colour = cv::Scalar(20, 20, 20), int thickness = 1) {
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, thickness, cv::LINE_AA);
}

void WriteImage(const std::string& path, const cv::Mat& image) {
  // Encoded in memory, then one checked write (cv::imwrite does not report
  // a full disk).
  std::vector<uchar> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(".png", image, bytes);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw std::invalid_argument(path + ": cannot encode the image");
  WriteFileBytes(path, std::string(bytes.begin(), bytes.end()));
}

// Grouped bars: median ms of each stage (groups), one bar per condition.
void WriteStagePlot(const EvaluationReport& report, const std::vector<ConditionSummary>& summaries,
                    const std::string& path) {
  std::vector<std::string> stages;
  for (const ConditionSummary& s : summaries) {
    for (const auto& [stage, ms] : s.median_stage_ms) {
      if (std::find(stages.begin(), stages.end(), stage) == stages.end()) stages.push_back(stage);
    }
  }
  const int width = 1100, height = 650;
  const int left = 80, right = 20, top = 60, bottom = 70;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  PutText(image, "Median time per stage and frame (ms, one thread per frame)", {left, 35}, 0.7,
          cv::Scalar(0, 0, 0), 2);
  double max_ms = 1e-9;
  for (const ConditionSummary& s : summaries) {
    for (const auto& [stage, ms] : s.median_stage_ms) {
      if (std::isfinite(ms)) max_ms = std::max(max_ms, ms);
    }
  }
  // A round upper end: 1, 2 or 5 times a power of ten.
  double step = std::pow(10.0, std::floor(std::log10(max_ms / 5)));
  for (const double f : {1.0, 2.0, 5.0, 10.0}) {
    if (max_ms / (f * step) <= 6) {
      step *= f;
      break;
    }
  }
  const double y_max = std::ceil(max_ms / step) * step;
  const int plot_w = width - left - right, plot_h = height - top - bottom;
  const auto y_of = [&](double ms) { return top + plot_h - static_cast<int>(plot_h * ms / y_max); };
  for (double v = 0; v <= y_max + 1e-9; v += step) {
    const int y = y_of(v);
    cv::line(image, {left, y}, {left + plot_w, y}, cv::Scalar(225, 225, 225), 1);
    PutText(image, Fixed(v, step < 1 ? 1 : 0), {10, y + 5}, 0.45);
  }
  cv::line(image, {left, top}, {left, top + plot_h}, cv::Scalar(0, 0, 0), 1);
  cv::line(image, {left, top + plot_h}, {left + plot_w, top + plot_h}, cv::Scalar(0, 0, 0), 1);
  const int groups = std::max<int>(1, static_cast<int>(stages.size()));
  const int bars = std::max<int>(1, static_cast<int>(summaries.size()));
  const double group_w = static_cast<double>(plot_w) / groups;
  const double bar_w = std::max(2.0, 0.8 * group_w / bars);
  for (size_t g = 0; g < stages.size(); ++g) {
    const double x0 = left + g * group_w + 0.1 * group_w;
    for (size_t b = 0; b < summaries.size(); ++b) {
      double ms = kNaN;
      for (const auto& [stage, value] : summaries[b].median_stage_ms) {
        if (stage == stages[g]) ms = value;
      }
      if (!std::isfinite(ms)) continue;
      const int xa = static_cast<int>(x0 + b * bar_w);
      const int xb = static_cast<int>(x0 + (b + 1) * bar_w) - 1;
      cv::rectangle(image, {xa, y_of(ms)}, {std::max(xa, xb), top + plot_h},
                    Bgr(PaletteColor(static_cast<int>(b))), cv::FILLED);
      if (summaries.size() <= 4) {
        PutText(image, Fixed(ms, ms < 10 ? 1 : 0), {xa, y_of(ms) - 4}, 0.4);
      }
    }
    const cv::Size size =
        cv::getTextSize(stages[g], cv::FONT_HERSHEY_SIMPLEX, 0.55, 1, nullptr);
    PutText(image, stages[g],
            {static_cast<int>(left + (g + 0.5) * group_w) - size.width / 2, top + plot_h + 25},
            0.55);
  }
  // Legend, upper right.
  int y = top + 10;
  for (size_t b = 0; b < summaries.size(); ++b) {
    std::string label = VaryingLabel(summaries[b].condition, report.conditions, "");
    if (label.empty()) label = ConditionLabel(summaries[b].condition, Oriented(report.options));
    label += ": total " + Fixed(summaries[b].median_total_ms, 0) + " ms";
    const cv::Size size = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, nullptr);
    const int x = left + plot_w - size.width - 30;
    cv::rectangle(image, {x, y - 10}, {x + 14, y + 2}, Bgr(PaletteColor(static_cast<int>(b))),
                  cv::FILLED);
    PutText(image, label, {x + 20, y}, 0.45);
    y += 18;
  }
  PutText(image, "stage", {left + plot_w / 2 - 20, height - 15}, 0.55);
  WriteImage(path, image);
}

// The contact sheets of the gallery frames, each under a caption, two
// columns.
void WriteGallery(const EvaluationReport& report, const std::string& path) {
  const int tile_w = 900;
  const int caption_h = 78;
  std::vector<cv::Mat> tiles;
  for (size_t i = 0; i < report.gallery.size(); ++i) {
    const EvaluationFrame& f = report.frames[report.gallery[i]];
    if (f.output_dir.empty()) continue;
    cv::Mat sheet = cv::imread((fs::path(f.output_dir) / "contact_sheet.png").string());
    if (sheet.empty()) continue;
    cv::Mat scaled;
    const double s = static_cast<double>(tile_w) / sheet.cols;
    cv::resize(sheet, scaled, cv::Size(tile_w, std::max(1, static_cast<int>(sheet.rows * s))), 0,
               0, s < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    cv::Mat tile(caption_h + scaled.rows, tile_w, CV_8UC3, cv::Scalar(255, 255, 255));
    scaled.copyTo(tile(cv::Rect(0, caption_h, scaled.cols, scaled.rows)));
    const std::string line1 = std::to_string(i + 1) + ". " + f.subject + " (" + f.kind + "), " +
                              ConditionLabel(report.conditions[f.condition], Oriented(report.options));
    std::string line2 = "failure: " + ToString(f.failure) + ", genus " +
                        (f.facts.hull_genus >= 0 ? std::to_string(f.facts.hull_genus) : "-") +
                        " (true " +
                        (f.facts.true_genus >= 0 ? std::to_string(f.facts.true_genus) : "-") +
                        "), leaves " +
                        (f.facts.num_leaves >= 0 ? std::to_string(f.facts.num_leaves) : "-") +
                        (f.facts.parts_without_leaf.empty()
                             ? ""
                             : " (none at " + Join(f.facts.parts_without_leaf, ", ") + ")") +
                        ", hull x" + Fixed(f.facts.hull_volume_ratio, 2) + ", " +
                        std::to_string(f.facts.score.num_correct) + "/5 correct";
    std::string line3 = f.labelled ? DescribeFrame(f) : "error: " + f.error;
    if (line3.size() > 120) line3 = line3.substr(0, 117) + "...";
    PutText(tile, line1, {8, 22}, 0.55, cv::Scalar(0, 0, 0), 1);
    PutText(tile, line2, {8, 46}, 0.5);
    PutText(tile, line3, {8, 68}, 0.45, cv::Scalar(20, 20, 150));
    tiles.push_back(tile);
  }
  if (tiles.empty()) return;
  const int cols = tiles.size() > 1 ? 2 : 1;
  const int gap = 8;
  std::vector<int> row_h;
  for (size_t i = 0; i < tiles.size(); i += cols) {
    int h = 0;
    for (size_t j = i; j < std::min(tiles.size(), i + cols); ++j) h = std::max(h, tiles[j].rows);
    row_h.push_back(h);
  }
  int total_h = gap;
  for (const int h : row_h) total_h += h + gap;
  cv::Mat gallery(total_h, cols * tile_w + (cols + 1) * gap, CV_8UC3, cv::Scalar(70, 70, 70));
  int y = gap;
  for (size_t r = 0; r < row_h.size(); ++r) {
    for (int c = 0; c < cols; ++c) {
      const size_t i = r * cols + c;
      if (i >= tiles.size()) break;
      tiles[i].copyTo(gallery(cv::Rect(gap + c * (tile_w + gap), y, tiles[i].cols, tiles[i].rows)));
    }
    y += row_h[r] + gap;
  }
  WriteImage(path, gallery);
}

}  // namespace

std::vector<std::string> WriteEvaluationReport(const EvaluationReport& report,
                                               const std::string& out_dir) {
  std::error_code error;
  fs::create_directories(out_dir, error);
  if (!fs::is_directory(out_dir)) {
    throw std::invalid_argument(out_dir + ": cannot create the folder");
  }
  const fs::path dir(out_dir);
  std::vector<std::string> written;
  const auto add = [&](const std::string& name) {
    written.push_back((dir / name).string());
    return written.back();
  };
  WriteFile(add("report.md"), EvaluationMarkdown(report));
  WriteFile(add("report.csv"), EvaluationCsv(report));
  WriteFile(add("report.json"), ReportJson(report).dump(2) + "\n");
  const std::vector<ConditionSummary> summaries = SummarizeConditions(report);
  if (report.options.meshes_dir.empty()) {
    WriteRatePlot(report, summaries, "views", add("success_vs_views.png"));
    WriteRatePlot(report, summaries, "noise", add("success_vs_noise.png"));
  }
  WriteStagePlot(report, summaries, add("stage_times.png"));
  bool any_gallery = false;
  for (const int i : report.gallery) any_gallery |= !report.frames[i].output_dir.empty();
  if (any_gallery) {
    WriteGallery(report, add("gallery.png"));
    if (!fs::exists(written.back())) written.pop_back();
  }
  return written;
}

}  // namespace poseinit

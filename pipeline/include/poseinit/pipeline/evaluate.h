// Copyright poseinit authors. The evaluation harness (issue 7): how often
// the pipeline is right, how fast it is, and at which stage it breaks, on
// generated subjects with known extremities (or meshes with ground-truth
// files), over a grid of conditions.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "poseinit/core/alignment.h"
#include "poseinit/pipeline/label.h"
#include "poseinit/pipeline/score.h"
#include "poseinit/visualhull/noise.h"
#include "poseinit/visualhull/synthetic_human.h"

namespace poseinit {

/// The silhouette noise levels, in order of strength: none, mild, strong.
const std::vector<std::string>& NoiseLevelNames();

/// The renderer's noise options of a level, for images of 640 by 480 (the
/// evaluation's; distances in pixels), with `seed` (view i gets its own draws,
/// AddSilhouetteNoise):
/// - none: nothing;
/// - mild: erosion by 1 pixel, 2 holes of radius 2, salt-and-pepper 0.0002
///   (about 60 flipped pixels per image);
/// - strong: erosion by 2 pixels, one missed limb tip of radius 12, 6 holes
///   of radius 3, salt-and-pepper 0.001 (about 300 flipped pixels).
/// Throws std::invalid_argument naming the level when it is unknown.
SilhouetteNoiseOptions NoiseLevel(const std::string& name, uint32_t seed);

/// One orientation a subject is evaluated in (--orientations): a rotation
/// of the mesh and its ground truth together, as a user's file might have
/// it.
struct SubjectOrientation {
  /// given, zup, upside-down, yaw90, yaw180, yaw270, tilt30, lying.
  std::string name;
  /// What it does to a subject standing with up +Y, facing +Z, its left +X
  /// (the frame of ../shared/data), one line.
  std::string description;
  /// The rotation for such a subject (proper: orthonormal, det +1). For a
  /// subject in another frame it is applied in that frame
  /// (OrientationRotation).
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
};

/// The eight orientations, in report order:
/// - given: as the file has it;
/// - zup: Blender's default export, the mesh's +Y becomes +Z (and its +Z
///   becomes -Y): +90 degrees about the subject's left-right axis; read
///   with +Y up, the subject lies face down, head towards +Z;
/// - upside-down: head down, still facing +Z (180 degrees about the
///   front-back axis, so its left goes to -X);
/// - yaw90, yaw180, yaw270: turned about up (right-handed: yaw90 faces +X);
/// - tilt30: leaning 30 degrees forward (about the left-right axis);
/// - lying: on its back, face up (+Y), head towards -Z (-90 degrees about
///   the left-right axis).
const std::vector<SubjectOrientation>& SubjectOrientations();

/// The names of SubjectOrientations(), comma separated ("given,zup,...").
std::string OrientationNames();

/// The orientation called `name`. Throws std::invalid_argument
/// "--orientations: unknown orientation 'NAME' (given, zup, ...)" for any
/// other name.
const SubjectOrientation& FindOrientation(const std::string& name);

/// The world rotation of orientation `name` for a subject whose frame is
/// `truth`'s: F R F^T, where R is SubjectOrientation::rotation and F the
/// rotation taking +X, +Y, +Z to the subject's left, up and facing (up as
/// given, facing made perpendicular to it, left = up x facing). For the
/// shared data's frame (+X, +Y, +Z) it is R. Throws std::invalid_argument
/// for an unknown name, or when truth's up is zero or parallel to its
/// facing.
Eigen::Matrix3d OrientationRotation(const std::string& name, const GroundTruth& truth);

/// A mesh and its ground truth turned together.
struct OrientedSubject {
  TriangleMesh mesh;
  GroundTruth truth;
  /// The rotation (OrientationRotation) and the point it turns about: the
  /// centre of the input mesh's bounding box (metres). A point p goes to
  /// centre + rotation (p - centre).
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
};

/// Turns `mesh` and `truth` by orientation `name` about the mesh's bounding
/// box centre: the vertices, the parts' bases and tips as points, up,
/// facing and left as directions (the height, the names and the faces
/// unchanged), so that a scoring of the turned labels against the turned
/// truth is the scoring of the original. Throws std::invalid_argument for
/// an unknown name or an empty mesh.
OrientedSubject OrientSubject(const TriangleMesh& mesh, const GroundTruth& truth,
                              const std::string& name);

/// One cell of the grid of conditions.
struct EvaluationCondition {
  /// A SubjectOrientations() name: how the subject was turned.
  std::string orientation = "given";
  /// Cameras of the ring (mesh input: 0 when the mesh is labelled directly,
  /// the views rendered around it with via_silhouettes).
  int views = 8;
  /// A NoiseLevelNames() level ("-" for mesh input).
  std::string noise = "none";
  /// HullOptions::resolution (0 for mesh input).
  int resolution = 128;
  AlignmentMode mode = AlignmentMode::kRootedUnrooted;
  CostFunction cost = CostFunction::kAbs;
  /// The skeleton clean-up (spur pruning and junction merging) on or off.
  bool cleanup = true;

  /// A short name usable in file names: "v8_none_r128_rooted-unrooted_abs_on"
  /// (mesh input: "mesh_rooted-unrooted_abs_on"), with "_" and the
  /// orientation appended unless it is "given" ("mesh_rooted-unrooted_abs_on_zup").
  std::string Name() const;
  /// The LabelOptions of this condition: `base` with the resolution, mode,
  /// cost and clean-up set (clean-up off sets both radius factors to 0).
  LabelOptions Apply(const LabelOptions& base) const;
};

/// The stage a failed frame broke at.
enum class FailureClass {
  /// Not a failure: every extremity correct and on its side.
  kNone,
  /// The visual hull is far from the true shape (volume ratio outside
  /// FailureRule's bounds), or the hull stage threw (empty hull).
  kHull,
  /// The data tree does not have FailureRule::limbs leaves after the
  /// clean-up (a limb missing, split off or a spurious branch kept), or a
  /// true extremity has no leaf near it (the head absorbed into the torso),
  /// or the skeleton stage threw (no junction).
  kSkeleton,
  /// Hull and tree look right but some extremity is not correct.
  kAlignment,
  /// Every extremity correct but some on the wrong side (whatever the hull
  /// and the tree look like).
  kSide,
};

/// "none", "hull", "skeleton", "alignment", "side".
std::string ToString(FailureClass failure);
/// The failure classes in stage order (hull, skeleton, alignment, side).
const std::vector<FailureClass>& FailureClasses();

/// The thresholds of ClassifyFailure.
struct FailureRule {
  /// The hull is wrong when its mesh volume over the true mesh's volume is
  /// outside [min_hull_ratio, max_hull_ratio]. The hull of a subject is
  /// larger than the subject (a visual hull, and half a voxel outside),
  /// smaller where noise erodes the silhouettes. The defaults hold every
  /// frame that succeeded in the 4-12 view, none-strong noise grid (0.82 at
  /// 12 views with strong noise to 2.02 at 4 views without), with a margin.
  double min_hull_ratio = 0.75;
  double max_hull_ratio = 2.2;
  /// The leaves a body's data tree has: head, two hands, two feet.
  int limbs = 5;
  /// True when 0 < min_hull_ratio < max_hull_ratio (finite) and limbs >= 1;
  /// otherwise false with the reason in `*why` (if not null).
  bool Check(std::string* why = nullptr) const;
};

/// What ClassifyFailure looks at in one frame.
struct FrameFacts {
  /// The score of the frame's labels (all not found when the pipeline threw).
  FrameScore score;
  /// "hull" or "skeleton" when the pipeline threw in that stage; empty when
  /// it ran to the end.
  std::string error_stage;
  /// Hull (or prepared mesh) volume over the true volume; NaN when unknown
  /// (mesh input that is not closed, or no hull).
  double hull_volume_ratio = std::numeric_limits<double>::quiet_NaN();
  /// Genus (handles) of the hull (or prepared mesh) and of the true mesh;
  /// -1 when unknown (not a closed one-piece mesh). A hull with more handles
  /// than the subject has tunnels or bridges that are not there (noise,
  /// phantom parts between limbs seen by few views). Reported, not used by
  /// ClassifyFailure: at 8 views a third of the frames have extra handles
  /// and succeed as often as the others.
  int hull_genus = -1;
  int true_genus = -1;
  /// Leaves (degree-1 vertices) of the chosen data tree; -1 when unknown.
  int num_leaves = -1;
  /// The true extremities (ScoredExtremities names) that no leaf of the data
  /// tree lies within the scoring tolerance of (distance to the part's
  /// base-tip segment): a limb the skeleton lost or merged. Empty when every
  /// part has one, or when unknown (num_leaves < 0).
  std::vector<std::string> parts_without_leaf;
};

/// The true parts that no leaf of `tree` (vertices of degree 1 with a
/// position) lies within `tolerance` of, in ScoredExtremities() order.
std::vector<std::string> PartsWithoutLeaf(const GroundTruth& truth, const WeightedTree& tree,
                                          double tolerance);

/// The stage of a frame's failure: kNone when the frame is side-correct;
/// kSide when every extremity is correct (only left and right are wrong);
/// otherwise, in stage order, the stage that threw, kHull when the volume
/// ratio is known and outside the rule's bounds, kSkeleton when the leaves
/// are known and not rule.limbs or some true part has no leaf near it
/// (parts_without_leaf), else kAlignment.
FailureClass ClassifyFailure(const FrameFacts& facts, const FailureRule& rule = {});

/// The genus of a closed, 2-manifold, one-piece mesh ((2 - V + E - F) / 2);
/// -1 for any other mesh.
int MeshGenus(const TriangleMesh& mesh);

/// The number of degree-1 vertices of `tree` (a single vertex counts as 0).
int CountLeaves(const WeightedTree& tree);

/// The ground truth of a generated subject (height: its standing height;
/// frame and the five extremities' base joints and tips as generated).
GroundTruth TruthOfSubject(const SyntheticHuman& human);

/// The body shape of generated subject `seed` and its standing height,
/// metres: RandomBodyShape(seed) (its kind and suggested height) when
/// `random_shapes`, else the default adult shape at 1.75 m ("default").
struct SubjectShape {
  BodyShape shape;
  std::string kind = "default";
  double height = 1.75;
};
SubjectShape ShapeOfSubject(uint32_t seed, bool random_shapes);

/// Options of RunEvaluation.
struct EvaluateOptions {
  /// Generated subjects: subject i has seed `seed` + i, which seeds its
  /// shape (ShapeOfSubject), its pose (RandomPose) and its noise.
  int num_subjects = 200;
  uint32_t seed = 1;
  /// Random body proportions (RandomBodyShape's mix); false: every subject
  /// has the default adult shape at 1.75 m.
  bool random_shapes = true;
  /// The grid: the cross product of these lists, views outermost.
  std::vector<int> views = {8};
  std::vector<std::string> noise = {"none"};
  std::vector<int> resolutions = {128};
  std::vector<AlignmentMode> modes = {AlignmentMode::kRootedUnrooted};
  std::vector<CostFunction> costs = {CostFunction::kAbs};
  std::vector<bool> cleanup = {true};
  /// Instead of generated subjects: every mesh with a ground-truth file
  /// under this folder (FindGroundTruthMeshes), labelled by LabelMesh as
  /// `label-mesh MESH` with no options labels it: no up (the pipeline
  /// estimates it), `label.mesh_prep` as given (by default label-mesh's:
  /// repair on);
  /// then views, noise and resolutions are used only with via_silhouettes.
  std::string meshes_dir;
  /// Mesh input: also label each mesh through views rendered around it
  /// (RingAroundMesh with world +Y up, `views` cameras of width x height,
  /// each `noise` level, each hull resolution) by LabelSilhouettes, with
  /// the camera set's up left out so that up is estimated. Conditions with
  /// views > 0.
  bool via_silhouettes = false;
  /// The orientations (SubjectOrientations names) each subject is turned
  /// to, mesh and truth together (OrientSubject); the outermost dimension
  /// of the grid.
  std::vector<std::string> orientations = {"given"};
  /// Generated subjects: leave the ring's up (+Y) out of the camera set, so
  /// that the pipeline estimates up, as for mesh input (set by
  /// --orientations). False: the camera set gives +Y up.
  bool estimate_up = false;
  /// The camera ring for a subject of 1.75 m (MakeRing's defaults: radius
  /// 3 m, cameras 1.2 m high, looking at 0.9 m, 60 degrees, 640 x 480);
  /// scaled with the subject's height, so every subject fills the images
  /// alike.
  int width = 640;
  int height = 480;
  /// Frames labelled in parallel (one LabelSilhouettes per thread, each with
  /// one thread inside); 0: one per core.
  int num_threads = 0;
  /// The scoring tolerance, a fraction of the height (ScoreFrame).
  double tolerance_fraction = 0.1;
  FailureRule rule;
  /// Failed frames whose outputs (labels.json, skeleton, overlays, contact
  /// sheet) are written to OUT/failures/ and shown in gallery.png: the
  /// worst of each failure class in turn (fewest correct extremities, then
  /// largest error); 0: none.
  int gallery_size = 12;
  /// The pipeline's other options (num_threads is overridden with 1):
  /// LabelOptions' defaults but mesh_prep.repair on, as `label-mesh` has
  /// them (a mesh that fails the skeleton's preconditions is repaired;
  /// --no-repair refuses it).
  LabelOptions label = [] {
    LabelOptions options;
    options.mesh_prep.repair = true;
    return options;
  }();

  /// The grid's conditions, in order (orientation, views, noise,
  /// resolution, mode, cost, clean-up; the last varies fastest); for mesh
  /// input views 0 (the mesh itself; and with via_silhouettes each of
  /// `views` with the noise levels and resolutions after it).
  std::vector<EvaluationCondition> Conditions() const;
  /// True when the options are usable; otherwise false with the option
  /// named ("--views: 1 is below 2") in `*why` (if not null).
  bool Check(std::string* why = nullptr) const;
};

/// One labelled frame of one condition.
struct EvaluationFrame {
  /// The subject: its index and seed (generated), or its name (mesh input:
  /// the ground-truth file's path relative to the folder).
  int subject_index = 0;
  uint32_t seed = 0;
  std::string subject;
  /// The body kind of a generated subject ("adult", "cartoon", ...; "mesh").
  std::string kind;
  /// Index into EvaluationReport::conditions.
  int condition = 0;
  /// False when the pipeline threw; `error` is its message.
  bool labelled = false;
  std::string error;
  /// The labelled extremities as scored (empty when not labelled).
  std::map<std::string, PredictedPoint> predictions;
  FrameFacts facts;
  FailureClass failure = FailureClass::kNone;
  /// True volume (generated mesh, or closed input mesh; 0 when unknown) and
  /// hull (or prepared mesh) volume, cubic metres.
  double true_volume = 0.0;
  double hull_volume = 0.0;
  double height = 0.0;
  /// Vertices of the data tree and loops broken (0 when not labelled).
  int tree_vertices = 0;
  int loops_broken = 0;
  /// Angle between the facing the pipeline used (SubjectInfo::facing) and
  /// the true one, both made horizontal, degrees (NaN when not labelled):
  /// over 90, left and right come out exchanged.
  double facing_error_deg = std::numeric_limits<double>::quiet_NaN();
  /// The up the pipeline used (SubjectInfo::up_source: "estimated",
  /// "camera file", "option", "default"; empty when not labelled) and its
  /// angle to the true up, degrees (NaN when not labelled).
  std::string up_source;
  double up_error_deg = std::numeric_limits<double>::quiet_NaN();
  /// Mesh input labelled directly: what preparation did, "repaired",
  /// "reduced", "refined" (space separated) or "as is"; empty otherwise.
  std::string preparation;
  /// The offset of the hull's surface, voxels (LabelResult; 0 for meshes).
  double hull_surface_offset = 0.0;
  /// Leaves of the chosen tree at the shape's ground contacts, the feet of
  /// a blob whose skeleton has no legs (LabelResult::contact_leaves).
  int contact_leaves = 0;
  /// LabelConfidence::relative_cost and relative_margin.
  double relative_cost = 0.0;
  double relative_margin = 0.0;
  /// Stage timings of the pipeline (LabelResult::timings_ms), ms, and their
  /// sum.
  StageTimings timings_ms;
  double total_ms = 0.0;
  /// The folder its outputs were written to (gallery frames), else empty.
  std::string output_dir;
};

/// Rates, errors, times and failures of one condition.
struct ConditionSummary {
  EvaluationCondition condition;
  int num_frames = 0;
  int num_labelled = 0;
  int num_success = 0;
  int num_side_correct = 0;
  /// Summarize() of the frames' scores.
  ScoreSummary scores;
  /// Failed (not side-correct) frames per class, FailureClasses() order.
  std::vector<std::pair<FailureClass, int>> failures;
  /// Labelled frames whose fit was flagged poor (relative cost above
  /// kPoorFitRelativeCost, LabelConfidence::poor_fit), and how many of them
  /// are not side-correct: how well the flag warns of a wrong result.
  int num_poor_fit = 0;
  int num_poor_fit_failed = 0;
  /// Labelled frames whose feet went to leaves at ground contacts
  /// (EvaluationFrame::contact_leaves), and how many are not side-correct.
  int num_grounded = 0;
  int num_grounded_failed = 0;
  /// Median ms per stage over the labelled frames (every stage that occurs,
  /// in pipeline order) and of the total.
  StageTimings median_stage_ms;
  double median_total_ms = 0.0;
  /// Hull volume ratios of the frames that succeed: min, 5th percentile,
  /// median, 95th percentile, max (NaN when none).
  double hull_ratio_min = 0.0;
  double hull_ratio_p05 = 0.0;
  double hull_ratio_median = 0.0;
  double hull_ratio_p95 = 0.0;
  double hull_ratio_max = 0.0;
};

/// Everything an evaluation measured.
struct EvaluationReport {
  EvaluateOptions options;
  std::vector<EvaluationCondition> conditions;
  /// One per subject and condition, ordered by subject, then condition.
  std::vector<EvaluationFrame> frames;
  /// Subjects that could not be generated or read, with why.
  std::vector<std::string> skipped;
  /// The gallery frames (indices into `frames`), in gallery order.
  std::vector<int> gallery;
  /// Wall-clock seconds and worker threads.
  double wall_s = 0.0;
  int num_workers = 0;
  /// The 1-minute load average before and after the run (NaN where
  /// unknown): times are wall-clock, so a busy machine inflates them.
  double load_before = 0.0;
  double load_after = 0.0;
  /// The command line that made it (for report.md), when known.
  std::string command;
};

/// A mesh with its ground truth.
struct TruthMesh {
  /// The ground-truth file's path relative to the folder, without
  /// "_joints.json" / ".ground_truth.json" / "ground_truth.json".
  std::string name;
  std::string truth_path;
  std::string mesh_path;
};

/// The meshes under `dir` (searched recursively, sorted by path) that have
/// ground truth: every NAME_joints.json (a joints file of ../shared/data; the
/// mesh is GroundTruth::mesh), every NAME.ground_truth.json (the mesh named
/// in it, else NAME.ply/.obj/.off/.stl beside it, else NAME.glb/.gltf) and
/// every ground_truth.json (the mesh named in it, else the folder's only
/// mesh of the formats before glTF, else its only glTF file: a folder with
/// NAME.obj and NAME.glb keeps the OBJ).
/// Throws std::invalid_argument naming `dir` when it is not a folder or has
/// none, and naming a ground-truth file whose mesh cannot be found.
std::vector<TruthMesh> FindGroundTruthMeshes(const std::string& dir);

/// Runs the evaluation: for each subject (in parallel, options.num_threads)
/// and each condition, renders, adds noise, labels, scores and classifies;
/// keeps the worst failures' results and, when `out_dir` is not empty,
/// writes their outputs to out_dir/failures/<seed>_<condition>/ (mesh input:
/// <name>_<condition>). Does not write the report files
/// (WriteEvaluationReport does). `progress` (if set) gets the frames done,
/// their total and the failures so far after each frame, from any thread,
/// one call at a time. A frame whose pipeline throws is a failure of its
/// stage, never an error of the run. Throws std::invalid_argument when the
/// options fail Check() or the mesh folder has no usable mesh.
EvaluationReport RunEvaluation(
    const EvaluateOptions& options, const std::string& out_dir,
    const std::function<void(int done, int total, int failed)>& progress = {});

/// The summary of each condition, in the report's order.
std::vector<ConditionSummary> SummarizeConditions(const EvaluationReport& report);

/// report.csv: a header and one row per frame (RFC 4180 quoting): subject,
/// seed, kind, height, condition, orientation, views, noise, resolution, mode, cost,
/// cleanup, labelled, success, side_correct, num_correct, num_side_correct,
/// failure, hull_volume_ratio, hull_genus, true_genus, leaves, parts_without_leaf (names, space
/// separated), tree_vertices, loops_broken, facing_error_deg, relative_cost,
/// relative_margin, hull_surface_offset, contact_leaves, up_source,
/// up_error_deg, preparation; per extremity NAME_correct,
/// NAME_side_correct, NAME_nearest, NAME_error, NAME_type_error (metres,
/// empty when not found); per stage STAGE_ms (every stage that occurs, in
/// pipeline order; empty when the frame did not reach it), total_ms; error.
/// Booleans are 0 or 1.
std::string EvaluationCsv(const EvaluationReport& report);

/// report.md: the headline table (success, side-correct and median time per
/// stage by condition), errors, failures by stage, hull volume ratios of the
/// good frames, per-extremity rates, for mesh input the per-case table
/// (subject by orientation: ok, side or the failure class, for each
/// condition but the orientation), the gallery list, the rule and options.
std::string EvaluationMarkdown(const EvaluationReport& report);

/// Writes report.md, report.csv, report.json (options and per-condition
/// summaries, schema_version 1), success_vs_views.png, success_vs_noise.png,
/// stage_times.png and gallery.png (when there are gallery frames) into
/// `out_dir` (created if needed). Returns the paths written. Throws
/// std::invalid_argument naming a file that cannot be written.
std::vector<std::string> WriteEvaluationReport(const EvaluationReport& report,
                                               const std::string& out_dir);

}  // namespace poseinit

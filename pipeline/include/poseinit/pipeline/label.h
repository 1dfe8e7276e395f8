// Copyright poseinit authors. The whole pipeline: from a silhouette set or a
// mesh to labelled extremities (head, hands, feet) with a confidence.
#pragma once

#include <Eigen/Core>

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "poseinit/core/alignment.h"
#include "poseinit/core/weighted_tree.h"
#include "poseinit/pipeline/mesh_prep.h"
#include "poseinit/skeleton/mcf_skeleton.h"
#include "poseinit/skeleton/skeleton_tree.h"
#include "poseinit/visualhull/camera.h"
#include "poseinit/visualhull/hull.h"
#include "poseinit/visualhull/mesh.h"
#include "poseinit/visualhull/rig.h"
#include "poseinit/visualhull/silhouette.h"
#include "poseinit/visualhull/silhouette_set.h"

namespace poseinit {

/// The hull options the label pipeline starts from: HullOptions' defaults,
/// with the surface at the faces of the occupied voxels (surface_offset
/// 0.5) instead of half a voxel beyond them (1, which makes the mesh contain
/// the subject), and padded to 1 where the silhouettes disagree
/// (noisy_surface_offset: the surface drawn back into the views leaves more
/// than 7% of their foreground uncovered). The extra half voxel closes
/// one-voxel gaps between an arm and the body and fattens every limb, and
/// the curve skeleton then merges arms into the trunk. Measured (8 views, 128^3, clean silhouettes, success
/// / side-correct): seeds 1-600 92.7 / 91.8% -> 95.5 / 94.7%; held out,
/// seeds 1001-1400, 92.2 / 91.2% -> 94.0 / 93.2%; mild noise (200) 95.5 ->
/// 97.0%; 4 and 6 views (200) 49.0 -> 52.0% and 87.5 -> 90.5%. Strong noise
/// lost at 0.5 alone (87.0 -> 82.0%, 200): its silhouettes are eroded by 2
/// pixels and the thinner limbs fare worse; with the padding 87.0%, and
/// seeds 1-600 95.3% (one clean frame, 7.1% uncovered, is padded). 0.75
/// was in between (95.2% on seeds 1-600 but 91.8% held out). Uncovered
/// fractions at 0.5, 100 subjects (median / max): clean 8 views 3.2 /
/// 5.6%, 12 views 3.8 / 6.7%; mild noise 4.6 / 9.1%; strong 10.7% (min
/// 4.8%).
HullOptions LabelHullOptions();

/// Options of the pipeline. Lengths in the input's units.
struct LabelOptions {
  /// The pattern: the body model (when `pattern` is unset) scaled to the
  /// subject's height, or a tree whose vertex labels name the body parts
  /// (head, torso, crotch, left_hand, right_hand, left_foot, right_foot;
  /// other labels are carried through as they are).
  std::optional<WeightedTree> pattern;
  /// Subject height; unset: the extent of the shape (hull or mesh) along up.
  std::optional<double> height;
  /// The world's up direction; unset: the camera file's `up`, else
  /// estimated (the best fit over candidate ups; SubjectInfo::up_source).
  std::optional<Eigen::Vector3d> up;
  /// Where the subject faces; unset: estimated from the feet.
  std::optional<Eigen::Vector3d> facing;
  /// The alignment (pattern rooted at its root, the torso, by default).
  AlignmentMode mode = AlignmentMode::kRootedUnrooted;
  CostFunction cost = CostFunction::kAbs;
  /// The up prior: the head may only be placed on data vertices in the
  /// upper half of the shape along up, the feet only in the lower half
  /// (forbidden pairs of the alignment). Without it a T-pose, whose arms
  /// are as long as its legs, can come out upside down.
  bool up_prior = true;
  /// The visual hull (silhouette input and --via-silhouettes): HullOptions'
  /// defaults but the surface at the occupied voxels' faces (see
  /// LabelHullOptions).
  HullOptions hull = LabelHullOptions();
  /// Mesh preparation (mesh input): repair a mesh that fails the skeleton's
  /// preconditions, reduce a large one.
  MeshPrepOptions mesh_prep;
  /// The skeleton and its trees.
  SkeletonOptions skeleton;
  SkeletonTreeOptions tree;
  /// Threads for the hull and for the candidate ups of an estimated up
  /// (0: one per core); the answer is the same whatever the count.
  int num_threads = 0;
  /// A folder of curve skeletons kept by SkeletonCacheName (the mesh's and
  /// the skeleton options' hash): a skeleton found there is read instead of
  /// computed, one computed is written there (a damaged file is computed
  /// again and replaced). The skeleton is the same on every run; the cache
  /// saves its time in runs of `evaluate` that change only later stages.
  /// Empty: none.
  std::string skeleton_cache;
  /// True when the options are usable; otherwise false with the reason.
  bool Check(std::string* why = nullptr) const;
};

/// Where one pattern vertex went.
struct PartLabel {
  /// The pattern vertex's label ("head", "left_hand", ...).
  std::string name;
  /// Its pattern vertex id.
  int pattern_vertex = 0;
  /// False when the alignment deleted the part: its vertex is not a vertex
  /// of the aligned pattern, or the edge to its parent (towards the torso)
  /// was deleted, so that it is contracted into its parent's image; then
  /// data_vertex is -1 and position is unset.
  bool found = false;
  int data_vertex = -1;
  /// The data vertex's position; for a head or hand whose leaf a loop cut
  /// made (where a hand on the head or face touched it), one leaf radius
  /// back along its branch, inside the head or hand (CutLeafPosition).
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

/// The relative cost above which a fit is poor (LabelConfidence::poor_fit):
/// above every frame labelled right of 1000 generated subjects (at most
/// 0.37), and Greenman's 0.53 (a blob whose feet are not limbs: its hands
/// were taken for feet). The short-legged model weighs less than the body
/// model (2.10 against 2.45 x height), so the same cost is a larger part
/// of it; it is only used where it fits better than the body model.
constexpr double kPoorFitRelativeCost = 0.45;

/// Up estimation (LabelOptions::up unset and no up in the camera file): the
/// candidate ups are, in order, the cameras' mean image up (silhouettes; +Y
/// for a mesh), the coordinate axes both ways and the shape's principal
/// axes both ways, each where it is more than kSameUpDegrees from every
/// candidate before it. The stages after the skeleton (trees,
/// alignment, labels, under the up prior) run once per candidate; a
/// fit that is not poor (LabelConfidence::poor_fit) wins over one that is,
/// then one whose feet are on the tree's own leaves over one whose feet went
/// to leaves added at the shape's ground contacts (under a wrong up a body
/// has no leaf near its "floor", and bumps there fit the feet cheaply),
/// then the least relative cost, then the earlier candidate; but the first
/// candidate loses to one of its kind only when that is cheaper by more
/// than kFirstUpMargin (a horizontal up can fit an upright body a little
/// cheaper; a body turned by 90 or 180 degrees fits its true up at a
/// relative cost 0.15-0.3 below the first's). The winner's
/// trunk (from the crotch's data vertex, or the feet's, to the torso's), or the coordinate
/// axis within kSnapUpDegrees of it, is then the up, and the stages run
/// once more under it (kept when its fit is of the same kind and costs at
/// most kTrunkUpMargin more): the fits tell head from feet, not a tilt.
constexpr double kSameUpDegrees = 10.0;
constexpr double kSnapUpDegrees = 15.0;
constexpr double kFirstUpMargin = 0.08;
constexpr double kTrunkUpMargin = 0.05;
/// The runner-up orientation is the best fit under an up at least this far
/// from the winner's (a principal axis a few degrees off is the same up).
constexpr double kOtherUpDegrees = 45.0;
/// Relative costs of the winner and the runner-up closer than this: the
/// orientation is uncertain (SubjectInfo::up_ambiguous).
constexpr double kUpAmbiguousMargin = 0.05;

/// How sure the result is.
struct LabelConfidence {
  /// The alignment cost, and the pattern's total deletion cost (sum of
  /// g(w, 0) over its edges, the cost of labelling nothing).
  double cost = 0.0;
  double pattern_weight = 0.0;
  /// cost / pattern_weight: 0 is a perfect fit, 1 as bad as no fit.
  double relative_cost = 0.0;
  /// relative_cost above kPoorFitRelativeCost: the body model fits so badly
  /// that the labels are unreliable (a shape that is not a body in a pose
  /// the model matches: limbs missing, merged or stubs).
  bool poor_fit = false;
  /// The cost of the best alignment that labels the extremities (head,
  /// hands, feet) differently, minus `cost`: for each extremity type and
  /// each data vertex it was given, the best alignment in which no pattern
  /// vertex of that type maps there (hands as a pair: exchanging the two
  /// hands is not a different labelling; left and right are decided
  /// afterwards). Infinity when there is no other labelling.
  double margin = 0.0;
  /// margin / pattern_weight.
  double relative_margin = 0.0;
  /// What the runner-up changes: "head" (the part whose data vertex was
  /// forbidden) and its labels; empty when there is none.
  std::string runner_up_part;
  std::map<std::string, int> runner_up_vertices;
  /// DecideSides margins (fraction of height across the body) of the hands
  /// and of the feet: of where their limbs leave the body (PointsAlongPath
  /// from the torso's or crotch's vertex, 0.04 to 0.16 x height), or of the
  /// one found against the torso's midline; negative when neither was found.
  double hands_side_margin = -1.0;
  double feet_side_margin = -1.0;
  /// FacingEstimate::agreement when the facing was estimated (1 when given):
  /// the feet's, also when the knees overruled them (facing_source "knees")
  /// or the hips did ("hips"); read it with facing_source.
  double facing_agreement = 0.0;
};

/// The subject's frame used.
struct SubjectInfo {
  double height = 0.0;
  bool height_estimated = false;
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  /// "given" (LabelOptions::up), "camera file" (the silhouette set's
  /// cameras' `up`) or "estimated" (neither: the best fit of the body model
  /// over the candidate ups, see LabelMesh).
  std::string up_source;
  /// When estimated: the best fit under an up more than kOtherUpDegrees
  /// from `up` (its up and relative cost; infinity when there was none),
  /// and whether it comes within kUpAmbiguousMargin of the winner's
  /// relative cost (the orientation is then uncertain: a warning).
  Eigen::Vector3d up_runner_up = Eigen::Vector3d::Zero();
  double up_runner_up_relative_cost = std::numeric_limits<double>::infinity();
  bool up_ambiguous = false;
  /// When estimated: every candidate up tried, in order, with its fit's
  /// relative cost, whether that fit is poor and whether its feet went to
  /// leaves at the shape's ground contacts (empty otherwise).
  struct UpFit {
    Eigen::Vector3d up = Eigen::Vector3d::Zero();
    double relative_cost = 0.0;
    bool poor_fit = false;
    bool ground_contacts = false;
  };
  std::vector<UpFit> up_fits;
  Eigen::Vector3d facing = Eigen::Vector3d::UnitZ();
  /// "option", "legs" (the feet on the ground and the knees' bend),
  /// "knees" (the knees alone, where short soles pointed away from them:
  /// FacingFromFeetAndKnees), "hips" (across the hips, when the feet
  /// disagreed with it; FacingAcrossHips) or "default" (the legs gave
  /// nothing).
  std::string facing_source;
  /// up x facing.
  Eigen::Vector3d left = Eigen::Vector3d::UnitX();
};

/// One body model tried: its height, its legs (crotch to foot) as a
/// fraction of that height (0 for a pattern given in LabelOptions), and the
/// least cost relative to its weight over the candidate trees.
struct ModelFit {
  double height = 0.0;
  double leg = 0.0;
  double relative_cost = 0.0;
};

/// Wall-clock milliseconds of each stage, in order.
using StageTimings = std::vector<std::pair<std::string, double>>;

/// Everything the pipeline computed.
struct LabelResult {
  /// What was labelled (a folder, a camera file or a mesh path).
  std::string source;
  /// "silhouettes" or "mesh".
  std::string input_kind;
  /// One per pattern vertex, in pattern order.
  std::vector<PartLabel> labels;
  LabelConfidence confidence;
  SubjectInfo subject;
  /// The pattern used (the body model at the subject's height).
  WeightedTree pattern;
  /// The optimal alignment of the pattern into `tree` (sides already
  /// exchanged where DecideSides said so, so its vertex_map agrees with
  /// `labels`).
  Alignment alignment;
  /// The visual hull (silhouette input), or the mesh given, and the mesh
  /// the skeleton was computed from (after repair or reduction).
  std::optional<TriangleMesh> hull;
  /// Silhouette input: the offset of the hull's surface, in voxels, and the
  /// fraction of the silhouettes' foreground that the surface at
  /// options.hull.surface_offset left uncovered (HullResult; the surface is
  /// padded to noisy_surface_offset above noisy_uncovered).
  std::optional<double> hull_surface_offset;
  std::optional<double> hull_uncovered_fraction;
  TriangleMesh skeleton_mesh;
  /// What mesh preparation did (mesh input).
  std::optional<PreparedMesh> preparation;
  CurveSkeleton skeleton;
  /// The chosen data tree, and the costs of all candidate trees (one per
  /// way of breaking the skeleton's loops, and when ground contacts were
  /// tried and won, after them one per candidate and junction the contacts
  /// hang from) with the chosen index.
  SkeletonTree tree;
  std::vector<double> candidate_costs;
  int candidate_index = 0;
  /// Ids of the leaves of `tree` added at the shape's ground contacts
  /// (a blob's feet, when the tree without them had no leaf near the floor
  /// or fitted poorly, and with them fitted better; only the feet go
  /// there), among tree.added_leaves; empty when none.
  std::vector<int> contact_leaves;
  /// Body models tried: subject heights (several when the height was not
  /// given), of the default proportions and, when those left an extremity
  /// unlabelled, with short legs; and the best relative cost of each. The
  /// least won (of the short-legged ones, only if it labels every
  /// extremity). When trees with ground contacts won, the fits to all the
  /// candidates with them.
  std::vector<ModelFit> height_fits;
  /// Silhouette input read from files (LabelSilhouetteFolder): its views,
  /// masks and thresholds, the views left out and the read options; unset
  /// otherwise.
  std::optional<SilhouetteSetRecord> silhouettes;
  /// The options used.
  LabelOptions options;
  StageTimings timings_ms;

  /// The label called `name`; nullptr when the pattern has none.
  const PartLabel* Find(const std::string& name) const;
};

/// Labels a silhouette set: visual hull, skeleton, data trees, alignment,
/// labels. Throws std::invalid_argument naming the source and the stage for
/// bad input (no cameras, an empty hull, a skeleton without a junction...).
LabelResult LabelSilhouettes(const SilhouetteSet& set, const std::string& source,
                             const LabelOptions& options);

/// Labels a mesh: prepared (repaired or reduced, LabelOptions::mesh_prep),
/// then skeleton, data trees, alignment, labels.
LabelResult LabelMesh(const TriangleMesh& mesh, const std::string& source,
                      const LabelOptions& options);

/// The pipeline from a skeleton's mesh on: skeleton, trees, alignment,
/// labels. `result` carries the source, input kind, hull and subject's up
/// (and height when known); the rest is filled in.
void LabelFromMesh(const TriangleMesh& mesh, const LabelOptions& options,
                   LabelResult* result);

/// A camera ring around a mesh for pictures of it (and for
/// --via-silhouettes): `num_cameras` cameras at 30 degrees elevation
/// around the mesh's bounding box centre, at a distance at which the whole
/// box fits in view, looking at it, with no roll about `up`.
CameraSet RingAroundMesh(const TriangleMesh& mesh, const Eigen::Vector3d& up,
                         int num_cameras, int width = 640, int height = 480);

}  // namespace poseinit

// Copyright poseinit authors. The subject's frame: up, height and facing
// estimated from the shape, and left and right assigned from them.
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

#include "poseinit/skeleton/skeleton_tree.h"

namespace poseinit {

/// A tree vertex's position (TreeVertex::position) as an Eigen vector.
Eigen::Vector3d ToEigen(const std::array<double, 3>& p);

/// max - min of the points' coordinates along `direction` (normalised
/// here; must be non-zero). 0 for no point.
double ExtentAlong(const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& points,
                   const Eigen::Vector3d& direction);

/// Where the subject faces, estimated from its feet.
struct FacingEstimate {
  /// Unit vector perpendicular to up; meaningful only when `found`.
  Eigen::Vector3d facing = Eigen::Vector3d::UnitZ();
  /// True when the feet gave a horizontal direction at all.
  bool found = false;
  /// How clearly the feet point one way: |sum of the feet's vectors| / sum
  /// of their lengths, in [0, 1]; 1 when they point exactly the same way, 0
  /// when opposite ways.
  double agreement = 0.0;
  /// The longest sole of the feet counted: the extent of a foot's bottom
  /// (the part that gives its centroid) along its principal horizontal
  /// axis, in metres; 0 when not `found`. A whole foot's sole is about
  /// 0.15 x height long; one whose toes the silhouettes lost is short.
  double longest_sole = 0.0;
};

/// The facing direction from the feet. For each foot (a leaf of `tree`, by
/// tree vertex index): its ankle is the first point of its chain, from the
/// leaf, at least 0.05 x `height` above the floor (the lowest mesh vertex
/// along up); its own mesh vertices are those within 0.15 x height of the
/// ankle horizontally, nearer to it than to the other ankles, at most 0.15 x
/// height above it. Of these, the foot is the part at most 0.04 x height
/// above their lowest point; the leg is the cross-section (vertices within
/// 0.02 x height of that level and 0.05 x height of the chain) where the
/// foot's chain, followed down from the body, comes within 0.10 x height of
/// that lowest point (the chain's point there when the section is empty,
/// the ankle when the chain never gets that low). A foot reaches further
/// forward (toes) than back (heel), so the foot's centroid lies ahead of the
/// leg's whether the foot is flat, on its heel with the toes up, or on its
/// toes: the horizontal vector from the leg to the foot's centroid, summed
/// over the feet on the ground (leaf within 0.05 x height of the lowest foot
/// leaf; a foot swinging behind points anywhere), normalised. This does not
/// depend on where the skeleton's foot branch ends (toe or heel). A foot on
/// a junction whose other edges are all shorter than 0.1 x height (toe or
/// heel spurs that the alignment cut) follows its longest edge, its chain
/// from the junction; other junctions are skipped. Also reports the
/// longest sole (FacingEstimate::longest_sole).
FacingEstimate EstimateFacingFromFeet(
    const SkeletonTree& tree, const std::vector<int>& foot_vertices,
    const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& mesh_vertices,
    const Eigen::Vector3d& up, double height);

/// The legs' facing: the feet's (`feet`, from EstimateFacingFromFeet)
/// counted at 0.04 x `height` for each of the `num_feet` feet (about what
/// a foot reaches ahead of its leg), plus `knees`, the sum of the legs'
/// KneeBend (knees bend forward; 0.02 to 0.1 x height for a bent leg),
/// normalised, with the feet's agreement. When every sole counted is short
/// (FacingEstimate::longest_sole under 0.08 x height) and the feet point
/// away from clearly bent knees (|knees| at least 0.02 x height), the knees
/// alone decide, with `knees_over_feet` set: the silhouettes lost the toes,
/// and the heel left behind turns a foot backwards. Not found when the
/// feet gave nothing and the knees are straight.
struct LegsFacing {
  FacingEstimate estimate;
  bool knees_over_feet = false;
};
LegsFacing FacingFromFeetAndKnees(const FacingEstimate& feet, int num_feet,
                                  const Eigen::Vector3d& knees, double height);

/// The mean of the points `start` to `end` along the skeleton path of
/// `tree` from tree vertex index `from` to index `to` (arc lengths from
/// `from`, clamped to the path's length; 9 samples): where a limb leaves
/// the body, when `from` is the torso's (or crotch's) vertex and `to` the
/// hand's (foot's). Throws std::invalid_argument for an index out of range.
Eigen::Vector3d PointsAlongPath(const SkeletonTree& tree, int from, int to, double start,
                                double end);

/// Where the paths of `tree` from vertex index `from` to indices `a` and `b`
/// part: the last vertex they share (`from` itself when they part there, as
/// two arms at the torso's junction). Throws std::invalid_argument for an
/// index out of range.
int BranchVertex(const SkeletonTree& tree, int from, int a, int b);

/// The ids of the leaves of `tree` within `distance` of one of its loop
/// cuts (SkeletonTree::cuts), in vertex order: the ends that breaking a
/// loop made, where it touched (a hand held on the head).
std::vector<int> LeavesNearCuts(const SkeletonTree& tree, double distance);

/// How far inside a peak its leaf goes, as a fraction of the height.
constexpr double kPeakInset = 0.04;

/// A peak of the shape along up (FindPeaks), and the skeleton vertex the
/// flow collapsed it into.
struct ShapePeak {
  /// The mesh vertex: its row in the mesh's vertices, and its position.
  int vertex = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  /// How far one must descend from it, along the mesh's edges, to reach
  /// higher ground (for the highest vertex, the crown: the mesh's whole
  /// extent along up). Mesh units.
  double prominence = 0.0;
  /// Where its leaf goes: kPeakInset x height from `point` towards `at`, at most
  /// half way (about where the skeleton's head leaf lies below the top of
  /// the head; 0.02 to 0.08 measured alike).
  Eigen::Vector3d leaf = Eigen::Vector3d::Zero();
  /// The leaf's local radius (0 for a peak; a ground contact's ball).
  double leaf_radius = 0.0;
  /// The skeleton vertex's position and local radius.
  Eigen::Vector3d at = Eigen::Vector3d::Zero();
  double at_radius = 0.0;
};

/// The peaks of a closed mesh of one component along `up` (of a mesh of
/// several, the tops of the others are left out): the vertices from which
/// one must descend at least `min_prominence` to reach higher ground
/// (ShapePeak::prominence; the crown always), most prominent first, each
/// with the skeleton vertex that took it (CurveSkeleton::mesh_vertices; a
/// peak that none took is left out). In an upright body: the top of the
/// head, raised hands and elbows, a raised knee. `faces` index the rows of
/// `vertices`. Throws std::invalid_argument for a face index out of range.
std::vector<ShapePeak> FindPeaks(
    const CurveSkeleton& skeleton,
    const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& vertices,
    const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>& faces, const Eigen::Vector3d& up,
    double height, double min_prominence);

/// The ids of the leaves of `tree` that reach one of `points`, in vertex
/// order: that lie within their own local radius plus 0.03 x `height` of
/// it (a leaf added for a peak reaches at least kPeakInset x height, to its
/// peak).
std::vector<int> LeavesReachingAny(const SkeletonTree& tree,
                                   const std::vector<Eigen::Vector3d>& points, double height);

/// Gives `tree` a leaf at a peak that none of its leaves reaches
/// (LeavesReachingAny): the peak's leaf is joined to the tree where the
/// flow took the peak (WithLeafAt, the new leaf's radius 0). A hand held
/// on the head merges the two in the hull; the flow then often runs the
/// skeleton from the neck into the hand and leaves the head no branch (or
/// one that pruning removes as a bump), and the head's label went to the
/// hand. A head's own leaf lies about one radius below the top of the head
/// (0.005 x height beyond its radius in the median, 0.02 at the 95th
/// percentile, on generated subjects), a raised hand's at its end. A
/// raised elbow whose hand is lower gets a leaf too: a spur that the
/// alignment may cut, or take for a hand. True when it added the leaf;
/// false (and `tree` unchanged) otherwise.
bool AddPeakLeaf(const ShapePeak& peak, double height, SkeletonTree* tree);

/// How far above a ground contact's lowest point its sole reaches, as a
/// fraction of the height (FindGroundContacts).
constexpr double kSoleHeight = 0.02;

/// The ground contacts of a closed mesh of one component: its troughs
/// along `up` (FindPeaks along -up: the lowest vertex, and every vertex
/// from which one must climb at least `min_prominence` to reach lower
/// ground, each with the skeleton vertex that took it), each with its leaf
/// (ShapePeak::leaf, leaf_radius) at the centre of the largest ball inside
/// the shape that rests on its sole, the vertices joined to the trough
/// within kSoleHeight x height above it (a ball that holds no mesh vertex;
/// at most `height` across). In a foot: above its sole, inside it; in a
/// blob whose legs are lobes of its body: at the middle of the lobe.
/// Throws std::invalid_argument for a face index out of range.
std::vector<ShapePeak> FindGroundContacts(
    const CurveSkeleton& skeleton,
    const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& vertices,
    const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>& faces, const Eigen::Vector3d& up,
    double height, double min_prominence);

/// Gives `tree` a leaf at each ground contact (FindGroundContacts), each
/// joined by a straight edge to the point of the tree nearest to `at` (a
/// junction's position, for legs that hang from it; WithLeafAt, the leaf's
/// radius the ball's), whether or not a leaf of the tree reaches it. A
/// blob whose legs are lobes of its body (Greenman) flows into a skeleton
/// with no branch below the torso, or a stub with its ball on the ground
/// but its end half a metre up: its feet are where it stands. Returns the
/// new leaves' ids, in the order of `contacts` (none for a tree without
/// edges, left unchanged).
std::vector<int> AddGroundContactLeaves(const std::vector<ShapePeak>& contacts,
                                        const Eigen::Vector3d& at, double at_radius,
                                        SkeletonTree* tree);

/// Where a head's or hand's label goes: at its leaf (tree vertex index
/// `leaf`), or, when a loop cut made that leaf (within `cut_distance` of a
/// cut: where a hand held on the head or the face touched it), one leaf
/// radius back along the path towards the torso's vertex (index `torso`; at
/// most to that vertex), inside the head or the hand. Throws
/// std::invalid_argument for an index out of range.
Eigen::Vector3d CutLeafPosition(const SkeletonTree& tree, int leaf, int torso,
                                double cut_distance);

/// The ids of the leaves of `tree` that look like a folded elbow's point
/// beside a hand that a loop cut made a leaf, in vertex order: leaves
/// farther than `cut_distance` from every cut and at least `min_radius`
/// thick whose junction also carries a leaf within `cut_distance` of a
/// cut. With a folded arm's hand held against the body the skeleton forks
/// at the fold, into a thick branch to the elbow and one to the hand,
/// whose contact the cut opened.
std::vector<int> SpursBesideCutLeaves(const SkeletonTree& tree, double cut_distance,
                                      double min_radius);

/// Where a leg's knee bends, made horizontal: along the skeleton path of
/// `tree` from the crotch's vertex index `crotch` to the foot's index
/// `foot`, the point farthest from the chord between 0.05 x `height` from
/// the crotch (the hip) and 0.06 x height before the foot's end (the
/// ankle), as its offset from the chord without its component along `up`.
/// A knee bends forward, so this points where the subject faces, with a
/// length that grows with the bend (zero for a straight leg or a path
/// under 0.31 x height). Throws std::invalid_argument for an index out of
/// range.
Eigen::Vector3d KneeBend(const SkeletonTree& tree, int crotch, int foot,
                         const Eigen::Vector3d& up, double height);

/// Which way a leg's ankle bends, as the subject's left made horizontal:
/// along the skeleton path of `tree` from the foot's vertex index `foot`
/// (its leaf, at the toes) towards the crotch's (or torso's) index `base`,
/// the toe T (the leaf), the ankle A (0.08 x `height` along) and the shin K
/// (0.25 x height along) make a corner that opens forward: a foot points
/// ahead of its shin whether the subject stands, kneels, lies or does the
/// splits (the foot leaves the shin at 40 to 140 degrees, never backwards),
/// so (T - K) x (A - K) is the leg's sagittal normal, on the subject's left.
/// Returned without its component along `up`, with a length that grows
/// with the bend (in square metres; about 0.005 to 0.01 x height^2 for a
/// foot at right angles); zero for a path under 0.3 x height. Unlike the
/// feet's facing (EstimateFacingFromFeet) it needs no floor and no mesh.
/// Throws std::invalid_argument for an index out of range.
Eigen::Vector3d AnkleBend(const SkeletonTree& tree, int foot, int base, const Eigen::Vector3d& up,
                          double height);

/// The facing across the hips: the horizontal direction perpendicular to
/// the line between the hips (where the two legs leave the body:
/// PointsAlongPath from tree vertex index `crotch` to each of the two foot
/// indices, 0.04 to 0.16 x height), on the side that the vote picks: the
/// legs' facing `hint` (unit, or zero for none) counts its component along
/// the direction, and each hand (indices, with `torso` the torso's index;
/// -1 entries skipped) three times its horizontal reach ahead of its
/// shoulder (PointsAlongPath from the torso, 0.04 to 0.16 x height), in
/// heights: hands are held in front of the body far more often than behind
/// it (85% of generated hands, median 0.145 x height ahead). Zero when the
/// hips are less than 0.05 x height apart or the vote is 0. Where the
/// limbs leave the body survives silhouette noise that takes the toes, and
/// with them the feet's facing (EstimateFacingFromFeet); a walking stride
/// turns the line, so the pipeline asks it only when the feet disagree.
/// Throws
/// std::invalid_argument for an index out of range.
Eigen::Vector3d FacingAcrossHips(const SkeletonTree& tree, int crotch, int foot_a, int foot_b,
                                 int torso, const std::vector<int>& hands,
                                 const Eigen::Vector3d& up, double height,
                                 const Eigen::Vector3d& hint);

/// Which of two points is the subject's left one.
struct SideDecision {
  /// True when `second` lies further to the subject's left than `first`
  /// (so the pair must be exchanged to put `first` on the left).
  bool swap = false;
  /// |(first - second) . left| / scale: how far apart the two are across
  /// the body, as a fraction of `scale` (the height); small means unsure.
  double margin = 0.0;
};

/// Decides left and right for a pair of points (two hands or two feet),
/// `left` being the subject's left direction (up x facing).
SideDecision DecideSides(const Eigen::Vector3d& first, const Eigen::Vector3d& second,
                         const Eigen::Vector3d& left, double scale);

}  // namespace poseinit

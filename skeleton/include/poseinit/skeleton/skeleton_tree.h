// Copyright poseinit authors. From a curve skeleton (a graph of points) to
// the data trees the alignment matches: vertices at end points and
// junctions, edges weighted by the length along the skeleton. No CGAL.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "poseinit/core/weighted_tree.h"
#include "poseinit/skeleton/mcf_skeleton.h"

namespace poseinit {

/// Options of SkeletonToTrees. The clean-up is light on purpose: the
/// alignment absorbs spurious branches and split junctions.
struct SkeletonTreeOptions {
  /// A spur (a chain from a junction to an end point) is pruned when its
  /// length plus the local radius at its end point is less than this
  /// factor times the local radius at its junction: at 1, when the end's
  /// ball lies inside the junction's, a bump of the surface rather than a
  /// limb (a head on broad shoulders is shorter than the shoulders' radius
  /// but reaches beyond it); and when it is shorter than a quarter of that
  /// (a stub at the junction). Spurs of one junction go least reach first,
  /// and a junction keeps at least two chains. One pass, on the skeleton
  /// as given. 0: no pruning.
  double spur_radius_factor = 1.0;
  /// Two junctions joined by a chain shorter than this factor times the
  /// larger of their local radii are merged into one, at their mean
  /// position (one pass, after pruning). 0: no merging.
  double merge_radius_factor = 0.5;
  /// At most this many candidate trees for a skeleton with loops (>= 1).
  int max_candidates = 64;
  /// True when the options are usable; otherwise false with the offending
  /// field in `*why` (if not null).
  bool Check(std::string* why = nullptr) const;
};

/// A data tree made from a skeleton.
struct SkeletonTree {
  /// Vertex ids 0 .. n-1; labels "leaf" (degree 1), "junction" (degree >= 3)
  /// or "isolated" (a single vertex); positions set; weights are the
  /// lengths of the polylines (mesh units).
  WeightedTree tree;
  /// polylines[e] for tree.Edge(e): the skeleton points from vertex u to
  /// vertex v, both ends included.
  std::vector<std::vector<Eigen::Vector3d>> polylines;
  /// Local radius at each tree vertex (of its skeleton vertex).
  std::vector<double> radius;
  /// Loops of the cleaned skeleton that were broken to make this tree.
  int num_loops_broken = 0;
  /// For each broken loop, where it was cut: for a chain detached from a
  /// node (end point or junction of the cleaned skeleton), the chain's new
  /// leaf: its first point outside the node's ball, or its second point
  /// when it lies wholly inside the ball (only its first edge removed; for
  /// a chain of one edge, the node at its other end); for a cut inside a
  /// chain, the midpoint of the removed skeleton edges (both their outer
  /// ends became leaves).
  std::vector<Eigen::Vector3d> cuts;
  /// Ids of the leaves that WithLeafAt added (not of the skeleton), in the
  /// order added.
  std::vector<int> added_leaves;
};

/// Turns a curve skeleton into data trees: prunes spurs that are bumps or
/// stubs, merges
/// junctions joined by very short chains (SkeletonTreeOptions), then
/// replaces every chain of degree-2 vertices between end points and
/// junctions by one edge weighted by its length. A skeleton without loops
/// gives one tree. With loops (a hand touching the body), every independent
/// loop (of a cycle basis) is broken in each of these ways, for each of its
/// chains: detached at either end (with the chain's points inside that
/// end's ball, so that the new leaf is where the chain leaves it: a hand
/// against the body ends at the body's surface), or cut inside at its narrowest point
/// (largest local radius of the edge's two ends smallest, away from the
/// last tenth at either end: where a hand touching the body meets it) or at
/// its middle, or opened around its widest point (largest local radius,
/// away from the last tenths): the chain from that point to the first
/// point more than 1.25 radii from it removed, on either side (a hand
/// against the head: the skeleton runs from the neck through the head's
/// centre into the hand; the head's leaf then stays at the centre and the
/// hand's beyond the head) (these for chains of at least 5 edges); the
/// product over the loops, in
/// a fixed order, at most options.max_candidates trees; the caller picks one (for instance
/// the one that aligns best). Never fails on a loop. Throws
/// std::invalid_argument naming the element for a malformed skeleton
/// (sizes disagree, an edge index out of range or a self-loop, no vertex,
/// not connected) or options that fail Check.
std::vector<SkeletonTree> SkeletonToTrees(
    const CurveSkeleton& skeleton,
    const SkeletonTreeOptions& options = SkeletonTreeOptions());

/// `tree` with one more leaf, at `leaf` (local radius `leaf_radius`),
/// joined by a straight edge to the point of the tree's polylines nearest
/// to `at`: to the junction there, or to a new junction that splits the
/// edge there into two, each with its part of the polyline (its radius
/// `at_radius` when that point is `at`, else interpolated between the
/// edge's ends). When that point is a leaf, the new leaf branches off the
/// leaf's edge at its next point (its middle for an edge of two points):
/// every leaf of `tree` stays a leaf where it was. New vertices take the
/// ids after the largest; the new leaf's id is appended to added_leaves;
/// the root, the cuts and the loop count are kept. For an extremity of
/// the shape that the skeleton does not reach (a head merged with a hand
/// held on it). Throws std::invalid_argument for a tree without edges,
/// polylines or radii out of step with the tree (or a polyline of fewer
/// than two points), or a non-finite point or radius.
SkeletonTree WithLeafAt(const SkeletonTree& tree, const Eigen::Vector3d& at, double at_radius,
                        const Eigen::Vector3d& leaf, double leaf_radius);

}  // namespace poseinit

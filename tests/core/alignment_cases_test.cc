// Copyright poseinit authors. Hand-derived alignment cases. Each case states
// its derivation from the definition in shared/docs/alignment-spec.md and is
// checked against both the dynamic programming (Aligner) and the exhaustive
// reference (reference_alignment.h).
//
// Notation in the derivations: E(w) is a rooted kernel made of one edge of
// weight w hanging from the root; V(a, b) is a root with two leaf edges of
// weights a and b; "@c" after a kernel is the cost of the deletions that
// produced it; "point" is the one-vertex kernel. Cuts are free.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "poseinit/core/alignment.h"
#include "poseinit/core/json_io.h"
#include "poseinit/core/weighted_tree.h"
#include "reference_alignment.h"
#include "test_trees.h"

namespace poseinit {
namespace {

using test::CostName;
using test::MakeTree;
using test::ModeName;
using test::ReferenceDistance;
using test::TreeToText;

constexpr AlignmentMode kRooted = AlignmentMode::kRooted;
constexpr AlignmentMode kRootedUnrooted = AlignmentMode::kRootedUnrooted;
constexpr AlignmentMode kUnrootedRooted = AlignmentMode::kUnrootedRooted;
constexpr AlignmentMode kUnrooted = AlignmentMode::kUnrooted;
constexpr CostFunction kAbs = CostFunction::kAbs;
constexpr CostFunction kSquared = CostFunction::kSquared;
const std::array<AlignmentMode, 4> kModes = {kRooted, kRootedUnrooted,
                                             kUnrootedRooted, kUnrooted};

/// Expects eta_cut(pattern, data) == expected in `mode` with `cost`, from
/// the DP (Align and Distance) and from the reference.
void ExpectDistance(const WeightedTree& pattern, const WeightedTree& data,
                    AlignmentMode mode, CostFunction cost, double expected) {
  const double tolerance = 1e-9 * std::max(1.0, std::abs(expected));
  const std::string where =
      "mode " + ModeName(mode) + ", cost " + CostName(cost) + "\n  pattern " +
      TreeToText(pattern) + "\n  data    " + TreeToText(data);
  AlignmentOptions options;
  options.mode = mode;
  options.cost = cost;
  Aligner aligner(pattern, options);
  const Alignment alignment = aligner.Align(data);
  EXPECT_NEAR(alignment.distance, expected, tolerance) << "DP Align, " << where;
  EXPECT_NEAR(aligner.Distance(data), expected, tolerance)
      << "DP Distance, " << where;
  EXPECT_EQ(alignment.mode, mode) << where;
  EXPECT_EQ(alignment.cost, cost) << where;
  EXPECT_NEAR(ReferenceDistance(pattern, data, mode, cost), expected, tolerance)
      << "reference, " << where;
}

/// The same expectation in every mode, values in the spec's mode order
/// (rooted, rooted-unrooted, unrooted-rooted, unrooted).
void ExpectModes(const WeightedTree& pattern, const WeightedTree& data,
                 CostFunction cost, const std::array<double, 4>& expected) {
  for (int m = 0; m < 4; ++m) {
    ExpectDistance(pattern, data, kModes[m], cost, expected[m]);
  }
}

void ExpectAllModes(const WeightedTree& pattern, const WeightedTree& data,
                    CostFunction cost, double expected) {
  ExpectModes(pattern, data, cost, {expected, expected, expected, expected});
}

/// A 7-vertex body model: head 0, shoulder junction 1 (the root), hands 2
/// and 3, crotch 4, feet 5 and 6.
WeightedTree Body() {
  return MakeTree({{1, 0, 0.15},
                   {1, 2, 0.45},
                   {1, 3, 0.45},
                   {1, 4, 0.28},
                   {4, 5, 0.55},
                   {4, 6, 0.55}},
                  1);
}

// Identical trees (here with other, non-contiguous ids and edges listed in
// another order and orientation): S = D, XP = XS = {}, the identity is a
// rooted isomorphism (root to root) of cost 0, and no cost is negative, so
// eta_cut = 0 in every mode and for both costs.
TEST(AlignmentCasesTest, IdenticalTreesGiveZero) {
  const WeightedTree data = MakeTree({{42, 17, 0.55},
                                      {-3, 10, 0.15},
                                      {10, 7, 0.45},
                                      {8, 10, 0.45},
                                      {42, 10, 0.28},
                                      {42, 99, 0.55}},
                                     10);
  for (const CostFunction cost : {kAbs, kSquared}) {
    ExpectAllModes(Body(), Body(), cost, 0.0);
    ExpectAllModes(Body(), data, cost, 0.0);
  }
}

// Subdivided edges: the data is the body with the shoulder-crotch edge 0.28
// split into 0.1 + 0.18 and the left arm 0.45 into 0.2 + 0.15 + 0.1. With
// S = D and no deletion, each subdivision vertex has exactly one child, so
// MK merges it and the kernel edges weigh 0.28 and 0.45 again: the kernels
// are the body itself, cost 0, in every mode and for both costs.
TEST(AlignmentCasesTest, SubdividedEdgeGivesZero) {
  const WeightedTree data = MakeTree({{1, 0, 0.15},
                                      {1, 20, 0.2},
                                      {20, 21, 0.15},
                                      {21, 2, 0.1},
                                      {1, 3, 0.45},
                                      {1, 30, 0.1},
                                      {30, 4, 0.18},
                                      {4, 5, 0.55},
                                      {4, 6, 0.55}},
                                     1);
  for (const CostFunction cost : {kAbs, kSquared}) {
    ExpectAllModes(Body(), data, cost, 0.0);
  }
}

// Spurious branches: a spur 20-21 (0.05) hangs from vertex 20 in the middle
// of the left arm (0.2 + 0.25), and a spur 4-22 (0.04) from the crotch. The
// cut S = D - {21, 22} is free; then 20 has one child and is merged (arm
// 0.2 + 0.25 = 0.45) and the crotch has degree 3 again, so S' is the body:
// cost 0 in every mode and for both costs.
TEST(AlignmentCasesTest, SpuriousBranchGivesZero) {
  const WeightedTree data = MakeTree({{1, 0, 0.15},
                                      {1, 20, 0.2},
                                      {20, 2, 0.25},
                                      {20, 21, 0.05},
                                      {1, 3, 0.45},
                                      {1, 4, 0.28},
                                      {4, 22, 0.04},
                                      {4, 5, 0.55},
                                      {4, 6, 0.55}},
                                     1);
  for (const CostFunction cost : {kAbs, kSquared}) {
    ExpectAllModes(Body(), data, cost, 0.0);
  }
}

// A degree-4 pattern vertex 0 with leaf edges 1.0, 0.8, 0.6, 0.4; in the
// data it is split into 10 (leaves 1: 1.0, 2: 0.8) and 11 (leaves 3: 0.6,
// 4: 0.4) bridged by 10-11 of 0.1.
// - Keeping all four pattern edges, P' has a vertex with four kept edges,
//   so S/XS needs one too. Data degrees are at most 3, and contracting a
//   set of edges makes a blob of degree sum(deg) - 2 * #edges: only blobs
//   holding the bridge reach 4 (3 + 3 - 2), so XS must hold the bridge,
//   cost g(0, 0.1); then S' is the pattern exactly (cost 0).
// - Deleting a pattern edge costs at least g(0.4, 0) = 0.4 (abs) or 0.16
//   (squared), more than the above.
// So 0.1 (abs) and 0.01 (squared). The argument does not use the roots, so
// it holds in every mode.
TEST(AlignmentCasesTest, SplitDegreeFourVertexCostsTheBridge) {
  const WeightedTree pattern =
      MakeTree({{0, 1, 1.0}, {0, 2, 0.8}, {0, 3, 0.6}, {0, 4, 0.4}}, 0);
  const WeightedTree data = MakeTree(
      {{10, 1, 1.0}, {10, 2, 0.8}, {10, 11, 0.1}, {11, 3, 0.6}, {11, 4, 0.4}},
      10);
  ExpectAllModes(pattern, data, kAbs, 0.1);
  ExpectAllModes(pattern, data, kSquared, 0.1 * 0.1);
}

// Two junctions regrouped. Pattern: bridge 0-1 (0.1), 0 with leaves 2
// (1.0) and 3 (0.6), 1 with leaves 4 (0.8) and 5 (0.4); root 0. Data:
// bridge 10-11 (0.1), 10 with leaves 12 (1.0) and 14 (0.8), 11 with leaves
// 13 (0.6) and 15 (0.4); root 10. The leaves are grouped {1.0, 0.6},
// {0.8, 0.4} in the pattern and {1.0, 0.8}, {0.6, 0.4} in the data.
// - No pattern deletion: P' has six vertices and an inner edge, so S' needs
//   all six data vertices and no deletion (deleting and merging only lose
//   vertices): S' = D. Best pairing 0-10, 1-11: bridges 0, leaves
//   |1 - 1| + |0.6 - 0.8| + |0.8 - 0.6| + |0.4 - 0.4| = 0.4 (squared 0.08);
//   0-11, 1-10 is worse (0.4 + 0.2 + 0.2 + 0.4).
// - Delete the pattern bridge only (0.1, sq 0.01): P' is a star with four
//   leaves, so (degree argument of SplitDegreeFourVertexCostsTheBridge) XS
//   holds the data bridge (0.1, sq 0.01); the leaves then match exactly.
//   Total 0.2 (squared 0.02). Here both blobs absorb two vertices and the
//   children of pattern vertex 0 go to both data vertices 10 and 11.
// - Deleting a leaf edge costs at least 0.4 (squared 0.16).
// So 0.2 (abs) and 0.02 (squared), in every mode (no step used the roots).
TEST(AlignmentCasesTest, RegroupedJunctionsCostBothBridges) {
  const WeightedTree pattern = MakeTree(
      {{0, 1, 0.1}, {0, 2, 1.0}, {0, 3, 0.6}, {1, 4, 0.8}, {1, 5, 0.4}}, 0);
  const WeightedTree data = MakeTree({{10, 11, 0.1},
                                      {10, 12, 1.0},
                                      {10, 14, 0.8},
                                      {11, 13, 0.6},
                                      {11, 15, 0.4}},
                                     10);
  ExpectAllModes(pattern, data, kAbs, 0.2);
  ExpectAllModes(pattern, data, kSquared, 0.02);
}

// A one-vertex data tree: S and S' are that vertex, so P' must be a single
// vertex, and P / XP is a single vertex only when XP holds every edge
// (merging never removes the last edge). The cost is the total deletion
// cost of the body: abs 0.15 + 2 * 0.45 + 0.28 + 2 * 0.55 = 2.43, squared
// 0.0225 + 2 * 0.2025 + 0.0784 + 2 * 0.3025 = 1.1109.
TEST(AlignmentCasesTest, OneVertexDataCostsTotalDeletion) {
  const WeightedTree data = MakeTree({}, 77);
  ExpectAllModes(Body(), data, kAbs, 2.43);
  ExpectAllModes(Body(), data, kSquared, 1.1109);
  EXPECT_NEAR(TotalDeletionCost(Body(), kAbs), 2.43, 1e-12);
  EXPECT_NEAR(TotalDeletionCost(Body(), kSquared), 1.1109, 1e-12);
}

// Four modes, four values. Pattern: path 1 -0.5- 0 -1- 2, root 0 (degree 2,
// never merged). Data: path 10 -1.5- 11 -2- 12 -2- 13, root 12.
//
// Pattern kernels: rooted at 0: V(0.5, 1)@0; at 1 or 2 (0 merged): E(1.5)@0;
// any root: E(1)@g(0.5,0), E(0.5)@g(1,0), point@(g(0.5,0) + g(1,0)).
// Data kernels without deletion (cuts only), by root:
//   12: V(2, 2), V(3.5, 2), E(2), E(3.5), point
//   11: V(1.5, 2), V(1.5, 4), E(1.5), E(2), E(4), point
//   10: E(1.5), E(3.5), E(5.5), point;   13: E(2), E(4), E(5.5), point.
// Every data edge weighs at least 1.5, so a data deletion costs at least
// 1.5 (abs) or 2.25 (squared), more than every value below: none is used.
//
// abs:
//   rooted (roots 0, 12): V(0.5,1) to V(2,2): 1.5 + 1 = 2.5 (V(3.5,2): 4);
//     E(1)@0.5 to E(2): 0.5 + 1 = 1.5; E(0.5)@1 to E(2): 2.5; point 1.5.
//     -> 1.5
//   rooted-unrooted (root 0, any data root): adds E(1)@0.5 to E(1.5):
//     0.5 + 0.5 = 1; V(0.5,1) to V(1.5,2): 1 + 1 = 2. -> 1
//   unrooted-rooted (any pattern root, data root 12): adds E(1.5)@0 to
//     E(2): 0.5. -> 0.5
//   unrooted: E(1.5)@0 to E(1.5) (data 10-11). -> 0
// squared (deletions: E(1)@0.25, E(0.5)@1, point@1.25):
//   rooted: V to V(2,2): 2.25 + 1 = 3.25; E(1)@0.25 to E(2): 0.25 + 1 =
//     1.25; E(0.5)@1 to E(2): 3.25; point 1.25. -> 1.25
//   rooted-unrooted: E(1)@0.25 to E(1.5): 0.25 + 0.25 = 0.5; V to
//     V(1.5,2): 1 + 1 = 2. -> 0.5
//   unrooted-rooted: E(1.5)@0 to E(2): 0.25. -> 0.25
//   unrooted: 0.
TEST(AlignmentCasesTest, FourModesGiveFourValues) {
  const WeightedTree pattern = MakeTree({{1, 0, 0.5}, {0, 2, 1.0}}, 0);
  const WeightedTree data =
      MakeTree({{10, 11, 1.5}, {11, 12, 2.0}, {12, 13, 2.0}}, 12);
  ExpectModes(pattern, data, kAbs, {1.5, 1.0, 0.5, 0.0});
  ExpectModes(pattern, data, kSquared, {1.25, 0.5, 0.25, 0.0});
}

// Squared cost, deleting inside a chain. Pattern: path 0 -1- 1 -0.25- 2 -1-
// 3, root 0 (an end); data: one edge 5 -1.75- 6, root 5.
// Data kernels: E(1.75) or point (S = {5}, or XS = {5-6} at cost 1.75^2).
// P' is E(kept weight) for every XP but the full one (the point, 2.0625).
// Squared: keep all: (2.25 - 1.75)^2 = 0.25; delete the middle 0.25:
//   0.0625 + (2 - 1.75)^2 = 0.125; deleting a 1 costs >= 1.
//   -> 0.125, strictly better than keeping the chain.
// abs: keep all 0.5; delete the middle 0.25 + 0.25 = 0.5; a 1: >= 1.5.
//   -> 0.5.
// Another rooting cannot help: rooted inside the pattern path, the root
// (never merged) has two kept sides, which no data kernel has, unless an
// end edge is deleted (>= 1); the data is symmetric. Same in every mode.
TEST(AlignmentCasesTest, SquaredDeletingTheMiddleEdgeBeatsKeepingIt) {
  const WeightedTree pattern =
      MakeTree({{0, 1, 1.0}, {1, 2, 0.25}, {2, 3, 1.0}}, 0);
  const WeightedTree data = MakeTree({{5, 6, 1.75}}, 5);
  ExpectAllModes(pattern, data, kSquared, 0.125);
  ExpectAllModes(pattern, data, kAbs, 0.5);
}

// Deletions are charged per original edge. As above with the middle 0.25
// made of two edges 0.125 + 0.125: path 0 -1- 1 -0.125- 2 -0.125- 3 -1- 4.
// Squared: keep all 0.25; delete one 0.125: 0.015625 + (2.125 - 1.75)^2 =
//   0.15625; delete both: 2 * 0.015625 + (2 - 1.75)^2 = 0.09375; deleting
//   a 1 costs >= 1. -> 0.09375. (Charging the merged pair as one edge,
//   g(0.25, 0) = 0.0625, would give 0.125 instead.)
// abs: every choice of middle edges gives 0.5. -> 0.5.
TEST(AlignmentCasesTest, SquaredDeletionsAreChargedPerOriginalEdge) {
  const WeightedTree pattern =
      MakeTree({{0, 1, 1.0}, {1, 2, 0.125}, {2, 3, 0.125}, {3, 4, 1.0}}, 0);
  const WeightedTree data = MakeTree({{5, 6, 1.75}}, 5);
  ExpectAllModes(pattern, data, kSquared, 0.09375);
  ExpectAllModes(pattern, data, kAbs, 0.5);
}

// A degree-2 pattern root is never merged. Pattern: path 1 -1- 0 -1- 2,
// root 0; data: one edge 5 -2- 6, root 5.
// rooted: P' is V(1, 1)@0, E(1)@g(1,0) or point@2g(1,0); S' is E(2), or
//   the point (free by the cut S = {5}). V matches nothing; E(1) to E(2):
//   1 + 1 = 2 (both costs); point: 2 (both costs); a data deletion costs
//   g(0, 2) >= 2. -> 2. (Merging the root would give E(2) to E(2): 0.)
// rooted-unrooted: data root 6 is symmetric to 5. -> 2.
// unrooted-rooted, unrooted: pattern root 1 has one child 0, which is
//   merged: E(2) to E(2). -> 0.
TEST(AlignmentCasesTest, DegreeTwoPatternRootIsNeverMerged) {
  const WeightedTree pattern = MakeTree({{1, 0, 1.0}, {0, 2, 1.0}}, 0);
  const WeightedTree data = MakeTree({{5, 6, 2.0}}, 5);
  for (const CostFunction cost : {kAbs, kSquared}) {
    ExpectModes(pattern, data, cost, {2.0, 2.0, 0.0, 0.0});
  }
}

// A degree-2 data root is never merged either. Pattern: one edge 0 -2- 1,
// root 0; data: path 5 -1- 6 -1- 7, root 6.
// rooted: S' at 6 is V(1, 1), E(1) (cut one side) or the point; P' is
//   E(2) or point@g(2,0). E(2) to E(1): g(2, 1) = 1 (both costs); point:
//   2 (abs), 4 (squared); deleting 6-7 (cost 1) gives E(1) again, worse.
//   -> 1. (Merging 6 would give E(2) to E(2): 0.)
// unrooted-rooted: the pattern roots 0 and 1 give the same E(2). -> 1.
// rooted-unrooted, unrooted: data root 5, 6 merged: E(2). -> 0.
TEST(AlignmentCasesTest, DegreeTwoDataRootIsNeverMerged) {
  const WeightedTree pattern = MakeTree({{0, 1, 2.0}}, 0);
  const WeightedTree data = MakeTree({{5, 6, 1.0}, {6, 7, 1.0}}, 6);
  for (const CostFunction cost : {kAbs, kSquared}) {
    ExpectModes(pattern, data, cost, {1.0, 0.0, 1.0, 0.0});
  }
}

// The spec: "A rooted mode needs a root in the tree's file; a file without
// one is an error, not a guess."
TEST(AlignmentCasesTest, RootedModeWithoutRootThrows) {
  const std::string no_root_json =
      R"({"schema_version": 1,
          "vertices": [{"id": 0}, {"id": 1}, {"id": 2}],
          "edges": [{"u": 0, "v": 1, "weight": 0.5},
                    {"u": 1, "v": 2, "weight": 0.25}]})";
  const WeightedTree unrooted = ParseTreeJson(no_root_json, "no_root.json");
  ASSERT_FALSE(unrooted.Root().has_value());
  const WeightedTree rooted = WithRoot(unrooted, 1);

  for (const AlignmentMode mode : kModes) {
    SCOPED_TRACE("mode " + ModeName(mode));
    AlignmentOptions options;
    options.mode = mode;
    // Pattern side.
    if (PatternIsRooted(mode)) {
      EXPECT_THROW(Aligner(unrooted, options), std::invalid_argument);
      EXPECT_THROW(ReferenceDistance(unrooted, rooted, mode, options.cost),
                   std::invalid_argument);
    } else {
      EXPECT_NO_THROW(Aligner(unrooted, options).Distance(rooted));
    }
    // Data side; the message names the data tree's source.
    Aligner aligner(rooted, options);
    if (DataIsRooted(mode)) {
      try {
        aligner.Align(unrooted, "frame_17.json");
        ADD_FAILURE() << "no exception for a data tree without root";
      } catch (const std::invalid_argument& error) {
        EXPECT_NE(std::string(error.what()).find("frame_17.json"),
                  std::string::npos)
            << error.what();
      }
      EXPECT_THROW(aligner.Distance(unrooted), std::invalid_argument);
      EXPECT_THROW(ReferenceDistance(rooted, unrooted, mode, options.cost),
                   std::invalid_argument);
    } else {
      EXPECT_NO_THROW(aligner.Align(unrooted));
      EXPECT_NO_THROW(ReferenceDistance(rooted, unrooted, mode, options.cost));
    }
  }
  // Only the unrooted mode aligns two trees without roots.
  AlignmentOptions options;
  options.mode = kUnrooted;
  EXPECT_NEAR(Aligner(unrooted, options).Distance(unrooted), 0.0, 1e-12);
}

}  // namespace
}  // namespace poseinit

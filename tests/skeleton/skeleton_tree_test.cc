// Copyright poseinit authors. SkeletonToTrees on hand-made skeleton graphs.
#include "poseinit/skeleton/skeleton_tree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace poseinit {
namespace {

/// A skeleton graph built point by point, every radius `radius`.
struct GraphBuilder {
  CurveSkeleton skeleton;
  double radius = 0.01;
  int Add(double x, double y, double z = 0) {
    skeleton.positions.emplace_back(x, y, z);
    skeleton.radius.push_back(radius);
    skeleton.mesh_vertices.emplace_back();
    return static_cast<int>(skeleton.positions.size()) - 1;
  }
  void Connect(int a, int b) { skeleton.edges.push_back({a, b}); }
  /// A chain of `steps` edges from vertex `from` to the point (x, y).
  int Chain(int from, double x, double y, int steps) {
    const Eigen::Vector3d start = skeleton.positions[from];
    int previous = from;
    for (int s = 1; s <= steps; ++s) {
      const double t = static_cast<double>(s) / steps;
      const int v = Add(start.x() + t * (x - start.x()), start.y() + t * (y - start.y()));
      Connect(previous, v);
      previous = v;
    }
    return previous;
  }
};

int CountLabel(const WeightedTree& tree, const std::string& label) {
  int count = 0;
  for (const TreeVertex& vertex : tree.Vertices()) count += vertex.label == label;
  return count;
}

TEST(SkeletonTreeTest, ChainCollapsesToOneEdgeWithItsLength) {
  GraphBuilder graph;
  const std::vector<Eigen::Vector3d> points = {
      {0, 0, 0}, {1, 0, 0}, {1, 2, 0}, {1, 2, 2}, {4, 6, 2}};
  for (const auto& p : points) graph.Add(p.x(), p.y(), p.z());
  for (int i = 0; i + 1 < 5; ++i) graph.Connect(i, i + 1);
  const auto trees = SkeletonToTrees(graph.skeleton);
  ASSERT_EQ(trees.size(), 1u);
  const SkeletonTree& result = trees[0];
  EXPECT_TRUE(result.tree.Check());
  ASSERT_EQ(result.tree.NumVertices(), 2);
  ASSERT_EQ(result.tree.NumEdges(), 1);
  EXPECT_NEAR(result.tree.Edge(0).weight, 1 + 2 + 2 + 5, 1e-12);
  EXPECT_EQ(CountLabel(result.tree, "leaf"), 2);
  ASSERT_EQ(result.polylines.size(), 1u);
  EXPECT_EQ(result.polylines[0].size(), 5u);
  EXPECT_EQ(result.num_loops_broken, 0);
  ASSERT_TRUE(result.tree.Vertex(0).position.has_value());
}

TEST(SkeletonTreeTest, StarGivesJunctionAndArmLengths) {
  GraphBuilder graph;
  const int centre = graph.Add(0, 0);
  graph.Chain(centre, 1, 0, 4);
  graph.Chain(centre, 0, 2, 5);
  graph.Chain(centre, -3, 0, 6);
  const auto trees = SkeletonToTrees(graph.skeleton);
  ASSERT_EQ(trees.size(), 1u);
  const WeightedTree& tree = trees[0].tree;
  EXPECT_TRUE(tree.Check());
  EXPECT_EQ(tree.NumVertices(), 4);
  EXPECT_EQ(CountLabel(tree, "leaf"), 3);
  EXPECT_EQ(CountLabel(tree, "junction"), 1);
  std::vector<double> weights;
  for (const TreeEdge& edge : tree.Edges()) weights.push_back(edge.weight);
  std::sort(weights.begin(), weights.end());
  EXPECT_NEAR(weights[0], 1, 1e-12);
  EXPECT_NEAR(weights[1], 2, 1e-12);
  EXPECT_NEAR(weights[2], 3, 1e-12);
}

TEST(SkeletonTreeTest, ShortSpurIsPrunedOnlyWhenAsked) {
  GraphBuilder graph;
  graph.radius = 0.1;
  const int centre = graph.Add(0, 0);
  graph.Chain(centre, 1, 0, 4);
  graph.Chain(centre, -1, 0, 4);
  graph.radius = 0.03;
  // A bump: 0.05 long, its end's ball (0.05 + 0.03) inside the junction's.
  graph.Chain(centre, 0, 0.05, 2);
  const auto pruned = SkeletonToTrees(graph.skeleton);
  ASSERT_EQ(pruned.size(), 1u);
  EXPECT_EQ(pruned[0].tree.NumVertices(), 2);
  EXPECT_NEAR(pruned[0].tree.Edge(0).weight, 2, 1e-12);
  SkeletonTreeOptions options;
  options.spur_radius_factor = 0;
  const auto kept = SkeletonToTrees(graph.skeleton, options);
  EXPECT_EQ(kept[0].tree.NumVertices(), 4);
}

TEST(SkeletonTreeTest, HeadOnBroadShouldersIsKept) {
  // Shoulders of local radius 0.2 and a head chain 0.16 long (shorter than
  // that radius) ending in a ball of radius 0.1: the head reaches 0.26 from
  // the junction, beyond the shoulders' ball, and is a limb.
  GraphBuilder graph;
  graph.radius = 0.2;
  const int shoulders = graph.Add(0, 1.3);
  graph.radius = 0.05;
  graph.Chain(shoulders, 0.7, 1.3, 7);
  graph.Chain(shoulders, -0.7, 1.3, 7);
  graph.Chain(shoulders, 0, 0.5, 8);
  graph.radius = 0.1;
  graph.Chain(shoulders, 0, 1.46, 4);
  const auto trees = SkeletonToTrees(graph.skeleton);
  ASSERT_EQ(trees.size(), 1u);
  EXPECT_EQ(CountLabel(trees[0].tree, "leaf"), 4);
  // The same chain ending in a ball of 0.03 is a bump and goes.
  for (int v = static_cast<int>(graph.skeleton.radius.size()) - 4;
       v < static_cast<int>(graph.skeleton.radius.size()); ++v) {
    graph.skeleton.radius[v] = 0.03;
  }
  EXPECT_EQ(CountLabel(SkeletonToTrees(graph.skeleton)[0].tree, "leaf"), 3);
}

TEST(SkeletonTreeTest, StubAtAJunctionIsPruned) {
  // A stub 0.02 long (under a quarter of the junction's 0.1) whose end
  // ball (0.2) reaches beyond the junction's: pruned all the same.
  GraphBuilder graph;
  graph.radius = 0.1;
  const int centre = graph.Add(0, 0);
  graph.Chain(centre, 1, 0, 4);
  graph.Chain(centre, -1, 0, 4);
  graph.radius = 0.2;
  graph.Chain(centre, 0, 0.02, 1);
  EXPECT_EQ(SkeletonToTrees(graph.skeleton)[0].tree.NumVertices(), 2);
  // 0.03 long: no stub; its ball reaches 0.23, a limb.
  graph.skeleton.positions.back().y() = 0.03;
  EXPECT_EQ(SkeletonToTrees(graph.skeleton)[0].tree.NumVertices(), 4);
}

TEST(SkeletonTreeTest, PruningKeepsTwoChainsAtAJunction) {
  GraphBuilder graph;
  graph.radius = 1.0;
  const int centre = graph.Add(0, 0);
  graph.radius = 0.05;
  graph.Chain(centre, 0.1, 0, 2);
  graph.Chain(centre, -0.2, 0, 2);
  graph.Chain(centre, 0, 0.3, 2);
  const auto trees = SkeletonToTrees(graph.skeleton);
  EXPECT_EQ(trees[0].tree.NumVertices(), 2);
  EXPECT_EQ(CountLabel(trees[0].tree, "leaf"), 2);
}

TEST(SkeletonTreeTest, JunctionsJoinedByAShortChainMerge) {
  GraphBuilder graph;
  graph.radius = 0.1;
  const int a = graph.Add(0, 0);
  const int b = graph.Chain(a, 0.04, 0, 2);
  graph.Chain(a, -1, 1, 5);
  graph.Chain(a, -1, -1, 5);
  graph.Chain(b, 1, 1, 5);
  graph.Chain(b, 1, -1, 5);
  const auto merged = SkeletonToTrees(graph.skeleton);
  EXPECT_TRUE(merged[0].tree.Check());
  EXPECT_EQ(merged[0].tree.NumVertices(), 5);
  EXPECT_EQ(CountLabel(merged[0].tree, "junction"), 1);
  const int junction = merged[0].tree.IndexOfLabel("junction");
  EXPECT_NEAR((*merged[0].tree.Vertex(junction).position)[0], 0.02, 1e-12);
  SkeletonTreeOptions options;
  options.merge_radius_factor = 0;
  const auto split = SkeletonToTrees(graph.skeleton, options);
  EXPECT_EQ(split[0].tree.NumVertices(), 6);
  EXPECT_EQ(CountLabel(split[0].tree, "junction"), 2);
}

TEST(SkeletonTreeTest, LoopGivesCandidateTreesThatAreAllTrees) {
  // A ring (arm touching the body) with a head and two legs.
  GraphBuilder graph;
  const int top = graph.Add(0, 1);
  const int bottom = graph.Chain(top, 0, 0, 5);  // trunk
  const int side = graph.Chain(top, 1, 0.5, 4);  // arm down to the hip
  graph.Connect(graph.Chain(side, 0.1, 0.1, 3), bottom);
  graph.Chain(top, 0, 1.3, 3);  // head
  graph.Chain(bottom, -0.2, -1, 4);
  graph.Chain(bottom, 0.2, -1, 4);
  const auto trees = SkeletonToTrees(graph.skeleton);
  ASSERT_GE(trees.size(), 2u);
  for (const SkeletonTree& candidate : trees) {
    std::string why;
    EXPECT_TRUE(candidate.tree.Check(&why)) << why;
    EXPECT_EQ(candidate.num_loops_broken, 1);
    EXPECT_EQ(candidate.cuts.size(), 1u);
    EXPECT_EQ(candidate.polylines.size(), static_cast<size_t>(candidate.tree.NumEdges()));
  }
  // Some candidate detaches the arm at the hip: a tree with 4 leaves
  // whose total length is the skeleton's minus one small step.
  bool found = false;
  for (const SkeletonTree& candidate : trees) {
    found |= CountLabel(candidate.tree, "leaf") == 4;
  }
  EXPECT_TRUE(found);
}

TEST(SkeletonTreeTest, DetachedChainEndsWhereItLeavesTheJunctionsBall) {
  // A trunk 0.15 thick from the shoulders (0, 1) to the hips (0, 0); an arm
  // from the shoulders out to (1, 0.5) and back to the hips in steps of
  // about 0.05, the last ones inside the hips' ball. Detached at the hips,
  // the arm's leaf is its first point more than 0.15 from them, and the cut
  // is recorded there.
  GraphBuilder graph;
  graph.radius = 0.15;
  const int shoulders = graph.Add(0, 1);
  const int hips = graph.Chain(shoulders, 0, 0, 10);
  graph.radius = 0.01;
  const int elbow = graph.Chain(shoulders, 1, 0.5, 10);
  const Eigen::Vector3d from = graph.skeleton.positions[elbow];
  const int steps = 22;
  int previous = elbow;
  for (int s = 1; s < steps; ++s) {
    const Eigen::Vector3d p = from * (1.0 - static_cast<double>(s) / steps);
    const int v = graph.Add(p.x(), p.y());
    graph.Connect(previous, v);
    previous = v;
  }
  graph.Connect(previous, hips);
  graph.Chain(shoulders, 0, 1.3, 3);  // head
  graph.Chain(hips, -0.2, -1, 4);
  graph.Chain(hips, 0.2, -1, 4);
  // The arm's first point (walking from the hips) outside their ball.
  Eigen::Vector3d outside = from;
  for (int s = steps - 1; s >= 1; --s) {
    const Eigen::Vector3d p = from * (1.0 - static_cast<double>(s) / steps);
    if (p.norm() > 0.15) {
      outside = p;
      break;
    }
  }
  ASSERT_GT(outside.norm(), 0.15);
  ASSERT_LT(outside.norm(), 0.25);
  bool found = false;
  for (const SkeletonTree& candidate : SkeletonToTrees(graph.skeleton)) {
    ASSERT_EQ(candidate.cuts.size(), 1u);
    for (const TreeVertex& vertex : candidate.tree.Vertices()) {
      const Eigen::Vector3d p((*vertex.position)[0], (*vertex.position)[1], (*vertex.position)[2]);
      if (vertex.label != "leaf") continue;
      // No candidate leaves a leaf inside the hips' ball.
      EXPECT_GT(p.norm(), 0.15) << p.transpose();
      if ((p - outside).norm() < 1e-9) {
        found = true;
        EXPECT_TRUE(candidate.cuts[0].isApprox(outside));
      }
    }
  }
  EXPECT_TRUE(found);
}

TEST(SkeletonTreeTest, ChainWhollyInsideTheBallIsDetachedAtItsEndEdge) {
  // A small loop beside a junction 0.5 thick, (0, 0) -> (0.1, 0.1) ->
  // (0.2, 0) in steps of 0.05 * sqrt(2), then straight back (0.2): all its
  // points are inside the ball, so detaching it at either end removes only
  // that end's edge, and the cut is recorded at the new leaf.
  GraphBuilder graph;
  graph.radius = 0.5;
  const int centre = graph.Add(0, 0);
  graph.radius = 0.01;
  const int a = graph.Chain(centre, 0.1, 0.1, 2);
  graph.Connect(graph.Chain(a, 0.2, 0, 2), centre);
  graph.Chain(centre, 0, 1, 5);
  graph.Chain(centre, -1, -1, 5);
  graph.Chain(centre, 1, -1, 5);
  SkeletonTreeOptions options;
  options.spur_radius_factor = 0;
  options.merge_radius_factor = 0;
  const double step = 0.05 * std::sqrt(2.0);
  const double total = 1 + 2 * std::sqrt(2.0) + 4 * step + 0.2;
  int detached = 0;
  for (const SkeletonTree& candidate : SkeletonToTrees(graph.skeleton, options)) {
    std::string why;
    EXPECT_TRUE(candidate.tree.Check(&why)) << why;
    ASSERT_EQ(candidate.cuts.size(), 1u);
    bool leaf_at_cut = false;
    for (const TreeVertex& vertex : candidate.tree.Vertices()) {
      const Eigen::Vector3d p((*vertex.position)[0], (*vertex.position)[1], (*vertex.position)[2]);
      leaf_at_cut |= vertex.label == "leaf" && (p - candidate.cuts[0]).norm() < 1e-9;
    }
    if (!leaf_at_cut) continue;  // a cut inside the chain: recorded mid-gap
    ++detached;
    const double removed = total - candidate.tree.TotalWeight();
    EXPECT_TRUE(std::abs(removed - step) < 1e-9 || std::abs(removed - 0.2) < 1e-9) << removed;
  }
  EXPECT_EQ(detached, 2);
}

TEST(SkeletonTreeTest, HandAgainstTheHeadIsOpenedAroundTheHead) {
  // Shoulders at (0, 1); the neck rises to a wide head centred at
  // (0, 1.3), radius 0.1; the skeleton carries on from the head's centre
  // into the hand (0.3 along +X) and down the arm back to the shoulders.
  GraphBuilder graph;
  const int shoulders = graph.Add(0, 1);
  const int neck_top = graph.Chain(shoulders, 0, 1.25, 5);
  graph.radius = 0.1;
  const int head = graph.Chain(neck_top, 0, 1.3, 1);
  graph.radius = 0.01;
  const int hand = graph.Chain(head, 0.3, 1.3, 6);  // 0.05 apart
  graph.Connect(graph.Chain(hand, 0.3, 1.05, 5), shoulders);
  const int crotch = graph.Chain(shoulders, 0, 0.5, 5);
  graph.Chain(crotch, -0.2, 0, 5);
  graph.Chain(crotch, 0.2, 0, 5);
  graph.Chain(shoulders, -0.5, 1, 5);  // the other arm
  SkeletonTreeOptions options;
  options.spur_radius_factor = 0;  // nothing to prune here
  const auto trees = SkeletonToTrees(graph.skeleton, options);
  // One candidate keeps a leaf at the head's centre and one at the first
  // point more than 1.25 radii (0.125) from it: (0.15, 1.3).
  bool found = false;
  for (const SkeletonTree& candidate : trees) {
    EXPECT_TRUE(candidate.tree.Check());
    bool at_head = false;
    bool beyond = false;
    for (const TreeVertex& vertex : candidate.tree.Vertices()) {
      if (vertex.label != "leaf") continue;
      const Eigen::Vector3d p((*vertex.position)[0], (*vertex.position)[1], (*vertex.position)[2]);
      at_head |= (p - Eigen::Vector3d(0, 1.3, 0)).norm() < 1e-9;
      beyond |= (p - Eigen::Vector3d(0.15, 1.3, 0)).norm() < 1e-9;
    }
    if (at_head && beyond) {
      found = true;
      EXPECT_EQ(CountLabel(candidate.tree, "leaf"), 5);  // head, 2 hands, 2 feet
      ASSERT_EQ(candidate.cuts.size(), 1u);
      EXPECT_TRUE(candidate.cuts[0].isApprox(Eigen::Vector3d(0.075, 1.3, 0)));
    }
  }
  EXPECT_TRUE(found);
}

TEST(SkeletonTreeTest, IndependentLoopsMultiplyAndRespectTheCap) {
  GraphBuilder graph;
  const int a = graph.Add(0, 0);
  const int b = graph.Chain(a, 1, 0, 3);
  const int c = graph.Chain(b, 2, 0, 3);
  // Second paths a-b and b-c, through a point above: two independent loops.
  const int above_ab = graph.Chain(a, 0.5, 0.5, 2);
  graph.Connect(above_ab, b);
  const int above_bc = graph.Chain(b, 1.5, 0.5, 2);
  graph.Connect(above_bc, c);
  graph.Chain(a, -1, 0, 3);
  graph.Chain(c, 3, 0, 3);
  const auto all = SkeletonToTrees(graph.skeleton);
  ASSERT_GT(all.size(), 4u);
  for (const SkeletonTree& candidate : all) {
    EXPECT_TRUE(candidate.tree.Check());
    EXPECT_EQ(candidate.num_loops_broken, 2);
  }
  SkeletonTreeOptions options;
  options.max_candidates = 3;
  EXPECT_EQ(SkeletonToTrees(graph.skeleton, options).size(), 3u);
}

TEST(SkeletonTreeTest, PureRingBecomesAChain) {
  GraphBuilder graph;
  const int n = 12;
  for (int i = 0; i < n; ++i) graph.Add(std::cos(2 * M_PI * i / n), std::sin(2 * M_PI * i / n));
  for (int i = 0; i < n; ++i) graph.Connect(i, (i + 1) % n);
  const auto trees = SkeletonToTrees(graph.skeleton);
  ASSERT_FALSE(trees.empty());
  for (const SkeletonTree& candidate : trees) {
    EXPECT_TRUE(candidate.tree.Check());
    EXPECT_EQ(candidate.tree.NumVertices(), 2);
  }
}

TEST(SkeletonTreeTest, SingleVertexIsIsolated) {
  GraphBuilder graph;
  graph.Add(0, 0);
  const auto trees = SkeletonToTrees(graph.skeleton);
  ASSERT_EQ(trees.size(), 1u);
  EXPECT_EQ(trees[0].tree.NumVertices(), 1);
  EXPECT_EQ(trees[0].tree.Vertex(0).label, "isolated");
}

TEST(SkeletonTreeTest, MalformedSkeletonThrowsNamingTheElement) {
  GraphBuilder graph;
  graph.Add(0, 0);
  graph.Add(1, 0);
  graph.Add(2, 0);
  graph.Connect(0, 1);
  try {
    SkeletonToTrees(graph.skeleton);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not connected"), std::string::npos) << e.what();
  }
  graph.Connect(1, 5);
  try {
    SkeletonToTrees(graph.skeleton);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("edge 1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SkeletonToTrees(CurveSkeleton()), std::invalid_argument);
  SkeletonTreeOptions options;
  options.max_candidates = 0;
  EXPECT_THROW(SkeletonToTrees(graph.skeleton, options), std::invalid_argument);
}

/// A star: a junction at the origin with chains of 4 edges to (0, 2), (-2, 0)
/// and (2, 0), and one to (0, -3).
SkeletonTree Star() {
  GraphBuilder graph;
  const int centre = graph.Add(0, 0);
  graph.Chain(centre, 0, 2, 4);
  graph.Chain(centre, -2, 0, 4);
  graph.Chain(centre, 2, 0, 4);
  graph.Chain(centre, 0, -3, 4);
  const auto trees = SkeletonToTrees(graph.skeleton);
  EXPECT_EQ(trees.size(), 1u);
  return trees.front();
}

/// The id of the vertex at `p` (within 1e-9), or -1.
int VertexAt(const WeightedTree& tree, const Eigen::Vector3d& p) {
  for (const TreeVertex& v : tree.Vertices()) {
    if (v.position && (Eigen::Vector3d((*v.position)[0], (*v.position)[1], (*v.position)[2]) - p)
                              .norm() < 1e-9) {
      return v.id;
    }
  }
  return -1;
}

TEST(SkeletonTreeTest, ALeafInsideAChainSplitsItAtTheNearestPoint) {
  const SkeletonTree star = Star();
  // At the point (1, 0) of the right arm, after its second of four edges.
  const SkeletonTree grown = WithLeafAt(star, {1, 0, 0}, 0.3, {1, 1, 0}, 0.0);
  std::string why;
  ASSERT_TRUE(grown.tree.Check(&why)) << why;
  EXPECT_EQ(grown.tree.NumVertices(), star.tree.NumVertices() + 2);
  EXPECT_EQ(grown.tree.NumEdges(), star.tree.NumEdges() + 2);
  ASSERT_EQ(grown.polylines.size(), static_cast<size_t>(grown.tree.NumEdges()));
  ASSERT_EQ(grown.radius.size(), static_cast<size_t>(grown.tree.NumVertices()));
  EXPECT_EQ(CountLabel(grown.tree, "leaf"), 5);
  EXPECT_EQ(CountLabel(grown.tree, "junction"), 2);
  const int junction = VertexAt(grown.tree, {1, 0, 0});
  const int leaf = VertexAt(grown.tree, {1, 1, 0});
  const int arm_end = VertexAt(grown.tree, {2, 0, 0});
  const int centre = VertexAt(grown.tree, {0, 0, 0});
  ASSERT_GE(junction, 0);
  ASSERT_GE(leaf, 0);
  ASSERT_GE(arm_end, 0);
  ASSERT_GE(centre, 0);
  EXPECT_EQ(grown.tree.Vertex(grown.tree.IndexOf(junction)).label, "junction");
  EXPECT_EQ(grown.tree.Vertex(grown.tree.IndexOf(leaf)).label, "leaf");
  EXPECT_DOUBLE_EQ(grown.radius[grown.tree.IndexOf(junction)], 0.3);
  EXPECT_DOUBLE_EQ(grown.radius[grown.tree.IndexOf(leaf)], 0.0);
  // The arm is split into two edges of length 1 with their polylines; the
  // new edge is straight, of length 1.
  for (const auto& [u, v, length] : {std::tuple{centre, junction, 1.0},
                                     std::tuple{junction, arm_end, 1.0},
                                     std::tuple{junction, leaf, 1.0}}) {
    const int e = grown.tree.EdgeIndex(u, v);
    ASSERT_GE(e, 0) << u << "-" << v;
    EXPECT_NEAR(grown.tree.Edge(e).weight, length, 1e-12);
    double along = 0;
    const auto& polyline = grown.polylines[e];
    for (size_t k = 1; k < polyline.size(); ++k) along += (polyline[k] - polyline[k - 1]).norm();
    EXPECT_NEAR(along, length, 1e-12);
  }
  // The original tree's other edges and the total length are kept, plus 1.
  EXPECT_NEAR(grown.tree.TotalWeight(), star.tree.TotalWeight() + 1.0, 1e-12);
  EXPECT_EQ(grown.added_leaves, std::vector<int>{leaf});
  // Off the tree (nearest to (1.05, 0.2): the same point), the junction's
  // radius is the arm's ends' (0.01 each in Star), not the one given.
  const SkeletonTree off = WithLeafAt(star, {1.05, 0.2, 0}, 0.3, {1, 1, 0}, 0.0);
  ASSERT_TRUE(off.tree.Check());
  const int off_junction = VertexAt(off.tree, {1, 0, 0});
  ASSERT_GE(off_junction, 0);
  EXPECT_NEAR(off.radius[off.tree.IndexOf(off_junction)], 0.01, 1e-12);
  // Adding twice appends both ids.
  const SkeletonTree twice = WithLeafAt(grown, {0, 1, 0}, 0.3, {0.5, 1.5, 0}, 0.0);
  ASSERT_TRUE(twice.tree.Check());
  ASSERT_EQ(twice.added_leaves.size(), 2u);
  EXPECT_EQ(twice.added_leaves[0], leaf);
  EXPECT_EQ(twice.tree.Vertex(twice.tree.IndexOf(twice.added_leaves[1])).label, "leaf");
}

TEST(SkeletonTreeTest, ALeafAtAJunctionJoinsItAndALeafStaysALeaf) {
  const SkeletonTree star = Star();
  // At the junction: one more arm.
  const SkeletonTree at_junction = WithLeafAt(star, {0.1, 0.1, 0}, 0.3, {0, 0, 1}, 0.0);
  ASSERT_TRUE(at_junction.tree.Check());
  EXPECT_EQ(at_junction.tree.NumVertices(), star.tree.NumVertices() + 1);
  EXPECT_EQ(CountLabel(at_junction.tree, "leaf"), 5);
  const int leaf = VertexAt(at_junction.tree, {0, 0, 1});
  ASSERT_GE(leaf, 0);
  EXPECT_GE(at_junction.tree.EdgeIndex(VertexAt(at_junction.tree, {0, 0, 0}), leaf), 0);
  EXPECT_EQ(at_junction.added_leaves, std::vector<int>{leaf});
  // Nearest to the top arm's end (0, 2): that leaf stays, and the new one
  // branches off its edge at the next point in, (0, 1.5).
  const SkeletonTree beside = WithLeafAt(star, {0, 2.2, 0}, 0.3, {0.5, 2, 0}, 0.05);
  std::string why;
  ASSERT_TRUE(beside.tree.Check(&why)) << why;
  EXPECT_EQ(CountLabel(beside.tree, "leaf"), 5);
  const int top = VertexAt(beside.tree, {0, 2, 0});
  const int fork = VertexAt(beside.tree, {0, 1.5, 0});
  const int added = VertexAt(beside.tree, {0.5, 2, 0});
  ASSERT_GE(top, 0);
  ASSERT_GE(fork, 0);
  ASSERT_GE(added, 0);
  EXPECT_EQ(beside.tree.Vertex(beside.tree.IndexOf(top)).label, "leaf");
  EXPECT_EQ(beside.tree.Vertex(beside.tree.IndexOf(fork)).label, "junction");
  EXPECT_GE(beside.tree.EdgeIndex(fork, added), 0);
  EXPECT_GE(beside.tree.EdgeIndex(fork, top), 0);
  EXPECT_DOUBLE_EQ(beside.radius[beside.tree.IndexOf(added)], 0.05);
  EXPECT_DOUBLE_EQ(beside.radius[beside.tree.IndexOf(top)], star.radius[star.tree.IndexOf(
                                                                  VertexAt(star.tree, {0, 2, 0}))]);
  EXPECT_EQ(beside.added_leaves, std::vector<int>{added});
  // A tree of one edge of two points: the leaf branches off its middle;
  // the root is kept.
  SkeletonTree bar;
  bar.tree.AddVertex(3, "leaf", std::array<double, 3>{0, 0, 0});
  bar.tree.AddVertex(8, "leaf", std::array<double, 3>{2, 0, 0});
  bar.tree.AddEdge(3, 8, 2.0);
  bar.tree.SetRoot(8);
  bar.polylines = {{{0, 0, 0}, {2, 0, 0}}};
  bar.radius = {0.1, 0.3};
  const SkeletonTree forked = WithLeafAt(bar, {2.5, 0, 0}, 1.0, {1, 1, 0}, 0.0);
  ASSERT_TRUE(forked.tree.Check(&why)) << why;
  EXPECT_EQ(forked.tree.NumVertices(), 4);
  EXPECT_EQ(CountLabel(forked.tree, "leaf"), 3);
  const int middle = VertexAt(forked.tree, {1, 0, 0});
  ASSERT_GE(middle, 0);
  EXPECT_NEAR(forked.radius[forked.tree.IndexOf(middle)], 0.2, 1e-12);  // interpolated
  EXPECT_NEAR(forked.tree.TotalWeight(), 3.0, 1e-12);
  ASSERT_TRUE(forked.tree.Root().has_value());
  EXPECT_EQ(*forked.tree.Root(), 8);
  // Off the tree, a quarter of the way from u (radius 0.1) to v (0.3):
  // the junction's radius 0.15, and both halves run from u towards v.
  bar.polylines = {{{0, 0, 0}, {0.5, 0, 0}, {2, 0, 0}}};
  const SkeletonTree quarter = WithLeafAt(bar, {0.5, 0.5, 0}, 1.0, {0.5, 1, 0}, 0.0);
  ASSERT_TRUE(quarter.tree.Check(&why)) << why;
  const int split = VertexAt(quarter.tree, {0.5, 0, 0});
  ASSERT_GE(split, 0);
  EXPECT_NEAR(quarter.radius[quarter.tree.IndexOf(split)], 0.15, 1e-12);
  const int to_u = quarter.tree.EdgeIndex(3, split);
  const int to_v = quarter.tree.EdgeIndex(split, 8);
  ASSERT_GE(to_u, 0);
  ASSERT_GE(to_v, 0);
  const auto starts_at = [&](int e, int id) {
    const TreeEdge& edge = quarter.tree.Edge(e);
    const Eigen::Vector3d& first = quarter.polylines[e].front();
    const auto& p = *quarter.tree.Vertex(quarter.tree.IndexOf(edge.u)).position;
    return edge.u == id && first.isApprox(Eigen::Vector3d(p[0], p[1], p[2]));
  };
  EXPECT_TRUE(starts_at(to_u, 3));
  EXPECT_TRUE(starts_at(to_v, split));
  EXPECT_NEAR(quarter.tree.Edge(to_u).weight, 0.5, 1e-12);
  EXPECT_NEAR(quarter.tree.Edge(to_v).weight, 1.5, 1e-12);
}

TEST(SkeletonTreeTest, ALeafNeedsAnEdgeAndFinitePoints) {
  EXPECT_THROW(WithLeafAt(SkeletonTree(), {0, 0, 0}, 1, {1, 0, 0}, 0), std::invalid_argument);
  const SkeletonTree star = Star();
  const double nan = std::nan("");
  EXPECT_THROW(WithLeafAt(star, {nan, 0, 0}, 1, {1, 0, 0}, 0), std::invalid_argument);
  EXPECT_THROW(WithLeafAt(star, {0, 0, 0}, 1, {1, 0, nan}, 0), std::invalid_argument);
  SkeletonTree broken = star;
  broken.polylines[1].resize(1);
  EXPECT_THROW(WithLeafAt(broken, {0, 0, 0}, 1, {1, 0, 0}, 0), std::invalid_argument);
  broken = star;
  broken.radius.pop_back();
  EXPECT_THROW(WithLeafAt(broken, {0, 0, 0}, 1, {1, 0, 0}, 0), std::invalid_argument);
}

}  // namespace
}  // namespace poseinit

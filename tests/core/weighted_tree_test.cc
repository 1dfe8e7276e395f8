// Copyright poseinit authors.
#include "poseinit/core/weighted_tree.h"

#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace poseinit {
namespace {

/// A star with a tail: 10 - 20 - 30, 20 - 40, ids deliberately not indices.
WeightedTree SmallTree() {
  WeightedTree tree;
  tree.AddVertex(10, "a");
  tree.AddVertex(20, "b", std::array<double, 3>{1, 2, 3});
  tree.AddVertex(30);
  tree.AddVertex(40, "d");
  tree.AddEdge(10, 20, 0.5);
  tree.AddEdge(30, 20, 1.5);
  tree.AddEdge(20, 40, 0.0);
  return tree;
}

/// Check() fails and its reason contains `part`; Validate() throws with the
/// source name in front of the same reason.
::testing::AssertionResult RejectedWith(const WeightedTree& tree,
                                        const std::string& part) {
  std::string why;
  if (tree.Check(&why)) return ::testing::AssertionFailure() << "accepted";
  if (why.find(part) == std::string::npos) {
    return ::testing::AssertionFailure()
           << "reason \"" << why << "\" lacks \"" << part << "\"";
  }
  try {
    tree.Validate("trees/bad.json");
  } catch (const std::invalid_argument& e) {
    if (std::string(e.what()) != "trees/bad.json: " + why) {
      return ::testing::AssertionFailure() << "Validate said " << e.what();
    }
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "Validate did not throw";
}

TEST(WeightedTreeTest, AcceptsValidTrees) {
  std::string why = "untouched";
  EXPECT_TRUE(SmallTree().Check(&why)) << why;
  EXPECT_TRUE(SmallTree().Check());
  EXPECT_NO_THROW(SmallTree().Validate("small"));

  WeightedTree single;
  single.AddVertex(-7);
  EXPECT_TRUE(single.Check(&why)) << why;
  EXPECT_TRUE(WithRoot(single, -7).Check(&why)) << why;

  // Negative ids, zero weights, a root.
  WeightedTree path;
  path.AddVertex(-1);
  path.AddVertex(-2);
  path.AddVertex(0);
  path.AddEdge(-1, -2, 0.0);
  path.AddEdge(0, -2, 2.0);
  path.SetRoot(0);
  EXPECT_TRUE(path.Check(&why)) << why;
}

TEST(WeightedTreeTest, RejectsEmptyTree) {
  EXPECT_TRUE(RejectedWith(WeightedTree(), "no vertex"));
}

TEST(WeightedTreeTest, RejectsDuplicateVertexId) {
  WeightedTree tree = SmallTree();
  tree.AddVertex(30);
  EXPECT_TRUE(RejectedWith(tree, "duplicate vertex id 30"));
}

TEST(WeightedTreeTest, RejectsEdgeToMissingVertex) {
  WeightedTree tree = SmallTree();
  tree.AddVertex(50);
  tree.AddEdge(50, 77, 1.0);
  EXPECT_TRUE(RejectedWith(tree, "edge 3 (50, 77) names missing vertex 77"));
  WeightedTree other = SmallTree();
  other.AddVertex(50);
  other.AddEdge(77, 50, 1.0);
  EXPECT_TRUE(RejectedWith(other, "names missing vertex 77"));
}

TEST(WeightedTreeTest, RejectsSelfLoop) {
  WeightedTree tree = SmallTree();
  tree.AddEdge(40, 40, 1.0);
  EXPECT_TRUE(RejectedWith(tree, "edge 3 (40, 40) is a self-loop"));
}

TEST(WeightedTreeTest, RejectsNonFiniteWeights) {
  for (const double weight : {std::numeric_limits<double>::quiet_NaN(),
                              std::numeric_limits<double>::infinity(),
                              -std::numeric_limits<double>::infinity()}) {
    WeightedTree tree;
    tree.AddVertex(1);
    tree.AddVertex(2);
    tree.AddEdge(1, 2, weight);
    EXPECT_TRUE(
        RejectedWith(tree, "edge 0 (1, 2) has a weight that is not finite"))
        << weight;
  }
}

TEST(WeightedTreeTest, RejectsNegativeWeight) {
  WeightedTree tree;
  tree.AddVertex(1);
  tree.AddVertex(2);
  tree.AddEdge(2, 1, -0.25);
  EXPECT_TRUE(RejectedWith(tree, "edge 0 (2, 1) has negative weight"));
}

TEST(WeightedTreeTest, RejectsDuplicateEdgeInEitherOrder) {
  WeightedTree same = SmallTree();
  same.AddEdge(10, 20, 0.5);
  EXPECT_TRUE(RejectedWith(same, "edge 3 (10, 20) duplicates an earlier edge"));
  WeightedTree reversed = SmallTree();
  reversed.AddEdge(20, 10, 0.7);
  EXPECT_TRUE(
      RejectedWith(reversed, "edge 3 (20, 10) duplicates an earlier edge"));
}

TEST(WeightedTreeTest, RejectsCycle) {
  WeightedTree tree = SmallTree();
  tree.AddEdge(30, 40, 1.0);
  EXPECT_TRUE(RejectedWith(tree, "edge 3 (30, 40) closes a cycle"));
}

TEST(WeightedTreeTest, RejectsDisconnectedGraph) {
  WeightedTree tree = SmallTree();
  tree.AddVertex(50);
  EXPECT_TRUE(RejectedWith(tree, "disconnected: vertex 50"));
  // Two components of two vertices each: right edge count is not enough.
  WeightedTree forest;
  for (int id : {1, 2, 3, 4}) forest.AddVertex(id);
  forest.AddEdge(1, 2, 1.0);
  forest.AddEdge(3, 4, 1.0);
  EXPECT_TRUE(RejectedWith(forest, "disconnected"));
}

TEST(WeightedTreeTest, RejectsRootThatIsNotAVertex) {
  WeightedTree tree = SmallTree();
  tree.SetRoot(99);
  EXPECT_TRUE(RejectedWith(tree, "root 99 is not a vertex"));
  EXPECT_TRUE(RejectedWith(WithRoot(SmallTree(), 5), "root 5 is not a vertex"));
}

TEST(WeightedTreeTest, ValidateNamesTheSource) {
  WeightedTree tree = SmallTree();
  tree.AddEdge(10, 30, 1.0);
  try {
    tree.Validate("data/skeleton_3.json");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "data/skeleton_3.json: edge 3 (10, 30) closes a cycle");
  }
}

TEST(WeightedTreeTest, LookupsById) {
  const WeightedTree tree = SmallTree();
  EXPECT_EQ(tree.NumVertices(), 4);
  EXPECT_EQ(tree.NumEdges(), 3);
  EXPECT_EQ(tree.IndexOf(10), 0);
  EXPECT_EQ(tree.IndexOf(40), 3);
  EXPECT_EQ(tree.IndexOf(0), -1);
  EXPECT_EQ(tree.IndexOfLabel("d"), 3);
  EXPECT_EQ(tree.IndexOfLabel("b"), 1);
  EXPECT_EQ(tree.IndexOfLabel("zz"), -1);
  EXPECT_EQ(tree.EdgeIndex(10, 20), 0);
  EXPECT_EQ(tree.EdgeIndex(20, 10), 0);
  EXPECT_EQ(tree.EdgeIndex(20, 30), 1);
  EXPECT_EQ(tree.EdgeIndex(40, 20), 2);
  EXPECT_EQ(tree.EdgeIndex(10, 30), -1);
  EXPECT_EQ(tree.EdgeIndex(10, 99), -1);
  EXPECT_DOUBLE_EQ(tree.TotalWeight(), 2.0);
  ASSERT_TRUE(tree.Vertex(1).position.has_value());
  EXPECT_EQ((*tree.Vertex(1).position)[2], 3.0);
  EXPECT_FALSE(tree.Vertex(2).position.has_value());
  EXPECT_EQ(tree.Edge(1).u, 30);
  EXPECT_EQ(tree.Edge(1).weight, 1.5);
}

TEST(WeightedTreeTest, AdjacencyListsIndicesAndEdges) {
  const WeightedTree tree = SmallTree();
  const std::vector<std::vector<TreeNeighbor>> adjacency = tree.Adjacency();
  ASSERT_EQ(adjacency.size(), 4u);
  ASSERT_EQ(adjacency[0].size(), 1u);
  EXPECT_EQ(adjacency[0][0].vertex, 1);
  EXPECT_EQ(adjacency[0][0].edge, 0);
  ASSERT_EQ(adjacency[1].size(), 3u);
  ASSERT_EQ(adjacency[2].size(), 1u);
  EXPECT_EQ(adjacency[2][0].vertex, 1);
  EXPECT_EQ(adjacency[2][0].edge, 1);
  ASSERT_EQ(adjacency[3].size(), 1u);
  EXPECT_EQ(adjacency[3][0].vertex, 1);
  EXPECT_EQ(adjacency[3][0].edge, 2);
  // Every neighbour entry is mirrored and names the edge between the two.
  for (int v = 0; v < tree.NumVertices(); ++v) {
    for (const TreeNeighbor& n : adjacency[v]) {
      const TreeEdge& edge = tree.Edge(n.edge);
      const int a = tree.Vertex(v).id;
      const int b = tree.Vertex(n.vertex).id;
      EXPECT_TRUE((edge.u == a && edge.v == b) || (edge.u == b && edge.v == a));
      int mirrored = 0;
      for (const TreeNeighbor& back : adjacency[n.vertex]) {
        mirrored += back.vertex == v && back.edge == n.edge;
      }
      EXPECT_EQ(mirrored, 1);
    }
  }
}

TEST(WeightedTreeTest, WithRootSetsTheRootOnACopy) {
  const WeightedTree tree = SmallTree();
  const WeightedTree rooted = WithRoot(tree, 30);
  ASSERT_TRUE(rooted.Root().has_value());
  EXPECT_EQ(*rooted.Root(), 30);
  EXPECT_FALSE(tree.Root().has_value());
  EXPECT_EQ(rooted.NumVertices(), tree.NumVertices());
  EXPECT_EQ(rooted.NumEdges(), tree.NumEdges());
  EXPECT_TRUE(rooted.Check());
  WeightedTree cleared = rooted;
  cleared.SetRoot(std::nullopt);
  EXPECT_FALSE(cleared.Root().has_value());
}

}  // namespace
}  // namespace poseinit

// Copyright poseinit authors.
#include "poseinit/core/body_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "poseinit/core/alignment.h"

namespace poseinit {
namespace {

int Degree(const WeightedTree& tree, int id) {
  int degree = 0;
  for (const TreeEdge& edge : tree.Edges()) degree += (edge.u == id || edge.v == id);
  return degree;
}

double Weight(const WeightedTree& tree, int u, int v) {
  return tree.Edge(tree.EdgeIndex(u, v)).weight;
}

TEST(BodyModel, ShapeLabelsAndRoot) {
  const WeightedTree body = BodyModel();
  std::string why;
  ASSERT_TRUE(body.Check(&why)) << why;
  ASSERT_EQ(body.NumVertices(), 7);
  ASSERT_EQ(body.NumEdges(), 6);
  EXPECT_EQ(body.Root(), kTorso);
  for (int id = kHead; id <= kRightFoot; ++id) {
    EXPECT_EQ(body.Vertex(body.IndexOf(id)).label, BodyLabels()[id]);
  }
  EXPECT_EQ(Degree(body, kTorso), 4);
  EXPECT_EQ(Degree(body, kCrotch), 3);
  for (int id : {kHead, kLeftHand, kRightHand, kLeftFoot, kRightFoot}) {
    EXPECT_EQ(Degree(body, id), 1);
  }
  EXPECT_EQ(Weight(body, kTorso, kLeftHand), Weight(body, kTorso, kRightHand));
  EXPECT_EQ(Weight(body, kCrotch, kLeftFoot), Weight(body, kCrotch, kRightFoot));
}

// The lengths, as fractions of height, fall inside the ranges measured on
// correctly labelled skeletons of real meshes (shared/docs/facts.md).
TEST(BodyModel, LengthsMatchMeasuredSkeletons) {
  const double height = 1.8;
  const WeightedTree body = BodyModel(height);
  const double head = Weight(body, kTorso, kHead) / height;
  const double arm = Weight(body, kTorso, kLeftHand) / height;
  const double trunk = Weight(body, kTorso, kCrotch) / height;
  const double leg = Weight(body, kCrotch, kLeftFoot) / height;
  EXPECT_GE(head, 0.14);
  EXPECT_LE(head, 0.21);
  EXPECT_GE(arm, 0.34);
  EXPECT_LE(arm, 0.50);
  EXPECT_GE(trunk, 0.24);
  EXPECT_LE(trunk, 0.30);
  EXPECT_GE(leg, 0.51);
  EXPECT_LE(leg, 0.58);
}

TEST(BodyModel, ScalesWithHeight) {
  const WeightedTree a = BodyModel(1.0);
  const WeightedTree b = BodyModel(2.5);
  for (int e = 0; e < a.NumEdges(); ++e) {
    EXPECT_NEAR(b.Edge(e).weight, 2.5 * a.Edge(e).weight, 1e-12);
  }
}

TEST(BodyModel, RejectsBadHeight) {
  EXPECT_THROW(BodyModel(0.0), std::invalid_argument);
  EXPECT_THROW(BodyModel(-1.0), std::invalid_argument);
  EXPECT_THROW(BodyModel(std::nan("")), std::invalid_argument);
  BodyProportions bad;
  bad.arm = -0.1;
  EXPECT_THROW(BodyModel(1.7, bad), std::invalid_argument);
}

TEST(BodyModel, AlignsIntoItselfAtZero) {
  const WeightedTree body = BodyModel();
  for (AlignmentMode mode : AllAlignmentModes()) {
    for (CostFunction cost : {CostFunction::kAbs, CostFunction::kSquared}) {
      AlignmentOptions options;
      options.mode = mode;
      options.cost = cost;
      const Alignment alignment = AlignTrees(body, body, options);
      EXPECT_EQ(alignment.distance, 0.0) << ToString(mode) << " " << ToString(cost);
      EXPECT_EQ(alignment.matches.size(), 6u);
      for (int id = kHead; id <= kRightFoot; ++id) {
        ASSERT_TRUE(alignment.vertex_map.count(id));
      }
      // Hands (and feet) are interchangeable at cost 0; the rest is not.
      for (int id : {kHead, kTorso, kCrotch}) {
        EXPECT_EQ(alignment.vertex_map.at(id), id) << ToString(mode);
      }
    }
  }
}

}  // namespace
}  // namespace poseinit

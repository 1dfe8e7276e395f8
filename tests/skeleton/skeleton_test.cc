// Copyright poseinit authors. The CGAL skeleton on analytic shapes and
// generated subjects, its preconditions, and the trees made from it.
#include "poseinit/skeleton/mcf_skeleton.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <iostream>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "poseinit/skeleton/skeleton_tree.h"
#include "poseinit/visualhull/mesh.h"
#include "poseinit/visualhull/surface.h"
#include "poseinit/visualhull/synthetic_human.h"

namespace poseinit {
namespace {

struct Segment {
  Eigen::Vector3d a;
  Eigen::Vector3d b;
  double radius;
};

double CapsuleDistance(const Eigen::Vector3d& p, const Segment& s) {
  const Eigen::Vector3d ab = s.b - s.a;
  const double t = std::clamp((p - s.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (s.a + t * ab)).norm() - s.radius;
}

/// The closed surface of the union of capsules, by ExtractSurface.
TriangleMesh UnionOfCapsules(const std::vector<Segment>& segments, double spacing) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-1e9);
  for (const Segment& s : segments) {
    lo = lo.cwiseMin(s.a.cwiseMin(s.b) - Eigen::Vector3d::Constant(s.radius));
    hi = hi.cwiseMax(s.a.cwiseMax(s.b) + Eigen::Vector3d::Constant(s.radius));
  }
  ScalarGrid grid;
  grid.spacing = spacing;
  grid.origin = lo - Eigen::Vector3d::Constant(2 * spacing);
  const Eigen::Vector3d size = hi - lo + Eigen::Vector3d::Constant(4 * spacing);
  grid.nx = static_cast<int>(std::ceil(size.x() / spacing)) + 1;
  grid.ny = static_cast<int>(std::ceil(size.y() / spacing)) + 1;
  grid.nz = static_cast<int>(std::ceil(size.z() / spacing)) + 1;
  grid.values.resize(static_cast<size_t>(grid.nx) * grid.ny * grid.nz);
  for (int k = 0; k < grid.nz; ++k) {
    for (int j = 0; j < grid.ny; ++j) {
      for (int i = 0; i < grid.nx; ++i) {
        double d = 1e9;
        for (const Segment& s : segments) {
          d = std::min(d, CapsuleDistance(grid.Position(i, j, k), s));
        }
        grid.values[grid.Index(i, j, k)] = static_cast<float>(d);
      }
    }
  }
  SurfaceOptions options;
  options.collapse_edges_below = 0.5;
  options.smoothing_iterations = 4;
  return ExtractSurface(grid, options);
}

std::vector<Segment> Star(int arms, double length, double radius) {
  std::vector<Segment> segments;
  for (int a = 0; a < arms; ++a) {
    const double angle = 2 * M_PI * a / arms;
    segments.push_back({Eigen::Vector3d::Zero(),
                        length * Eigen::Vector3d(std::cos(angle), std::sin(angle), 0),
                        radius});
  }
  return segments;
}

/// Leaf positions of a tree.
std::vector<Eigen::Vector3d> Leaves(const WeightedTree& tree) {
  std::vector<Eigen::Vector3d> leaves;
  for (const TreeVertex& vertex : tree.Vertices()) {
    if (vertex.label == "leaf") {
      leaves.emplace_back((*vertex.position)[0], (*vertex.position)[1], (*vertex.position)[2]);
    }
  }
  return leaves;
}

double NearestDistance(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& points) {
  double best = 1e18;
  for (const auto& q : points) best = std::min(best, (p - q).norm());
  return best;
}

/// CGAL's invariants: connected, and the mesh vertices partitioned.
void ExpectInvariants(const CurveSkeleton& skeleton, int num_mesh_vertices) {
  const int n = static_cast<int>(skeleton.positions.size());
  ASSERT_GT(n, 1);
  ASSERT_EQ(skeleton.radius.size(), skeleton.positions.size());
  ASSERT_EQ(skeleton.mesh_vertices.size(), skeleton.positions.size());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> find = [&](int x) { return parent[x] == x ? x : parent[x] = find(parent[x]); };
  for (const auto& edge : skeleton.edges) {
    ASSERT_GE(edge[0], 0);
    ASSERT_LT(edge[0], n);
    ASSERT_GE(edge[1], 0);
    ASSERT_LT(edge[1], n);
    parent[find(edge[0])] = find(edge[1]);
  }
  int components = 0;
  for (int v = 0; v < n; ++v) components += find(v) == v;
  EXPECT_EQ(components, 1) << "skeleton not connected";
  std::vector<int> owners(num_mesh_vertices, 0);
  for (const auto& list : skeleton.mesh_vertices) {
    for (int v : list) {
      ASSERT_GE(v, 0);
      ASSERT_LT(v, num_mesh_vertices);
      ++owners[v];
    }
  }
  for (int v = 0; v < num_mesh_vertices; ++v) {
    ASSERT_EQ(owners[v], 1) << "mesh vertex " << v;
  }
  for (double r : skeleton.radius) EXPECT_GT(r, 0);
}

std::string ThrownMessage(const TriangleMesh& mesh) {
  try {
    ComputeCurveSkeleton(mesh.vertices, mesh.faces);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no exception";
}

TEST(McfSkeletonTest, CapsuleGivesTwoLeaves) {
  const TriangleMesh mesh =
      UnionOfCapsules({{Eigen::Vector3d(-0.3, 0, 0), Eigen::Vector3d(0.3, 0, 0), 0.1}}, 0.02);
  ASSERT_TRUE(CheckSkeletonPreconditions(mesh.vertices, mesh.faces).Ok());
  const CurveSkeleton skeleton = ComputeCurveSkeleton(mesh.vertices, mesh.faces);
  ExpectInvariants(skeleton, static_cast<int>(mesh.vertices.rows()));
  const auto trees = SkeletonToTrees(skeleton);
  ASSERT_EQ(trees.size(), 1u);
  const WeightedTree& tree = trees[0].tree;
  EXPECT_TRUE(tree.Check());
  EXPECT_EQ(Leaves(tree).size(), 2u);
  EXPECT_EQ(tree.NumEdges(), 1);
  // The skeleton runs along the axis, about from cap to cap.
  EXPECT_GT(tree.TotalWeight(), 0.5);
  EXPECT_LT(tree.TotalWeight(), 0.85);
  for (const auto& p : skeleton.positions) {
    EXPECT_LT(std::hypot(p.y(), p.z()), 0.03);
  }
}

class StarTest : public ::testing::TestWithParam<int> {};

TEST_P(StarTest, StarOfCapsulesGivesOneLeafPerArm) {
  const int arms = GetParam();
  const double length = 0.4;
  const TriangleMesh mesh = UnionOfCapsules(Star(arms, length, 0.07), 0.02);
  const CurveSkeleton skeleton = ComputeCurveSkeleton(mesh.vertices, mesh.faces);
  ExpectInvariants(skeleton, static_cast<int>(mesh.vertices.rows()));
  const auto trees = SkeletonToTrees(skeleton);
  ASSERT_EQ(trees.size(), 1u);
  const WeightedTree& tree = trees[0].tree;
  EXPECT_TRUE(tree.Check());
  const auto leaves = Leaves(tree);
  EXPECT_EQ(static_cast<int>(leaves.size()), arms);
  for (const Segment& arm : Star(arms, length, 0.07)) {
    EXPECT_LT(NearestDistance(arm.b, leaves), 0.1) << "arm tip " << arm.b.transpose();
  }
  // One junction cluster, near the centre.
  for (const TreeVertex& vertex : tree.Vertices()) {
    if (vertex.label != "junction") continue;
    EXPECT_LT(Eigen::Vector3d((*vertex.position)[0], (*vertex.position)[1],
                              (*vertex.position)[2]).norm(), 0.12);
  }
}

INSTANTIATE_TEST_SUITE_P(Arms, StarTest, ::testing::Values(3, 4));

class HumanTest : public ::testing::TestWithParam<std::string> {};

// The flow stops the end point of a round part near the part's centre (the
// head's leaf is about 2 cm from the centre of its ellipsoid, 12 cm below
// the crown); of limbs, 4 to 8 cm short of the fingertips and toes. So a
// leaf counts as found within 9 cm of the tip or 4 cm of the part centre.
TEST_P(HumanTest, FiveLeavesNearTheExtremities) {
  SyntheticHumanOptions options;
  options.grid_spacing = 0.013;  // about 5k vertices
  const SyntheticHuman human =
      MakeSyntheticHuman(NamedPose(GetParam()), BodyShape(), options);
  const auto start = std::chrono::steady_clock::now();
  const CurveSkeleton skeleton =
      ComputeCurveSkeleton(human.mesh.vertices, human.mesh.faces);
  const auto trees = SkeletonToTrees(skeleton);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("num_mesh_vertices", static_cast<int>(human.mesh.vertices.rows()));
  RecordProperty("skeleton_and_tree_ms", static_cast<int>(1000 * seconds));
  std::cout << GetParam() << ": " << human.mesh.vertices.rows() << " mesh vertices, "
            << skeleton.positions.size() << " skeleton vertices, skeleton + tree "
            << 1000 * seconds << " ms\n";
  ExpectInvariants(skeleton, static_cast<int>(human.mesh.vertices.rows()));
  ASSERT_EQ(trees.size(), 1u);
  const WeightedTree& tree = trees[0].tree;
  EXPECT_TRUE(tree.Check());
  const auto leaves = Leaves(tree);
  ASSERT_EQ(leaves.size(), 5u);
  std::vector<bool> taken(leaves.size(), false);
  for (const Extremity& extremity : human.extremities) {
    int best = -1;
    double best_score = 1e18;
    for (size_t l = 0; l < leaves.size(); ++l) {
      const double score = std::min((leaves[l] - extremity.tip).norm() / 0.09,
                                    (leaves[l] - extremity.centre).norm() / 0.04);
      if (score < best_score) {
        best_score = score;
        best = static_cast<int>(l);
      }
    }
    std::cout << "  " << extremity.name << ": leaf " << 100 * (leaves[best] - extremity.tip).norm()
              << " cm from the tip, " << 100 * (leaves[best] - extremity.centre).norm()
              << " cm from the centre\n";
    EXPECT_LT(best_score, 1.0) << extremity.name;
    EXPECT_FALSE(taken[best]) << extremity.name << " shares its leaf";
    taken[best] = true;
  }
}

INSTANTIATE_TEST_SUITE_P(Poses, HumanTest, ::testing::Values("tpose", "apose", "walking"));

// Hands on the hips close two loops; breaking them gives candidate trees,
// all trees, and some with the five leaves of the body.
TEST(McfSkeletonTest, HandsOnHipsGivesCandidateTreesWithFiveLeaves) {
  SyntheticHumanOptions options;
  options.grid_spacing = 0.013;
  const SyntheticHuman human =
      MakeSyntheticHuman(NamedPose("hands_on_hips"), BodyShape(), options);
  const CurveSkeleton skeleton =
      ComputeCurveSkeleton(human.mesh.vertices, human.mesh.faces);
  ExpectInvariants(skeleton, static_cast<int>(human.mesh.vertices.rows()));
  const auto trees = SkeletonToTrees(skeleton);
  ASSERT_FALSE(trees.empty());
  int with_five_leaves = 0;
  for (const SkeletonTree& candidate : trees) {
    EXPECT_TRUE(candidate.tree.Check());
    with_five_leaves += Leaves(candidate.tree).size() == 5;
  }
  std::cout << "hands_on_hips: " << trees.size() << " candidates, "
            << trees[0].num_loops_broken << " loops, " << with_five_leaves
            << " with 5 leaves\n";
  EXPECT_GE(trees[0].num_loops_broken, 1);
  EXPECT_GT(with_five_leaves, 0);
}

// The same mesh gives the same skeleton, bit for bit, whatever the heap
// looks like: CGAL orders the edges it collapses by halfedge address, which
// made the skeleton change with what the process had allocated before (and
// with other threads' allocations). Between the runs here the heap is
// reshaped: blocks of many sizes kept alive and freed in another order, and
// a thread that allocates while the skeleton is computed.
TEST(McfSkeletonTest, SameSkeletonWhateverTheHeap) {
  SyntheticHumanOptions options;
  options.grid_spacing = 0.02;  // about 2k vertices
  const SyntheticHuman human =
      MakeSyntheticHuman(NamedPose("walking"), BodyShape(), options);
  const CurveSkeleton first = ComputeCurveSkeleton(human.mesh.vertices, human.mesh.faces);
  std::vector<std::vector<char>> kept;
  for (int round = 0; round < 3; ++round) {
    for (int i = 0; i < 4000; ++i) kept.emplace_back(static_cast<size_t>(16 + (i * 37 + round * 101) % 400));
    for (size_t i = round; i < kept.size(); i += 3) std::vector<char>().swap(kept[i]);
    std::atomic<bool> stop{false};
    std::thread noise([&stop] {
      std::vector<std::vector<int>> blocks;
      while (!stop) {
        blocks.emplace_back(static_cast<size_t>(8 + blocks.size() % 97));
        if (blocks.size() > 5000) blocks.clear();
      }
    });
    const CurveSkeleton again = ComputeCurveSkeleton(human.mesh.vertices, human.mesh.faces);
    stop = true;
    noise.join();
    ASSERT_EQ(again.positions.size(), first.positions.size()) << "round " << round;
    for (size_t v = 0; v < first.positions.size(); ++v) {
      ASSERT_EQ(again.positions[v], first.positions[v]) << "round " << round << ", vertex " << v;
      ASSERT_EQ(again.radius[v], first.radius[v]) << "round " << round << ", vertex " << v;
      ASSERT_EQ(again.mesh_vertices[v], first.mesh_vertices[v]) << "round " << round;
    }
    ASSERT_EQ(again.edges, first.edges) << "round " << round;
  }
}

TEST(McfSkeletonPreconditionsTest, OpenMeshThrowsNamingIt) {
  TriangleMesh mesh =
      UnionOfCapsules({{Eigen::Vector3d(-0.3, 0, 0), Eigen::Vector3d(0.3, 0, 0), 0.1}}, 0.04);
  mesh.faces.conservativeResize(mesh.faces.rows() - 1, 3);
  EXPECT_EQ(CheckSkeletonPreconditions(mesh.vertices, mesh.faces).failed,
            MeshPrecondition::kOpen);
  const std::string message = ThrownMessage(mesh);
  EXPECT_NE(message.find("open (boundary edges)"), std::string::npos) << message;
}

TEST(McfSkeletonPreconditionsTest, EmptyMeshThrowsNamingIt) {
  const TriangleMesh mesh;
  EXPECT_EQ(CheckSkeletonPreconditions(mesh.vertices, mesh.faces).failed,
            MeshPrecondition::kEmpty);
  const std::string message = ThrownMessage(mesh);
  EXPECT_NE(message.find("empty"), std::string::npos) << message;
}

TEST(McfSkeletonPreconditionsTest, TwoComponentsThrowNamingIt) {
  const TriangleMesh mesh =
      UnionOfCapsules({{Eigen::Vector3d(-0.3, 0, 0), Eigen::Vector3d(-0.1, 0, 0), 0.05},
                       {Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0.3, 0, 0), 0.05}},
                      0.02);
  const MeshPreconditions check = CheckSkeletonPreconditions(mesh.vertices, mesh.faces);
  EXPECT_EQ(check.failed, MeshPrecondition::kSeveralComponents);
  EXPECT_EQ(check.num_components, 2);
  const std::string message = ThrownMessage(mesh);
  EXPECT_NE(message.find("several components"), std::string::npos) << message;
}

TEST(McfSkeletonPreconditionsTest, NonManifoldAndBadIndicesAreNamed) {
  // Two tetrahedra sharing one vertex: closed, edge-manifold, one
  // component, but vertex 0 has two fans.
  TriangleMesh mesh;
  mesh.vertices.resize(7, 3);
  mesh.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, -1, 0, 0, 0, -1, 0, 0, 0, -1;
  mesh.faces.resize(8, 3);
  mesh.faces << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 0, 4, 5, 0, 6, 4, 0, 5, 6, 4, 6, 5;
  EXPECT_EQ(CheckSkeletonPreconditions(mesh.vertices, mesh.faces).failed,
            MeshPrecondition::kNonManifold);
  EXPECT_NE(ThrownMessage(mesh).find("non-manifold"), std::string::npos);
  mesh.faces(7, 2) = 9;
  EXPECT_EQ(CheckSkeletonPreconditions(mesh.vertices, mesh.faces).failed,
            MeshPrecondition::kNotTriangles);
  EXPECT_NE(ThrownMessage(mesh).find("face 7"), std::string::npos);
}

TEST(McfSkeletonPreconditionsTest, OptionsAndSizeBoundAreChecked) {
  const TriangleMesh mesh =
      UnionOfCapsules({{Eigen::Vector3d(-0.3, 0, 0), Eigen::Vector3d(0.3, 0, 0), 0.1}}, 0.04);
  SkeletonOptions options;
  EXPECT_TRUE(options.Check());
  options.max_vertices = 10;
  EXPECT_THROW(ComputeCurveSkeleton(mesh.vertices, mesh.faces, options),
               std::invalid_argument);
  options = SkeletonOptions();
  options.max_triangle_angle = 200;
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("max_triangle_angle"), std::string::npos);
}

}  // namespace
}  // namespace poseinit

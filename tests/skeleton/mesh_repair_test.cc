// Copyright poseinit authors. Mesh repair on generated bodies broken in
// known ways (holes, rigid parts, duplicate faces and fins, separate eyes):
// the result passes the skeleton's preconditions, keeps the body (area,
// volume, genus) and its skeleton keeps five leaves at the generator's
// extremities.
#include "poseinit/skeleton/mesh_repair.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "poseinit/skeleton/mcf_skeleton.h"
#include "poseinit/skeleton/skeleton_tree.h"
#include "poseinit/visualhull/mesh.h"
#include "poseinit/visualhull/mesh_io.h"
#include "poseinit/visualhull/synthetic_human.h"

namespace poseinit {
namespace {

/// Where a leaf is expected: near `tip` (within tip_reach) or `centre`
/// (within centre_reach).
struct Target {
  std::string name;
  Eigen::Vector3d tip;
  Eigen::Vector3d centre;
};

/// A closed capsule (hemispheres on a cylinder) from a to b, radius r,
/// `segments` around; outward counter-clockwise faces.
TriangleMesh CapsuleMesh(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r,
                         int segments = 24) {
  const Eigen::Vector3d axis = (b - a).normalized();
  Eigen::Vector3d u = axis.unitOrthogonal();
  const Eigen::Vector3d w = axis.cross(u);
  const int rings = segments / 4;  // per hemisphere, pole excluded
  // Rings along the cylinder about as far apart as the points of a ring.
  const int steps = std::max(
      1, static_cast<int>(std::ceil((b - a).norm() / (2 * M_PI * r / segments))));
  std::vector<std::pair<Eigen::Vector3d, double>> ring_centres;  // centre, phi
  for (int k = 1; k <= rings; ++k) ring_centres.emplace_back(a, -M_PI / 2 + M_PI / 2 * k / rings);
  for (int k = 1; k < steps; ++k) ring_centres.emplace_back(a + (b - a) * k / steps, 0.0);
  for (int k = 0; k < rings; ++k) ring_centres.emplace_back(b, M_PI / 2 * k / rings);
  std::vector<Eigen::Vector3d> points;
  points.push_back(a - r * axis);  // south pole
  for (const auto& [centre, phi] : ring_centres) {
    for (int s = 0; s < segments; ++s) {
      const double theta = 2 * M_PI * s / segments;
      points.push_back(centre + r * std::sin(phi) * axis +
                       r * std::cos(phi) * (std::cos(theta) * u + std::sin(theta) * w));
    }
  }
  points.push_back(b + r * axis);  // north pole
  const int num_rings = static_cast<int>(ring_centres.size());
  std::vector<Eigen::Vector3i> faces;
  auto ring = [&](int k, int s) { return 1 + k * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) faces.emplace_back(0, ring(0, s + 1), ring(0, s));
  for (int k = 0; k + 1 < num_rings; ++k) {
    for (int s = 0; s < segments; ++s) {
      faces.emplace_back(ring(k, s), ring(k, s + 1), ring(k + 1, s + 1));
      faces.emplace_back(ring(k, s), ring(k + 1, s + 1), ring(k + 1, s));
    }
  }
  const int north = static_cast<int>(points.size()) - 1;
  for (int s = 0; s < segments; ++s) {
    faces.emplace_back(north, ring(num_rings - 1, s), ring(num_rings - 1, s + 1));
  }
  TriangleMesh mesh;
  mesh.vertices.resize(static_cast<int>(points.size()), 3);
  for (size_t i = 0; i < points.size(); ++i) mesh.vertices.row(i) = points[i].transpose();
  mesh.faces.resize(static_cast<int>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i) mesh.faces.row(i) = faces[i].transpose();
  return mesh;
}

TriangleMesh Concatenate(const std::vector<TriangleMesh>& meshes) {
  TriangleMesh out;
  int nv = 0, nf = 0;
  for (const auto& m : meshes) {
    nv += m.NumVertices();
    nf += m.NumFaces();
  }
  out.vertices.resize(nv, 3);
  out.faces.resize(nf, 3);
  int v = 0, f = 0;
  for (const auto& m : meshes) {
    out.vertices.middleRows(v, m.NumVertices()) = m.vertices;
    out.faces.middleRows(f, m.NumFaces()) = m.faces.array() + v;
    v += m.NumVertices();
    f += m.NumFaces();
  }
  return out;
}

/// Enclosed volume by the divergence theorem (closed, outward faces).
double Volume(const TriangleMesh& mesh) {
  double volume = 0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0)).transpose();
    const Eigen::Vector3d b = mesh.vertices.row(mesh.faces(f, 1)).transpose();
    const Eigen::Vector3d c = mesh.vertices.row(mesh.faces(f, 2)).transpose();
    volume += a.dot(b.cross(c)) / 6.0;
  }
  return volume;
}

/// Genus of a closed mesh of one component, from V - E + F with the edges
/// counted.
int Genus(const SkeletonMeshVertices& vertices, const SkeletonMeshFaces& faces) {
  std::vector<std::pair<int, int>> edges;
  for (int f = 0; f < faces.rows(); ++f) {
    for (int c = 0; c < 3; ++c) {
      const int a = faces(f, c), b = faces(f, (c + 1) % 3);
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  const long long euler = static_cast<long long>(vertices.rows()) -
                          static_cast<long long>(edges.size()) + faces.rows();
  return static_cast<int>((2 - euler) / 2);
}

/// The mesh without the faces whose centroid is within `radius` of `centre`.
TriangleMesh WithHole(const TriangleMesh& mesh, const Eigen::Vector3d& centre, double radius) {
  std::vector<int> keep;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d centroid = (mesh.vertices.row(mesh.faces(f, 0)) +
                                      mesh.vertices.row(mesh.faces(f, 1)) +
                                      mesh.vertices.row(mesh.faces(f, 2)))
                                         .transpose() /
                                     3.0;
    if ((centroid - centre).norm() > radius) keep.push_back(f);
  }
  TriangleMesh out;
  out.vertices = mesh.vertices;
  out.faces.resize(static_cast<int>(keep.size()), 3);
  for (size_t i = 0; i < keep.size(); ++i) out.faces.row(i) = mesh.faces.row(keep[i]);
  return out;
}

/// The mesh vertex farthest along `direction` among those within `band` of
/// the plane through `at` normal to `across`.
Eigen::Vector3d SurfacePoint(const TriangleMesh& mesh, const Eigen::Vector3d& at,
                             const Eigen::Vector3d& across, const Eigen::Vector3d& direction,
                             double band) {
  double best = -1e18;
  Eigen::Vector3d point = at;
  for (int v = 0; v < mesh.NumVertices(); ++v) {
    const Eigen::Vector3d p = mesh.vertices.row(v).transpose();
    if (std::abs((p - at).dot(across)) > band) continue;
    if ((p - at).cross(across).norm() > 0.25) continue;  // this part of the body only
    const double score = (p - at).dot(direction);
    if (score > best) {
      best = score;
      point = p;
    }
  }
  return point;
}

std::vector<Target> HumanTargets(const SyntheticHuman& human) {
  std::vector<Target> targets;
  for (const Extremity& e : human.extremities) targets.push_back({e.name, e.tip, e.centre});
  return targets;
}

/// The repaired mesh's skeleton has one tree whose five leaves match the
/// targets one to one (within tip_reach of the tip or centre_reach of the
/// centre); as in skeleton_test.cc's HumanTest.
/// With report_only, prints what it finds and asserts only that the skeleton
/// and a tree exist.
void ExpectFiveLeaves(const MeshRepairResult& repaired, const std::vector<Target>& targets,
                      double tip_reach = 0.09, double centre_reach = 0.04,
                      bool report_only = false) {
  const CurveSkeleton skeleton = ComputeCurveSkeleton(repaired.vertices, repaired.faces);
  const auto trees = SkeletonToTrees(skeleton);
  ASSERT_FALSE(trees.empty());
  std::vector<Eigen::Vector3d> leaves;
  for (const TreeVertex& vertex : trees[0].tree.Vertices()) {
    if (vertex.label == "leaf") {
      leaves.emplace_back((*vertex.position)[0], (*vertex.position)[1], (*vertex.position)[2]);
    }
  }
  if (leaves.size() != targets.size()) {
    std::cout << "  " << leaves.size() << " leaves:\n";
    for (const auto& leaf : leaves) std::cout << "  leaf at " << leaf.transpose() << "\n";
  }
  if (!report_only) ASSERT_EQ(leaves.size(), targets.size());
  std::vector<bool> taken(leaves.size(), false);
  for (const Target& target : targets) {
    int best = -1;
    double best_score = 1e18;
    for (size_t l = 0; l < leaves.size(); ++l) {
      const double score = std::min((leaves[l] - target.tip).norm() / tip_reach,
                                    (leaves[l] - target.centre).norm() / centre_reach);
      if (score < best_score) {
        best_score = score;
        best = static_cast<int>(l);
      }
    }
    std::cout << "  " << target.name << ": leaf " << 100 * (leaves[best] - target.tip).norm()
              << " cm from the tip, " << 100 * (leaves[best] - target.centre).norm()
              << " cm from the centre" << (best_score < 1.0 ? "" : " (not found)")
              << (taken[best] ? " (shared)" : "") << "\n";
    if (!report_only) {
      EXPECT_LT(best_score, 1.0) << target.name;
      EXPECT_FALSE(taken[best]) << target.name << " shares its leaf";
    }
    taken[best] = true;
  }
}

/// The result is a repaired mesh that keeps the body.
void ExpectKeepsBody(const MeshRepairResult& result, double true_volume, int true_genus,
                     double volume_tolerance) {
  std::cout << "  " << RepairSummary(result) << "; " << result.vertices.rows()
            << " vertices, " << 1000 * result.seconds << " ms\n";
  ASSERT_TRUE(result.failure.empty()) << result.failure;
  const MeshPreconditions check = CheckSkeletonPreconditions(result.vertices, result.faces);
  ASSERT_TRUE(check.Ok()) << check.message;
  EXPECT_LT(result.lost_area_fraction, kMaxLostAreaFraction);
  EXPECT_NO_THROW(ThrowIfRepairLostTooMuch(result, "body.obj"));
  TriangleMesh mesh{result.vertices, result.faces};
  const double volume = Volume(mesh);
  EXPECT_NEAR(volume, true_volume, volume_tolerance * true_volume)
      << "volume " << volume << " (true " << true_volume << "), outward faces";
  EXPECT_NEAR(result.volume, volume, 1e-9 * std::abs(volume));
  EXPECT_EQ(Genus(result.vertices, result.faces), true_genus);
  EXPECT_EQ(result.genus, true_genus);
  EXPECT_FALSE(result.steps.empty());
}

SyntheticHuman Body(const std::string& pose) {
  SyntheticHumanOptions options;
  options.grid_spacing = 0.013;  // about 5k vertices
  return MakeSyntheticHuman(NamedPose(pose), BodyShape(), options);
}

class HoleTest : public ::testing::TestWithParam<double> {};

// A hole of the given diameter in the chest, faces removed (the vertices
// stay, unreferenced).
TEST_P(HoleTest, FilledWithTheBodyKept) {
  const double diameter = GetParam();
  const SyntheticHuman human = Body("apose");
  const Eigen::Vector3d chest =
      0.5 * (human.FindJoint("spine") + human.FindJoint("neck"));
  const Eigen::Vector3d centre = SurfacePoint(human.mesh, chest, human.up, human.facing, 0.02);
  const TriangleMesh open = WithHole(human.mesh, centre, diameter / 2);
  ASSERT_LT(open.NumFaces(), human.mesh.NumFaces());
  ASSERT_FALSE(CheckSkeletonPreconditions(open.vertices, open.faces).Ok());
  std::cout << diameter * 100 << " cm hole, " << human.mesh.NumFaces() - open.NumFaces()
            << " faces removed\n";
  const MeshRepairResult result = RepairMeshForSkeleton(open.vertices, open.faces);
  ExpectKeepsBody(result, Volume(human.mesh), 0, 0.01);
  EXPECT_EQ(result.holes_filled, 1);
  EXPECT_FALSE(result.wrapped);
  EXPECT_LT(result.lost_area_fraction, 1e-3);
  ExpectFiveLeaves(result, HumanTargets(human));
}

INSTANTIATE_TEST_SUITE_P(Diameters, HoleTest, ::testing::Values(0.04, 0.08, 0.16));

TEST(MeshRepairTest, ThreeHolesAtOnce) {
  const SyntheticHuman human = Body("walking");
  const Eigen::Vector3d chest =
      0.5 * (human.FindJoint("spine") + human.FindJoint("neck"));
  TriangleMesh open = WithHole(
      human.mesh, SurfacePoint(human.mesh, chest, human.up, human.facing, 0.02), 0.08);
  open = WithHole(open, SurfacePoint(human.mesh, chest, human.up, -human.facing, 0.02), 0.04);
  const Eigen::Vector3d knee = human.FindJoint("left_knee");
  open = WithHole(open, SurfacePoint(human.mesh, knee, human.up, human.left, 0.02), 0.02);
  const MeshRepairResult result = RepairMeshForSkeleton(open.vertices, open.faces);
  ExpectKeepsBody(result, Volume(human.mesh), 0, 0.01);
  EXPECT_EQ(result.holes_filled, 3);
  ExpectFiveLeaves(result, HumanTargets(human));
}

/// A robot of 10 rigid closed capsules that overlap at the joints, in the
/// T-pose of a generated subject; truth: the capsules' far ends.
struct Robot {
  TriangleMesh mesh;
  std::vector<Target> targets;
  double volume = 0;  // of the union of the polygonal capsules, sampled
};

Robot TenPartRobot() {
  const SyntheticHuman human = Body("tpose");
  const auto j = [&](const std::string& name) { return human.FindJoint(name); };
  struct Piece {
    Eigen::Vector3d a, b;
    double r;
  };
  const Eigen::Vector3d up = human.up;
  const Eigen::Vector3d head_top = human.FindExtremity("head").tip;
  std::vector<Piece> pieces = {
      {j("head") + 0.06 * up, head_top - 0.09 * up, 0.09},           // head
      {j("pelvis"), j("neck"), 0.13},                                // trunk
      // Upper arms, from inside the trunk.
      {j("left_shoulder") - 0.1 * human.left, j("left_elbow"), 0.05},
      {j("right_shoulder") + 0.1 * human.left, j("right_elbow"), 0.05},
      {j("left_elbow"), human.FindExtremity("left_hand").tip, 0.04},  // forearm + hand
      {j("right_elbow"), human.FindExtremity("right_hand").tip, 0.04},
      {j("left_hip"), j("left_knee"), 0.06},                         // thighs
      {j("right_hip"), j("right_knee"), 0.06},
      {j("left_knee"), j("left_ankle"), 0.05},                       // shins
      {j("right_knee"), j("right_ankle"), 0.05},
  };
  Robot robot;
  std::vector<TriangleMesh> meshes;
  for (const Piece& p : pieces) meshes.push_back(CapsuleMesh(p.a, p.b, p.r));
  robot.mesh = Concatenate(meshes);
  // Far ends of the head, hands and shins; centres: of the capsule's
  // segment (the flow ends a round part near its centre).
  const int ends[5] = {0, 4, 5, 8, 9};
  const char* names[5] = {"head", "left_hand", "right_hand", "left_foot", "right_foot"};
  for (int e = 0; e < 5; ++e) {
    const Piece& p = pieces[ends[e]];
    const Eigen::Vector3d axis = (p.b - p.a).normalized();
    robot.targets.push_back({names[e], p.b + p.r * axis, 0.5 * (p.a + p.b)});
  }
  // Volume of the union of the analytic capsules on a 1 cm grid (the
  // polygons are inscribed: about 1% less).
  const Eigen::Vector3d lo = robot.mesh.vertices.colwise().minCoeff().transpose();
  const Eigen::Vector3d hi = robot.mesh.vertices.colwise().maxCoeff().transpose();
  const double h = 0.01;
  long long inside = 0;
  for (double x = lo.x() + h / 2; x < hi.x(); x += h) {
    for (double y = lo.y() + h / 2; y < hi.y(); y += h) {
      for (double z = lo.z() + h / 2; z < hi.z(); z += h) {
        const Eigen::Vector3d q(x, y, z);
        for (const Piece& p : pieces) {
          const Eigen::Vector3d ab = p.b - p.a;
          const double t = std::clamp((q - p.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
          if ((q - p.a - t * ab).norm() <= p.r) {
            ++inside;
            break;
          }
        }
      }
    }
  }
  robot.volume = inside * h * h * h;
  return robot;
}

TEST(MeshRepairTest, TenRigidPartsAreMergedIntoOneBody) {
  const Robot robot = TenPartRobot();
  const MeshPreconditions before = CheckSkeletonPreconditions(robot.mesh.vertices,
                                                              robot.mesh.faces);
  ASSERT_EQ(before.failed, MeshPrecondition::kSeveralComponents);
  const MeshRepairResult result = RepairMeshForSkeleton(robot.mesh.vertices, robot.mesh.faces);
  ExpectKeepsBody(result, robot.volume, 0, 0.05);
  EXPECT_EQ(result.input_parts, 10);
  EXPECT_EQ(result.parts_merged, 10);
  EXPECT_EQ(result.parts_dropped, 0);
  EXPECT_FALSE(result.wrapped);  // closed parts that overlap: their union
  ExpectFiveLeaves(result, robot.targets);

  // Same bytes on a second run.
  const MeshRepairResult again = RepairMeshForSkeleton(robot.mesh.vertices, robot.mesh.faces);
  EXPECT_EQ(again.vertices, result.vertices);
  EXPECT_EQ(again.faces, result.faces);
  EXPECT_EQ(again.steps, result.steps);
  EXPECT_EQ(again.lost_area_fraction, result.lost_area_fraction);
}

/// A square frame of four capsules of radius r along the sides of a square
/// of side `side` in the z = 0 plane, each reaching r / 2 past the corners
/// (so that no two caps coincide); with its volume (of the analytic
/// capsules, sampled on a 2 mm grid).
std::pair<TriangleMesh, double> SquareFrame(double side, double r) {
  const Eigen::Vector3d corners[4] = {{0, 0, 0}, {side, 0, 0}, {side, side, 0}, {0, side, 0}};
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> segments;
  std::vector<TriangleMesh> meshes;
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector3d a = corners[c], b = corners[(c + 1) % 4];
    const Eigen::Vector3d d = (b - a).normalized();
    segments.emplace_back(a - 0.5 * r * d, b + 0.5 * r * d);
    meshes.push_back(CapsuleMesh(segments.back().first, segments.back().second, r, 32));
  }
  const TriangleMesh mesh = Concatenate(meshes);
  const Eigen::Vector3d lo = mesh.vertices.colwise().minCoeff().transpose();
  const Eigen::Vector3d hi = mesh.vertices.colwise().maxCoeff().transpose();
  const double h = 0.002;
  long long inside = 0;
  for (double x = lo.x() + h / 2; x < hi.x(); x += h) {
    for (double y = lo.y() + h / 2; y < hi.y(); y += h) {
      for (double z = lo.z() + h / 2; z < hi.z(); z += h) {
        const Eigen::Vector3d q(x, y, z);
        for (const auto& [a, b] : segments) {
          const double t = std::clamp((q - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
          if ((q - a - t * (b - a)).norm() <= r) {
            ++inside;
            break;
          }
        }
      }
    }
  }
  return {mesh, inside * h * h * h};
}

/// Options of the ring tests: a wrap of alpha 0.02 of the diagonal (a
/// tenth of the default's cost).
MeshRepairOptions RingOptions() {
  MeshRepairOptions options;
  options.wrap_alpha = 0.02;
  options.wrap_offset = 0.001;
  return options;
}

// Four capsules in a square frame whose hole (1 cm across) is narrower than
// the wrap closes (alpha 0.02 of the diagonal: 6.9 mm, gaps up to about
// 1.4 cm): the union that closes the ring makes a handle no capsule had; it
// is replaced by the alpha wrap of its two pieces, which fills the hole.
TEST(MeshRepairTest, NarrowRingOfPartsIsClosed) {
  const auto [mesh, volume] = SquareFrame(0.1, 0.045);
  const MeshRepairResult result = RepairMeshForSkeleton(mesh.vertices, mesh.faces, RingOptions());
  std::cout << "  " << RepairSummary(result) << "; " << result.vertices.rows() << " vertices, "
            << 1000 * result.seconds << " ms\n";
  ASSERT_TRUE(result.failure.empty()) << result.failure;
  ASSERT_TRUE(CheckSkeletonPreconditions(result.vertices, result.faces).Ok());
  EXPECT_EQ(result.parts_merged, 4);
  EXPECT_EQ(result.rings_wrapped, 1);
  EXPECT_FALSE(result.wrapped);  // the union, with one wrap of two pieces
  EXPECT_EQ(Genus(result.vertices, result.faces), 0);
  EXPECT_EQ(result.genus, 0);
  EXPECT_LT(result.lost_area_fraction, 1e-3);
  EXPECT_NEAR(result.volume, volume, 0.03 * volume);  // plus the hole, less the polygons
}

// The same frame with a hole of 24 cm: the wrap of the two pieces keeps the
// handle, so the union keeps it too (a loop of the body, as a hand on the
// hip makes): genus 1, the exact union, no wrap.
TEST(MeshRepairTest, WideRingOfPartsIsKept) {
  const auto [mesh, volume] = SquareFrame(0.3, 0.03);
  const MeshRepairResult result = RepairMeshForSkeleton(mesh.vertices, mesh.faces, RingOptions());
  std::cout << "  " << RepairSummary(result) << "; " << result.vertices.rows() << " vertices, "
            << 1000 * result.seconds << " ms\n";
  ASSERT_TRUE(result.failure.empty()) << result.failure;
  ASSERT_TRUE(CheckSkeletonPreconditions(result.vertices, result.faces).Ok());
  EXPECT_EQ(result.parts_merged, 4);
  EXPECT_EQ(result.rings_wrapped, 0);
  EXPECT_FALSE(result.wrapped);
  EXPECT_EQ(Genus(result.vertices, result.faces), 1);
  EXPECT_EQ(result.genus, 1);
  EXPECT_EQ(result.lost_area_fraction, 0.0);
  EXPECT_NEAR(result.volume, volume, 0.02 * volume);  // the polygons are inscribed
}

// Copies of faces (some reversed) and fins: triangles on an edge of the
// body with a third vertex 3 cm out, so that the edge has three faces.
TEST(MeshRepairTest, DuplicateFacesAndNonManifoldEdgesAreRemoved) {
  const SyntheticHuman human = Body("apose");
  const TriangleMesh& body = human.mesh;
  const int nf = body.NumFaces();
  const int num_copies = 200, num_fins = 6;
  TriangleMesh broken;
  broken.vertices.resize(body.NumVertices() + num_fins, 3);
  broken.vertices.topRows(body.NumVertices()) = body.vertices;
  broken.faces.resize(nf + num_copies + num_fins, 3);
  broken.faces.topRows(nf) = body.faces;
  for (int k = 0; k < num_copies; ++k) {
    const int f = (k * 7919) % nf;
    broken.faces.row(nf + k) = body.faces.row(f);
    if (k % 2) std::swap(broken.faces(nf + k, 0), broken.faces(nf + k, 1));
  }
  for (int k = 0; k < num_fins; ++k) {
    const int f = (k * 104729 + 11) % nf;
    const Eigen::Vector3d a = body.vertices.row(body.faces(f, 0)).transpose();
    const Eigen::Vector3d b = body.vertices.row(body.faces(f, 1)).transpose();
    const Eigen::Vector3d c = body.vertices.row(body.faces(f, 2)).transpose();
    const Eigen::Vector3d normal = (b - a).cross(c - a).normalized();
    const int v = body.NumVertices() + k;
    broken.vertices.row(v) = (0.5 * (a + b) + 0.03 * normal).transpose();
    broken.faces.row(nf + num_copies + k) << body.faces(f, 1), body.faces(f, 0), v;
  }
  const MeshPreconditions before = CheckSkeletonPreconditions(broken.vertices, broken.faces);
  ASSERT_FALSE(before.Ok());
  ASSERT_GE(before.num_nonmanifold_edges, num_fins) << before.message;
  const MeshRepairResult result = RepairMeshForSkeleton(broken.vertices, broken.faces);
  ExpectKeepsBody(result, Volume(body), 0, 0.005);
  EXPECT_EQ(result.duplicate_faces_removed, num_copies);
  EXPECT_GT(result.nonmanifold_vertices_split, 0);
  EXPECT_FALSE(result.wrapped);
  EXPECT_LT(result.lost_area_fraction, 0.01);
  ExpectFiveLeaves(result, HumanTargets(human));
}

/// Two eyes: spheres of radius 1.2 cm whose centres are `depth` behind the
/// head's front surface, 3 cm either side of the midline.
TriangleMesh WithEyes(const SyntheticHuman& human, double depth) {
  const Extremity& head = human.FindExtremity("head");
  std::vector<TriangleMesh> meshes = {human.mesh};
  for (int side = -1; side <= 1; side += 2) {
    // The frontmost vertex at the eye's height and side.
    Eigen::Vector3d front = head.centre;
    double best = -1e18;
    for (int v = 0; v < human.mesh.NumVertices(); ++v) {
      const Eigen::Vector3d p = human.mesh.vertices.row(v).transpose() - head.centre;
      if (std::abs(p.dot(human.up)) > 0.015 || std::abs(p.dot(human.left) - side * 0.03) > 0.01 ||
          p.norm() > 0.2) {
        continue;
      }
      if (p.dot(human.facing) > best) {
        best = p.dot(human.facing);
        front = head.centre + p;
      }
    }
    const Eigen::Vector3d centre = front - depth * human.facing;
    meshes.push_back(CapsuleMesh(centre, centre + 1e-3 * human.left, 0.012, 16));
  }
  return Concatenate(meshes);
}

TEST(MeshRepairTest, EyesInsideTheHeadAreDropped) {
  const SyntheticHuman human = Body("apose");
  const TriangleMesh mesh = WithEyes(human, 0.025);
  const MeshRepairResult result = RepairMeshForSkeleton(mesh.vertices, mesh.faces);
  ExpectKeepsBody(result, Volume(human.mesh), 0, 1e-9);
  EXPECT_EQ(result.parts_enclosed_dropped, 2);
  EXPECT_FALSE(result.wrapped);
  EXPECT_EQ(result.vertices.rows(), human.mesh.vertices.rows());  // the body as it was
  EXPECT_EQ(result.faces.rows(), human.mesh.faces.rows());
  EXPECT_EQ(result.lost_area_fraction, 0.0);
  ExpectFiveLeaves(result, HumanTargets(human));
}

TEST(MeshRepairTest, EyesThroughTheHeadAreUnited) {
  const SyntheticHuman human = Body("apose");
  const TriangleMesh mesh = WithEyes(human, 0.004);  // 8 mm out
  const MeshRepairResult result = RepairMeshForSkeleton(mesh.vertices, mesh.faces);
  ExpectKeepsBody(result, Volume(human.mesh), 0, 0.01);
  EXPECT_EQ(result.parts_merged, 3);
  EXPECT_FALSE(result.wrapped);  // closed parts that overlap: their union
  ExpectFiveLeaves(result, HumanTargets(human));
}

// Eyes 3 mm in front of the face: no union joins them; the alpha wrap
// does.
TEST(MeshRepairTest, EyesBeforeTheHeadAreWrapped) {
  const SyntheticHuman human = Body("apose");
  const TriangleMesh mesh = WithEyes(human, -0.015);
  const MeshRepairResult result = RepairMeshForSkeleton(mesh.vertices, mesh.faces);
  ExpectKeepsBody(result, Volume(human.mesh), 0, 0.05);
  EXPECT_EQ(result.parts_merged, 3);
  EXPECT_TRUE(result.wrapped);
  ExpectFiveLeaves(result, HumanTargets(human));
}

// Two bodies 2 m apart: keeping one loses half the area; the caller's check
// refuses with one line that says so.
TEST(MeshRepairTest, LosingMoreThanFivePercentIsReported) {
  const SyntheticHuman human = Body("apose");
  TriangleMesh other = human.mesh;
  other.vertices.rowwise() += (2.0 * human.left).transpose();
  const TriangleMesh mesh = Concatenate({human.mesh, other});
  const MeshRepairResult result = RepairMeshForSkeleton(mesh.vertices, mesh.faces);
  std::cout << "  " << RepairSummary(result) << "\n";
  ASSERT_TRUE(result.failure.empty()) << result.failure;
  EXPECT_EQ(result.parts_dropped, 1);
  EXPECT_NEAR(result.lost_area_fraction, 0.5, 0.02);
  try {
    ThrowIfRepairLostTooMuch(result, "two.obj");
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_EQ(message.rfind("two.obj: mesh repair would lose 50% of the surface area", 0), 0u)
        << message;
    EXPECT_NE(message.find("more than 5%"), std::string::npos) << message;
  }
}

TEST(MeshRepairTest, ClosedBodyIsReturnedUnchanged) {
  const SyntheticHuman human = Body("apose");
  const MeshRepairResult result = RepairMeshForSkeleton(human.mesh.vertices, human.mesh.faces);
  EXPECT_TRUE(result.failure.empty());
  EXPECT_EQ(result.vertices, human.mesh.vertices);
  EXPECT_EQ(result.faces, human.mesh.faces);
  EXPECT_EQ(result.steps, std::vector<std::string>{"nothing to repair"});
  EXPECT_EQ(result.lost_area_fraction, 0.0);
  EXPECT_NEAR(result.volume, Volume(human.mesh), 1e-12);
  EXPECT_EQ(result.genus, 0);
}

TEST(MeshRepairTest, MalformedInputAndOptionsThrow) {
  SkeletonMeshVertices vertices(3, 3);
  vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  SkeletonMeshFaces faces(1, 3);
  faces << 0, 1, 5;
  EXPECT_THROW(RepairMeshForSkeleton(vertices, faces), std::invalid_argument);
  faces << 0, 1, 2;
  vertices(1, 1) = std::nan("");
  EXPECT_THROW(RepairMeshForSkeleton(vertices, faces), std::invalid_argument);
  MeshRepairOptions options;
  options.wrap_offset = options.wrap_alpha;
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("wrap_offset"), std::string::npos);
  // A single open triangle encloses nothing: a failure, not a throw.
  vertices(1, 1) = 0;
  const MeshRepairResult result = RepairMeshForSkeleton(vertices, faces);
  EXPECT_FALSE(result.failure.empty());
  EXPECT_THROW(ThrowIfRepairLostTooMuch(result, "tri.obj"), std::invalid_argument);
}

/// The inputs of the determinism tests: holes (filled; the capsule's
/// symmetric boundary gives hole triangulations of equal weight), rigid
/// parts (united), eyes in front of the face (wrapped) and, when the shared
/// data is there, the GDQuest mannequin's rest pose turned half a turn (all
/// three, and rings of parts closed by small wraps).
std::vector<std::pair<std::string, TriangleMesh>> RepairCases(bool with_wrap = true) {
  std::vector<std::pair<std::string, TriangleMesh>> cases;
  const TriangleMesh capsule =
      CapsuleMesh(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0.3, 0), 0.05, 32);
  cases.emplace_back("capsule with a hole",
                     WithHole(capsule, Eigen::Vector3d(0.05, 0.15, 0), 0.04));
  const SyntheticHuman human = Body("apose");
  const Eigen::Vector3d chest = 0.5 * (human.FindJoint("spine") + human.FindJoint("neck"));
  cases.emplace_back("16 cm hole",
                     WithHole(human.mesh,
                              SurfacePoint(human.mesh, chest, human.up, human.facing, 0.02),
                              0.08));
  cases.emplace_back("10 rigid parts", TenPartRobot().mesh);
  if (with_wrap) cases.emplace_back("eyes before the head", WithEyes(human, -0.015));
  const std::string mannequin =
      std::string(POSEINIT_SHARED_DATA) + "/mannequiny/mannequiny.obj";
  if (std::ifstream(mannequin)) {
    TriangleMesh turned = ReadMesh(mannequin);
    turned.vertices.col(0) *= -1;  // a half turn about the vertical, exactly
    turned.vertices.col(2) *= -1;
    cases.emplace_back("mannequin, turned", turned);
  }
  return cases;
}

void ExpectSameBytes(const MeshRepairResult& a, const MeshRepairResult& b,
                     const std::string& what) {
  EXPECT_EQ(a.failure, b.failure) << what;
  EXPECT_EQ(a.steps, b.steps) << what;
  ASSERT_EQ(a.vertices.rows(), b.vertices.rows()) << what;
  ASSERT_EQ(a.faces.rows(), b.faces.rows()) << what;
  EXPECT_TRUE(a.vertices == b.vertices) << what;
  EXPECT_TRUE(a.faces == b.faces) << what;
  EXPECT_EQ(a.lost_area_fraction, b.lost_area_fraction) << what;
}

/// Lays the heap out in one of 8 ways: free blocks of 0.5 to 32 KB between
/// kept ones, their size growing (even patterns) or falling with the
/// address, so that blocks allocated in turn land at rising or falling
/// addresses; the kept blocks are returned.
std::vector<std::vector<char>> ReshapeHeap(int pattern) {
  std::vector<std::vector<char>> holes, guards;
  for (int k = 0; k < 64; ++k) {
    holes.emplace_back(static_cast<size_t>(512 * (pattern % 2 ? 64 - k : k + 1) + 97 * pattern));
    guards.emplace_back(32);
  }
  for (int k = pattern / 2; k < 64; k += 1 + pattern / 2) std::vector<char>().swap(holes[k]);
  for (auto& hole : holes) guards.push_back(std::move(hole));
  return guards;
}

// The same input gives the same bytes whatever the process allocated
// before. CGAL's hole search over the 3D Delaunay triangulation of the
// boundary reports that triangulation's edges from their cell of least
// address, which changes with where the allocator puts the cells' blocks;
// corefinement and the alpha wrap write their output in address order.
// Before the repair avoided the one and put every intermediate mesh in a
// canonical order, the mannequin's rest pose filled a hole with 191 or 192
// vertices, and its repair (turned: evaluate's yaw180) changed with it: 5
// of these 8 heap layouts gave another mesh. Here each case is repaired
// again with the heap laid out in each of them (ReshapeHeap).
TEST(MeshRepairTest, SameBytesWhateverTheHeap) {
  for (const auto& [name, mesh] : RepairCases(/*with_wrap=*/false)) {
    const MeshRepairResult first = RepairMeshForSkeleton(mesh.vertices, mesh.faces);
    std::cout << "  " << name << ": " << RepairSummary(first) << "; " << first.vertices.rows()
              << " vertices, " << 1000 * first.seconds << " ms\n";
    for (int pattern = 0; pattern < 8; ++pattern) {
      const auto kept = ReshapeHeap(pattern);
      const MeshRepairResult again = RepairMeshForSkeleton(mesh.vertices, mesh.faces);
      ExpectSameBytes(again, first, name + ", heap pattern " + std::to_string(pattern));
    }
  }
}

// ... and whatever runs on other threads: every case on two threads at once,
// in opposite orders (evaluate repairs frames on --threads workers).
TEST(MeshRepairTest, SameBytesOnTwoThreadsAtOnce) {
  const auto cases = RepairCases();
  std::vector<MeshRepairResult> first;
  for (const auto& [name, mesh] : cases) {
    first.push_back(RepairMeshForSkeleton(mesh.vertices, mesh.faces));
  }
  std::vector<MeshRepairResult> forward(cases.size()), backward(cases.size());
  std::thread one([&] {
    for (size_t k = 0; k < cases.size(); ++k) {
      forward[k] = RepairMeshForSkeleton(cases[k].second.vertices, cases[k].second.faces);
    }
  });
  std::thread two([&] {
    for (size_t k = cases.size(); k-- > 0;) {
      backward[k] = RepairMeshForSkeleton(cases[k].second.vertices, cases[k].second.faces);
    }
  });
  one.join();
  two.join();
  for (size_t k = 0; k < cases.size(); ++k) {
    ExpectSameBytes(forward[k], first[k], cases[k].first + ", thread one");
    ExpectSameBytes(backward[k], first[k], cases[k].first + ", thread two");
  }
}

// The skeleton of a repaired mesh is the same whatever the heap and on two
// threads at once (ComputeCurveSkeleton orders CGAL's edge collapses by
// the edges' place in the mesh, not by address), checked as the repair is.
TEST(MeshRepairTest, SkeletonOfTheRepairSameWhateverTheHeap) {
  for (const auto& [name, mesh] : RepairCases(/*with_wrap=*/false)) {
    if (name != "mannequin, turned" && name != "10 rigid parts") continue;
    const MeshRepairResult repaired = RepairMeshForSkeleton(mesh.vertices, mesh.faces);
    ASSERT_TRUE(repaired.failure.empty()) << name;
    const CurveSkeleton first = ComputeCurveSkeleton(repaired.vertices, repaired.faces);
    std::vector<CurveSkeleton> others;
    for (int pattern = 0; pattern < 8; ++pattern) {
      const auto kept = ReshapeHeap(pattern);
      others.push_back(ComputeCurveSkeleton(repaired.vertices, repaired.faces));
    }
    CurveSkeleton one, two;
    std::thread a([&] { one = ComputeCurveSkeleton(repaired.vertices, repaired.faces); });
    std::thread b([&] { two = ComputeCurveSkeleton(repaired.vertices, repaired.faces); });
    a.join();
    b.join();
    others.push_back(one);
    others.push_back(two);
    std::cout << "  " << name << ": " << first.positions.size() << " skeleton vertices, "
              << first.edges.size() << " edges\n";
    for (size_t k = 0; k < others.size(); ++k) {
      const CurveSkeleton& again = others[k];
      const std::string what = name + (k < 8 ? ", heap pattern " + std::to_string(k)
                                              : ", thread " + std::to_string(k - 7));
      ASSERT_EQ(again.positions.size(), first.positions.size()) << what;
      EXPECT_EQ(again.positions, first.positions) << what;
      EXPECT_EQ(again.radius, first.radius) << what;
      EXPECT_EQ(again.mesh_vertices, first.mesh_vertices) << what;
      EXPECT_EQ(again.edges, first.edges) << what;
    }
  }
}

/// The mesh turned a quarter about the vertical axis, exactly (a
/// permutation of the coordinates with one sign changed): (x, y, z) ->
/// (z, y, -x).
SkeletonMeshVertices QuarterTurn(const SkeletonMeshVertices& vertices) {
  SkeletonMeshVertices turned(vertices.rows(), 3);
  turned.col(0) = vertices.col(2);
  turned.col(1) = vertices.col(1);
  turned.col(2) = -vertices.col(0);
  return turned;
}

/// Number of vertices of `a` with no vertex of `b` within `tolerance`, and
/// of faces of `a` that are not faces of `b` (through that matching).
std::pair<int, int> Mismatches(const MeshRepairResult& a, const MeshRepairResult& b,
                               double tolerance) {
  std::map<std::array<long long, 3>, std::vector<int>> cells;
  const auto cell = [&](const Eigen::RowVector3d& p) {
    return std::array<long long, 3>{static_cast<long long>(std::floor(p.x() / (4 * tolerance))),
                                    static_cast<long long>(std::floor(p.y() / (4 * tolerance))),
                                    static_cast<long long>(std::floor(p.z() / (4 * tolerance)))};
  };
  for (int i = 0; i < b.vertices.rows(); ++i) cells[cell(b.vertices.row(i))].push_back(i);
  std::vector<int> match(a.vertices.rows(), -1);
  int vertex_mismatches = 0;
  for (int i = 0; i < a.vertices.rows(); ++i) {
    const auto c = cell(a.vertices.row(i));
    for (long long dx = -1; dx <= 1 && match[i] < 0; ++dx) {
      for (long long dy = -1; dy <= 1 && match[i] < 0; ++dy) {
        for (long long dz = -1; dz <= 1 && match[i] < 0; ++dz) {
          const auto it = cells.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == cells.end()) continue;
          for (int j : it->second) {
            if ((a.vertices.row(i) - b.vertices.row(j)).norm() <= tolerance) match[i] = j;
          }
        }
      }
    }
    vertex_mismatches += match[i] < 0;
  }
  const auto key = [](std::array<int, 3> f) {
    std::rotate(f.begin(), std::min_element(f.begin(), f.end()), f.end());
    return f;
  };
  std::vector<std::array<int, 3>> b_faces;
  for (int f = 0; f < b.faces.rows(); ++f) b_faces.push_back(key({b.faces(f, 0), b.faces(f, 1), b.faces(f, 2)}));
  std::sort(b_faces.begin(), b_faces.end());
  int face_mismatches = 0;
  for (int f = 0; f < a.faces.rows(); ++f) {
    const std::array<int, 3> mapped{match[a.faces(f, 0)], match[a.faces(f, 1)], match[a.faces(f, 2)]};
    face_mismatches += std::min({mapped[0], mapped[1], mapped[2]}) < 0 ||
                       !std::binary_search(b_faces.begin(), b_faces.end(), key(mapped));
  }
  return {vertex_mismatches, face_mismatches};
}

// A turned copy gives the turned result where the repair's steps are
// rotation-equivariant: welding, hole filling (the exhaustive search over
// the boundary's triangles, refinement and fairing) and the union by
// corefinement depend on the geometry only, so the result is the turned
// result up to rounding (the union's vertices all are; where the points of
// a cut face are cocircular its triangulation may take other diagonals:
// 344 of the robot's 16.9k faces). The alpha wrap is not: its Delaunay
// triangulation starts from an axis-aligned box and carves along it, so a
// turned wrap (the eyes before the head; the mannequin's rings of finger
// segments) is another surface of the same body: same genus, volume within
// 1%.
TEST(MeshRepairTest, TurnedCopyGivesTheTurnedResult) {
  for (const auto& [name, mesh] : RepairCases()) {
    const MeshRepairResult result = RepairMeshForSkeleton(mesh.vertices, mesh.faces);
    const MeshRepairResult turned =
        RepairMeshForSkeleton(QuarterTurn(mesh.vertices), mesh.faces);
    ASSERT_TRUE(result.failure.empty()) << name << ": " << result.failure;
    ASSERT_TRUE(turned.failure.empty()) << name << ": " << turned.failure;
    MeshRepairResult expected = result;
    expected.vertices = QuarterTurn(result.vertices);
    const double size = (mesh.vertices.colwise().maxCoeff() - mesh.vertices.colwise().minCoeff()).norm();
    const auto [vertices_off, faces_off] = Mismatches(turned, expected, 1e-9 * size);
    std::cout << "  " << name << ": " << turned.vertices.rows() << " vertices turned, "
              << result.vertices.rows() << " as given; " << vertices_off << " vertices and "
              << faces_off << " faces not in the turned result\n";
    EXPECT_EQ(turned.genus, result.genus) << name;
    EXPECT_NEAR(turned.volume, result.volume, 0.01 * result.volume) << name;
    EXPECT_EQ(turned.steps.size(), result.steps.size()) << name;
    if (!result.wrapped && result.rings_wrapped == 0) {
      EXPECT_EQ(turned.vertices.rows(), result.vertices.rows()) << name;
      EXPECT_EQ(turned.faces.rows(), result.faces.rows()) << name;
      EXPECT_EQ(vertices_off, 0) << name;
      // The union's cut faces may be triangulated along other diagonals.
      if (result.parts_merged == 0) {
        EXPECT_EQ(faces_off, 0) << name;
      } else {
        EXPECT_LT(faces_off, 0.05 * result.faces.rows()) << name;
      }
    }
  }
}

// The GDQuest mannequin (59 parts, 118 boundary edges): the repair passes
// the preconditions and keeps the area; what it did, its time and the
// skeleton's leaves against the labels file's extremities are printed (for
// the report, not asserted: the labelling is the pipeline's business).
TEST(MeshRepairTest, Mannequin) {
  const std::string folder = std::string(POSEINIT_SHARED_DATA) + "/mannequiny/";
  for (const std::string name : {"mannequiny", "mannequiny_run_t0.15", "mannequiny_run_t0.45",
                                 "mannequiny_kick_t0.60"}) {
    std::ifstream labels_file(folder + name + "_joints.json");
    if (!labels_file) GTEST_SKIP() << "no " << folder << name << "_joints.json";
    const nlohmann::json labels = nlohmann::json::parse(labels_file)["labels"];
    const TriangleMesh mesh = ReadMesh(folder + name + ".obj");
    std::cout << name << ": " << mesh.NumVertices() << " vertices, "
              << CheckSkeletonPreconditions(mesh.vertices, mesh.faces).message << "\n";
    const MeshRepairResult result = RepairMeshForSkeleton(mesh.vertices, mesh.faces);
    ASSERT_TRUE(result.failure.empty()) << result.failure;
    std::cout << "  " << RepairSummary(result) << "; " << result.vertices.rows()
              << " vertices, genus " << result.genus << ", " << 1000 * result.seconds
              << " ms\n";
    ASSERT_TRUE(CheckSkeletonPreconditions(result.vertices, result.faces).Ok());
    EXPECT_LT(result.lost_area_fraction, kMaxLostAreaFraction);
    std::vector<Target> targets;
    for (const char* part : {"head", "left_hand", "right_hand", "left_foot", "right_foot"}) {
      const auto& tip = labels[part]["extremity_position"];
      const auto& centre = labels[part]["centroid"];
      targets.push_back({part, Eigen::Vector3d(tip[0], tip[1], tip[2]),
                         Eigen::Vector3d(centre[0], centre[1], centre[2])});
    }
    ExpectFiveLeaves(result, targets, 0.09, 0.04, /*report_only=*/true);
  }
}

}  // namespace
}  // namespace poseinit

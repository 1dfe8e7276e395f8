// Copyright poseinit authors. Meshes made fit for the skeleton: broken
// analytic shapes (holes, several parts, non-manifold edges) come back
// closed with the right volume; large ones come back near the target size,
// on the true surface and with the input's topology (generated bodies with
// hands and arms millimetres from the body keep every limb); small ones are
// subdivided; real meshes give skeleton trees.
#include "poseinit/pipeline/mesh_prep.h"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "../visualhull/test_meshes.h"
#include "poseinit/core/disjoint_sets.h"
#include "poseinit/pipeline/mesh_decimate.h"
#include "poseinit/skeleton/mcf_skeleton.h"
#include "poseinit/skeleton/skeleton_tree.h"
#include "poseinit/visualhull/mesh_check.h"
#include "poseinit/visualhull/mesh_io.h"
#include "poseinit/visualhull/surface.h"
#include "poseinit/visualhull/synthetic_human.h"

namespace poseinit {
namespace {

constexpr double kPi = 3.14159265358979323846;

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// An icosphere: the icosahedron subdivided `level` times, projected on the
/// sphere; closed, 2-manifold, outward-facing, 10 * 4^level + 2 vertices.
TriangleMesh Icosphere(int level, double radius, const Eigen::Vector3d& centre) {
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> points = {{-1, g, 0}, {1, g, 0},   {-1, -g, 0}, {1, -g, 0},
                                         {0, -1, g}, {0, 1, g},   {0, -1, -g}, {0, 1, -g},
                                         {g, 0, -1}, {g, 0, 1},   {-g, 0, -1}, {-g, 0, 1}};
  for (Eigen::Vector3d& p : points) p.normalize();
  std::vector<std::array<int, 3>> faces = {
      {0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},  {4, 9, 5},  {2, 4, 11},  {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int, int>, int> midpoint;
    auto middle = [&](int a, int b) {
      const std::pair<int, int> key(std::min(a, b), std::max(a, b));
      const auto found = midpoint.find(key);
      if (found != midpoint.end()) return found->second;
      points.push_back((points[a] + points[b]).normalized());
      return midpoint[key] = static_cast<int>(points.size()) - 1;
    };
    std::vector<std::array<int, 3>> finer;
    for (const auto& f : faces) {
      const int ab = middle(f[0], f[1]), bc = middle(f[1], f[2]), ca = middle(f[2], f[0]);
      finer.push_back({f[0], ab, ca});
      finer.push_back({f[1], bc, ab});
      finer.push_back({f[2], ca, bc});
      finer.push_back({ab, bc, ca});
    }
    faces = std::move(finer);
  }
  TriangleMesh mesh;
  mesh.vertices.resize(static_cast<int>(points.size()), 3);
  for (size_t i = 0; i < points.size(); ++i) {
    mesh.vertices.row(static_cast<int>(i)) = (centre + radius * points[i]).transpose();
  }
  mesh.faces.resize(static_cast<int>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f) {
    mesh.faces.row(static_cast<int>(f)) << faces[f][0], faces[f][1], faces[f][2];
  }
  return mesh;
}


using testing_meshes::Concatenate;

/// The mesh without the faces whose centroid has z above `z` (the vertices
/// stay, so some may become unreferenced).
TriangleMesh CutCap(const TriangleMesh& mesh, double z) {
  std::vector<int> kept;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    double centroid_z = 0;
    for (int k = 0; k < 3; ++k) centroid_z += mesh.vertices(mesh.faces(f, k), 2) / 3;
    if (centroid_z <= z) kept.push_back(f);
  }
  TriangleMesh cut;
  cut.vertices = mesh.vertices;
  cut.faces.resize(static_cast<int>(kept.size()), 3);
  for (size_t i = 0; i < kept.size(); ++i) cut.faces.row(static_cast<int>(i)) = mesh.faces.row(kept[i]);
  return cut;
}

bool PassesPreconditions(const TriangleMesh& mesh) {
  return CheckSkeletonPreconditions(mesh.vertices, mesh.faces).Ok();
}

double SphereVolume(double radius) { return 4.0 / 3.0 * kPi * radius * radius * radius; }

MeshPrepOptions Repair() {
  MeshPrepOptions options;
  options.repair = true;
  return options;
}

std::string ErrorOf(const TriangleMesh& mesh, const MeshPrepOptions& options) {
  try {
    PrepareMeshForSkeleton(mesh, "the_source.obj", options);
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "no exception";
}

TEST(MeshPrepTest, ClosedSmallMeshIsUsedAsIs) {
  const TriangleMesh sphere = Icosphere(4, 1.0, Eigen::Vector3d::Zero());  // 2562 vertices
  const PreparedMesh prepared = PrepareMeshForSkeleton(sphere, "sphere", Repair());
  EXPECT_FALSE(prepared.repaired);
  EXPECT_FALSE(prepared.reduced);
  EXPECT_FALSE(prepared.refined);
  EXPECT_TRUE(prepared.input_problem.empty()) << prepared.input_problem;
  EXPECT_EQ(prepared.mesh.NumVertices(), 2562);
  EXPECT_EQ(prepared.output_vertices, 2562);
  EXPECT_TRUE(prepared.mesh.vertices.isApprox(sphere.vertices));
}

TEST(MeshPrepTest, OpenMeshIsRefusedWithoutRepairNamingSourceAndProblem) {
  EXPECT_TRUE(MeshPrepOptions().repair) << "repair is the default";
  MeshPrepOptions no_repair;
  no_repair.repair = false;
  const TriangleMesh open = CutCap(Icosphere(3, 1.0, Eigen::Vector3d::Zero()), 0.99);
  const std::string message = ErrorOf(open, no_repair);
  EXPECT_NE(message.find("the_source.obj: the mesh is "), std::string::npos) << message;
  // The cap's vertices stay unreferenced, the first precondition to fail;
  // cut a mesh without them for the "open" message.
  const TriangleMesh cleaned = KeepFaces(open, std::vector<bool>(open.NumFaces(), true));
  const std::string open_message = ErrorOf(cleaned, no_repair);
  EXPECT_NE(open_message.find("open"), std::string::npos) << open_message;
  EXPECT_NE(open_message.find("repair is off"), std::string::npos) << open_message;
}

TEST(MeshPrepTest, EmptyMeshIsAClearError) {
  const TriangleMesh empty;
  for (const bool repair : {false, true}) {
    MeshPrepOptions options;
    options.repair = repair;
    const std::string message = ErrorOf(empty, options);
    EXPECT_NE(message.find("the_source.obj"), std::string::npos) << message;
    EXPECT_NE(message.find("empty"), std::string::npos) << message;
  }
  EXPECT_THROW(RemeshByVoxels(empty), std::invalid_argument);
  // Vertices but no faces, and faces of zero area.
  TriangleMesh points;
  points.vertices = Eigen::MatrixXd::Zero(3, 3);
  EXPECT_NE(ErrorOf(points, Repair()).find("empty"), std::string::npos);
  points.faces.resize(1, 3);
  points.faces << 0, 1, 2;
  EXPECT_NE(ErrorOf(points, Repair()).find("the_source.obj"), std::string::npos);
}

// A cap 2.3 voxels across closes at the default closing radius (or after
// one doubling); one 6 voxels across after the radius grows. Volume of the
// closing of a ball: the ball (within 5%: the erosion on a grid leaves a
// convex shape up to a few tenths of a voxel fatter, more at larger radii).
TEST(MeshPrepTest, SphereWithAHoleIsClosedWithTheRightVolume) {
  const double radius = 1.0;
  const TriangleMesh sphere = Icosphere(5, radius, Eigen::Vector3d::Zero());
  for (const double cap_z : {0.997, 0.98}) {
    const TriangleMesh open = CutCap(sphere, cap_z);
    ASSERT_FALSE(PassesPreconditions(open));
    MeshPrepOptions options = Repair();
    options.target_vertices = 5000;
    const PreparedMesh prepared = PrepareMeshForSkeleton(open, "open sphere", options);
    EXPECT_TRUE(prepared.repaired);
    EXPECT_FALSE(prepared.input_problem.empty());
    EXPECT_TRUE(PassesPreconditions(prepared.mesh)) << "cap above z = " << cap_z;
    const double volume = MeshVolume(prepared.mesh);
    std::cout << "cap above z = " << cap_z << ": " << prepared.output_vertices
              << " vertices, closing " << prepared.remesh_closing_radius
              << " voxels, volume / true " << volume / SphereVolume(radius) << ", "
              << 1000 * prepared.seconds << " ms\n";
    EXPECT_NEAR(volume / SphereVolume(radius), 1.0, 0.05) << "cap above z = " << cap_z;
  }
}

// Two unit spheres one radius apart: the union's volume is two balls less
// the lens, pi (4R + d)(2R - d)^2 / 12.
TEST(MeshPrepTest, OverlappingSpheresAsTwoComponentsBecomeOne) {
  const double r = 1.0, d = 1.0;
  const TriangleMesh two = Concatenate(Icosphere(4, r, Eigen::Vector3d::Zero()),
                                       Icosphere(4, r, Eigen::Vector3d(d, 0, 0)));
  ASSERT_EQ(CheckSkeletonPreconditions(two.vertices, two.faces).failed,
            MeshPrecondition::kSeveralComponents);
  const PreparedMesh prepared = PrepareMeshForSkeleton(two, "two spheres", Repair());
  EXPECT_TRUE(prepared.repaired);
  EXPECT_TRUE(PassesPreconditions(prepared.mesh));
  EXPECT_EQ(prepared.num_parts_dropped, 0);
  const double lens = kPi * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12;
  const double union_volume = 2 * SphereVolume(r) - lens;
  EXPECT_NEAR(MeshVolume(prepared.mesh) / union_volume, 1.0, 0.04);
}

TEST(MeshPrepTest, DisjointSpheresKeepTheLarger) {
  const TriangleMesh two = Concatenate(Icosphere(4, 0.5, Eigen::Vector3d(4, 0, 0)),
                                       Icosphere(4, 1.0, Eigen::Vector3d::Zero()));
  const VoxelRemeshResult remeshed = RemeshByVoxels(two);
  EXPECT_EQ(remeshed.num_parts, 2);
  EXPECT_EQ(remeshed.num_parts_dropped, 1);
  EXPECT_TRUE(PassesPreconditions(remeshed.mesh));
  for (int v = 0; v < remeshed.mesh.NumVertices(); ++v) {
    ASSERT_LT(remeshed.mesh.vertices.row(v).norm(), 1.2) << "vertex " << v;
  }
  EXPECT_NEAR(MeshVolume(remeshed.mesh) / SphereVolume(1.0), 1.0, 0.04);
  // The repair for the skeleton would drop the smaller sphere, a fifth of
  // the surface: refused, saying so.
  const std::string message = ErrorOf(two, Repair());
  EXPECT_NE(message.find("the_source.obj: the mesh is in several components"), std::string::npos)
      << message;
  EXPECT_NE(message.find("mesh repair would lose 20% of the surface area"), std::string::npos)
      << message;
}

// Two unit cubes sharing one edge (4 faces on it): non-manifold. A binary
// grid places each face within half a spacing, so the volume is within
// area * spacing / 2 of the truth (the closing adds far less around the
// shared edge, the blur takes a little off the corners).
TEST(MeshPrepTest, CubesSharingAnEdgeAreRepaired) {
  TriangleMesh cubes =
      Concatenate(testing_meshes::MakeBox(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1)),
                  testing_meshes::MakeBox(Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(2, 2, 1)));
  // Weld the shared edge: vertices (1, 1, 0) and (1, 1, 1) of the second
  // cube (its corners 0 and 4) are corners 3 and 7 of the first.
  for (int f = 0; f < cubes.NumFaces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      if (cubes.faces(f, k) == 8) cubes.faces(f, k) = 3;
      if (cubes.faces(f, k) == 12) cubes.faces(f, k) = 7;
    }
  }
  cubes = KeepFaces(cubes, std::vector<bool>(cubes.NumFaces(), true));
  ASSERT_EQ(cubes.NumVertices(), 14);
  ASSERT_EQ(CheckSkeletonPreconditions(cubes.vertices, cubes.faces).failed,
            MeshPrecondition::kNonManifold);
  const PreparedMesh prepared = PrepareMeshForSkeleton(cubes, "cubes", Repair());
  EXPECT_TRUE(prepared.repaired);
  EXPECT_TRUE(PassesPreconditions(prepared.mesh));
  const double volume = MeshVolume(prepared.mesh);
  const double spacing = std::sqrt(4.49 * 12 / (5000 / 0.4));
  std::cout << "cubes: volume " << volume << ", " << prepared.num_parts_dropped
            << " parts dropped\n";
  // One cube (the other dropped as a separate part) or both, joined.
  if (prepared.num_parts_dropped == 0) {
    EXPECT_NEAR(volume, 2.0, 12 * spacing / 2);
  } else {
    EXPECT_NEAR(volume, 1.0, 6 * spacing / 2);
  }
}

// 40962 vertices reduced to about 5000, every vertex near the true sphere
// (within 1.5 spacings of a voxel re-extraction, sqrt(4.49 * area / 12500);
// the decimation keeps input vertices, so it is on the sphere).
TEST(MeshPrepTest, LargeClosedMeshIsReducedOnTheTrueSurface) {
  const double radius = 0.5;
  const TriangleMesh sphere = Icosphere(6, radius, Eigen::Vector3d(0.1, 0.2, 0.3));
  ASSERT_EQ(sphere.NumVertices(), 40962);
  ASSERT_TRUE(PassesPreconditions(sphere));
  MeshPrepOptions options;  // no repair needed
  const PreparedMesh prepared = PrepareMeshForSkeleton(sphere, "sphere", options);
  EXPECT_TRUE(prepared.reduced);
  EXPECT_FALSE(prepared.repaired);
  EXPECT_TRUE(PassesPreconditions(prepared.mesh));
  EXPECT_NEAR(prepared.output_vertices, 5000, 1500);
  const double spacing = std::sqrt(4.49 * 4 * kPi * radius * radius / 12500);
  double worst = 0;
  for (int v = 0; v < prepared.mesh.NumVertices(); ++v) {
    const Eigen::Vector3d p = prepared.mesh.vertices.row(v).transpose();
    worst = std::max(worst, std::abs((p - Eigen::Vector3d(0.1, 0.2, 0.3)).norm() - radius));
  }
  std::cout << "40962 -> " << prepared.output_vertices << " vertices in "
            << 1000 * prepared.seconds << " ms, farthest vertex " << worst / spacing
            << " spacings off the sphere\n";
  EXPECT_LT(worst, 1.5 * spacing);
  // 0: never reduce.
  options.target_vertices = 0;
  const PreparedMesh kept = PrepareMeshForSkeleton(sphere, "sphere", options);
  EXPECT_FALSE(kept.reduced);
  EXPECT_EQ(kept.output_vertices, 40962);
}

TEST(MeshPrepTest, OptionsAreChecked) {
  MeshPrepOptions options;
  EXPECT_TRUE(options.Check());
  options.target_vertices = 10;
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("target_vertices"), std::string::npos) << why;
  VoxelRemeshOptions remesh;
  remesh.closing_radius = 0.1;
  EXPECT_FALSE(remesh.Check(&why));
  EXPECT_NE(why.find("closing_radius"), std::string::npos) << why;
}

// The benchmark: a generated subject of about 50k vertices to 5000.
TEST(MeshPrepTest, RemeshOfA50kVertexBodyIsFast) {
  SyntheticHumanOptions human_options;
  human_options.grid_spacing = 0.0041;
  const SyntheticHuman human =
      MakeSyntheticHuman(NamedPose("walking"), BodyShape(), human_options);
  const auto start = std::chrono::steady_clock::now();
  const VoxelRemeshResult remeshed = RemeshByVoxels(human.mesh);
  const double seconds = Seconds(start);
  std::cout << "RemeshByVoxels: " << human.mesh.NumVertices() << " vertices -> "
            << remeshed.mesh.NumVertices() << " in " << 1000 * seconds << " ms\n";
  RecordProperty("input_vertices", human.mesh.NumVertices());
  RecordProperty("remesh_ms", static_cast<int>(1000 * seconds));
  EXPECT_GT(human.mesh.NumVertices(), 40000);
  EXPECT_TRUE(PassesPreconditions(remeshed.mesh));
  EXPECT_NEAR(remeshed.mesh.NumVertices(), 5000, 1500);
  EXPECT_LT(seconds, 1.0);
}

std::vector<Eigen::Vector3d> LeafPositions(const WeightedTree& tree) {
  std::vector<Eigen::Vector3d> leaves;
  for (const TreeVertex& vertex : tree.Vertices()) {
    if (vertex.label == "leaf" && vertex.position) {
      leaves.emplace_back((*vertex.position)[0], (*vertex.position)[1], (*vertex.position)[2]);
    }
  }
  return leaves;
}

// Every mesh in the shared data set, prepared with repair, gives a skeleton
// tree with at least the five extremities as leaves. Known exception:
// greenman, a cartoon wider (2.7 m) than tall (2.0 m) with stubby limbs,
// whose skeleton has 2 or 3 end points as given and refined alike (a limit
// of the flow on that shape, not of the preparation); it must still pass
// the preconditions.
TEST(MeshPrepTest, SharedMeshesGiveSkeletonTreesAfterPreparation) {
  const std::filesystem::path root(POSEINIT_SHARED_DATA);
  const std::vector<std::string> names = {
      "makehuman/makehuman_body.obj",     "cesium_man/cesium_man.obj",
      "cesium_man/cesium_man_t0.50.obj",  "cesium_man/cesium_man_t1.00.obj",
      "cesium_man/cesium_man_t1.50.obj",  "rigged_figure/rigged_figure.obj",
      "rigged_figure/rigged_figure_t0.60.obj", "greenman/greenman.obj"};
  int found = 0;
  for (const std::string& name : names) {
    const std::filesystem::path path = root / name;
    if (!std::filesystem::exists(path)) continue;
    ++found;
    SCOPED_TRACE(name);
    const TriangleMesh mesh = ReadMesh(path.string());
    const MeshPreconditions given = CheckSkeletonPreconditions(mesh.vertices, mesh.faces);
    auto start = std::chrono::steady_clock::now();
    const VoxelRemeshResult remeshed = RemeshByVoxels(mesh);
    const double remesh_seconds = Seconds(start);
    const PreparedMesh prepared = PrepareMeshForSkeleton(mesh, name, Repair());
    ASSERT_TRUE(PassesPreconditions(prepared.mesh));
    start = std::chrono::steady_clock::now();
    const CurveSkeleton skeleton = ComputeCurveSkeleton(prepared.mesh.vertices, prepared.mesh.faces);
    const std::vector<SkeletonTree> trees = SkeletonToTrees(skeleton);
    const double skeleton_seconds = Seconds(start);
    ASSERT_FALSE(trees.empty());
    size_t most_leaves = 0;
    for (const SkeletonTree& tree : trees) {
      most_leaves = std::max(most_leaves, LeafPositions(tree.tree).size());
    }
    std::cout << name << ": " << mesh.NumVertices() << " vertices, as given "
              << (given.Ok() ? "passes" : "fails: " + given.message) << "; prepared "
              << (prepared.repaired ? "repaired " : "") << (prepared.reduced ? "reduced " : "")
              << prepared.output_vertices << " vertices in " << 1000 * prepared.seconds
              << " ms (RemeshByVoxels " << 1000 * remesh_seconds << " ms to "
              << remeshed.mesh.NumVertices() << "); skeleton + tree "
              << 1000 * skeleton_seconds << " ms, " << trees.size() << " candidate(s), "
              << most_leaves << " leaves\n";
    EXPECT_TRUE(PassesPreconditions(remeshed.mesh));
    if (name != "greenman/greenman.obj") EXPECT_GE(most_leaves, 5u);
  }
  if (found == 0) {
    GTEST_SKIP() << "no shared meshes under " << root << " (POSEINIT_SHARED_DATA)";
  }
}

// Distance from p to the triangle abc (Ericson, Real-Time Collision
// Detection, 5.1.5: the closest point by Voronoi regions).
double DistanceToTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  }
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) return std::min({ap.norm(), bp.norm(), cp.norm()});
  return (p - (a + vb / denom * ab + vc / denom * ac)).norm();
}

/// The mesh cut into parts by removing every face with a vertex inside one
/// of the balls (`radius` around each centre): per vertex, the part of the
/// faces left (-1 for a vertex of none). Balls at the shoulders and hips
/// cut a body into its four limbs and the trunk with the head, unless a
/// limb is joined to the body elsewhere (then fewer parts).
std::vector<int> PartsOutsideBalls(const TriangleMesh& mesh,
                                   const std::vector<Eigen::Vector3d>& centres, double radius,
                                   int* num_parts) {
  const int n = mesh.NumVertices();
  std::vector<bool> outside(n, true);
  for (int v = 0; v < n; ++v) {
    for (const Eigen::Vector3d& centre : centres) {
      if ((mesh.vertices.row(v).transpose() - centre).norm() < radius) outside[v] = false;
    }
  }
  std::vector<int> parent(n);
  for (int v = 0; v < n; ++v) parent[v] = v;
  std::vector<bool> used(n, false);
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const int a = mesh.faces(f, 0), b = mesh.faces(f, 1), c = mesh.faces(f, 2);
    if (!outside[a] || !outside[b] || !outside[c]) continue;
    used[a] = used[b] = used[c] = true;
    for (const int other : {b, c}) {
      const int ra = FindRoot(parent, a), ro = FindRoot(parent, other);
      if (ra != ro) parent[std::max(ra, ro)] = std::min(ra, ro);
    }
  }
  std::map<int, int> part_of_root;
  std::vector<int> part(n, -1);
  for (int v = 0; v < n; ++v) {
    if (!used[v]) continue;
    const int root = FindRoot(parent, v);
    const auto found = part_of_root.emplace(root, static_cast<int>(part_of_root.size()));
    part[v] = found.first->second;
  }
  *num_parts = static_cast<int>(part_of_root.size());
  return part;
}

/// The part of the vertex nearest to `point`.
int PartAt(const TriangleMesh& mesh, const std::vector<int>& part, const Eigen::Vector3d& point) {
  int best = -1;
  double best_distance = std::numeric_limits<double>::infinity();
  for (int v = 0; v < mesh.NumVertices(); ++v) {
    const double d = (mesh.vertices.row(v).transpose() - point).norm();
    if (part[v] >= 0 && d < best_distance) {
      best_distance = d;
      best = part[v];
    }
  }
  return best;
}

/// The smallest distance from a vertex of part `from` (those that
/// `select` accepts) to a face of part `to` (all three vertices in it);
/// `reach` when none is nearer than that (faces are bucketed in cells of
/// `reach`).
template <typename Select>
double GapBetweenParts(const TriangleMesh& mesh, const std::vector<int>& part, int from, int to,
                       double reach, Select select) {
  double gap = reach;
  std::map<std::array<int, 3>, std::vector<int>> cells;
  auto cell_of = [reach](const Eigen::Vector3d& p) {
    return std::array<int, 3>{static_cast<int>(std::floor(p.x() / reach)),
                              static_cast<int>(std::floor(p.y() / reach)),
                              static_cast<int>(std::floor(p.z() / reach))};
  };
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    if (part[mesh.faces(f, 0)] != to || part[mesh.faces(f, 1)] != to ||
        part[mesh.faces(f, 2)] != to) {
      continue;
    }
    Eigen::Vector3d lo = mesh.vertices.row(mesh.faces(f, 0)).transpose(), hi = lo;
    for (int k = 1; k < 3; ++k) {
      lo = lo.cwiseMin(mesh.vertices.row(mesh.faces(f, k)).transpose());
      hi = hi.cwiseMax(mesh.vertices.row(mesh.faces(f, k)).transpose());
    }
    const std::array<int, 3> first = cell_of(lo.array() - reach);
    const std::array<int, 3> last = cell_of(hi.array() + reach);
    for (int i = first[0]; i <= last[0]; ++i)
      for (int j = first[1]; j <= last[1]; ++j)
        for (int k = first[2]; k <= last[2]; ++k) cells[{i, j, k}].push_back(f);
  }
  for (int v = 0; v < mesh.NumVertices(); ++v) {
    const Eigen::Vector3d p = mesh.vertices.row(v).transpose();
    if (part[v] != from || !select(p)) continue;
    const auto found = cells.find(cell_of(p));
    if (found == cells.end()) continue;
    for (const int f : found->second) {
      gap = std::min(gap, DistanceToTriangle(p, mesh.vertices.row(mesh.faces(f, 0)).transpose(),
                                             mesh.vertices.row(mesh.faces(f, 1)).transpose(),
                                             mesh.vertices.row(mesh.faces(f, 2)).transpose()));
    }
  }
  return gap;
}

/// Genus (total) and parts from the face array (Euler characteristic).
std::pair<int, int> GenusAndParts(const TriangleMesh& mesh) {
  const MeshTopology topology = AnalyzeMesh(mesh);
  return {(2 * topology.num_components - topology.euler_characteristic) / 2,
          topology.num_components};
}

// A generated body standing with its arms hanging a few millimetres from
// the body (a scan's rest pose), fine enough (a 5 mm grid, a blend under
// 1 mm) that the gaps are open in the mesh itself.
struct NarrowGapBody {
  SyntheticHuman human;
  /// Per side (left, right): the hand (below the wrist) to the rest of the
  /// body, the rest of the arm (outside a ball at the shoulder) to the
  /// body, metres (at most kGapReach); 0 when the arm touches the body.
  std::array<double, 2> hand_gap = {0, 0};
  std::array<double, 2> arm_gap = {0, 0};
};

constexpr double kGapReach = 0.01;

NarrowGapBody MakeNarrowGapBody(const BodyPose& pose) {
  SyntheticHumanOptions options;
  options.height = 1.0;
  options.grid_spacing = 0.003;
  options.blend = 0.0005;
  NarrowGapBody body;
  body.human = MakeSyntheticHuman(pose, BodyShape(), options);
  const SyntheticHuman& human = body.human;
  // Cut at the shoulders: each arm is a part unless it touches the body.
  int num_parts = 0;
  const std::vector<int> part = PartsOutsideBalls(
      human.mesh, {human.FindJoint("left_shoulder"), human.FindJoint("right_shoulder")},
      0.06 * human.height, &num_parts);
  const int trunk = PartAt(human.mesh, part, human.FindExtremity("head").tip);
  for (int s = 0; s < 2; ++s) {
    const std::string side = s == 0 ? "left" : "right";
    const int arm = PartAt(human.mesh, part, human.FindExtremity(side + "_hand").tip);
    if (arm == trunk) continue;
    const double wrist = human.FindJoint(side + "_wrist").dot(human.up);
    body.hand_gap[s] = GapBetweenParts(human.mesh, part, arm, trunk, kGapReach,
                                       [&](const Eigen::Vector3d& p) {
                                         return p.dot(human.up) < wrist;
                                       });
    body.arm_gap[s] = GapBetweenParts(human.mesh, part, arm, trunk, kGapReach,
                                      [&](const Eigen::Vector3d& p) {
                                        return p.dot(human.up) >= wrist;
                                      });
  }
  return body;
}

// For every extremity, the leaf of `tree` nearest to its true tip; true
// when each is within `tolerance` and no two extremities share one.
bool OneLeafPerExtremity(const WeightedTree& tree, const SyntheticHuman& human, double tolerance,
                         std::string* why) {
  const std::vector<Eigen::Vector3d> leaves = LeafPositions(tree);
  std::vector<int> used(leaves.size(), 0);
  bool ok = true;
  for (const Extremity& extremity : human.extremities) {
    int best = -1;
    double best_distance = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < leaves.size(); ++i) {
      const double d = (leaves[i] - extremity.tip).norm();
      if (d < best_distance) {
        best_distance = d;
        best = static_cast<int>(i);
      }
    }
    *why += extremity.name + " " + std::to_string(best_distance / human.height) + " h; ";
    if (best < 0 || best_distance > tolerance || used[best]++) ok = false;
  }
  *why += std::to_string(leaves.size()) + " leaves";
  return ok;
}

// Some candidate tree of the prepared mesh's skeleton has one leaf per
// extremity, near its true tip (within 0.1 of the height, the scoring
// tolerance).
void ExpectLeafPerLimb(const TriangleMesh& mesh, const SyntheticHuman& human,
                       const std::string& what) {
  const CurveSkeleton skeleton = ComputeCurveSkeleton(mesh.vertices, mesh.faces);
  const std::vector<SkeletonTree> trees = SkeletonToTrees(skeleton);
  bool found = false;
  std::string report;
  for (const SkeletonTree& tree : trees) {
    std::string why;
    if (OneLeafPerExtremity(tree.tree, human, 0.1 * human.height, &why)) found = true;
    report += "\n  " + why;
  }
  std::cout << what << ": " << trees.size() << " candidate(s):" << report << "\n";
  EXPECT_TRUE(found) << what << ": no candidate tree has a leaf near every extremity:" << report;
}

// The left hand 2.5 mm from the (abducted) left thigh, the right arm 3 mm
// from the trunk, on a 1 m subject of 100k vertices (a 3 mm grid). A voxel
// re-extraction at 5000 vertices (a 6 mm grid) joins both; the edge
// collapse keeps the genus, the one part and a skeleton branch per limb.
TEST(MeshPrepTest, NarrowGapsSurviveTheReduction) {
  BodyPose pose;
  pose.left_arm.shoulder_abduction = 8;
  pose.left_leg.hip_abduction = 23;
  pose.right_arm.shoulder_abduction = 4.5;
  const NarrowGapBody body = MakeNarrowGapBody(pose);
  const SyntheticHuman& human = body.human;
  std::cout << "left hand " << 1000 * body.hand_gap[0] << " mm from the thigh, right arm "
            << 1000 * body.arm_gap[1] << " mm from the trunk, " << human.mesh.NumVertices()
            << " vertices\n";
  ASSERT_GE(body.hand_gap[0], 0.002);
  ASSERT_LE(body.hand_gap[0], 0.005);
  ASSERT_GE(body.arm_gap[1], 0.002);
  ASSERT_LE(body.arm_gap[1], 0.0045);
  const std::pair<int, int> input = GenusAndParts(human.mesh);
  ASSERT_EQ(input, std::make_pair(0, 1)) << "the limbs must be apart in the input";
  ASSERT_GT(human.mesh.NumVertices(), 5000);

  MeshPrepOptions decimate_only;
  decimate_only.voxels_first = false;
  const PreparedMesh prepared = PrepareMeshForSkeleton(human.mesh, "narrow gaps", decimate_only);
  std::cout << "prepared: " << prepared.method << ", " << prepared.input_vertices << " -> "
            << prepared.output_vertices << " vertices in " << 1000 * prepared.seconds << " ms\n";
  EXPECT_TRUE(prepared.reduced);
  EXPECT_FALSE(prepared.repaired);
  EXPECT_EQ(prepared.method, "decimated");
  EXPECT_TRUE(prepared.fallback.empty()) << prepared.fallback;
  EXPECT_LE(prepared.output_vertices, 5000);
  EXPECT_GE(prepared.output_vertices, 1000);
  EXPECT_TRUE(PassesPreconditions(prepared.mesh));
  EXPECT_EQ(GenusAndParts(prepared.mesh), input);
  EXPECT_EQ(prepared.input_genus, 0);
  EXPECT_EQ(prepared.output_genus, 0);
  EXPECT_EQ(prepared.input_parts, 1);
  EXPECT_EQ(prepared.output_parts, 1);
  ExpectLeafPerLimb(prepared.mesh, human, "decimated");

  // A smaller target keeps the topology too (its skeleton is not checked:
  // at 2500 vertices the right arm 3 mm from the trunk lost its branch in
  // the flow, with the genus and part unchanged).
  MeshPrepOptions small = decimate_only;
  small.target_vertices = 2500;
  const PreparedMesh smaller = PrepareMeshForSkeleton(human.mesh, "narrow gaps", small);
  EXPECT_EQ(smaller.method, "decimated");
  EXPECT_LE(smaller.output_vertices, 2500);
  EXPECT_EQ(GenusAndParts(smaller.mesh), input);

  // With the voxels first (the default), they are refused (they join the
  // hand and arm to the body) and the decimation is used.
  MeshPrepOptions voxels_first;
  const PreparedMesh tried = PrepareMeshForSkeleton(human.mesh, "narrow gaps", voxels_first);
  std::cout << "voxels first: " << tried.method << ", " << tried.fallback << "\n";
  EXPECT_EQ(tried.method, "decimated");
  EXPECT_NE(tried.fallback.find("the voxel re-extraction changed the topology"),
            std::string::npos)
      << tried.fallback;
  EXPECT_EQ(GenusAndParts(tried.mesh), input);
}

// Decimation is deterministic: the same bytes twice.
TEST(MeshPrepTest, DecimationIsDeterministic) {
  const SyntheticHuman human = MakeSyntheticHuman(NamedPose("walking"), BodyShape());
  DecimateOptions options;
  options.target_vertices = 3000;
  const auto start = std::chrono::steady_clock::now();
  const TriangleMesh first = DecimateMesh(human.mesh, options);
  std::cout << "DecimateMesh " << human.mesh.NumVertices() << " -> 3000: "
            << 1000 * Seconds(start) << " ms\n";
  const TriangleMesh second = DecimateMesh(human.mesh, options);
  EXPECT_EQ(first.NumVertices(), 3000);
  EXPECT_TRUE(first.vertices == second.vertices);
  EXPECT_TRUE(first.faces == second.faces);
  // Every kept vertex is an input vertex, unmoved.
  int unmoved = 0;
  for (int v = 0; v < first.NumVertices(); ++v) {
    for (int w = 0; w < human.mesh.NumVertices(); ++w) {
      if (first.vertices.row(v) == human.mesh.vertices.row(w)) {
        ++unmoved;
        break;
      }
    }
  }
  EXPECT_EQ(unmoved, first.NumVertices());
}

// A torus (genus 1) reduced keeps its hole; so does one refined.
TEST(MeshPrepTest, TorusKeepsItsGenus) {
  auto torus = [](int nu, int nv) {
    TriangleMesh mesh;
    mesh.vertices.resize(nu * nv, 3);
    mesh.faces.resize(2 * nu * nv, 3);
    for (int i = 0; i < nu; ++i) {
      for (int j = 0; j < nv; ++j) {
        const double u = 2 * kPi * i / nu, v = 2 * kPi * j / nv;
        mesh.vertices.row(i * nv + j) << (1 + 0.3 * std::cos(v)) * std::cos(u),
            (1 + 0.3 * std::cos(v)) * std::sin(u), 0.3 * std::sin(v);
        const int a = i * nv + j, b = ((i + 1) % nu) * nv + j, c = ((i + 1) % nu) * nv + (j + 1) % nv,
                  d = i * nv + (j + 1) % nv;
        mesh.faces.row(2 * a) << a, b, c;
        mesh.faces.row(2 * a + 1) << a, c, d;
      }
    }
    return mesh;
  };
  const TriangleMesh large = torus(200, 60);  // 12000 vertices
  ASSERT_TRUE(PassesPreconditions(large));
  ASSERT_EQ(GenusAndParts(large), std::make_pair(1, 1));
  MeshPrepOptions no_voxels;
  no_voxels.voxels_first = false;
  const PreparedMesh reduced = PrepareMeshForSkeleton(large, "torus", no_voxels);
  EXPECT_EQ(reduced.method, "decimated");
  EXPECT_EQ(GenusAndParts(reduced.mesh), std::make_pair(1, 1));
  EXPECT_EQ(reduced.input_genus, 1);
  EXPECT_EQ(reduced.output_genus, 1);
  const TriangleMesh small = torus(20, 8);  // 160 vertices
  const PreparedMesh refined = PrepareMeshForSkeleton(small, "torus", no_voxels);
  EXPECT_EQ(refined.method, "subdivided");
  EXPECT_TRUE(refined.refined);
  EXPECT_GE(refined.output_vertices, 1000);
  EXPECT_EQ(GenusAndParts(refined.mesh), std::make_pair(1, 1));
  EXPECT_TRUE(PassesPreconditions(refined.mesh));
}

// A coarse generated body (a T-pose on a 6 cm grid, 685 vertices) is
// subdivided (voxels_first off) to at least min_vertices (1000): the input's vertices stay first and unmoved, the
// surface is the same (midpoints of flat faces: the volume is unchanged),
// and the skeleton has a leaf per limb, with either scheme.
TEST(MeshPrepTest, CoarseBodyIsSubdividedOnItsOwnSurface) {
  SyntheticHumanOptions options;
  options.grid_spacing = 0.035;
  const SyntheticHuman human = MakeSyntheticHuman(NamedPose("tpose"), BodyShape(), options);
  std::cout << "coarse body: " << human.mesh.NumVertices() << " vertices\n";
  MeshPrepOptions defaults;
  defaults.voxels_first = false;
  ASSERT_LT(human.mesh.NumVertices(), defaults.min_vertices);
  ASSERT_TRUE(PassesPreconditions(human.mesh));
  const PreparedMesh prepared = PrepareMeshForSkeleton(human.mesh, "coarse", defaults);
  EXPECT_TRUE(prepared.refined);
  EXPECT_FALSE(prepared.reduced);
  EXPECT_EQ(prepared.method, "subdivided");
  EXPECT_GE(prepared.output_vertices, 1000);
  EXPECT_EQ(GenusAndParts(prepared.mesh), GenusAndParts(human.mesh));
  ASSERT_GE(prepared.mesh.NumVertices(), human.mesh.NumVertices());
  EXPECT_TRUE(prepared.mesh.vertices.topRows(human.mesh.NumVertices()) == human.mesh.vertices);
  EXPECT_NEAR(MeshVolume(prepared.mesh), MeshVolume(human.mesh),
              1e-9 * std::abs(MeshVolume(human.mesh)));
  ExpectLeafPerLimb(prepared.mesh, human, "subdivided");
  MeshPrepOptions loop = defaults;
  loop.subdivision = SubdivisionScheme::kLoop;
  ExpectLeafPerLimb(PrepareMeshForSkeleton(human.mesh, "coarse", loop).mesh, human, "loop");
  // 0: never refine.
  MeshPrepOptions never = defaults;
  never.min_vertices = 0;
  const PreparedMesh kept = PrepareMeshForSkeleton(human.mesh, "coarse", never);
  EXPECT_EQ(kept.method, "as is");
  EXPECT_FALSE(kept.refined);
  EXPECT_EQ(kept.output_vertices, human.mesh.NumVertices());
}

}  // namespace
}  // namespace poseinit

namespace poseinit {
namespace {

Eigen::Matrix3d Turn(double degrees, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(degrees * kPi / 180.0, axis.normalized()).toRotationMatrix();
}

TriangleMesh Turned(const TriangleMesh& mesh, const Eigen::Matrix3d& rotation,
                    const Eigen::Vector3d& shift) {
  TriangleMesh turned;
  turned.faces = mesh.faces;
  turned.vertices = (mesh.vertices * rotation.transpose()).rowwise() + shift.transpose();
  return turned;
}

// The largest distance between vertex i of `a` turned back (R^T (p - t))
// and vertex i of `b`; infinity when their counts differ.
double LargestOffsetTurnedBack(const TriangleMesh& a, const Eigen::Matrix3d& rotation,
                               const Eigen::Vector3d& shift, const TriangleMesh& b) {
  if (a.NumVertices() != b.NumVertices()) return std::numeric_limits<double>::infinity();
  double largest = 0.0;
  for (int v = 0; v < a.NumVertices(); ++v) {
    const Eigen::Vector3d back = rotation.transpose() * (a.vertices.row(v).transpose() - shift);
    largest = std::max(largest, (back - b.vertices.row(v).transpose()).norm());
  }
  return largest;
}

// The largest distance from a vertex of `a` to the nearest vertex of `b`
// (brute force; a few thousand vertices).
double LargestNearestDistance(const TriangleMesh& a, const TriangleMesh& b) {
  double largest = 0.0;
  for (int v = 0; v < a.NumVertices(); ++v) {
    double nearest = std::numeric_limits<double>::infinity();
    for (int w = 0; w < b.NumVertices(); ++w) {
      nearest = std::min(nearest, (a.vertices.row(v) - b.vertices.row(w)).squaredNorm());
    }
    largest = std::max(largest, std::sqrt(nearest));
  }
  return largest;
}

// A prism of equilateral triangles (circumradius `radius`, corners at 0,
// 120 and 240 degrees about z) from z = -half_length to half_length, capped
// by fans about the caps' centres; the corner at 0 degrees pulled out by
// `pull` at the top (so that only the plane y = 0 is a mirror).
TriangleMesh TriangularPrism(double radius, double half_length, double pull) {
  TriangleMesh prism;
  prism.vertices.resize(8, 3);
  for (int k = 0; k < 3; ++k) {
    const double angle = 2 * kPi * k / 3, r = radius + (k == 0 ? pull : 0.0);
    prism.vertices.row(k) << radius * std::cos(angle), radius * std::sin(angle), -half_length;
    prism.vertices.row(3 + k) << r * std::cos(angle), r * std::sin(angle), half_length;
  }
  prism.vertices.row(6) << 0, 0, -half_length;
  prism.vertices.row(7) << 0, 0, half_length;
  std::vector<std::array<int, 3>> faces;
  for (int k = 0; k < 3; ++k) {
    const int n = (k + 1) % 3;
    faces.push_back({k, n, 3 + n});
    faces.push_back({k, 3 + n, 3 + k});
    faces.push_back({6, n, k});
    faces.push_back({7, 3 + k, 3 + n});
  }
  prism.faces.resize(static_cast<int>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f) {
    prism.faces.row(static_cast<int>(f)) << faces[f][0], faces[f][1], faces[f][2];
  }
  return prism;
}

struct NamedTurn {
  std::string name;
  Eigen::Matrix3d rotation;
  Eigen::Vector3d shift;
};

// The orientations of `evaluate --orientations` that are not the identity,
// and one about a skew axis, each with a shift.
std::vector<NamedTurn> TestTurns() {
  return {{"zup", Turn(90, Eigen::Vector3d::UnitX()), Eigen::Vector3d(0.3, -1.2, 2.0)},
          {"upside-down", Turn(180, Eigen::Vector3d::UnitZ()), Eigen::Vector3d(0, 1.8, 0)},
          {"yaw90", Turn(90, Eigen::Vector3d::UnitY()), Eigen::Vector3d::Zero()},
          {"tilt30", Turn(30, Eigen::Vector3d::UnitX()), Eigen::Vector3d(-5, 0.1, 3)},
          {"skew", Turn(57, Eigen::Vector3d(1, 2, 3)), Eigen::Vector3d(10, 20, -7)}};
}

}  // namespace

// A mesh's frame turns with it: centre, axes (the same signs) and spreads.
// On a lumpy box (a 3 x 2 x 1 box with a corner pulled out, so that no
// third moment vanishes) the axes are the box's edges.
TEST(MeshPrepTest, ShapeFrameTurnsWithTheMesh) {
  TriangleMesh box = testing_meshes::MakeBox(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(3, 2, 1));
  int corner = 0;
  for (int v = 0; v < box.NumVertices(); ++v) {
    if (box.vertices.row(v).sum() > box.vertices.row(corner).sum()) corner = v;
  }
  box.vertices.row(corner) += Eigen::RowVector3d(0.2, 0.2, 0.2);
  const ShapeFrame frame = ShapeFrameOf(box);
  EXPECT_NEAR(frame.rotation.determinant(), 1.0, 1e-12);
  EXPECT_GT(frame.spread[0], frame.spread[1]);
  EXPECT_GT(frame.spread[1], frame.spread[2]);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(std::abs(frame.rotation(i, i)), 1.0, 0.02) << "axis " << i;
  }
  EXPECT_FALSE(frame.tie_broken);
  for (const NamedTurn& turn : TestTurns()) {
    const ShapeFrame turned = ShapeFrameOf(Turned(box, turn.rotation, turn.shift));
    EXPECT_LT((turned.rotation - turn.rotation * frame.rotation).norm(), 1e-12) << turn.name;
    EXPECT_LT((turned.centre - (turn.rotation * frame.centre + turn.shift)).norm(), 1e-12)
        << turn.name;
    EXPECT_LT((turned.spread - frame.spread).norm(), 1e-12) << turn.name;
  }
  // A triangular prism along z (radius 1, 4 long) has equal spreads across
  // it; its in-plane third moment is largest towards a corner, and one
  // corner pulled out by 1e-4 at the top makes that one the largest: the
  // tie is broken by a rule that turns with the mesh (the mirror's normal,
  // y, has no third moment and is the right-handed axis).
  const TriangleMesh prism = TriangularPrism(1.0, 2.0, 1e-4);
  const ShapeFrame tied = ShapeFrameOf(prism);
  std::cout << "prism: spreads " << tied.spread.transpose() << ", tie broken "
            << tied.tie_broken << ", second axis " << tied.rotation.col(1).transpose() << "\n";
  EXPECT_TRUE(tied.tie_broken);
  EXPECT_NEAR(std::abs(tied.rotation(2, 0)), 1.0, 1e-9);
  // The second axis points at the pulled corner (+x).
  EXPECT_NEAR(tied.rotation(0, 1), 1.0, 1e-6);
  for (const NamedTurn& turn : TestTurns()) {
    const ShapeFrame turned = ShapeFrameOf(Turned(prism, turn.rotation, turn.shift));
    EXPECT_TRUE(turned.tie_broken) << turn.name;
    EXPECT_LT((turned.rotation - turn.rotation * tied.rotation).norm(), 1e-9) << turn.name;
  }
}

// A generated body of over 5000 vertices, turned by each of the
// orientations and a skew turn and shifted: its prepared mesh is the
// body's prepared mesh turned and shifted, vertex for vertex, by the voxels
// (the default) and by the decimation, with the body's genus and one part.
// The tolerance, 1e-9 m on a 1.75 m body: both come from the same
// coordinates in the frame (equal to the bit unless a coordinate sits
// within rounding of a multiple of the frame's 60 nm quantum), so what
// differs is the turn into and out of the frame, a few ulps (1e-15 m).
// Without the frame, the voxels of the tilted body are not the upright
// body's voxels tilted.
TEST(MeshPrepTest, TurnedBodyGivesTheTurnedPreparedMesh) {
  const SyntheticHuman human = MakeSyntheticHuman(NamedPose("walking"), BodyShape());
  ASSERT_GT(human.mesh.NumVertices(), 5000);
  const std::pair<int, int> topology = GenusAndParts(human.mesh);
  ASSERT_EQ(topology, std::make_pair(0, 1));
  constexpr double kTolerance = 1e-9;
  MeshPrepOptions decimate;
  decimate.voxels_first = false;
  for (const auto& [method, options] :
       std::vector<std::pair<std::string, MeshPrepOptions>>{{"voxel remesh", MeshPrepOptions()},
                                                            {"decimated", decimate}}) {
    const PreparedMesh upright = PrepareMeshForSkeleton(human.mesh, "body", options);
    ASSERT_EQ(upright.method, method) << upright.fallback;
    EXPECT_EQ(GenusAndParts(upright.mesh), topology);
    for (const NamedTurn& turn : TestTurns()) {
      const PreparedMesh turned = PrepareMeshForSkeleton(
          Turned(human.mesh, turn.rotation, turn.shift), "turned body", options);
      const double offset =
          LargestOffsetTurnedBack(turned.mesh, turn.rotation, turn.shift, upright.mesh);
      std::cout << method << ", " << turn.name << ": " << turned.output_vertices
                << " vertices (upright " << upright.output_vertices << "), largest offset "
                << offset << " m\n";
      EXPECT_EQ(turned.method, method) << turn.name;
      EXPECT_LE(offset, kTolerance) << method << ", " << turn.name;
      EXPECT_TRUE(turned.mesh.faces == upright.mesh.faces) << method << ", " << turn.name;
      EXPECT_TRUE(turned.canonical_mesh.faces == upright.canonical_mesh.faces);
      EXPECT_LE((turned.canonical_mesh.vertices - upright.canonical_mesh.vertices)
                    .cwiseAbs()
                    .maxCoeff(),
                kTolerance)
          << method << ", " << turn.name;
      EXPECT_EQ(GenusAndParts(turned.mesh), topology) << method << ", " << turn.name;
      EXPECT_EQ(turned.output_genus, 0);
      EXPECT_EQ(turned.output_parts, 1);
      EXPECT_TRUE(PassesPreconditions(turned.mesh));
      // The mesh is the canonical one out of the frame (to the frame's
      // quantum: the decimation's kept vertices are the input's, unrounded).
      EXPECT_LE((FromShapeFrame(turned.canonical_mesh, turned.frame).vertices - turned.mesh.vertices)
                    .cwiseAbs()
                    .maxCoeff(),
                turned.frame.quantum);
    }
  }

  // In the mesh's own coordinates, the voxels of the tilted body are other
  // vertices than the upright body's tilted (on a 6 mm grid, a few mm off).
  MeshPrepOptions axis_aligned;
  axis_aligned.shape_frame = false;
  const NamedTurn tilt = TestTurns()[3];
  const PreparedMesh upright = PrepareMeshForSkeleton(human.mesh, "body", axis_aligned);
  const PreparedMesh tilted = PrepareMeshForSkeleton(
      Turned(human.mesh, tilt.rotation, tilt.shift), "tilted body", axis_aligned);
  const TriangleMesh back = Turned(tilted.mesh, tilt.rotation.transpose(),
                                   -tilt.rotation.transpose() * tilt.shift);
  const double nearest = LargestNearestDistance(back, upright.mesh);
  std::cout << "axis-aligned voxels, tilt30: " << tilted.output_vertices << " vertices (upright "
            << upright.output_vertices << "), largest distance to the nearest upright vertex "
            << nearest << " m\n";
  EXPECT_GT(nearest, 1e-4);
}

}  // namespace poseinit

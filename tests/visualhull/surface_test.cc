// Copyright poseinit authors.
#include "poseinit/visualhull/surface.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

#include "poseinit/visualhull/mesh_check.h"

namespace poseinit {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A cubic grid of n^3 samples over [lo, hi]^3 of the field f.
template <class Field>
ScalarGrid Sample(int n, double lo, double hi, Field f) {
  ScalarGrid grid;
  grid.nx = grid.ny = grid.nz = n;
  grid.spacing = (hi - lo) / (n - 1);
  grid.origin = Eigen::Vector3d::Constant(lo);
  grid.values.resize(static_cast<size_t>(n) * n * n);
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        grid.values[grid.Index(i, j, k)] = static_cast<float>(f(grid.Position(i, j, k)));
      }
    }
  }
  return grid;
}

double Sphere(const Eigen::Vector3d& p, const Eigen::Vector3d& centre, double radius) {
  return (p - centre).norm() - radius;
}

// Consistent orientation (AnalyzeMesh counts faces per edge, not their
// directions): every directed edge once, and its reverse once.
bool ConsistentlyOriented(const TriangleMesh& mesh, std::string* why) {
  std::map<std::pair<int, int>, int> directed;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    for (int c = 0; c < 3; ++c) ++directed[{mesh.faces(f, c), mesh.faces(f, (c + 1) % 3)}];
  }
  for (const auto& [edge, count] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    if (count != 1 || reverse == directed.end() || reverse->second != 1) {
      *why = "edge " + std::to_string(edge.first) + "-" + std::to_string(edge.second) +
             " is used " + std::to_string(count) + " times in this direction";
      return false;
    }
  }
  return true;
}

// Closed, 2-manifold, no degenerate face, consistently oriented.
void ExpectClosedOriented(const TriangleMesh& mesh, const std::string& what) {
  const MeshTopology topology = AnalyzeMesh(mesh);
  EXPECT_TRUE(topology.IsClosedManifold()) << what << ": " << topology.Describe();
  EXPECT_EQ(topology.num_degenerate_faces, 0) << what << ": " << topology.Describe();
  std::string why;
  EXPECT_TRUE(ConsistentlyOriented(mesh, &why)) << what << ": " << why;
}

TEST(ExtractSurface, SphereVolumeTopologyAndPlacement) {
  const double radius = 0.8;
  const ScalarGrid grid = Sample(40, -1, 1, [&](const Eigen::Vector3d& p) {
    return Sphere(p, Eigen::Vector3d::Zero(), radius);
  });
  const TriangleMesh mesh = ExtractSurface(grid);
  ExpectClosedOriented(mesh, "sphere");
  const MeshTopology topology = AnalyzeMesh(mesh);
  EXPECT_EQ(topology.num_components, 1);
  EXPECT_EQ(topology.euler_characteristic, 2);
  const double volume = 4.0 / 3.0 * kPi * radius * radius * radius;
  EXPECT_NEAR(MeshVolume(mesh), volume, 0.02 * volume);
  for (int v = 0; v < mesh.NumVertices(); ++v) {
    ASSERT_NEAR(mesh.vertices.row(v).norm(), radius, 0.1 * grid.spacing) << "vertex " << v;
  }
}

TEST(ExtractSurface, SmoothingAndCollapseKeepTheSphere) {
  const double radius = 0.7;
  const ScalarGrid grid = Sample(48, -1, 1, [&](const Eigen::Vector3d& p) {
    return Sphere(p, Eigen::Vector3d(0.05, -0.02, 0.01), radius);
  });
  const TriangleMesh plain = ExtractSurface(grid);
  SurfaceOptions options;
  options.smoothing_iterations = 10;
  options.collapse_edges_below = 0.5;
  const TriangleMesh mesh = ExtractSurface(grid, options);
  ExpectClosedOriented(mesh, "smoothed sphere");
  const MeshTopology topology = AnalyzeMesh(mesh);
  EXPECT_EQ(topology.num_components, 1);
  EXPECT_EQ(topology.euler_characteristic, 2);
  EXPECT_LT(mesh.NumVertices(), 0.6 * plain.NumVertices());
  const double volume = 4.0 / 3.0 * kPi * radius * radius * radius;
  EXPECT_NEAR(MeshVolume(mesh), volume, 0.02 * volume);
}

TEST(ExtractSurface, TorusHasEulerCharacteristicZero) {
  const TriangleMesh mesh = ExtractSurface(Sample(48, -1, 1, [](const Eigen::Vector3d& p) {
    const double ring = std::hypot(p.x(), p.y()) - 0.6;
    return std::hypot(ring, p.z()) - 0.25;
  }));
  ExpectClosedOriented(mesh, "torus");
  const MeshTopology topology = AnalyzeMesh(mesh);
  EXPECT_EQ(topology.num_components, 1);
  EXPECT_EQ(topology.euler_characteristic, 0);
  const double volume = 2 * kPi * kPi * 0.6 * 0.25 * 0.25;
  EXPECT_NEAR(MeshVolume(mesh), volume, 0.03 * volume);
}

TEST(ExtractSurface, TwoSpheresAreTwoComponentsAndKeepLargestLeavesOne) {
  const Eigen::Vector3d small_centre(-0.55, 0, 0), large_centre(0.45, 0, 0);
  const ScalarGrid grid = Sample(48, -1, 1, [&](const Eigen::Vector3d& p) {
    return std::min(Sphere(p, small_centre, 0.3), Sphere(p, large_centre, 0.45));
  });
  const TriangleMesh both = ExtractSurface(grid);
  ExpectClosedOriented(both, "two spheres");
  MeshTopology topology = AnalyzeMesh(both);
  EXPECT_EQ(topology.num_components, 2);
  EXPECT_EQ(topology.euler_characteristic, 4);

  SurfaceOptions options;
  options.keep_largest_component = true;
  const TriangleMesh largest = ExtractSurface(grid, options);
  ExpectClosedOriented(largest, "largest sphere");
  topology = AnalyzeMesh(largest);
  EXPECT_EQ(topology.num_components, 1);
  EXPECT_EQ(topology.euler_characteristic, 2);
  const double large_volume = 4.0 / 3.0 * kPi * std::pow(0.45, 3);
  EXPECT_NEAR(MeshVolume(largest), large_volume, 0.03 * large_volume);
  EXPECT_GT(largest.vertices.col(0).minCoeff(), 0.0);

  // Dropping components below a size: the small sphere goes.
  int num_components = 0;
  const std::vector<int> component = FaceComponents(both, &num_components);
  ASSERT_EQ(num_components, 2);
  std::vector<int> size(2, 0);
  for (int id : component) ++size[id];
  SurfaceOptions drop;
  drop.min_component_faces = std::min(size[0], size[1]) + 1;
  const MeshTopology dropped = AnalyzeMesh(ExtractSurface(grid, drop));
  EXPECT_EQ(dropped.num_components, 1);
  EXPECT_EQ(dropped.num_faces, std::max(size[0], size[1]));
}

TEST(ExtractSurface, FieldInsideAtTheBorderStillCloses) {
  // A sphere larger than the grid: the surface closes half a spacing
  // beyond the border samples.
  const ScalarGrid grid = Sample(30, -1, 1, [](const Eigen::Vector3d& p) {
    return Sphere(p, Eigen::Vector3d::Zero(), 1.3);
  });
  const TriangleMesh mesh = ExtractSurface(grid);
  ExpectClosedOriented(mesh, "clipped sphere");
  const MeshTopology topology = AnalyzeMesh(mesh);
  EXPECT_EQ(topology.num_components, 1);
  EXPECT_EQ(topology.euler_characteristic, 2);
  const double half = 0.5 * grid.spacing;
  EXPECT_NEAR(mesh.vertices.maxCoeff(), 1 + half, 1e-9);
  EXPECT_NEAR(mesh.vertices.minCoeff(), -1 - half, 1e-9);
  EXPECT_GT(MeshVolume(mesh), 0.0);
}

TEST(ExtractSurface, AllInsideIsABoxAndAllOutsideIsEmpty) {
  ScalarGrid grid;
  grid.nx = 3;
  grid.ny = 4;
  grid.nz = 5;
  grid.values.assign(60, -1.0f);
  const TriangleMesh box = ExtractSurface(grid);
  ExpectClosedOriented(box, "box");
  EXPECT_EQ(AnalyzeMesh(box).euler_characteristic, 2);
  // Closed half a spacing beyond the samples; edges and corners are cut.
  EXPECT_LT(MeshVolume(box), 3.0 * 4.0 * 5.0);
  EXPECT_GT(MeshVolume(box), 0.9 * 3.0 * 4.0 * 5.0);

  grid.values.assign(60, 1.0f);
  EXPECT_EQ(ExtractSurface(grid).NumFaces(), 0);
  grid.values.assign(60, 0.0f);  // exactly at iso: outside
  EXPECT_EQ(ExtractSurface(grid).NumFaces(), 0);

  ScalarGrid single;
  single.nx = single.ny = single.nz = 1;
  single.values = {-1.0f};
  const TriangleMesh blob = ExtractSurface(single);
  ExpectClosedOriented(blob, "single sample");
  EXPECT_EQ(AnalyzeMesh(blob).euler_characteristic, 2);
}

TEST(ExtractSurface, RandomNoisyFieldsAlwaysGiveClosedOrientedManifolds) {
  std::mt19937 rng(20240611);
  for (int trial = 0; trial < 300; ++trial) {
    ScalarGrid grid;
    const int n = 2 + static_cast<int>(rng() % 12);
    grid.nx = 1 + static_cast<int>(rng() % n);
    grid.ny = 1 + static_cast<int>(rng() % n);
    grid.nz = 1 + static_cast<int>(rng() % n);
    grid.spacing = 0.1 + 0.01 * (rng() % 10);
    grid.values.resize(static_cast<size_t>(grid.nx) * grid.ny * grid.nz);
    for (float& value : grid.values) {
      // A few levels, many exactly at iso.
      const int level = static_cast<int>(rng() % 7) - 3;
      value = rng() % 5 == 0 ? 0.0f : 0.5f * level;
    }
    SurfaceOptions options;
    options.smoothing_iterations = trial % 3;
    options.keep_largest_component = trial % 4 == 0;
    options.crossing_margin = trial % 2 == 0 ? 0.01 : 1e-6;
    const TriangleMesh mesh = ExtractSurface(grid, options);
    const std::string what = "trial " + std::to_string(trial);
    ExpectClosedOriented(mesh, what);
    const MeshTopology plain = AnalyzeMesh(mesh);
    if (options.keep_largest_component && mesh.NumFaces() > 0) {
      EXPECT_EQ(plain.num_components, 1) << what;
    }

    // Collapsing short edges keeps the topology.
    SurfaceOptions collapse = options;
    collapse.collapse_edges_below = 0.2 * (1 + trial % 4);
    const TriangleMesh collapsed = ExtractSurface(grid, collapse);
    ExpectClosedOriented(collapsed, what + " collapsed");
    const MeshTopology after = AnalyzeMesh(collapsed);
    EXPECT_EQ(after.num_components, plain.num_components) << what;
    EXPECT_EQ(after.euler_characteristic, plain.euler_characteristic) << what;
    if (HasFailure()) return;
  }
}

TEST(ExtractSurface, InfiniteValuesAreFineAndNaNIsAnError) {
  ScalarGrid grid = Sample(8, -1, 1, [](const Eigen::Vector3d& p) {
    return Sphere(p, Eigen::Vector3d::Zero(), 0.6);
  });
  grid.values[grid.Index(0, 0, 0)] = std::numeric_limits<float>::infinity();
  grid.values[grid.Index(4, 4, 4)] = -std::numeric_limits<float>::infinity();
  ExpectClosedOriented(ExtractSurface(grid), "infinite samples");

  grid.values[grid.Index(1, 2, 3)] = std::numeric_limits<float>::quiet_NaN();
  try {
    ExtractSurface(grid);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("(1, 2, 3) is NaN"), std::string::npos)
        << error.what();
  }
}

TEST(ExtractSurface, BadGridsAndOptionsAreClearErrors) {
  ScalarGrid grid;
  grid.nx = 2;
  grid.ny = 2;
  grid.nz = 2;
  grid.values.assign(7, 0.0f);
  std::string why;
  EXPECT_FALSE(grid.Check(&why));
  EXPECT_NE(why.find("has 7 values, expected 2 x 2 x 2 = 8"), std::string::npos) << why;
  EXPECT_THROW(ExtractSurface(grid), std::invalid_argument);
  grid.values.assign(8, 0.0f);
  grid.spacing = 0;
  EXPECT_FALSE(grid.Check(&why));
  EXPECT_NE(why.find("spacing"), std::string::npos) << why;
  grid.spacing = 1;
  grid.nz = 0;
  EXPECT_FALSE(grid.Check(&why));
  EXPECT_NE(why.find("empty dimension"), std::string::npos) << why;

  SurfaceOptions options;
  EXPECT_TRUE(options.Check(&why)) << why;
  options.smoothing_mu = -0.4;  // |mu| must exceed lambda
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("smoothing_mu"), std::string::npos) << why;
  options = SurfaceOptions();
  options.crossing_margin = 0;
  EXPECT_FALSE(options.Check(&why));
  options = SurfaceOptions();
  options.collapse_edges_below = 2;
  EXPECT_FALSE(options.Check(&why));
  options = SurfaceOptions();
  options.iso = std::nan("");
  EXPECT_FALSE(options.Check(&why));
}

TEST(ExtractSurface, SpacingForVertexCountPredictsTheCount) {
  const double radius = 0.7;
  const double spacing = SpacingForVertexCount(4 * kPi * radius * radius, 20000);
  const int n = static_cast<int>(std::ceil(2.0 / spacing)) + 1;
  ScalarGrid grid = Sample(n, -1, 1, [&](const Eigen::Vector3d& p) {
    return Sphere(p, Eigen::Vector3d::Zero(), radius);
  });
  const TriangleMesh mesh = ExtractSurface(grid);
  EXPECT_NEAR(mesh.NumVertices(), 20000 * std::pow(spacing / grid.spacing, 2), 2000);
  EXPECT_THROW(SpacingForVertexCount(0, 100), std::invalid_argument);
  EXPECT_THROW(SpacingForVertexCount(1, 0), std::invalid_argument);
}

TEST(OccupancyToField, BlurredVoxelBallGivesASmoothClosedBall) {
  OccupancyGrid voxels;
  voxels.nx = voxels.ny = voxels.nz = 40;
  voxels.spacing = 0.05;
  voxels.origin = Eigen::Vector3d::Constant(-0.975);
  voxels.occupied.resize(40 * 40 * 40);
  const double radius = 0.7;
  for (int k = 0; k < 40; ++k) {
    for (int j = 0; j < 40; ++j) {
      for (int i = 0; i < 40; ++i) {
        const Eigen::Vector3d p = voxels.origin + voxels.spacing * Eigen::Vector3d(i, j, k);
        voxels.occupied[i + 40 * (j + 40 * k)] = p.norm() < radius;
      }
    }
  }
  const double volume = 4.0 / 3.0 * kPi * radius * radius * radius;
  for (double sigma : {0.0, 1.0}) {
    const ScalarGrid field = OccupancyToField(voxels, sigma);
    EXPECT_EQ(field.nx, 40);
    EXPECT_EQ(field.spacing, voxels.spacing);
    const TriangleMesh mesh = ExtractSurface(field);
    ExpectClosedOriented(mesh, "voxel ball, sigma " + std::to_string(sigma));
    const MeshTopology topology = AnalyzeMesh(mesh);
    EXPECT_EQ(topology.num_components, 1);
    EXPECT_EQ(topology.euler_characteristic, 2);
    EXPECT_NEAR(MeshVolume(mesh), volume, 0.05 * volume) << "sigma " << sigma;
    if (sigma > 0) {
      // Blurred, the vertices lie close to the sphere (no stair steps).
      for (int v = 0; v < mesh.NumVertices(); ++v) {
        ASSERT_NEAR(mesh.vertices.row(v).norm(), radius, 0.6 * voxels.spacing);
      }
    }
  }
  // Occupied up to the border: closed anyway.
  std::fill(voxels.occupied.begin(), voxels.occupied.end(), 1);
  ExpectClosedOriented(ExtractSurface(OccupancyToField(voxels, 1.0)), "full grid");
  EXPECT_THROW(OccupancyToField(voxels, -1), std::invalid_argument);
  voxels.occupied.pop_back();
  EXPECT_THROW(OccupancyToField(voxels, 1), std::invalid_argument);
}

TEST(CollapseShortEdges, LeavesATetrahedronAndThinsASphere) {
  TriangleMesh tetrahedron;
  tetrahedron.vertices.resize(4, 3);
  tetrahedron.vertices << 0, 0, 0, 1e-3, 0, 0, 0, 1e-3, 0, 0, 0, 1e-3;
  tetrahedron.faces.resize(4, 3);
  tetrahedron.faces << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  EXPECT_EQ(CollapseShortEdges(&tetrahedron, 1.0), 0);
  ExpectClosedOriented(tetrahedron, "tetrahedron");

  TriangleMesh sphere = ExtractSurface(Sample(32, -1, 1, [](const Eigen::Vector3d& p) {
    return Sphere(p, Eigen::Vector3d::Zero(), 0.75);
  }));
  const int before = sphere.NumVertices();
  const int collapsed = CollapseShortEdges(&sphere, 0.5 * 2.0 / 31);
  EXPECT_GT(collapsed, 0);
  EXPECT_EQ(sphere.NumVertices(), before - collapsed);
  ExpectClosedOriented(sphere, "collapsed sphere");
  EXPECT_EQ(AnalyzeMesh(sphere).euler_characteristic, 2);
}

TEST(TaubinSmooth, KeepsVolumeAndChecksItsFactors) {
  TriangleMesh mesh = ExtractSurface(Sample(32, -1, 1, [](const Eigen::Vector3d& p) {
    return Sphere(p, Eigen::Vector3d::Zero(), 0.75);
  }));
  const double before = MeshVolume(mesh);
  TaubinSmooth(&mesh, 10);
  EXPECT_NEAR(MeshVolume(mesh), before, 0.01 * before);
  EXPECT_THROW(TaubinSmooth(&mesh, 1, 0.0, -0.5), std::invalid_argument);
  EXPECT_THROW(TaubinSmooth(&mesh, 1, 0.5, -0.4), std::invalid_argument);
}

}  // namespace
}  // namespace poseinit

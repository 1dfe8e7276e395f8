// Copyright poseinit authors. The visual hull (hull.h) and silhouette sets
// (silhouette_set.h). Truth comes from analytic shapes and generated
// subjects rendered through known cameras, from the carve itself done voxel
// by voxel, and from the Middlebury dino's published bounding box.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "poseinit/visualhull/camera.h"
#include "poseinit/visualhull/camera_io.h"
#include "poseinit/visualhull/hull.h"
#include "poseinit/visualhull/mesh_check.h"
#include "poseinit/visualhull/noise.h"
#include "poseinit/visualhull/render.h"
#include "poseinit/visualhull/rig.h"
#include "poseinit/visualhull/silhouette.h"
#include "poseinit/visualhull/silhouette_set.h"
#include "poseinit/visualhull/synthetic_human.h"
#include "test_meshes.h"
#include "test_util.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector3d;
using testing_meshes::LookAtCamera;
using testing_meshes::MakeBox;
using testing_meshes::MakeIcosphere;
using testing_util::ErrorOf;

constexpr double kPi = 3.14159265358979323846;

fs::path TempDir(const std::string& name) {
  return testing_util::TestDir("poseinit_hull_test_", name, /*fresh=*/true);
}


// ------------------------------------------------ point-in-mesh queries

// Closest point of triangle abc to p (Ericson, Real-Time Collision
// Detection, 5.1.5).
Vector3d ClosestOnTriangle(const Vector3d& p, const Vector3d& a, const Vector3d& b,
                           const Vector3d& c) {
  const Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// How far points lie outside a closed mesh: inside by the parity of ray
// crossings (majority of the three axis directions), distance by the
// faces within `cell` (a uniform grid of that cell size).
class OutsideDistance {
 public:
  OutsideDistance(const TriangleMesh& mesh, double cell) : mesh_(mesh), cell_(cell) {
    for (int f = 0; f < mesh.NumFaces(); ++f) {
      Eigen::AlignedBox3d box;
      for (int k = 0; k < 3; ++k) box.extend(Vertex(f, k));
      const auto lo = Key(box.min()), hi = Key(box.max());
      for (int x = lo[0]; x <= hi[0]; ++x) {
        for (int y = lo[1]; y <= hi[1]; ++y) {
          for (int z = lo[2]; z <= hi[2]; ++z) cells_[Hash(x, y, z)].push_back(f);
        }
      }
      for (int axis = 0; axis < 3; ++axis) {
        const int u = (axis + 1) % 3, w = (axis + 2) % 3;
        for (int a = lo[u]; a <= hi[u]; ++a) {
          for (int b = lo[w]; b <= hi[w]; ++b) columns_[axis][Hash(a, b, 0)].push_back(f);
        }
      }
    }
  }

  // 0 inside; the distance to the mesh when outside within `cell`; infinity
  // beyond.
  double operator()(const Vector3d& p) const {
    const int votes = InsideAlong(p, 0) + InsideAlong(p, 1) + InsideAlong(p, 2);
    if (votes >= 2) return 0.0;
    const auto key = Key(p);
    double best = std::numeric_limits<double>::infinity();
    for (int x = -1; x <= 1; ++x) {
      for (int y = -1; y <= 1; ++y) {
        for (int z = -1; z <= 1; ++z) {
          const auto it = cells_.find(Hash(key[0] + x, key[1] + y, key[2] + z));
          if (it == cells_.end()) continue;
          for (int f : it->second) {
            best = std::min(best,
                            (ClosestOnTriangle(p, Vertex(f, 0), Vertex(f, 1), Vertex(f, 2)) - p).norm());
          }
        }
      }
    }
    return best <= cell_ ? best : std::numeric_limits<double>::infinity();
  }

 private:
  Vector3d Vertex(int f, int k) const { return mesh_.vertices.row(mesh_.faces(f, k)).transpose(); }
  std::array<int, 3> Key(const Vector3d& p) const {
    return {static_cast<int>(std::floor(p.x() / cell_)), static_cast<int>(std::floor(p.y() / cell_)),
            static_cast<int>(std::floor(p.z() / cell_))};
  }
  static int64_t Hash(int a, int b, int c) {
    return (static_cast<int64_t>(a + (1 << 20)) << 42) ^
           (static_cast<int64_t>(b + (1 << 20)) << 21) ^ static_cast<int64_t>(c + (1 << 20));
  }
  bool InsideAlong(const Vector3d& p, int axis) const {
    const int u = (axis + 1) % 3, w = (axis + 2) % 3;
    const auto key = Key(p);
    const auto it = columns_[axis].find(Hash(key[u], key[w], 0));
    if (it == columns_[axis].end()) return false;
    int crossings = 0;
    for (int f : it->second) {
      const Vector3d a = Vertex(f, 0), b = Vertex(f, 1), c = Vertex(f, 2);
      const double e0 = (b[u] - a[u]) * (p[w] - a[w]) - (b[w] - a[w]) * (p[u] - a[u]);
      const double e1 = (c[u] - b[u]) * (p[w] - b[w]) - (c[w] - b[w]) * (p[u] - b[u]);
      const double e2 = (a[u] - c[u]) * (p[w] - c[w]) - (a[w] - c[w]) * (p[u] - c[u]);
      if (!((e0 > 0 && e1 > 0 && e2 > 0) || (e0 < 0 && e1 < 0 && e2 < 0))) continue;
      const double hit = (e1 * a[axis] + e2 * b[axis] + e0 * c[axis]) / (e0 + e1 + e2);
      crossings += hit > p[axis];
    }
    return crossings % 2 == 1;
  }

  const TriangleMesh& mesh_;
  double cell_;
  std::unordered_map<int64_t, std::vector<int>> cells_;
  std::unordered_map<int64_t, std::vector<int>> columns_[3];
};

// Checks that every point lies inside `hull` to within `tolerance`; reports
// the worst offenders.
void ExpectContains(const TriangleMesh& hull, const std::vector<Vector3d>& points,
                    double tolerance, const std::string& what) {
  const OutsideDistance outside(hull, 2 * tolerance);
  int failures = 0;
  double worst = 0;
  for (const Vector3d& p : points) {
    const double d = outside(p);
    worst = std::max(worst, d);
    if (d > tolerance && ++failures <= 5) {
      ADD_FAILURE() << what << ": point (" << p.transpose() << ") lies "
                    << (std::isfinite(d) ? std::to_string(d / tolerance) : "more than 2")
                    << " tolerances outside the hull";
    }
  }
  EXPECT_EQ(failures, 0) << what << ": " << failures << " of " << points.size()
                         << " points outside by more than " << tolerance;
}

std::vector<Vector3d> VerticesOf(const TriangleMesh& mesh) {
  std::vector<Vector3d> points;
  for (int v = 0; v < mesh.NumVertices(); ++v) points.push_back(mesh.vertices.row(v).transpose());
  return points;
}

// Points on the surface of the box [lo, hi], n + 1 by n + 1 per face.
std::vector<Vector3d> BoxSurfacePoints(const Vector3d& lo, const Vector3d& hi, int n) {
  std::vector<Vector3d> points;
  for (int face = 0; face < 6; ++face) {
    const int axis = face / 2, u = (axis + 1) % 3, w = (axis + 2) % 3;
    for (int a = 0; a <= n; ++a) {
      for (int b = 0; b <= n; ++b) {
        Vector3d p;
        p[axis] = face % 2 ? hi[axis] : lo[axis];
        p[u] = lo[u] + (hi[u] - lo[u]) * a / n;
        p[w] = lo[w] + (hi[w] - lo[w]) * b / n;
        points.push_back(p);
      }
    }
  }
  return points;
}

void ExpectClosedSinglePiece(const TriangleMesh& mesh, const std::string& what) {
  const MeshTopology topology = AnalyzeMesh(mesh);
  EXPECT_TRUE(topology.IsClosedManifold()) << what << ": " << topology.Describe();
  EXPECT_EQ(topology.num_components, 1) << what << ": " << topology.Describe();
  EXPECT_EQ(topology.num_degenerate_faces, 0) << what << ": " << topology.Describe();
  EXPECT_GT(MeshVolume(mesh), 0) << what << ": faces must point outward";
}

// A ring of cameras around the subject (rig.h).
CameraSet Ring(int cameras, double height = 1.2, double radius = 3.0, double fov = 60.0,
               bool top = false) {
  RigOptions rig;
  rig.cameras = cameras;
  rig.height = height;
  rig.radius = radius;
  rig.fov_degrees = fov;
  rig.top = top;
  return MakeRing(rig);
}

const Vector3d kCentre(0, 0.9, 0);

// Every view's mask with the noise, view v seeded with v.
std::vector<Mask> WithNoise(const std::vector<Mask>& masks, const SilhouetteNoiseOptions& noise) {
  std::vector<Mask> noisy;
  for (size_t v = 0; v < masks.size(); ++v) {
    noisy.push_back(AddSilhouetteNoise(masks[v], noise, static_cast<uint32_t>(v)));
  }
  return noisy;
}

// --------------------------------------------------------- analytic shapes

TEST(Hull, SphereFromEightViewsContainsItWithinTenPercentOfItsVolume) {
  const double radius = 0.5;
  const TriangleMesh sphere = MakeIcosphere(5, radius, kCentre);
  const CameraSet cameras = Ring(8);
  const std::vector<Mask> masks = RenderSilhouettes(sphere, cameras);
  const double volume = 4.0 / 3.0 * kPi * radius * radius * radius;
  for (const int max_vertices : {5000, 0}) {
    HullOptions options;
    options.max_vertices = max_vertices;
    const HullResult hull = CarveVisualHull(cameras, masks, options);
    const std::string what = "max_vertices " + std::to_string(max_vertices);
    ExpectClosedSinglePiece(hull.mesh, what);
    EXPECT_EQ(hull.occupancy.nx, 128) << what;  // the sphere's extent is cubic
    EXPECT_GT(hull.mesh_volume, volume) << what;
    EXPECT_LT(hull.mesh_volume, 1.10 * volume) << what;
    EXPECT_NEAR(hull.occupied_volume, volume, 0.10 * volume) << what;
    if (max_vertices > 0) {
      EXPECT_LE(hull.mesh.NumVertices(), max_vertices);
    }
    // With the vertex bound the mesh is as fine as its extraction grid;
    // without, as the voxels.
    ExpectContains(hull.mesh, VerticesOf(sphere),
                   max_vertices > 0 ? hull.surface_spacing : hull.occupancy.spacing, what);
  }
}

TEST(Hull, BoxContainedWithinTenPercentOfItsVolume) {
  // A visual hull of a box is larger than the box where no camera lies in
  // the plane of a face (perspective sees around it); cameras far away, at
  // the box's mid-height, and one above keep that under 10%.
  const Vector3d lo(-0.2, 0.7, -0.2), hi(0.2, 1.1, 0.2);
  const CameraSet cameras = Ring(8, 0.9, 6.0, 25.0, /*top=*/true);
  const std::vector<Mask> masks = RenderSilhouettes(MakeBox(lo, hi), cameras);
  const double volume = (hi - lo).prod();
  HullOptions options;
  options.max_vertices = 0;  // sharp edges need the voxel size
  const HullResult hull = CarveVisualHull(cameras, masks, options);
  ExpectClosedSinglePiece(hull.mesh, "box");
  EXPECT_GT(hull.mesh_volume, volume);
  EXPECT_LT(hull.mesh_volume, 1.10 * volume);
  EXPECT_NEAR(hull.occupied_volume, volume, 0.10 * volume);
  ExpectContains(hull.mesh, BoxSurfacePoints(lo, hi, 20), hull.occupancy.spacing, "box");

  options.max_vertices = 3000;
  const HullResult bounded = CarveVisualHull(cameras, masks, options);
  ExpectClosedSinglePiece(bounded.mesh, "bounded box");
  EXPECT_LE(bounded.mesh.NumVertices(), 3000);
  EXPECT_NEAR(bounded.mesh_volume, volume, 0.10 * volume);
}

TEST(Hull, TheSurfaceOffsetDecidesWhetherAOneVoxelGapStaysOpen) {
  // Two boxes 14 mm apart, carved with 10 mm voxels whose centres fall at
  // x = 0 and +-10 mm: one column of empty voxels between them (the views
  // along z see through the gap). At the voxels' faces (0.5, the label
  // pipeline's hull) the gap stays open; the surfaces meet across it once
  // they lie more than half a voxel further out (1.5 here).
  TriangleMesh boxes = MakeBox(Vector3d(-0.2, 0.8, -0.1), Vector3d(-0.007, 1.0, 0.1));
  const TriangleMesh right = MakeBox(Vector3d(0.007, 0.8, -0.1), Vector3d(0.2, 1.0, 0.1));
  const int n = boxes.NumVertices();
  boxes.vertices.conservativeResize(n + right.NumVertices(), 3);
  boxes.vertices.bottomRows(right.NumVertices()) = right.vertices;
  boxes.faces.conservativeResize(boxes.NumFaces() + right.NumFaces(), 3);
  boxes.faces.bottomRows(right.NumFaces()) = right.faces.array() + n;
  const CameraSet cameras = Ring(8, 0.9, 6.0, 25.0);
  const std::vector<Mask> masks = RenderSilhouettes(boxes, cameras);
  HullOptions options;
  options.voxel_size = 0.01;
  options.bbox = Eigen::AlignedBox3d(Vector3d(-0.305, 0.7, -0.205), Vector3d(0.305, 1.1, 0.205));
  options.max_vertices = 0;
  options.keep_largest_component = false;
  options.surface_offset = 0.5;
  const HullResult open = CarveVisualHull(cameras, masks, options);
  EXPECT_EQ(open.num_components, 2);
  EXPECT_EQ(AnalyzeMesh(open.mesh).num_components, 2) << AnalyzeMesh(open.mesh).Describe();
  // At the faces the mesh encloses the carve's own volume.
  EXPECT_NEAR(open.mesh_volume, open.occupied_volume, 0.05 * open.occupied_volume);
  options.surface_offset = 1.5;
  const HullResult bridged = CarveVisualHull(cameras, masks, options);
  EXPECT_EQ(bridged.num_components, 2);
  EXPECT_EQ(AnalyzeMesh(bridged.mesh).num_components, 1) << AnalyzeMesh(bridged.mesh).Describe();
}

TEST(Hull, ShrinksTowardTheShapeAsViewsAreAdded) {
  // 3, 6 and 12 cameras of one ring (each set contains the one before) on a
  // fixed grid: every voxel of a hull is a voxel of the hull with fewer
  // views, and the volumes decrease toward the sphere's.
  const double radius = 0.5;
  const TriangleMesh sphere = MakeIcosphere(5, radius, kCentre);
  const double volume = 4.0 / 3.0 * kPi * radius * radius * radius;
  HullOptions options;
  options.bbox = Eigen::AlignedBox3d(kCentre - Vector3d::Constant(0.8),
                                     kCentre + Vector3d::Constant(0.8));
  options.resolution = 96;
  std::vector<HullResult> hulls;
  for (const int views : {3, 6, 12}) {
    const CameraSet cameras = Ring(views);
    hulls.push_back(CarveVisualHull(cameras, RenderSilhouettes(sphere, cameras), options));
    ExpectClosedSinglePiece(hulls.back().mesh, std::to_string(views) + " views");
  }
  for (size_t h = 1; h < hulls.size(); ++h) {
    const std::vector<uint8_t>& more = hulls[h].occupancy.occupied;
    const std::vector<uint8_t>& fewer = hulls[h - 1].occupancy.occupied;
    ASSERT_EQ(more.size(), fewer.size());
    int64_t extra = 0;
    for (size_t i = 0; i < more.size(); ++i) extra += more[i] && !fewer[i];
    EXPECT_EQ(extra, 0) << "hull " << h << " has voxels the hull with fewer views lacks";
    EXPECT_LT(hulls[h].occupied_volume, hulls[h - 1].occupied_volume);
    EXPECT_LT(hulls[h].mesh_volume, hulls[h - 1].mesh_volume);
  }
  EXPECT_GT(hulls[0].occupied_volume, 1.10 * volume);   // 3 views: loose
  EXPECT_LT(hulls[2].occupied_volume, 1.03 * volume);   // 12 views: tight
  EXPECT_GT(hulls[2].occupied_volume, 0.97 * volume);
}

TEST(Hull, ALimbEndOneViewMissedSurvivesOneMiss) {
  // A sphere whose top cap (above 0.3 of its radius) one view's silhouette
  // lost. The visual hull loses the cap; keeping the voxels that at most
  // one view rejects keeps every voxel of the clean hull, at a volume
  // within 10% of it (the volume only one view carves away).
  const double radius = 0.5;
  const TriangleMesh sphere = MakeIcosphere(5, radius, kCentre);
  const CameraSet cameras = Ring(8);
  const std::vector<Mask> clean = RenderSilhouettes(sphere, cameras);
  std::vector<Mask> damaged = clean;
  const Camera& camera = cameras.cameras[3];
  const double cut = camera.Project(kCentre + Vector3d(0, 0.3 * radius, 0)).y();
  for (int y = 0; y < damaged[3].height; ++y) {
    for (int x = 0; x < damaged[3].width; ++x) {
      if (y + 0.5 < cut) damaged[3].Set(x, y, false);  // image y grows downwards
    }
  }
  HullOptions options;
  options.bbox = Eigen::AlignedBox3d(kCentre - Vector3d::Constant(0.7),
                                     kCentre + Vector3d::Constant(0.7));
  options.resolution = 96;
  const HullResult reference = CarveVisualHull(cameras, clean, options);
  const HullResult carved = CarveVisualHull(cameras, damaged, options);
  options.max_misses = 1;
  const HullResult kept = CarveVisualHull(cameras, damaged, options);
  ExpectClosedSinglePiece(kept.mesh, "one miss");
  int64_t lost = 0;
  int64_t lost_with_misses = 0;
  for (size_t i = 0; i < reference.occupancy.occupied.size(); ++i) {
    lost += reference.occupancy.occupied[i] && !carved.occupancy.occupied[i];
    lost_with_misses += reference.occupancy.occupied[i] && !kept.occupancy.occupied[i];
  }
  EXPECT_GT(lost, reference.num_occupied / 20);  // the cap: about 12% of the ball
  EXPECT_EQ(lost_with_misses, 0);
  EXPECT_LT(kept.occupied_volume, 1.10 * reference.occupied_volume);  // 1.056 measured
  // The voxel at the top of the cap is occupied only with the miss allowed.
  const auto occupied_at = [](const HullResult& hull, const Vector3d& p) {
    const auto& grid = hull.occupancy;
    const Eigen::Vector3d index = ((p - grid.origin) / grid.spacing).array().round();
    const size_t i = static_cast<size_t>(index.x()) +
                     grid.nx * (static_cast<size_t>(index.y()) +
                                grid.ny * static_cast<size_t>(index.z()));
    return grid.occupied.at(i) != 0;
  };
  const Vector3d top = kCentre + Vector3d(0, 0.9 * radius, 0);
  EXPECT_TRUE(occupied_at(reference, top));
  EXPECT_FALSE(occupied_at(carved, top));
  EXPECT_TRUE(occupied_at(kept, top));
  // Without a bounding box, the working volume from the silhouettes must
  // not cut the cap off either: the damaged view's cone lacks it.
  options.bbox.reset();
  const HullResult unbounded = CarveVisualHull(cameras, damaged, options);
  EXPECT_TRUE(unbounded.working_volume.contains(top)) << unbounded.working_volume.max().transpose();
  EXPECT_TRUE(occupied_at(unbounded, top));
  options.max_misses = 0;
  EXPECT_FALSE(CarveVisualHull(cameras, damaged, options).working_volume.contains(top));
  // Out of [0, 8], or as many misses as views: an error naming the option.
  for (const int bad : {-1, 9}) {
    options.max_misses = bad;
    std::string why;
    EXPECT_FALSE(options.Check(&why));
    EXPECT_NE(why.find("max_misses"), std::string::npos) << why;
  }
  options.max_misses = 8;
  try {
    CarveVisualHull(cameras, damaged, options);
    FAIL() << "no error";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("max_misses"), std::string::npos) << error.what();
  }
}

TEST(Hull, CoarseToFineEqualsVoxelByVoxel) {
  // Block tests are exact for cameras without distortion: the octree carve
  // must equal testing every voxel, whatever the block size, the policy
  // and the threads.
  SyntheticHuman human = MakeSyntheticHuman(NamedPose("walking"), BodyShape());
  CameraSet cameras = Ring(8);
  // One camera closer, so that the subject leaves its image.
  cameras.cameras[2] = LookAtCamera(Vector3d(1.3, 1.0, 0.2), kCentre, 640, 480, 554.0);
  cameras.cameras[2].name = "close";
  const std::vector<Mask> masks = RenderSilhouettes(human.mesh, cameras);
  for (const auto& [policy, misses] : std::vector<std::pair<OutsidePolicy, int>>{
           {OutsidePolicy::kEmpty, 0}, {OutsidePolicy::kOccupied, 0},
           {OutsidePolicy::kEmpty, 1}, {OutsidePolicy::kOccupied, 2}}) {
    HullOptions options;
    options.outside = policy;
    options.max_misses = misses;
    options.resolution = 96;
    options.extract_surface = false;
    options.bbox = Eigen::AlignedBox3d(Vector3d(-1, -0.05, -1), Vector3d(1, 1.85, 1));
    options.block_levels = 0;
    options.num_threads = 1;
    const HullResult reference = CarveVisualHull(cameras, masks, options);
    EXPECT_EQ(reference.num_block_tests, 0);
    EXPECT_EQ(reference.num_voxel_tests, reference.num_voxels);
    EXPECT_GT(reference.num_occupied, 1000);
    for (const int levels : {1, 3, 4, 6}) {
      for (const int threads : {1, 2, 3}) {
        options.block_levels = levels;
        options.num_threads = threads;
        const HullResult hull = CarveVisualHull(cameras, masks, options);
        EXPECT_EQ(hull.num_occupied, reference.num_occupied)
            << ToString(policy) << ", misses " << misses << ", levels " << levels
            << ", threads " << threads;
        EXPECT_TRUE(hull.occupancy.occupied == reference.occupancy.occupied)
            << ToString(policy) << ", misses " << misses << ", levels " << levels
            << ", threads " << threads;
        if (levels >= 3) {
          EXPECT_LT(hull.num_voxel_tests, reference.num_voxel_tests / 4);
        }
      }
    }
  }
  // Three views, one leaving the image, at least two seeing a voxel, one
  // miss allowed: a block that one view rejects and another does not see
  // is empty, as its voxels are.
  CameraSet three;
  three.cameras = {cameras.cameras[0], cameras.cameras[2], cameras.cameras[5]};
  const std::vector<Mask> three_masks = {masks[0], masks[2], masks[5]};
  HullOptions options;
  options.outside = OutsidePolicy::kOccupied;
  options.min_views = 2;
  options.max_misses = 1;
  options.resolution = 64;
  options.extract_surface = false;
  options.bbox = Eigen::AlignedBox3d(Vector3d(-1, -0.05, -1), Vector3d(1, 1.85, 1));
  options.block_levels = 0;
  const HullResult reference = CarveVisualHull(three, three_masks, options);
  EXPECT_GT(reference.num_occupied, 1000);
  for (const int levels : {1, 3, 4}) {
    options.block_levels = levels;
    const HullResult hull = CarveVisualHull(three, three_masks, options);
    EXPECT_TRUE(hull.occupancy.occupied == reference.occupancy.occupied)
        << "three views, levels " << levels << ": " << hull.num_occupied << " against "
        << reference.num_occupied;
  }
}

TEST(Hull, CamerasWithDistortion) {
  // With distortion the block test is an approximation (sampled and
  // padded); on a mild lens it must still agree with the voxel-by-voxel
  // carve, and the hull must hold the sphere.
  const double radius = 0.5;
  const TriangleMesh sphere = MakeIcosphere(4, radius, kCentre);
  CameraSet cameras = Ring(8);
  for (Camera& camera : cameras.cameras) camera.distortion = {-0.08, 0.02, 0.001, -0.001};
  const std::vector<Mask> masks = RenderSilhouettes(sphere, cameras);
  HullOptions options;
  options.resolution = 64;
  const HullResult hull = CarveVisualHull(cameras, masks, options);
  ExpectClosedSinglePiece(hull.mesh, "distorted");
  ExpectContains(hull.mesh, VerticesOf(sphere), hull.surface_spacing, "distorted");
  const double volume = 4.0 / 3.0 * kPi * radius * radius * radius;
  EXPECT_NEAR(hull.occupied_volume, volume, 0.10 * volume);
  options.bbox = hull.working_volume;
  options.extract_surface = false;
  options.block_levels = 0;
  const HullResult reference = CarveVisualHull(cameras, masks, options);
  EXPECT_EQ(reference.num_occupied, hull.num_occupied);
  EXPECT_TRUE(reference.occupancy.occupied == hull.occupancy.occupied);
}

TEST(Hull, AVoxelIsOccupiedWhenItsCentreIsForegroundInEveryView) {
  // The definition, checked voxel by voxel against Camera::Project.
  const TriangleMesh sphere = MakeIcosphere(3, 0.4, kCentre);
  const CameraSet cameras = Ring(5);
  const std::vector<Mask> masks = RenderSilhouettes(sphere, cameras);
  HullOptions options;
  options.resolution = 40;
  options.extract_surface = false;
  const HullResult hull = CarveVisualHull(cameras, masks, options);
  const OccupancyGrid& grid = hull.occupancy;
  int64_t wrong = 0;
  for (int k = 0; k < grid.nz; ++k) {
    for (int j = 0; j < grid.ny; ++j) {
      for (int i = 0; i < grid.nx; ++i) {
        const Vector3d centre = grid.origin + grid.spacing * Vector3d(i, j, k);
        bool expected = true;
        for (size_t v = 0; v < cameras.cameras.size(); ++v) {
          const Eigen::Vector2d p = cameras.cameras[v].Project(centre);
          const int x = static_cast<int>(std::floor(p.x() + 0.5));
          const int y = static_cast<int>(std::floor(p.y() + 0.5));
          expected = expected && masks[v].IsForeground(x, y);
        }
        wrong += expected != (grid.occupied[i + grid.nx * (j + grid.ny * k)] != 0);
      }
    }
  }
  EXPECT_EQ(wrong, 0);
  // The working volume found from the silhouettes holds the sphere.
  EXPECT_TRUE(hull.volume_from_silhouettes);
  EXPECT_TRUE(hull.working_volume.contains(Eigen::AlignedBox3d(
      kCentre - Vector3d::Constant(0.4), kCentre + Vector3d::Constant(0.4))));
}

TEST(Hull, OutsidePolicyForASubjectLeavingAnImage) {
  // Camera 0 is so close that the sphere fills more than its image. Counting
  // the outside as empty cuts the hull to that camera's frustum; counting it
  // as unknown keeps the whole sphere.
  const double radius = 0.5;
  const TriangleMesh sphere = MakeIcosphere(5, radius, kCentre);
  CameraSet cameras = Ring(8);
  cameras.cameras[0] = LookAtCamera(Vector3d(0, 0.9, 1.2), kCentre, 640, 480, 800.0);
  cameras.cameras[0].name = "close";
  const std::vector<Mask> masks = RenderSilhouettes(sphere, cameras);
  const double volume = 4.0 / 3.0 * kPi * radius * radius * radius;

  HullOptions options;
  options.outside = OutsidePolicy::kOccupied;
  const HullResult kept = CarveVisualHull(cameras, masks, options);
  ExpectClosedSinglePiece(kept.mesh, "outside occupied");
  EXPECT_NEAR(kept.mesh_volume, volume, 0.10 * volume);
  ExpectContains(kept.mesh, VerticesOf(sphere), kept.surface_spacing, "outside occupied");

  options.outside = OutsidePolicy::kEmpty;
  const HullResult cut = CarveVisualHull(cameras, masks, options);
  ExpectClosedSinglePiece(cut.mesh, "outside empty");
  EXPECT_LT(cut.mesh_volume, 0.9 * volume);

  // Each voxel of the cut hull is in the kept one (same working volume).
  options.outside = OutsidePolicy::kOccupied;
  options.bbox = kept.working_volume;
  options.extract_surface = false;
  const HullResult a = CarveVisualHull(cameras, masks, options);
  options.outside = OutsidePolicy::kEmpty;
  const HullResult b = CarveVisualHull(cameras, masks, options);
  int64_t extra = 0;
  for (size_t i = 0; i < a.occupancy.occupied.size(); ++i) {
    extra += b.occupancy.occupied[i] && !a.occupancy.occupied[i];
  }
  EXPECT_EQ(extra, 0);
  EXPECT_LT(b.num_occupied, a.num_occupied);
}

TEST(Hull, VoxelSizeAndBoundingBoxOptions) {
  const TriangleMesh sphere = MakeIcosphere(4, 0.3, kCentre);
  const CameraSet cameras = Ring(6);
  const std::vector<Mask> masks = RenderSilhouettes(sphere, cameras);
  HullOptions options;
  options.voxel_size = 0.01;
  options.bbox = Eigen::AlignedBox3d(Vector3d(-0.5, 0.4, -0.4), Vector3d(0.5, 1.4, 0.4));
  const HullResult hull = CarveVisualHull(cameras, masks, options);
  EXPECT_FALSE(hull.volume_from_silhouettes);
  EXPECT_DOUBLE_EQ(hull.occupancy.spacing, 0.01);
  EXPECT_EQ(hull.occupancy.nx, 100);
  EXPECT_EQ(hull.occupancy.ny, 100);
  EXPECT_EQ(hull.occupancy.nz, 80);
  EXPECT_TRUE(hull.working_volume.contains(*options.bbox));
  EXPECT_GT(hull.timings.total, 0);
  EXPECT_GE(hull.timings.total, hull.timings.carve);
  EXPECT_FALSE(HullSummary(hull).empty());
}

TEST(Hull, VertexBoundIsRespected) {
  const TriangleMesh sphere = MakeIcosphere(5, 0.5, kCentre);
  const CameraSet cameras = Ring(8);
  const std::vector<Mask> masks = RenderSilhouettes(sphere, cameras);
  for (const int bound : {500, 2000, 8000}) {
    HullOptions options;
    options.max_vertices = bound;
    const HullResult hull = CarveVisualHull(cameras, masks, options);
    ExpectClosedSinglePiece(hull.mesh, "bound " + std::to_string(bound));
    EXPECT_LE(hull.mesh.NumVertices(), bound);
    EXPECT_GE(hull.mesh.NumVertices(), bound / 2) << "the bound should be used";
    EXPECT_FALSE(hull.max_vertices_exceeded);
  }
}

// ------------------------------------------------------ generated subjects

TEST(Hull, GeneratedSubjectsLieInsideAClosedSinglePieceHull) {
  std::vector<std::pair<std::string, BodyPose>> poses;
  for (const std::string name : {"tpose", "walking", "hands_on_hips", "crouch"}) {
    poses.emplace_back(name, NamedPose(name));
  }
  poses.emplace_back("random 3", RandomPose(3));
  const CameraSet cameras = Ring(8);
  for (const auto& [name, pose] : poses) {
    const SyntheticHuman human = MakeSyntheticHuman(pose, BodyShape());
    const std::vector<Mask> masks = RenderSilhouettes(human.mesh, cameras);
    const double true_volume = MeshVolume(human.mesh);
    for (const int max_vertices : {5000, 0}) {
      HullOptions options;
      options.max_vertices = max_vertices;
      const HullResult hull = CarveVisualHull(cameras, masks, options);
      const std::string what = name + ", max_vertices " + std::to_string(max_vertices);
      ExpectClosedSinglePiece(hull.mesh, what);
      EXPECT_GT(hull.mesh_volume, true_volume) << what;
      EXPECT_GT(hull.occupied_volume, 0.9 * true_volume) << what;
      // To one voxel where the mesh is extracted at the voxel size; to one
      // cell of the extraction grid (about 2 voxels here) under the bound.
      const double tolerance = max_vertices > 0 ? hull.surface_spacing : hull.occupancy.spacing;
      ExpectContains(hull.mesh, VerticesOf(human.mesh), tolerance, what);
      for (const Extremity& extremity : human.extremities) {
        ExpectContains(hull.mesh, {extremity.tip}, tolerance, what + ", " + extremity.name + " tip");
      }
      if (max_vertices > 0 && !hull.max_vertices_exceeded) {
        EXPECT_LE(hull.mesh.NumVertices(), max_vertices) << what;
      }
      // Kept whole beyond the bound only by a little.
      if (max_vertices > 0) {
        EXPECT_LE(hull.mesh.NumVertices(), 2 * max_vertices) << what;
      }
    }
  }
}

TEST(Hull, ThinPartsAreNotCutOffByTheVertexBound) {
  // A 2000-vertex bound asks for an extraction grid of about 4 cm, coarser
  // than the wrists; the hull must keep its hands (it extracts finer, and
  // says that the bound was exceeded, if it has to).
  const SyntheticHuman human = MakeSyntheticHuman(NamedPose("walking"), BodyShape());
  const CameraSet cameras = Ring(8);
  const std::vector<Mask> masks = RenderSilhouettes(human.mesh, cameras);
  HullOptions options;
  options.max_vertices = 2000;
  const HullResult hull = CarveVisualHull(cameras, masks, options);
  ExpectClosedSinglePiece(hull.mesh, "walking, 2000 vertices");
  for (const std::string hand : {"left_hand", "right_hand"}) {
    ExpectContains(hull.mesh, {human.FindExtremity(hand).centre}, hull.surface_spacing, hand);
  }
  EXPECT_TRUE(hull.mesh.NumVertices() <= 2000 || hull.max_vertices_exceeded);
}

TEST(Hull, NoisySilhouettesGiveOnePiece) {
  // Salt-and-pepper and holes: floating pieces are dropped, the hull stays
  // one closed piece.
  const SyntheticHuman human = MakeSyntheticHuman(NamedPose("apose"), BodyShape());
  const CameraSet cameras = Ring(8);
  SilhouetteNoiseOptions noise;
  noise.salt_pepper = 0.002;
  noise.seed = 7;
  const std::vector<Mask> masks = WithNoise(RenderSilhouettes(human.mesh, cameras), noise);
  const HullResult hull = CarveVisualHull(cameras, masks);
  ExpectClosedSinglePiece(hull.mesh, "noisy");
  EXPECT_GE(hull.num_components, 1);
}

// The surface drawn back into the views: clean silhouettes keep the surface
// at the voxels' faces; eroded ones (2 pixels and a missed limb tip per
// view, evaluate's strong noise) leave more of their foreground uncovered,
// and the surface is extracted again, padded.
TEST(Hull, ErodedSilhouettesGetThePaddedSurface) {
  const SyntheticHuman human = MakeSyntheticHuman(NamedPose("apose"), BodyShape());
  const CameraSet cameras = Ring(8);
  const std::vector<Mask> clean = RenderSilhouettes(human.mesh, cameras);
  SilhouetteNoiseOptions noise;
  noise.erode_pixels = 2;
  noise.missed_tips = 1;
  noise.seed = 3;
  const std::vector<Mask> eroded = WithNoise(clean, noise);
  HullOptions options;
  options.surface_offset = 0.5;
  // The fraction of foreground pixels a mesh leaves uncovered, counted here.
  const auto uncovered = [&](const TriangleMesh& mesh, const std::vector<Mask>& masks) {
    const std::vector<Mask> drawn = RenderSilhouettes(mesh, cameras);
    double foreground = 0, missed = 0;
    for (size_t v = 0; v < masks.size(); ++v) {
      for (size_t p = 0; p < masks[v].pixels.size(); ++p) {
        if (!masks[v].pixels[p]) continue;
        ++foreground;
        missed += drawn[v].pixels[p] == 0;
      }
    }
    return missed / foreground;
  };
  const HullResult plain_clean = CarveVisualHull(cameras, clean, options);
  const HullResult plain_eroded = CarveVisualHull(cameras, eroded, options);
  EXPECT_FALSE(plain_clean.uncovered_fraction.has_value());  // unchecked without the option
  EXPECT_EQ(plain_eroded.surface_offset, 0.5);
  options.noisy_surface_offset = 1.0;
  const HullResult checked_clean = CarveVisualHull(cameras, clean, options);
  const HullResult checked_eroded = CarveVisualHull(cameras, eroded, options);
  // (The hull compares against the silhouettes with their small holes
  // filled, a few pixels more foreground.)
  EXPECT_NEAR(checked_clean.uncovered_fraction.value(), uncovered(plain_clean.mesh, clean),
              1e-3);
  EXPECT_NEAR(checked_eroded.uncovered_fraction.value(), uncovered(plain_eroded.mesh, eroded),
              1e-3);
  EXPECT_LT(checked_clean.uncovered_fraction.value(), options.noisy_uncovered);
  EXPECT_GT(checked_eroded.uncovered_fraction.value(), options.noisy_uncovered);
  // Clean: the surface as without the check. Eroded: padded by half a
  // voxel, a larger volume, still one closed piece.
  EXPECT_EQ(checked_clean.surface_offset, 0.5);
  EXPECT_EQ(checked_clean.mesh.NumVertices(), plain_clean.mesh.NumVertices());
  EXPECT_EQ(checked_eroded.surface_offset, 1.0);
  EXPECT_GT(checked_eroded.mesh_volume, 1.1 * plain_eroded.mesh_volume);
  ExpectClosedSinglePiece(checked_eroded.mesh, "padded");
  EXPECT_LT(uncovered(checked_eroded.mesh, eroded), checked_eroded.uncovered_fraction.value());
  // Without the holes' filling the fraction is against the masks as given.
  HullOptions unfilled = options;
  unfilled.fill_holes_area = 0;
  HullOptions unfilled_plain = unfilled;
  unfilled_plain.noisy_surface_offset = 0.0;
  EXPECT_NEAR(CarveVisualHull(cameras, eroded, unfilled).uncovered_fraction.value(),
              uncovered(CarveVisualHull(cameras, eroded, unfilled_plain).mesh, eroded), 1e-12);
  // A "padding" no larger than the surface offset is never applied: the
  // surface stays where it was asked for, unchecked.
  for (const double offset : {1.0, 2.0}) {
    HullOptions thick = options;
    thick.surface_offset = offset;
    const HullResult hull = CarveVisualHull(cameras, eroded, thick);
    EXPECT_FALSE(hull.uncovered_fraction.has_value()) << offset;
    EXPECT_EQ(hull.surface_offset, offset);
  }

  HullOptions bad = options;
  bad.noisy_uncovered = 0.0;
  EXPECT_FALSE(bad.Check());
  bad = options;
  bad.noisy_surface_offset = 5.0;
  EXPECT_FALSE(bad.Check());
}

// A hole in one view carves a tunnel through the hull: the generated
// subject seen by 8 cameras, with discs of radius 3 pixels (29 pixels, the
// strong noise of `evaluate`) punched into every view's silhouette. Filled
// (the default), the hull keeps genus 0 and nearly every voxel; not filled,
// voxels go and the surface gains handles.
TEST(Hull, SmallHolesInTheSilhouettesDoNotTunnelThroughTheHull) {
  const SyntheticHuman human = MakeSyntheticHuman(NamedPose("apose"), BodyShape());
  const CameraSet cameras = Ring(8);
  const std::vector<Mask> clean = RenderSilhouettes(human.mesh, cameras);
  SilhouetteNoiseOptions noise;
  noise.num_holes = 6;
  noise.hole_radius = 3.0;
  noise.seed = 3;
  const std::vector<Mask> holed = WithNoise(clean, noise);
  HullOptions options;
  EXPECT_EQ(options.fill_holes_area, 64);
  const HullResult reference = CarveVisualHull(cameras, clean, options);
  const HullResult filled = CarveVisualHull(cameras, holed, options);
  options.fill_holes_area = 0;
  const HullResult tunnelled = CarveVisualHull(cameras, holed, options);
  const auto count = [](const HullResult& hull) {
    return std::count(hull.occupancy.occupied.begin(), hull.occupancy.occupied.end(), 1);
  };
  // Measured: 23144 voxels clean, 22868 filled (discs that fell across the
  // outline are notches, not holes, and carve), 21040 not filled; Euler
  // characteristic 2, 2 and -4 (three handles).
  EXPECT_LT(4 * (count(reference) - count(filled)), count(reference) - count(tunnelled));
  EXPECT_EQ(AnalyzeMesh(reference.mesh).euler_characteristic, 2);
  EXPECT_EQ(AnalyzeMesh(filled.mesh).euler_characteristic, 2);
  EXPECT_LT(AnalyzeMesh(tunnelled.mesh).euler_characteristic, 2);}

TEST(Silhouette, FillSmallHolesFillsOnlySmallEnclosedHoles) {
  // A 40 x 30 foreground block with holes of 1, 9 (3 x 3), 64 (8 x 8) and
  // 81 (9 x 9) pixels, and a notch open to the outside.
  Mask mask(60, 50);
  for (int y = 5; y < 35; ++y) {
    for (int x = 5; x < 45; ++x) mask.Set(x, y, true);
  }
  const auto punch = [&](int x0, int y0, int size) {
    for (int y = y0; y < y0 + size; ++y) {
      for (int x = x0; x < x0 + size; ++x) mask.Set(x, y, false);
    }
  };
  punch(8, 8, 1);
  punch(12, 8, 3);
  punch(8, 20, 8);
  punch(25, 20, 9);
  for (int y = 5; y < 9; ++y) mask.Set(40, y, false);  // a notch from the top edge
  const Mask filled = FillSmallHoles(mask, 64);
  EXPECT_TRUE(filled.IsForeground(8, 8));
  EXPECT_TRUE(filled.IsForeground(13, 9));
  EXPECT_TRUE(filled.IsForeground(11, 23));  // exactly 64 pixels: filled
  EXPECT_FALSE(filled.IsForeground(29, 24));  // 81 pixels: kept
  EXPECT_FALSE(filled.IsForeground(40, 6));   // open to the outside: kept
  EXPECT_FALSE(filled.IsForeground(0, 0));
  EXPECT_EQ(filled.CountForeground(), mask.CountForeground() + 1 + 9 + 64);
  // Diagonal neighbours do not join background pixels (4-connected): a
  // hole touching the notch only at a corner is still a hole.
  Mask corner = mask;
  corner.Set(41, 9, false);
  EXPECT_TRUE(FillSmallHoles(corner, 64).IsForeground(41, 9));
  // A hole at the image border is not enclosed.
  Mask border(10, 10);
  for (int y = 0; y < 10; ++y) {
    for (int x = 0; x < 10; ++x) border.Set(x, y, x != 0 || y != 5);
  }
  EXPECT_FALSE(FillSmallHoles(border, 64).IsForeground(0, 5));
  // Nothing to do, and bad input.
  EXPECT_EQ(FillSmallHoles(mask, 0).pixels, mask.pixels);
  Mask broken(4, 4);
  broken.pixels.pop_back();
  EXPECT_THROW(FillSmallHoles(broken, 64), std::invalid_argument);
  HullOptions options;
  options.fill_holes_area = -1;
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("fill_holes_area"), std::string::npos) << why;
}

// --------------------------------------------------- the Middlebury dino

TEST(Hull, MiddleburyDinoMatchesItsPublishedBoundingBox) {
  const fs::path dir = fs::path(POSEINIT_SHARED_DATA) / "middlebury_dino_sparse_ring";
  if (!fs::exists(dir / "dinoSR_par.txt")) {
    GTEST_SKIP() << dir << " is absent";
  }
  // The README's recipe: threshold at 0.19 (a value above 0.19 * 255 =
  // 48.45), dilate by 10 pixels, erode by 7; the views of
  // dinoSR_good_silhouette_images.txt. The dino leaves some images, so
  // outside counts as unknown.
  MaskReadOptions read;
  read.threshold = 48;
  const SilhouetteSet set = ReadSilhouetteSet(dir.string(), read);
  ASSERT_EQ(set.masks.size(), 16u);
  std::set<std::string> good;
  {
    std::ifstream in(dir / "dinoSR_good_silhouette_images.txt");
    std::string name;
    while (in >> name) good.insert(name);
  }
  ASSERT_EQ(good.size(), 15u);
  CameraSet cameras = set.cameras;
  cameras.cameras.clear();
  std::vector<Mask> masks;
  SilhouetteNoiseOptions dilate, erode;
  dilate.dilate_pixels = 10;
  erode.erode_pixels = 7;
  for (size_t i = 0; i < set.masks.size(); ++i) {
    if (!good.count(set.cameras.cameras[i].image)) continue;
    cameras.cameras.push_back(set.cameras.cameras[i]);
    masks.push_back(AddSilhouetteNoise(AddSilhouetteNoise(set.masks[i], dilate), erode));
  }
  HullOptions options;
  options.outside = OutsidePolicy::kOccupied;
  const HullResult hull = CarveVisualHull(cameras, masks, options);
  ExpectClosedSinglePiece(hull.mesh, "dino");

  const Vector3d readme_lo(-0.061897, -0.018874, -0.057845);
  const Vector3d readme_hi(0.010897, 0.068227, 0.015495);
  const Vector3d lo = hull.mesh.vertices.colwise().minCoeff().transpose();
  const Vector3d hi = hull.mesh.vertices.colwise().maxCoeff().transpose();
  const double voxel = hull.occupancy.spacing;
  const char* axes = "xyz";
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(hi[a], readme_hi[a], 2 * voxel) << "max " << axes[a];
    if (a != 1) {
      EXPECT_NEAR(lo[a], readme_lo[a], 2 * voxel) << "min " << axes[a];
    }
  }
  // The ring looks down on the dino from 15 to 19 degrees above its base
  // (world +Y is up): no camera sees the base edge-on, so the hull hangs
  // below it, by at most the base's half-width times the tangent of the
  // steepest camera's elevation, and never less than the dino.
  double steepest = 0;
  const Vector3d base = 0.5 * (readme_lo + readme_hi);
  for (const Camera& camera : cameras.cameras) {
    const Vector3d c = camera.Center();
    const double horizontal = std::hypot(c.x() - base.x(), c.z() - base.z());
    steepest = std::max(steepest, (c.y() - readme_lo.y()) / horizontal);
  }
  const double half_width =
      0.5 * std::hypot(readme_hi.x() - readme_lo.x(), readme_hi.z() - readme_lo.z());
  EXPECT_LT(lo.y(), readme_lo.y() + 2 * voxel);
  EXPECT_GT(lo.y(), readme_lo.y() - half_width * steepest - 2 * voxel);
  std::cout << "dino hull bbox (" << lo.transpose() << ") to (" << hi.transpose()
            << "), README (" << readme_lo.transpose() << ") to (" << readme_hi.transpose()
            << "), voxel " << voxel << "; differences in voxels: min "
            << ((lo - readme_lo) / voxel).transpose() << ", max "
            << ((hi - readme_hi) / voxel).transpose() << "\n";
}

// ------------------------------------------------------------- bad input

TEST(Hull, BadInputIsAClearError) {
  const TriangleMesh sphere = MakeIcosphere(3, 0.4, kCentre);
  const CameraSet cameras = Ring(4);
  const std::vector<Mask> masks = RenderSilhouettes(sphere, cameras);

  EXPECT_NE(ErrorOf([&] { CarveVisualHull(CameraSet(), {}); }).find("no views"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { CarveVisualHull(cameras, {}); }).find("4 cameras but 0 masks"),
            std::string::npos);

  std::vector<Mask> small = masks;
  small[2] = Mask(320, 240);
  const std::string size_error = ErrorOf([&] { CarveVisualHull(cameras, small); });
  EXPECT_NE(size_error.find("view 2 (cam02"), std::string::npos) << size_error;
  EXPECT_NE(size_error.find("320x240"), std::string::npos) << size_error;
  EXPECT_NE(size_error.find("640x480"), std::string::npos) << size_error;

  std::vector<Mask> missing = masks;
  missing[1] = Mask();
  const std::string missing_error = ErrorOf([&] { CarveVisualHull(cameras, missing); });
  EXPECT_NE(missing_error.find("view 1 (cam01"), std::string::npos) << missing_error;
  EXPECT_NE(missing_error.find("no silhouette"), std::string::npos) << missing_error;

  std::vector<Mask> blank = masks;
  blank[3] = Mask(640, 480);
  const std::string empty_error = ErrorOf([&] { CarveVisualHull(cameras, blank); });
  EXPECT_NE(empty_error.find("view 3 (cam03"), std::string::npos) << empty_error;
  EXPECT_NE(empty_error.find("empty"), std::string::npos) << empty_error;

  HullOptions bad;
  bad.resolution = 1;
  EXPECT_NE(ErrorOf([&] { CarveVisualHull(cameras, masks, bad); }).find("resolution"),
            std::string::npos);
  bad = HullOptions();
  bad.outside = OutsidePolicy::kOccupied;
  bad.min_views = 5;
  EXPECT_NE(ErrorOf([&] { CarveVisualHull(cameras, masks, bad); }).find("min_views"),
            std::string::npos);
  CameraSet broken = cameras;
  broken.cameras[0].fx = 0;
  EXPECT_NE(ErrorOf([&] { CarveVisualHull(broken, masks); }).find("view 0 (cam00"),
            std::string::npos);
}

TEST(Hull, SilhouettesSharingNoVolumeGiveAnEmptyHull) {
  // Two cameras side by side looking the same way, each seeing a sphere
  // near the outer edge of its image: their cones part.
  CameraSet cameras;
  cameras.cameras.push_back(LookAtCamera(Vector3d(-0.5, 0, 0), Vector3d(-0.5, 0, 5), 320, 240, 300));
  cameras.cameras.push_back(LookAtCamera(Vector3d(0.5, 0, 0), Vector3d(0.5, 0, 5), 320, 240, 300));
  cameras.cameras[0].name = "left";
  cameras.cameras[1].name = "right";
  // LookAtCamera's image x runs along world -X for these cameras.
  const std::vector<Mask> masks = {
      RenderSilhouette(MakeIcosphere(3, 0.3, Vector3d(-2.5, 0, 5)), cameras.cameras[0]),
      RenderSilhouette(MakeIcosphere(3, 0.3, Vector3d(2.5, 0, 5)), cameras.cameras[1])};
  ASSERT_GT(masks[0].CountForeground(), 100);
  ASSERT_GT(masks[1].CountForeground(), 100);
  const std::string error = ErrorOf([&] { CarveVisualHull(cameras, masks); });
  EXPECT_NE(error.find("hull is empty"), std::string::npos) << error;
  EXPECT_NE(error.find("view 1 (right)"), std::string::npos) << error;

  // Cones that meet, but not inside a given box.
  const TriangleMesh sphere = MakeIcosphere(3, 0.3, kCentre);
  const CameraSet ring = Ring(4);
  HullOptions options;
  options.bbox = Eigen::AlignedBox3d(Vector3d(2, 2, 2), Vector3d(3, 3, 3));
  const std::string box_error =
      ErrorOf([&] { CarveVisualHull(ring, RenderSilhouettes(sphere, ring), options); });
  EXPECT_NE(box_error.find("hull is empty"), std::string::npos) << box_error;

  // Opposite cameras of a ring (0 and 2) that see small spheres on
  // opposite sides (world +X and -X): their cones part, while the other two
  // views see both.
  const CameraSet four = Ring(4);
  const TriangleMesh plus_x = MakeIcosphere(3, 0.1, kCentre + Vector3d(0.6, 0, 0));
  const TriangleMesh minus_x = MakeIcosphere(3, 0.1, kCentre + Vector3d(-0.6, 0, 0));
  const TriangleMesh middle = MakeIcosphere(3, 0.1, kCentre);
  const TriangleMesh both = testing_meshes::Concatenate(plus_x, minus_x);
  const TriangleMesh all = testing_meshes::Concatenate(both, middle);
  const std::vector<Mask> opposite = {
      RenderSilhouette(plus_x, four.cameras[0]), RenderSilhouette(all, four.cameras[1]),
      RenderSilhouette(minus_x, four.cameras[2]), RenderSilhouette(all, four.cameras[3])};
  const std::string opposite_error = ErrorOf([&] { CarveVisualHull(four, opposite); });
  EXPECT_NE(opposite_error.find("hull is empty"), std::string::npos) << opposite_error;
  EXPECT_NE(opposite_error.find("view 2 (cam02"), std::string::npos) << opposite_error;

  // Camera 0 sees the two outer spheres, camera 2 only the middle one: the
  // bounding rectangles' cones meet, the silhouettes do not.
  const std::vector<Mask> gap = {
      RenderSilhouette(both, four.cameras[0]), RenderSilhouette(all, four.cameras[1]),
      RenderSilhouette(middle, four.cameras[2]), RenderSilhouette(all, four.cameras[3])};
  const std::string gap_error = ErrorOf([&] { CarveVisualHull(four, gap); });
  EXPECT_NE(gap_error.find("hull is empty"), std::string::npos) << gap_error;
}

TEST(Hull, OneViewDoesNotBoundAVolume) {
  const CameraSet one = Ring(1);
  const std::vector<Mask> masks = RenderSilhouettes(MakeIcosphere(3, 0.3, kCentre), one);
  const std::string error = ErrorOf([&] { CarveVisualHull(one, masks); });
  EXPECT_NE(error.find("do not bound a volume"), std::string::npos) << error;
  HullOptions options;
  options.bbox = Eigen::AlignedBox3d(Vector3d(-0.5, 0.4, -0.5), Vector3d(0.5, 1.4, 0.5));
  options.resolution = 32;
  EXPECT_GT(CarveVisualHull(one, masks, options).num_occupied, 0);
}

// ----------------------------------------------------------- silhouette sets

// Writes a silhouette set of a sphere into `dir` (cameras.yaml and PNGs).
CameraSet WriteSphereSet(const fs::path& dir, const std::string& camera_file = "cameras.yaml") {
  CameraSet cameras = Ring(4);
  const std::vector<Mask> masks = RenderSilhouettes(MakeIcosphere(3, 0.4, kCentre), cameras);
  for (size_t v = 0; v < masks.size(); ++v) {
    WriteMask((dir / cameras.cameras[v].image).string(), masks[v]);
  }
  WriteCameraSet((dir / camera_file).string(), cameras);
  return cameras;
}

TEST(SilhouetteSet, ReadsAFolderAndCarvesIt) {
  const fs::path dir = TempDir("folder");
  const CameraSet written = WriteSphereSet(dir);
  const SilhouetteSet set = ReadSilhouetteSet(dir.string());
  EXPECT_EQ(set.camera_file, (dir / "cameras.yaml").string());
  ASSERT_EQ(set.masks.size(), 4u);
  const std::vector<Mask> rendered =
      RenderSilhouettes(MakeIcosphere(3, 0.4, kCentre), written);
  for (size_t v = 0; v < 4; ++v) EXPECT_EQ(set.masks[v].pixels, rendered[v].pixels);
  // The camera file itself works too.
  EXPECT_EQ(ReadSilhouetteSet((dir / "cameras.yaml").string()).masks.size(), 4u);
  EXPECT_GT(CarveVisualHull(set.cameras, set.masks).num_occupied, 0);
}

TEST(SilhouetteSet, FindsTheCameraFile) {
  const fs::path one = TempDir("one_yaml");
  WriteSphereSet(one, "rig.yml");
  EXPECT_EQ(FindCameraFile(one.string()), (one / "rig.yml").string());

  const fs::path two = TempDir("two_yaml");
  WriteSphereSet(two, "a.yaml");
  WriteSphereSet(two, "b.yaml");
  const std::string several = ErrorOf([&] { FindCameraFile(two.string()); });
  EXPECT_NE(several.find("several camera files"), std::string::npos) << several;
  WriteSphereSet(two, "cameras.yaml");  // preferred over the others
  EXPECT_EQ(FindCameraFile(two.string()), (two / "cameras.yaml").string());

  const fs::path none = TempDir("none");
  const std::string no_file = ErrorOf([&] { ReadSilhouetteSet(none.string()); });
  EXPECT_NE(no_file.find("no camera file"), std::string::npos) << no_file;
  const std::string no_dir =
      ErrorOf([&] { ReadSilhouetteSet((none / "missing").string()); });
  EXPECT_NE(no_dir.find("missing"), std::string::npos) << no_dir;

  const fs::path data = fs::path(POSEINIT_SHARED_DATA) / "middlebury_dino_sparse_ring";
  if (fs::exists(data / "dinoSR_par.txt")) {
    EXPECT_EQ(FindCameraFile(data.string()), (data / "dinoSR_par.txt").string());
  }
}

TEST(SilhouetteSet, MissingOrWrongImagesAreClearErrors) {
  const fs::path dir = TempDir("bad_images");
  CameraSet cameras = WriteSphereSet(dir);
  const std::string yaml = (dir / "cameras.yaml").string();

  // A camera without its image takes the one beside the camera file with
  // its name's stem (cam01.png) ...
  CameraSet no_image = cameras;
  no_image.cameras[1].image.clear();
  WriteCameraSet(yaml, no_image);
  EXPECT_EQ(ReadSilhouetteSet(dir.string()).pairing, "by name stem beside the camera file");
  // ... and without one, it is an error.
  no_image.cameras[1].name = "lost";
  WriteCameraSet(yaml, no_image);
  const std::string none = ErrorOf([&] { ReadSilhouetteSet(dir.string()); });
  EXPECT_NE(none.find("camera #1 (lost)"), std::string::npos) << none;
  EXPECT_NE(none.find("no image"), std::string::npos) << none;

  // A missing file.
  WriteCameraSet(yaml, cameras);
  fs::remove(dir / cameras.cameras[2].image);
  const std::string missing = ErrorOf([&] { ReadSilhouetteSet(dir.string()); });
  EXPECT_NE(missing.find("camera #2 (cam02)"), std::string::npos) << missing;
  EXPECT_NE(missing.find(cameras.cameras[2].image), std::string::npos) << missing;

  // An image of the wrong size.
  WriteMask((dir / cameras.cameras[2].image).string(), Mask(320, 240));
  const std::string size = ErrorOf([&] { ReadSilhouetteSet(dir.string()); });
  EXPECT_NE(size.find("320x240"), std::string::npos) << size;
  EXPECT_NE(size.find("640x480"), std::string::npos) << size;

  // An empty silhouette is a bad view (--skip-bad-views would leave it out).
  WriteMask((dir / cameras.cameras[2].image).string(), Mask(640, 480));
  const std::string empty = ErrorOf([&] { ReadSilhouetteSet(dir.string()); });
  EXPECT_NE(empty.find("camera #2 (cam02)"), std::string::npos) << empty;
  EXPECT_NE(empty.find("empty"), std::string::npos) << empty;
  EXPECT_NE(empty.find("--skip-bad-views"), std::string::npos) << empty;
  // And the carve, given one, names it too.
  std::vector<Mask> masks = RenderSilhouettes(MakeIcosphere(3, 0.4, kCentre), cameras);
  masks[2] = Mask(640, 480);
  const std::string carved = ErrorOf([&] { CarveVisualHull(cameras, masks); });
  EXPECT_NE(carved.find("view 2 (cam02"), std::string::npos) << carved;
  EXPECT_NE(carved.find("empty"), std::string::npos) << carved;
}

}  // namespace
}  // namespace poseinit

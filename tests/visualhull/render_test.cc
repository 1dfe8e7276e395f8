// Copyright poseinit authors. The silhouette renderer, its noise, and mask
// files. Truth comes from analytic shapes (discs, conics, convex hulls,
// planes) and from ray casting, never from the rasteriser itself.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "poseinit/visualhull/camera.h"
#include "poseinit/visualhull/mesh_io.h"
#include "poseinit/visualhull/noise.h"
#include "poseinit/visualhull/render.h"
#include "poseinit/visualhull/silhouette.h"
#include "test_meshes.h"
#include "test_util.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;
using testing_meshes::Concatenate;
using testing_meshes::LookAtCamera;
using testing_meshes::MakeBox;
using testing_meshes::MakeIcosphere;
using testing_util::ErrorOf;
using testing_meshes::RingCameras;

fs::path TempDir() { return testing_util::TestDir("poseinit_render_test_"); }


// A camera at the origin looking down +Z with the given intrinsics.
Camera AxisCamera(int width, int height, double f, double cx, double cy) {
  Camera camera;
  camera.width = width;
  camera.height = height;
  camera.fx = camera.fy = f;
  camera.cx = cx;
  camera.cy = cy;
  return camera;
}

TriangleMesh Quad(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                  const Eigen::Vector3d& c, const Eigen::Vector3d& d,
                  bool other_diagonal = false) {
  TriangleMesh mesh;
  mesh.vertices.resize(4, 3);
  mesh.vertices << a.transpose(), b.transpose(), c.transpose(), d.transpose();
  mesh.faces.resize(2, 3);
  if (other_diagonal) {
    mesh.faces << 0, 1, 3, 1, 2, 3;
  } else {
    mesh.faces << 0, 1, 2, 0, 2, 3;
  }
  return mesh;
}

// Compares a mask with a truth that says, per pixel centre, 1 (inside), 0
// (outside) or -1 (too close to call). Returns the number of pixels
// checked; reports up to 5 mismatches.
int64_t ExpectMatches(const Mask& mask, const std::function<int(int, int)>& truth,
                      const std::string& what) {
  int64_t checked = 0, wrong = 0;
  for (int y = 0; y < mask.height; ++y) {
    for (int x = 0; x < mask.width; ++x) {
      const int expected = truth(x, y);
      if (expected < 0) continue;
      ++checked;
      if (mask.IsForeground(x, y) != (expected == 1)) {
        if (++wrong <= 5) {
          ADD_FAILURE() << what << ": pixel (" << x << ", " << y << ") should be "
                        << (expected ? "foreground" : "background");
        }
      }
    }
  }
  EXPECT_EQ(wrong, 0) << what;
  return checked;
}

// ----------------------------------------------------------- exactness

TEST(Render, PixelCentresOnTheBoundaryAreInside) {
  // A square whose corners project exactly onto pixel centres (10, 5) and
  // (20, 15): 11 x 11 centres lie inside or on its boundary, for either
  // diagonal, in either orientation, at any depth.
  const Camera camera = AxisCamera(40, 30, 1.0, 0.0, 0.0);
  for (const double depth : {1.0, 2.0, 8.0}) {
    for (const bool diagonal : {false, true}) {
      for (const bool flip : {false, true}) {
        Eigen::Vector3d a(10, 5, 1), b(20, 5, 1), c(20, 15, 1), d(10, 15, 1);
        if (flip) std::swap(b, d);
        const TriangleMesh quad =
            Quad(a * depth, b * depth, c * depth, d * depth, diagonal);
        const Mask mask = RenderSilhouette(quad, camera);
        EXPECT_EQ(mask.CountForeground(), 121);
        ExpectMatches(
            mask,
            [](int x, int y) { return x >= 10 && x <= 20 && y >= 5 && y <= 15; },
            "square at depth " + std::to_string(depth));
      }
    }
  }
}

TEST(Render, FanAroundAPixelCentreHasNoCrack) {
  // Many thin triangles meeting at one pixel centre, each edge shared: the
  // centre and the pixel centres on the spokes must all be covered.
  const Camera camera = AxisCamera(41, 41, 1.0, 0.0, 0.0);
  const int n = 64;
  TriangleMesh fan;
  fan.vertices.resize(n + 1, 3);
  fan.faces.resize(n, 3);
  fan.vertices.row(0) << 20, 20, 1;
  for (int i = 0; i < n; ++i) {
    const double angle = 2 * M_PI * i / n;
    fan.vertices.row(i + 1) << 20 + 15 * std::cos(angle), 20 + 15 * std::sin(angle), 1;
    fan.faces.row(i) << 0, i + 1, (i + 1) % n + 1;
  }
  const Mask mask = RenderSilhouette(fan, camera);
  // Inside the inscribed circle of the 64-gon, every centre is covered.
  const double inner = 15 * std::cos(M_PI / n);
  ExpectMatches(
      mask,
      [&](int x, int y) {
        const double r = std::hypot(x - 20.0, y - 20.0);
        return r < inner - 1e-9 ? 1 : r > 15 + 1e-9 ? 0 : -1;
      },
      "fan");
}

TEST(Render, SharedEdgesThroughPixelCentresLeaveNoCrack) {
  // Two triangles sharing a diagonal P-Q that passes, in exact arithmetic,
  // through pixel centres c + m (dx, dy); rounded, P and Q leave those
  // centres a hair to either side. Together the triangles cover a quad that
  // contains the centres well inside, so each must be covered by one of
  // them.
  const Camera camera = AxisCamera(48, 48, 1.0, 0.0, 0.0);
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> step(-3, 3), centre(18, 29);
  std::uniform_real_distribution<double> length(1.1, 4.9), side(3.0, 9.0);
  int cases = 0, centres = 0;
  while (cases < 3000) {
    const int dx = step(rng), dy = step(rng);
    if (dx == 0 && dy == 0) continue;
    const Eigen::Vector2d c(centre(rng), centre(rng)), d(dx, dy);
    const double s = length(rng), t = length(rng);
    const Eigen::Vector2d p = c - s * d, q = c + t * d;
    const Eigen::Vector2d normal = Eigen::Vector2d(-d.y(), d.x()).normalized();
    const Eigen::Vector2d a = c + side(rng) * normal, b = c - side(rng) * normal;
    TriangleMesh mesh;
    mesh.vertices.resize(4, 3);
    mesh.vertices << p.x(), p.y(), 1, q.x(), q.y(), 1, a.x(), a.y(), 1, b.x(), b.y(), 1;
    mesh.faces.resize(2, 3);
    mesh.faces << 0, 1, 2, 1, 0, 3;
    const Mask mask = RenderSilhouette(mesh, camera);
    for (int m = -1; m <= 1; ++m) {
      const Eigen::Vector2d on = c + m * d;  // strictly between P and Q
      ASSERT_TRUE(mask.IsForeground(static_cast<int>(on.x()), static_cast<int>(on.y())))
          << "crack at (" << on.x() << ", " << on.y() << "), diagonal (" << p.transpose()
          << ") - (" << q.transpose() << ")";
      ++centres;
    }
    ++cases;
  }
  EXPECT_EQ(centres, 3 * cases);
}

// Ray casting (Moller-Trumbore) in the camera frame: 1 when the pixel's ray
// clearly hits a triangle at depth >= near, 0 when it clearly hits none,
// -1 when within `slack` (barycentric) of an edge or of the near plane.
int RayCastTruth(const TriangleMesh& mesh, const Camera& camera, double near,
                 int x, int y) {
  const double slack = 1e-7;
  const Eigen::Vector3d ray((x - camera.cx) / camera.fx, (y - camera.cy) / camera.fy, 1);
  bool ambiguous = false;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d a = camera.ToCamera(mesh.vertices.row(mesh.faces(f, 0)));
    const Eigen::Vector3d b = camera.ToCamera(mesh.vertices.row(mesh.faces(f, 1)));
    const Eigen::Vector3d c = camera.ToCamera(mesh.vertices.row(mesh.faces(f, 2)));
    const Eigen::Vector3d e1 = b - a, e2 = c - a;
    const Eigen::Vector3d p = ray.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-12) continue;  // parallel to the ray
    const Eigen::Vector3d s = -a;
    const double u = s.dot(p) / det;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = ray.dot(q) / det;
    const double t = e2.dot(q) / det;  // = camera depth, since ray.z = 1
    const double w = 1 - u - v;
    const double margin = std::min({u, v, w});
    if (margin < -slack) continue;
    if (t < near - 1e-9) continue;
    if (margin > slack && t > near + 1e-9) return 1;
    ambiguous = true;
  }
  return ambiguous ? -1 : 0;
}

TEST(Render, MatchesRayCastingOnATriangleSoup) {
  // Random triangles, some crossing the near plane or wholly behind the
  // camera, some nearly edge-on.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> lateral(-1.5, 1.5), depth(-0.5, 3.0),
      offset(-0.5, 0.5);
  TriangleMesh soup;
  const int n = 60;
  soup.vertices.resize(3 * n, 3);
  soup.faces.resize(n, 3);
  for (int f = 0; f < n; ++f) {
    const Eigen::Vector3d centre(lateral(rng), lateral(rng), depth(rng));
    for (int k = 0; k < 3; ++k) {
      soup.vertices.row(3 * f + k) =
          centre + Eigen::Vector3d(offset(rng), offset(rng), 2 * offset(rng));
    }
  }
  for (int f = 0; f < n; ++f) soup.faces.row(f) << 3 * f, 3 * f + 1, 3 * f + 2;
  Camera camera = AxisCamera(64, 48, 30.0, 31.7, 23.2);
  RenderOptions options;
  options.near = 0.05;
  const Mask mask = RenderSilhouette(soup, camera, options);
  const int64_t checked = ExpectMatches(
      mask, [&](int x, int y) { return RayCastTruth(soup, camera, options.near, x, y); },
      "triangle soup");
  EXPECT_GT(checked, 64 * 48 * 9 / 10);
  EXPECT_GT(mask.CountForeground(), 64 * 48 / 10);
  EXPECT_LT(mask.CountForeground(), 64 * 48);
}

TEST(Render, NearPlaneClipsAFloorUnderTheCamera) {
  // An open floor, 20 m square, 1.5 m under a camera looking level; it
  // extends behind the camera. Truth: the ray of pixel (x, y) below the
  // horizon meets the floor at depth z = 1.5 f / (y - cy).
  const double h = 1.5, half = 10.0, f = 200.0;
  const TriangleMesh floor = Quad({-half, h, -half}, {half, h, -half}, {half, h, half},
                                  {-half, h, half});
  const Camera camera = AxisCamera(320, 240, f, 159.5, 119.5);
  RenderOptions options;
  options.near = 0.01;
  const Mask mask = RenderSilhouette(floor, camera, options);
  auto inside = [&](double x, double y) {
    if (y <= camera.cy) return false;
    const double z = h * f / (y - camera.cy);
    return z >= options.near && z <= half && std::abs(z * (x - camera.cx) / f) <= half;
  };
  ExpectMatches(
      mask,
      [&](int x, int y) {
        const bool centre = inside(x, y);
        for (const double dx : {-0.5, 0.5}) {
          for (const double dy : {-0.5, 0.5}) {
            if (inside(x + dx, y + dy) != centre) return -1;
          }
        }
        return centre ? 1 : 0;
      },
      "floor");
  EXPECT_GT(mask.CountForeground(), 320 * 40);
}

TEST(Render, TrianglesBehindTheCameraAreNotSeen) {
  const TriangleMesh behind = Quad({-1, -1, -2}, {1, -1, -2}, {1, 1, -2}, {-1, 1, -2});
  EXPECT_EQ(RenderSilhouette(behind, AxisCamera(64, 48, 50, 32, 24)).CountForeground(), 0);
}

// -------------------------------------------------------------- spheres

// Area, in pixels, of the perspective image of a sphere (centre in camera
// coordinates, radius r; wholly in front): the conic of its tangent cone,
// Q = c c^T - (|c|^2 - r^2) I, has area pi |det Q| / |det Q2|^(3/2) in
// normalised coordinates (Q2: the leading 2 x 2 block), times fx fy.
double SphereImageArea(const Eigen::Vector3d& centre, double r, double fx, double fy) {
  const Eigen::Matrix3d q =
      centre * centre.transpose() - (centre.squaredNorm() - r * r) * Eigen::Matrix3d::Identity();
  const double det2 = q.topLeftCorner<2, 2>().determinant();
  return M_PI * std::abs(q.determinant()) / std::pow(std::abs(det2), 1.5) * fx * fy;
}

TEST(Render, SphereConicAreaFormula) {
  // On the optical axis the image is a disc of radius f r / sqrt(d^2 - r^2).
  const double r = 0.5, d = 3.0, f = 500;
  const double radius = f * r / std::sqrt(d * d - r * r);
  EXPECT_NEAR(SphereImageArea({0, 0, d}, r, f, f), M_PI * radius * radius, 1e-6);
}

TEST(Render, SphereCoversTheAnalyticArea) {
  const double r = 0.5;
  const Eigen::Vector3d centre(0.2, 1.0, -0.1);
  const TriangleMesh sphere = MakeIcosphere(5, r, centre);
  // On-axis views from around the sphere, and views looking past it (the
  // image is then an ellipse).
  CameraSet cameras = RingCameras(6, 3.0, 1.4, centre, 640, 480, 500.0);
  cameras.cameras.push_back(LookAtCamera(centre + Eigen::Vector3d(0.3, 3.5, 0.2), centre,
                                         640, 480, 450.0));
  for (const Eigen::Vector3d& past : {Eigen::Vector3d(0.8, 0.3, 0), Eigen::Vector3d(-0.5, -0.6, 0.4),
                                      Eigen::Vector3d(0, 0.7, -0.9)}) {
    cameras.cameras.push_back(LookAtCamera(centre + Eigen::Vector3d(1.0, 0.5, 2.6),
                                           centre + past, 640, 480, 520.0));
  }
  const std::vector<Mask> masks = RenderSilhouettes(sphere, cameras);
  ASSERT_EQ(masks.size(), cameras.cameras.size());
  for (size_t i = 0; i < masks.size(); ++i) {
    const Camera& camera = cameras.cameras[i];
    const Eigen::Vector3d c = camera.ToCamera(centre);
    const double expected = SphereImageArea(c, r, camera.fx, camera.fy);
    const double area = static_cast<double>(masks[i].CountForeground());
    EXPECT_NEAR(area / expected, 1.0, 0.01) << "camera " << i << ": " << area
                                            << " pixels, analytic " << expected;
    // Not cut by the image border.
    const Eigen::Vector2d p = camera.Project(centre);
    EXPECT_GT(p.x(), 150);
    EXPECT_LT(p.x(), 490);
  }
}

// ----------------------------------------------------------------- cube

TEST(Render, CubeIsTheHullOfItsProjectedCorners) {
  const TriangleMesh cube = MakeBox(Eigen::Vector3d(-0.4, 0.1, -0.3), Eigen::Vector3d(0.4, 0.9, 0.5));
  const Eigen::Vector3d middle(0, 0.5, 0.1);
  CameraSet cameras = RingCameras(5, 3.0, 1.7, middle, 320, 240, 260.0);
  cameras.cameras.push_back(LookAtCamera({0.5, 4, 0.3}, middle, 320, 240, 300.0));
  cameras.cameras.push_back(LookAtCamera({-2, -1.5, 1.2}, {0.3, 0.8, 0}, 320, 240, 240.0));
  const std::vector<Mask> masks = RenderSilhouettes(cube, cameras);
  for (size_t i = 0; i < masks.size(); ++i) {
    const Camera& camera = cameras.cameras[i];
    std::vector<cv::Point2f> corners;
    for (int v = 0; v < 8; ++v) {
      const Eigen::Vector2d p = camera.Project(cube.vertices.row(v));
      corners.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
    }
    std::vector<cv::Point2f> hull;
    cv::convexHull(corners, hull);
    const int64_t checked = ExpectMatches(
        masks[i],
        [&](int x, int y) {
          const double d = cv::pointPolygonTest(hull, cv::Point2f(x, y), true);
          return d > 1.0 ? 1 : d < -1.0 ? 0 : -1;
        },
        "cube, camera " + std::to_string(i));
    EXPECT_GT(checked, 320 * 240 * 9 / 10);
    EXPECT_NEAR(static_cast<double>(masks[i].CountForeground()) / cv::contourArea(hull), 1.0,
                0.02);
  }
}

TEST(Render, BackFaceCullingKeepsClosedSilhouettes) {
  const TriangleMesh mesh = Concatenate(
      MakeIcosphere(3, 0.4, {0, 1, 0}), MakeBox(Eigen::Vector3d(0.2, 0.2, 0.2), Eigen::Vector3d(0.9, 0.6, 0.5)));
  const CameraSet cameras = RingCameras(4, 3.0, 1.5, {0, 0.8, 0}, 200, 150, 180.0);
  RenderOptions culled;
  culled.cull_back_faces = true;
  const std::vector<Mask> all = RenderSilhouettes(mesh, cameras);
  const std::vector<Mask> front = RenderSilhouettes(mesh, cameras, culled);
  for (size_t i = 0; i < all.size(); ++i) {
    // A pixel centre exactly on a silhouette edge may differ; none here.
    EXPECT_EQ(all[i].pixels, front[i].pixels) << "camera " << i;
  }
}

TEST(Render, ThreadsDoNotChangeTheResult) {
  const TriangleMesh mesh = MakeIcosphere(4, 0.6, {0, 1, 0});
  const CameraSet cameras = RingCameras(5, 2.5, 1.2, {0, 1, 0}, 160, 120, 150.0);
  RenderOptions options;
  options.num_threads = 1;
  const std::vector<Mask> one = RenderSilhouettes(mesh, cameras, options);
  for (const int threads : {0, 2, 3, 8}) {
    options.num_threads = threads;
    const std::vector<Mask> many = RenderSilhouettes(mesh, cameras, options);
    ASSERT_EQ(many.size(), one.size());
    for (size_t i = 0; i < one.size(); ++i) {
      EXPECT_EQ(many[i].pixels, one[i].pixels);
      EXPECT_EQ(RenderSilhouette(mesh, cameras.cameras[i]).pixels, one[i].pixels);
    }
  }
  EXPECT_TRUE(RenderSilhouettes(mesh, CameraSet()).empty());
}

// ---------------------------------------------------- the bundled meshes

// For every vertex: some foreground pixel among the 3 x 3 around its
// projection (so the vertex is inside, or within a pixel of, the
// silhouette). Returns the number of vertices that fail.
int VerticesOutsideSilhouette(const TriangleMesh& mesh, const Camera& camera,
                              const Mask& mask) {
  int outside = 0;
  for (int v = 0; v < mesh.NumVertices(); ++v) {
    const Eigen::Vector2d p = camera.Project(mesh.vertices.row(v));
    const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
    bool found = false;
    for (int dy = -1; dy <= 1 && !found; ++dy) {
      for (int dx = -1; dx <= 1 && !found; ++dx) found = mask.IsForeground(x + dx, y + dy);
    }
    outside += !found;
  }
  return outside;
}

TEST(Render, BundledMeshesProjectInsideTheirSilhouettes) {
  const fs::path data(POSEINIT_SHARED_DATA);
  if (!fs::is_directory(data)) {
    GTEST_SKIP() << "shared data folder " << data << " is absent";
  }
  int rendered = 0;
  for (const auto& entry : fs::recursive_directory_iterator(data)) {
    if (entry.path().extension() != ".obj") continue;
    const TriangleMesh mesh = ReadMesh(entry.path().string());
    const Eigen::Vector3d lo = mesh.vertices.colwise().minCoeff();
    const Eigen::Vector3d hi = mesh.vertices.colwise().maxCoeff();
    const Eigen::Vector3d middle = (lo + hi) / 2;
    const double size = (hi - lo).norm();
    // A ring that sees the whole subject, one camera above, and one with
    // lens distortion.
    CameraSet cameras =
        RingCameras(8, 1.6 * size, middle.y() + 0.2 * size, middle, 640, 480, 500.0);
    cameras.cameras.push_back(
        LookAtCamera(middle + Eigen::Vector3d(0.1, 1.6, 0.2) * size, middle, 640, 480, 500.0));
    Camera distorted = cameras.cameras[1];
    distorted.distortion = {-0.2, 0.05, 0.001, -0.001};
    cameras.cameras.push_back(distorted);
    const std::vector<Mask> masks = RenderSilhouettes(mesh, cameras);
    for (size_t i = 0; i < masks.size(); ++i) {
      const int64_t count = masks[i].CountForeground();
      EXPECT_GT(count, 1000) << entry.path() << " camera " << i;
      EXPECT_LT(count, 640 * 480 / 2) << entry.path() << " camera " << i;
      EXPECT_EQ(VerticesOutsideSilhouette(mesh, cameras.cameras[i], masks[i]), 0)
          << entry.path() << " camera " << i;
    }
    if (entry.path().stem() == "makehuman_body") {
      WriteMask((TempDir() / "makehuman_cam00.png").string(), masks[0]);
    }
    ++rendered;
  }
  EXPECT_GE(rendered, 4);
}

// ----------------------------------------------------------- bad input

TEST(Render, ZeroImageSizeIsAnError) {
  const TriangleMesh mesh = MakeIcosphere(1);
  CameraSet cameras = RingCameras(3, 3.0, 0.0, {0, 0, 0}, 64, 48, 50.0);
  cameras.cameras[1].width = 0;
  const std::string message = ErrorOf([&] { RenderSilhouettes(mesh, cameras); });
  EXPECT_NE(message.find("camera 1 (cam01)"), std::string::npos) << message;
  cameras.cameras[1].width = 64;
  cameras.cameras[2].height = 0;
  EXPECT_NE(ErrorOf([&] { RenderSilhouettes(mesh, cameras); }).find("camera 2"),
            std::string::npos);
  EXPECT_FALSE(ErrorOf([&] { RenderSilhouette(mesh, cameras.cameras[2]); }).empty());
}

TEST(Render, BadMeshOrOptionsAreErrors) {
  const CameraSet cameras = RingCameras(2, 3.0, 0.0, {0, 0, 0}, 64, 48, 50.0);
  TriangleMesh mesh = MakeIcosphere(1);
  mesh.faces(7, 2) = mesh.NumVertices();
  EXPECT_NE(ErrorOf([&] { RenderSilhouettes(mesh, cameras); }).find("face 7"),
            std::string::npos);
  mesh = MakeIcosphere(1);
  mesh.vertices(3, 1) = std::nan("");
  EXPECT_NE(ErrorOf([&] { RenderSilhouettes(mesh, cameras); }).find("vertex 3"),
            std::string::npos);
  RenderOptions options;
  options.near = 0;
  EXPECT_NE(ErrorOf([&] { RenderSilhouettes(MakeIcosphere(1), cameras, options); }).find("near"),
            std::string::npos);
  options = RenderOptions();
  options.num_threads = -1;
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("num_threads"), std::string::npos);
}

// ---------------------------------------------------------------- noise

Mask DiscMask(int width, int height, double cx, double cy, double radius) {
  Mask mask(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) mask.Set(x, y, std::hypot(x - cx, y - cy) <= radius);
  }
  return mask;
}

bool IsSubset(const Mask& a, const Mask& b) {
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    if (a.pixels[i] && !b.pixels[i]) return false;
  }
  return true;
}

TEST(Noise, DefaultOptionsChangeNothing) {
  const Mask mask = DiscMask(80, 60, 40, 30, 20);
  SilhouetteNoiseOptions options;
  EXPECT_TRUE(options.IsNoiseFree());
  EXPECT_TRUE(options.Check());
  EXPECT_EQ(AddSilhouetteNoise(mask, options).pixels, mask.pixels);
}

TEST(Noise, ErosionShrinksAndDilationGrows) {
  const double radius = 40;
  const Mask mask = DiscMask(200, 150, 100, 75, radius);
  for (const int k : {1, 3, 6}) {
    SilhouetteNoiseOptions erode;
    erode.erode_pixels = k;
    const Mask eroded = AddSilhouetteNoise(mask, erode);
    EXPECT_TRUE(IsSubset(eroded, mask));
    const double ratio_in = eroded.CountForeground() / (M_PI * (radius - k) * (radius - k));
    EXPECT_NEAR(ratio_in, 1.0, 0.05) << "erode " << k;
    SilhouetteNoiseOptions dilate;
    dilate.dilate_pixels = k;
    const Mask dilated = AddSilhouetteNoise(mask, dilate);
    EXPECT_TRUE(IsSubset(mask, dilated));
    const double ratio_out = dilated.CountForeground() / (M_PI * (radius + k) * (radius + k));
    EXPECT_NEAR(ratio_out, 1.0, 0.05) << "dilate " << k;
  }
}

TEST(Noise, ErosionAndDilationMatchBruteForce) {
  std::mt19937 rng(3);
  Mask mask(37, 23);
  for (int y = 0; y < mask.height; ++y) {
    for (int x = 0; x < mask.width; ++x) mask.Set(x, y, rng() % 3 != 0);
  }
  // Distance (squared, between pixel centres) to the nearest pixel of value
  // `fg` other than (x, y) itself when that pixel differs.
  auto nearest = [&](int x, int y, bool fg) {
    double best = 1e30;
    for (int v = 0; v < mask.height; ++v) {
      for (int u = 0; u < mask.width; ++u) {
        if (mask.IsForeground(u, v) == fg) best = std::min(best, double((u - x) * (u - x) + (v - y) * (v - y)));
      }
    }
    return best;
  };
  for (const int k : {1, 2, 4}) {
    SilhouetteNoiseOptions erode;
    erode.erode_pixels = k;
    SilhouetteNoiseOptions dilate;
    dilate.dilate_pixels = k;
    const Mask eroded = AddSilhouetteNoise(mask, erode);
    const Mask dilated = AddSilhouetteNoise(mask, dilate);
    for (int y = 0; y < mask.height; ++y) {
      for (int x = 0; x < mask.width; ++x) {
        const bool fg = mask.IsForeground(x, y);
        EXPECT_EQ(eroded.IsForeground(x, y), fg && nearest(x, y, false) > k * k)
            << x << "," << y << " k " << k;
        EXPECT_EQ(dilated.IsForeground(x, y), fg || nearest(x, y, true) <= k * k)
            << x << "," << y << " k " << k;
      }
    }
  }
}

TEST(Noise, SaltAndPepperFlipsTheRequestedFraction) {
  const Mask mask = DiscMask(640, 480, 320, 240, 100);
  SilhouetteNoiseOptions options;
  options.salt_pepper = 0.05;
  options.seed = 11;
  const Mask noisy = AddSilhouetteNoise(mask, options);
  int64_t flipped = 0, flipped_in = 0;
  for (size_t i = 0; i < mask.pixels.size(); ++i) {
    if (mask.pixels[i] != noisy.pixels[i]) {
      ++flipped;
      flipped_in += mask.pixels[i] != 0;
    }
  }
  const double n = static_cast<double>(mask.pixels.size());
  const double sigma = std::sqrt(n * 0.05 * 0.95);
  EXPECT_NEAR(flipped, 0.05 * n, 5 * sigma);
  // Both ways: foreground pixels flip at the same rate.
  const double fg = static_cast<double>(mask.CountForeground());
  EXPECT_NEAR(flipped_in, 0.05 * fg, 5 * std::sqrt(fg * 0.05 * 0.95));

  // Same seed and view, same result; another seed or view, another.
  EXPECT_EQ(AddSilhouetteNoise(mask, options).pixels, noisy.pixels);
  EXPECT_NE(AddSilhouetteNoise(mask, options, 1).pixels, noisy.pixels);
  SilhouetteNoiseOptions other = options;
  other.seed = 12;
  EXPECT_NE(AddSilhouetteNoise(mask, other).pixels, noisy.pixels);
}

TEST(Noise, HolesAreInsideTheSilhouette) {
  const Mask mask = DiscMask(200, 150, 100, 75, 50);
  SilhouetteNoiseOptions options;
  options.num_holes = 6;
  options.hole_radius = 4;
  options.seed = 2;
  const Mask holed = AddSilhouetteNoise(mask, options);
  EXPECT_TRUE(IsSubset(holed, mask));
  const int64_t removed = mask.CountForeground() - holed.CountForeground();
  EXPECT_GT(removed, 20);
  EXPECT_LE(removed, 6 * 61);  // a radius-4 disc has 49 pixel centres... at most 61 with 4.5
  EXPECT_EQ(AddSilhouetteNoise(mask, options).pixels, holed.pixels);
}

TEST(Noise, MissedTipErasesTheFarthestPoint) {
  // A disc with a bar sticking out to the right: the bar's end is the
  // farthest point from the centroid.
  Mask mask = DiscMask(300, 200, 100, 100, 40);
  for (int y = 96; y <= 104; ++y) {
    for (int x = 100; x <= 250; ++x) mask.Set(x, y, true);
  }
  SilhouetteNoiseOptions options;
  options.missed_tips = 1;
  options.tip_radius = 15;
  const Mask cut = AddSilhouetteNoise(mask, options);
  EXPECT_TRUE(IsSubset(cut, mask));
  EXPECT_FALSE(cut.IsForeground(250, 100));
  EXPECT_FALSE(cut.IsForeground(240, 100));
  EXPECT_TRUE(cut.IsForeground(230, 100));
  EXPECT_TRUE(cut.IsForeground(100, 100));
  // Two tips: the second is elsewhere (the disc's far side, left).
  options.missed_tips = 2;
  const Mask two = AddSilhouetteNoise(mask, options);
  EXPECT_LT(two.CountForeground(), cut.CountForeground());
  EXPECT_TRUE(two.IsForeground(230, 100));
}

TEST(Noise, CheckRejectsBadOptions) {
  std::string why;
  SilhouetteNoiseOptions options;
  options.erode_pixels = 2;
  options.dilate_pixels = 2;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("both"), std::string::npos);
  options = SilhouetteNoiseOptions();
  options.salt_pepper = 1.0;
  EXPECT_FALSE(options.Check(&why));
  options.salt_pepper = -0.1;
  EXPECT_FALSE(options.Check(&why));
  options = SilhouetteNoiseOptions();
  options.hole_radius = 0;
  EXPECT_FALSE(options.Check(&why));
  options = SilhouetteNoiseOptions();
  options.num_holes = -1;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(ErrorOf([&] { AddSilhouetteNoise(Mask(4, 4), options); }).find("num_holes"),
            std::string::npos);
  Mask broken(4, 4);
  broken.pixels.pop_back();
  EXPECT_FALSE(ErrorOf([&] { AddSilhouetteNoise(broken, SilhouetteNoiseOptions()); }).empty());
}

// ----------------------------------------------------------- mask files

TEST(MaskIo, RoundTrip) {
  const Mask mask = DiscMask(64, 48, 20, 30, 12);
  const std::string path = (TempDir() / "disc.png").string();
  WriteMask(path, mask);
  const Mask read = ReadMask(path);
  EXPECT_EQ(read.width, 64);
  EXPECT_EQ(read.height, 48);
  EXPECT_EQ(read.pixels, mask.pixels);
  const cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
  EXPECT_EQ(image.type(), CV_8UC1);
}

TEST(MaskIo, GreyColourAndDeepImagesAreThresholded) {
  cv::Mat grey(2, 3, CV_8UC1);
  grey.at<uint8_t>(0, 0) = 0;
  grey.at<uint8_t>(0, 1) = 1;
  grey.at<uint8_t>(0, 2) = 100;
  grey.at<uint8_t>(1, 0) = 200;
  grey.at<uint8_t>(1, 1) = 255;
  grey.at<uint8_t>(1, 2) = 0;
  const std::string grey_path = (TempDir() / "grey.png").string();
  cv::imwrite(grey_path, grey);
  EXPECT_EQ(ReadMask(grey_path).CountForeground(), 4);
  MaskReadOptions options;
  options.threshold = 150;
  const Mask high = ReadMask(grey_path, options);
  EXPECT_EQ(high.CountForeground(), 2);
  EXPECT_TRUE(high.IsForeground(0, 1));

  cv::Mat colour(2, 2, CV_8UC3, cv::Scalar(0, 0, 0));
  colour.at<cv::Vec3b>(0, 1) = cv::Vec3b(0, 0, 1);  // faint red
  colour.at<cv::Vec3b>(1, 1) = cv::Vec3b(0, 200, 0);
  const std::string colour_path = (TempDir() / "colour.png").string();
  cv::imwrite(colour_path, colour);
  EXPECT_EQ(ReadMask(colour_path).CountForeground(), 2);
  EXPECT_EQ(ReadMask(colour_path, options).CountForeground(), 1);

  cv::Mat deep(1, 2, CV_16UC1);
  deep.at<uint16_t>(0, 0) = 1;
  deep.at<uint16_t>(0, 1) = 150 * 257 + 1;
  const std::string deep_path = (TempDir() / "deep.png").string();
  cv::imwrite(deep_path, deep);
  EXPECT_EQ(ReadMask(deep_path).CountForeground(), 2);
  EXPECT_EQ(ReadMask(deep_path, options).CountForeground(), 1);
}

TEST(MaskIo, BadFilesAreErrors) {
  const std::string missing = (TempDir() / "missing.png").string();
  EXPECT_EQ(ErrorOf([&] { ReadMask(missing); }).rfind(missing + ": ", 0), 0u);
  const std::string text = (TempDir() / "text.png").string();
  testing_meshes::WriteFile(text, "not a png");
  EXPECT_EQ(ErrorOf([&] { ReadMask(text); }).rfind(text + ": ", 0), 0u);
  const std::string nowhere = (TempDir() / "no" / "dir" / "m.png").string();
  EXPECT_EQ(ErrorOf([&] { WriteMask(nowhere, Mask(3, 3)); }).rfind(nowhere + ": ", 0), 0u);
  EXPECT_FALSE(ErrorOf([&] { WriteMask((TempDir() / "empty.png").string(), Mask()); }).empty());
  MaskReadOptions options;
  options.threshold = 255;
  EXPECT_FALSE(options.Check());
}

}  // namespace
}  // namespace poseinit

// Copyright poseinit authors. CheckViewCones (hull.h): which view's
// silhouette cone misses the others'. Truth: a ball seen by a ring of
// cameras, its silhouettes drawn analytically here (a pixel is foreground
// when the ray through its centre meets the ball), with one view's mask
// flipped or one camera's extrinsic inverted on purpose.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "poseinit/visualhull/camera.h"
#include "poseinit/visualhull/camera_check.h"
#include "poseinit/visualhull/hull.h"
#include "poseinit/visualhull/rig.h"
#include "poseinit/visualhull/silhouette.h"
#include "test_util.h"

namespace poseinit {
namespace {

using Eigen::Vector3d;
using testing_util::ErrorOf;

// The ball sits above the cameras' target (0, 0.9, 0), so that it fills the
// upper part of every image: flipped upside down, a silhouette lies where
// the ball is not.
const Vector3d kBall(0, 1.6, 0);
constexpr double kRadius = 0.25;

CameraSet Ring(int cameras) {
  RigOptions rig;
  rig.cameras = cameras;
  return MakeRing(rig);
}

// The ball's silhouette in `camera`, pixel by pixel, without distortion.
Mask BallMask(const Camera& camera, const Vector3d& centre = kBall, double radius = kRadius) {
  Mask mask(camera.width, camera.height);
  const Eigen::Matrix3d k_inv = camera.K().inverse();
  const Eigen::Matrix3d world_from_camera = camera.camera_from_world_rotation.transpose();
  const Vector3d eye = camera.Center();
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const Vector3d ray = (world_from_camera * (k_inv * Vector3d(x, y, 1))).normalized();
      const double along = (centre - eye).dot(ray);
      if (along <= 0) continue;
      if ((eye + along * ray - centre).norm() <= radius) mask.Set(x, y, true);
    }
  }
  return mask;
}

// The ball's silhouette in a camera with distortion: each pixel's ray from
// cv::undistortPoints.
Mask DistortedBallMask(const Camera& camera) {
  Mask mask(camera.width, camera.height);
  std::vector<cv::Point2d> pixels, rays;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) pixels.emplace_back(x, y);
  }
  const cv::Mat k = (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy,
                     0, 0, 1);
  cv::undistortPoints(pixels, rays, k, cv::Mat(camera.distortion));
  const Eigen::Matrix3d world_from_camera = camera.camera_from_world_rotation.transpose();
  const Vector3d eye = camera.Center();
  for (size_t p = 0; p < rays.size(); ++p) {
    const Vector3d ray = (world_from_camera * Vector3d(rays[p].x, rays[p].y, 1)).normalized();
    const double along = (kBall - eye).dot(ray);
    if (along > 0 && (eye + along * ray - kBall).norm() <= kRadius) {
      mask.Set(static_cast<int>(pixels[p].x), static_cast<int>(pixels[p].y), true);
    }
  }
  return mask;
}

std::vector<Mask> BallMasks(const CameraSet& cameras) {
  std::vector<Mask> masks;
  for (const Camera& camera : cameras.cameras) masks.push_back(BallMask(camera));
  return masks;
}

Mask FlippedVertically(const Mask& mask) {
  Mask flipped(mask.width, mask.height);
  for (int y = 0; y < mask.height; ++y) {
    for (int x = 0; x < mask.width; ++x) flipped.Set(x, mask.height - 1 - y, mask.At(x, y) != 0);
  }
  return flipped;
}

// The views that fail, in order.
std::vector<int> Failing(const std::vector<ViewConeCheck>& checks) {
  std::vector<int> failing;
  for (size_t i = 0; i < checks.size(); ++i) {
    if (!checks[i].meets_others) failing.push_back(static_cast<int>(i));
  }
  return failing;
}

TEST(CameraCheck, EveryViewOfAGoodRigMeetsTheOthers) {
  const CameraSet cameras = Ring(8);
  const std::vector<Mask> masks = BallMasks(cameras);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<ViewConeCheck> checks = CheckViewCones(cameras, masks, HullOptions());
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(checks.size(), 8u);
  EXPECT_LT(ms, 1000.0);
  // The ball's box, less 1 cm: the silhouettes are sampled at pixel
  // centres, so a cone may shave up to half a pixel (3 mm here) off it.
  const Eigen::AlignedBox3d ball(kBall - Vector3d::Constant(kRadius - 0.01),
                                 kBall + Vector3d::Constant(kRadius - 0.01));
  for (size_t i = 0; i < checks.size(); ++i) {
    const ViewConeCheck& check = checks[i];
    SCOPED_TRACE(check.label);
    EXPECT_TRUE(check.usable);
    EXPECT_TRUE(check.meets_others) << check.problem;
    EXPECT_TRUE(check.problem.empty());
    EXPECT_EQ(check.label, "view " + std::to_string(i) + " (" + cameras.cameras[i].name + ", " +
                               cameras.cameras[i].image + ")");
    EXPECT_EQ(check.others.size(), 7u);
    ASSERT_TRUE(check.others_bounded);
    // The others' cones contain the ball, and bound it tightly: 7 views
    // around it.
    EXPECT_TRUE(check.others_box.contains(ball.min()) && check.others_box.contains(ball.max()));
    EXPECT_LT(check.others_box.sizes().maxCoeff(), 4 * kRadius);
    EXPECT_GT(check.others_cells, 100);
    // The ball is well inside every image and in front of every camera; the
    // others' carve is the ball and a little more, which this view sees
    // mostly as the ball.
    EXPECT_DOUBLE_EQ(check.in_front, 1.0);
    EXPECT_DOUBLE_EQ(check.in_image, 1.0);
    EXPECT_GT(check.in_foreground, 0.7);
    EXPECT_LE(check.in_foreground, 1.0);
    // The others' volume projects around the ball's silhouette.
    ASSERT_TRUE(check.others_in_view.has_value());
    ASSERT_TRUE(check.silhouette_rect.has_value());
    const Eigen::Vector4d& seen = *check.others_in_view;
    const Eigen::Vector4d& rect = *check.silhouette_rect;
    EXPECT_LE(seen[0], rect[0] + 1);
    EXPECT_LE(seen[1], rect[1] + 1);
    EXPECT_GE(seen[2], rect[2] - 1);
    EXPECT_GE(seen[3], rect[3] - 1);
  }
  // The ball's silhouette rectangle, from the projection of its centre and
  // the ball's angular radius, is what the check records.
  const Camera& camera = cameras.cameras[0];
  const Eigen::Vector2d centre = camera.Project(kBall);
  const Eigen::Vector4d& rect = *checks[0].silhouette_rect;
  EXPECT_NEAR(0.5 * (rect[0] + rect[2]), centre.x(), 1.0);
  EXPECT_LT(0.5 * (rect[1] + rect[3]), camera.cy - 50);  // upper part of the image
}

TEST(CameraCheck, AFlippedImageFailsAloneAndSaysHow) {
  const CameraSet cameras = Ring(8);
  std::vector<Mask> masks = BallMasks(cameras);
  masks[3] = FlippedVertically(masks[3]);
  const std::vector<ViewConeCheck> checks = CheckViewCones(cameras, masks, HullOptions());
  ASSERT_EQ(Failing(checks), std::vector<int>({3})) << checks[3].problem;
  const ViewConeCheck& bad = checks[3];
  EXPECT_TRUE(bad.usable);
  EXPECT_NE(bad.problem.find("its silhouette's cone shares no volume with the other views'"),
            std::string::npos)
      << bad.problem;
  EXPECT_NE(bad.problem.find("flipped image axis"), std::string::npos) << bad.problem;
  // Its others are the seven good views; their volume is in front of it and
  // inside its image, but none of it reaches its (flipped) silhouette.
  EXPECT_EQ(bad.others, std::vector<int>({0, 1, 2, 4, 5, 6, 7}));
  EXPECT_DOUBLE_EQ(bad.in_front, 1.0);
  EXPECT_DOUBLE_EQ(bad.in_image, 1.0);
  EXPECT_DOUBLE_EQ(bad.in_foreground, 0.0);
  // The others' volume projects above the image centre, the flipped
  // silhouette below it.
  ASSERT_TRUE(bad.others_in_view && bad.silhouette_rect);
  EXPECT_LT((*bad.others_in_view)[3], (*bad.silhouette_rect)[1]);
  for (int i : {0, 1, 2, 4, 5, 6, 7}) {
    SCOPED_TRACE(checks[i].label);
    EXPECT_TRUE(checks[i].problem.empty()) << checks[i].problem;
    // The good views are tested against each other, without view 3.
    EXPECT_EQ(checks[i].others.size(), 6u);
    EXPECT_EQ(std::count(checks[i].others.begin(), checks[i].others.end(), 3), 0);
    EXPECT_GT(checks[i].in_foreground, 0.7);
  }

  // The carve itself stops, and its message names the check.
  const std::string error = ErrorOf([&] { CarveVisualHull(cameras, masks); });
  EXPECT_NE(error.find("hull is empty"), std::string::npos) << error;
  EXPECT_NE(error.find("; see poseinit cameras check VIEWS"), std::string::npos) << error;
}

TEST(CameraCheck, ACameraLookingAwayFailsAloneAndSaysHow) {
  // Camera 5 turned half a turn about its own vertical axis, at the same
  // centre: the ball is behind it (its mask is the true one).
  CameraSet cameras = Ring(8);
  const std::vector<Mask> masks = BallMasks(cameras);
  Camera& camera = cameras.cameras[5];
  const Vector3d centre = camera.Center();
  const Eigen::Matrix3d turn = Eigen::Vector3d(-1, 1, -1).asDiagonal();
  camera.camera_from_world_rotation = turn * camera.camera_from_world_rotation;
  camera.camera_from_world_translation = -camera.camera_from_world_rotation * centre;
  ASSERT_LT(camera.ToCamera(kBall).z(), 0);
  const std::vector<ViewConeCheck> checks = CheckViewCones(cameras, masks, HullOptions());
  ASSERT_EQ(Failing(checks), std::vector<int>({5})) << checks[5].problem;
  EXPECT_NE(checks[5].problem.find("behind this camera"), std::string::npos)
      << checks[5].problem;
  EXPECT_NE(checks[5].problem.find("inverted extrinsic"), std::string::npos)
      << checks[5].problem;
  EXPECT_DOUBLE_EQ(checks[5].in_front, 0.0);
  EXPECT_DOUBLE_EQ(checks[5].in_foreground, 0.0);
  EXPECT_FALSE(checks[5].others_in_view.has_value());
}

TEST(CameraCheck, AViewSeeingMostOfTheOthersVolumeOutsideItsImageFails) {
  // Camera 3's focal length read twice too long (a wrong intrinsic), its
  // mask all foreground (a mask that says nothing): its cone is its whole
  // frustum and meets the others', and the others' ball reaches its
  // silhouette, but most of the ball projects outside its image. With
  // --outside empty the subject is inside every image: it fails; with
  // --outside occupied (subjects leaving images) it passes.
  CameraSet cameras = Ring(8);
  std::vector<Mask> masks = BallMasks(cameras);
  Camera& camera = cameras.cameras[3];
  camera.fx *= 2;
  camera.fy *= 2;
  std::fill(masks[3].pixels.begin(), masks[3].pixels.end(), 255);
  const std::vector<ViewConeCheck> checks = CheckViewCones(cameras, masks, HullOptions());
  ASSERT_EQ(Failing(checks), std::vector<int>({3})) << checks[3].problem;
  EXPECT_LT(checks[3].in_image, 0.5);
  EXPECT_GT(checks[3].in_foreground, 0.0);
  EXPECT_NE(checks[3].problem.find("projects inside its image"), std::string::npos)
      << checks[3].problem;
  EXPECT_NE(checks[3].problem.find("--outside empty"), std::string::npos) << checks[3].problem;
  HullOptions occupied;
  occupied.outside = OutsidePolicy::kOccupied;
  EXPECT_TRUE(Failing(CheckViewCones(cameras, masks, occupied)).empty());
}

TEST(CameraCheck, AnInvertedExtrinsicFailsAlone) {
  // Camera 2's file gave world_from_camera (R^T, the centre) where
  // camera_from_world was due.
  CameraSet cameras = Ring(8);
  const std::vector<Mask> masks = BallMasks(cameras);
  Camera& camera = cameras.cameras[2];
  const Eigen::Matrix3d r = camera.camera_from_world_rotation;
  const Vector3d centre = camera.Center();
  camera.camera_from_world_rotation = r.transpose();
  camera.camera_from_world_translation = centre;
  // As that camera now is, the ball is not where its mask says: behind it or
  // off its silhouette.
  const bool behind = !(camera.ToCamera(kBall).z() > 0);
  const std::vector<ViewConeCheck> checks = CheckViewCones(cameras, masks, HullOptions());
  ASSERT_EQ(Failing(checks), std::vector<int>({2})) << checks[2].problem;
  EXPECT_NE(checks[2].problem.find(behind ? "behind this camera" : "its image"),
            std::string::npos)
      << checks[2].problem;
  EXPECT_NE(checks[2].problem.find("inverted extrinsic"), std::string::npos)
      << checks[2].problem;
}

TEST(CameraCheck, TwoBadViewsAreBothNamed) {
  CameraSet cameras = Ring(10);
  std::vector<Mask> masks = BallMasks(cameras);
  masks[1] = FlippedVertically(masks[1]);
  Camera& camera = cameras.cameras[6];
  const Vector3d centre = camera.Center();
  camera.camera_from_world_rotation =
      Eigen::Matrix3d(Eigen::Vector3d(-1, 1, -1).asDiagonal()) * camera.camera_from_world_rotation;
  camera.camera_from_world_translation = -camera.camera_from_world_rotation * centre;
  const std::vector<ViewConeCheck> checks = CheckViewCones(cameras, masks, HullOptions());
  EXPECT_EQ(Failing(checks), std::vector<int>({1, 6}));
  EXPECT_NE(checks[1].problem.find("flipped image axis"), std::string::npos)
      << checks[1].problem;
  EXPECT_NE(checks[6].problem.find("behind this camera"), std::string::npos)
      << checks[6].problem;
  EXPECT_EQ(checks[0].others.size(), 7u);
}

TEST(CameraCheck, AFlippedImageWhoseConeStillMeetsFailsTheFineTest) {
  // A large ball high above the target and a small one below it: flipped
  // upside down, the silhouette's bounding rectangle still overlaps the rows
  // where the two balls project (the cones meet), but its discs lie where
  // neither ball is.
  CameraSet cameras = Ring(8);
  std::vector<Mask> masks;
  const Vector3d high(0, 1.6, 0), low(0, 0.6, 0);
  for (const Camera& camera : cameras.cameras) {
    Mask both = BallMask(camera, high, 0.25);
    const Mask small = BallMask(camera, low, 0.06);
    for (size_t p = 0; p < both.pixels.size(); ++p) both.pixels[p] |= small.pixels[p];
    masks.push_back(both);
  }
  masks[4] = FlippedVertically(masks[4]);
  const std::vector<ViewConeCheck> checks = CheckViewCones(cameras, masks, HullOptions());
  ASSERT_EQ(Failing(checks), std::vector<int>({4})) << checks[4].problem;
  EXPECT_NE(checks[4].problem.find("none of the other views' common volume"), std::string::npos)
      << checks[4].problem;
  EXPECT_NE(checks[4].problem.find("flipped image axis"), std::string::npos)
      << checks[4].problem;
  EXPECT_DOUBLE_EQ(checks[4].in_foreground, 0.0);
  EXPECT_DOUBLE_EQ(checks[4].in_image, 1.0);
  // The other views were tested without it.
  for (int i : {0, 1, 2, 3, 5, 6, 7}) {
    EXPECT_EQ(std::count(checks[i].others.begin(), checks[i].others.end(), 4), 0);
    EXPECT_GT(checks[i].in_foreground, 0.5);
  }
  // The cones meet, the silhouettes do not: the carve ends empty, and says
  // where to look.
  const std::string error = ErrorOf([&] { CarveVisualHull(cameras, masks); });
  EXPECT_NE(error.find("hull is empty"), std::string::npos) << error;
  EXPECT_NE(error.find("; see poseinit cameras check VIEWS"), std::string::npos) << error;
}

TEST(CameraCheck, DistortedCamerasAreCheckedWithTheirDistortion) {
  CameraSet cameras = Ring(8);
  for (Camera& camera : cameras.cameras) camera.distortion = {-0.25, 0.08, 0.001, -0.001, 0.0};
  std::vector<Mask> masks;
  for (const Camera& camera : cameras.cameras) masks.push_back(DistortedBallMask(camera));
  std::vector<ViewConeCheck> checks = CheckViewCones(cameras, masks, HullOptions());
  EXPECT_TRUE(Failing(checks).empty());
  for (const ViewConeCheck& check : checks) {
    EXPECT_DOUBLE_EQ(check.in_image, 1.0) << check.label;
    EXPECT_GT(check.in_foreground, 0.7) << check.label;
  }
  masks[6] = FlippedVertically(masks[6]);
  checks = CheckViewCones(cameras, masks, HullOptions());
  EXPECT_EQ(Failing(checks), std::vector<int>({6})) << checks[6].problem;
  EXPECT_NE(checks[6].problem.find("flipped image axis"), std::string::npos) << checks[6].problem;
}

TEST(CameraCheck, EveryEmptyHullMessageNamesTheCheck) {
  const CameraSet cameras = Ring(8);
  std::vector<Mask> masks = BallMasks(cameras);
  masks[2] = FlippedVertically(masks[2]);
  masks[6] = FlippedVertically(masks[6]);
  // Two bad views, one allowed to miss: no 7 of the 8 cones meet.
  HullOptions one_miss;
  one_miss.max_misses = 1;
  std::string error = ErrorOf([&] { CarveVisualHull(cameras, masks, one_miss); });
  EXPECT_NE(error.find("hull is empty: no 7 of the 8 silhouette cones share a volume"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("; see poseinit cameras check VIEWS"), std::string::npos) << error;
  // A given box: every voxel is carved away.
  HullOptions boxed;
  boxed.bbox = Eigen::AlignedBox3d(Vector3d(-1, 0, -1), Vector3d(1, 2.2, 1));
  error = ErrorOf([&] { CarveVisualHull(cameras, masks, boxed); });
  EXPECT_NE(error.find("hull is empty: no voxel centre"), std::string::npos) << error;
  EXPECT_NE(error.find("; see poseinit cameras check VIEWS"), std::string::npos) << error;
  // And the check names both views.
  EXPECT_EQ(Failing(CheckViewCones(cameras, masks, HullOptions())), std::vector<int>({2, 6}));
}

TEST(CameraCheck, ViewsThatCannotBeUsedAreReportedNotThrown) {
  const CameraSet cameras = Ring(6);
  std::vector<Mask> masks = BallMasks(cameras);
  masks[1] = Mask(cameras.cameras[1].width, cameras.cameras[1].height);  // empty
  masks[4] = Mask();                                                      // missing
  const std::vector<ViewConeCheck> checks = CheckViewCones(cameras, masks, HullOptions());
  EXPECT_EQ(Failing(checks), std::vector<int>({1, 4}));
  EXPECT_FALSE(checks[1].usable);
  EXPECT_NE(checks[1].problem.find("no foreground pixel"), std::string::npos);
  EXPECT_FALSE(checks[4].usable);
  EXPECT_NE(checks[4].problem.find("no silhouette"), std::string::npos);
  for (int i : {0, 2, 3, 5}) {
    EXPECT_TRUE(checks[i].meets_others) << checks[i].problem;
    EXPECT_EQ(checks[i].others.size(), 3u);
  }
  // Wrong counts and bad options still throw.
  EXPECT_NE(ErrorOf([&] {
              CheckViewCones(cameras, std::vector<Mask>(5), HullOptions());
            }).find("6 cameras but 5 masks"),
            std::string::npos);
  HullOptions bad;
  bad.resolution = 1;
  EXPECT_NE(ErrorOf([&] { CheckViewCones(cameras, masks, bad); }).find("hull options"),
            std::string::npos);
}

TEST(CameraCheck, AGivenBoxIsRespected) {
  const CameraSet cameras = Ring(8);
  const std::vector<Mask> masks = BallMasks(cameras);
  HullOptions options;
  options.bbox = Eigen::AlignedBox3d(Vector3d(-1, 0, -1), Vector3d(1, 2.2, 1));
  std::vector<ViewConeCheck> checks = CheckViewCones(cameras, masks, options);
  EXPECT_TRUE(Failing(checks).empty());
  for (const ViewConeCheck& check : checks) {
    EXPECT_TRUE(options.bbox->contains(check.others_box));
  }
  // A box high above the cameras, in none of their images: every cone
  // misses it, and each view says so.
  options.bbox = Eigen::AlignedBox3d(Vector3d(-1, 10, -1), Vector3d(1, 11, 1));
  checks = CheckViewCones(cameras, masks, options);
  for (const ViewConeCheck& check : checks) {
    EXPECT_FALSE(check.meets_others);
    EXPECT_NE(check.problem.find("--bbox"), std::string::npos) << check.problem;
  }
}

TEST(CameraCheck, BoxEdgesAreCutToTheirPartsInFrontOfTheCamera) {
  // A camera at the origin looking along +z.
  Camera camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = camera.fy = 500;
  camera.cx = 319.5;
  camera.cy = 239.5;
  const Eigen::AlignedBox3d ahead(Vector3d(-1, -1, 2), Vector3d(1, 1, 4));
  std::vector<Segment3d> edges = BoxEdgesInFront(camera, ahead);
  ASSERT_EQ(edges.size(), 12u);
  double length = 0;
  for (const Segment3d& edge : edges) length += (edge[1] - edge[0]).norm();
  EXPECT_NEAR(length, 4 * 2 + 4 * 2 + 4 * 2, 1e-12);

  // Through the camera's plane: the four edges on the face z = -1 go, the
  // four along z start at the near plane.
  const Eigen::AlignedBox3d through(Vector3d(-1, -1, -1), Vector3d(1, 1, 3));
  edges = BoxEdgesInFront(camera, through, 0.01);
  ASSERT_EQ(edges.size(), 8u);
  int along_z = 0;
  for (const Segment3d& edge : edges) {
    for (const Vector3d& end : edge) {
      EXPECT_GE(end.z(), 0.01 - 1e-12);
      EXPECT_TRUE(camera.Project(end).allFinite());
    }
    if (std::abs(edge[0].z() - edge[1].z()) > 1e-9) {
      ++along_z;
      EXPECT_NEAR(std::min(edge[0].z(), edge[1].z()), 0.01, 1e-12);
      EXPECT_NEAR(std::max(edge[0].z(), edge[1].z()), 3.0, 1e-12);
    }
  }
  EXPECT_EQ(along_z, 4);

  // Behind the camera, or empty: nothing.
  EXPECT_TRUE(BoxEdgesInFront(camera, Eigen::AlignedBox3d(Vector3d(-1, -1, -4),
                                                          Vector3d(1, 1, -2)))
                  .empty());
  Eigen::AlignedBox3d none;
  none.setEmpty();
  EXPECT_TRUE(BoxEdgesInFront(camera, none).empty());
}

}  // namespace
}  // namespace poseinit

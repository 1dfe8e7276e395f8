// Copyright poseinit authors. Calibrated pinhole cameras and camera sets.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace poseinit {

/// A calibrated camera: pinhole intrinsics with optional OpenCV-style
/// distortion, a pose, an image size and the file of its silhouette.
///
/// Conventions (as OpenCV): x_camera = camera_from_world_rotation * x_world
/// + camera_from_world_translation; the camera looks along +Z of its frame,
/// +X right and +Y down in the image; pixel (0, 0) is the centre of the
/// top-left pixel, so a pixel (u, v) covers [u - 0.5, u + 0.5] x
/// [v - 0.5, v + 0.5].
struct Camera {
  /// A name for messages ("cam03"); optional.
  std::string name;
  /// Image size in pixels.
  int width = 0;
  int height = 0;
  /// Focal lengths and principal point, in pixels.
  double fx = 0, fy = 0, cx = 0, cy = 0;
  /// OpenCV distortion coefficients (k1, k2, p1, p2[, k3[, k4, k5, k6]]),
  /// of the rational model on normalised coordinates (x, y) = (X/Z, Y/Z):
  /// x' = x (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6)
  ///      + 2 p1 x y + p2 (r^2 + 2 x^2), y' likewise with p1 and p2
  /// swapped, u = fx x' + cx, v = fy y' + cy. Empty for none; missing
  /// trailing coefficients are zero.
  std::vector<double> distortion;
  /// The pose, camera_from_world.
  Eigen::Matrix3d camera_from_world_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d camera_from_world_translation = Eigen::Vector3d::Zero();
  /// The silhouette image of this camera, relative to the camera file's
  /// folder (or absolute); empty when the camera has none.
  std::string image;

  /// The 3x3 intrinsic matrix K (no skew).
  Eigen::Matrix3d K() const;
  /// The 3x4 projection matrix K [R | t] (without distortion).
  Eigen::Matrix<double, 3, 4> ProjectionMatrix() const;
  /// The camera centre in world coordinates.
  Eigen::Vector3d Center() const;
  /// A world point in camera coordinates.
  Eigen::Vector3d ToCamera(const Eigen::Vector3d& world) const;
  /// Pixel coordinates of a world point (with distortion). The point must be
  /// in front of the camera (camera z > 0); otherwise the result is NaN.
  /// Same result as cv::projectPoints.
  Eigen::Vector2d Project(const Eigen::Vector3d& world) const;
  /// The world point at camera depth `depth` (camera z) that projects to
  /// `pixel` (distortion undone by Newton's method to about 1e-14 in
  /// normalised coordinates; NaN when it does not converge, which happens
  /// only far outside the region where the distortion model is invertible).
  Eigen::Vector3d BackProject(const Eigen::Vector2d& pixel, double depth) const;
  /// True when the camera is usable: an image size of 1 to 100000 pixels a
  /// side; focal lengths between 0.001 and 10000 times the image's longer
  /// side (fields of view of about 179.9 down to 0.006 degrees); a principal
  /// point within 10 times the longer side of the image centre; finite
  /// values, a rotation matrix (orthonormal, det +1 to 1e-6), at most 8
  /// distortion coefficients. Otherwise false with the reason.
  bool Check(std::string* why = nullptr) const;
};

/// Cameras that look at one subject, with the silhouettes' folder.
struct CameraSet {
  std::vector<Camera> cameras;
  /// The world's up direction, when the file gives one.
  std::optional<Eigen::Vector3d> up;
  /// The folder relative image paths are resolved against.
  std::string base_dir;

  /// `camera.image` resolved against base_dir (unchanged when absolute or
  /// base_dir is empty; empty when the camera has no image).
  std::string ImagePath(const Camera& camera) const;
};

}  // namespace poseinit

// Copyright poseinit authors. Synthetic camera rigs: a ring of cameras
// around a subject, optionally one more above it.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "poseinit/visualhull/camera.h"

namespace poseinit {

/// Options of MakeRing. Lengths in world units (metres for poseinit's
/// subjects); heights are measured along `up` from the plane through the
/// origin perpendicular to it.
struct RigOptions {
  /// Number of cameras on the ring (>= 1).
  int cameras = 8;
  /// Horizontal distance of the ring cameras from the vertical line
  /// through `target` (> 0).
  double radius = 3.0;
  /// Height of the ring cameras.
  double height = 1.2;
  /// Image size in pixels (> 0).
  int width = 640;
  int height_px = 480;
  /// Horizontal field of view, in degrees, edge to edge of the image (in
  /// (0, 180)); square pixels, principal point at the image centre.
  double fov_degrees = 60.0;
  /// Adds one camera above the target looking down at it (the last one).
  bool top = false;
  /// Distance of the top camera above the target (> 0); unset: the
  /// distance of the ring cameras to the target.
  std::optional<double> top_distance;
  /// The point every camera looks at (it projects to the image centre).
  Eigen::Vector3d target = Eigen::Vector3d(0, 0.9, 0);
  /// The world's up direction (non-zero; need not be unit).
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  /// Direction from the target towards camera 0, projected on the ground
  /// plane (must not be parallel to `up`); unset: +Z, or -Y when `up` is
  /// within 45 degrees of the Z axis.
  std::optional<Eigen::Vector3d> front;

  /// True when the options are usable; otherwise false, with the reason
  /// in `*why` (if not null).
  bool Check(std::string* why = nullptr) const;
};

/// A ring of options.cameras cameras, evenly spaced in azimuth on the
/// horizontal circle of radius options.radius around the vertical line
/// (along `up`) through the target, at options.height, camera 0 in the
/// `front` direction and the others counter-clockwise seen from above
/// (right-handed about `up`). Each looks at the target with no roll: the
/// image's down direction is world -up projected on the image plane. With
/// options.top, one more camera at target + top_distance * up looks down
/// along -up; its image down direction is `front`, as if camera 0 were
/// tilted up over the subject. Cameras and images are named cam00, cam01,
/// ... (cam00.png, ...); `up` is set (unit length), base_dir is empty.
/// Throws std::invalid_argument("rig options: <why>") when the options
/// fail Check().
CameraSet MakeRing(const RigOptions& options);

}  // namespace poseinit

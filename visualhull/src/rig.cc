// Copyright poseinit authors.
#include "poseinit/visualhull/rig.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace poseinit {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The front direction, before projection on the ground plane.
Eigen::Vector3d FrontOrDefault(const RigOptions& options) {
  if (options.front) return *options.front;
  const Eigen::Vector3d up = options.up.normalized();
  return std::abs(up.z()) > std::sqrt(0.5) ? Eigen::Vector3d(-Eigen::Vector3d::UnitY())
                                           : Eigen::Vector3d(Eigen::Vector3d::UnitZ());
}

// A camera at `center` whose image x, y and viewing z axes are the given
// world directions (orthonormal, right-handed).
Camera MakeCamera(const RigOptions& options, int index, const Eigen::Vector3d& center,
                  const Eigen::Vector3d& x_axis, const Eigen::Vector3d& y_axis,
                  const Eigen::Vector3d& z_axis) {
  Camera camera;
  char name[32];
  std::snprintf(name, sizeof(name), "cam%02d", index);
  camera.name = name;
  camera.image = camera.name + ".png";
  camera.width = options.width;
  camera.height = options.height_px;
  // The image spans [-0.5, width - 0.5]: half a width either side of cx.
  camera.fx = 0.5 * options.width / std::tan(0.5 * options.fov_degrees * kPi / 180);
  camera.fy = camera.fx;
  camera.cx = 0.5 * (options.width - 1);
  camera.cy = 0.5 * (options.height_px - 1);
  Eigen::Matrix3d rotation;
  rotation.row(0) = x_axis.transpose();
  rotation.row(1) = y_axis.transpose();
  rotation.row(2) = z_axis.transpose();
  camera.camera_from_world_rotation = rotation;
  camera.camera_from_world_translation = -rotation * center;
  return camera;
}

}  // namespace

bool RigOptions::Check(std::string* why) const {
  std::ostringstream reason;
  const auto finite3 = [](const Eigen::Vector3d& v) { return v.allFinite(); };
  if (cameras < 1) {
    reason << "cameras is " << cameras << " (at least 1)";
  } else if (!(std::isfinite(radius) && radius > 0)) {
    reason << "radius " << radius << " is not positive and finite";
  } else if (!std::isfinite(height)) {
    reason << "height is not finite";
  } else if (width <= 0 || height_px <= 0) {
    reason << "image size " << width << "x" << height_px << " is not positive";
  } else if (!(fov_degrees > 0 && fov_degrees < 180)) {
    reason << "fov_degrees " << fov_degrees << " is not in (0, 180)";
  } else if (top_distance && !(std::isfinite(*top_distance) && *top_distance > 0)) {
    reason << "top_distance " << *top_distance << " is not positive and finite";
  } else if (!finite3(target)) {
    reason << "target is not finite";
  } else if (!finite3(up) || !(up.norm() > 0)) {
    reason << "up is not a finite non-zero vector";
  } else if (front && (!finite3(*front) || !(front->norm() > 0))) {
    reason << "front is not a finite non-zero vector";
  } else {
    const Eigen::Vector3d u = up.normalized();
    const Eigen::Vector3d f = FrontOrDefault(*this).normalized();
    if ((f - f.dot(u) * u).norm() < 1e-6) {
      reason << "front is parallel to up";
    } else {
      return true;
    }
  }
  if (why != nullptr) *why = reason.str();
  return false;
}

CameraSet MakeRing(const RigOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("rig options: " + why);
  const Eigen::Vector3d up = options.up.normalized();
  const Eigen::Vector3d front = FrontOrDefault(options).normalized();
  const Eigen::Vector3d e1 = (front - front.dot(up) * up).normalized();
  const Eigen::Vector3d e2 = up.cross(e1);
  // The foot of the ring's axis at the ring's height.
  const Eigen::Vector3d axis_point =
      options.target + (options.height - up.dot(options.target)) * up;

  CameraSet set;
  set.up = up;
  for (int i = 0; i < options.cameras; ++i) {
    const double azimuth = 2 * kPi * i / options.cameras;
    const Eigen::Vector3d center =
        axis_point + options.radius * (std::cos(azimuth) * e1 + std::sin(azimuth) * e2);
    const Eigen::Vector3d z_axis = (options.target - center).normalized();
    // No roll: image down is world down projected on the image plane.
    const Eigen::Vector3d y_axis = (-up + up.dot(z_axis) * z_axis).normalized();
    const Eigen::Vector3d x_axis = y_axis.cross(z_axis);
    set.cameras.push_back(MakeCamera(options, i, center, x_axis, y_axis, z_axis));
  }
  if (options.top) {
    const double distance =
        options.top_distance ? *options.top_distance
                             : (options.target - set.cameras.front().Center()).norm();
    const Eigen::Vector3d center = options.target + distance * up;
    const Eigen::Vector3d z_axis = -up;
    const Eigen::Vector3d y_axis = e1;
    const Eigen::Vector3d x_axis = y_axis.cross(z_axis);
    set.cameras.push_back(
        MakeCamera(options, options.cameras, center, x_axis, y_axis, z_axis));
  }
  return set;
}

}  // namespace poseinit

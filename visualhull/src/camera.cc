// Copyright poseinit authors.
#include "poseinit/visualhull/camera.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

namespace poseinit {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRotationTolerance = 1e-6;
// Camera::Check's sanity ranges (camera.h).
constexpr int kMaxImageSide = 100000;
constexpr double kMinFocalPerSide = 0.001;
constexpr double kMaxFocalPerSide = 10000.0;
constexpr double kMaxPrincipalOffset = 10.0;

// The eight coefficients (k1 k2 p1 p2 k3 k4 k5 k6), missing ones zero.
std::array<double, 8> Coefficients(const std::vector<double>& distortion) {
  std::array<double, 8> c{};
  for (size_t i = 0; i < distortion.size() && i < c.size(); ++i) {
    c[i] = distortion[i];
  }
  return c;
}

// OpenCV's distortion of normalised coordinates; with `jacobian`, also
// d(distorted) / d(undistorted).
Eigen::Vector2d Distort(const std::array<double, 8>& c, const Eigen::Vector2d& p,
                        Eigen::Matrix2d* jacobian = nullptr) {
  const double k1 = c[0], k2 = c[1], p1 = c[2], p2 = c[3], k3 = c[4],
               k4 = c[5], k5 = c[6], k6 = c[7];
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y;
  const double a = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double b = 1 + r2 * (k4 + r2 * (k5 + r2 * k6));
  const double g = a / b;
  const Eigen::Vector2d distorted(
      x * g + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
      y * g + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y);
  if (jacobian != nullptr) {
    const double da = k1 + r2 * (2 * k2 + 3 * k3 * r2);
    const double db = k4 + r2 * (2 * k5 + 3 * k6 * r2);
    const double dg = (da * b - a * db) / (b * b);  // dg / d(r2)
    (*jacobian)(0, 0) = g + 2 * x * x * dg + 2 * p1 * y + 6 * p2 * x;
    (*jacobian)(0, 1) = 2 * x * y * dg + 2 * p1 * x + 2 * p2 * y;
    (*jacobian)(1, 0) = 2 * x * y * dg + 2 * p1 * x + 2 * p2 * y;
    (*jacobian)(1, 1) = g + 2 * y * y * dg + 6 * p1 * y + 2 * p2 * x;
  }
  return distorted;
}

bool HasDistortion(const std::vector<double>& distortion) {
  for (const double d : distortion) {
    if (d != 0) return true;
  }
  return false;
}

bool AllFinite(const std::vector<double>& values) {
  for (const double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// The undistorted normalised point that distorts to `target`, by Newton's
// method from `target`; NaN when it does not converge.
Eigen::Vector2d Undistort(const std::array<double, 8>& c,
                          const Eigen::Vector2d& target) {
  Eigen::Vector2d p = target;
  const double tolerance = 1e-14 * std::max(1.0, target.norm());
  for (int iteration = 0; iteration < 100; ++iteration) {
    Eigen::Matrix2d jacobian;
    const Eigen::Vector2d residual = Distort(c, p, &jacobian) - target;
    if (!residual.allFinite()) break;
    if (residual.norm() <= tolerance) return p;
    const double det = jacobian.determinant();
    if (!std::isfinite(det) || std::abs(det) < 1e-12) break;
    Eigen::Vector2d step = jacobian.inverse() * residual;
    // Damp steps that would not reduce the residual (far from the image the
    // model can fold over).
    double scale = 1.0;
    for (int halving = 0; halving < 30; ++halving) {
      const Eigen::Vector2d candidate = p - scale * step;
      if ((Distort(c, candidate) - target).norm() < residual.norm()) break;
      scale *= 0.5;
    }
    p -= scale * step;
  }
  if ((Distort(c, p) - target).norm() <= 1e-10 * std::max(1.0, target.norm())) {
    return p;
  }
  return Eigen::Vector2d(kNaN, kNaN);
}

}  // namespace

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

Eigen::Matrix<double, 3, 4> Camera::ProjectionMatrix() const {
  Eigen::Matrix<double, 3, 4> rt;
  rt << camera_from_world_rotation, camera_from_world_translation;
  return K() * rt;
}

Eigen::Vector3d Camera::Center() const {
  return -camera_from_world_rotation.transpose() * camera_from_world_translation;
}

Eigen::Vector3d Camera::ToCamera(const Eigen::Vector3d& world) const {
  return camera_from_world_rotation * world + camera_from_world_translation;
}

Eigen::Vector2d Camera::Project(const Eigen::Vector3d& world) const {
  const Eigen::Vector3d x = ToCamera(world);
  if (!(x.z() > 0)) return Eigen::Vector2d(kNaN, kNaN);
  Eigen::Vector2d p(x.x() / x.z(), x.y() / x.z());
  if (HasDistortion(distortion)) p = Distort(Coefficients(distortion), p);
  return Eigen::Vector2d(fx * p.x() + cx, fy * p.y() + cy);
}

Eigen::Vector3d Camera::BackProject(const Eigen::Vector2d& pixel,
                                    double depth) const {
  Eigen::Vector2d p((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
  if (HasDistortion(distortion)) p = Undistort(Coefficients(distortion), p);
  const Eigen::Vector3d x(p.x() * depth, p.y() * depth, depth);
  return camera_from_world_rotation.transpose() *
         (x - camera_from_world_translation);
}

bool Camera::Check(std::string* why) const {
  std::ostringstream reason;
  const Eigen::Matrix3d& r = camera_from_world_rotation;
  const double side = std::max(width, height);
  if (width <= 0 || height <= 0) {
    reason << "image size " << width << "x" << height << " is not positive";
  } else if (width > kMaxImageSide || height > kMaxImageSide) {
    reason << "image size " << width << "x" << height << " is too large (at most "
           << kMaxImageSide << " pixels a side)";
  } else if (!(std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0)) {
    reason << "focal lengths fx " << fx << ", fy " << fy
           << " are not positive and finite";
  } else if (!(fx >= kMinFocalPerSide * side && fx <= kMaxFocalPerSide * side &&
               fy >= kMinFocalPerSide * side && fy <= kMaxFocalPerSide * side)) {
    reason << "focal lengths fx " << fx << ", fy " << fy << " are absurd for a " << width
           << "x" << height << " image (they must lie between " << kMinFocalPerSide
           << " and " << kMaxFocalPerSide << " times its longer side, " << side
           << " pixels)";
  } else if (!(std::isfinite(cx) && std::isfinite(cy))) {
    reason << "principal point (" << cx << ", " << cy << ") is not finite";
  } else if (!(std::abs(cx - 0.5 * width) <= kMaxPrincipalOffset * side &&
               std::abs(cy - 0.5 * height) <= kMaxPrincipalOffset * side)) {
    reason << "principal point (" << cx << ", " << cy << ") is far outside the " << width
           << "x" << height << " image (at most " << kMaxPrincipalOffset
           << " times its longer side from its centre)";
  } else if (distortion.size() > 8) {
    reason << distortion.size()
           << " distortion coefficients (at most 8: k1 k2 p1 p2 k3 k4 k5 k6)";
  } else if (!AllFinite(distortion)) {
    reason << "distortion coefficients are not finite";
  } else if (!r.allFinite() || !camera_from_world_translation.allFinite()) {
    reason << "R or t is not finite";
  } else if ((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() >
                 kRotationTolerance ||
             std::abs(r.determinant() - 1) > kRotationTolerance) {
    reason << "R is not a rotation (|R^T R - I| = "
           << (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff()
           << ", det R = " << r.determinant() << "; tolerance "
           << kRotationTolerance << ")";
  } else {
    return true;
  }
  if (why != nullptr) *why = reason.str();
  return false;
}

std::string CameraSet::ImagePath(const Camera& camera) const {
  if (camera.image.empty()) return "";
  const std::filesystem::path image(camera.image);
  if (image.is_absolute() || base_dir.empty()) return image.string();
  return (std::filesystem::path(base_dir) / image).string();
}

}  // namespace poseinit

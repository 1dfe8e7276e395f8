// Copyright poseinit authors. Geometry of `poseinit cameras check` that
// needs no drawing: what of a working volume a camera sees. (Which view's
// cone misses the others': CheckViewCones in hull.h.)
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "poseinit/visualhull/camera.h"

namespace poseinit {

/// A straight segment in world coordinates.
using Segment3d = std::array<Eigen::Vector3d, 2>;

/// The 12 edges of `box`, each cut to its part in front of `camera`: camera
/// depth (camera z) at least `near` (> 0; a thousandth of the camera's
/// distance to the box's centre when 0 or less), so that every point of the
/// result projects (Camera::Project) to finite pixels. Edges wholly behind
/// that plane are left out; an empty box gives none. In the order of the
/// box's corners (corner c has x at max when c & 1, y when c & 2, z when
/// c & 4): the edges along x, then y, then z.
std::vector<Segment3d> BoxEdgesInFront(const Camera& camera, const Eigen::AlignedBox3d& box,
                                       double near = 0);

}  // namespace poseinit

// Copyright poseinit authors.
#include "poseinit/visualhull/camera_check.h"

#include <algorithm>

namespace poseinit {

std::vector<Segment3d> BoxEdgesInFront(const Camera& camera, const Eigen::AlignedBox3d& box,
                                       double near) {
  std::vector<Segment3d> edges;
  if (box.isEmpty()) return edges;
  if (!(near > 0)) near = 1e-3 * (box.center() - camera.Center()).norm();
  if (!(near > 0)) near = 1e-9;
  auto corner = [&](int c) {
    return Eigen::Vector3d(c & 1 ? box.max().x() : box.min().x(),
                           c & 2 ? box.max().y() : box.min().y(),
                           c & 4 ? box.max().z() : box.min().z());
  };
  for (int axis = 0; axis < 3; ++axis) {
    const int bit = 1 << axis;
    for (int c = 0; c < 8; ++c) {
      if (c & bit) continue;
      Eigen::Vector3d a = corner(c), b = corner(c | bit);
      const double za = camera.ToCamera(a).z(), zb = camera.ToCamera(b).z();
      if (za < near && zb < near) continue;
      // The part with camera z >= near (z is affine along the edge).
      if (za < near) a = a + (near - za) / (zb - za) * (b - a);
      if (zb < near) b = b + (near - zb) / (za - zb) * (a - b);
      edges.push_back({a, b});
    }
  }
  return edges;
}

}  // namespace poseinit

// Copyright poseinit authors. Analytic meshes and cameras built in code for
// the visualhull tests (header-only, so that no CMake change is needed).
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "poseinit/visualhull/camera.h"
#include "poseinit/visualhull/mesh.h"

namespace poseinit {
namespace testing_meshes {

/// An icosphere: the icosahedron subdivided `level` times (20 * 4^level
/// faces), vertices on the sphere, faces counter-clockwise from outside.
inline TriangleMesh MakeIcosphere(int level, double radius = 1.0,
                                  const Eigen::Vector3d& centre = Eigen::Vector3d::Zero()) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {
      {-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
      {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<std::array<int, 3>> f = {
      {0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
      {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
      {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
      {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int, int>, int> midpoints;
    auto midpoint = [&](int a, int b) {
      const std::pair<int, int> key(std::min(a, b), std::max(a, b));
      const auto it = midpoints.find(key);
      if (it != midpoints.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      const int index = static_cast<int>(v.size()) - 1;
      midpoints[key] = index;
      return index;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& face : f) {
      const int a = midpoint(face[0], face[1]);
      const int b = midpoint(face[1], face[2]);
      const int c = midpoint(face[2], face[0]);
      next.push_back({face[0], a, c});
      next.push_back({face[1], b, a});
      next.push_back({face[2], c, b});
      next.push_back({a, b, c});
    }
    f = next;
  }
  TriangleMesh mesh;
  mesh.vertices.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (size_t i = 0; i < v.size(); ++i) {
    mesh.vertices.row(static_cast<Eigen::Index>(i)) = centre + radius * v[i];
  }
  mesh.faces.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (size_t i = 0; i < f.size(); ++i) {
    for (int k = 0; k < 3; ++k) mesh.faces(static_cast<Eigen::Index>(i), k) = f[i][k];
  }
  return mesh;
}

/// The axis-aligned box [lo, hi]: 8 vertices (vertex i has x from bit 0, y
/// from bit 1, z from bit 2) and 12 faces, counter-clockwise from outside.
inline TriangleMesh MakeBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  TriangleMesh mesh;
  mesh.vertices.resize(8, 3);
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.row(i) << (i & 1 ? hi.x() : lo.x()), (i & 2 ? hi.y() : lo.y()),
        (i & 4 ? hi.z() : lo.z());
  }
  mesh.faces.resize(12, 3);
  mesh.faces << 0, 2, 1, 1, 2, 3,  // z = lo
      4, 5, 6, 5, 7, 6,            // z = hi
      0, 1, 4, 1, 5, 4,            // y = lo
      2, 6, 3, 3, 6, 7,            // y = hi
      0, 4, 2, 2, 4, 6,            // x = lo
      1, 3, 5, 3, 7, 5;            // x = hi
  return mesh;
}

/// `a` and `b` as one mesh (b's vertices after a's).
inline TriangleMesh Concatenate(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh mesh;
  mesh.vertices.resize(a.NumVertices() + b.NumVertices(), 3);
  mesh.vertices << a.vertices, b.vertices;
  mesh.faces.resize(a.NumFaces() + b.NumFaces(), 3);
  mesh.faces.topRows(a.NumFaces()) = a.faces;
  mesh.faces.bottomRows(b.NumFaces()) = b.faces.array() + a.NumVertices();
  return mesh;
}

/// A camera at `centre` looking at `target`, image `up` roughly up (the
/// image's -Y), focal length f pixels, principal point at the image centre
/// ((width - 1) / 2, (height - 1) / 2).
inline Camera LookAtCamera(const Eigen::Vector3d& centre,
                           const Eigen::Vector3d& target, int width, int height,
                           double f,
                           const Eigen::Vector3d& up = Eigen::Vector3d::UnitY()) {
  const Eigen::Vector3d z = (target - centre).normalized();
  Eigen::Vector3d x = z.cross(up);  // right
  if (x.norm() < 1e-9) x = z.unitOrthogonal();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);  // down
  Camera camera;
  camera.width = width;
  camera.height = height;
  camera.fx = camera.fy = f;
  camera.cx = (width - 1) / 2.0;
  camera.cy = (height - 1) / 2.0;
  camera.camera_from_world_rotation.row(0) = x;
  camera.camera_from_world_rotation.row(1) = y;
  camera.camera_from_world_rotation.row(2) = z;
  camera.camera_from_world_translation = -camera.camera_from_world_rotation * centre;
  return camera;
}

/// `count` cameras on a horizontal circle of `radius` at height `height`
/// around the vertical axis through `target`, looking at it; named cam00...
inline CameraSet RingCameras(int count, double radius, double height,
                             const Eigen::Vector3d& target, int width,
                             int image_height, double f) {
  CameraSet set;
  for (int i = 0; i < count; ++i) {
    const double angle = 2.0 * M_PI * i / count;
    const Eigen::Vector3d centre(target.x() + radius * std::sin(angle), height,
                                 target.z() + radius * std::cos(angle));
    Camera camera = LookAtCamera(centre, target, width, image_height, f);
    camera.name = (i < 10 ? "cam0" : "cam") + std::to_string(i);
    set.cameras.push_back(camera);
  }
  return set;
}

/// Writes `text` to `path` (tests only).
inline void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

}  // namespace testing_meshes
}  // namespace poseinit

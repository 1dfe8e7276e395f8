// Copyright poseinit authors. Triangle meshes as plain arrays.
#pragma once

#include <Eigen/Core>
#include <string>

namespace poseinit {

/// A triangle mesh, libigl style: `vertices` is #V by 3 (positions, in the
/// units of the source, metres for subjects), `faces` is #F by 3 (vertex
/// indices, counter-clockwise seen from outside for closed meshes).
struct TriangleMesh {
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> vertices;
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> faces;

  int NumVertices() const { return static_cast<int>(vertices.rows()); }
  int NumFaces() const { return static_cast<int>(faces.rows()); }
};

}  // namespace poseinit

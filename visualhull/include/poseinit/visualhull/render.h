// Copyright poseinit authors. Exact binary silhouettes of triangle meshes.
#pragma once

#include <string>
#include <vector>

#include "poseinit/visualhull/camera.h"
#include "poseinit/visualhull/mesh.h"
#include "poseinit/visualhull/silhouette.h"

namespace poseinit {

/// Options of RenderSilhouettes.
struct RenderOptions {
  /// The near plane, as a camera depth (camera z) in world units: the parts
  /// of triangles nearer than this are clipped away (exactly, in 3D, before
  /// projection), as by a real camera's near plane. Subjects entirely in
  /// front of it render exactly.
  double near = 1e-3;
  /// Views rendered in parallel (std::thread); 0 uses
  /// std::thread::hardware_concurrency(). Never more threads than views.
  int num_threads = 2;
  /// Skip triangles that face away from the camera. The silhouette is the
  /// same, and rendering about twice as fast, for closed meshes with
  /// consistently outward (counter-clockwise) faces; wrong for open or
  /// inconsistently oriented meshes, hence off by default.
  bool cull_back_faces = false;

  /// False, with the reason, unless near is finite and positive and
  /// num_threads >= 0.
  bool Check(std::string* why = nullptr) const;
};

/// The silhouette of `mesh` seen by `camera`: a camera.width by
/// camera.height mask where pixel (x, y) is foreground exactly when its
/// centre (x, y) lies inside or on the boundary of the projection of some
/// triangle (front- or back-facing; any triangle mesh, closed or not), up to
/// double rounding. Adjacent triangles are tested with bit-identical edge
/// equations, so no centre falls through a shared edge. Triangles crossing
/// the near plane are clipped against it; triangles wholly behind it do not
/// count. Zero-area projections (triangles seen edge-on) cover no pixel.
///
/// Distortion: with non-zero camera.distortion, vertices (and near-plane
/// clip points) are projected with distortion (Camera::Project) and the
/// edges between them drawn straight in the distorted image. That is an
/// approximation, good to a fraction of a pixel for meshes whose triangles
/// span a few pixels, and exact without distortion. Keep the subject inside
/// the calibrated field of view: far outside it the distortion polynomial
/// can fold points back into the image.
///
/// Throws std::invalid_argument when the options fail Check(), when the
/// camera fails Camera::Check() ("camera NAME: ..."), or when the mesh has
/// a face with a vertex index out of range or a non-finite vertex ("mesh:
/// face 12 refers to vertex 99 of 50").
Mask RenderSilhouette(const TriangleMesh& mesh, const Camera& camera,
                      const RenderOptions& options = {});

/// RenderSilhouette for every camera of the set, in order, views in
/// parallel (options.num_threads). Vertices are projected once per view.
/// Throws as RenderSilhouette, naming the camera by index and name, before
/// any view is rendered.
std::vector<Mask> RenderSilhouettes(const TriangleMesh& mesh,
                                    const CameraSet& cameras,
                                    const RenderOptions& options = {});

}  // namespace poseinit

// Copyright poseinit authors. Resizing closed meshes without changing their
// topology: edge-collapse decimation (OpenMesh's decimater, which collapses
// an edge only when the link condition holds, so no handle opens or closes
// and no part splits off or joins another) and uniform subdivision. Unlike
// a voxel re-extraction, neither can fuse two parts a few millimetres apart
// (an arm hanging by the trunk), since neither looks at what is near in
// space, only at what is connected. OpenMesh stays inside the .cc.
#pragma once

#include <string>
#include <vector>

#include "poseinit/visualhull/mesh.h"

namespace poseinit {

/// Options of DecimateMesh.
struct DecimateOptions {
  /// Collapse edges until at most this many vertices remain (>= 4), cheapest
  /// first by the quadric error (Garland and Heckbert); fewer collapses when
  /// every remaining one is refused below.
  int target_vertices = 5000;
  /// A collapse that turns a face's normal by more than this is refused,
  /// degrees (in (0, 180]): it keeps the surface from folding over itself.
  double max_normal_deviation_degrees = 60.0;
  /// A collapse that leaves a face with a longest edge over its height
  /// above this ratio, and worse than before, is refused (>= 1; 0: no
  /// bound). The flow of the curve skeleton converges badly on slivers.
  double max_aspect_ratio = 20.0;

  /// True when the options are usable; otherwise false with the offending
  /// field in `*why` (if not null).
  bool Check(std::string* why = nullptr) const;
};

/// The decimated mesh: the surviving vertices in their input order (at
/// their input positions: a collapse keeps one end of the edge, so no
/// vertex moves), faces in the order the decimater leaves them. Needs a
/// closed, 2-manifold, consistently oriented mesh (CheckSkeletonPreconditions);
/// throws std::invalid_argument ("DecimateMesh: ...") for options that fail
/// Check or a face OpenMesh refuses (a non-manifold one). Deterministic:
/// the same input gives the same output bytes. `kept` (if not null)
/// receives, for each output vertex, its index in the input.
TriangleMesh DecimateMesh(const TriangleMesh& mesh, const DecimateOptions& options = {},
                          std::vector<int>* kept = nullptr);

/// How SubdivideMesh splits faces.
enum class SubdivisionScheme {
  /// Every triangle into four at its edge midpoints; the vertices stay, so
  /// the surface is the input's exactly (flat pieces, same corners).
  kMidpoint,
  /// Loop's scheme (OpenMesh's LoopT): the same split, then every vertex
  /// moved towards its neighbours; smooth, but thin parts shrink.
  kLoop,
};

/// "midpoint" or "loop".
std::string SubdivisionSchemeName(SubdivisionScheme scheme);

/// Splits every face in four, as many times as it takes to reach
/// `min_vertices` vertices (at most 6 rounds; none when the mesh has that
/// many already). Each round keeps the vertices and adds one per edge, so a
/// closed mesh of V vertices gets about 4 V; the topology is unchanged.
/// Needs a closed, 2-manifold, consistently oriented mesh; throws
/// std::invalid_argument ("SubdivideMesh: ...") for a face OpenMesh refuses.
TriangleMesh SubdivideMesh(const TriangleMesh& mesh, int min_vertices,
                           SubdivisionScheme scheme = SubdivisionScheme::kMidpoint);

}  // namespace poseinit

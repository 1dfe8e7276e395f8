// Copyright poseinit authors. Closed surfaces from scalar grids: marching
// tetrahedra on the Freudenthal (Kuhn) split of each grid cube, so that the
// result is a closed, 2-manifold, consistently oriented triangle mesh for
// every grid.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "poseinit/visualhull/mesh.h"

namespace poseinit {

/// Samples of a scalar field on a regular grid. The sample (i, j, k), with
/// 0 <= i < nx, 0 <= j < ny, 0 <= k < nz, is `values[i + nx * (j + ny * k)]`
/// and sits at `origin + spacing * (i, j, k)` (metres for subjects).
/// A point is INSIDE where the field is below the iso value (a signed
/// distance: negative inside); samples exactly at the iso value count as
/// outside. Everything beyond the grid counts as outside.
struct ScalarGrid {
  /// Samples along x, y and z (each >= 1).
  int nx = 0;
  int ny = 0;
  int nz = 0;
  /// Position of sample (0, 0, 0).
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  /// Distance between neighbouring samples along each axis (> 0).
  double spacing = 1.0;
  /// nx * ny * nz samples, x fastest.
  std::vector<float> values;

  /// Index of sample (i, j, k) in `values`.
  size_t Index(int i, int j, int k) const {
    return static_cast<size_t>(i) +
           static_cast<size_t>(nx) *
               (static_cast<size_t>(j) + static_cast<size_t>(ny) * k);
  }
  /// Position of sample (i, j, k).
  Eigen::Vector3d Position(int i, int j, int k) const {
    return origin + spacing * Eigen::Vector3d(i, j, k);
  }
  /// True when the sizes, spacing and origin are usable (nx, ny, nz >= 1,
  /// values.size() == nx * ny * nz, spacing positive and finite, origin
  /// finite); otherwise false with the reason in `*why`. Values may be any
  /// float except NaN (checked by ExtractSurface).
  bool Check(std::string* why = nullptr) const;
};

/// A binary voxel grid (for instance a carved visual hull): voxel (i, j, k)
/// is occupied when `occupied[i + nx * (j + ny * k)] != 0`; its centre is at
/// `origin + spacing * (i, j, k)`.
struct OccupancyGrid {
  /// Voxels along x, y and z (each >= 1).
  int nx = 0;
  int ny = 0;
  int nz = 0;
  /// Centre of voxel (0, 0, 0).
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  /// Voxel edge length (> 0).
  double spacing = 1.0;
  /// nx * ny * nz flags, x fastest.
  std::vector<uint8_t> occupied;

  /// Same rules as ScalarGrid::Check.
  bool Check(std::string* why = nullptr) const;
};

/// Options of ExtractSurface.
struct SurfaceOptions {
  /// The surface is where the field crosses this value; inside is below.
  double iso = 0.0;
  /// A crossing on a grid edge is placed by linear interpolation, clamped to
  /// [margin, 1 - margin] of the edge (in [1e-6, 0.25]), so that no vertex
  /// lands on a grid sample and no triangle has zero area.
  double crossing_margin = 0.01;
  /// Keep only the component with the most faces (ties: the first found).
  bool keep_largest_component = false;
  /// Drop components with fewer faces than this (0: keep all). Applied
  /// before keep_largest_component.
  int min_component_faces = 0;
  /// Collapse edges shorter than this fraction of the grid spacing
  /// (CollapseShortEdges; 0: none), before smoothing. Marching tetrahedra
  /// crowds vertices near the grid samples; 0.5 leaves about 40% of them
  /// (close to what marching cubes gives at the same spacing), keeping the
  /// mesh closed, manifold, oriented and of the same topology.
  double collapse_edges_below = 0.0;
  /// Taubin smoothing (uniform Laplacian, lambda then mu per iteration);
  /// 0 iterations: none. Smoothing moves vertices only, never the topology.
  int smoothing_iterations = 0;
  /// Taubin's shrinking step, in (0, 1].
  double smoothing_lambda = 0.5;
  /// Taubin's inflating step, negative with |mu| > lambda.
  double smoothing_mu = -0.53;

  /// True when the options are consistent; otherwise false, with the
  /// reason in `*why` (if not null).
  bool Check(std::string* why = nullptr) const;
};

/// The closed surface {field = iso} of `grid` as a triangle mesh: marching
/// tetrahedra on the 6-tetrahedra Freudenthal split of every cube (the same
/// split in every cube, so neighbouring cubes agree on their shared faces),
/// with the grid padded by one layer of outside samples so that a field
/// that is inside at the grid border still gives a closed surface (closed
/// half a spacing beyond the border samples). Samples equal to iso count as
/// outside (a symbolic perturbation), so iso is never attained at a sample
/// and the result is, for every grid:
///   - closed and 2-manifold (every edge has two faces, every vertex one
///     fan), without duplicated or zero-area faces;
///   - consistently oriented, counter-clockwise seen from outside (normals
///     point to increasing field values; MeshVolume is positive unless the
///     inside region is mostly cavities);
///   - one vertex per grid edge crossed (vertices welded by grid edge).
/// Component filtering, edge collapse and smoothing (in this order, as
/// options ask) keep these properties; smoothing moves vertices only.
/// A cavity (an outside region enclosed by inside) is a component of its
/// own, facing inward. A grid with no inside sample gives an empty mesh.
/// About 4.5 * area / spacing^2 vertices before any collapse
/// (SpacingForVertexCount inverts this). 128^3 samples: about 20 ms for a
/// human-sized surface (29k vertices), 30 ms with collapse_edges_below 0.5
/// (10k vertices). Deterministic. Throws std::invalid_argument when the
/// grid fails Check, a value is NaN, or the options fail Check.
TriangleMesh ExtractSurface(const ScalarGrid& grid,
                            const SurfaceOptions& options = SurfaceOptions());

/// The grid spacing at which ExtractSurface gives about `num_vertices`
/// vertices for a surface of `area` (same unit squared): spacing =
/// sqrt(kVerticesPerArea * area / num_vertices). Marching tetrahedra on
/// the Freudenthal split crosses on average sum_d |d| / 2 ~ 4.49 grid edges
/// per spacing^2 of surface (d over the 7 edge directions of a cube).
/// Throws std::invalid_argument unless both are positive and finite.
double SpacingForVertexCount(double area, int num_vertices);

/// The occupancy as a field for ExtractSurface with the default iso (0):
/// 0.5 minus the occupancy (1 occupied, 0 free) blurred by a Gaussian of
/// `blur_sigma` voxels (separable, truncated at 3 sigma, voxels beyond the
/// grid free; 0: no blur, which stair-steps). Same size, origin and spacing
/// as the occupancy. A blur of about 1 voxel removes the stair steps while
/// keeping features of 2 voxels and more. Throws std::invalid_argument when
/// the grid fails Check or blur_sigma is negative or not finite.
ScalarGrid OccupancyToField(const OccupancyGrid& occupancy,
                            double blur_sigma = 1.0);

/// Connected components of a mesh by shared vertices: for each face, the
/// index of its component (0-based, numbered in order of their first face);
/// `*num_components` (if not null) gets their number.
std::vector<int> FaceComponents(const TriangleMesh& mesh,
                                int* num_components = nullptr);

/// The mesh with only the faces where `keep_face[f]` is true, and only the
/// vertices they use (renumbered in their original order).
TriangleMesh KeepFaces(const TriangleMesh& mesh,
                       const std::vector<bool>& keep_face);

/// Collapses edges shorter than `max_length` (same unit as the vertices),
/// shortest first, each to its midpoint, and returns the number collapsed.
/// For a closed 2-manifold (as from ExtractSurface) the result is a closed
/// 2-manifold of the same topology and orientation: an edge is collapsed
/// only when its endpoints share no neighbours but the two opposite
/// vertices (the link condition), those two are not adjacent, no face
/// around it turns by more than `max_normal_change` degrees and none
/// becomes degenerate. Unreferenced vertices are dropped. Meant for closed
/// 2-manifolds: on other meshes only edges with exactly two faces are
/// collapsed, and the result may not be manifold.
int CollapseShortEdges(TriangleMesh* mesh, double max_length,
                       double max_normal_change = 45.0);

/// Taubin lambda|mu smoothing with uniform (umbrella) weights over the
/// mesh's edges, `iterations` times; vertices without edges stay. Throws
/// std::invalid_argument when lambda is not in (0, 1] or mu not below
/// -lambda.
void TaubinSmooth(TriangleMesh* mesh, int iterations, double lambda = 0.5,
                  double mu = -0.53);

}  // namespace poseinit

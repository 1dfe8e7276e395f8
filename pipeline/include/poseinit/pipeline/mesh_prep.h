// Copyright poseinit authors. Meshes made fit for the curve skeleton: CGAL's
// flow needs a closed, 2-manifold, single-component triangle mesh and costs
// about 40 us per vertex, so a user's mesh is checked, repaired when it is
// broken (RepairMeshForSkeleton), reduced when larger than needed (from
// voxels, or by edge collapse where the voxels change the topology) and
// subdivided when too coarse. Resizing never changes the topology: an
// unchecked voxel re-extraction did (arms hanging a few millimetres from
// the trunk fused with it, and the skeleton had no arms). Resizing runs in
// the shape's own frame (ShapeFrameOf), so that a turned mesh is prepared
// into the same shape turned: voxels on an axis-aligned grid otherwise gave
// a Z-up body other limbs than the same body Y-up. The repair stays in the
// input's coordinates (its exact unions need the input's exact planes).
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

#include "poseinit/pipeline/mesh_decimate.h"
#include "poseinit/skeleton/mesh_repair.h"
#include "poseinit/visualhull/mesh.h"

namespace poseinit {

/// Options of RemeshByVoxels.
struct VoxelRemeshOptions {
  /// About this many vertices in the result (in [100, 2000000]); the grid
  /// spacing is chosen from the input's area for it (SpacingForVertexCount,
  /// after the edge collapse that keeps about 40% of the vertices). Inner
  /// or duplicated faces of a soup add to the area, so such inputs come out
  /// with fewer vertices.
  int target_vertices = 5000;
  /// Radius of the morphological closing, whole voxels (in [1, 16]):
  /// voxels within this distance of a triangle form the shell that the
  /// exterior cannot cross, and the solid is eroded back by as much (a
  /// whole number keeps flat faces in place; a fraction would move them by
  /// up to half a voxel). A hole (a gap in the surface) up to
  /// 2 * closing_radius - 1 voxels across is always closed, one up to about
  /// 2 * closing_radius voxels usually is; parts and folds closer than
  /// 2 * closing_radius voxels are joined too.
  int closing_radius = 1;
  /// When the shell encloses nothing (a hole wider than the closing, or a
  /// sheet), the closing radius is doubled, up to this many voxels (in
  /// [closing_radius, 64]); then the result is empty.
  int max_closing_radius = 8;
  /// Gaussian blur of the occupancy before extraction, voxels
  /// (OccupancyToField; in [0, 4]). It removes the stair steps, shrinks a
  /// sphere of radius R voxels by about blur^2 / R voxels and erases parts
  /// thinner than about 1.5 blur: at 1, a generated body at 5000 vertices
  /// lost its hands; 0.7 kept them.
  double blur_sigma = 0.7;
  /// Taubin smoothing iterations of the extracted surface (in [0, 100]).
  int smoothing_iterations = 4;
  /// Grids with more voxels are coarsened to this size (>= 1000), bounding
  /// memory (about 9 bytes per voxel) whatever the input's shape.
  long long max_voxels = 1LL << 26;

  /// True when the options are usable; otherwise false with the offending
  /// field in `*why` (if not null).
  bool Check(std::string* why = nullptr) const;
};

/// What RemeshByVoxels made.
struct VoxelRemeshResult {
  /// Closed, 2-manifold, consistently oriented (outward), one component;
  /// empty when the input encloses no volume even at max_closing_radius.
  TriangleMesh mesh;
  /// Grid spacing (mesh units) and voxels along x, y, z.
  double spacing = 0.0;
  std::array<int, 3> grid_size = {0, 0, 0};
  /// The closing radius used, voxels (more than asked after a retry).
  int closing_radius = 0;
  /// Components of the extracted surface, and how many of them (all but
  /// the one with the most faces) were dropped.
  int num_parts = 0;
  int num_parts_dropped = 0;
};

/// Rebuilds a closed 2-manifold mesh from any triangle soup (holes, several
/// parts, non-manifold edges, inner faces): voxelises at the spacing for
/// options.target_vertices, marks the voxels within closing_radius voxels
/// of a triangle (rasterised per triangle over its bounding box), floods
/// the exterior from the grid border through the unmarked voxels, takes
/// solid = not exterior and erodes it by the closing radius (exact
/// Euclidean distance transform), so that holes narrower than the closing
/// close and the shape is not fattened; then extracts the surface
/// (OccupancyToField, ExtractSurface with edge collapse and smoothing) and
/// keeps the largest component. Unreferenced vertices are ignored. About
/// 0.1 s for 100k triangles at 5000 target vertices. Throws
/// std::invalid_argument ("RemeshByVoxels: ...") for an empty mesh, a
/// non-finite coordinate, a face index out of range, zero total area, or
/// options that fail Check.
VoxelRemeshResult RemeshByVoxels(const TriangleMesh& mesh,
                                 const VoxelRemeshOptions& options = VoxelRemeshOptions());

/// A frame that turns with the shape: the centroid of its surface and its
/// principal axes, so that mesh = canonical turned by rotation and moved to
/// centre (p = rotation * q + centre).
struct ShapeFrame {
  /// Area-weighted centroid of the surface, mesh units.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  /// Columns: the frame's axes in the mesh's coordinates (a rotation,
  /// determinant +1), by decreasing spread.
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  /// Root-mean-square distance of the surface from the centre along each
  /// axis, mesh units (the square roots of the area-weighted second
  /// moments), decreasing.
  Eigen::Vector3d spread = Eigen::Vector3d::Zero();
  /// How each axis's sign was fixed: "third moment" (the surface's third
  /// moment along it is positive) or "right-handed" (the cross product of
  /// the other two: the one whose third moment is the smallest fraction of
  /// spread^3, as a mirror-symmetric body's left-right axis is).
  std::array<std::string, 3> sign_rule = {"third moment", "third moment", "right-handed"};
  /// True when two spreads were within kShapeFrameTie of each other and the
  /// axes in their plane were fixed by the direction of the largest third
  /// moment in it (a shape round about an axis).
  bool tie_broken = false;
  /// Coordinates in the frame are rounded to multiples of this, mesh units
  /// (a power of two, about 6e-8 of the largest spread): a mesh and the
  /// same mesh turned then give the same canonical coordinates to the bit,
  /// not only to rounding.
  double quantum = 0.0;
};

/// Spreads closer than this fraction are a tie (ShapeFrame::tie_broken).
constexpr double kShapeFrameTie = 1e-3;

/// The frame of a triangle soup (unreferenced vertices ignored; each face
/// weighs its area, a third at each corner): centre, principal axes by
/// decreasing second moment, the signs of the two axes with the largest
/// normalised third moment made positive and the third axis their cross
/// product. Rotating and moving the mesh rotates and moves its frame with
/// it, up to rounding (and for a shape with two mirror planes or no
/// distinct axes, up to the choice the rules leave). The identity at the
/// bounding box's centre for a mesh without area. Throws nothing.
ShapeFrame ShapeFrameOf(const TriangleMesh& mesh);

/// Vertices into the frame, rounded to frame.quantum: q = rotation^T (p -
/// centre).
TriangleMesh ToShapeFrame(const TriangleMesh& mesh, const ShapeFrame& frame);

/// Vertices out of the frame: p = rotation q + centre.
TriangleMesh FromShapeFrame(const TriangleMesh& mesh, const ShapeFrame& frame);

/// Points out of the frame, in place: p = rotation q + centre (a skeleton
/// computed on PreparedMesh::canonical_mesh, back in the mesh's
/// coordinates).
void FromShapeFrame(const ShapeFrame& frame, std::vector<Eigen::Vector3d>* points);

/// Options of PrepareMeshForSkeleton.
struct MeshPrepOptions {
  /// Repair meshes that fail the skeleton's preconditions
  /// (RepairMeshForSkeleton, then resized like a valid mesh) instead of
  /// refusing them. A mesh whose only fault is unreferenced vertices just
  /// loses them.
  bool repair = true;
  /// The repair's options (mesh_repair.h).
  MeshRepairOptions repair_options;
  /// Meshes with more vertices are reduced to about this many (voxels_first,
  /// else DecimateMesh; >= 100; 0: never reduce): the skeleton's cost grows
  /// with the vertices, its shape does not need more. Also the size of a
  /// repaired mesh (0: the larger of 5000 and the number of vertices the
  /// input's faces use, at most 2000000).
  int target_vertices = 5000;
  /// Meshes with fewer vertices are subdivided (SubdivideMesh) until they
  /// have at least this many: the flow needs a few hundred triangles per
  /// limb (a 180-vertex game mesh gave 2 leaves as is). 0: never refine.
  int min_vertices = 1000;
  /// Reduce by a voxel re-extraction at target_vertices first, kept when
  /// its genus and parts are the input's; decimate only when they are not.
  /// About 25 ms for a 13k-vertex body where the decimation takes about
  /// 300 ms, and the flow's skeleton of the voxels' even triangles fitted
  /// generated bodies better where both kept the topology (hands on hips,
  /// legs joined at the ankles). Small meshes are always subdivided: voxels
  /// that kept their topology still lost limbs of two coarse real meshes.
  bool voxels_first = true;
  /// Resize in the mesh's own frame (ShapeFrameOf), not in its
  /// coordinates: a valid mesh turned then comes out as the same prepared
  /// mesh turned (the voxel grid turns with it, the decimation sees the
  /// same coordinates to the bit). The repair runs in the input's
  /// coordinates either way: turned, the boxes of a body in rigid parts are
  /// no longer flat to the bit and their union's triangulation changed (a
  /// lobed blob of 5 boxes: 1826 -> 1650 vertices, and its up was lost).
  /// Off: everything in the mesh's coordinates, as before issue 20's second
  /// session.
  bool shape_frame = true;
  /// How a small mesh is subdivided.
  SubdivisionScheme subdivision = SubdivisionScheme::kMidpoint;
  /// Everything of the decimation but its target (which comes from
  /// target_vertices).
  DecimateOptions decimate;
  /// Everything of the voxel remesh (of a repair) but its target (which
  /// comes from target_vertices).
  VoxelRemeshOptions remesh;

  /// True when the options are usable; otherwise false with the offending
  /// field in `*why` (if not null).
  bool Check(std::string* why = nullptr) const;
};

/// The mesh to skeletonise and what was done to get it.
struct PreparedMesh {
  /// Passes CheckSkeletonPreconditions; in the input's coordinates.
  TriangleMesh mesh;
  /// The same mesh (same vertex order and faces) in `frame`, in which it
  /// was made: for a mesh and the same mesh turned, the same coordinates
  /// (to the bit, unless a rule of ShapeFrameOf was left a choice), so that
  /// a stage computed on it and turned back by the frame does not depend on
  /// the mesh's orientation either. mesh = FromShapeFrame(canonical_mesh,
  /// frame) within frame.quantum (the input's vertices that the
  /// preparation kept are the input's exactly in `mesh`, rounded to the
  /// quantum here).
  TriangleMesh canonical_mesh;
  /// The frame the preparation worked in (the identity at the origin
  /// without options.shape_frame).
  ShapeFrame frame;
  /// Rebuilt because the input failed the preconditions.
  bool repaired = false;
  /// Made smaller because the input had more than target_vertices vertices.
  bool reduced = false;
  /// Made finer because the input had fewer than min_vertices vertices.
  bool refined = false;
  /// What was done: "as is", "voxel remesh" (a repair, or a resize that
  /// kept the topology), "decimated" or "subdivided". "as is" also when
  /// unreferenced vertices were dropped, and when every resize was refused
  /// (see `fallback`).
  std::string method = "as is";
  /// Why a resize tried was not kept ("the voxel re-extraction changed the
  /// topology (genus 0, 1 part -> genus 2, 1 part)", then the decimation's
  /// or subdivision's reason and "used as is" if that was refused too);
  /// empty when the first one tried was kept.
  std::string fallback;
  /// Genus (total over the parts, from the Euler characteristic: (2 parts
  /// - V + E - F) / 2) and connected parts of the input and of the
  /// prepared mesh. The genus is -1 where it is not defined (a mesh that is
  /// not closed and 2-manifold). Equal unless the mesh was repaired.
  int input_genus = -1;
  int input_parts = 0;
  int output_genus = -1;
  int output_parts = 0;
  /// Unreferenced vertices removed (the lightest repair).
  int num_unreferenced_removed = 0;
  /// The input's precondition message ("open (boundary edges): ..."),
  /// empty when it passed.
  std::string input_problem;
  /// Vertices and faces before and after.
  int input_vertices = 0;
  int input_faces = 0;
  int output_vertices = 0;
  int output_faces = 0;
  /// Of the voxel remesh when there was one (0 otherwise): spacing (mesh
  /// units), closing radius (voxels).
  double remesh_spacing = 0.0;
  int remesh_closing_radius = 0;
  /// Of the repair when there was one: its one-line summary
  /// (RepairSummary), its steps, the fraction of the input's surface area
  /// it lost (at most kMaxLostAreaFraction), the parts it dropped (apart
  /// from the body, or enclosed by it: eyes, teeth) and its time.
  std::string repair_summary;
  std::vector<std::string> repair_steps;
  double lost_area_fraction = 0.0;
  int num_parts_dropped = 0;
  double repair_seconds = 0.0;
  /// Wall-clock time of the preparation, seconds.
  double seconds = 0.0;
};

/// Makes `mesh` fit for ComputeCurveSkeleton. A mesh that passes the
/// preconditions with at most options.target_vertices vertices is used as
/// is; one that passes with more is decimated to target_vertices
/// (reduced; with options.voxels_first, the default, a voxel
/// re-extraction is tried first), one with fewer than min_vertices is
/// subdivided (refined). Each
/// is kept only when the result has the input's genus and number of parts
/// and passes the preconditions; otherwise the next one is tried, and at
/// last the input is used as is (`fallback` says why). One that fails is
/// refused without options.repair:
/// std::invalid_argument "SOURCE: the mesh is <precondition message> (the
/// skeleton needs a closed, 2-manifold, single-component triangle mesh;
/// repair is off)"; with repair (the default) it is repaired by
/// RepairMeshForSkeleton and then resized as above. An empty mesh is always
/// refused ("SOURCE: the mesh is empty: ..."), and so is a repair that
/// fails or loses more than kMaxLostAreaFraction of the surface area
/// (ThrowIfRepairLostTooMuch: "SOURCE: mesh repair would lose 23% of the
/// surface area (more than 5%): ..."). With options.shape_frame (the
/// default) the resizing works on the mesh (or the repaired mesh) in
/// ShapeFrameOf(input), rounded to its quantum, and the result is turned
/// back (`mesh`) and kept in the frame too (`canonical_mesh`); the
/// topology and precondition checks hold for both. `source` names the mesh
/// in messages (its path, say).
PreparedMesh PrepareMeshForSkeleton(const TriangleMesh& mesh, const std::string& source,
                                    const MeshPrepOptions& options = MeshPrepOptions());

}  // namespace poseinit

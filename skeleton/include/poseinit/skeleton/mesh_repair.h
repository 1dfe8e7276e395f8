// Copyright poseinit authors. Repair of meshes that fail the skeleton's
// preconditions (open, in several parts, non-manifold) that keeps the body's
// topology: exact clean-up first (weld, duplicates, non-manifold splits, hole
// filling, enclosed parts, orientation), then parts that overlap are united
// (small alpha wraps only where a union would make a handle), and only parts
// that come close without overlapping are merged by one alpha wrap of the
// whole. CGAL stays inside src/mesh_repair.cc; this header speaks Eigen.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "poseinit/skeleton/mcf_skeleton.h"

namespace poseinit {

/// A repair that loses more than this fraction of the input's surface area
/// (MeshRepairResult::lost_area_fraction) must be refused by the caller
/// (ThrowIfRepairLostTooMuch).
constexpr double kMaxLostAreaFraction = 0.05;

/// Options of RepairMeshForSkeleton. Lengths are fractions of the diagonal
/// of the input's bounding box.
struct MeshRepairOptions {
  /// Vertices closer than this are welded into one (seams of an export,
  /// stitched borders); >= 0.
  double weld_tolerance = 1e-6;
  /// Fill every hole (boundary loop) by triangulation, refinement and
  /// fairing (CGAL's triangulate_refine_and_fair_hole, with the exhaustive
  /// search for holes of up to 200 edges, a fan from the centroid beyond);
  /// otherwise open parts stay open and the repair fails unless they are
  /// wrapped.
  bool fill_holes = true;
  /// Drop closed parts that lie wholly inside another part (separate eyes,
  /// teeth, a body under clothes).
  bool drop_enclosed = true;
  /// Parts closer than this to each other (or overlapping) are one group,
  /// merged by an alpha wrap; parts of other groups are dropped (counted in
  /// the lost area). > 0.
  double touch_distance = 0.005;
  /// Merge a group of closed parts by their union (corefinement) when they
  /// overlap in one chain and that gives one closed manifold part with no
  /// handle its parts lack; otherwise, and for parts that only come close,
  /// by the alpha wrap of the whole group.
  bool union_closed_parts = true;
  /// Alpha of the wraps: the radius of the ball that may not pass between
  /// parts (gaps narrower than about twice this close), > 0. A wrap's cost
  /// grows as its area over alpha^2: the wrap of all 59 parts of the GDQuest
  /// mannequin (diagonal 2.1 m) at 0.006 takes 3-4 s and gives 10-11k
  /// vertices (0.01: 2-3 s, 4-5k vertices, and its skeleton misses the
  /// feet); the wraps of a few finger segments that the union would join
  /// in a ring take 30-80 ms each.
  double wrap_alpha = 0.006;
  /// Offset of the wrap from the input surface, > 0 and below wrap_alpha.
  double wrap_offset = 0.0004;
  /// Input surface farther than this outside the repaired solid counts as
  /// lost (MeshRepairResult::lost_area_fraction); > 0.
  double loss_tolerance = 0.01;
  /// About this many points sample the input surface to measure the lost
  /// area (>= 100).
  int loss_samples = 20000;
  /// True when the options are usable; otherwise false with the offending
  /// field in `*why` (if not null).
  bool Check(std::string* why = nullptr) const;
};

/// The outcome of RepairMeshForSkeleton.
struct MeshRepairResult {
  /// The repaired mesh, #V by 3 and #F by 3; passes
  /// CheckSkeletonPreconditions when `failure` is empty (else empty).
  SkeletonMeshVertices vertices;
  SkeletonMeshFaces faces;
  /// What was done, in order, short phrases for the user ("welded 12
  /// coincident vertices", "filled 1 hole of 52 edges").
  std::vector<std::string> steps;
  /// Why the mesh could not be repaired (one line), or empty.
  std::string failure;
  /// Surface area of the input (mesh units squared).
  double input_area = 0;
  /// Fraction of the input's area farther than options.loss_tolerance
  /// outside the repaired solid (inner faces covered by the result are not
  /// lost); 1 when the repair failed.
  double lost_area_fraction = 0;
  /// Volume enclosed by the result (mesh units cubed).
  double volume = 0;
  /// Genus of the result (handles; 0 for a sphere-like body).
  int genus = 0;
  /// Connected parts of the input (after welding and non-manifold splits).
  int input_parts = 0;
  /// Counts of what was done.
  int vertices_welded = 0;
  int duplicate_faces_removed = 0;
  int degenerate_faces_removed = 0;
  int nonmanifold_vertices_split = 0;
  int holes_filled = 0;
  int parts_enclosed_dropped = 0;
  /// Parts merged (by the union or the wrap; 0 when one part was kept).
  int parts_merged = 0;
  /// Unions of two pieces that made a handle neither had (parts that
  /// overlap in a ring), replaced by the alpha wrap of the two pieces.
  int rings_wrapped = 0;
  /// Shells of cavities (voids enclosed between overlapping parts) that the
  /// union left and the repair dropped (the voids filled).
  int cavities_filled = 0;
  /// Parts dropped for lying apart from the kept group, or being flat.
  int parts_dropped = 0;
  /// True when the result comes from the alpha wrap (a remeshed surface).
  bool wrapped = false;
  /// Wall time of the repair, seconds (not part of the result's identity).
  double seconds = 0;
};

/// Repairs a mesh for ComputeCurveSkeleton while keeping the body: welds
/// vertices within options.weld_tolerance, removes faces that repeat a vertex
/// and faces with the vertices of an earlier one, splits non-manifold edges
/// and vertices (orients the soup consistently), fills every hole, drops
/// flat parts and parts enclosed by others, orients every part outward, and
/// when several parts remain keeps the group of largest area of parts that
/// touch (within options.touch_distance) and drops the rest. A group whose
/// parts overlap in one chain is merged by its exact union (corefinement;
/// open or self-intersecting parts are first wrapped alone), two pieces at
/// a time along the overlaps, the pair of fewest faces first; the shells of
/// cavities between parts are dropped, and a union that makes a handle
/// neither piece had is replaced by the alpha wrap of the two pieces. The
/// union is kept when it is one closed part; otherwise the group is merged
/// by one alpha wrap of all its parts (a remeshed surface). A mesh that
/// already passes CheckSkeletonPreconditions is returned unchanged. Then
/// measures the lost area. The same input gives the same output bytes,
/// whatever ran before in the process or runs on other threads (no step
/// depends on memory addresses: every intermediate mesh is put in a
/// canonical order). Turned, the input gives the turned result up to
/// rounding where no wrap was needed (hole filling, union; the union may
/// triangulate a cut face along other diagonals where its points are
/// cocircular); the alpha wrap is not rotation-equivariant (it carves a
/// Delaunay triangulation from an axis-aligned box), so a wrapped result
/// turned is another surface of the same solid.
/// Throws std::invalid_argument ("mesh repair: ...") for an empty mesh,
/// a non-finite coordinate, a face index out of range, or options that fail
/// Check; a mesh that cannot be repaired gives `failure`.
MeshRepairResult RepairMeshForSkeleton(const SkeletonMeshVertices& vertices,
                                       const SkeletonMeshFaces& faces,
                                       const MeshRepairOptions& options = MeshRepairOptions());

/// One line for the user: the steps, the lost area and the parts, e.g.
/// "mesh repaired: welded 3 coincident vertices; filled 1 hole of 40 edges
/// (0.0% of the area lost)".
std::string RepairSummary(const MeshRepairResult& result);

/// Throws std::invalid_argument("SOURCE: mesh repair failed: ...") when the
/// repair failed, or ("SOURCE: mesh repair would lose 23% of the surface
/// area (more than 5%): ...") when it lost more than kMaxLostAreaFraction;
/// otherwise does nothing.
void ThrowIfRepairLostTooMuch(const MeshRepairResult& result, const std::string& source);

}  // namespace poseinit

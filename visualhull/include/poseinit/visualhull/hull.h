// Copyright poseinit authors. The visual hull: silhouettes and calibrated
// cameras carved into a voxel grid, coarse to fine on all cores, and turned
// into the closed, 2-manifold, single-component triangle mesh that the
// skeleton stage needs.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "poseinit/visualhull/camera.h"
#include "poseinit/visualhull/mesh.h"
#include "poseinit/visualhull/silhouette.h"
#include "poseinit/visualhull/surface.h"

namespace poseinit {

/// What a voxel whose centre projects outside a view's image (or lies
/// behind the camera) counts as in that view.
enum class OutsidePolicy {
  /// Background: the voxel is carved away. Exact for subjects that are fully
  /// inside every image (rendered rigs, a subject in the middle of a studio).
  kEmpty,
  /// Unknown: the view does not constrain the voxel. For subjects that leave
  /// some images (the Middlebury dino); a voxel must still project inside at
  /// least HullOptions::min_views images.
  kOccupied,
};

/// "empty" or "occupied".
std::string ToString(OutsidePolicy policy);
/// Parses "empty" or "occupied"; false (and `*policy` unchanged) otherwise.
bool ParseOutsidePolicy(const std::string& name, OutsidePolicy* policy);

/// Options of CarveVisualHull. Lengths in world units (those of the camera
/// translations; metres for poseinit's subjects).
struct HullOptions {
  /// Holes of at most this many pixels in a silhouette (background
  /// components that do not touch the image border) are filled before
  /// carving (FillSmallHoles; 0: none), in [0, 100000]: each one would cut
  /// a tunnel through the hull, and the tunnels become loops of the
  /// skeleton. 64 (8 x 8) fills segmentation noise (pepper, specular spots;
  /// the strong noise of `evaluate`, discs of 29 pixels) and keeps the gaps
  /// a subject really has between its limbs, which at 640 x 480 are
  /// rarely that small and then close in the other views' carving anyway.
  int fill_holes_area = 64;
  /// Voxels along the longest side of the working volume (used when
  /// voxel_size is 0), in [4, 2048].
  int resolution = 128;
  /// Voxel edge length; > 0 overrides `resolution`.
  double voxel_size = 0.0;
  /// The working volume; unset: found from the silhouettes (see
  /// CarveVisualHull). Must have positive extent along every axis.
  std::optional<Eigen::AlignedBox3d> bbox;
  /// What a voxel projecting outside an image counts as (see OutsidePolicy).
  OutsidePolicy outside = OutsidePolicy::kEmpty;
  /// With OutsidePolicy::kOccupied: a voxel is occupied only if its centre
  /// projects inside the images of at least this many views (>= 1; and at
  /// most the number of views). Ignored with kEmpty, where every view must
  /// see it (but max_misses).
  int min_views = 2;
  /// A voxel is kept when at most this many views reject it (see it as
  /// background, or, with kEmpty, not see it), in [0, 8] and fewer than the
  /// views; 0 is the visual hull. 1 keeps a limb's end that one view's
  /// silhouette missed, at the price of the volume that only one view
  /// carves away.
  int max_misses = 0;
  /// Coarse to fine: the grid is tiled by blocks of 2^block_levels voxels
  /// per side, each tested as a whole and split in eight until decided (a
  /// block whose voxel centres all project to background in more than
  /// max_misses views is empty, one whose centres all project to foreground
  /// in every view but the ones that rejected it is full); single voxels are tested one by one. 0 tests every voxel on its
  /// own (the reference). In [0, 10]; the result does not depend on it.
  int block_levels = 4;
  /// Most voxels of the grid (`--max-voxels`), in [1000, 2^31 - 1]: a
  /// larger one (a fine --voxel, or a working volume stretched by absurd
  /// cameras) is refused with a clear error before it is allocated. The
  /// default 2^28 (268435456; about 5 s and 2 GB; --resolution 1024 on a
  /// standing subject is 85 million) bounds the work whatever the input.
  int64_t max_voxels = int64_t{1} << 28;
  /// Threads for every step (std::thread); 0: one per core
  /// (std::thread::hardware_concurrency()).
  int num_threads = 0;

  /// Also extract the surface mesh (false: the occupancy grid only).
  bool extract_surface = true;
  /// The mesh is the surface at this distance, in voxels, outside the
  /// centres of the outermost occupied voxels, in [0, 4]. 0.5 follows the
  /// faces of the occupied voxels' cubes (the carve's own volume); the
  /// default 1 adds half a voxel, because a carve by voxel centres can fall
  /// short of the true hull by up to about that much: with it, every point
  /// of the subject lies inside the mesh to within a small fraction of a
  /// voxel where the extraction grid is the voxel grid (see max_vertices).
  double surface_offset = 1.0;
  /// Noisy silhouettes (off unless larger than surface_offset): when the
  /// surface at surface_offset,
  /// rendered back into the views, leaves more than noisy_uncovered of the
  /// silhouettes' foreground pixels uncovered, the silhouettes disagree
  /// (eroded, limb tips missed in some views: every view's loss is cut out
  /// of the hull) and the surface is extracted again at this offset, in
  /// [0, 4] voxels. Clean silhouettes leave about the band that carving by
  /// voxel centres loses (2-7% at 128^3 and surface_offset 0.5, 8-12
  /// views, generated subjects), strongly noisy ones 5-32%.
  double noisy_surface_offset = 0.0;
  /// The uncovered fraction above which silhouettes count as noisy, in
  /// (0, 1).
  double noisy_uncovered = 0.07;
  /// Most vertices of the mesh, for the skeleton stage (about 50 us per
  /// vertex there; a few thousand suffice). The surface is extracted on a
  /// grid of spacing >= the voxel size chosen for about 90% of this many
  /// vertices, coarser or finer as needed; the bound gives way only where
  /// respecting it would cut the hull in pieces (see CarveVisualHull and
  /// HullResult::max_vertices_exceeded). 0: no bound, extracted at the voxel
  /// size. Otherwise >= 100.
  int max_vertices = 5000;
  /// Gaussian blur of the field before extraction, sigma in voxels (0:
  /// none), in [0, 3]; applied on the extraction grid, skipped where it is
  /// under a quarter of its cell. 0.7 removes the stair steps of the voxels
  /// when the surface is extracted at the voxel size; extraction grids
  /// coarser than about 3 voxels do not need it.
  double blur_sigma = 0.7;
  /// SurfaceOptions::collapse_edges_below: collapse edges shorter than
  /// this fraction of the extraction spacing (0: none), in [0, 0.5].
  double collapse_edges_below = 0.4;
  /// Taubin smoothing iterations after extraction (0: none), in [0, 1000].
  int smoothing_iterations = 0;
  /// Keep only the component with the most faces (floating pieces carved
  /// from noisy silhouettes, cavities).
  bool keep_largest_component = true;
  /// Drop components with fewer faces than this (0: keep all), before
  /// keep_largest_component; >= 0.
  int min_component_faces = 0;

  /// True when every field is in its range; otherwise false, with the
  /// reason in `*why` (if not null).
  bool Check(std::string* why = nullptr) const;
};

/// Wall-clock seconds of each step of CarveVisualHull.
struct HullTimings {
  /// Checking the views and building each view's summed-area table.
  double masks = 0.0;
  /// Finding the working volume (0 with HullOptions::bbox).
  double volume = 0.0;
  /// Carving the grid.
  double carve = 0.0;
  /// The voxels' components, the surface-area estimate, and the distance
  /// field on each extraction grid tried (with its blur and forecast).
  double field = 0.0;
  /// ExtractSurface (marching tetrahedra), keeping the largest component,
  /// edge collapse and smoothing, every extraction.
  double surface = 0.0;
  /// All of CarveVisualHull.
  double total = 0.0;
};

/// What CarveVisualHull computed.
struct HullResult {
  /// The carved voxels: voxel (i, j, k) is occupied when its centre
  /// projects to foreground in every view (see CarveVisualHull).
  OccupancyGrid occupancy;
  /// The closed, 2-manifold, single-component surface (empty when
  /// HullOptions::extract_surface is false).
  TriangleMesh mesh;
  /// The working volume: the box covered by the voxels' cubes.
  Eigen::AlignedBox3d working_volume;
  /// True when the working volume was found from the silhouettes.
  bool volume_from_silhouettes = false;
  /// Voxels of the grid and occupied voxels.
  int64_t num_voxels = 0;
  int64_t num_occupied = 0;
  /// Blocks of more than one voxel tested as a whole, and voxels tested one
  /// by one (the rest were decided by their blocks).
  int64_t num_block_tests = 0;
  int64_t num_voxel_tests = 0;
  /// num_occupied times the voxel volume.
  double occupied_volume = 0.0;
  /// MeshVolume(mesh) (0 without a mesh).
  double mesh_volume = 0.0;
  /// 6-connected components of the occupied voxels (counted when the
  /// surface is extracted).
  int num_components = 0;
  /// Spacing of the grid the surface was extracted on (>= the voxel size),
  /// and the number of extraction grids tried (fields computed; to respect
  /// max_vertices and keep the hull in one piece).
  double surface_spacing = 0.0;
  int surface_passes = 0;
  /// True when the mesh has more than HullOptions::max_vertices vertices
  /// because every extraction spacing that respected the bound cut a thin
  /// part (a wrist) off the hull; the hull was kept whole instead.
  bool max_vertices_exceeded = false;
  /// With HullOptions::noisy_surface_offset above surface_offset: the
  /// fraction of the
  /// silhouettes' foreground pixels (holes filled) that the surface at
  /// surface_offset left uncovered, rendered back into the views (unset
  /// otherwise), and the offset of the surface kept (surface_spacing,
  /// surface_passes and max_vertices_exceeded describe its extraction).
  std::optional<double> uncovered_fraction;
  double surface_offset = 0.0;
  /// Threads used.
  int num_threads = 0;
  /// Seconds per step.
  HullTimings timings;
};

/// Carves the visual hull of the silhouettes `masks[i]` seen by
/// `cameras.cameras[i]` (one mask per camera, of the camera's image size;
/// any non-zero pixel is foreground).
///
/// Occupancy: a voxel is occupied when its centre projects, in every view
/// (all but at most options.max_misses), into a foreground pixel, the
/// pixel being the one whose square contains the projection
/// (Camera::Project, with distortion; pixel (x, y) covers [x - 0.5, x +
/// 0.5) x [y - 0.5, y + 0.5)). A centre projecting outside the image or
/// lying behind the camera counts as options.outside says (a miss with
/// kEmpty).
/// The grid has options.resolution voxels along the longest side of the
/// working volume (or cubes of options.voxel_size), centred on it.
///
/// Coarse to fine: blocks of voxels are tested by projecting the 8 corners
/// of the box of their centres into each view and counting the foreground
/// pixels of the rectangle they span with a summed-area table: no
/// foreground means no centre of the block can be occupied, all foreground
/// (in every view) means all are; otherwise the block is split. Views that
/// accepted a block are not tested again inside it. Without distortion the
/// test is exact (the projection of a box lies in the rectangle of its
/// corners), so the result equals testing every voxel; with distortion the
/// block is sampled at 27 points and the rectangle padded by 2 pixels and
/// 10% (an approximation for distortions that are smooth at the block's
/// scale). Top blocks are shared among the threads.
///
/// Working volume, unless options.bbox is given: (1) each view's cone
/// through the bounding rectangle of its silhouette (4 planes through the
/// camera centre, and in front of it; with OutsidePolicy::kOccupied the
/// sides where the silhouette touches the image border are left open), the
/// cones intersected as a convex polyhedron (a large box clipped by every
/// plane) and bounded by a box; with max_misses M, the union of those boxes
/// over every way of leaving M views out (ways whose cones share no volume
/// add nothing; at most 5000 ways); (2) that box cut into 32 cells along its
/// longest side and carved conservatively (a cell survives unless its cube
/// is rejected by more than max_misses views), the box shrunk to the surviving cells, and
/// this repeated with 64 cells until a pass gains less than about three
/// cells. The result contains every voxel centre that can be occupied.
///
/// Surface: with keep_largest_component, only the largest 6-connected
/// component of the occupied voxels is kept (HullResult::occupancy keeps
/// them all). The field is the signed distance, in the Voronoi sense,
/// between occupied and free voxel centres (exact Euclidean distance
/// transform, evaluated only at the extraction grid's samples), minus half
/// a voxel, so that its zero set follows the faces of the occupied cubes;
/// it is optionally blurred and given to ExtractSurface at iso
/// (surface_offset - 0.5) voxels (marching tetrahedra: always closed,
/// 2-manifold, oriented outward); then the largest component is kept,
/// short edges are collapsed and the mesh smoothed. The extraction spacing
/// starts from the occupied surface area for about 90% of max_vertices; a
/// spacing whose grid would split the hull into pieces (a piece holding at
/// least 0.1% of the inside samples: a hand beyond a thin wrist, not a
/// sliver) is refined, one with too many vertices coarsened, searching
/// between the two; when no spacing does both, the hull is kept whole and
/// HullResult::max_vertices_exceeded set. Features thinner than about the
/// spacing may still vanish. Each point of the subject that the carve
/// resolves lies inside the mesh to within about one extraction cell (one
/// voxel when the extraction grid is the voxel grid).
///
/// Throws std::invalid_argument, naming the view ("view 3 (cam03,
/// /data/cam03.png): ...") where there is one, when: the options fail
/// Check(); there are no cameras; the number of masks differs from the
/// number of cameras; a camera fails Camera::Check(); a mask is empty (0 by
/// 0: a camera without its image), inconsistent, or of another size than its
/// camera's image (both sizes given); a silhouette has no foreground pixel;
/// min_views exceeds the number of views (kOccupied); max_misses is not
/// under the number of views, or leaves more than 5000 ways of leaving
/// views out (give a bbox); the cones do not bound
/// a volume (one view, or views all nearly parallel: give a bbox); the grid
/// would exceed 2^31 voxels; and "hull is empty" when the silhouettes share
/// no volume (naming the first view whose cone misses the others') or no
/// voxel centre passes every view, each such message ending "; see poseinit
/// cameras check VIEWS" (CheckViewCones tells which view is wrong).
HullResult CarveVisualHull(const CameraSet& cameras, const std::vector<Mask>& masks,
                           const HullOptions& options = HullOptions());

/// A few lines for people: grid size and voxel size, occupied voxels and
/// volume, mesh vertices, faces and volume, and the time of each step in
/// milliseconds.
std::string HullSummary(const HullResult& result);

/// Whether one view's silhouette cone meets the others' (CheckViewCones).
struct ViewConeCheck {
  /// The view as CarveVisualHull's messages name it: "view 3 (cam03,
  /// /data/cam03.png)".
  std::string label;
  /// False when the view cannot be tested at all (its camera fails
  /// Camera::Check(), its mask is missing, inconsistent, of another size
  /// than the camera's image, or has no foreground pixel); then
  /// meets_others is false, `problem` says why, and the view is left out of
  /// the other views' tests.
  bool usable = true;
  /// True when the view agrees with the others: the bounding cone of its
  /// silhouette shares volume with the intersection of the other views'
  /// cones, and part of the others' common volume (a coarse carve of their
  /// silhouettes) projects into its silhouette.
  bool meets_others = true;
  /// When it does not: why, in one phrase, without the view's label (for a
  /// warning or an error line: label + ": " + problem).
  std::string problem;
  /// The views this one was tested against: the usable views that agree
  /// with each other, this one excepted (ascending indices; empty with a
  /// single usable view, which is then not tested).
  std::vector<int> others;
  /// The box of the intersection of the others' cones (within
  /// HullOptions::bbox when given): the working volume without this view.
  /// Empty when there are no others or their cones do not bound a volume
  /// (see others_bounded).
  Eigen::AlignedBox3d others_box;
  /// False when the others' cones share a volume but do not bound it (two
  /// views, cones open at the image borders with OutsidePolicy::kOccupied):
  /// others_box is empty and the fractions below are not computed.
  bool others_bounded = false;
  /// The others' common volume: a carve of their silhouettes on a grid of
  /// 32 cells along the longest side of others_box (cells whose
  /// centre projects into every other silhouette; when there are none, the
  /// cells whose cube reaches into every one). Number of its cells (0: not
  /// computed), and the fractions of them whose centres lie in front of this
  /// camera, project inside its image, and reach its silhouette's foreground
  /// (-1: not computed). A view that agrees has in_foreground near
  /// in_image (the others' volume is mostly the subject); one whose cone
  /// misses has 0.
  int64_t others_cells = 0;
  double in_front = -1;
  double in_image = -1;
  double in_foreground = -1;
  /// Where the others' common volume projects in this view: the bounding
  /// rectangle, in pixels, of the projections of the polyhedron's vertices
  /// in front of the camera (x0, y0, x1, y1), unset when none is in front.
  std::optional<Eigen::Vector4d> others_in_view;
  /// The bounding rectangle of the view's silhouette (x0, y0, x1, y1,
  /// inclusive pixels; unset when the view is not usable).
  std::optional<Eigen::Vector4d> silhouette_rect;
};

/// For each view, whether its silhouette agrees with the other views'
/// (options.outside, bbox, min_views and fill-holes-free masks as
/// CarveVisualHull would use them): checks[i] is for view i. A view with a
/// flipped image axis, an inverted extrinsic or the wrong image fails here,
/// named, before any voxel is carved, and the views that agree are told
/// apart from it:
/// 1. the views are prepared as CarveVisualHull does, but a view that
///    cannot be used (see ViewConeCheck::usable) is reported, not thrown;
/// 2. the usable views whose bounding cones (SilhouetteCone: 4 planes
///    through the camera centre and the silhouette's bounding rectangle, in
///    front of the camera) share a volume: all of them, else all but the
///    fewest (1, 2 or 3) views that leave a shared volume (the first such
///    set in index order; a tie is named in the problem);
/// 3. each view is tested against the intersection of the other agreeing
///    views' cones (the cone test), then against a coarse carve of their
///    silhouettes (the fine test fails when the carve finds cells whose
///    centres project into every other silhouette and none of them reaches
///    the view's silhouette, or, with OutsidePolicy::kEmpty, when less than
///    half of those cells project inside the view's image: a subject inside
///    every image cannot lie mostly outside one); of the views failing the
///    fine test, the one tested
///    against the largest volume is moved out of the agreeing views and the
///    others tested again (at most 3 rounds; views that fail only the fine
///    test once 3 are out are reported as failing).
/// The problem phrases say how the view fails: its cone misses because the
/// others' volume lies behind the camera ("an inverted extrinsic?"),
/// projects outside its image, or projects beside its silhouette ("a
/// flipped image axis or the wrong image?"). About 30 ms on one core for
/// 16 views of 640 x 480 (views in parallel, options.num_threads). Throws
/// std::invalid_argument when the options fail Check(), there are no
/// cameras, or the number of masks differs from the number of cameras.
std::vector<ViewConeCheck> CheckViewCones(const CameraSet& cameras,
                                          const std::vector<Mask>& masks,
                                          const HullOptions& options);

}  // namespace poseinit

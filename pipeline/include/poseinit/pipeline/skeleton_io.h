// Copyright poseinit authors. The outputs of 'poseinit skeleton': the data
// tree JSON (with polylines, radii, options and timings) and a PLY of the
// curve skeleton that MeshLab opens.
#pragma once

#include <string>
#include <vector>

#include "poseinit/skeleton/mcf_skeleton.h"
#include "poseinit/skeleton/skeleton_tree.h"

namespace poseinit {

/// What was run to make a data tree, recorded in its JSON.
struct SkeletonRunInfo {
  /// The mesh the skeleton was computed from (as given on the command line).
  std::string mesh_path;
  /// Vertices and faces of that mesh (as read).
  int num_mesh_vertices = 0;
  int num_mesh_faces = 0;
  /// What PrepareMeshForSkeleton did: rebuilt a mesh that failed the
  /// preconditions (repaired; `input_problem` says why), re-extracted a
  /// larger one (reduced) or a coarser one (refined), with the vertex and
  /// face counts of the mesh skeletonised, the voxel spacing (mesh units,
  /// 0 when not remeshed), the parts dropped, the target vertex count
  /// (0: never reduce) and the time.
  bool repaired = false;
  bool reduced = false;
  bool refined = false;
  std::string input_problem;
  int prepared_vertices = 0;
  int prepared_faces = 0;
  double remesh_spacing = 0.0;
  int parts_dropped = 0;
  int target_vertices = 0;
  double prepare_seconds = 0.0;
  /// Options of the skeleton and of the tree.
  SkeletonOptions skeleton_options;
  SkeletonTreeOptions tree_options;
  /// Candidate trees made (more than one when the skeleton has loops), and
  /// which of them is written (0-based).
  int num_candidates = 1;
  int candidate_index = 0;
  /// The alignment cost of every candidate against the choosing pattern
  /// (empty when nothing was aligned), and how
  /// it was aligned: the pattern (e.g. "body model, height 1.75"), mode and
  /// cost function.
  std::vector<double> candidate_costs;
  std::string choice_pattern;
  std::string choice_mode;
  std::string choice_cost;
  double choose_seconds = 0.0;
  /// Wall-clock times, seconds.
  double read_seconds = 0.0;
  double skeleton_seconds = 0.0;
  double tree_seconds = 0.0;
};

/// The tree JSON exactly as TreeToJson writes it (schema_version 1, so
/// ParseTreeJson reads it as a tree), plus: "radius" on every vertex (mesh
/// units); "polyline" ([[x, y, z], ...], from u to v, both ends included)
/// on every edge; "source" {mesh, vertices, faces, skeleton_vertices,
/// skeleton_edges}; "preparation" {repaired, reduced, refined,
/// input_problem, vertices_before, faces_before, vertices_after,
/// faces_after, remesh_spacing, parts_dropped, target_vertices};
/// "options" {skeleton: {...}, tree: {...}}; "candidates" {count, index,
/// loops_broken, cuts, costs, pattern, mode, cost}; "timings" {read_s,
/// prepare_s, skeleton_s, tree_s, choose_s}. `indent` < 0: one line.
std::string DataTreeJson(const SkeletonTree& tree, const CurveSkeleton& skeleton,
                         const SkeletonRunInfo& info, int indent = 2);

/// The skeleton stage's options as one JSON object on one line:
/// {"skeleton": {max_triangle_angle, min_edge_length, quality_speed_tradeoff,
/// medially_centered_speed_tradeoff, area_variation_factor, max_iterations,
/// is_medially_centered, max_vertices}, "tree": {spur_radius_factor,
/// merge_radius_factor, max_candidates}}, in that order.
std::string SkeletonOptionsJson(const SkeletonOptions& skeleton,
                                const SkeletonTreeOptions& tree);

/// The file name, in a skeleton cache folder, of the curve skeleton of this
/// mesh with these options: a 64-bit FNV-1a hash of the cache format's
/// version, the vertices, the faces and every option, in hex, with ".skel"
/// ("3f2a...c1.skel"). The skeleton code itself is not in it: clear the
/// folder after changing it.
std::string SkeletonCacheName(const SkeletonMeshVertices& vertices,
                              const SkeletonMeshFaces& faces, const SkeletonOptions& options);

/// Reads a skeleton written by WriteCachedSkeleton. False when `path` does
/// not exist; throws std::invalid_argument naming `path` when it cannot be
/// read or is not a whole, consistent skeleton file (counts beyond the
/// file's size, indices out of range, a non-finite position or radius,
/// trailing bytes).
bool ReadCachedSkeleton(const std::string& path, CurveSkeleton* skeleton);

/// Writes `skeleton` to `path` exactly (binary, doubles as they are), by way
/// of a temporary file (named from the process and a counter) renamed into
/// place, so that parallel writers and readers never see half a file; the
/// last writer wins. Throws std::invalid_argument naming `path` and the
/// reason when it cannot be written (no temporary file is left).
void WriteCachedSkeleton(const std::string& path, const CurveSkeleton& skeleton);

/// Index of the skeleton vertex nearest to `p`, or -1 for an empty skeleton.
int NearestSkeletonVertex(const CurveSkeleton& skeleton, const Eigen::Vector3d& p);

/// Writes the skeleton as an ASCII PLY: element vertex (float x y z, uchar
/// red green blue) and element edge (int vertex1 vertex2). Skeleton
/// vertices at the positions of the tree's leaves are red, at its
/// junctions blue, all others (chain points) grey. Throws
/// std::invalid_argument naming `path` when it cannot be written.
void WriteSkeletonPly(const std::string& path, const CurveSkeleton& skeleton,
                      const SkeletonTree& tree);

}  // namespace poseinit

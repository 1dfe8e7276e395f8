// Copyright poseinit authors. Curve skeletons of closed triangle meshes by
// CGAL's mean-curvature-flow skeletonization (Tagliasacchi et al. 2012).
// CGAL stays inside src/mcf_skeleton.cc; this header speaks Eigen.
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace poseinit {

/// Vertex positions of a mesh, #V by 3.
using SkeletonMeshVertices = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// Vertex indices of the triangles of a mesh, #F by 3.
using SkeletonMeshFaces = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// The first precondition of the skeleton that a mesh fails (checked in
/// this order), or kOk.
enum class MeshPrecondition {
  kOk,
  /// No vertex or no face.
  kEmpty,
  /// A coordinate is NaN or infinite.
  kNonFiniteVertex,
  /// Not a triangle mesh: a face index out of range or a face that repeats
  /// a vertex.
  kNotTriangles,
  /// A vertex used by no face.
  kUnreferencedVertex,
  /// Open: an edge with a single face (a border).
  kOpen,
  /// An edge with more than two faces, a vertex whose faces form more than
  /// one fan, or two faces with the same vertices.
  kNonManifold,
  /// More than one connected component.
  kSeveralComponents,
};

/// Name of the precondition ("open (boundary edges)", ...).
std::string MeshPreconditionName(MeshPrecondition precondition);

/// The outcome of CheckSkeletonPreconditions.
struct MeshPreconditions {
  /// The first failed precondition, or kOk.
  MeshPrecondition failed = MeshPrecondition::kOk;
  /// One line naming the failed precondition and an offending element
  /// ("open (boundary edges): 12 boundary edges, e.g. edge (3, 7)");
  /// empty when ok.
  std::string message;
  /// Counts found (0 where the check stopped before them).
  int num_boundary_edges = 0;
  int num_nonmanifold_edges = 0;
  int num_nonmanifold_vertices = 0;
  int num_components = 0;
  /// True when every precondition holds.
  bool Ok() const { return failed == MeshPrecondition::kOk; }
};

/// Checks CGAL's preconditions of the skeleton: a non-empty triangle mesh,
/// finite coordinates, every vertex used, closed (no border), 2-manifold
/// (edges and vertices), one connected component. Never throws.
/// `vertices` #V by 3, `faces` #F by 3 (indices into the rows of vertices).
MeshPreconditions CheckSkeletonPreconditions(const SkeletonMeshVertices& vertices,
                                             const SkeletonMeshFaces& faces);

/// Parameters of the skeleton, with CGAL's defaults.
struct SkeletonOptions {
  /// Triangles with an angle above this are split during the flow, degrees.
  double max_triangle_angle = 110.0;
  /// Edges shorter than this are collapsed, as a fraction of the diagonal
  /// of the mesh's bounding box.
  double min_edge_length = 0.002;
  /// Weight of the mesh-quality term against the speed of the flow (> 0).
  double quality_speed_tradeoff = 0.1;
  /// Weight of the medial-centring term against the speed (> 0).
  double medially_centered_speed_tradeoff = 0.2;
  /// The flow stops when the area changes by less than this fraction of
  /// the original area in one iteration (> 0).
  double area_variation_factor = 1e-4;
  /// At most this many contraction iterations (>= 1).
  int max_iterations = 500;
  /// Keep the skeleton medially centred (slower, better placed).
  bool is_medially_centered = true;
  /// Meshes with more vertices are refused (the flow costs about 40 us per
  /// vertex; a few thousand suffice for a body). 0: no bound.
  int max_vertices = 60000;
  /// True when the options are usable; otherwise false with the offending
  /// field in `*why` (if not null).
  bool Check(std::string* why = nullptr) const;
};

/// A curve skeleton: a graph of points inside the mesh.
struct CurveSkeleton {
  /// Position of each skeleton vertex (mesh units).
  std::vector<Eigen::Vector3d> positions;
  /// Local radius of each skeleton vertex: mean distance to the mesh
  /// vertices that collapsed into it (for a vertex with none, the mean of
  /// its neighbours' radii).
  std::vector<double> radius;
  /// Undirected edges, pairs of skeleton vertex indices.
  std::vector<std::array<int, 2>> edges;
  /// For each skeleton vertex, the mesh vertices (rows of the input) that
  /// collapsed into it; together they partition the mesh vertices.
  std::vector<std::vector<int>> mesh_vertices;
};

/// The mean-curvature-flow curve skeleton of a closed mesh. Checks the
/// preconditions first and throws std::invalid_argument naming the failed
/// one ("skeleton: mesh is open (boundary edges): ..."); also throws for
/// options that fail Check and for more than options.max_vertices
/// vertices. The same mesh gives the same skeleton on every run and in any
/// thread (CGAL 5.5's edge collapses, which it orders by address, are
/// ordered here by the edges' place in the mesh). About 40 us per mesh
/// vertex.
CurveSkeleton ComputeCurveSkeleton(const SkeletonMeshVertices& vertices,
                                   const SkeletonMeshFaces& faces,
                                   const SkeletonOptions& options = SkeletonOptions());

}  // namespace poseinit

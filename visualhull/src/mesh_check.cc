// Copyright poseinit authors.
//
// Everything is counted from the face array itself, not from an OpenMesh
// halfedge mesh: OpenMesh refuses faces that would make an edge carry a third
// face (or use a halfedge twice), so a halfedge mesh built from a bad file
// would hide exactly what this function is asked to find. The tests check
// the counts against OpenMesh's own is_boundary / is_manifold on meshes it
// accepts.
//
// Definitions (the "faces" below are the usable faces: three distinct vertex
// indices, each in range; the others are counted as degenerate and otherwise
// ignored):
// - an edge is an unordered pair of vertices of a usable face; its face count
//   is the number of usable faces that have it;
// - a vertex's fans: its incident faces, joined when they share an edge at
//   the vertex; more than one fan makes the vertex non-manifold (a "bow tie");
// - V in the Euler characteristic counts the vertices used by usable faces.
#include "poseinit/visualhull/mesh_check.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "poseinit/core/disjoint_sets.h"

namespace poseinit {
namespace {

class UnionFind {
 public:
  explicit UnionFind(int n) : parent_(n) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int Find(int x) { return FindRoot(parent_, x); }
  void Union(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<int> parent_;
};

bool UsableFace(const TriangleMesh& mesh, int f) {
  const int n = mesh.NumVertices();
  const int a = mesh.faces(f, 0), b = mesh.faces(f, 1), c = mesh.faces(f, 2);
  return a >= 0 && b >= 0 && c >= 0 && a < n && b < n && c < n && a != b &&
         b != c && a != c;
}

// "1 face", "2 faces"; `plural` defaults to noun + "s".
std::string Plural(int count, const std::string& noun,
                   const std::string& plural = "") {
  return std::to_string(count) + " " +
         (count == 1 ? noun : plural.empty() ? noun + "s" : plural);
}

}  // namespace

MeshTopology AnalyzeMesh(const TriangleMesh& mesh) {
  MeshTopology topology;
  topology.num_vertices = mesh.NumVertices();
  topology.num_faces = mesh.NumFaces();
  const int num_faces = mesh.NumFaces();

  std::vector<char> usable(num_faces, 0);
  std::vector<char> referenced(mesh.NumVertices(), 0);
  int num_usable = 0;
  for (int f = 0; f < num_faces; ++f) {
    if (!UsableFace(mesh, f)) {
      ++topology.num_degenerate_faces;
      continue;
    }
    usable[f] = 1;
    ++num_usable;
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0));
    const Eigen::Vector3d b = mesh.vertices.row(mesh.faces(f, 1));
    const Eigen::Vector3d c = mesh.vertices.row(mesh.faces(f, 2));
    const double longest = std::max({(b - a).squaredNorm(),
                                     (c - b).squaredNorm(),
                                     (a - c).squaredNorm()});
    // Twice the area against the longest edge squared: zero up to rounding.
    if (!((b - a).cross(c - a).norm() > 1e-12 * longest)) {
      ++topology.num_degenerate_faces;
    }
    for (int k = 0; k < 3; ++k) referenced[mesh.faces(f, k)] = 1;
  }

  // Edges as (smaller vertex, larger vertex, corner of the face), sorted so
  // that the faces of one edge are adjacent.
  struct EdgeUse {
    int64_t key;
    int face;
  };
  std::vector<EdgeUse> uses;
  uses.reserve(3 * static_cast<size_t>(num_usable));
  const int64_t n = mesh.NumVertices();
  for (int f = 0; f < num_faces; ++f) {
    if (!usable[f]) continue;
    for (int k = 0; k < 3; ++k) {
      const int64_t u = mesh.faces(f, k), v = mesh.faces(f, (k + 1) % 3);
      uses.push_back({std::min(u, v) * n + std::max(u, v), f});
    }
  }
  std::sort(uses.begin(), uses.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return x.key < y.key || (x.key == y.key && x.face < y.face);
  });

  // Corners (3 f + k) of one vertex are joined when their faces share an
  // edge at that vertex; a vertex's fans are its corners' classes.
  UnionFind corners(3 * num_faces);
  auto corner_of = [&mesh](int f, int vertex) {
    for (int k = 0; k < 3; ++k) {
      if (mesh.faces(f, k) == vertex) return 3 * f + k;
    }
    return -1;  // not reached for faces of the edge
  };
  int num_edges = 0;
  for (size_t i = 0; i < uses.size();) {
    size_t j = i;
    while (j < uses.size() && uses[j].key == uses[i].key) ++j;
    const int count = static_cast<int>(j - i);
    ++num_edges;
    if (count == 1) ++topology.num_boundary_edges;
    if (count > 2) ++topology.num_nonmanifold_edges;
    const int u = static_cast<int>(uses[i].key / n);
    const int v = static_cast<int>(uses[i].key % n);
    for (size_t m = i + 1; m < j; ++m) {
      corners.Union(corner_of(uses[i].face, u), corner_of(uses[m].face, u));
      corners.Union(corner_of(uses[i].face, v), corner_of(uses[m].face, v));
    }
    i = j;
  }

  // Fans per vertex: distinct corner classes.
  std::vector<std::pair<int, int>> vertex_fan;  // (vertex, corner class)
  vertex_fan.reserve(3 * static_cast<size_t>(num_usable));
  UnionFind parts(mesh.NumVertices());
  for (int f = 0; f < num_faces; ++f) {
    if (!usable[f]) continue;
    for (int k = 0; k < 3; ++k) {
      vertex_fan.emplace_back(mesh.faces(f, k), corners.Find(3 * f + k));
    }
    parts.Union(mesh.faces(f, 0), mesh.faces(f, 1));
    parts.Union(mesh.faces(f, 0), mesh.faces(f, 2));
  }
  std::sort(vertex_fan.begin(), vertex_fan.end());
  vertex_fan.erase(std::unique(vertex_fan.begin(), vertex_fan.end()),
                   vertex_fan.end());
  for (size_t i = 0; i < vertex_fan.size();) {
    size_t j = i;
    while (j < vertex_fan.size() && vertex_fan[j].first == vertex_fan[i].first) {
      ++j;
    }
    if (j - i > 1) ++topology.num_nonmanifold_vertices;
    i = j;
  }

  int num_referenced = 0;
  for (int v = 0; v < mesh.NumVertices(); ++v) {
    if (!referenced[v]) continue;
    ++num_referenced;
    if (parts.Find(v) == v) ++topology.num_components;
  }
  topology.euler_characteristic = num_referenced - num_edges + num_usable;
  return topology;
}

std::string MeshTopology::Describe() const {
  std::string text;
  const std::string counts =
      " (" + Plural(num_vertices, "vertex", "vertices") +
      ", " + Plural(num_faces, "face") + ")";
  if (IsClosedManifold()) {
    text = "closed 2-manifold, " + Plural(num_components, "component");
    // Each closed component of genus g has Euler characteristic 2 - 2 g.
    const int twice_genus = 2 * num_components - euler_characteristic;
    if (twice_genus >= 0 && twice_genus % 2 == 0) {
      text += ", genus " + std::to_string(twice_genus / 2);
    } else {
      text += ", Euler characteristic " + std::to_string(euler_characteristic);
    }
  } else {
    std::vector<std::string> problems;
    if (num_boundary_edges > 0) {
      problems.push_back(Plural(num_boundary_edges, "boundary edge"));
    }
    if (num_nonmanifold_edges > 0) {
      problems.push_back(Plural(num_nonmanifold_edges, "non-manifold edge"));
    }
    if (num_nonmanifold_vertices > 0) {
      problems.push_back(Plural(num_nonmanifold_vertices, "non-manifold vertex",
                                "non-manifold vertices"));
    }
    text = num_boundary_edges > 0 && num_nonmanifold_edges == 0 &&
                   num_nonmanifold_vertices == 0
               ? "open 2-manifold with "
               : "not a 2-manifold: ";
    for (size_t i = 0; i < problems.size(); ++i) {
      text += (i > 0 ? ", " : "") + problems[i];
    }
    text += "; " + Plural(num_components, "component") +
            ", Euler characteristic " + std::to_string(euler_characteristic);
  }
  if (num_degenerate_faces > 0) {
    text += ", " + Plural(num_degenerate_faces, "degenerate face");
  }
  return text + counts;
}

double MeshVolume(const TriangleMesh& mesh) {
  // Sum of the signed tetrahedra (origin, a, b, c), with the origin at the
  // first vertex for precision; for a closed mesh the origin does not matter.
  if (mesh.NumVertices() == 0) return 0.0;
  const Eigen::Vector3d origin = mesh.vertices.row(0);
  const int n = mesh.NumVertices();
  double six_volume = 0.0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const int i = mesh.faces(f, 0), j = mesh.faces(f, 1), k = mesh.faces(f, 2);
    if (i < 0 || j < 0 || k < 0 || i >= n || j >= n || k >= n) continue;
    const Eigen::Vector3d a = Eigen::Vector3d(mesh.vertices.row(i)) - origin;
    const Eigen::Vector3d b = Eigen::Vector3d(mesh.vertices.row(j)) - origin;
    const Eigen::Vector3d c = Eigen::Vector3d(mesh.vertices.row(k)) - origin;
    six_volume += a.dot(b.cross(c));
  }
  return six_volume / 6.0;
}

}  // namespace poseinit

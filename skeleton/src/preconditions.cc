// Copyright poseinit authors. The skeleton's preconditions, checked without
// CGAL so that the check compiles fast and runs on any input.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "poseinit/core/disjoint_sets.h"
#include "poseinit/skeleton/mcf_skeleton.h"

namespace poseinit {
namespace {

void Unite(std::vector<int>& parent, int a, int b) {
  a = FindRoot(parent, a);
  b = FindRoot(parent, b);
  if (a != b) parent[std::max(a, b)] = std::min(a, b);
}

std::string EdgeName(long long key, long long n) {
  return "edge (" + std::to_string(key / n) + ", " + std::to_string(key % n) + ")";
}

}  // namespace

std::string MeshPreconditionName(MeshPrecondition precondition) {
  switch (precondition) {
    case MeshPrecondition::kOk:
      return "ok";
    case MeshPrecondition::kEmpty:
      return "empty";
    case MeshPrecondition::kNonFiniteVertex:
      return "not finite (NaN or infinite coordinates)";
    case MeshPrecondition::kNotTriangles:
      return "not a triangle mesh";
    case MeshPrecondition::kUnreferencedVertex:
      return "not clean (unreferenced vertices)";
    case MeshPrecondition::kOpen:
      return "open (boundary edges)";
    case MeshPrecondition::kNonManifold:
      return "non-manifold";
    case MeshPrecondition::kSeveralComponents:
      return "in several components";
  }
  return "unknown";
}

MeshPreconditions CheckSkeletonPreconditions(const SkeletonMeshVertices& vertices,
                                             const SkeletonMeshFaces& faces) {
  MeshPreconditions result;
  auto fail = [&result](MeshPrecondition failed, const std::string& detail) {
    result.failed = failed;
    result.message = MeshPreconditionName(failed) + ": " + detail;
    return result;
  };
  const long long n = vertices.rows();
  const long long num_faces = faces.rows();
  if (n == 0 || num_faces == 0) {
    return fail(MeshPrecondition::kEmpty, std::to_string(n) + " vertices, " +
                                              std::to_string(num_faces) + " faces");
  }
  for (long long i = 0; i < n; ++i) {
    if (!vertices.row(i).allFinite()) {
      return fail(MeshPrecondition::kNonFiniteVertex, "vertex " + std::to_string(i));
    }
  }
  std::vector<bool> used(n, false);
  for (long long f = 0; f < num_faces; ++f) {
    for (int c = 0; c < 3; ++c) {
      const int v = faces(f, c);
      if (v < 0 || v >= n) {
        return fail(MeshPrecondition::kNotTriangles,
                    "face " + std::to_string(f) + " has vertex index " + std::to_string(v) +
                        " outside [0, " + std::to_string(n) + ")");
      }
      used[v] = true;
    }
    if (faces(f, 0) == faces(f, 1) || faces(f, 1) == faces(f, 2) ||
        faces(f, 0) == faces(f, 2)) {
      return fail(MeshPrecondition::kNotTriangles,
                  "face " + std::to_string(f) + " repeats a vertex");
    }
  }
  for (long long i = 0; i < n; ++i) {
    if (!used[i]) {
      return fail(MeshPrecondition::kUnreferencedVertex,
                  "vertex " + std::to_string(i) + " is in no face");
    }
  }

  // Faces per undirected edge, keyed by min * n + max.
  std::unordered_map<long long, int> edge_faces;
  edge_faces.reserve(static_cast<size_t>(3 * num_faces));
  for (long long f = 0; f < num_faces; ++f) {
    for (int c = 0; c < 3; ++c) {
      const long long a = faces(f, c);
      const long long b = faces(f, (c + 1) % 3);
      ++edge_faces[std::min(a, b) * n + std::max(a, b)];
    }
  }
  long long first_boundary = -1;
  long long first_nonmanifold = -1;
  for (const auto& [key, count] : edge_faces) {
    if (count == 1) {
      ++result.num_boundary_edges;
      if (first_boundary < 0 || key < first_boundary) first_boundary = key;
    } else if (count > 2) {
      ++result.num_nonmanifold_edges;
      if (first_nonmanifold < 0 || key < first_nonmanifold) first_nonmanifold = key;
    }
  }
  if (result.num_boundary_edges > 0) {
    return fail(MeshPrecondition::kOpen,
                std::to_string(result.num_boundary_edges) + " boundary edges, e.g. " +
                    EdgeName(first_boundary, n));
  }
  if (result.num_nonmanifold_edges > 0) {
    return fail(MeshPrecondition::kNonManifold,
                std::to_string(result.num_nonmanifold_edges) +
                    " edges with more than two faces, e.g. " +
                    EdgeName(first_nonmanifold, n));
  }

  // Vertex manifoldness: the faces around each vertex form one fan, that is
  // their opposite edges (the link) form one connected cycle.
  std::vector<int> first_corner(n + 1, 0);
  for (long long f = 0; f < num_faces; ++f) {
    for (int c = 0; c < 3; ++c) ++first_corner[faces(f, c) + 1];
  }
  std::partial_sum(first_corner.begin(), first_corner.end(), first_corner.begin());
  std::vector<int> fill(first_corner.begin(), first_corner.end() - 1);
  std::vector<std::pair<int, int>> link(static_cast<size_t>(3 * num_faces));
  for (long long f = 0; f < num_faces; ++f) {
    for (int c = 0; c < 3; ++c) {
      link[fill[faces(f, c)]++] = {faces(f, (c + 1) % 3), faces(f, (c + 2) % 3)};
    }
  }
  long long first_bad_vertex = -1;
  std::unordered_map<int, int> local;
  std::vector<int> parent;
  for (long long v = 0; v < n; ++v) {
    local.clear();
    parent.clear();
    auto id = [&](int w) {
      auto [it, inserted] = local.emplace(w, static_cast<int>(parent.size()));
      if (inserted) parent.push_back(it->second);
      return it->second;
    };
    for (int k = first_corner[v]; k < first_corner[v + 1]; ++k) {
      Unite(parent, id(link[k].first), id(link[k].second));
    }
    int roots = 0;
    for (int i = 0; i < static_cast<int>(parent.size()); ++i) roots += FindRoot(parent, i) == i;
    if (roots != 1) {
      ++result.num_nonmanifold_vertices;
      if (first_bad_vertex < 0) first_bad_vertex = v;
    }
  }
  if (result.num_nonmanifold_vertices > 0) {
    return fail(MeshPrecondition::kNonManifold,
                std::to_string(result.num_nonmanifold_vertices) +
                    " vertices whose faces form several fans, e.g. vertex " +
                    std::to_string(first_bad_vertex));
  }

  std::vector<int> component(n);
  std::iota(component.begin(), component.end(), 0);
  for (long long f = 0; f < num_faces; ++f) {
    Unite(component, faces(f, 0), faces(f, 1));
    Unite(component, faces(f, 0), faces(f, 2));
  }
  for (long long v = 0; v < n; ++v) result.num_components += FindRoot(component, v) == v;
  if (result.num_components != 1) {
    return fail(MeshPrecondition::kSeveralComponents,
                std::to_string(result.num_components) + " connected components");
  }
  return result;
}

}  // namespace poseinit

// Copyright poseinit authors. Topology checks of triangle meshes.
#pragma once

#include <string>

#include "poseinit/visualhull/mesh.h"

namespace poseinit {

/// What a mesh is, topologically (counted from the face array itself, so
/// that faces OpenMesh would refuse to load are counted too).
struct MeshTopology {
  int num_vertices = 0;
  int num_faces = 0;
  /// Connected components (by shared vertices, unreferenced vertices not
  /// counted).
  int num_components = 0;
  /// Edges with a single face.
  int num_boundary_edges = 0;
  /// Edges with more than two faces.
  int num_nonmanifold_edges = 0;
  /// Vertices whose faces do not form one fan.
  int num_nonmanifold_vertices = 0;
  /// Faces that repeat a vertex or have zero area.
  int num_degenerate_faces = 0;
  /// V - E + F.
  int euler_characteristic = 0;

  /// No boundary, every edge and vertex manifold.
  bool IsClosedManifold() const {
    return num_boundary_edges == 0 && num_nonmanifold_edges == 0 &&
           num_nonmanifold_vertices == 0;
  }
  /// A one-line description ("closed 2-manifold, 1 component, genus 0").
  std::string Describe() const;
};

/// Analyses the mesh. Never throws for a bad mesh; that is what it reports.
MeshTopology AnalyzeMesh(const TriangleMesh& mesh);

/// Signed volume (positive for outward-facing closed meshes).
double MeshVolume(const TriangleMesh& mesh);

}  // namespace poseinit

// Copyright poseinit authors. Triangle meshes from and to files (OpenMesh).
#pragma once

#include <cstdint>
#include <string>

#include "poseinit/visualhull/mesh.h"

namespace poseinit {

/// Limits of ReadMesh, checked before anything is allocated.
struct MeshReadOptions {
  /// Most vertices (`--max-mesh-vertices`; >= 3).
  int64_t max_vertices = 5000000;
  /// Most triangles, after polygons are triangulated (`--max-mesh-faces`;
  /// >= 1).
  int64_t max_faces = 10000000;

  /// False, with the reason, when a limit is out of range.
  bool Check(std::string* why = nullptr) const;
};

/// Reads OBJ, OFF (ASCII), PLY (ASCII or binary) or STL (ASCII or binary)
/// by extension. Polygons are triangulated as fans from their first vertex;
/// coordinates are rounded to single precision; STL corners at identical
/// positions become one vertex (triangles whose corners merge are dropped).
/// The counts a header declares (OFF, PLY, binary STL) are checked against
/// the file's size (an ASCII vertex needs at least 6 bytes, a binary PLY
/// property its type's size, a binary STL triangle 50 bytes) and against
/// `options` before anything is read, so a lying header fails at once.
/// Throws std::invalid_argument("<path>: [line <n>: ]<problem>") when the
/// file is missing, not a regular file, empty, does not parse, declares
/// more than its size holds, has a coordinate that is not a finite number
/// ("line 3: vertex coordinate 'nan' is not a finite number"), a face with
/// an index out of range or fewer than 3 vertices, more vertices or faces
/// than the options allow (naming the option that raises the limit), or
/// no faces.
TriangleMesh ReadMesh(const std::string& path, const MeshReadOptions& options = {});

/// Writes PLY (binary), OBJ, OFF or STL by extension; throws naming the
/// path when it cannot.
void WriteMesh(const std::string& path, const TriangleMesh& mesh);

}  // namespace poseinit

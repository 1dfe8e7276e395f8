// Copyright poseinit authors. Triangle meshes from and to files (OpenMesh).
#pragma once

#include <string>

#include "poseinit/visualhull/mesh.h"

namespace poseinit {

/// Reads OBJ, OFF, PLY or STL (by extension). Polygons are triangulated.
/// Throws std::invalid_argument("<path>: <problem>") when the file is
/// missing, does not parse, or has no faces.
TriangleMesh ReadMesh(const std::string& path);

/// Writes PLY (binary), OBJ, OFF or STL by extension; throws naming the
/// path when it cannot.
void WriteMesh(const std::string& path, const TriangleMesh& mesh);

}  // namespace poseinit

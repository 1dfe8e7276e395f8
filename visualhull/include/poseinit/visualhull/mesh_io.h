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
  /// Most bytes of a glTF (.gltf or .glb, with its external buffers), which
  /// is read into memory whole; a larger file is refused before it is read
  /// (>= 1; 1 GiB).
  int64_t max_file_bytes = int64_t{1} << 30;

  /// False, with the reason, when a limit is out of range.
  bool Check(std::string* why = nullptr) const;
};

/// Reads OBJ, OFF (ASCII), PLY (ASCII or binary), STL (ASCII or binary) or
/// glTF 2.0 (.gltf with embedded or external buffers, .glb) by extension. Polygons are triangulated as fans from their first vertex;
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
///
/// glTF: the default scene (`scene`, else scene 0; every root node when
/// there is no scene), each node's mesh placed by the node transforms
/// (matrix, or translation * rotation * scale) composed from the root, in
/// the file's own units and axes (glTF's are metres and +Y up; nothing is
/// converted). Triangle primitives (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN)
/// with POSITION (float, or integer types, normalized or not) and indices
/// (unsigned byte, short or int) or none; points and lines are left out.
/// Skins, morph targets, animations, materials and textures are ignored
/// (images are not decoded): a skinned mesh comes out in its rest pose as
/// the nodes place it. All primitives go into one mesh, in scene order;
/// identical positions become one vertex (glTF repeats a position for each
/// normal and texture coordinate) and triangles whose corners merge are
/// dropped. A buffer's external URI must name a file in the glTF's folder
/// or below it (no absolute path, '..', scheme or drive). Every index,
/// accessor and bufferView is checked against the data it reads, and a
/// node reached twice is an error: "PATH: mesh 2 (Body), primitive 0:
/// POSITION accessor 5 reads past its buffer (...)".
TriangleMesh ReadMesh(const std::string& path, const MeshReadOptions& options = {});

/// Writes PLY (binary), OBJ, OFF or STL by extension; throws naming the
/// path when it cannot.
void WriteMesh(const std::string& path, const TriangleMesh& mesh);

}  // namespace poseinit

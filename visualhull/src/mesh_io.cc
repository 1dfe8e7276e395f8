// Copyright poseinit authors.
//
// Writing goes through OpenMesh's writers (its IOManager), but not through
// its halfedge mesh: an exporter over plain arrays stands in for OpenMesh's
// ExporterT. Reading is poseinit's own (see "Reading" below), bounded by the
// file's size and MeshReadOptions. The vertices come out in the order of the
// file, and faces that a halfedge structure refuses ("complex edge": a third
// face on an edge, or an edge used twice in one direction) are kept as they
// are, for AnalyzeMesh to report rather than duplicated or dropped. Readers
// and writers carry coordinates in single precision (about 7 significant
// digits).
#include "poseinit/visualhull/mesh_io.h"

#include <Eigen/Geometry>
#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/exporter/BaseExporter.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/Mesh/BaseKernel.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "poseinit/core/file_write.h"

namespace poseinit {
namespace internal {
// mesh_gltf.cc: glTF 2.0 (.gltf, .glb) of a checked, non-empty regular file.
TriangleMesh ReadGltfMesh(const std::string& path, uintmax_t file_size,
                          const MeshReadOptions& options);
}  // namespace internal

namespace {

using OpenMesh::EdgeHandle;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;
using OpenMesh::Vec2f;
using OpenMesh::Vec3d;
using OpenMesh::Vec3f;
using OpenMesh::Vec3uc;
using OpenMesh::Vec3ui;
using OpenMesh::Vec4f;
using OpenMesh::Vec4uc;
using OpenMesh::Vec4ui;
using StatusInfo = OpenMesh::Attributes::StatusInfo;

std::string LowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

bool IsSupportedExtension(const std::string& ext) {
  return ext == ".obj" || ext == ".off" || ext == ".ply" || ext == ".stl";
}

bool IsGltfExtension(const std::string& ext) { return ext == ".gltf" || ext == ".glb"; }

// Holds OpenMesh's IO to one thread at a time and silences its
// omerr/omlog/omout for the lifetime of the object, restoring their previous
// state. (OpenMesh's own PLY reader silences them around its loops.) The
// streams are process-wide and set up on first use without a lock, and the
// readers and writers are singletons with state of their own: two threads
// reading meshes at once (evaluate --meshes) crashed in omerr() about once
// in ten runs.
std::mutex& OpenMeshMutex() {
  static std::mutex mutex;
  return mutex;
}

class QuietOpenMesh {
 public:
  QuietOpenMesh()
      : lock_(OpenMeshMutex()),
        err_enabled_(::omerr().is_enabled()),
        log_enabled_(::omlog().is_enabled()),
        out_enabled_(::omout().is_enabled()) {
    ::omerr().disable();
    ::omlog().disable();
    ::omout().disable();
  }
  ~QuietOpenMesh() {
    if (err_enabled_) ::omerr().enable();
    if (log_enabled_) ::omlog().enable();
    if (out_enabled_) ::omout().enable();
  }
  QuietOpenMesh(const QuietOpenMesh&) = delete;
  QuietOpenMesh& operator=(const QuietOpenMesh&) = delete;

 private:
  std::lock_guard<std::mutex> lock_;
  bool err_enabled_, log_enabled_, out_enabled_;
};

// Presents a TriangleMesh to an OpenMesh writer.
class ArrayExporter : public OpenMesh::IO::BaseExporter {
 public:
  explicit ArrayExporter(const TriangleMesh& mesh) : mesh_(mesh) {}

  Vec3f point(VertexHandle vh) const override {
    const Vec3d p = pointd(vh);
    return Vec3f(static_cast<float>(p[0]), static_cast<float>(p[1]),
                 static_cast<float>(p[2]));
  }
  Vec3d pointd(VertexHandle vh) const override {
    return Vec3d(mesh_.vertices(vh.idx(), 0), mesh_.vertices(vh.idx(), 1),
                 mesh_.vertices(vh.idx(), 2));
  }
  bool is_point_double() const override { return true; }
  Vec3f normal(VertexHandle) const override { return Vec3f(0, 0, 0); }
  Vec3d normald(VertexHandle) const override { return Vec3d(0, 0, 0); }
  bool is_normal_double() const override { return false; }
  Vec3uc color(VertexHandle) const override { return Vec3uc(0, 0, 0); }
  Vec4uc colorA(VertexHandle) const override { return Vec4uc(0, 0, 0, 255); }
  Vec3ui colori(VertexHandle) const override { return Vec3ui(0, 0, 0); }
  Vec4ui colorAi(VertexHandle) const override { return Vec4ui(0, 0, 0, 255); }
  Vec3f colorf(VertexHandle) const override { return Vec3f(0, 0, 0); }
  Vec4f colorAf(VertexHandle) const override { return Vec4f(0, 0, 0, 1); }
  Vec2f texcoord(VertexHandle) const override { return Vec2f(0, 0); }
  Vec2f texcoord(HalfedgeHandle) const override { return Vec2f(0, 0); }
  StatusInfo status(VertexHandle) const override { return StatusInfo(); }

  unsigned int get_vhandles(FaceHandle fh,
                            std::vector<VertexHandle>& vhandles) const override {
    vhandles.clear();
    for (int k = 0; k < 3; ++k) {
      vhandles.emplace_back(mesh_.faces(fh.idx(), k));
    }
    return 3;
  }
  HalfedgeHandle getHeh(FaceHandle, VertexHandle) const override {
    return HalfedgeHandle();
  }
  unsigned int get_face_texcoords(std::vector<Vec2f>& texcoords) const override {
    texcoords.clear();
    return 0;
  }
  // Face normals: STL needs them; computed from the positions.
  Vec3f normal(FaceHandle fh) const override {
    const Vec3d n = normald(fh);
    return Vec3f(static_cast<float>(n[0]), static_cast<float>(n[1]),
                 static_cast<float>(n[2]));
  }
  Vec3d normald(FaceHandle fh) const override {
    const Eigen::Vector3d a = mesh_.vertices.row(mesh_.faces(fh.idx(), 0));
    const Eigen::Vector3d b = mesh_.vertices.row(mesh_.faces(fh.idx(), 1));
    const Eigen::Vector3d c = mesh_.vertices.row(mesh_.faces(fh.idx(), 2));
    Eigen::Vector3d n = (b - a).cross(c - a);
    const double norm = n.norm();
    if (norm > 0) n /= norm;
    return Vec3d(n[0], n[1], n[2]);
  }
  Vec3uc color(FaceHandle) const override { return Vec3uc(0, 0, 0); }
  Vec4uc colorA(FaceHandle) const override { return Vec4uc(0, 0, 0, 255); }
  Vec3ui colori(FaceHandle) const override { return Vec3ui(0, 0, 0); }
  Vec4ui colorAi(FaceHandle) const override { return Vec4ui(0, 0, 0, 255); }
  Vec3f colorf(FaceHandle) const override { return Vec3f(0, 0, 0); }
  Vec4f colorAf(FaceHandle) const override { return Vec4f(0, 0, 0, 1); }
  StatusInfo status(FaceHandle) const override { return StatusInfo(); }
  Vec3uc color(EdgeHandle) const override { return Vec3uc(0, 0, 0); }
  Vec4uc colorA(EdgeHandle) const override { return Vec4uc(0, 0, 0, 255); }
  Vec3ui colori(EdgeHandle) const override { return Vec3ui(0, 0, 0); }
  Vec4ui colorAi(EdgeHandle) const override { return Vec4ui(0, 0, 0, 255); }
  Vec3f colorf(EdgeHandle) const override { return Vec3f(0, 0, 0); }
  Vec4f colorAf(EdgeHandle) const override { return Vec4f(0, 0, 0, 1); }
  StatusInfo status(EdgeHandle) const override { return StatusInfo(); }
  int get_halfedge_id(VertexHandle) override { return -1; }
  int get_halfedge_id(FaceHandle) override { return -1; }
  int get_next_halfedge_id(HalfedgeHandle) override { return -1; }
  int get_to_vertex_id(HalfedgeHandle) override { return -1; }
  int get_face_id(HalfedgeHandle) override { return -1; }
  StatusInfo status(HalfedgeHandle) const override { return StatusInfo(); }
  size_t n_vertices() const override { return mesh_.vertices.rows(); }
  size_t n_faces() const override { return mesh_.faces.rows(); }
  size_t n_edges() const override { return 0; }
  bool is_triangle_mesh() const override { return true; }
  bool has_face_normals() const override { return true; }
  // The PLY writer lists the kernel's custom properties: none here.
  const OpenMesh::BaseKernel* kernel() override { return &no_properties_; }

 private:
  const TriangleMesh& mesh_;
  const OpenMesh::BaseKernel no_properties_;
};

}  // namespace

void WriteMesh(const std::string& path, const TriangleMesh& mesh) {
  const std::string ext = LowerExtension(path);
  if (!IsSupportedExtension(ext)) {
    throw std::invalid_argument(
        path + ": unknown mesh format '" + ext +
        "' (supported: .obj, .off, .ply, .stl)");
  }
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.faces(f, k);
      if (v < 0 || v >= mesh.NumVertices()) {
        throw std::invalid_argument(
            path + ": cannot write: face " + std::to_string(f) +
            " refers to vertex " + std::to_string(v) + " of " +
            std::to_string(mesh.NumVertices()));
      }
    }
  }
  OpenMesh::IO::Options options;
  if (ext == ".ply" || ext == ".stl") options += OpenMesh::IO::Options::Binary;
  ArrayExporter exporter(mesh);
  bool ok = false;
  // Into memory, then one checked write: OpenMesh does not report a
  // failed write (a full disk).
  std::ostringstream bytes(std::ios::out | std::ios::binary);
  if (ext == ".obj") bytes << std::fixed;  // as OpenMesh's OBJ writer to a file
  {
    QuietOpenMesh quiet;
    // OpenMesh's writers store single-precision coordinates (as its readers
    // read them): 9 digits keep every float (OBJ writes 9 decimals).
    ok = OpenMesh::IO::IOManager().write(bytes, ext, exporter, options, 9);
  }
  if (!ok || !bytes) throw std::invalid_argument(path + ": cannot write the mesh");
  WriteFileBytes(path, bytes.str());
}

// ---------------------------------------------------------------------------
// Reading. poseinit's own readers, not OpenMesh's: those loop for as long as
// a header's counts say (an OFF declaring 10^9 vertices, a PLY without
// end_header ran for minutes) and drop what does not parse ("v nan nan nan"
// vanished and a face was blamed). Every count is checked against the file's
// size and MeshReadOptions before anything is allocated. Coordinates are
// rounded to single precision, as OpenMesh's readers did, so that results do
// not depend on which reader read a file.

namespace {

[[noreturn]] void ReadFail(const std::string& path, const std::string& problem) {
  throw std::invalid_argument(path + ": " + problem);
}

std::string LineAt(int64_t line) { return "line " + std::to_string(line) + ": "; }

std::vector<std::string> Tokens(const std::string& line) {
  std::vector<std::string> tokens;
  size_t at = 0;
  while (at < line.size()) {
    at = line.find_first_not_of(" \t\r\f\v", at);
    if (at == std::string::npos) break;
    size_t end = line.find_first_of(" \t\r\f\v", at);
    if (end == std::string::npos) end = line.size();
    tokens.push_back(line.substr(at, end - at));
    at = end;
  }
  return tokens;
}

// A coordinate: a finite number, rounded to single precision.
bool ParseCoordinate(const std::string& token, double* value) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(token.c_str(), &end);
  if (token.empty() || end != token.c_str() + token.size() || !std::isfinite(v) ||
      std::abs(v) > std::numeric_limits<float>::max()) {
    return false;
  }
  *value = static_cast<double>(static_cast<float>(v));
  return true;
}

bool ParseInteger(const std::string& token, int64_t* value) {
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(token.c_str(), &end, 10);
  if (token.empty() || end != token.c_str() + token.size() || errno == ERANGE) return false;
  *value = v;
  return true;
}

// Collects vertices and triangles within the limits.
struct MeshBuilder {
  const std::string& path;
  const MeshReadOptions& options;
  std::vector<std::array<double, 3>> points;
  std::vector<std::array<int, 3>> triangles;
  int64_t num_polygons = 0;

  void AddVertex(double x, double y, double z, const std::string& where) {
    if (static_cast<int64_t>(points.size()) >= options.max_vertices) {
      ReadFail(path, where + "more than " + std::to_string(options.max_vertices) +
                         " vertices (--max-mesh-vertices raises the limit)");
    }
    points.push_back({x, y, z});
  }
  // A polygon of vertex indices (0-based), triangulated as a fan.
  void AddPolygon(const std::vector<int64_t>& indices, const std::string& where) {
    const int64_t face = num_polygons++;
    if (indices.size() < 3) {
      ReadFail(path, where + "face " + std::to_string(face) + " has " +
                         std::to_string(indices.size()) + " vertices (at least 3)");
    }
    for (const int64_t v : indices) {
      if (v < 0 || v >= static_cast<int64_t>(points.size())) {
        ReadFail(path, where + "face " + std::to_string(face) + " refers to vertex " +
                           std::to_string(v) + " of " + std::to_string(points.size()));
      }
    }
    if (static_cast<int64_t>(triangles.size() + indices.size() - 2) > options.max_faces) {
      ReadFail(path, where + "more than " + std::to_string(options.max_faces) +
                         " triangles (--max-mesh-faces raises the limit)");
    }
    for (size_t i = 1; i + 1 < indices.size(); ++i) {
      triangles.push_back({static_cast<int>(indices[0]), static_cast<int>(indices[i]),
                           static_cast<int>(indices[i + 1])});
    }
  }
  TriangleMesh Finish() const {
    if (triangles.empty()) {
      ReadFail(path, "no faces (" + std::to_string(points.size()) +
                         " vertices); a triangle mesh is needed");
    }
    TriangleMesh mesh;
    mesh.vertices.resize(static_cast<Eigen::Index>(points.size()), 3);
    for (size_t i = 0; i < points.size(); ++i) {
      for (int k = 0; k < 3; ++k) mesh.vertices(static_cast<Eigen::Index>(i), k) = points[i][k];
    }
    mesh.faces.resize(static_cast<Eigen::Index>(triangles.size()), 3);
    for (size_t f = 0; f < triangles.size(); ++f) {
      for (int k = 0; k < 3; ++k) mesh.faces(static_cast<Eigen::Index>(f), k) = triangles[f][k];
    }
    return mesh;
  }
};

// The three coordinates at tokens[first..first+2].
void ParseVertex(const std::vector<std::string>& tokens, size_t first, MeshBuilder* mesh,
                 const std::string& where) {
  if (tokens.size() < first + 3) {
    ReadFail(mesh->path, where + "a vertex needs 3 coordinates, found " +
                             std::to_string(tokens.size() > first ? tokens.size() - first : 0));
  }
  double p[3];
  for (int k = 0; k < 3; ++k) {
    if (!ParseCoordinate(tokens[first + k], &p[k])) {
      ReadFail(mesh->path, where + "vertex coordinate '" + tokens[first + k] +
                               "' is not a finite number");
    }
  }
  mesh->AddVertex(p[0], p[1], p[2], where);
}

TriangleMesh ReadObj(const std::string& path, std::istream& in, const MeshReadOptions& options) {
  MeshBuilder mesh{path, options, {}, {}, 0};
  std::string line;
  int64_t number = 0;
  std::vector<int64_t> indices;
  while (std::getline(in, line)) {
    ++number;
    const size_t at = line.find_first_not_of(" \t");
    if (at == std::string::npos || line[at] == '#') continue;
    if (line.compare(at, 2, "v ") != 0 && line.compare(at, 2, "v\t") != 0 &&
        line.compare(at, 2, "f ") != 0 && line.compare(at, 2, "f\t") != 0) {
      continue;  // vt, vn, g, o, usemtl, ...
    }
    const std::vector<std::string> tokens = Tokens(line);
    const std::string where = LineAt(number);
    if (tokens[0] == "v") {
      ParseVertex(tokens, 1, &mesh, where);
      continue;
    }
    indices.clear();
    for (size_t i = 1; i < tokens.size(); ++i) {
      const std::string index = tokens[i].substr(0, tokens[i].find('/'));
      int64_t v = 0;
      if (!ParseInteger(index, &v) || v == 0) {
        ReadFail(path, where + "face " + std::to_string(mesh.num_polygons) + ": '" +
                           tokens[i] + "' is not a vertex index (1-based, or negative)");
      }
      indices.push_back(v > 0 ? v - 1 : static_cast<int64_t>(mesh.points.size()) + v);
    }
    mesh.AddPolygon(indices, where);
  }
  if (in.bad()) ReadFail(path, "read error");
  return mesh.Finish();
}

TriangleMesh ReadOff(const std::string& path, std::istream& in, uintmax_t file_size,
                     const MeshReadOptions& options) {
  MeshBuilder mesh{path, options, {}, {}, 0};
  std::string line;
  int64_t number = 0;
  // The next line holding something (comments removed); false at the end.
  std::vector<std::string> tokens;
  const auto next = [&]() {
    while (std::getline(in, line)) {
      ++number;
      const size_t hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      tokens = Tokens(line);
      if (!tokens.empty()) return true;
    }
    return false;
  };
  if (!next()) ReadFail(path, "empty file (expected an OFF header)");
  const std::string& magic = tokens[0];
  if (magic.size() < 3 || magic.compare(magic.size() - 3, 3, "OFF") != 0) {
    ReadFail(path, LineAt(number) + "not an OFF file (the first line is not 'OFF')");
  }
  if (magic.find_first_of("4n") != std::string::npos ||
      (tokens.size() > 1 && tokens[1] == "BINARY")) {
    ReadFail(path, LineAt(number) + "'" + magic + (tokens.size() > 1 ? " " + tokens[1] : "") +
                       "' OFF files are not read (3-D ASCII OFF only)");
  }
  size_t first = 1;
  if (tokens.size() == 1) {
    if (!next()) ReadFail(path, "the file ends before the counts line");
    first = 0;
  }
  int64_t nv = 0, nf = 0;
  if (tokens.size() < first + 2 || !ParseInteger(tokens[first], &nv) ||
      !ParseInteger(tokens[first + 1], &nf) || nv < 0 || nf < 0) {
    ReadFail(path, LineAt(number) + "expected the counts 'vertices faces edges'");
  }
  if (nv > options.max_vertices) {
    ReadFail(path, LineAt(number) + "declares " + std::to_string(nv) + " vertices, more than " +
                       std::to_string(options.max_vertices) +
                       " (--max-mesh-vertices raises the limit)");
  }
  if (nf > options.max_faces) {
    ReadFail(path, LineAt(number) + "declares " + std::to_string(nf) + " faces, more than " +
                       std::to_string(options.max_faces) +
                       " (--max-mesh-faces raises the limit)");
  }
  // "0 0 0\n" is the shortest vertex line, "3 0 0 0\n" the shortest face.
  const double needed = 6.0 * nv + 8.0 * nf;
  if (needed > static_cast<double>(file_size)) {
    ReadFail(path, LineAt(number) + "declares " + std::to_string(nv) + " vertices and " +
                       std::to_string(nf) + " faces, which need at least " +
                       std::to_string(static_cast<int64_t>(needed)) +
                       " bytes, but the file has " + std::to_string(file_size));
  }
  mesh.points.reserve(static_cast<size_t>(nv));
  for (int64_t i = 0; i < nv; ++i) {
    if (!next()) {
      ReadFail(path, "the file ends after " + std::to_string(i) + " of the " +
                         std::to_string(nv) + " vertices its header declares");
    }
    ParseVertex(tokens, 0, &mesh, LineAt(number));
  }
  std::vector<int64_t> indices;
  for (int64_t f = 0; f < nf; ++f) {
    if (!next()) {
      ReadFail(path, "the file ends after " + std::to_string(f) + " of the " +
                         std::to_string(nf) + " faces its header declares");
    }
    int64_t count = 0;
    if (!ParseInteger(tokens[0], &count) || count < 0 ||
        count > static_cast<int64_t>(tokens.size()) - 1) {
      ReadFail(path, LineAt(number) + "face " + std::to_string(f) +
                         ": expected a vertex count and as many indices");
    }
    indices.assign(static_cast<size_t>(count), 0);
    for (int64_t k = 0; k < count; ++k) {
      if (!ParseInteger(tokens[k + 1], &indices[k])) {
        ReadFail(path, LineAt(number) + "face " + std::to_string(f) + ": '" + tokens[k + 1] +
                           "' is not a vertex index");
      }
    }
    mesh.AddPolygon(indices, LineAt(number));
  }
  if (in.bad()) ReadFail(path, "read error");
  return mesh.Finish();
}

// Binary and ASCII STL; identical corners are merged into one vertex (as
// OpenMesh's reader did) and triangles whose corners merge are dropped.
TriangleMesh ReadStl(const std::string& path, std::istream& in, uintmax_t file_size,
                     const MeshReadOptions& options) {
  MeshBuilder mesh{path, options, {}, {}, 0};
  std::map<std::array<float, 3>, int64_t> index_of;
  std::vector<int64_t> corners;
  const auto corner = [&](float x, float y, float z, const std::string& where) {
    const std::array<float, 3> key = {x, y, z};
    const auto found = index_of.find(key);
    if (found != index_of.end()) return found->second;
    mesh.AddVertex(x, y, z, where);
    const int64_t index = static_cast<int64_t>(mesh.points.size()) - 1;
    index_of.emplace(key, index);
    return index;
  };
  const auto add = [&](const std::string& where) {
    if (corners[0] != corners[1] && corners[1] != corners[2] && corners[0] != corners[2]) {
      mesh.AddPolygon(corners, where);
    }
  };
  char header[84] = {};
  in.read(header, sizeof(header));
  const std::streamsize got = in.gcount();
  uint32_t count = 0;
  if (got == 84) {
    count = static_cast<uint32_t>(static_cast<unsigned char>(header[80])) |
            static_cast<uint32_t>(static_cast<unsigned char>(header[81])) << 8 |
            static_cast<uint32_t>(static_cast<unsigned char>(header[82])) << 16 |
            static_cast<uint32_t>(static_cast<unsigned char>(header[83])) << 24;
  }
  const bool binary = got == 84 && 84 + 50 * static_cast<uintmax_t>(count) == file_size;
  std::string start(header, static_cast<size_t>(got));
  const size_t text_at = start.find_first_not_of(" \t\r\n");
  const bool ascii = !binary && text_at != std::string::npos &&
                     start.compare(text_at, 5, "solid") == 0;
  if (!binary && !ascii) {
    if (got < 84) ReadFail(path, "too short for a binary STL (84 bytes of header)");
    ReadFail(path, "the binary STL header declares " + std::to_string(count) +
                       " triangles, which need 84 + 50 x " + std::to_string(count) +
                       " bytes, but the file has " + std::to_string(file_size));
  }
  if (binary) {
    if (count > options.max_faces) {
      ReadFail(path, "declares " + std::to_string(count) + " triangles, more than " +
                         std::to_string(options.max_faces) +
                         " (--max-mesh-faces raises the limit)");
    }
    unsigned char record[50];
    for (uint32_t t = 0; t < count; ++t) {
      if (!in.read(reinterpret_cast<char*>(record), sizeof(record))) {
        ReadFail(path, "read error at triangle " + std::to_string(t));
      }
      const std::string where = "triangle " + std::to_string(t) + ": ";
      corners.clear();
      for (int c = 0; c < 3; ++c) {
        float p[3];
        for (int k = 0; k < 3; ++k) {
          uint32_t bits = 0;
          for (int b = 0; b < 4; ++b) bits |= static_cast<uint32_t>(record[12 + 12 * c + 4 * k + b]) << (8 * b);
          std::memcpy(&p[k], &bits, 4);
          if (!std::isfinite(p[k])) ReadFail(path, where + "vertex coordinate is not a finite number");
        }
        corners.push_back(corner(p[0], p[1], p[2], where));
      }
      add(where);
    }
    return mesh.Finish();
  }
  in.clear();
  in.seekg(0);
  std::string line;
  int64_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::vector<std::string> tokens = Tokens(line);
    if (tokens.empty()) continue;
    const std::string where = LineAt(number);
    if (tokens[0] == "vertex") {
      if (corners.size() >= 3) ReadFail(path, where + "a facet with more than 3 vertices");
      double p[3];
      if (tokens.size() < 4) ReadFail(path, where + "a vertex needs 3 coordinates");
      for (int k = 0; k < 3; ++k) {
        if (!ParseCoordinate(tokens[1 + k], &p[k])) {
          ReadFail(path, where + "vertex coordinate '" + tokens[1 + k] +
                             "' is not a finite number");
        }
      }
      corners.push_back(corner(static_cast<float>(p[0]), static_cast<float>(p[1]),
                               static_cast<float>(p[2]), where));
    } else if (tokens[0] == "endloop") {
      if (corners.size() != 3) {
        ReadFail(path, where + "a facet with " + std::to_string(corners.size()) +
                           " vertices (3 are needed)");
      }
      add(where);
      corners.clear();
    }
  }
  if (in.bad()) ReadFail(path, "read error");
  return mesh.Finish();
}

// PLY (ASCII, binary little and big endian): the vertex element's x, y, z
// and the face element's vertex_indices (or vertex_index) list; every other
// element and property is read past.
struct PlyProperty {
  std::string name;
  int size = 0;        // bytes of the value (of each entry of a list)
  char kind = 'i';     // 'i' signed, 'u' unsigned, 'f' floating
  bool list = false;
  int count_size = 0;  // bytes of a list's count
  char count_kind = 'u';
};

struct PlyElement {
  std::string name;
  int64_t count = 0;
  std::vector<PlyProperty> properties;
};

bool PlyType(const std::string& name, int* size, char* kind) {
  static const std::map<std::string, std::pair<int, char>> kTypes = {
      {"char", {1, 'i'}},   {"int8", {1, 'i'}},    {"uchar", {1, 'u'}},  {"uint8", {1, 'u'}},
      {"short", {2, 'i'}},  {"int16", {2, 'i'}},   {"ushort", {2, 'u'}}, {"uint16", {2, 'u'}},
      {"int", {4, 'i'}},    {"int32", {4, 'i'}},   {"uint", {4, 'u'}},   {"uint32", {4, 'u'}},
      {"float", {4, 'f'}},  {"float32", {4, 'f'}}, {"double", {8, 'f'}}, {"float64", {8, 'f'}}};
  const auto found = kTypes.find(name);
  if (found == kTypes.end()) return false;
  *size = found->second.first;
  *kind = found->second.second;
  return true;
}

double DecodeBinary(const unsigned char* p, int size, char kind, bool big_endian) {
  unsigned char b[8];
  for (int i = 0; i < size; ++i) b[i] = big_endian ? p[size - 1 - i] : p[i];
  switch (kind) {
    case 'f':
      if (size == 4) {
        float f;
        std::memcpy(&f, b, 4);
        return f;
      } else {
        double d;
        std::memcpy(&d, b, 8);
        return d;
      }
    case 'u': {
      uint64_t v = 0;
      for (int i = size - 1; i >= 0; --i) v = (v << 8) | b[i];
      return static_cast<double>(v);
    }
    default: {
      uint64_t v = 0;
      for (int i = size - 1; i >= 0; --i) v = (v << 8) | b[i];
      if (size < 8 && (v >> (8 * size - 1)) & 1) v |= ~uint64_t{0} << (8 * size);
      return static_cast<double>(static_cast<int64_t>(v));
    }
  }
}

TriangleMesh ReadPly(const std::string& path, std::istream& in, uintmax_t file_size,
                     const MeshReadOptions& options) {
  MeshBuilder mesh{path, options, {}, {}, 0};
  std::string line;
  int64_t number = 0;
  if (!std::getline(in, line) || Tokens(line) != std::vector<std::string>{"ply"}) {
    ReadFail(path, "not a PLY file (the first line is not 'ply')");
  }
  ++number;
  std::string format;
  std::vector<PlyElement> elements;
  bool ended = false;
  while (std::getline(in, line)) {
    ++number;
    const std::vector<std::string> tokens = Tokens(line);
    const std::string where = "header " + LineAt(number);
    if (tokens.empty()) continue;
    const std::string& key = tokens[0];
    if (key == "end_header") {
      ended = true;
      break;
    }
    if (key == "comment" || key == "obj_info") continue;
    if (key == "format" && tokens.size() == 3 &&
        (tokens[1] == "ascii" || tokens[1] == "binary_little_endian" ||
         tokens[1] == "binary_big_endian")) {
      format = tokens[1];
    } else if (key == "element" && tokens.size() == 3) {
      PlyElement element;
      element.name = tokens[1];
      if (!ParseInteger(tokens[2], &element.count) || element.count < 0) {
        ReadFail(path, where + "element " + tokens[1] + ": '" + tokens[2] +
                           "' is not a count");
      }
      elements.push_back(element);
    } else if (key == "property" && !elements.empty() &&
               ((tokens.size() == 3 && tokens[1] != "list") ||
                (tokens.size() == 5 && tokens[1] == "list"))) {
      PlyProperty property;
      property.name = tokens.back();
      property.list = tokens[1] == "list";
      const bool typed =
          property.list
              ? PlyType(tokens[2], &property.count_size, &property.count_kind) &&
                    property.count_kind != 'f' && PlyType(tokens[3], &property.size, &property.kind)
              : PlyType(tokens[1], &property.size, &property.kind);
      if (!typed) ReadFail(path, where + "unknown property type in '" + line + "'");
      elements.back().properties.push_back(property);
    } else {
      std::string shown = line.substr(0, 60);
      for (char& c : shown) {
        if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
      }
      ReadFail(path, where + "not a PLY header line ('" + shown + "')");
    }
  }
  if (!ended) ReadFail(path, "the header has no end_header line");
  if (format.empty()) ReadFail(path, "the header has no format line");
  const bool ascii = format == "ascii";
  const bool big_endian = format == "binary_big_endian";
  const std::streamoff body_start = in.tellg();
  const double body_bytes = static_cast<double>(file_size) - static_cast<double>(body_start);
  double needed = 0;
  for (const PlyElement& element : elements) {
    double item = 0;
    for (const PlyProperty& property : element.properties) {
      item += ascii ? 2 : (property.list ? property.count_size : property.size);
    }
    needed += item * static_cast<double>(element.count);
    if (element.name == "vertex" && element.count > options.max_vertices) {
      ReadFail(path, "the header declares " + std::to_string(element.count) +
                         " vertices, more than " + std::to_string(options.max_vertices) +
                         " (--max-mesh-vertices raises the limit)");
    }
    if (element.name == "face" && element.count > options.max_faces) {
      ReadFail(path, "the header declares " + std::to_string(element.count) +
                         " faces, more than " + std::to_string(options.max_faces) +
                         " (--max-mesh-faces raises the limit)");
    }
  }
  if (needed > body_bytes) {
    std::string counts;
    for (const PlyElement& element : elements) {
      counts += (counts.empty() ? "" : ", ") + std::to_string(element.count) + " " + element.name;
    }
    ReadFail(path, "the header declares " + counts + ", which need at least " +
                       std::to_string(static_cast<int64_t>(needed)) + " bytes, but only " +
                       std::to_string(static_cast<int64_t>(body_bytes)) +
                       " follow the header");
  }
  int64_t remaining = static_cast<int64_t>(body_bytes);
  std::vector<int64_t> indices;
  std::vector<double> values;
  for (const PlyElement& element : elements) {
    const bool is_vertex = element.name == "vertex";
    const bool is_face = element.name == "face";
    int xyz[3] = {-1, -1, -1};
    int face_list = -1;
    for (size_t p = 0; p < element.properties.size(); ++p) {
      const PlyProperty& property = element.properties[p];
      if (is_vertex && !property.list) {
        if (property.name == "x") xyz[0] = static_cast<int>(p);
        if (property.name == "y") xyz[1] = static_cast<int>(p);
        if (property.name == "z") xyz[2] = static_cast<int>(p);
      }
      if (is_face && property.list &&
          (property.name == "vertex_indices" || property.name == "vertex_index")) {
        face_list = static_cast<int>(p);
      }
    }
    if (is_vertex && (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0)) {
      ReadFail(path, "the vertex element has no x, y and z properties");
    }
    if (is_face && face_list < 0) {
      ReadFail(path, "the face element has no vertex_indices list");
    }
    for (int64_t item = 0; item < element.count; ++item) {
      std::string at = element.name + " " + std::to_string(item) + ": ";
      double point[3] = {0, 0, 0};
      indices.clear();
      std::vector<std::string> tokens;
      size_t next_token = 0;
      if (ascii) {
        do {
          if (!std::getline(in, line)) {
            ReadFail(path, "the file ends after " + std::to_string(item) + " of the " +
                               std::to_string(element.count) + " " + element.name +
                               " elements its header declares");
          }
          ++number;
          tokens = Tokens(line);
        } while (tokens.empty());
        at = LineAt(number) + at;
      }
      // The next value of the item.
      const auto value = [&](int size, char kind) -> double {
        if (ascii) {
          if (next_token >= tokens.size()) ReadFail(path, at + "too few values on the line");
          const std::string& token = tokens[next_token++];
          errno = 0;
          char* end = nullptr;
          const double v = std::strtod(token.c_str(), &end);
          if (end != token.c_str() + token.size()) {
            ReadFail(path, at + "'" + token + "' is not a number");
          }
          return v;
        }
        unsigned char bytes[8];
        remaining -= size;
        if (remaining < 0 || !in.read(reinterpret_cast<char*>(bytes), size)) {
          ReadFail(path, at + "the file ends inside the element");
        }
        return DecodeBinary(bytes, size, kind, big_endian);
      };
      for (size_t p = 0; p < element.properties.size(); ++p) {
        const PlyProperty& property = element.properties[p];
        if (!property.list) {
          const double v = value(property.size, property.kind);
          for (int k = 0; k < 3; ++k) {
            if (static_cast<int>(p) == xyz[k]) point[k] = v;
          }
          continue;
        }
        const double count = value(property.count_size, property.count_kind);
        const double most = ascii ? static_cast<double>(tokens.size() - next_token)
                                  : static_cast<double>(remaining) / property.size;
        if (!(count >= 0) || count > most) {
          // (a count past int64's range or NaN is printed as a real: the
          // conversion would be undefined; found by fuzzing)
          std::ostringstream shown;
          if (std::abs(count) < 9e18) {
            shown << static_cast<int64_t>(count);
          } else {
            shown << count;
          }
          ReadFail(path, at + "a list of " + shown.str() + " entries, more than the file holds");
        }
        const bool keep = static_cast<int>(p) == face_list;
        for (int64_t k = 0; k < static_cast<int64_t>(count); ++k) {
          const double v = value(property.size, property.kind);
          if (keep) {
            if (!(v == std::floor(v)) || std::abs(v) > 2147483647.0) {
              ReadFail(path, at + "a vertex index that is not an integer");
            }
            indices.push_back(static_cast<int64_t>(v));
          }
        }
      }
      if (is_vertex) {
        for (int k = 0; k < 3; ++k) {
          if (!std::isfinite(point[k]) || std::abs(point[k]) > std::numeric_limits<float>::max()) {
            ReadFail(path, at + "vertex coordinate is not a finite number");
          }
          point[k] = static_cast<double>(static_cast<float>(point[k]));
        }
        mesh.AddVertex(point[0], point[1], point[2], at);
      }
      if (is_face) mesh.AddPolygon(indices, at);
    }
  }
  if (in.bad()) ReadFail(path, "read error");
  return mesh.Finish();
}

}  // namespace

bool MeshReadOptions::Check(std::string* why) const {
  if (max_vertices < 3 || max_faces < 1) {
    if (why) {
      *why = "max_vertices must be >= 3 and max_faces >= 1, got " +
             std::to_string(max_vertices) + " and " + std::to_string(max_faces);
    }
    return false;
  }
  if (max_file_bytes < 1) {
    if (why) *why = "max_file_bytes must be >= 1, got " + std::to_string(max_file_bytes);
    return false;
  }
  return true;
}

TriangleMesh ReadMesh(const std::string& path, const MeshReadOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(path + ": mesh read options: " + why);
  const std::string ext = LowerExtension(path);
  if (!IsSupportedExtension(ext) && !IsGltfExtension(ext)) {
    throw std::invalid_argument(
        path + ": unknown mesh format '" + ext +
        "' (supported: .obj, .off, .ply, .stl, .gltf, .glb)");
  }
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (!std::filesystem::exists(status)) throw std::invalid_argument(path + ": no such file");
  if (!std::filesystem::is_regular_file(status)) {
    throw std::invalid_argument(path + (std::filesystem::is_directory(status)
                                            ? ": a folder, not a mesh file"
                                            : ": not a regular file"));
  }
  const uintmax_t size = std::filesystem::file_size(path, error);
  if (error) throw std::invalid_argument(path + ": cannot read the file's size");
  if (size == 0) throw std::invalid_argument(path + ": an empty file, not a mesh");
  if (IsGltfExtension(ext)) return internal::ReadGltfMesh(path, size, options);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot open the file");
  if (ext == ".obj") return ReadObj(path, in, options);
  if (ext == ".off") return ReadOff(path, in, size, options);
  if (ext == ".stl") return ReadStl(path, in, size, options);
  return ReadPly(path, in, size, options);
}

}  // namespace poseinit

// Copyright poseinit authors.
//
// Reading and writing goes through OpenMesh's readers and writers (its
// IOManager), but not through its halfedge mesh: an importer and an exporter
// over plain arrays stand in for OpenMesh's ImporterT and ExporterT. So the
// vertices come out in the order of the file, and faces that OpenMesh's
// halfedge structure refuses ("complex edge": a third face on an edge, or an
// edge used twice in one direction) are kept as they are, for AnalyzeMesh to
// report rather than duplicated or dropped. OpenMesh's readers and writers
// carry coordinates in single precision (about 7 significant digits).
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
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "poseinit/core/file_write.h"

namespace poseinit {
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

// Collects what an OpenMesh reader delivers into arrays. Polygons are
// triangulated as fans from their first vertex (as OpenMesh's TriMesh does).
// Faces with a vertex index out of range are not added and counted.
class ArrayImporter : public OpenMesh::IO::BaseImporter {
 public:
  std::vector<Vec3d> points;
  std::vector<std::array<int, 3>> triangles;
  /// Faces the file gave that could not be used, with the first reason.
  int num_bad_faces = 0;
  std::string first_bad_face;
  int num_polygons = 0;

  VertexHandle add_vertex(const Vec3f& point) override {
    return add_vertex(Vec3d(point[0], point[1], point[2]));
  }
  VertexHandle add_vertex(const Vec3d& point) override {
    points.push_back(point);
    return VertexHandle(static_cast<int>(points.size()) - 1);
  }
  VertexHandle add_vertex() override { return add_vertex(Vec3d(0, 0, 0)); }
  HalfedgeHandle add_edge(VertexHandle, VertexHandle) override {
    return HalfedgeHandle();
  }
  FaceHandle add_face(const VHandles& indices) override {
    ++num_polygons;
    for (const VertexHandle& vh : indices) {
      if (vh.idx() < 0 || vh.idx() >= static_cast<int>(points.size())) {
        Bad("face " + std::to_string(num_polygons - 1) + " refers to vertex " +
            std::to_string(vh.idx()) + " of " + std::to_string(points.size()));
        return FaceHandle();
      }
    }
    if (indices.size() < 3) {
      Bad("face " + std::to_string(num_polygons - 1) + " has " +
          std::to_string(indices.size()) + " vertices");
      return FaceHandle();
    }
    const int first = static_cast<int>(triangles.size());
    for (size_t i = 1; i + 1 < indices.size(); ++i) {
      triangles.push_back(
          {indices[0].idx(), indices[i].idx(), indices[i + 1].idx()});
    }
    return FaceHandle(first);
  }
  FaceHandle add_face(HalfedgeHandle) override { return FaceHandle(); }
  void add_face_texcoords(FaceHandle, VertexHandle,
                          const std::vector<Vec2f>&) override {}
  void add_face_texcoords(FaceHandle, VertexHandle,
                          const std::vector<Vec3f>&) override {}
  void set_face_texindex(FaceHandle, int) override {}
  void set_point(VertexHandle vh, const Vec3f& point) override {
    if (vh.idx() >= 0 && vh.idx() < static_cast<int>(points.size())) {
      points[vh.idx()] = Vec3d(point[0], point[1], point[2]);
    }
  }
  void set_halfedge(VertexHandle, HalfedgeHandle) override {}
  void set_normal(VertexHandle, const Vec3f&) override {}
  void set_normal(VertexHandle, const Vec3d&) override {}
  void set_color(VertexHandle, const Vec3uc&) override {}
  void set_color(VertexHandle, const Vec4uc&) override {}
  void set_color(VertexHandle, const Vec3f&) override {}
  void set_color(VertexHandle, const Vec4f&) override {}
  void set_texcoord(VertexHandle, const Vec2f&) override {}
  void set_status(VertexHandle, const StatusInfo&) override {}
  void set_next(HalfedgeHandle, HalfedgeHandle) override {}
  void set_face(HalfedgeHandle, FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(HalfedgeHandle, const Vec2f&) override {}
  void set_texcoord(VertexHandle, const Vec3f&) override {}
  void set_texcoord(HalfedgeHandle, const Vec3f&) override {}
  void set_status(HalfedgeHandle, const StatusInfo&) override {}
  void set_color(EdgeHandle, const Vec3uc&) override {}
  void set_color(EdgeHandle, const Vec4uc&) override {}
  void set_color(EdgeHandle, const Vec3f&) override {}
  void set_color(EdgeHandle, const Vec4f&) override {}
  void set_status(EdgeHandle, const StatusInfo&) override {}
  void set_normal(FaceHandle, const Vec3f&) override {}
  void set_normal(FaceHandle, const Vec3d&) override {}
  void set_color(FaceHandle, const Vec3uc&) override {}
  void set_color(FaceHandle, const Vec4uc&) override {}
  void set_color(FaceHandle, const Vec3f&) override {}
  void set_color(FaceHandle, const Vec4f&) override {}
  void set_status(FaceHandle, const StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}
  bool is_triangle_mesh() const override { return false; }
  void reserve(unsigned int num_vertices, unsigned int,
               unsigned int num_faces) override {
    // Headers may lie; cap what a corrupt count can make us allocate.
    points.reserve(std::min(num_vertices, 1u << 24));
    triangles.reserve(std::min(num_faces, 1u << 24));
  }
  size_t n_vertices() const override { return points.size(); }
  size_t n_faces() const override { return triangles.size(); }
  size_t n_edges() const override { return 0; }

 private:
  void Bad(const std::string& why) {
    if (num_bad_faces++ == 0) first_bad_face = why;
  }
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

TriangleMesh ReadMesh(const std::string& path) {
  const std::string ext = LowerExtension(path);
  if (!IsSupportedExtension(ext)) {
    throw std::invalid_argument(
        path + ": unknown mesh format '" + ext +
        "' (supported: .obj, .off, .ply, .stl)");
  }
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw std::invalid_argument(
        path + (std::filesystem::exists(path, error) ? ": not a regular file"
                                                     : ": no such file"));
  }
  if (!std::ifstream(path, std::ios::binary)) {
    throw std::invalid_argument(path + ": cannot open the file");
  }

  ArrayImporter importer;
  bool ok = false;
  {
    QuietOpenMesh quiet;
    OpenMesh::IO::Options options;  // positions and faces only
    importer.prepare();
    ok = OpenMesh::IO::IOManager().read(path, importer, options);
    importer.finish();
  }
  if (!ok) {
    throw std::invalid_argument(path + ": not a readable " + ext.substr(1) +
                                " mesh (the file does not parse)");
  }
  if (importer.num_bad_faces > 0) {
    throw std::invalid_argument(
        path + ": malformed: " + importer.first_bad_face +
        (importer.num_bad_faces > 1
             ? " (and " + std::to_string(importer.num_bad_faces - 1) +
                   " more bad faces)"
             : ""));
  }
  if (importer.triangles.empty()) {
    throw std::invalid_argument(
        path + ": no faces (" + std::to_string(importer.points.size()) +
        " vertices); a triangle mesh is needed, or the file does not parse");
  }
  TriangleMesh mesh;
  mesh.vertices.resize(static_cast<Eigen::Index>(importer.points.size()), 3);
  for (size_t i = 0; i < importer.points.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const double value = importer.points[i][k];
      if (!std::isfinite(value)) {
        throw std::invalid_argument(path + ": vertex " + std::to_string(i) +
                                    " has a non-finite coordinate");
      }
      mesh.vertices(static_cast<Eigen::Index>(i), k) = value;
    }
  }
  mesh.faces.resize(static_cast<Eigen::Index>(importer.triangles.size()), 3);
  for (size_t f = 0; f < importer.triangles.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      mesh.faces(static_cast<Eigen::Index>(f), k) = importer.triangles[f][k];
    }
  }
  return mesh;
}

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

}  // namespace poseinit

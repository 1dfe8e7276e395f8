// Copyright poseinit authors. Topology-keeping decimation and subdivision.
#include "poseinit/pipeline/mesh_decimate.h"

// OpenMesh's property arrays value-initialise a Vec3d that GCC 12 takes for
// uninitialised (-Wmaybe-uninitialized, a false positive).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModAspectRatioT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/LoopT.hh>
#pragma GCC diagnostic pop

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace poseinit {
namespace {

struct DoubleTraits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
};
using HalfedgeMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

constexpr int kMaxSubdivisionRounds = 6;

std::string Number(double value) {
  std::string text = std::to_string(value);
  while (text.size() > 1 && text.back() == '0') text.pop_back();
  if (!text.empty() && text.back() == '.') text.pop_back();
  return text;
}

HalfedgeMesh ToHalfedgeMesh(const TriangleMesh& mesh, const std::string& caller) {
  HalfedgeMesh result;
  std::vector<HalfedgeMesh::VertexHandle> handles(mesh.NumVertices());
  for (int v = 0; v < mesh.NumVertices(); ++v) {
    handles[v] = result.add_vertex(
        HalfedgeMesh::Point(mesh.vertices(v, 0), mesh.vertices(v, 1), mesh.vertices(v, 2)));
  }
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    std::array<HalfedgeMesh::VertexHandle, 3> corners;
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.faces(f, k);
      if (v < 0 || v >= mesh.NumVertices()) {
        throw std::invalid_argument(caller + ": face " + std::to_string(f) +
                                    " refers to vertex " + std::to_string(v) + " of " +
                                    std::to_string(mesh.NumVertices()));
      }
      corners[k] = handles[v];
    }
    // OpenMesh reports a refused face on std::cerr; the check above and the
    // caller's preconditions keep that from happening.
    if (!result.add_face(corners[0], corners[1], corners[2]).is_valid()) {
      throw std::invalid_argument(caller + ": face " + std::to_string(f) +
                                  " makes the mesh non-manifold");
    }
  }
  return result;
}

TriangleMesh FromHalfedgeMesh(const HalfedgeMesh& mesh) {
  TriangleMesh result;
  result.vertices.resize(static_cast<int>(mesh.n_vertices()), 3);
  for (const auto v : mesh.vertices()) {
    const HalfedgeMesh::Point& p = mesh.point(v);
    result.vertices.row(v.idx()) << p[0], p[1], p[2];
  }
  result.faces.resize(static_cast<int>(mesh.n_faces()), 3);
  for (const auto f : mesh.faces()) {
    int k = 0;
    for (const auto v : mesh.fv_range(f)) result.faces(f.idx(), k++) = v.idx();
  }
  return result;
}

}  // namespace

bool DecimateOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why) *why = "decimation: " + message;
    return false;
  };
  if (target_vertices < 4) {
    return fail("target_vertices must be at least 4, got " + std::to_string(target_vertices));
  }
  if (!std::isfinite(max_normal_deviation_degrees) || max_normal_deviation_degrees <= 0 ||
      max_normal_deviation_degrees > 180) {
    return fail("max_normal_deviation_degrees must be in (0, 180], got " +
                Number(max_normal_deviation_degrees));
  }
  if (!std::isfinite(max_aspect_ratio) || (max_aspect_ratio != 0 && max_aspect_ratio < 1)) {
    return fail("max_aspect_ratio must be 0 (no bound) or at least 1, got " +
                Number(max_aspect_ratio));
  }
  return true;
}

TriangleMesh DecimateMesh(const TriangleMesh& mesh, const DecimateOptions& options,
                          std::vector<int>* kept) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("DecimateMesh: " + why);
  if (mesh.NumVertices() <= options.target_vertices) {
    if (kept) {
      kept->resize(mesh.NumVertices());
      for (int v = 0; v < mesh.NumVertices(); ++v) (*kept)[v] = v;
    }
    return mesh;
  }
  HalfedgeMesh halfedge = ToHalfedgeMesh(mesh, "DecimateMesh");
  // Each vertex's input index, which garbage collection carries along.
  OpenMesh::VPropHandleT<int> input_index;
  halfedge.add_property(input_index);
  for (const auto v : halfedge.vertices()) halfedge.property(input_index, v) = v.idx();
  halfedge.request_face_normals();
  halfedge.update_face_normals();

  using Decimater = OpenMesh::Decimater::DecimaterT<HalfedgeMesh>;
  Decimater decimater(halfedge);
  // The quadric ranks the collapses; the other modules only refuse some.
  OpenMesh::Decimater::ModQuadricT<HalfedgeMesh>::Handle quadric;
  decimater.add(quadric);
  decimater.module(quadric).unset_max_err();
  OpenMesh::Decimater::ModNormalFlippingT<HalfedgeMesh>::Handle normal_flipping;
  decimater.add(normal_flipping);
  decimater.module(normal_flipping).set_max_normal_deviation(options.max_normal_deviation_degrees);
  OpenMesh::Decimater::ModAspectRatioT<HalfedgeMesh>::Handle aspect;
  if (options.max_aspect_ratio > 0) {
    decimater.add(aspect);
    decimater.module(aspect).set_aspect_ratio(static_cast<float>(options.max_aspect_ratio));
    decimater.module(aspect).set_binary(true);
  }
  if (!decimater.initialize()) {
    throw std::logic_error("DecimateMesh: internal error: the decimater did not initialise");
  }
  decimater.decimate_to(static_cast<size_t>(options.target_vertices));
  halfedge.garbage_collection();
  if (kept) {
    kept->resize(halfedge.n_vertices());
    for (const auto v : halfedge.vertices()) (*kept)[v.idx()] = halfedge.property(input_index, v);
  }
  return FromHalfedgeMesh(halfedge);
}

std::string SubdivisionSchemeName(SubdivisionScheme scheme) {
  return scheme == SubdivisionScheme::kLoop ? "loop" : "midpoint";
}

TriangleMesh SubdivideMesh(const TriangleMesh& mesh, int min_vertices, SubdivisionScheme scheme) {
  int rounds = 0;
  // A closed triangle mesh has E = 3 F / 2 edges: one new vertex each.
  for (long long v = mesh.NumVertices(), f = mesh.NumFaces();
       v > 0 && v < min_vertices && rounds < kMaxSubdivisionRounds; ++rounds) {
    v += 3 * f / 2;
    f *= 4;
  }
  if (rounds == 0) return mesh;

  if (scheme == SubdivisionScheme::kLoop) {
    HalfedgeMesh halfedge = ToHalfedgeMesh(mesh, "SubdivideMesh");
    OpenMesh::Subdivider::Uniform::LoopT<HalfedgeMesh> loop;
    loop.attach(halfedge);
    loop(static_cast<size_t>(rounds));
    loop.detach();
    halfedge.garbage_collection();
    return FromHalfedgeMesh(halfedge);
  }

  // Midpoint split, written out: vertices keep their indices, the midpoint
  // of each edge is appended in the order of its first face.
  std::vector<Eigen::Vector3d> points(mesh.NumVertices());
  for (int v = 0; v < mesh.NumVertices(); ++v) points[v] = mesh.vertices.row(v).transpose();
  std::vector<std::array<int, 3>> faces(mesh.NumFaces());
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.faces(f, k);
      if (v < 0 || v >= mesh.NumVertices()) {
        throw std::invalid_argument("SubdivideMesh: face " + std::to_string(f) +
                                    " refers to vertex " + std::to_string(v) + " of " +
                                    std::to_string(mesh.NumVertices()));
      }
      faces[f][k] = v;
    }
  }
  for (int round = 0; round < rounds; ++round) {
    std::map<std::pair<int, int>, int> midpoint;
    auto middle = [&](int a, int b) {
      const std::pair<int, int> key(std::min(a, b), std::max(a, b));
      const auto found = midpoint.find(key);
      if (found != midpoint.end()) return found->second;
      points.push_back(0.5 * (points[a] + points[b]));
      return midpoint[key] = static_cast<int>(points.size()) - 1;
    };
    std::vector<std::array<int, 3>> finer;
    finer.reserve(4 * faces.size());
    for (const auto& f : faces) {
      const int ab = middle(f[0], f[1]), bc = middle(f[1], f[2]), ca = middle(f[2], f[0]);
      finer.push_back({f[0], ab, ca});
      finer.push_back({f[1], bc, ab});
      finer.push_back({f[2], ca, bc});
      finer.push_back({ab, bc, ca});
    }
    faces = std::move(finer);
  }
  TriangleMesh result;
  result.vertices.resize(static_cast<int>(points.size()), 3);
  for (size_t v = 0; v < points.size(); ++v) {
    result.vertices.row(static_cast<int>(v)) = points[v].transpose();
  }
  result.faces.resize(static_cast<int>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f) {
    result.faces.row(static_cast<int>(f)) << faces[f][0], faces[f][1], faces[f][2];
  }
  return result;
}

}  // namespace poseinit

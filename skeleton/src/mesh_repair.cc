// Copyright poseinit authors. Mesh repair for the skeleton; the second
// translation unit that includes CGAL (Polygon_mesh_processing, alpha wrap).
#include "poseinit/skeleton/mesh_repair.h"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Polygon_mesh_processing/fair.h>
#include <CGAL/Polygon_mesh_processing/refine.h>
#include <CGAL/alpha_wrap_3.h>
#include <CGAL/boost/graph/Euler_operations.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace poseinit {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Polygon = std::array<std::size_t, 3>;
using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
using Inside = CGAL::Side_of_triangle_mesh<Mesh, Kernel>;
namespace PMP = CGAL::Polygon_mesh_processing;

std::string Plural(long long count, const std::string& one, const std::string& many) {
  return std::to_string(count) + " " + (count == 1 ? one : many);
}

std::string Fixed(double value, int digits) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", digits, value);
  return text;
}

int Find(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

void Join(std::vector<int>& parent, int a, int b) {
  a = Find(parent, a);
  b = Find(parent, b);
  if (a != b) parent[std::max(a, b)] = std::min(a, b);
}

// One connected part of the cleaned soup, as a CGAL mesh.
struct Part {
  Mesh mesh;
  bool closed = false;
  double area = 0;
  double volume = 0;
  bool dropped = false;
  std::unique_ptr<Tree> tree;  // built on demand
};

Tree& TreeOf(Part& part) {
  if (!part.tree) {
    part.tree = std::make_unique<Tree>(faces(part.mesh).first, faces(part.mesh).second,
                                       part.mesh);
    part.tree->accelerate_distance_queries();
  }
  return *part.tree;
}

// The mesh as Eigen arrays, vertices in the mesh's order.
void ToEigen(const Mesh& mesh, SkeletonMeshVertices* vertices, SkeletonMeshFaces* faces_out) {
  std::vector<int> id(mesh.number_of_vertices() + mesh.number_of_removed_vertices(), -1);
  vertices->resize(static_cast<Eigen::Index>(mesh.number_of_vertices()), 3);
  int next = 0;
  for (const auto v : mesh.vertices()) {
    const Point& p = mesh.point(v);
    vertices->row(next) << p.x(), p.y(), p.z();
    id[v.idx()] = next++;
  }
  faces_out->resize(static_cast<Eigen::Index>(mesh.number_of_faces()), 3);
  int row = 0;
  for (const auto f : mesh.faces()) {
    int c = 0;
    for (const auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      if (c < 3) (*faces_out)(row, c) = id[v.idx()];
      ++c;
    }
    ++row;
  }
}

// Appends the mesh's triangles to a soup.
void AppendSoup(const Mesh& mesh, std::vector<Point>* points, std::vector<Polygon>* polygons) {
  std::vector<std::size_t> id(mesh.number_of_vertices() + mesh.number_of_removed_vertices());
  for (const auto v : mesh.vertices()) {
    id[v.idx()] = points->size();
    points->push_back(mesh.point(v));
  }
  for (const auto f : mesh.faces()) {
    Polygon p;
    int c = 0;
    for (const auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      if (c < 3) p[c] = id[v.idx()];
      ++c;
    }
    if (c == 3) polygons->push_back(p);
  }
}

// The mesh in a canonical order: vertices sorted by coordinates, each face
// starting at its least vertex, faces sorted. Corefinement orders its output
// by addresses; this makes the output bytes the same on every run.
void Canonicalise(SkeletonMeshVertices* vertices, SkeletonMeshFaces* faces) {
  const int n = static_cast<int>(vertices->rows());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    for (int c = 0; c < 3; ++c) {
      if ((*vertices)(a, c) != (*vertices)(b, c)) return (*vertices)(a, c) < (*vertices)(b, c);
    }
    return false;
  });
  std::vector<int> rank(n);
  SkeletonMeshVertices sorted(n, 3);
  for (int i = 0; i < n; ++i) {
    rank[order[i]] = i;
    sorted.row(i) = vertices->row(order[i]);
  }
  std::vector<std::array<int, 3>> list(static_cast<size_t>(faces->rows()));
  for (Eigen::Index f = 0; f < faces->rows(); ++f) {
    std::array<int, 3> face{rank[(*faces)(f, 0)], rank[(*faces)(f, 1)], rank[(*faces)(f, 2)]};
    std::rotate(face.begin(), std::min_element(face.begin(), face.end()), face.end());
    list[f] = face;
  }
  std::sort(list.begin(), list.end());
  *vertices = std::move(sorted);
  for (size_t f = 0; f < list.size(); ++f) {
    faces->row(static_cast<Eigen::Index>(f)) << list[f][0], list[f][1], list[f][2];
  }
}

// Holes with up to this many edges are triangulated by the exhaustive search
// over the boundary's triangles (cubic in the length: 0.14 s at 200 edges);
// longer ones by a fan from their centroid. Both are refined and faired.
// CGAL's faster search, restricted to the 3D Delaunay triangulation of the
// boundary, is not used: that triangulation reports each edge from its cell
// of least address (TDS_3's edge iterator), so its patch depends on what
// the process allocated before (the mannequin's rest pose filled one hole
// with 191 or 192 vertices).
constexpr int kMaxExhaustiveHole = 200;

// Fills the hole of border halfedge `h` (a boundary cycle of `mesh`);
// returns the number of faces added (0 when CGAL found no triangulation).
int FillHole(Mesh& mesh, Mesh::Halfedge_index h) {
  std::vector<Mesh::Vertex_index> loop;
  for (const auto g : CGAL::halfedges_around_face(h, mesh)) loop.push_back(mesh.target(g));
  std::vector<Mesh::Face_index> patch_faces;
  std::vector<Mesh::Vertex_index> patch_vertices;
  if (static_cast<int>(loop.size()) <= kMaxExhaustiveHole) {
    PMP::triangulate_refine_and_fair_hole(
        mesh, h, std::back_inserter(patch_faces), std::back_inserter(patch_vertices),
        CGAL::parameters::use_delaunay_triangulation(false));
    return static_cast<int>(patch_faces.size());
  }
  double x = 0, y = 0, z = 0;
  for (const auto v : loop) {
    x += mesh.point(v).x();
    y += mesh.point(v).y();
    z += mesh.point(v).z();
  }
  const double count = static_cast<double>(loop.size());
  CGAL::Euler::fill_hole(h, mesh);
  const auto centre = mesh.target(CGAL::Euler::add_center_vertex(h, mesh));
  mesh.point(centre) = Point(x / count, y / count, z / count);
  for (const auto f : CGAL::faces_around_target(mesh.halfedge(centre), mesh)) {
    patch_faces.push_back(f);
  }
  std::vector<Mesh::Face_index> refined_faces;
  patch_vertices.push_back(centre);
  PMP::refine(mesh, patch_faces, std::back_inserter(refined_faces),
              std::back_inserter(patch_vertices));
  PMP::fair(mesh, patch_vertices);
  return static_cast<int>(patch_faces.size() + refined_faces.size());
}

// A CGAL mesh of an Eigen triangle mesh (a manifold one), in its order.
Mesh MeshOf(const SkeletonMeshVertices& vertices, const SkeletonMeshFaces& faces) {
  Mesh mesh;
  mesh.reserve(static_cast<Mesh::size_type>(vertices.rows()),
               static_cast<Mesh::size_type>(3 * faces.rows() / 2),
               static_cast<Mesh::size_type>(faces.rows()));
  for (Eigen::Index i = 0; i < vertices.rows(); ++i) {
    mesh.add_vertex(Point(vertices(i, 0), vertices(i, 1), vertices(i, 2)));
  }
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    mesh.add_face(Mesh::Vertex_index(static_cast<Mesh::size_type>(faces(f, 0))),
                  Mesh::Vertex_index(static_cast<Mesh::size_type>(faces(f, 1))),
                  Mesh::Vertex_index(static_cast<Mesh::size_type>(faces(f, 2))));
  }
  return mesh;
}

// The mesh in the canonical order of Canonicalise.
Mesh CanonicalMesh(const Mesh& mesh) {
  SkeletonMeshVertices vertices;
  SkeletonMeshFaces faces;
  ToEigen(mesh, &vertices, &faces);
  Canonicalise(&vertices, &faces);
  return MeshOf(vertices, faces);
}

// A union's result in the canonical order, without the shells that bound a
// cavity (the voids left between parts that overlap, oriented inward:
// negative volume; filling them leaves the outer surface as it is);
// `*shells` is the number of shells kept.
// Corefinement writes its output in the order of memory addresses; what the
// next union computes from it must not depend on that order.
Mesh CanonicalUnion(const Mesh& mesh, int* cavities_dropped, int* shells) {
  SkeletonMeshVertices vertices;
  SkeletonMeshFaces faces;
  ToEigen(mesh, &vertices, &faces);
  Canonicalise(&vertices, &faces);
  const int n = static_cast<int>(vertices.rows());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    Join(parent, faces(f, 0), faces(f, 1));
    Join(parent, faces(f, 0), faces(f, 2));
  }
  std::map<int, double> volume;  // by the shell's least vertex
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const Eigen::Vector3d a = vertices.row(faces(f, 0)).transpose();
    const Eigen::Vector3d b = vertices.row(faces(f, 1)).transpose();
    const Eigen::Vector3d c = vertices.row(faces(f, 2)).transpose();
    volume[Find(parent, faces(f, 0))] += a.dot(b.cross(c)) / 6.0;
  }
  int cavities = 0;
  for (const auto& [root, shell_volume] : volume) cavities += shell_volume < 0;
  *shells = static_cast<int>(volume.size()) - cavities;
  if (cavities > 0 && cavities < static_cast<int>(volume.size())) {
    std::vector<int> index(n, -1);
    int kept_vertices = 0;
    for (int i = 0; i < n; ++i) {
      if (volume[Find(parent, i)] >= 0) index[i] = kept_vertices++;
    }
    SkeletonMeshVertices kept(kept_vertices, 3);
    for (int i = 0; i < n; ++i) {
      if (index[i] >= 0) kept.row(index[i]) = vertices.row(i);
    }
    std::vector<std::array<int, 3>> kept_faces;
    for (Eigen::Index f = 0; f < faces.rows(); ++f) {
      if (index[faces(f, 0)] >= 0) {
        kept_faces.push_back({index[faces(f, 0)], index[faces(f, 1)], index[faces(f, 2)]});
      }
    }
    faces.resize(static_cast<Eigen::Index>(kept_faces.size()), 3);
    for (size_t f = 0; f < kept_faces.size(); ++f) {
      faces.row(static_cast<Eigen::Index>(f)) << kept_faces[f][0], kept_faces[f][1],
          kept_faces[f][2];
    }
    vertices = std::move(kept);
    *cavities_dropped += cavities;
  } else {
    *shells = static_cast<int>(volume.size());
  }
  return MeshOf(vertices, faces);
}

// Area and enclosed volume (divergence theorem) of an Eigen mesh.
std::pair<double, double> AreaAndVolume(const SkeletonMeshVertices& vertices,
                                        const SkeletonMeshFaces& faces) {
  double area = 0, volume = 0;
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const Eigen::Vector3d a = vertices.row(faces(f, 0)).transpose();
    const Eigen::Vector3d b = vertices.row(faces(f, 1)).transpose();
    const Eigen::Vector3d c = vertices.row(faces(f, 2)).transpose();
    area += 0.5 * (b - a).cross(c - a).norm();
    volume += a.dot(b.cross(c)) / 6.0;
  }
  return {area, volume};
}

// Closed, one component: V - E + F = 2 - 2g with E = 3F / 2.
int GenusOfCounts(long long num_vertices, long long num_faces) {
  return static_cast<int>((2 - (num_vertices - num_faces / 2)) / 2);
}

int GenusOf(const SkeletonMeshVertices& vertices, const SkeletonMeshFaces& faces) {
  return GenusOfCounts(vertices.rows(), faces.rows());
}

int GenusOf(const Mesh& mesh) {
  return GenusOfCounts(static_cast<long long>(mesh.number_of_vertices()),
                       static_cast<long long>(mesh.number_of_faces()));
}

// Representative of each vertex after welding those within `tolerance`
// (the earliest vertex in reach; 0: identical coordinates only).
std::vector<int> Weld(const SkeletonMeshVertices& vertices, double tolerance) {
  const int n = static_cast<int>(vertices.rows());
  std::vector<int> rep(n);
  if (!(tolerance > 0)) {
    std::map<std::array<double, 3>, int> first;
    for (int i = 0; i < n; ++i) {
      rep[i] = first.emplace(std::array<double, 3>{vertices(i, 0), vertices(i, 1), vertices(i, 2)},
                             i)
                   .first->second;
    }
    return rep;
  }
  std::map<std::array<long long, 3>, std::vector<int>> cells;
  const double t2 = tolerance * tolerance;
  for (int i = 0; i < n; ++i) {
    std::array<long long, 3> key;
    for (int c = 0; c < 3; ++c) {
      key[c] = static_cast<long long>(std::floor(vertices(i, c) / tolerance));
    }
    int best = i;
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells.find({key[0] + dx, key[1] + dy, key[2] + dz});
          if (it == cells.end()) continue;
          for (int j : it->second) {
            if (j < best && (vertices.row(i) - vertices.row(j)).squaredNorm() <= t2) best = j;
          }
        }
      }
    }
    rep[i] = best;
    if (best == i) cells[key].push_back(i);
  }
  return rep;
}

// Fraction of the input's area whose samples are farther than `tolerance`
// outside `mesh` (a closed mesh).
double LostAreaFraction(const SkeletonMeshVertices& vertices, const SkeletonMeshFaces& faces,
                        const Mesh& mesh, double input_area, double tolerance, int samples) {
  if (!(input_area > 0)) return 0;
  Tree tree(mesh.faces().begin(), mesh.faces().end(), mesh);
  tree.accelerate_distance_queries();
  const Inside inside(tree);
  const double target = input_area / samples;
  const double t2 = tolerance * tolerance;
  double lost = 0;
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const Eigen::Vector3d a = vertices.row(faces(f, 0)).transpose();
    const Eigen::Vector3d b = vertices.row(faces(f, 1)).transpose();
    const Eigen::Vector3d c = vertices.row(faces(f, 2)).transpose();
    const double area = 0.5 * (b - a).cross(c - a).norm();
    if (!(area > 0)) continue;
    const int k = std::clamp(static_cast<int>(std::ceil(std::sqrt(area / target))), 1, 16);
    const double weight = area / (k * k);
    auto sample = [&](double u, double v) {
      const Eigen::Vector3d p = a + (u / k) * (b - a) + (v / k) * (c - a);
      const Point q(p.x(), p.y(), p.z());
      if (CGAL::to_double(tree.squared_distance(q)) <= t2) return;
      if (inside(q) != CGAL::ON_UNBOUNDED_SIDE) return;
      lost += weight;
    };
    // Centroids of the k^2 triangles of the triangle's k-subdivision.
    for (int i = 0; i < k; ++i) {
      for (int j = 0; i + j < k; ++j) {
        sample(i + 1.0 / 3, j + 1.0 / 3);
        if (i + j < k - 1) sample(i + 2.0 / 3, j + 2.0 / 3);
      }
    }
  }
  return std::min(1.0, lost / input_area);
}

// How two parts meet.
enum class Contact { kApart, kNear, kOverlap };

// kOverlap when some vertex of `a` lies inside `b` (closed), else kNear when
// one lies within `distance` of `b`'s surface, else kApart.
Contact Touches(Part& a, Part& b, double distance) {
  const CGAL::Bbox_3 box_a = PMP::bbox(a.mesh), box_b = PMP::bbox(b.mesh);
  for (int c = 0; c < 3; ++c) {
    if (box_a.min(c) > box_b.max(c) + distance || box_b.min(c) > box_a.max(c) + distance) {
      return Contact::kApart;
    }
  }
  Tree& tree = TreeOf(b);
  std::unique_ptr<Inside> inside;
  if (b.closed) inside = std::make_unique<Inside>(tree);
  const double d2 = distance * distance;
  Contact contact = Contact::kApart;
  for (const auto v : a.mesh.vertices()) {
    const Point& p = a.mesh.point(v);
    if (p.x() < box_b.xmin() - distance || p.x() > box_b.xmax() + distance ||
        p.y() < box_b.ymin() - distance || p.y() > box_b.ymax() + distance ||
        p.z() < box_b.zmin() - distance || p.z() > box_b.zmax() + distance) {
      continue;
    }
    if (inside && (*inside)(p) == CGAL::ON_BOUNDED_SIDE) return Contact::kOverlap;
    if (contact == Contact::kApart && CGAL::to_double(tree.squared_distance(p)) <= d2) {
      contact = Contact::kNear;
    }
  }
  // Two surfaces can cross with no corner of either inside the other (a
  // box through a box, an arm through a trunk): their triangles intersect.
  if (contact == Contact::kApart) {
    for (const auto f : a.mesh.faces()) {
      const auto h = a.mesh.halfedge(f);
      const Kernel::Triangle_3 triangle(a.mesh.point(a.mesh.source(h)),
                                        a.mesh.point(a.mesh.target(h)),
                                        a.mesh.point(a.mesh.target(a.mesh.next(h))));
      if (triangle.is_degenerate()) continue;
      if (tree.do_intersect(triangle)) return Contact::kOverlap;
    }
  }
  return contact;
}

}  // namespace

bool MeshRepairOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (!(weld_tolerance >= 0) || !std::isfinite(weld_tolerance)) {
    return fail("weld_tolerance must be finite and >= 0");
  }
  if (!(touch_distance > 0) || !std::isfinite(touch_distance)) {
    return fail("touch_distance must be finite and > 0");
  }
  if (!(wrap_alpha > 0) || !std::isfinite(wrap_alpha)) {
    return fail("wrap_alpha must be finite and > 0");
  }
  if (!(wrap_offset > 0) || !(wrap_offset < wrap_alpha)) {
    return fail("wrap_offset must be > 0 and below wrap_alpha");
  }
  if (!(loss_tolerance > 0) || !std::isfinite(loss_tolerance)) {
    return fail("loss_tolerance must be finite and > 0");
  }
  if (loss_samples < 100) return fail("loss_samples must be >= 100");
  return true;
}

MeshRepairResult RepairMeshForSkeleton(const SkeletonMeshVertices& vertices,
                                       const SkeletonMeshFaces& faces,
                                       const MeshRepairOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("mesh repair: options: " + why);
  const int n = static_cast<int>(vertices.rows());
  if (n == 0 || faces.rows() == 0) {
    throw std::invalid_argument("mesh repair: the mesh is empty (" + std::to_string(n) +
                                " vertices, " + std::to_string(faces.rows()) + " faces)");
  }
  for (int i = 0; i < n; ++i) {
    if (!vertices.row(i).allFinite()) {
      throw std::invalid_argument("mesh repair: vertex " + std::to_string(i) +
                                  " has a non-finite coordinate");
    }
  }
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    for (int c = 0; c < 3; ++c) {
      if (faces(f, c) < 0 || faces(f, c) >= n) {
        throw std::invalid_argument("mesh repair: face " + std::to_string(f) +
                                    " refers to vertex " + std::to_string(faces(f, c)) +
                                    " of " + std::to_string(n));
      }
    }
  }
  MeshRepairResult result;
  auto finish = [&]() {
    result.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
  };
  result.input_area = AreaAndVolume(vertices, faces).first;
  if (CheckSkeletonPreconditions(vertices, faces).Ok()) {
    result.vertices = vertices;
    result.faces = faces;
    result.volume = AreaAndVolume(vertices, faces).second;
    result.genus = GenusOf(vertices, faces);
    result.input_parts = 1;
    result.steps.push_back("nothing to repair");
    return finish();
  }
  const Eigen::Vector3d lo = vertices.colwise().minCoeff().transpose();
  const Eigen::Vector3d hi = vertices.colwise().maxCoeff().transpose();
  const double diagonal = std::max((hi - lo).norm(), 1e-300);

  // Weld, then the soup of the faces that remain distinct triangles.
  const std::vector<int> rep = Weld(vertices, options.weld_tolerance * diagonal);
  std::vector<std::size_t> soup_index(n, static_cast<std::size_t>(-1));
  std::vector<Point> points;
  std::vector<Polygon> polygons;
  std::map<std::array<int, 3>, int> seen;
  std::vector<bool> referenced(n, false);
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    for (int c = 0; c < 3; ++c) referenced[faces(f, c)] = true;
  }
  for (int i = 0; i < n; ++i) result.vertices_welded += referenced[i] && rep[i] != i;
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const int a = rep[faces(f, 0)], b = rep[faces(f, 1)], c = rep[faces(f, 2)];
    if (a == b || b == c || a == c) {
      ++result.degenerate_faces_removed;
      continue;
    }
    std::array<int, 3> key{a, b, c};
    std::sort(key.begin(), key.end());
    if (!seen.emplace(key, static_cast<int>(f)).second) {
      ++result.duplicate_faces_removed;
      continue;
    }
    Polygon polygon;
    const int corners[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) {
      const int v = corners[k];
      if (soup_index[v] == static_cast<std::size_t>(-1)) {
        soup_index[v] = points.size();
        points.emplace_back(vertices(v, 0), vertices(v, 1), vertices(v, 2));
      }
      polygon[k] = soup_index[v];
    }
    polygons.push_back(polygon);
  }
  if (result.vertices_welded > 0) {
    result.steps.push_back("welded " + Plural(result.vertices_welded, "coincident vertex",
                                              "coincident vertices"));
  }
  if (result.degenerate_faces_removed > 0) {
    result.steps.push_back("removed " + Plural(result.degenerate_faces_removed,
                                               "degenerate face", "degenerate faces"));
  }
  if (result.duplicate_faces_removed > 0) {
    result.steps.push_back("removed " + Plural(result.duplicate_faces_removed, "duplicate face",
                                               "duplicate faces"));
  }
  if (polygons.empty()) {
    result.failure = "no face is left after removing degenerate and duplicate faces";
    result.lost_area_fraction = 1;
    return finish();
  }

  // Non-manifold edges and vertices: the soup is oriented consistently,
  // with the vertices where that is impossible duplicated.
  const std::size_t before = points.size();
  PMP::orient_polygon_soup(points, polygons);
  result.nonmanifold_vertices_split = static_cast<int>(points.size() - before);
  if (result.nonmanifold_vertices_split > 0) {
    result.steps.push_back("split " + Plural(result.nonmanifold_vertices_split,
                                             "non-manifold vertex", "non-manifold vertices"));
  }

  // Connected parts, in the order of their first face.
  std::vector<int> parent(points.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (const Polygon& p : polygons) {
    Join(parent, static_cast<int>(p[0]), static_cast<int>(p[1]));
    Join(parent, static_cast<int>(p[0]), static_cast<int>(p[2]));
  }
  std::map<int, int> part_of_root;
  std::vector<std::vector<Polygon>> part_polygons;
  for (const Polygon& p : polygons) {
    const int root = Find(parent, static_cast<int>(p[0]));
    const auto [it, inserted] =
        part_of_root.emplace(root, static_cast<int>(part_polygons.size()));
    if (inserted) part_polygons.emplace_back();
    part_polygons[it->second].push_back(p);
  }
  result.input_parts = static_cast<int>(part_polygons.size());
  std::vector<Part> parts(part_polygons.size());
  int holes_edges = 0;
  for (size_t i = 0; i < parts.size(); ++i) {
    std::vector<Point> local_points;
    std::vector<Polygon> local = part_polygons[i];
    std::map<std::size_t, std::size_t> local_index;
    for (Polygon& p : local) {
      for (std::size_t& v : p) {
        const auto [it, inserted] = local_index.emplace(v, local_points.size());
        if (inserted) local_points.push_back(points[v]);
        v = it->second;
      }
    }
    Part& part = parts[i];
    if (!PMP::is_polygon_soup_a_polygon_mesh(local)) {
      result.failure = "part " + std::to_string(i + 1) +
                       " is not a manifold surface after splitting its non-manifold vertices";
      result.lost_area_fraction = 1;
      return finish();
    }
    PMP::polygon_soup_to_polygon_mesh(local_points, local, part.mesh);
    if (options.fill_holes) {
      std::vector<Mesh::Halfedge_index> borders;
      PMP::extract_boundary_cycles(part.mesh, std::back_inserter(borders));
      for (const auto h : borders) {
        int edges = 0;
        for (const auto g : CGAL::halfedges_around_face(h, part.mesh)) {
          (void)g;
          ++edges;
        }
        if (FillHole(part.mesh, h) > 0) {
          ++result.holes_filled;
          holes_edges += edges;
        }
      }
    }
    part.closed = CGAL::is_closed(part.mesh);
    part.area = PMP::area(part.mesh);
    if (part.closed) {
      part.volume = PMP::volume(part.mesh);
      if (!PMP::is_outward_oriented(part.mesh)) {
        PMP::reverse_face_orientations(part.mesh);
      }
      part.volume = std::abs(part.volume);
    }
  }
  if (result.holes_filled > 0) {
    result.steps.push_back("filled " + Plural(result.holes_filled, "hole", "holes") + " (" +
                           Plural(holes_edges, "boundary edge", "boundary edges") + ")");
  }

  // Flat parts (a fin, a sheet closed onto itself) enclose nothing.
  int flat = 0;
  for (Part& part : parts) {
    if (part.closed && part.volume <= 1e-4 * diagonal * part.area) {
      part.dropped = true;
      ++flat;
    }
  }
  if (flat > 0) result.steps.push_back("dropped " + Plural(flat, "flat part", "flat parts"));

  // Parts wholly inside another (eyes, teeth), larger parts tested first.
  std::vector<int> order(parts.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return parts[a].volume > parts[b].volume; });
  if (options.drop_enclosed) {
    for (size_t oi = 1; oi < order.size(); ++oi) {
      Part& inner = parts[order[oi]];
      if (inner.dropped) continue;
      for (size_t oj = 0; oj < oi && !inner.dropped; ++oj) {
        Part& outer = parts[order[oj]];
        if (outer.dropped || !outer.closed || outer.volume <= inner.volume) continue;
        const Inside inside(TreeOf(outer));
        bool all = true;
        for (const auto v : inner.mesh.vertices()) {
          if (inside(inner.mesh.point(v)) != CGAL::ON_BOUNDED_SIDE) {
            all = false;
            break;
          }
        }
        if (all) {
          inner.dropped = true;
          ++result.parts_enclosed_dropped;
        }
      }
    }
    if (result.parts_enclosed_dropped > 0) {
      result.steps.push_back("dropped " + Plural(result.parts_enclosed_dropped,
                                                 "part enclosed by another",
                                                 "parts enclosed by others"));
    }
  }

  // Groups of parts that touch or overlap; the group of largest area is
  // kept (merged by one alpha wrap when it has several parts).
  std::vector<int> alive;
  for (int i : order) {
    if (!parts[i].dropped) alive.push_back(i);
  }
  std::sort(alive.begin(), alive.end());
  if (alive.empty()) {
    result.failure = "no part encloses a volume";
    result.lost_area_fraction = 1;
    return finish();
  }
  std::vector<int> group(parts.size());
  std::iota(group.begin(), group.end(), 0);
  std::vector<int> overlap_group = group;  // joined only by overlaps
  std::vector<std::pair<int, int>> overlaps;  // the pairs that joined overlap groups
  const double touch = options.touch_distance * diagonal;
  for (size_t a = 0; a < alive.size(); ++a) {
    for (size_t b = a + 1; b < alive.size(); ++b) {
      const int i = alive[a], j = alive[b];
      if (Find(overlap_group, i) == Find(overlap_group, j)) continue;
      Contact contact = Touches(parts[i], parts[j], touch);
      if (contact != Contact::kOverlap) {
        const Contact back = Touches(parts[j], parts[i], touch);
        if (back != Contact::kApart) contact = back;
      }
      if (contact != Contact::kApart) Join(group, i, j);
      if (contact == Contact::kOverlap) {
        Join(overlap_group, i, j);
        overlaps.emplace_back(i, j);
      }
    }
  }
  std::map<int, double> group_area;
  for (int i : alive) group_area[Find(group, i)] += parts[i].area;
  int kept_group = -1;
  for (const auto& [root, area] : group_area) {
    if (kept_group < 0 || area > group_area[kept_group]) kept_group = root;
  }
  std::vector<int> kept;
  for (int i : alive) {
    if (Find(group, i) == kept_group) {
      kept.push_back(i);
    } else {
      parts[i].dropped = true;
      ++result.parts_dropped;
    }
  }
  if (result.parts_dropped > 0) {
    result.steps.push_back("dropped " + Plural(result.parts_dropped, "part", "parts") +
                           " apart from the largest");
  }
  result.parts_dropped += flat;

  Mesh repaired;
  bool done = false;
  if (kept.size() == 1 && parts[kept[0]].closed) {
    repaired = parts[kept[0]].mesh;
    done = true;
  }
  // Corefinement needs closed parts without self-intersections: an open or
  // self-intersecting part is first replaced by its own alpha wrap (cheap
  // for a small part; the body's own wrap when the body is one).
  const double alpha = options.wrap_alpha * diagonal;
  const double offset = options.wrap_offset * diagonal;
  bool can_unite = !done && options.union_closed_parts;
  if (can_unite) {
    // A union is one part only when the kept parts overlap in one chain.
    for (int i : kept) can_unite = can_unite && Find(overlap_group, i) == Find(overlap_group, kept[0]);
    if (!can_unite) result.steps.push_back("no union of the parts (some only come close)");
  }
  if (can_unite) {
    int rewrapped = 0;
    for (int i : kept) {
      Part& part = parts[i];
      if (part.closed && !PMP::does_self_intersect(part.mesh)) continue;
      std::vector<Point> part_points;
      std::vector<Polygon> part_faces;
      AppendSoup(part.mesh, &part_points, &part_faces);
      Mesh wrap;
      CGAL::alpha_wrap_3(part_points, part_faces, alpha, offset, wrap);
      if (wrap.is_empty() || !CGAL::is_closed(wrap)) {
        can_unite = false;
        break;
      }
      part.mesh = CanonicalMesh(wrap);  // the wrap writes it in address order
      part.closed = true;
      part.tree.reset();
      ++rewrapped;
    }
    if (rewrapped > 0) {
      result.steps.push_back("wrapped " + Plural(rewrapped, "open or self-intersecting part",
                                                 "open or self-intersecting parts") +
                             " alone (alpha " + Fixed(alpha, 4) + ")");
    }
  }
  if (can_unite) {
    // Closed parts that overlap: their exact union by corefinement, two
    // pieces at a time along the overlaps found above, the pair of fewest
    // faces first (each union costs about the faces of both: the small
    // parts of a hand are united before the hand joins the arm). Every
    // intermediate mesh is in the canonical order. A union that makes a
    // handle neither piece had (parts that overlap in a ring: finger
    // segments and a palm) is replaced by the alpha wrap of the two pieces,
    // which closes rings narrower than about twice alpha and costs little
    // while the pieces are small; a ring the wrap cannot close either (a
    // hand on the hip) is a loop of the body, and the union keeps it.
    struct Piece {
      Mesh mesh;
      int genus = 0;
    };
    std::vector<Piece> pieces(parts.size());
    std::vector<int> piece_of(parts.size(), -1);
    for (int i : kept) {
      pieces[i].mesh = parts[i].mesh;
      pieces[i].genus = GenusOf(parts[i].mesh);
      piece_of[i] = i;
    }
    int cavities = 0;        // shells of voids between parts, dropped
    int rings_wrapped = 0;   // unions that made a handle, wrapped instead
    int rings_kept = 0;      // unions that made a handle the wrap could not close
    std::string problem;
    std::vector<std::pair<int, int>> pending;
    for (const auto& [i, j] : overlaps) {
      if (piece_of[i] >= 0 && piece_of[j] >= 0) pending.emplace_back(i, j);
    }
    // A pair that cannot be united yet (corefinement fails where the pieces
    // only touch) is tried again after the others, once.
    for (int pass = 0; pass < 2 && !pending.empty(); ++pass) {
      std::vector<std::pair<int, int>> failed;
      while (!pending.empty()) {
        size_t best = 0;
        std::size_t best_faces = 0;
        for (size_t e = 0; e < pending.size(); ++e) {
          const std::size_t count =
              pieces[Find(piece_of, pending[e].first)].mesh.number_of_faces() +
              pieces[Find(piece_of, pending[e].second)].mesh.number_of_faces();
          if (e == 0 || count < best_faces) {
            best = e;
            best_faces = count;
          }
        }
        const auto [i, j] = pending[best];
        pending.erase(pending.begin() + static_cast<std::ptrdiff_t>(best));
        const int a = Find(piece_of, i), b = Find(piece_of, j);
        if (a == b) continue;
        Mesh first = pieces[a].mesh;  // corefinement changes its inputs, even when it fails
        Mesh second = pieces[b].mesh;
        Mesh out;
        bool united = false;
        try {
          united = PMP::corefine_and_compute_union(first, second, out);
        } catch (const std::exception&) {
          united = false;
        }
        if (!united) {
          failed.emplace_back(i, j);
          continue;
        }
        int shells = 0;
        Mesh merged = CanonicalUnion(out, &cavities, &shells);
        const int genus_before = pieces[a].genus + pieces[b].genus;
        int genus = 0;
        if (shells == 1) genus = GenusOf(merged);
        if (shells != 1 || genus > genus_before) {
          std::vector<Point> ring_points;
          std::vector<Polygon> ring_faces;
          AppendSoup(pieces[a].mesh, &ring_points, &ring_faces);
          AppendSoup(pieces[b].mesh, &ring_points, &ring_faces);
          Mesh wrap;
          CGAL::alpha_wrap_3(ring_points, ring_faces, alpha, offset, wrap);
          int wrap_shells = 0;
          int ignored = 0;
          if (!wrap.is_empty() && CGAL::is_closed(wrap)) {
            wrap = CanonicalUnion(wrap, &ignored, &wrap_shells);
          }
          int wrap_genus = 0;
          if (wrap_shells == 1) wrap_genus = GenusOf(wrap);
          if (wrap_shells == 1 && wrap_genus <= genus_before) {
            merged = std::move(wrap);
            genus = wrap_genus;
            ++rings_wrapped;
          } else if (shells == 1) {
            ++rings_kept;
          } else {
            failed.emplace_back(i, j);
            continue;
          }
        }
        const int root = std::min(a, b);
        piece_of[std::max(a, b)] = root;
        pieces[root].mesh = std::move(merged);
        pieces[root].genus = genus;
        pieces[std::max(a, b)].mesh.clear();
      }
      pending = std::move(failed);
    }
    const int root = Find(piece_of, kept[0]);
    bool ok = true;
    for (int i : kept) ok = ok && Find(piece_of, i) == root;
    if (!ok) {
      problem = Plural(static_cast<long long>(pending.size()), "pair of parts",
                       "pairs of parts") + " could not be united";
    }
    if (ok) {
      SkeletonMeshVertices v;
      SkeletonMeshFaces f;
      ToEigen(pieces[root].mesh, &v, &f);
      const MeshPreconditions check = CheckSkeletonPreconditions(v, f);
      ok = check.Ok();
      if (!ok) problem = "the union is " + check.message;
    }
    if (!ok) result.steps.push_back("no union of the parts (" + problem + ")");
    if (ok) {
      repaired = std::move(pieces[root].mesh);
      done = true;
      result.parts_merged = static_cast<int>(kept.size());
      result.rings_wrapped = rings_wrapped;
      result.cavities_filled = cavities;
      std::string notes;
      if (cavities > 0) notes = "filled " + Plural(cavities, "cavity", "cavities") + " between them";
      if (rings_wrapped > 0) {
        notes += (notes.empty() ? "" : "; ") +
                 Plural(rings_wrapped, "ring of parts", "rings of parts") +
                 " closed by an alpha wrap (alpha " + Fixed(alpha, 4) + ")";
      }
      if (rings_kept > 0) {
        notes += (notes.empty() ? "" : "; ") + Plural(rings_kept, "ring", "rings") +
                 " of parts wider than the wrap closes kept";
      }
      result.steps.push_back("merged " + Plural(static_cast<long long>(kept.size()),
                                                "overlapping part", "overlapping parts") +
                             " by their union" + (notes.empty() ? "" : " (" + notes + ")"));
    }
  }
  if (!done) {
    std::vector<Point> wrap_points;
    std::vector<Polygon> wrap_faces;
    for (int i : kept) AppendSoup(parts[i].mesh, &wrap_points, &wrap_faces);
    CGAL::alpha_wrap_3(wrap_points, wrap_faces, alpha, offset, repaired);
    result.wrapped = true;
    result.parts_merged = kept.size() > 1 ? static_cast<int>(kept.size()) : 0;
    result.steps.push_back(
        (kept.size() > 1 ? "merged " + Plural(static_cast<long long>(kept.size()),
                                              "touching part", "touching parts")
                         : std::string("closed the open part")) +
        " by an alpha wrap (alpha " + Fixed(alpha, 4) + ", offset " + Fixed(offset, 4) +
        ", " + Plural(static_cast<long long>(repaired.number_of_vertices()), "vertex",
                      "vertices") +
        ")");
  }

  ToEigen(repaired, &result.vertices, &result.faces);
  Canonicalise(&result.vertices, &result.faces);
  const MeshPreconditions check = CheckSkeletonPreconditions(result.vertices, result.faces);
  if (!check.Ok()) {
    result.failure = "the repaired mesh is still " + check.message;
    result.vertices.resize(0, 3);
    result.faces.resize(0, 3);
    result.lost_area_fraction = 1;
    return finish();
  }
  result.volume = std::abs(AreaAndVolume(result.vertices, result.faces).second);
  result.genus = GenusOf(result.vertices, result.faces);
  result.lost_area_fraction =
      LostAreaFraction(vertices, faces, MeshOf(result.vertices, result.faces), result.input_area,
                       options.loss_tolerance * diagonal, options.loss_samples);
  return finish();
}

std::string RepairSummary(const MeshRepairResult& result) {
  if (!result.failure.empty()) return "mesh repair failed: " + result.failure;
  std::string text = "mesh repaired: ";
  for (size_t i = 0; i < result.steps.size(); ++i) {
    if (i > 0) text += "; ";
    text += result.steps[i];
  }
  return text + " (" + Fixed(100 * result.lost_area_fraction, 1) + "% of the area lost)";
}

void ThrowIfRepairLostTooMuch(const MeshRepairResult& result, const std::string& source) {
  if (!result.failure.empty()) {
    throw std::invalid_argument(source + ": mesh repair failed: " + result.failure);
  }
  if (result.lost_area_fraction > kMaxLostAreaFraction) {
    std::string steps;
    for (size_t i = 0; i < result.steps.size(); ++i) steps += (i ? "; " : "") + result.steps[i];
    throw std::invalid_argument(
        source + ": mesh repair would lose " + Fixed(100 * result.lost_area_fraction, 0) +
        "% of the surface area (more than " + Fixed(100 * kMaxLostAreaFraction, 0) +
        "%): " + steps + "; fix the mesh (close it, join its parts) and retry");
  }
}

}  // namespace poseinit

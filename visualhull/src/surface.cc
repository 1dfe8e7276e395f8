// Copyright poseinit authors.
//
// Marching tetrahedra on the Freudenthal split. Every cube of the (padded)
// grid is cut into the 6 tetrahedra {0, e_p0, e_p0 + e_p1, e_x + e_y + e_z}
// for the 6 orders (p0, p1, p2) of the axes. The split is the same in every
// cube, so each square face is cut along the same diagonal from both sides
// and the tetrahedra form a simplicial complex of the box. The field,
// linear on each tetrahedron, never takes the iso value at a sample
// (samples at iso count as outside), so its level set is a closed
// 2-manifold: each tetrahedron holds one triangle or one quad (two
// triangles split along an internal diagonal), each tetrahedron face with
// a sign change one segment, shared by exactly the two tetrahedra of that
// face. Edges of the complex join a node p to p + d, d one of the 7 nonzero
// 0/1 vectors; (p, d) is the key that welds vertices.
#include "poseinit/visualhull/surface.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <utility>

#include "poseinit/core/disjoint_sets.h"

namespace poseinit {
namespace {

// A crossing inside one tetrahedron: a triangle (3 edges) or a quad (4 edges
// in cyclic order), each edge a pair of tetrahedron-local vertices, ordered
// so that the polygon is counter-clockwise seen from outside.
struct TetCase {
  int num_edges = 0;
  std::array<std::array<int, 2>, 4> edges{};
};

struct TetTables {
  // Cube corners (bit 0: x, bit 1: y, bit 2: z) of the 6 tetrahedra, each
  // positively oriented.
  std::array<std::array<int, 4>, 6> tets{};
  // By the 4-bit mask of inside tetrahedron vertices.
  std::array<TetCase, 16> cases{};
};

Eigen::Vector3i CornerOffset(int corner) {
  return Eigen::Vector3i(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
}

bool IsEven(const std::array<int, 4>& perm) {
  int inversions = 0;
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) inversions += perm[i] > perm[j];
  }
  return inversions % 2 == 0;
}

TetTables MakeTetTables() {
  TetTables tables;
  std::array<int, 3> axes = {0, 1, 2};
  int t = 0;
  do {
    std::array<int, 4> tet = {0, 1 << axes[0], (1 << axes[0]) | (1 << axes[1]), 7};
    Eigen::Matrix3d m;
    for (int c = 0; c < 3; ++c) {
      m.col(c) = (CornerOffset(tet[c + 1]) - CornerOffset(tet[0])).cast<double>();
    }
    if (m.determinant() < 0) std::swap(tet[1], tet[2]);
    tables.tets[t++] = tet;
  } while (std::next_permutation(axes.begin(), axes.end()));

  // For a positively oriented (a, b, c, d): with only a inside, the triangle
  // (ab, ac, ad) faces away from a; with only a outside, (ab, ad, ac); with
  // a and b inside, the quad (ac, ad, bd, bc) faces towards c and d.
  for (int mask = 1; mask < 15; ++mask) {
    const int count = __builtin_popcount(mask);
    TetCase& tet_case = tables.cases[mask];
    if (count == 1 || count == 3) {
      int a = 0;
      while (((mask >> a) & 1) != (count == 1 ? 1 : 0)) ++a;
      std::array<int, 4> perm{a, 0, 0, 0};
      int n = 1;
      for (int v = 0; v < 4; ++v) {
        if (v != a) perm[n++] = v;
      }
      if (!IsEven(perm)) std::swap(perm[2], perm[3]);
      tet_case.num_edges = 3;
      if (count == 1) {
        tet_case.edges = {{{perm[0], perm[1]}, {perm[0], perm[2]}, {perm[0], perm[3]}, {}}};
      } else {
        tet_case.edges = {{{perm[0], perm[1]}, {perm[0], perm[3]}, {perm[0], perm[2]}, {}}};
      }
    } else {
      std::array<int, 4> perm{};
      int n_in = 0;
      int n_out = 2;
      for (int v = 0; v < 4; ++v) {
        if ((mask >> v) & 1) {
          perm[n_in++] = v;
        } else {
          perm[n_out++] = v;
        }
      }
      if (!IsEven(perm)) std::swap(perm[2], perm[3]);
      const int a = perm[0], b = perm[1], c = perm[2], d = perm[3];
      tet_case.num_edges = 4;
      tet_case.edges = {{{a, c}, {a, d}, {b, d}, {b, c}}};
    }
  }
  return tables;
}

const TetTables& Tables() {
  static const TetTables tables = MakeTetTables();
  return tables;
}

std::string GridText(int nx, int ny, int nz) {
  return std::to_string(nx) + " x " + std::to_string(ny) + " x " + std::to_string(nz);
}

// Shared by both grid checks.
bool CheckGridShape(const char* what, int nx, int ny, int nz, size_t num_values,
                    const Eigen::Vector3d& origin, double spacing, std::string* why) {
  auto fail = [&](const std::string& message) {
    if (why != nullptr) *why = std::string(what) + ": " + message;
    return false;
  };
  if (nx < 1 || ny < 1 || nz < 1) {
    return fail("size " + GridText(nx, ny, nz) + " has an empty dimension");
  }
  const size_t expected = static_cast<size_t>(nx) * static_cast<size_t>(ny) *
                          static_cast<size_t>(nz);
  if (num_values != expected) {
    return fail("has " + std::to_string(num_values) + " values, expected " +
                GridText(nx, ny, nz) + " = " + std::to_string(expected));
  }
  if (!std::isfinite(spacing) || spacing <= 0) {
    return fail("spacing must be positive and finite, got " + std::to_string(spacing));
  }
  if (!origin.allFinite()) return fail("origin is not finite");
  return true;
}

// Vertex ids of the grid edges leaving the nodes of two consecutive z
// layers, 8 slots per node (slot = direction bits, slot 0 unused).
class EdgeCache {
 public:
  EdgeCache(int px, int py) : px_(px) {
    for (auto& layer : layers_) layer.assign(static_cast<size_t>(px) * py * 8, -1);
  }
  int& At(int layer, int x, int y, int dir) {
    const size_t slot = (static_cast<size_t>(x) + static_cast<size_t>(px_) * y) * 8 + dir;
    if (layers_[layer][slot] < 0) touched_[layer].push_back(slot);
    return layers_[layer][slot];
  }
  // The top layer becomes the bottom one; the new top is empty.
  void Advance() {
    std::swap(layers_[0], layers_[1]);
    std::swap(touched_[0], touched_[1]);
    for (size_t slot : touched_[1]) layers_[1][slot] = -1;
    touched_[1].clear();
  }

 private:
  int px_;
  std::array<std::vector<int>, 2> layers_;
  std::array<std::vector<size_t>, 2> touched_;
};

}  // namespace

bool ScalarGrid::Check(std::string* why) const {
  return CheckGridShape("scalar grid", nx, ny, nz, values.size(), origin, spacing, why);
}

bool OccupancyGrid::Check(std::string* why) const {
  return CheckGridShape("occupancy grid", nx, ny, nz, occupied.size(), origin, spacing,
                        why);
}

bool SurfaceOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = "surface options: " + message;
    return false;
  };
  if (!std::isfinite(iso)) return fail("iso must be finite");
  if (!(crossing_margin >= 1e-6 && crossing_margin <= 0.25)) {
    return fail("crossing_margin must be in [1e-6, 0.25], got " +
                std::to_string(crossing_margin));
  }
  if (min_component_faces < 0) return fail("min_component_faces must be >= 0");
  if (!(collapse_edges_below >= 0 && collapse_edges_below <= 1)) {
    return fail("collapse_edges_below must be in [0, 1], got " +
                std::to_string(collapse_edges_below));
  }
  if (smoothing_iterations < 0) return fail("smoothing_iterations must be >= 0");
  if (!(smoothing_lambda > 0 && smoothing_lambda <= 1)) {
    return fail("smoothing_lambda must be in (0, 1], got " +
                std::to_string(smoothing_lambda));
  }
  if (!(smoothing_mu < -smoothing_lambda) || !std::isfinite(smoothing_mu)) {
    return fail("smoothing_mu must be finite and below -smoothing_lambda, got " +
                std::to_string(smoothing_mu));
  }
  return true;
}

TriangleMesh ExtractSurface(const ScalarGrid& grid, const SurfaceOptions& options) {
  std::string why;
  if (!grid.Check(&why)) throw std::invalid_argument("ExtractSurface: " + why);
  if (!options.Check(&why)) throw std::invalid_argument("ExtractSurface: " + why);
  const int nx = grid.nx, ny = grid.ny, nz = grid.nz;
  const float iso = static_cast<float>(options.iso);
  const double iso_d = static_cast<double>(iso);

  // Inside flags on the grid padded by one outside layer: padded node
  // (a, b, c) is sample (a - 1, b - 1, c - 1).
  const int px = nx + 2, py = ny + 2, pz = nz + 2;
  const size_t pxy = static_cast<size_t>(px) * py;
  std::vector<uint8_t> inside(pxy * pz, 0);
  bool any_inside = false;
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      const float* row = grid.values.data() + grid.Index(0, j, k);
      uint8_t* out = inside.data() + (k + 1) * pxy + static_cast<size_t>(j + 1) * px + 1;
      for (int i = 0; i < nx; ++i) {
        const float value = row[i];
        if (std::isnan(value)) {
          throw std::invalid_argument("ExtractSurface: grid value at (" +
                                      std::to_string(i) + ", " + std::to_string(j) +
                                      ", " + std::to_string(k) + ") is NaN");
        }
        out[i] = value < iso;
        any_inside = any_inside || out[i];
      }
    }
  }
  TriangleMesh mesh;
  if (!any_inside) return mesh;

  const TetTables& tables = Tables();
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> faces;
  EdgeCache cache(px, py);
  const double margin = options.crossing_margin;

  // The vertex on the edge from padded node (x, y, layer z0 + zl) along the
  // direction bits `dir`, made on first use.
  auto edge_vertex = [&](int x, int y, int z0, int zl, int dir) -> int {
    int& id = cache.At(zl, x, y, dir);
    if (id >= 0) return id;
    const int z = z0 + zl;
    const int x1 = x + (dir & 1), y1 = y + ((dir >> 1) & 1), z1 = z + ((dir >> 2) & 1);
    const bool real0 = x >= 1 && x <= nx && y >= 1 && y <= ny && z >= 1 && z <= nz;
    const bool real1 =
        x1 >= 1 && x1 <= nx && y1 >= 1 && y1 <= ny && z1 >= 1 && z1 <= nz;
    double t = 0.5;  // an edge to the padding closes half-way out
    if (real0 && real1) {
      const double v0 = grid.values[grid.Index(x - 1, y - 1, z - 1)];
      const double v1 = grid.values[grid.Index(x1 - 1, y1 - 1, z1 - 1)];
      t = (iso_d - v0) / (v1 - v0);
      if (!std::isfinite(t)) t = 0.5;  // an infinite sample
    }
    t = std::min(std::max(t, margin), 1.0 - margin);
    const Eigen::Vector3d p0(x - 1, y - 1, z - 1);
    const Eigen::Vector3d d((dir & 1), ((dir >> 1) & 1), ((dir >> 2) & 1));
    vertices.push_back(grid.origin + grid.spacing * (p0 + t * d));
    id = static_cast<int>(vertices.size()) - 1;
    return id;
  };

  std::array<size_t, 8> corner_offset{};
  for (int corner = 0; corner < 8; ++corner) {
    corner_offset[corner] = (corner & 1) + ((corner >> 1) & 1) * static_cast<size_t>(px) +
                            ((corner >> 2) & 1) * pxy;
  }
  for (int c = 0; c + 1 < pz; ++c) {
    if (c > 0) cache.Advance();
    for (int b = 0; b + 1 < py; ++b) {
      const uint8_t* base = inside.data() + c * pxy + static_cast<size_t>(b) * px;
      for (int a = 0; a + 1 < px; ++a) {
        const uint8_t* node = base + a;
        int cube_mask = 0;
        for (int corner = 0; corner < 8; ++corner) {
          cube_mask |= node[corner_offset[corner]] << corner;
        }
        if (cube_mask == 0 || cube_mask == 255) continue;
        for (const std::array<int, 4>& tet : tables.tets) {
          int mask = 0;
          for (int v = 0; v < 4; ++v) mask |= ((cube_mask >> tet[v]) & 1) << v;
          const TetCase& tet_case = tables.cases[mask];
          if (tet_case.num_edges == 0) continue;
          std::array<int, 4> ids{};
          for (int e = 0; e < tet_case.num_edges; ++e) {
            int c0 = tet[tet_case.edges[e][0]];
            int c1 = tet[tet_case.edges[e][1]];
            // On a Freudenthal tetrahedron one corner's bits contain the other's.
            if (__builtin_popcount(c0) > __builtin_popcount(c1)) std::swap(c0, c1);
            ids[e] = edge_vertex(a + (c0 & 1), b + ((c0 >> 1) & 1), c, (c0 >> 2) & 1,
                                 c0 ^ c1);
          }
          if (tet_case.num_edges == 3) {
            faces.push_back({ids[0], ids[1], ids[2]});
          } else {
            // Split along the shorter diagonal; both lie inside the
            // tetrahedron, so the choice is local.
            const double d02 = (vertices[ids[0]] - vertices[ids[2]]).squaredNorm();
            const double d13 = (vertices[ids[1]] - vertices[ids[3]]).squaredNorm();
            if (d02 <= d13) {
              faces.push_back({ids[0], ids[1], ids[2]});
              faces.push_back({ids[0], ids[2], ids[3]});
            } else {
              faces.push_back({ids[0], ids[1], ids[3]});
              faces.push_back({ids[1], ids[2], ids[3]});
            }
          }
        }
      }
    }
  }

  mesh.vertices.resize(static_cast<Eigen::Index>(vertices.size()), 3);
  for (size_t v = 0; v < vertices.size(); ++v) {
    mesh.vertices.row(static_cast<Eigen::Index>(v)) = vertices[v].transpose();
  }
  mesh.faces.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f) {
    for (int c = 0; c < 3; ++c) mesh.faces(static_cast<Eigen::Index>(f), c) = faces[f][c];
  }

  if (options.keep_largest_component || options.min_component_faces > 0) {
    int num_components = 0;
    const std::vector<int> component = FaceComponents(mesh, &num_components);
    std::vector<int> size(num_components, 0);
    for (int id : component) ++size[id];
    std::vector<bool> keep_component(num_components, true);
    for (int id = 0; id < num_components; ++id) {
      keep_component[id] = size[id] >= options.min_component_faces;
    }
    if (options.keep_largest_component) {
      int largest = -1;
      for (int id = 0; id < num_components; ++id) {
        if (keep_component[id] && (largest < 0 || size[id] > size[largest])) largest = id;
      }
      for (int id = 0; id < num_components; ++id) keep_component[id] = id == largest;
    }
    if (std::find(keep_component.begin(), keep_component.end(), false) !=
        keep_component.end()) {
      std::vector<bool> keep_face(component.size());
      for (size_t f = 0; f < component.size(); ++f) {
        keep_face[f] = keep_component[component[f]];
      }
      mesh = KeepFaces(mesh, keep_face);
    }
  }
  if (options.collapse_edges_below > 0) {
    CollapseShortEdges(&mesh, options.collapse_edges_below * grid.spacing);
  }
  if (options.smoothing_iterations > 0) {
    TaubinSmooth(&mesh, options.smoothing_iterations, options.smoothing_lambda,
                 options.smoothing_mu);
  }
  return mesh;
}

double SpacingForVertexCount(double area, int num_vertices) {
  if (!std::isfinite(area) || area <= 0 || num_vertices <= 0) {
    throw std::invalid_argument(
        "SpacingForVertexCount: area and vertex count must be positive, got " +
        std::to_string(area) + " and " + std::to_string(num_vertices));
  }
  // sum over the 7 directions d of |d| / 2: (3 + 3 sqrt 2 + sqrt 3) / 2.
  const double vertices_per_area = (3.0 + 3.0 * std::sqrt(2.0) + std::sqrt(3.0)) / 2.0;
  return std::sqrt(vertices_per_area * area / num_vertices);
}

ScalarGrid OccupancyToField(const OccupancyGrid& occupancy, double blur_sigma) {
  std::string why;
  if (!occupancy.Check(&why)) throw std::invalid_argument("OccupancyToField: " + why);
  if (!std::isfinite(blur_sigma) || blur_sigma < 0) {
    throw std::invalid_argument("OccupancyToField: blur_sigma must be >= 0, got " +
                                std::to_string(blur_sigma));
  }
  ScalarGrid field;
  field.nx = occupancy.nx;
  field.ny = occupancy.ny;
  field.nz = occupancy.nz;
  field.origin = occupancy.origin;
  field.spacing = occupancy.spacing;
  std::vector<float> values(occupancy.occupied.size());
  for (size_t i = 0; i < values.size(); ++i) values[i] = occupancy.occupied[i] ? 1.0f : 0.0f;

  const int radius = static_cast<int>(std::ceil(3.0 * blur_sigma));
  if (radius > 0) {
    std::vector<float> kernel(2 * radius + 1);
    double sum = 0;
    for (int r = -radius; r <= radius; ++r) {
      kernel[r + radius] = static_cast<float>(std::exp(-0.5 * r * r / (blur_sigma * blur_sigma)));
      sum += kernel[r + radius];
    }
    for (float& weight : kernel) weight = static_cast<float>(weight / sum);
    const int nx = field.nx, ny = field.ny, nz = field.nz;
    const size_t row = static_cast<size_t>(nx), slice = row * ny;
    // In place, one axis at a time, from a small copy of the input (touching
    // fresh memory for a second grid costs more than the arithmetic): `n`
    // samples along the axis, `stride` apart, each a run of `run`
    // contiguous values; out[i] = sum_t kernel[t - i + r] in[t] over the
    // samples inside the grid (beyond it the occupancy is 0).
    std::vector<float> copy;
    auto blur = [&](float* data, int n, size_t stride, size_t run) {
      copy.assign(data, data + (n - 1) * stride + run);
      for (int i = 0; i < n; ++i) {
        float* out = data + i * stride;
        std::fill(out, out + run, 0.0f);
        const int lo = std::max(0, i - radius), hi = std::min(n - 1, i + radius);
        for (int t = lo; t <= hi; ++t) {
          const float weight = kernel[t - i + radius];
          const float* in = copy.data() + t * stride;
          for (size_t e = 0; e < run; ++e) out[e] += weight * in[e];
        }
      }
    };
    for (size_t r = 0; r < static_cast<size_t>(ny) * nz; ++r) {
      float* line = values.data() + r * row;
      if (std::any_of(line, line + nx, [](float v) { return v != 0.0f; })) {
        blur(line, nx, 1, 1);
      }
    }
    for (int k = 0; k < nz; ++k) blur(values.data() + k * slice, ny, row, row);
    // Along z, columns of up to 1024 neighbouring (x, y) at a time.
    std::vector<float> column;
    constexpr size_t kChunk = 1024;
    for (size_t start = 0; start < slice; start += kChunk) {
      const size_t run = std::min(kChunk, slice - start);
      column.resize(static_cast<size_t>(nz) * run);
      for (int k = 0; k < nz; ++k) {
        std::copy_n(values.data() + k * slice + start, run, column.data() + k * run);
      }
      for (int k = 0; k < nz; ++k) {
        float* out = values.data() + k * slice + start;
        std::fill(out, out + run, 0.0f);
        const int lo = std::max(0, k - radius), hi = std::min(nz - 1, k + radius);
        for (int t = lo; t <= hi; ++t) {
          const float weight = kernel[t - k + radius];
          const float* in = column.data() + t * run;
          for (size_t e = 0; e < run; ++e) out[e] += weight * in[e];
        }
      }
    }
  }
  for (float& value : values) value = 0.5f - value;
  field.values = std::move(values);
  return field;
}

std::vector<int> FaceComponents(const TriangleMesh& mesh, int* num_components) {
  std::vector<int> parent(mesh.NumVertices());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&parent](int v) { return FindRoot(parent, v); };
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const int r0 = find(mesh.faces(f, 0));
    for (int c = 1; c < 3; ++c) {
      const int r = find(mesh.faces(f, c));
      if (r != r0) parent[r] = r0;
    }
  }
  std::vector<int> id_of_root(mesh.NumVertices(), -1);
  std::vector<int> component(mesh.NumFaces());
  int count = 0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const int root = find(mesh.faces(f, 0));
    if (id_of_root[root] < 0) id_of_root[root] = count++;
    component[f] = id_of_root[root];
  }
  if (num_components != nullptr) *num_components = count;
  return component;
}

TriangleMesh KeepFaces(const TriangleMesh& mesh, const std::vector<bool>& keep_face) {
  std::vector<int> new_index(mesh.NumVertices(), -1);
  int num_faces = 0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    if (!keep_face[f]) continue;
    ++num_faces;
    for (int c = 0; c < 3; ++c) new_index[mesh.faces(f, c)] = 0;
  }
  int num_vertices = 0;
  for (int& index : new_index) {
    if (index == 0) index = num_vertices++;
  }
  TriangleMesh kept;
  kept.vertices.resize(num_vertices, 3);
  for (int v = 0; v < mesh.NumVertices(); ++v) {
    if (new_index[v] >= 0) kept.vertices.row(new_index[v]) = mesh.vertices.row(v);
  }
  kept.faces.resize(num_faces, 3);
  int row = 0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    if (!keep_face[f]) continue;
    for (int c = 0; c < 3; ++c) kept.faces(row, c) = new_index[mesh.faces(f, c)];
    ++row;
  }
  return kept;
}

int CollapseShortEdges(TriangleMesh* mesh, double max_length, double max_normal_change) {
  const int num_vertices = mesh->NumVertices();
  const int num_faces = mesh->NumFaces();
  std::vector<Eigen::Vector3d> position(num_vertices);
  for (int v = 0; v < num_vertices; ++v) position[v] = mesh->vertices.row(v).transpose();
  std::vector<std::array<int, 3>> faces(num_faces);
  std::vector<std::vector<int>> vertex_faces(num_vertices);
  for (int f = 0; f < num_faces; ++f) {
    for (int c = 0; c < 3; ++c) {
      faces[f][c] = mesh->faces(f, c);
      vertex_faces[faces[f][c]].push_back(f);
    }
  }
  std::vector<bool> face_alive(num_faces, true);
  std::vector<bool> vertex_alive(num_vertices, true);

  auto contains = [&faces](int f, int v) {
    return faces[f][0] == v || faces[f][1] == v || faces[f][2] == v;
  };
  // Stamps mark the neighbours of one vertex without sorting.
  std::vector<int> mark(num_vertices, -1), seen(num_vertices, -1);
  int stamp = 0;
  auto normal = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                   const Eigen::Vector3d& c) { return (b - a).cross(c - a); };
  const double cos_limit = std::cos(max_normal_change * 3.14159265358979323846 / 180.0);

  struct Candidate {
    double length;
    int u, v;
  };
  std::vector<Candidate> candidates;
  for (int f = 0; f < num_faces; ++f) {
    for (int c = 0; c < 3; ++c) {
      const int u = faces[f][c], v = faces[f][(c + 1) % 3];
      if (u > v) continue;  // each edge of a closed mesh once
      const double length = (position[u] - position[v]).norm();
      if (length < max_length) candidates.push_back({length, u, v});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
    if (x.length != y.length) return x.length < y.length;
    return x.u < y.u || (x.u == y.u && x.v < y.v);
  });

  int collapsed = 0;
  for (const Candidate& candidate : candidates) {
    const int u = candidate.u, v = candidate.v;
    if (!vertex_alive[u] || !vertex_alive[v]) continue;
    if ((position[u] - position[v]).norm() >= max_length) continue;
    // The two faces of the edge and their opposite vertices.
    std::array<int, 2> edge_faces{-1, -1};
    int count = 0;
    for (int f : vertex_faces[u]) {
      if (contains(f, v)) {
        if (count < 2) edge_faces[count] = f;
        ++count;
      }
    }
    if (count != 2) continue;
    std::array<int, 2> opposite{};
    for (int e = 0; e < 2; ++e) {
      for (int c = 0; c < 3; ++c) {
        const int w = faces[edge_faces[e]][c];
        if (w != u && w != v) opposite[e] = w;
      }
    }
    if (opposite[0] == opposite[1]) continue;
    // The link condition: u and v share no neighbour but the two opposite
    // vertices.
    ++stamp;
    for (int f : vertex_faces[u]) {
      for (int c = 0; c < 3; ++c) mark[faces[f][c]] = stamp;
    }
    int shared = 0;
    for (int f : vertex_faces[v]) {
      for (int c = 0; c < 3; ++c) {
        const int x = faces[f][c];
        if (x != u && x != v && mark[x] == stamp && seen[x] != stamp) {
          seen[x] = stamp;
          ++shared;
        }
      }
    }
    if (shared != 2) continue;
    // The opposite vertices keep a valence of at least 3 and do not become
    // joined twice.
    if (vertex_faces[opposite[0]].size() <= 3 || vertex_faces[opposite[1]].size() <= 3) continue;
    bool adjacent = false;
    for (int f : vertex_faces[opposite[0]]) adjacent = adjacent || contains(f, opposite[1]);
    if (adjacent) continue;

    const Eigen::Vector3d midpoint = 0.5 * (position[u] + position[v]);
    bool ok = true;
    for (int w : {u, v}) {
      for (int f : vertex_faces[w]) {
        if (f == edge_faces[0] || f == edge_faces[1]) continue;
        std::array<Eigen::Vector3d, 3> before, after;
        for (int c = 0; c < 3; ++c) {
          const int x = faces[f][c];
          before[c] = position[x];
          after[c] = (x == u || x == v) ? midpoint : position[x];
        }
        const Eigen::Vector3d n0 = normal(before[0], before[1], before[2]);
        const Eigen::Vector3d n1 = normal(after[0], after[1], after[2]);
        const double longest = std::max({(after[1] - after[0]).squaredNorm(),
                                         (after[2] - after[1]).squaredNorm(),
                                         (after[0] - after[2]).squaredNorm()});
        if (!(n1.norm() > 1e-6 * longest) || n0.dot(n1) <= cos_limit * n0.norm() * n1.norm()) {
          ok = false;
          break;
        }
      }
      if (!ok) break;
    }
    if (!ok) continue;

    // Apply: v merges into u.
    for (int e = 0; e < 2; ++e) {
      const int f = edge_faces[e];
      face_alive[f] = false;
      for (int c = 0; c < 3; ++c) {
        auto& list = vertex_faces[faces[f][c]];
        list.erase(std::find(list.begin(), list.end(), f));
      }
    }
    for (int f : vertex_faces[v]) {
      for (int c = 0; c < 3; ++c) {
        if (faces[f][c] == v) faces[f][c] = u;
      }
      vertex_faces[u].push_back(f);
    }
    vertex_faces[v].clear();
    vertex_alive[v] = false;
    position[u] = midpoint;
    ++collapsed;
  }
  if (collapsed == 0) return 0;
  for (int v = 0; v < num_vertices; ++v) mesh->vertices.row(v) = position[v].transpose();
  for (int f = 0; f < num_faces; ++f) {
    for (int c = 0; c < 3; ++c) mesh->faces(f, c) = faces[f][c];
  }
  *mesh = KeepFaces(*mesh, face_alive);
  return collapsed;
}

void TaubinSmooth(TriangleMesh* mesh, int iterations, double lambda, double mu) {
  if (!(lambda > 0 && lambda <= 1) || !(mu < -lambda) || !std::isfinite(mu)) {
    throw std::invalid_argument("TaubinSmooth: need 0 < lambda <= 1 and mu < -lambda, got " +
                                std::to_string(lambda) + " and " + std::to_string(mu));
  }
  if (iterations <= 0) return;
  const int n = mesh->NumVertices();
  // Undirected edges as (min, max), then neighbours in CSR form.
  std::vector<std::pair<int, int>> edges;
  edges.reserve(static_cast<size_t>(mesh->NumFaces()) * 3);
  for (int f = 0; f < mesh->NumFaces(); ++f) {
    for (int c = 0; c < 3; ++c) {
      const int u = mesh->faces(f, c), v = mesh->faces(f, (c + 1) % 3);
      edges.emplace_back(std::min(u, v), std::max(u, v));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<int> start(n + 1, 0);
  for (const auto& [u, v] : edges) {
    ++start[u + 1];
    ++start[v + 1];
  }
  for (int v = 0; v < n; ++v) start[v + 1] += start[v];
  std::vector<int> neighbours(start[n]);
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (const auto& [u, v] : edges) {
    neighbours[fill[u]++] = v;
    neighbours[fill[v]++] = u;
  }
  using Positions = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
  Positions& positions = mesh->vertices;
  Positions next(n, 3);
  auto step = [&](double factor) {
    for (int v = 0; v < n; ++v) {
      const int begin = start[v], end = start[v + 1];
      if (begin == end) {
        next.row(v) = positions.row(v);
        continue;
      }
      Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
      for (int e = begin; e < end; ++e) mean += positions.row(neighbours[e]);
      mean /= static_cast<double>(end - begin);
      next.row(v) = positions.row(v) + factor * (mean - positions.row(v));
    }
    positions.swap(next);
  };
  for (int it = 0; it < iterations; ++it) {
    step(lambda);
    step(mu);
  }
}

}  // namespace poseinit

// Copyright poseinit authors. Meshes made fit for the curve skeleton.
#include "poseinit/pipeline/mesh_prep.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "poseinit/pipeline/mesh_decimate.h"
#include "poseinit/skeleton/mcf_skeleton.h"
#include "poseinit/skeleton/mesh_repair.h"
#include "poseinit/visualhull/mesh_check.h"
#include "poseinit/visualhull/surface.h"

namespace poseinit {
namespace {

// ExtractSurface with collapse_edges_below 0.5 keeps about this fraction of
// the marching-tetrahedra vertices (surface.h).
constexpr double kCollapseKeeps = 0.4;
constexpr double kCollapseBelow = 0.5;
constexpr double kPi = 3.14159265358979323846;

std::string Number(double value) {
  std::string text = std::to_string(value);
  while (text.size() > 1 && text.back() == '0') text.pop_back();
  if (!text.empty() && text.back() == '.') text.pop_back();
  return text;
}

// Squared distance from p to the triangle abc (Ericson, Real-Time Collision
// Detection, 5.1.5), degenerate triangles included.
double SquaredDistanceToTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                 const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.squaredNorm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.squaredNorm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return (ap - v * ab).squaredNorm();
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.squaredNorm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return (ap - w * ac).squaredNorm();
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return (bp - w * (c - b)).squaredNorm();
  }
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) {
    // Degenerate (collinear) triangle that slipped through the tests above:
    // the nearest of its three edges' end points is close enough here.
    return std::min({ap.squaredNorm(), bp.squaredNorm(), cp.squaredNorm()});
  }
  const double v = vb / denom, w = vc / denom;
  return (ap - v * ab - w * ac).squaredNorm();
}

// One line of the exact squared Euclidean distance transform (Felzenszwalb
// and Huttenlocher 2012): d[q] = min_p (q - p)^2 + f[p].
void DistanceTransform1d(const std::vector<float>& f, int n, std::vector<float>* d,
                         std::vector<int>* v, std::vector<float>* z) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q] == kInf) continue;
    while (k >= 0) {
      const int p = (*v)[k];
      const float s = ((f[q] + q * static_cast<float>(q)) - (f[p] + p * static_cast<float>(p))) /
                      (2.0f * (q - p));
      if (s <= (*z)[k]) {
        --k;
      } else {
        break;
      }
    }
    ++k;
    (*v)[k] = q;
    (*z)[k] = k == 0 ? -kInf : ((f[q] + q * static_cast<float>(q)) -
                                (f[(*v)[k - 1]] + (*v)[k - 1] * static_cast<float>((*v)[k - 1]))) /
                                   (2.0f * (q - (*v)[k - 1]));
    (*z)[k + 1] = kInf;
  }
  if (k < 0) {
    std::fill(d->begin(), d->begin() + n, kInf);
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while ((*z)[j + 1] < q) ++j;
    const float diff = static_cast<float>(q - (*v)[j]);
    (*d)[q] = diff * diff + f[(*v)[j]];
  }
}

// In place: values (0 at the seeds, infinity elsewhere) become the squared
// distance, in voxels, to the nearest seed.
void SquaredDistanceTransform(std::vector<float>* values, int nx, int ny, int nz) {
  const int longest = std::max({nx, ny, nz});
  std::vector<float> f(longest), d(longest), z(longest + 1);
  std::vector<int> v(longest);
  const size_t sx = 1, sy = static_cast<size_t>(nx), sz = static_cast<size_t>(nx) * ny;
  auto pass = [&](int n, size_t stride, size_t start) {
    for (int i = 0; i < n; ++i) f[i] = (*values)[start + i * stride];
    DistanceTransform1d(f, n, &d, &v, &z);
    for (int i = 0; i < n; ++i) (*values)[start + i * stride] = d[i];
  };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) pass(nx, sx, j * sy + k * sz);
  for (int k = 0; k < nz; ++k)
    for (int i = 0; i < nx; ++i) pass(ny, sy, i + k * sz);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) pass(nz, sz, i + j * sy);
}

void ValidateForRemesh(const TriangleMesh& mesh) {
  if (mesh.NumVertices() == 0 || mesh.NumFaces() == 0) {
    throw std::invalid_argument("RemeshByVoxels: the mesh is empty (" +
                                std::to_string(mesh.NumVertices()) + " vertices, " +
                                std::to_string(mesh.NumFaces()) + " faces)");
  }
  for (int i = 0; i < mesh.NumVertices(); ++i) {
    if (!mesh.vertices.row(i).allFinite()) {
      throw std::invalid_argument("RemeshByVoxels: vertex " + std::to_string(i) +
                                  " has a non-finite coordinate");
    }
  }
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.faces(f, k);
      if (v < 0 || v >= mesh.NumVertices()) {
        throw std::invalid_argument("RemeshByVoxels: face " + std::to_string(f) +
                                    " refers to vertex " + std::to_string(v) + " of " +
                                    std::to_string(mesh.NumVertices()));
      }
    }
  }
}

// The grid of one attempt: 0 free, 1 shell (near a triangle), 2 exterior.
struct Attempt {
  OccupancyGrid occupancy;
  long long num_enclosed = 0;  // solid voxels that are not shell
};

Attempt Voxelise(const TriangleMesh& mesh, const Eigen::Vector3d& lo,
                 const Eigen::Vector3d& hi, double spacing, int radius) {
  const double t = radius * spacing;
  const int pad = radius + 2;
  OccupancyGrid grid;
  grid.spacing = spacing;
  // Half a voxel off the bounding box, so that the faces of axis-aligned
  // inputs do not pass through voxel centres (ties).
  grid.origin = lo - (pad + 0.5) * spacing * Eigen::Vector3d::Ones();
  const Eigen::Vector3d size = hi - lo;
  grid.nx = static_cast<int>(std::ceil(size.x() / spacing)) + 2 * pad + 2;
  grid.ny = static_cast<int>(std::ceil(size.y() / spacing)) + 2 * pad + 2;
  grid.nz = static_cast<int>(std::ceil(size.z() / spacing)) + 2 * pad + 2;
  const int nx = grid.nx, ny = grid.ny, nz = grid.nz;
  const size_t sy = static_cast<size_t>(nx), sz = sy * ny;
  std::vector<uint8_t> state(sz * nz, 0);

  // The shell: voxel centres within t of a triangle.
  const double t2 = t * t;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0)).transpose();
    const Eigen::Vector3d b = mesh.vertices.row(mesh.faces(f, 1)).transpose();
    const Eigen::Vector3d c = mesh.vertices.row(mesh.faces(f, 2)).transpose();
    const Eigen::Vector3d box_lo = a.cwiseMin(b).cwiseMin(c).array() - t;
    const Eigen::Vector3d box_hi = a.cwiseMax(b).cwiseMax(c).array() + t;
    const Eigen::Vector3d first = ((box_lo - grid.origin) / spacing).array().ceil();
    const Eigen::Vector3d last = ((box_hi - grid.origin) / spacing).array().floor();
    const int i0 = std::max(0, static_cast<int>(first.x()));
    const int j0 = std::max(0, static_cast<int>(first.y()));
    const int k0 = std::max(0, static_cast<int>(first.z()));
    const int i1 = std::min(nx - 1, static_cast<int>(last.x()));
    const int j1 = std::min(ny - 1, static_cast<int>(last.y()));
    const int k1 = std::min(nz - 1, static_cast<int>(last.z()));
    Eigen::Vector3d normal = (b - a).cross(c - a);
    const double normal_length = normal.norm();
    const bool planar_test = normal_length > 0;
    if (planar_test) normal /= normal_length;
    for (int k = k0; k <= k1; ++k) {
      for (int j = j0; j <= j1; ++j) {
        for (int i = i0; i <= i1; ++i) {
          uint8_t& cell = state[i + j * sy + k * sz];
          if (cell) continue;
          const Eigen::Vector3d p = grid.origin + spacing * Eigen::Vector3d(i, j, k);
          if (planar_test && std::abs(normal.dot(p - a)) > t) continue;
          if (SquaredDistanceToTriangle(p, a, b, c) <= t2) cell = 1;
        }
      }
    }
  }

  // The exterior: flood from a corner (the padding is farther than t from
  // every triangle, so the whole border is free and connected).
  std::vector<size_t> stack = {0};
  state[0] = 2;
  while (!stack.empty()) {
    const size_t index = stack.back();
    stack.pop_back();
    const int i = static_cast<int>(index % sy);
    const int j = static_cast<int>((index / sy) % ny);
    const int k = static_cast<int>(index / sz);
    auto visit = [&](size_t next) {
      if (state[next] == 0) {
        state[next] = 2;
        stack.push_back(next);
      }
    };
    if (i > 0) visit(index - 1);
    if (i + 1 < nx) visit(index + 1);
    if (j > 0) visit(index - sy);
    if (j + 1 < ny) visit(index + sy);
    if (k > 0) visit(index - sz);
    if (k + 1 < nz) visit(index + sz);
  }

  // Erode the solid (not exterior) by t: keep the voxels farther than t
  // from every exterior voxel.
  Attempt attempt;
  std::vector<float> distance(state.size());
  for (size_t i = 0; i < state.size(); ++i) {
    distance[i] = state[i] == 2 ? 0.0f : std::numeric_limits<float>::infinity();
    attempt.num_enclosed += state[i] == 0;
  }
  SquaredDistanceTransform(&distance, nx, ny, nz);
  const float r2 = static_cast<float>(radius * radius) + 1e-3f;
  grid.occupied.assign(state.size(), 0);
  for (size_t i = 0; i < state.size(); ++i) grid.occupied[i] = distance[i] > r2;
  attempt.occupancy = std::move(grid);
  return attempt;
}

}  // namespace

bool VoxelRemeshOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why) *why = "voxel remesh: " + message;
    return false;
  };
  if (target_vertices < 100 || target_vertices > 2000000) {
    return fail("target_vertices must be in [100, 2000000], got " +
                std::to_string(target_vertices));
  }
  if (closing_radius < 1 || closing_radius > 16) {
    return fail("closing_radius must be in [1, 16] voxels, got " +
                std::to_string(closing_radius));
  }
  if (max_closing_radius < closing_radius || max_closing_radius > 64) {
    return fail("max_closing_radius must be in [closing_radius, 64] voxels, got " +
                std::to_string(max_closing_radius));
  }
  if (!std::isfinite(blur_sigma) || blur_sigma < 0 || blur_sigma > 4) {
    return fail("blur_sigma must be in [0, 4] voxels, got " + Number(blur_sigma));
  }
  if (smoothing_iterations < 0 || smoothing_iterations > 100) {
    return fail("smoothing_iterations must be in [0, 100], got " +
                std::to_string(smoothing_iterations));
  }
  if (max_voxels < 1000) {
    return fail("max_voxels must be at least 1000, got " + std::to_string(max_voxels));
  }
  return true;
}

VoxelRemeshResult RemeshByVoxels(const TriangleMesh& mesh, const VoxelRemeshOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("RemeshByVoxels: " + why);
  ValidateForRemesh(mesh);

  // Bounding box and area of the referenced vertices.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  double area = 0.0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0)).transpose();
    const Eigen::Vector3d b = mesh.vertices.row(mesh.faces(f, 1)).transpose();
    const Eigen::Vector3d c = mesh.vertices.row(mesh.faces(f, 2)).transpose();
    lo = lo.cwiseMin(a).cwiseMin(b).cwiseMin(c);
    hi = hi.cwiseMax(a).cwiseMax(b).cwiseMax(c);
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  if (!(area > 0) || !std::isfinite(area)) {
    throw std::invalid_argument("RemeshByVoxels: the mesh has no area (" +
                                std::to_string(mesh.NumFaces()) + " degenerate faces)");
  }
  double spacing = SpacingForVertexCount(area, static_cast<int>(std::lround(
                                                   options.target_vertices / kCollapseKeeps)));
  // Bound the grid (generously padded) by max_voxels.
  const Eigen::Vector3d size = hi - lo;
  auto num_voxels = [&](double s, int radius) {
    const double pad = 2 * (radius + 2) + 2;
    return (std::ceil(size.x() / s) + pad) * (std::ceil(size.y() / s) + pad) *
           (std::ceil(size.z() / s) + pad);
  };
  while (num_voxels(spacing, options.max_closing_radius) >
         static_cast<double>(options.max_voxels)) {
    spacing *= 1.1;
  }

  VoxelRemeshResult result;
  result.spacing = spacing;
  int radius = options.closing_radius;
  Attempt attempt = Voxelise(mesh, lo, hi, spacing, radius);
  while (attempt.num_enclosed == 0 && radius < options.max_closing_radius) {
    radius = std::min(2 * radius, options.max_closing_radius);
    attempt = Voxelise(mesh, lo, hi, spacing, radius);
  }
  result.closing_radius = radius;
  result.grid_size = {attempt.occupancy.nx, attempt.occupancy.ny, attempt.occupancy.nz};
  if (std::none_of(attempt.occupancy.occupied.begin(), attempt.occupancy.occupied.end(),
                   [](uint8_t o) { return o != 0; })) {
    return result;
  }

  SurfaceOptions surface;
  surface.collapse_edges_below = kCollapseBelow;
  surface.smoothing_iterations = options.smoothing_iterations;
  TriangleMesh extracted =
      ExtractSurface(OccupancyToField(attempt.occupancy, options.blur_sigma), surface);
  int num_components = 0;
  const std::vector<int> component = FaceComponents(extracted, &num_components);
  result.num_parts = num_components;
  if (num_components <= 1) {
    result.mesh = std::move(extracted);
    return result;
  }
  std::vector<int> faces_per_component(num_components, 0);
  for (int c : component) ++faces_per_component[c];
  const int largest = static_cast<int>(
      std::max_element(faces_per_component.begin(), faces_per_component.end()) -
      faces_per_component.begin());
  std::vector<bool> keep(component.size());
  for (size_t f = 0; f < component.size(); ++f) keep[f] = component[f] == largest;
  result.mesh = KeepFaces(extracted, keep);
  result.num_parts_dropped = num_components - 1;
  return result;
}

namespace {

// The corners of the faces with valid indices and a finite, positive area,
// each with a third of its face's area: the surface the frame is of.
struct WeightedCorners {
  std::vector<Eigen::Vector3d> points;
  std::vector<double> weights;
  double area = 0.0;
};

WeightedCorners SurfaceCorners(const TriangleMesh& mesh) {
  WeightedCorners corners;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    bool valid = true;
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.faces(f, k);
      valid = valid && v >= 0 && v < mesh.NumVertices();
    }
    if (!valid) continue;
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0)).transpose();
    const Eigen::Vector3d b = mesh.vertices.row(mesh.faces(f, 1)).transpose();
    const Eigen::Vector3d c = mesh.vertices.row(mesh.faces(f, 2)).transpose();
    const double area = 0.5 * (b - a).cross(c - a).norm();
    if (!(area > 0) || !std::isfinite(area)) continue;
    for (const Eigen::Vector3d* p : {&a, &b, &c}) {
      corners.points.push_back(*p);
      corners.weights.push_back(area / 3.0);
    }
    corners.area += area;
  }
  return corners;
}

// Third moment of the corners about `centre` along `axis`, per unit area.
double ThirdMoment(const WeightedCorners& corners, const Eigen::Vector3d& centre,
                   const Eigen::Vector3d& axis) {
  double sum = 0.0;
  for (size_t i = 0; i < corners.points.size(); ++i) {
    const double x = (corners.points[i] - centre).dot(axis);
    sum += corners.weights[i] * x * x * x;
  }
  return sum / corners.area;
}

// In the plane of u and v (orthonormal), the direction of the largest third
// moment: the maximum of f(t) = A c^3 + 3 B c^2 s + 3 C c s^2 + D s^3
// (c = cos t, s = sin t), found on 3600 samples and then exactly by
// bisection of f' between the samples that bracket it (the derivative
// crosses zero linearly, so the angle comes out to rounding, not to the
// square root of it as a search on f would). Returns the angle from u.
double AngleOfLargestThirdMoment(const WeightedCorners& corners, const Eigen::Vector3d& centre,
                                 const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  double a3 = 0, a2b = 0, ab2 = 0, b3 = 0;
  for (size_t i = 0; i < corners.points.size(); ++i) {
    const Eigen::Vector3d d = corners.points[i] - centre;
    const double a = d.dot(u), b = d.dot(v), w = corners.weights[i];
    a3 += w * a * a * a;
    a2b += w * a * a * b;
    ab2 += w * a * b * b;
    b3 += w * b * b * b;
  }
  auto f = [&](double t) {
    const double c = std::cos(t), s = std::sin(t);
    return a3 * c * c * c + 3 * a2b * c * c * s + 3 * ab2 * c * s * s + b3 * s * s * s;
  };
  auto derivative = [&](double t) {
    const double c = std::cos(t), s = std::sin(t);
    return -3 * a3 * c * c * s + 3 * a2b * (c * c * c - 2 * c * s * s) +
           3 * ab2 * (2 * c * c * s - s * s * s) + 3 * b3 * s * s * c;
  };
  constexpr int kSamples = 3600;
  const double step = 2 * kPi / kSamples;
  int best = 0;
  double best_value = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < kSamples; ++i) {
    const double value = f(i * step);
    if (value > best_value) {
      best_value = value;
      best = i;
    }
  }
  double lo = (best - 1) * step, hi = (best + 1) * step;
  if (!(derivative(lo) > 0 && derivative(hi) < 0)) return best * step;
  for (int iteration = 0; iteration < 200 && hi - lo > 0; ++iteration) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (derivative(mid) > 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

ShapeFrame ShapeFrameOf(const TriangleMesh& mesh) {
  ShapeFrame frame;
  const WeightedCorners corners = SurfaceCorners(mesh);
  if (!(corners.area > 0) || !std::isfinite(corners.area)) {
    // No surface: the identity at the centre of the finite vertices' box.
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (int v = 0; v < mesh.NumVertices(); ++v) {
      const Eigen::Vector3d p = mesh.vertices.row(v).transpose();
      if (!p.allFinite()) continue;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    if ((hi - lo).allFinite()) frame.centre = 0.5 * (lo + hi);
    frame.sign_rule = {"none", "none", "none"};
    return frame;
  }
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < corners.points.size(); ++i) {
    first += corners.weights[i] * corners.points[i];
  }
  frame.centre = first / corners.area;
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < corners.points.size(); ++i) {
    const Eigen::Vector3d d = corners.points[i] - frame.centre;
    second += corners.weights[i] * d * d.transpose();
  }
  second /= corners.area;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(second);
  // Decreasing second moment.
  Eigen::Vector3d moment;
  std::array<Eigen::Vector3d, 3> axis;
  for (int i = 0; i < 3; ++i) {
    moment[i] = std::max(solver.eigenvalues()[2 - i], 0.0);
    axis[i] = solver.eigenvectors().col(2 - i).normalized();
  }
  // Near-equal moments: the axes in their plane are whatever rounding makes
  // them; take the direction of the largest third moment in the plane.
  for (int i = 0; i < 2; ++i) {
    if (moment[i] - moment[i + 1] <= kShapeFrameTie * moment[i]) {
      const double angle =
          AngleOfLargestThirdMoment(corners, frame.centre, axis[i], axis[i + 1]);
      const Eigen::Vector3d u = std::cos(angle) * axis[i] + std::sin(angle) * axis[i + 1];
      const Eigen::Vector3d v = -std::sin(angle) * axis[i] + std::cos(angle) * axis[i + 1];
      axis[i] = u.normalized();
      axis[i + 1] = v.normalized();
      frame.tie_broken = true;
      break;
    }
  }
  // Signs: the two axes whose third moment is the largest fraction of
  // spread^3 point where it is positive; the third is their cross product,
  // a right-handed frame (a mirror-symmetric body's left-right axis has no
  // third moment to tell its sign).
  std::array<double, 3> skew;
  for (int i = 0; i < 3; ++i) {
    const double spread3 = std::pow(std::sqrt(moment[i]), 3);
    const double m3 = ThirdMoment(corners, frame.centre, axis[i]);
    if (m3 < 0) axis[i] = -axis[i];
    skew[i] = spread3 > 0 ? std::abs(m3) / spread3 : 0.0;
  }
  int weakest = 2;
  for (int i = 1; i >= 0; --i) {
    if (skew[i] < skew[weakest]) weakest = i;
  }
  const int next = (weakest + 1) % 3, after = (weakest + 2) % 3;
  axis[weakest] = axis[next].cross(axis[after]).normalized();
  for (int i = 0; i < 3; ++i) {
    frame.sign_rule[i] = i == weakest ? "right-handed" : "third moment";
    frame.rotation.col(i) = axis[i];
    frame.spread[i] = std::sqrt(moment[i]);
  }
  if (frame.spread[0] > 0 && std::isfinite(frame.spread[0])) {
    int exponent = 0;
    std::frexp(frame.spread[0], &exponent);
    frame.quantum = std::ldexp(1.0, exponent - 24);
  }
  return frame;
}

TriangleMesh ToShapeFrame(const TriangleMesh& mesh, const ShapeFrame& frame) {
  TriangleMesh result;
  result.faces = mesh.faces;
  result.vertices = (mesh.vertices.rowwise() - frame.centre.transpose()) * frame.rotation;
  if (frame.quantum > 0) {
    const double quantum = frame.quantum;
    result.vertices = result.vertices.unaryExpr(
        [quantum](double x) { return std::nearbyint(x / quantum) * quantum; });
  }
  return result;
}

TriangleMesh FromShapeFrame(const TriangleMesh& mesh, const ShapeFrame& frame) {
  TriangleMesh result;
  result.faces = mesh.faces;
  result.vertices = (mesh.vertices * frame.rotation.transpose()).rowwise() +
                    frame.centre.transpose();
  return result;
}

void FromShapeFrame(const ShapeFrame& frame, std::vector<Eigen::Vector3d>* points) {
  for (Eigen::Vector3d& p : *points) p = frame.rotation * p + frame.centre;
}

bool MeshPrepOptions::Check(std::string* why) const {
  if (target_vertices != 0 && target_vertices < 100) {
    if (why) {
      *why = "target_vertices must be 0 (never reduce) or at least 100, got " +
             std::to_string(target_vertices);
    }
    return false;
  }
  if (min_vertices < 0) {
    if (why) *why = "min_vertices must be >= 0, got " + std::to_string(min_vertices);
    return false;
  }
  DecimateOptions decimate_with_target = decimate;
  if (target_vertices > 0) decimate_with_target.target_vertices = target_vertices;
  if (!decimate_with_target.Check(why)) return false;
  VoxelRemeshOptions with_target = remesh;
  if (target_vertices > 0) with_target.target_vertices = target_vertices;
  return with_target.Check(why);
}

namespace {

// Vertices that some face uses (valid indices only): the size of the shape,
// which a file's unused or padding vertices would overstate.
int ReferencedVertices(const TriangleMesh& mesh) {
  std::vector<bool> used(static_cast<size_t>(mesh.NumVertices()), false);
  int count = 0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.faces(f, k);
      if (v >= 0 && v < mesh.NumVertices() && !used[v]) {
        used[v] = true;
        ++count;
      }
    }
  }
  return count;
}

// Genus (total over the parts; -1 when not closed and 2-manifold) and
// parts of a mesh.
struct Topology {
  int genus = -1;
  int parts = 0;
};

Topology TopologyOf(const TriangleMesh& mesh) {
  const MeshTopology analysis = AnalyzeMesh(mesh);
  Topology topology;
  topology.parts = analysis.num_components;
  if (analysis.IsClosedManifold() && analysis.num_degenerate_faces == 0) {
    topology.genus = (2 * analysis.num_components - analysis.euler_characteristic) / 2;
  }
  return topology;
}

std::string Describe(const Topology& topology) {
  return "genus " + std::to_string(topology.genus) + ", " + std::to_string(topology.parts) +
         (topology.parts == 1 ? " part" : " parts");
}

// True when the resized mesh keeps the input's topology and passes the
// preconditions; otherwise false with the reason in *why.
bool KeepsTopology(const TriangleMesh& resized, const Topology& input, const std::string& what,
                   std::string* why) {
  const Topology output = TopologyOf(resized);
  if (output.genus != input.genus || output.parts != input.parts) {
    *why = what + " changed the topology (" + Describe(input) + " -> " + Describe(output) + ")";
    return false;
  }
  const MeshPreconditions after = CheckSkeletonPreconditions(resized.vertices, resized.faces);
  if (!after.Ok()) {
    *why = what + " gave a mesh that is " + after.message;
    return false;
  }
  return true;
}

}  // namespace

PreparedMesh PrepareMeshForSkeleton(const TriangleMesh& mesh, const std::string& source,
                                    const MeshPrepOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);
  PreparedMesh prepared;
  prepared.input_vertices = mesh.NumVertices();
  prepared.input_faces = mesh.NumFaces();
  const MeshPreconditions check = CheckSkeletonPreconditions(mesh.vertices, mesh.faces);
  prepared.input_problem = check.Ok() ? "" : check.message;
  if (check.failed == MeshPrecondition::kEmpty) {
    throw std::invalid_argument(source + ": the mesh is " + check.message +
                                " (nothing to skeletonise)");
  }
  if (!check.Ok() && !options.repair) {
    throw std::invalid_argument(source + ": the mesh is " + check.message +
                                " (the skeleton needs a closed, 2-manifold, "
                                "single-component triangle mesh; repair is off)");
  }

  // Everything below that places vertices or samples space (the repair's
  // wrap, the voxels, the decimation's quadrics and ties) works on the mesh
  // in its own frame; the results are turned back into the input's.
  if (options.shape_frame) {
    prepared.frame = ShapeFrameOf(mesh);
  } else {
    prepared.frame.sign_rule = {"none", "none", "none"};
  }
  const ShapeFrame& frame = prepared.frame;
  auto to_frame = [&](const TriangleMesh& m) {
    return options.shape_frame ? ToShapeFrame(m, frame) : m;
  };
  auto from_frame = [&](const TriangleMesh& m) {
    return options.shape_frame ? FromShapeFrame(m, frame) : m;
  };

  // The mesh to resize, in the input's coordinates and in the frame.
  TriangleMesh usable;
  TriangleMesh usable_in_frame;
  bool have_usable = false;
  if (check.Ok()) {
    usable = mesh;
    have_usable = true;
  } else if (check.failed == MeshPrecondition::kUnreferencedVertex) {
    // The lightest repair: drop the unused vertices, then check again.
    TriangleMesh cleaned = KeepFaces(mesh, std::vector<bool>(mesh.NumFaces(), true));
    prepared.num_unreferenced_removed = mesh.NumVertices() - cleaned.NumVertices();
    if (CheckSkeletonPreconditions(cleaned.vertices, cleaned.faces).Ok()) {
      usable = std::move(cleaned);
      have_usable = true;
      prepared.repaired = true;
    }
  }
  if (have_usable) usable_in_frame = to_frame(usable);

  if (!have_usable) {
    // Repaired (RepairMeshForSkeleton: welds, hole filling, parts enclosed
    // or apart dropped, the rest merged) into a mesh that keeps the body,
    // refused when that loses more than kMaxLostAreaFraction of the
    // surface; then resized like any valid mesh.
    // In the input's coordinates: its exact steps (welds, unions of parts)
    // need the input's exact planes (a turned box is no longer flat to the
    // bit, and corefinement then cuts slivers).
    const Topology original = TopologyOf(mesh);
    MeshRepairResult repair =
        RepairMeshForSkeleton(mesh.vertices, mesh.faces, options.repair_options);
    try {
      ThrowIfRepairLostTooMuch(repair, source);
    } catch (const std::invalid_argument& error) {
      // "SOURCE: mesh repair ..." -> "SOURCE: the mesh is open (...); mesh repair ...".
      std::string message = error.what();
      const std::string prefix = source + ": ";
      if (message.rfind(prefix, 0) == 0) message = message.substr(prefix.size());
      throw std::invalid_argument(source + ": the mesh is " + check.message + "; " + message);
    }
    prepared.repaired = true;
    prepared.repair_summary = RepairSummary(repair);
    prepared.repair_steps = repair.steps;
    prepared.lost_area_fraction = repair.lost_area_fraction;
    prepared.num_parts_dropped = repair.parts_dropped;
    prepared.repair_seconds = repair.seconds;
    usable.vertices = std::move(repair.vertices);
    usable.faces = std::move(repair.faces);
    usable_in_frame = to_frame(usable);
    for (const TriangleMesh* repaired : {&usable, &usable_in_frame}) {
      const MeshPreconditions after =
          CheckSkeletonPreconditions(repaired->vertices, repaired->faces);
      if (!after.Ok()) {
        throw std::logic_error(source + ": internal error: the repaired mesh is " +
                               after.message);
      }
    }
    prepared.input_genus = original.genus;
    prepared.input_parts = original.parts;
  }

  {
    // The topology the resizing must keep: the input's, or the repair's.
    const Topology input = TopologyOf(usable);
    if (!prepared.repaired || prepared.num_unreferenced_removed > 0) {
      prepared.input_genus = input.genus;
      prepared.input_parts = input.parts;
    }
    prepared.mesh = usable;
    prepared.canonical_mesh = usable_in_frame;
    // A resized mesh is kept when both its copies keep the topology and
    // pass the preconditions.
    auto keeps = [&](const TriangleMesh& resized, const TriangleMesh& resized_in_frame,
                     const std::string& what, std::string* why_not) {
      return KeepsTopology(resized, input, what, why_not) &&
             (!options.shape_frame || KeepsTopology(resized_in_frame, input, what, why_not));
    };
    // Reduce by voxels when that keeps the topology (fast), else by edge
    // collapse; refine by subdivision. Collapse and subdivision keep the
    // topology by construction (voxels join parts closer than a voxel and
    // close handles).
    const bool reduce =
        options.target_vertices > 0 && usable.NumVertices() > options.target_vertices;
    const bool refine = !reduce && usable.NumVertices() < options.min_vertices;
    if (reduce && options.voxels_first) {
      VoxelRemeshOptions remesh = options.remesh;
      remesh.target_vertices = options.target_vertices;
      std::string why_not;
      try {
        VoxelRemeshResult rebuilt = RemeshByVoxels(usable_in_frame, remesh);
        if (rebuilt.mesh.NumFaces() == 0) {
          why_not = "the voxel re-extraction enclosed no volume";
        } else {
          TriangleMesh turned_back = from_frame(rebuilt.mesh);
          if (keeps(turned_back, rebuilt.mesh, "the voxel re-extraction", &why_not)) {
            prepared.reduced = reduce;
            prepared.refined = refine;
            prepared.method = "voxel remesh";
            prepared.mesh = std::move(turned_back);
            prepared.canonical_mesh = std::move(rebuilt.mesh);
            prepared.remesh_spacing = rebuilt.spacing;
            prepared.remesh_closing_radius = rebuilt.closing_radius;
            prepared.num_parts_dropped = rebuilt.num_parts_dropped;
          }
        }
      } catch (const std::invalid_argument& error) {
        why_not = std::string("the voxel re-extraction failed: ") + error.what();
      }
      if (prepared.method == "as is") prepared.fallback = why_not;
    }
    if ((reduce || refine) && prepared.method == "as is") {
      const std::string what = reduce ? "the decimation" : "the subdivision";
      TriangleMesh resized, resized_in_frame;
      std::string why_not;
      try {
        if (reduce) {
          // Decimated in the frame (same coordinates, same collapses, for
          // the mesh turned); the kept vertices keep their input positions.
          DecimateOptions decimate = options.decimate;
          decimate.target_vertices = options.target_vertices;
          std::vector<int> kept;
          resized_in_frame = DecimateMesh(usable_in_frame, decimate, &kept);
          resized.faces = resized_in_frame.faces;
          resized.vertices.resize(static_cast<int>(kept.size()), 3);
          for (size_t v = 0; v < kept.size(); ++v) {
            resized.vertices.row(static_cast<int>(v)) = usable.vertices.row(kept[v]);
          }
        } else {
          // Subdivision only looks at connectivity: the same faces in both,
          // each from its own corners.
          resized = SubdivideMesh(usable, options.min_vertices, options.subdivision);
          resized_in_frame =
              options.shape_frame
                  ? SubdivideMesh(usable_in_frame, options.min_vertices, options.subdivision)
                  : resized;
        }
      } catch (const std::invalid_argument& error) {
        // A face OpenMesh refuses, which the preconditions rule out.
        why_not = what + " failed: " + error.what();
      }
      if (why_not.empty() && keeps(resized, resized_in_frame, what, &why_not)) {
        prepared.reduced = reduce;
        prepared.refined = refine;
        prepared.method = reduce ? "decimated" : "subdivided";
        prepared.mesh = std::move(resized);
        prepared.canonical_mesh = std::move(resized_in_frame);
      } else {
        prepared.fallback += (prepared.fallback.empty() ? "" : "; ") + why_not + "; used as is";
      }
    }
    const Topology output = TopologyOf(prepared.mesh);
    prepared.output_genus = output.genus;
    prepared.output_parts = output.parts;
  }
  prepared.output_vertices = prepared.mesh.NumVertices();
  prepared.output_faces = prepared.mesh.NumFaces();
  prepared.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return prepared;
}

}  // namespace poseinit

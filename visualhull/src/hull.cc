// Copyright poseinit authors.
#include "poseinit/visualhull/hull.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "poseinit/core/disjoint_sets.h"
#include "poseinit/visualhull/camera_io.h"
#include "poseinit/visualhull/mesh_check.h"
#include "poseinit/visualhull/parallel.h"
#include "poseinit/visualhull/render.h"
#include "poseinit/visualhull/silhouette_set.h"

namespace poseinit {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

std::string ViewLabel(const CameraSet& cameras, size_t index) {
  const Camera& camera = cameras.cameras[index];
  std::string label = "view " + std::to_string(index);
  std::string details = camera.name;
  const std::string path = cameras.ImagePath(camera);
  if (!path.empty() && path != camera.name) {
    details += (details.empty() ? "" : ", ") + path;
  }
  if (!details.empty()) label += " (" + details + ")";
  return label;
}

std::string VectorText(const Eigen::Vector3d& v) {
  std::ostringstream out;
  out.precision(6);
  out << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return out.str();
}

// ---------------------------------------------------------------------------
// Views: projection and the summed-area table of the silhouette.

struct View {
  const Camera* camera = nullptr;
  const Mask* mask = nullptr;
  std::string label;
  bool distorted = false;
  Eigen::Matrix<double, 3, 4> projection;
  int width = 0;
  int height = 0;
  // Bounding rectangle of the foreground pixels, inclusive.
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
  // Summed-area table over that rectangle: sat[(y - y0 + 1) * (bw + 1) +
  // (x - x0 + 1)] is the number of foreground pixels in [x0, x] x [y0, y].
  int bw = 0;
  std::vector<int32_t> sat;

  // Foreground pixels in [xa, xb] x [ya, yb] (inclusive, inside the image).
  int64_t Count(int xa, int ya, int xb, int yb) const {
    xa = std::max(xa, x0);
    ya = std::max(ya, y0);
    xb = std::min(xb, x1);
    yb = std::min(yb, y1);
    if (xa > xb || ya > yb) return 0;
    const int stride = bw + 1;
    const int ax = xa - x0, ay = ya - y0, bx = xb - x0 + 1, by = yb - y0 + 1;
    return static_cast<int64_t>(sat[by * stride + bx]) - sat[ay * stride + bx] -
           sat[by * stride + ax] + sat[ay * stride + ax];
  }
};

void BuildTable(View* view) {
  const Mask& mask = *view->mask;
  int x0 = mask.width, y0 = mask.height, x1 = -1, y1 = -1;
  for (int y = 0; y < mask.height; ++y) {
    const uint8_t* row = &mask.pixels[static_cast<size_t>(y) * mask.width];
    int first = -1, last = -1;
    for (int x = 0; x < mask.width; ++x) {
      if (row[x]) {
        if (first < 0) first = x;
        last = x;
      }
    }
    if (first < 0) continue;
    x0 = std::min(x0, first);
    x1 = std::max(x1, last);
    y0 = std::min(y0, y);
    y1 = y;
  }
  view->x0 = x0;
  view->y0 = y0;
  view->x1 = x1;
  view->y1 = y1;
  if (x1 < 0) return;  // empty: reported by the caller
  view->bw = x1 - x0 + 1;
  const int bh = y1 - y0 + 1;
  const int stride = view->bw + 1;
  view->sat.assign(static_cast<size_t>(stride) * (bh + 1), 0);
  for (int y = 0; y < bh; ++y) {
    const uint8_t* row = &mask.pixels[static_cast<size_t>(y + y0) * mask.width + x0];
    int32_t* out = &view->sat[static_cast<size_t>(y + 1) * stride + 1];
    const int32_t* above = &view->sat[static_cast<size_t>(y) * stride + 1];
    int32_t run = 0;
    for (int x = 0; x < view->bw; ++x) {
      run += row[x] != 0;
      out[x] = above[x] + run;
    }
  }
}

// Fills view `index` (camera, mask, label, projection) without its table;
// returns why it cannot be used ("camera: ...", "no silhouette ..."), or ""
// when it can.
std::string PrepareView(const CameraSet& cameras, const std::vector<Mask>& masks, size_t index,
                        View* view) {
  const Camera& camera = cameras.cameras[index];
  const Mask& mask = masks[index];
  view->camera = &camera;
  view->mask = &mask;
  view->label = ViewLabel(cameras, index);
  std::string why;
  if (!camera.Check(&why)) return "camera: " + why;
  if (mask.width <= 0 || mask.height <= 0) {
    return "no silhouette (an empty mask; does the camera have its image?)";
  }
  if (mask.pixels.size() != static_cast<size_t>(mask.width) * mask.height) {
    return "inconsistent mask: " + std::to_string(mask.pixels.size()) + " pixels for " +
           SizeText(mask.width, mask.height);
  }
  if (mask.width != camera.width || mask.height != camera.height) {
    return "the silhouette is " + SizeText(mask.width, mask.height) +
           " pixels but the camera's image is " + SizeText(camera.width, camera.height);
  }
  view->width = camera.width;
  view->height = camera.height;
  view->projection = camera.ProjectionMatrix();
  view->distorted = false;
  for (double k : camera.distortion) view->distorted = view->distorted || k != 0.0;
  return "";
}

constexpr const char* kEmptySilhouette = "the silhouette is empty (no foreground pixel)";

void CheckViewCount(const CameraSet& cameras, const std::vector<Mask>& masks) {
  if (cameras.cameras.empty()) {
    throw std::invalid_argument("no views: the camera set has no camera");
  }
  if (masks.size() != cameras.cameras.size()) {
    throw std::invalid_argument(
        "no silhouette for every view: " + std::to_string(cameras.cameras.size()) +
        " cameras but " + std::to_string(masks.size()) + " masks");
  }
}

// Checks the views and builds their tables (views in parallel).
std::vector<View> PrepareViews(const CameraSet& cameras, const std::vector<Mask>& masks,
                               int num_threads) {
  CheckViewCount(cameras, masks);
  std::vector<View> views(cameras.cameras.size());
  for (size_t i = 0; i < views.size(); ++i) {
    const std::string problem = PrepareView(cameras, masks, i, &views[i]);
    if (!problem.empty()) throw std::invalid_argument(views[i].label + ": " + problem);
  }
  ParallelFor(static_cast<int64_t>(views.size()), num_threads, 1,
              [&](int64_t begin, int64_t end, int) {
                for (int64_t i = begin; i < end; ++i) BuildTable(&views[i]);
              });
  for (const View& view : views) {
    if (view.x1 < 0) throw std::invalid_argument(view.label + ": " + kEmptySilhouette);
  }
  return views;
}

// ---------------------------------------------------------------------------
// Carving.

enum class Decision : uint8_t { kReject, kPass, kMixed };
enum class Visibility : uint8_t { kAll, kNone, kSome };

struct BlockTest {
  Decision decision = Decision::kMixed;
  Visibility visibility = Visibility::kSome;
};

// A grid of voxel centres origin + spacing * (i, j, k), with each view's
// projection of it precomputed: P [origin + spacing * (a, b, c); 1] =
// base + a * step_x + b * step_y + c * step_z.
struct CarveGrid {
  int n[3] = {0, 0, 0};
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double spacing = 1.0;
  std::vector<Eigen::Vector3d> base, step_x, step_y, step_z;

  Eigen::Vector3d World(double a, double b, double c) const {
    return origin + spacing * Eigen::Vector3d(a, b, c);
  }
};

struct CarveSettings {
  OutsidePolicy outside = OutsidePolicy::kEmpty;
  int min_views = 1;
  // Conservative: blocks are the voxels' cubes, and a single voxel is kept
  // unless rejected (working-volume search). Otherwise blocks are the boxes
  // of the voxel centres and single voxels are tested exactly.
  bool conservative = false;
  int block_levels = 4;
  int num_threads = 1;
  // Views that may reject a voxel (see HullOptions::max_misses).
  int max_misses = 0;
  // The views carved with, ascending (empty: all).
  std::vector<int> used;
};

struct CarveStats {
  int64_t occupied = 0;
  int64_t block_tests = 0;
  int64_t voxel_tests = 0;
};

inline int PixelIndex(double coordinate) {
  // The pixel whose square [x - 0.5, x + 0.5) contains the coordinate, kept
  // in int range.
  const double shifted = std::floor(coordinate + 0.5);
  return static_cast<int>(std::max(-1.0e9, std::min(1.0e9, shifted)));
}

// 1 foreground, 0 background, -1 outside the image or behind the camera.
inline int ClassifyPoint(const View& view, const CarveGrid& grid, int v, int i, int j,
                         int k) {
  double u, w;
  if (!view.distorted) {
    const Eigen::Vector3d q =
        grid.base[v] + i * grid.step_x[v] + j * grid.step_y[v] + k * grid.step_z[v];
    if (!(q.z() > 0)) return -1;
    u = q.x() / q.z();
    w = q.y() / q.z();
  } else {
    const Eigen::Vector3d world = grid.World(i, j, k);
    if (!(view.camera->ToCamera(world).z() > 0)) return -1;
    const Eigen::Vector2d p = view.camera->Project(world);
    u = p.x();
    w = p.y();
  }
  if (!std::isfinite(u) || !std::isfinite(w)) return -1;
  const int x = PixelIndex(u), y = PixelIndex(w);
  if (x < 0 || y < 0 || x >= view.width || y >= view.height) return -1;
  return view.mask->pixels[static_cast<size_t>(y) * view.width + x] ? 1 : 0;
}

// The block of points origin + spacing * (a, b, c), lo <= (a, b, c) <= hi
// (index units), in view v.
BlockTest ClassifyBlock(const View& view, const CarveGrid& grid, int v,
                        const double lo[3], const double hi[3],
                        OutsidePolicy outside) {
  const bool empty_outside = outside == OutsidePolicy::kEmpty;
  double zmin = std::numeric_limits<double>::infinity();
  double zmax = -zmin;
  double umin = zmin, umax = -zmin, vmin = zmin, vmax = -zmin;
  auto add = [&](double z, double u, double w) {
    zmin = std::min(zmin, z);
    zmax = std::max(zmax, z);
    if (z > 0) {
      umin = std::min(umin, u);
      umax = std::max(umax, u);
      vmin = std::min(vmin, w);
      vmax = std::max(vmax, w);
    }
  };
  double pad = 1e-7;
  if (!view.distorted) {
    for (int corner = 0; corner < 8; ++corner) {
      const double a = corner & 1 ? hi[0] : lo[0];
      const double b = corner & 2 ? hi[1] : lo[1];
      const double c = corner & 4 ? hi[2] : lo[2];
      const Eigen::Vector3d q =
          grid.base[v] + a * grid.step_x[v] + b * grid.step_y[v] + c * grid.step_z[v];
      add(q.z(), q.x() / q.z(), q.y() / q.z());
    }
  } else {
    for (int s = 0; s < 27; ++s) {
      const double t[3] = {(s % 3) / 2.0, ((s / 3) % 3) / 2.0, (s / 9) / 2.0};
      const Eigen::Vector3d world = grid.World(lo[0] + t[0] * (hi[0] - lo[0]),
                                               lo[1] + t[1] * (hi[1] - lo[1]),
                                               lo[2] + t[2] * (hi[2] - lo[2]));
      const double z = view.camera->ToCamera(world).z();
      const Eigen::Vector2d p =
          z > 0 ? view.camera->Project(world) : Eigen::Vector2d(0, 0);
      if (z > 0 && !p.allFinite()) {
        return {Decision::kMixed, Visibility::kSome};
      }
      add(z, p.x(), p.y());
    }
    pad = 2.0 + 0.1 * std::max(umax - umin, vmax - vmin);
  }
  if (!(zmax > 0)) {
    // Wholly behind the camera: outside the image.
    return {empty_outside ? Decision::kReject : Decision::kPass, Visibility::kNone};
  }
  if (!(zmin > 0)) return {Decision::kMixed, Visibility::kSome};
  const int xa = PixelIndex(umin - pad), xb = PixelIndex(umax + pad);
  const int ya = PixelIndex(vmin - pad), yb = PixelIndex(vmax + pad);
  const int cxa = std::max(xa, 0), cxb = std::min(xb, view.width - 1);
  const int cya = std::max(ya, 0), cyb = std::min(yb, view.height - 1);
  if (cxa > cxb || cya > cyb) {
    return {empty_outside ? Decision::kReject : Decision::kPass, Visibility::kNone};
  }
  const bool inside = cxa == xa && cxb == xb && cya == ya && cyb == yb;
  const Visibility visibility = inside ? Visibility::kAll : Visibility::kSome;
  const int64_t foreground = view.Count(cxa, cya, cxb, cyb);
  const int64_t area = static_cast<int64_t>(cxb - cxa + 1) * (cyb - cya + 1);
  if (foreground == 0) {
    if (empty_outside || inside) return {Decision::kReject, visibility};
    return {Decision::kMixed, visibility};
  }
  if (foreground == area) {
    if (!empty_outside || inside) return {Decision::kPass, visibility};
    return {Decision::kMixed, visibility};
  }
  return {Decision::kMixed, visibility};
}

class Carver {
 public:
  Carver(const std::vector<View>& views, const CarveGrid& grid,
         const CarveSettings& settings, uint8_t* occupied)
      : views_(views), grid_(grid), settings_(settings), occupied_(occupied) {}

  CarveStats Run() {
    const int top = 1 << settings_.block_levels;
    const int blocks[3] = {(grid_.n[0] + top - 1) / top, (grid_.n[1] + top - 1) / top,
                           (grid_.n[2] + top - 1) / top};
    const int64_t num_blocks = static_cast<int64_t>(blocks[0]) * blocks[1] * blocks[2];
    const int num_views = static_cast<int>(views_.size());
    std::vector<CarveStats> stats(settings_.num_threads);
    std::vector<std::vector<int>> work(settings_.num_threads);
    // With one voxel per block (the reference), hand out whole rows.
    const int64_t grain = top == 1 ? grid_.n[0] : 1;
    ParallelFor(num_blocks, settings_.num_threads, grain,
                [&](int64_t begin, int64_t end, int thread) {
                  std::vector<int>& buffer = work[thread];
                  buffer.resize(static_cast<size_t>(settings_.block_levels + 2) * num_views);
                  int num_used = num_views;
                  if (settings_.used.empty()) {
                    for (int v = 0; v < num_views; ++v) buffer[v] = v;
                  } else {
                    num_used = static_cast<int>(settings_.used.size());
                    std::copy(settings_.used.begin(), settings_.used.end(), buffer.begin());
                  }
                  for (int64_t b = begin; b < end; ++b) {
                    const int bi = static_cast<int>(b % blocks[0]);
                    const int bj = static_cast<int>((b / blocks[0]) % blocks[1]);
                    const int bk = static_cast<int>(b / (static_cast<int64_t>(blocks[0]) * blocks[1]));
                    Block(bi * top, bj * top, bk * top, top, buffer.data(), num_used, 0, 0, 0,
                          buffer.data(), &stats[thread]);
                  }
                });
    CarveStats total;
    for (const CarveStats& s : stats) {
      total.occupied += s.occupied;
      total.block_tests += s.block_tests;
      total.voxel_tests += s.voxel_tests;
    }
    return total;
  }

 private:
  void Fill(int i0, int j0, int k0, int i1, int j1, int k1, CarveStats* stats) {
    const size_t nx = grid_.n[0], ny = grid_.n[1];
    for (int k = k0; k <= k1; ++k) {
      for (int j = j0; j <= j1; ++j) {
        std::memset(occupied_ + i0 + nx * (j + ny * k), 1, i1 - i0 + 1);
      }
    }
    stats->occupied += static_cast<int64_t>(i1 - i0 + 1) * (j1 - j0 + 1) * (k1 - k0 + 1);
  }

  // `active` lists the views still to be tested; `seen_all` and `seen_none`
  // count the views already decided to see all, or none, of the block, and
  // `misses` those that rejected all of it (at most max_misses may).
  // `buffer` holds the active lists of the levels below.
  void Block(int i0, int j0, int k0, int size, const int* active, int num_active,
             int seen_all, int seen_none, int misses, int* buffer, CarveStats* stats) {
    const int i1 = std::min(i0 + size, grid_.n[0]) - 1;
    const int j1 = std::min(j0 + size, grid_.n[1]) - 1;
    const int k1 = std::min(k0 + size, grid_.n[2]) - 1;
    if (i0 > i1 || j0 > j1 || k0 > k1) return;
    const bool occupied_outside = settings_.outside == OutsidePolicy::kOccupied;
    const int num_views = static_cast<int>(views_.size());
    const int num_used =
        settings_.used.empty() ? num_views : static_cast<int>(settings_.used.size());
    const bool single = i0 == i1 && j0 == j1 && k0 == k1;
    if (single && !settings_.conservative) {
      ++stats->voxel_tests;
      int seen = seen_all;
      for (int a = 0; a < num_active; ++a) {
        const int v = active[a];
        const int c = ClassifyPoint(views_[v], grid_, v, i0, j0, k0);
        if (c == 0 || (c < 0 && !occupied_outside)) {
          if (++misses > settings_.max_misses) return;
        } else if (c > 0) {
          ++seen;
        }
      }
      if (occupied_outside && seen < settings_.min_views) return;
      occupied_[i0 + static_cast<size_t>(grid_.n[0]) * (j0 + static_cast<size_t>(grid_.n[1]) * k0)] = 1;
      ++stats->occupied;
      return;
    }
    if (size == 2 && !settings_.conservative) {
      // Testing a 2x2x2 block as a whole costs as much as testing its voxels.
      for (int child = 0; child < 8; ++child) {
        Block(i0 + (child & 1), j0 + ((child >> 1) & 1), k0 + ((child >> 2) & 1), 1, active,
              num_active, seen_all, seen_none, misses, buffer, stats);
      }
      return;
    }
    if (!single) ++stats->block_tests;
    const double half = settings_.conservative ? 0.5 : 0.0;
    const double lo[3] = {i0 - half, j0 - half, k0 - half};
    const double hi[3] = {i1 + half, j1 + half, k1 + half};
    int* next = buffer + num_views;
    int num_next = 0;
    for (int a = 0; a < num_active; ++a) {
      const int v = active[a];
      const BlockTest test = ClassifyBlock(views_[v], grid_, v, lo, hi, settings_.outside);
      if (test.decision == Decision::kReject) {
        if (++misses > settings_.max_misses) return;
        continue;
      }
      if (test.decision == Decision::kPass && test.visibility != Visibility::kSome) {
        if (test.visibility == Visibility::kAll) {
          ++seen_all;
        } else {
          ++seen_none;
        }
        continue;
      }
      next[num_next++] = v;
    }
    // Views that rejected the block cannot see it either.
    if (occupied_outside && num_used - seen_none - misses < settings_.min_views) return;
    if (num_next == 0 || single) {
      // Every view accepts the whole block (or, conservatively, a cell that no
      // view rejects).
      Fill(i0, j0, k0, i1, j1, k1, stats);
      return;
    }
    const int half_size = size / 2;
    for (int child = 0; child < 8; ++child) {
      Block(i0 + (child & 1 ? half_size : 0), j0 + (child & 2 ? half_size : 0),
            k0 + (child & 4 ? half_size : 0), half_size, next, num_next, seen_all,
            seen_none, misses, next, stats);
    }
  }

  const std::vector<View>& views_;
  const CarveGrid& grid_;
  const CarveSettings& settings_;
  uint8_t* occupied_;
};

CarveGrid MakeCarveGrid(const std::vector<View>& views, const int n[3],
                        const Eigen::Vector3d& origin, double spacing) {
  CarveGrid grid;
  for (int a = 0; a < 3; ++a) grid.n[a] = n[a];
  grid.origin = origin;
  grid.spacing = spacing;
  for (const View& view : views) {
    const Eigen::Matrix<double, 3, 4>& p = view.projection;
    grid.base.push_back(p.leftCols<3>() * origin + p.col(3));
    grid.step_x.push_back(spacing * p.col(0));
    grid.step_y.push_back(spacing * p.col(1));
    grid.step_z.push_back(spacing * p.col(2));
  }
  return grid;
}

// A grid of voxels of `spacing` centred on `box`, covering it.
void GridForBox(const Eigen::AlignedBox3d& box, double spacing, int n[3],
                Eigen::Vector3d* origin) {
  const Eigen::Vector3d size = box.sizes();
  for (int a = 0; a < 3; ++a) {
    const double cells = std::ceil(size[a] / spacing - 1e-9);
    n[a] = static_cast<int>(std::max(1.0, std::min(cells, 1.0e9)));
  }
  const Eigen::Vector3d counts(n[0], n[1], n[2]);
  *origin = box.center() - 0.5 * spacing * (counts - Eigen::Vector3d::Ones());
}

// ---------------------------------------------------------------------------
// The working volume.

// A convex polyhedron as its faces' polygons.
using Polygon = std::vector<Eigen::Vector3d>;

std::vector<Polygon> BoxPolyhedron(const Eigen::AlignedBox3d& box) {
  const Eigen::Vector3d lo = box.min(), hi = box.max();
  auto corner = [&](int c) {
    return Eigen::Vector3d(c & 1 ? hi.x() : lo.x(), c & 2 ? hi.y() : lo.y(),
                           c & 4 ? hi.z() : lo.z());
  };
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  std::vector<Polygon> polygons;
  for (const auto& face : faces) {
    polygons.push_back({corner(face[0]), corner(face[1]), corner(face[2]), corner(face[3])});
  }
  return polygons;
}

// Keeps the part where normal . x + offset >= 0 (normal of unit length).
void ClipPolyhedron(const Eigen::Vector3d& normal, double offset, double eps,
                    std::vector<Polygon>* polyhedron) {
  std::vector<Polygon> result;
  std::vector<Eigen::Vector3d> cap;
  for (const Polygon& polygon : *polyhedron) {
    Polygon clipped;
    const size_t n = polygon.size();
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d& p = polygon[i];
      const Eigen::Vector3d& q = polygon[(i + 1) % n];
      const double sp = normal.dot(p) + offset, sq = normal.dot(q) + offset;
      if (sp >= -eps) clipped.push_back(p);
      if (std::abs(sp) <= eps) cap.push_back(p);
      if ((sp > eps && sq < -eps) || (sp < -eps && sq > eps)) {
        const Eigen::Vector3d x = p + (sp / (sp - sq)) * (q - p);
        clipped.push_back(x);
        cap.push_back(x);
      }
    }
    if (clipped.size() >= 3) result.push_back(std::move(clipped));
  }
  if (cap.size() >= 3) {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : cap) centre += p;
    centre /= static_cast<double>(cap.size());
    const Eigen::Vector3d e1 = normal.unitOrthogonal(), e2 = normal.cross(e1);
    std::sort(cap.begin(), cap.end(), [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      return std::atan2((a - centre).dot(e2), (a - centre).dot(e1)) <
             std::atan2((b - centre).dot(e2), (b - centre).dot(e1));
    });
    Polygon face;
    for (const Eigen::Vector3d& p : cap) {
      if (face.empty() || (p - face.back()).norm() > eps) face.push_back(p);
    }
    if (face.size() >= 3) result.push_back(std::move(face));
  }
  *polyhedron = std::move(result);
}

// Bounds of the silhouette's bounding rectangle in normalised camera
// coordinates (x/z, y/z), and which of its sides (left, right, top, bottom)
// constrain.
struct ConeBounds {
  double lo[2] = {0, 0};
  double hi[2] = {0, 0};
  bool use_lo[2] = {true, true};
  bool use_hi[2] = {true, true};
};

ConeBounds SilhouetteCone(const View& view, OutsidePolicy outside) {
  const Camera& camera = *view.camera;
  const double xa = view.x0 - 0.5, xb = view.x1 + 0.5;
  const double ya = view.y0 - 0.5, yb = view.y1 + 0.5;
  ConeBounds cone;
  if (!view.distorted) {
    cone.lo[0] = (xa - camera.cx) / camera.fx;
    cone.hi[0] = (xb - camera.cx) / camera.fx;
    cone.lo[1] = (ya - camera.cy) / camera.fy;
    cone.hi[1] = (yb - camera.cy) / camera.fy;
  } else {
    // The rectangle's boundary undistorted; its bounding box bounds the
    // undistorted rectangle (a homeomorphism maps boundary to boundary).
    double lo[2] = {std::numeric_limits<double>::infinity(),
                    std::numeric_limits<double>::infinity()};
    double hi[2] = {-lo[0], -lo[1]};
    const int samples = 64;
    for (int s = 0; s <= samples; ++s) {
      const double t = static_cast<double>(s) / samples;
      const Eigen::Vector2d points[4] = {{xa + t * (xb - xa), ya}, {xa + t * (xb - xa), yb},
                                         {xa, ya + t * (yb - ya)}, {xb, ya + t * (yb - ya)}};
      for (const Eigen::Vector2d& pixel : points) {
        const Eigen::Vector3d x = camera.BackProject(pixel, 1.0);
        const Eigen::Vector3d c = camera.ToCamera(x);
        if (!c.allFinite() || !(c.z() > 0)) continue;
        for (int a = 0; a < 2; ++a) {
          lo[a] = std::min(lo[a], c[a] / c.z());
          hi[a] = std::max(hi[a], c[a] / c.z());
        }
      }
    }
    for (int a = 0; a < 2; ++a) {
      const double margin = 0.01 * (hi[a] - lo[a]) + 1e-9;
      cone.lo[a] = lo[a] - margin;
      cone.hi[a] = hi[a] + margin;
      if (!std::isfinite(lo[a]) || !std::isfinite(hi[a])) {
        cone.use_lo[a] = cone.use_hi[a] = false;
      }
    }
  }
  if (outside == OutsidePolicy::kOccupied) {
    if (view.x0 == 0) cone.use_lo[0] = false;
    if (view.x1 == view.width - 1) cone.use_hi[0] = false;
    if (view.y0 == 0) cone.use_lo[1] = false;
    if (view.y1 == view.height - 1) cone.use_hi[1] = false;
  }
  return cone;
}

// The half-spaces normal . x + offset >= 0 (normals of unit length, world
// coordinates) of a view's cone: in front of the camera, and inside the
// rectangle `cone`.
struct HalfSpace {
  Eigen::Vector3d normal;
  double offset = 0;
};

std::vector<HalfSpace> ConeHalfSpaces(const View& view, const ConeBounds& cone) {
  const Eigen::Matrix3d& r = view.camera->camera_from_world_rotation;
  const Eigen::Vector3d& t = view.camera->camera_from_world_translation;
  // Planes a . x_camera >= 0 with x_camera = R x + t.
  std::vector<Eigen::Vector3d> planes = {Eigen::Vector3d(0, 0, 1)};
  for (int a = 0; a < 2; ++a) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e[a] = 1;
    if (cone.use_lo[a]) planes.push_back(e - cone.lo[a] * Eigen::Vector3d::UnitZ());
    if (cone.use_hi[a]) planes.push_back(cone.hi[a] * Eigen::Vector3d::UnitZ() - e);
  }
  std::vector<HalfSpace> spaces;
  for (const Eigen::Vector3d& plane : planes) {
    HalfSpace space;
    space.normal = r.transpose() * plane;
    space.offset = plane.dot(t);
    const double norm = space.normal.norm();
    space.normal /= norm;
    space.offset /= norm;
    spaces.push_back(space);
  }
  return spaces;
}

// The large box the cones are clipped from: 1000 times the cameras' spread
// around their centroid.
Eigen::AlignedBox3d StartBox(const std::vector<Eigen::Vector3d>& centres) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& centre : centres) centroid += centre;
  centroid /= static_cast<double>(centres.size());
  double spread = 0;
  for (const Eigen::Vector3d& centre : centres) {
    spread = std::max(spread, (centre - centroid).norm());
  }
  // Cameras in one point: scale by their distance from the world origin.
  if (!(spread > 0)) spread = std::max(1e-3, centroid.norm());
  const double half = 1000.0 * spread;
  return Eigen::AlignedBox3d(centroid - Eigen::Vector3d::Constant(half),
                             centroid + Eigen::Vector3d::Constant(half));
}

Eigen::AlignedBox3d PolyhedronBox(const std::vector<Polygon>& polyhedron) {
  Eigen::AlignedBox3d box;
  box.setEmpty();
  for (const Polygon& polygon : polyhedron) {
    for (const Eigen::Vector3d& p : polygon) box.extend(p);
  }
  return box;
}

// True when `box` reaches within a margin of the faces of `start` (the cones
// clipped from it do not bound a volume).
bool ReachesStart(const Eigen::AlignedBox3d& box, const Eigen::AlignedBox3d& start) {
  const double margin = 1e-6 * 0.5 * start.sizes().maxCoeff();
  for (int a = 0; a < 3; ++a) {
    if (box.min()[a] < start.min()[a] + margin || box.max()[a] > start.max()[a] - margin) {
      return true;
    }
  }
  return false;
}

constexpr const char* kSeeCamerasCheck = "; see poseinit cameras check VIEWS";

// The box of the intersection of the silhouettes' bounding cones.
// Views with `left_out[v]` set are not used (all are when it is empty).
// With `empty` given, cones that share no volume set it and give an empty
// box instead of throwing.
Eigen::AlignedBox3d IntersectCones(const std::vector<View>& views, OutsidePolicy outside,
                                   const std::vector<bool>& left_out = {},
                                   bool* empty = nullptr) {
  std::vector<Eigen::Vector3d> centres;
  for (const View& view : views) centres.push_back(view.camera->Center());
  const Eigen::AlignedBox3d start = StartBox(centres);
  const double eps = 1e-12 * 0.5 * start.sizes().maxCoeff();
  std::vector<Polygon> polyhedron = BoxPolyhedron(start);
  for (size_t v = 0; v < views.size(); ++v) {
    if (!left_out.empty() && left_out[v]) continue;
    const View& view = views[v];
    for (const HalfSpace& space : ConeHalfSpaces(view, SilhouetteCone(view, outside))) {
      ClipPolyhedron(space.normal, space.offset, eps, &polyhedron);
      if (polyhedron.empty() && empty != nullptr) {
        *empty = true;
        Eigen::AlignedBox3d none;
        none.setEmpty();
        return none;
      }
      if (polyhedron.empty()) {
        throw std::invalid_argument(
            "hull is empty: the silhouette cone of " + view.label +
            (v == 0 ? std::string(" is empty")
                    : " shares no volume with those of views 0 to " + std::to_string(v - 1)) +
            kSeeCamerasCheck);
      }
    }
  }
  const Eigen::AlignedBox3d box = PolyhedronBox(polyhedron);
  if (ReachesStart(box, start)) {
    const size_t used = left_out.empty() ? views.size()
                                         : static_cast<size_t>(std::count(
                                               left_out.begin(), left_out.end(), false));
    throw std::invalid_argument(
        "the silhouettes' cones do not bound a volume (" + std::to_string(used) + " view" +
        (used == 1 ? "" : "s") + (used == 1 ? "" : ", nearly parallel") +
        "): give a bounding box");
  }
  return box;
}

// The box of the points inside the silhouette cones of all views but at
// most `max_misses`: the union, over every way of leaving that many views
// out, of the others' IntersectCones (a part that one silhouette missed is
// then inside the working volume). Ways whose cones share no volume add
// nothing; one whose cones do not bound a volume throws (that hull is
// unbounded: give a bounding box), as do more than 5000 ways.
Eigen::AlignedBox3d IntersectConesAllowingMisses(const std::vector<View>& views,
                                                 OutsidePolicy outside, int max_misses) {
  if (max_misses <= 0) return IntersectCones(views, outside);
  const int n = static_cast<int>(views.size());
  double ways = 1;
  for (int i = 0; i < max_misses; ++i) ways = ways * (n - i) / (i + 1);
  if (ways > 5000) {
    throw std::invalid_argument("hull options: max_misses " + std::to_string(max_misses) +
                                " of " + std::to_string(n) +
                                " views leaves too many ways to bound the volume: give a "
                                "bounding box");
  }
  std::vector<int> left_out(max_misses);
  std::iota(left_out.begin(), left_out.end(), 0);
  Eigen::AlignedBox3d box;
  box.setEmpty();
  while (true) {
    std::vector<bool> skip(n, false);
    for (const int v : left_out) skip[v] = true;
    bool empty = false;
    const Eigen::AlignedBox3d part = IntersectCones(views, outside, skip, &empty);
    if (!empty) box.extend(part);
    // The next combination, in lexicographic order.
    int i = max_misses - 1;
    while (i >= 0 && left_out[i] == n - max_misses + i) --i;
    if (i < 0) break;
    ++left_out[i];
    for (int j = i + 1; j < max_misses; ++j) left_out[j] = left_out[j - 1] + 1;
  }
  if (box.isEmpty()) {
    throw std::invalid_argument("hull is empty: no " + std::to_string(n - max_misses) + " of the " +
                                std::to_string(n) + " silhouette cones share a volume" + kSeeCamerasCheck);
  }
  return box;
}

// Shrinks `box` to the cells of a conservative carve (see hull.h).
Eigen::AlignedBox3d ShrinkToHull(const std::vector<View>& views, Eigen::AlignedBox3d box,
                                 const HullOptions& options, int num_threads) {
  CarveSettings settings;
  settings.outside = options.outside;
  settings.min_views = options.min_views;
  settings.conservative = true;
  settings.block_levels = 3;
  settings.num_threads = num_threads;
  settings.max_misses = options.max_misses;
  for (int iteration = 0; iteration < 6; ++iteration) {
    // A coarse first pass, then 64 cells along the longest side.
    const double cell = box.sizes().maxCoeff() / (iteration == 0 ? 32.0 : 64.0);
    int n[3];
    Eigen::Vector3d origin;
    GridForBox(box, cell, n, &origin);
    const CarveGrid grid = MakeCarveGrid(views, n, origin, cell);
    std::vector<uint8_t> kept(static_cast<size_t>(n[0]) * n[1] * n[2], 0);
    Carver(views, grid, settings, kept.data()).Run();
    int lo[3] = {n[0], n[1], n[2]}, hi[3] = {-1, -1, -1};
    for (int k = 0; k < n[2]; ++k) {
      for (int j = 0; j < n[1]; ++j) {
        const uint8_t* row = &kept[static_cast<size_t>(n[0]) * (j + static_cast<size_t>(n[1]) * k)];
        for (int i = 0; i < n[0]; ++i) {
          if (!row[i]) continue;
          lo[0] = std::min(lo[0], i);
          hi[0] = std::max(hi[0], i);
          lo[1] = std::min(lo[1], j);
          hi[1] = std::max(hi[1], j);
          lo[2] = std::min(lo[2], k);
          hi[2] = std::max(hi[2], k);
        }
      }
    }
    if (hi[0] < 0) {
      throw std::invalid_argument(
          std::string("hull is empty: the silhouettes' cones share no volume (no region "
                      "projects into every silhouette") +
          (options.max_misses > 0 ? " but " + std::to_string(options.max_misses) : "") + ")" +
          kSeeCamerasCheck);
    }
    Eigen::AlignedBox3d next(grid.World(lo[0] - 0.5, lo[1] - 0.5, lo[2] - 0.5),
                             grid.World(hi[0] + 0.5, hi[1] + 0.5, hi[2] + 0.5));
    next = next.intersection(box);
    const double before = box.sizes().maxCoeff(), after = next.sizes().maxCoeff();
    const double volume_ratio = next.volume() / box.volume();
    box = next;
    // Past the coarse pass, stop once a pass gains less than about three cells.
    if (iteration > 0 && after > 0.95 * before && volume_ratio > 0.85) break;
  }
  return box;
}

// ---------------------------------------------------------------------------
// The distance field and the surface.

constexpr float kFar = 1e30f;

// Lower envelope of the parabolas (x - t)^2 + f[t], t = 0 .. m - 1 (f[t] ==
// kFar: none), evaluated at the ascending positions x[q] (line units).
// `stride_in` and `stride_out` step through f and out.
void EnvelopeLine(const float* f, int m, int64_t stride_in, const double* x, int count,
                  float* out, int64_t stride_out, std::vector<int>* v_buffer,
                  std::vector<double>* z_buffer) {
  std::vector<int>& v = *v_buffer;
  std::vector<double>& z = *z_buffer;
  v.resize(m);
  z.resize(m + 1);
  int k = -1;
  for (int t = 0; t < m; ++t) {
    const double ft = f[t * stride_in];
    if (ft >= kFar) continue;
    if (k < 0) {
      k = 0;
      v[0] = t;
      z[0] = -std::numeric_limits<double>::infinity();
      z[1] = std::numeric_limits<double>::infinity();
      continue;
    }
    for (;;) {
      const int p = v[k];
      const double s = ((ft + double(t) * t) - (double(f[p * stride_in]) + double(p) * p)) /
                       (2.0 * (t - p));
      if (s <= z[k] && k > 0) {
        --k;
        continue;
      }
      if (s <= z[k]) {
        // k == 0 and z[0] is -inf: unreachable, kept for safety.
        v[0] = t;
        z[1] = std::numeric_limits<double>::infinity();
        break;
      }
      ++k;
      v[k] = t;
      z[k] = s;
      z[k + 1] = std::numeric_limits<double>::infinity();
      break;
    }
  }
  if (k < 0) {
    for (int q = 0; q < count; ++q) out[q * stride_out] = kFar;
    return;
  }
  int j = 0;
  for (int q = 0; q < count; ++q) {
    while (j < k && z[j + 1] < x[q]) ++j;
    const double d = x[q] - v[j];
    out[q * stride_out] = static_cast<float>(d * d + f[v[j] * stride_in]);
  }
}

struct Axis {
  // Sample q sits at first + q * step (fine voxel index units).
  double first = 0;
  double step = 1;
  int count = 0;
  // The lattice range of the distance transform: [lo, hi], a layer of free
  // voxels around the occupied ones.
  int lo = 0;
  int hi = 0;
  std::vector<double> positions;  // first + q * step
};

// The runs [first, last] of occupied voxels of the lattice line (j, k) (none
// outside the grid).
void LineRuns(const OccupancyGrid& grid, int j, int k, std::vector<std::pair<int, int>>* runs) {
  runs->clear();
  if (j < 0 || k < 0 || j >= grid.ny || k >= grid.nz) return;
  const int nx = grid.nx;
  const uint8_t* row = &grid.occupied[static_cast<size_t>(nx) * (j + static_cast<size_t>(grid.ny) * k)];
  int i = 0;
  while (i < nx) {
    while (i < nx && !row[i]) ++i;
    if (i == nx) break;
    const int first = i;
    while (i < nx && row[i]) ++i;
    runs->emplace_back(first, i - 1);
  }
}

// The runs of every row of a grid: row (j, k) is rows[j + ny * k].
struct GridRuns {
  int ny = 0;
  int nz = 0;
  std::vector<std::vector<std::pair<int, int>>> rows;

  // The runs of row (j, k); none outside the grid.
  const std::vector<std::pair<int, int>>& Row(int j, int k) const {
    static const std::vector<std::pair<int, int>> kNone;
    if (j < 0 || k < 0 || j >= ny || k >= nz) return kNone;
    return rows[j + static_cast<size_t>(ny) * k];
  }
};

GridRuns MakeGridRuns(const OccupancyGrid& grid, int num_threads) {
  GridRuns runs;
  runs.ny = grid.ny;
  runs.nz = grid.nz;
  const int64_t rows = static_cast<int64_t>(grid.ny) * grid.nz;
  runs.rows.resize(rows);
  ParallelFor(rows, num_threads, 256, [&](int64_t begin, int64_t end, int) {
    for (int64_t r = begin; r < end; ++r) {
      LineRuns(grid, static_cast<int>(r % grid.ny), static_cast<int>(r / grid.ny), &runs.rows[r]);
    }
  });
  return runs;
}

// Squared distances from the ascending positions x[q] (lattice units) to the
// nearest occupied and nearest free lattice point of a line with these runs
// (every point outside the runs is free).
void LineDistances(const std::vector<std::pair<int, int>>& runs, const double* x, int count,
                   float* to_occupied, float* to_free) {
  if (runs.empty()) {
    for (int q = 0; q < count; ++q) {
      const double d = x[q] - std::nearbyint(x[q]);
      to_occupied[q] = kFar;
      to_free[q] = static_cast<float>(d * d);
    }
    return;
  }
  const int num_runs = static_cast<int>(runs.size());
  int r = 0;  // the first run that ends at or after floor(x)
  for (int q = 0; q < count; ++q) {
    const int fl = static_cast<int>(std::floor(x[q]));
    const int ce = fl + 1;
    while (r < num_runs && runs[r].second < fl) ++r;
    // Left: largest lattice point <= fl; right: smallest >= ce.
    const bool fl_in = r < num_runs && runs[r].first <= fl;
    int rc = r;
    while (rc < num_runs && runs[rc].second < ce) ++rc;
    const bool ce_in = rc < num_runs && runs[rc].first <= ce;
    double best_occ = kFar;
    const int occ_left = fl_in ? fl : (r > 0 ? runs[r - 1].second : INT32_MIN);
    const int occ_right = ce_in ? ce : (rc < num_runs ? runs[rc].first : INT32_MAX);
    if (occ_left != INT32_MIN) best_occ = std::min(best_occ, (x[q] - occ_left) * (x[q] - occ_left));
    if (occ_right != INT32_MAX) {
      best_occ = std::min(best_occ, (occ_right - x[q]) * (occ_right - x[q]));
    }
    const int free_left = fl_in ? runs[r].first - 1 : fl;
    const int free_right = ce_in ? runs[rc].second + 1 : ce;
    const double best_free = std::min((x[q] - free_left) * (x[q] - free_left),
                                      (free_right - x[q]) * (free_right - x[q]));
    to_occupied[q] = static_cast<float>(best_occ);
    to_free[q] = static_cast<float>(best_free);
  }
}

// The field (world units) at the samples: for a sample whose nearest voxel
// centre is occupied, 0.5 voxel minus its distance to the nearest free
// centre; otherwise its distance to the nearest occupied centre minus 0.5
// voxel. Exact Euclidean distances, by separable lower envelopes
// (Felzenszwalb and Huttenlocher), evaluated only where needed: along x at
// the x samples of every lattice line, then along y at the (x, y) samples of
// every lattice plane z = k, then along z.
std::vector<float> DistanceField(const OccupancyGrid& occupancy, const GridRuns& runs,
                                 const Axis axes[3], int num_threads) {
  const Axis& ax = axes[0];
  const Axis& ay = axes[1];
  const Axis& az = axes[2];
  const int nx = occupancy.nx, ny = occupancy.ny, nz = occupancy.nz;
  const int mj = ay.hi - ay.lo + 1, mk = az.hi - az.lo + 1;
  const int qx = ax.count, qy = ay.count, qz = az.count;
  std::vector<double> y_line(qy), z_line(qz);
  for (int q = 0; q < qy; ++q) y_line[q] = ay.positions[q] - ay.lo;
  for (int q = 0; q < qz; ++q) z_line[q] = az.positions[q] - az.lo;

  // Passes 1 and 2, one lattice plane z = k at a time.
  const size_t size2 = static_cast<size_t>(mk) * qy * qx;
  std::vector<float> b_occ(size2), b_free(size2);
  ParallelFor(mk, num_threads, 1, [&](int64_t begin, int64_t end, int) {
    std::vector<float> a_occ(static_cast<size_t>(mj) * qx), a_free(a_occ.size());
    std::vector<int> v;
    std::vector<double> z;
    for (int64_t kk = begin; kk < end; ++kk) {
      const int k = az.lo + static_cast<int>(kk);
      for (int jj = 0; jj < mj; ++jj) {
        LineDistances(runs.Row(ay.lo + jj, k), ax.positions.data(), qx,
                      &a_occ[static_cast<size_t>(jj) * qx],
                      &a_free[static_cast<size_t>(jj) * qx]);
      }
      for (int q = 0; q < qx; ++q) {
        const size_t out = static_cast<size_t>(kk) * qy * qx + q;
        EnvelopeLine(&a_occ[q], mj, qx, y_line.data(), qy, &b_occ[out], qx, &v, &z);
        EnvelopeLine(&a_free[q], mj, qx, y_line.data(), qy, &b_free[out], qx, &v, &z);
      }
    }
  });

  // Pass 3, along z, for every (x, y) sample; then the signed field.
  auto occupied_at = [&](int i, int j, int k) {
    if (i < 0 || j < 0 || k < 0 || i >= nx || j >= ny || k >= nz) return false;
    return occupancy.occupied[i + static_cast<size_t>(nx) * (j + static_cast<size_t>(ny) * k)] != 0;
  };
  std::vector<float> field(static_cast<size_t>(qx) * qy * qz);
  const double spacing = occupancy.spacing;
  ParallelFor(static_cast<int64_t>(qx) * qy, num_threads, 64,
              [&](int64_t begin, int64_t end, int) {
                std::vector<int> v;
                std::vector<double> z;
                std::vector<float> d_occ(qz), d_free(qz);
                for (int64_t l = begin; l < end; ++l) {
                  const int q = static_cast<int>(l % qx);
                  const int r = static_cast<int>(l / qx);
                  const size_t in = static_cast<size_t>(r) * qx + q;
                  const int64_t stride = static_cast<int64_t>(qy) * qx;
                  EnvelopeLine(&b_occ[in], mk, stride, z_line.data(), qz, d_occ.data(), 1, &v, &z);
                  EnvelopeLine(&b_free[in], mk, stride, z_line.data(), qz, d_free.data(), 1, &v, &z);
                  const int i = static_cast<int>(std::nearbyint(ax.positions[q]));
                  const int j = static_cast<int>(std::nearbyint(ay.positions[r]));
                  for (int s = 0; s < qz; ++s) {
                    const int k = static_cast<int>(std::nearbyint(az.positions[s]));
                    const double value = occupied_at(i, j, k)
                                             ? 0.5 - std::sqrt(static_cast<double>(d_free[s]))
                                             : std::sqrt(static_cast<double>(d_occ[s])) - 0.5;
                    field[q + static_cast<size_t>(qx) * (r + static_cast<size_t>(qy) * s)] =
                        static_cast<float>(value * spacing);
                  }
                }
              });
  return field;
}

// Separable Gaussian blur of sigma cells, edges replicated.
void BlurField(int n[3], double sigma, int num_threads, std::vector<float>* values) {
  const int radius = static_cast<int>(std::ceil(3.0 * sigma));
  if (radius <= 0) return;
  std::vector<float> kernel(2 * radius + 1);
  double sum = 0;
  for (int r = -radius; r <= radius; ++r) {
    kernel[r + radius] = static_cast<float>(std::exp(-0.5 * r * r / (sigma * sigma)));
    sum += kernel[r + radius];
  }
  for (float& w : kernel) w = static_cast<float>(w / sum);
  const size_t stride[3] = {1, static_cast<size_t>(n[0]), static_cast<size_t>(n[0]) * n[1]};
  std::vector<float> out(values->size());
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, w = (axis + 2) % 3;
    const int length = n[axis];
    ParallelFor(static_cast<int64_t>(n[u]) * n[w], num_threads, 64,
                [&](int64_t begin, int64_t end, int) {
                  std::vector<float> line(length);
                  for (int64_t l = begin; l < end; ++l) {
                    const size_t start = (l % n[u]) * stride[u] + (l / n[u]) * stride[w];
                    for (int t = 0; t < length; ++t) line[t] = (*values)[start + t * stride[axis]];
                    for (int t = 0; t < length; ++t) {
                      float acc = 0;
                      for (int r = -radius; r <= radius; ++r) {
                        const int s = std::min(length - 1, std::max(0, t + r));
                        acc += kernel[r + radius] * line[s];
                      }
                      out[start + t * stride[axis]] = acc;
                    }
                  }
                });
    std::swap(*values, out);
  }
}

// Voxels in both of two rows of runs.
int64_t Overlap(const std::vector<std::pair<int, int>>& a,
                const std::vector<std::pair<int, int>>& b) {
  int64_t overlap = 0;
  size_t x = 0, y = 0;
  while (x < a.size() && y < b.size()) {
    const int lo = std::max(a[x].first, b[y].first), hi = std::min(a[x].second, b[y].second);
    if (hi >= lo) overlap += hi - lo + 1;
    if (a[x].second < b[y].second) ++x; else ++y;
  }
  return overlap;
}

// Faces between an occupied voxel and a free one (or the outside): along x
// two per run; along y and z, between neighbouring rows, the voxels of
// either row not in the other.
int64_t CountBoundaryFaces(const GridRuns& runs, int num_threads) {
  const int ny = runs.ny, nz = runs.nz;
  std::vector<int64_t> counts(num_threads, 0);
  ParallelFor(nz, num_threads, 4, [&](int64_t begin, int64_t end, int thread) {
    int64_t count = 0;
    for (int k = static_cast<int>(begin); k < end; ++k) {
      for (int j = 0; j < ny; ++j) {
        const auto& row = runs.Row(j, k);
        int64_t length = 0;
        for (const auto& run : row) length += run.second - run.first + 1;
        count += 2 * static_cast<int64_t>(row.size()) + 4 * length;
        count -= 2 * Overlap(row, runs.Row(j + 1, k)) + 2 * Overlap(row, runs.Row(j, k + 1));
      }
    }
    counts[thread] += count;
  });
  int64_t total = 0;
  for (int64_t c : counts) total += c;
  return total;
}

// The extraction grid's axis `a` for samples `step` voxels apart.
Axis MakeAxis(int occupied_lo, int occupied_hi, double step, double pad) {
  Axis axis;
  axis.step = step;
  axis.lo = occupied_lo - 1;
  axis.hi = occupied_hi + 1;
  const double extent = occupied_hi - occupied_lo + 2.0 * pad;
  axis.count = static_cast<int>(std::ceil(extent / step)) + 1;
  axis.first = 0.5 * (occupied_lo + occupied_hi) - 0.5 * (axis.count - 1) * step;
  axis.positions.resize(axis.count);
  for (int q = 0; q < axis.count; ++q) axis.positions[q] = axis.first + q * step;
  return axis;
}

// 6-connected components of the occupied voxels, by their runs along x.
// Returns their number; with `largest_only` (and more than one), `*largest`
// gets a copy of the grid with only the largest component and `*runs` its
// runs.
int VoxelComponents(const OccupancyGrid& grid, bool largest_only, GridRuns* runs,
                    OccupancyGrid* largest) {
  const int ny = grid.ny;
  const int64_t rows = static_cast<int64_t>(ny) * grid.nz;
  std::vector<std::vector<std::pair<int, int>>>& row_runs = runs->rows;
  std::vector<int64_t> first_run(rows + 1, 0);
  for (int64_t r = 0; r < rows; ++r) first_run[r + 1] = first_run[r] + row_runs[r].size();
  std::vector<int64_t> parent(first_run[rows]);
  for (size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int64_t>(i);
  auto find = [&parent](int64_t a) { return FindRoot(parent, a); };
  // Runs of two neighbouring rows that overlap share a face.
  auto join = [&](int64_t r, int64_t s) {
    const auto& a = row_runs[r];
    const auto& b = row_runs[s];
    size_t x = 0, y = 0;
    while (x < a.size() && y < b.size()) {
      if (a[x].second >= b[y].first && b[y].second >= a[x].first) {
        const int64_t ra = find(first_run[r] + x), rb = find(first_run[s] + y);
        if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
      }
      if (a[x].second < b[y].second) ++x; else ++y;
    }
  };
  for (int64_t r = 0; r < rows; ++r) {
    if (row_runs[r].empty()) continue;
    if (r % ny > 0) join(r, r - 1);
    if (r >= ny) join(r, r - ny);
  }
  std::vector<int64_t> size(parent.size(), 0);
  int count = 0;
  for (int64_t r = 0; r < rows; ++r) {
    for (size_t x = 0; x < row_runs[r].size(); ++x) {
      const int64_t id = first_run[r] + static_cast<int64_t>(x);
      const int64_t root = find(id);
      count += root == id;
      size[root] += row_runs[r][x].second - row_runs[r][x].first + 1;
    }
  }
  if (!largest_only || count <= 1) return count;
  const int64_t best = std::max_element(size.begin(), size.end()) - size.begin();
  *largest = grid;
  std::fill(largest->occupied.begin(), largest->occupied.end(), 0);
  for (int64_t r = 0; r < rows; ++r) {
    std::vector<std::pair<int, int>> kept;
    for (size_t x = 0; x < row_runs[r].size(); ++x) {
      if (find(first_run[r] + static_cast<int64_t>(x)) != best) continue;
      const auto& run = row_runs[r][x];
      std::memset(&largest->occupied[static_cast<size_t>(grid.nx) * r + run.first], 1,
                  run.second - run.first + 1);
      kept.push_back(run);
    }
    row_runs[r] = std::move(kept);
  }
  return count;
}

struct SurfaceOutcome {
  TriangleMesh mesh;
  double spacing = 0;
  int passes = 0;
  bool bound_exceeded = false;
  double field_seconds = 0;
  double surface_seconds = 0;
};

// What marching tetrahedra will make of a grid, without making it: the
// connected inside regions (samples below iso joined by the edges of the
// Freudenthal split, the 7 directions with components in {0, 1}), and the
// number of grid edges crossed (one vertex each).
struct GridForecast {
  // Regions holding at least 0.1% of the inside samples (and 2 or more):
  // pieces of the hull rather than slivers where it is thin.
  int regions = 0;
  int64_t crossings = 0;
};

GridForecast Forecast(const ScalarGrid& grid, float iso) {
  GridForecast forecast;
  const int nx = grid.nx, ny = grid.ny, nz = grid.nz;
  const size_t total = grid.values.size();
  std::vector<uint8_t> state(total);  // 0 outside, 1 inside, 2 inside and reached
  for (size_t s = 0; s < total; ++s) state[s] = grid.values[s] < iso;
  static const int kDirections[7][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0},
                                        {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  std::vector<size_t> stack;
  std::vector<int64_t> region_sizes;
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const size_t s = grid.Index(i, j, k);
        const bool in = state[s] != 0;
        for (const auto& d : kDirections) {
          const int a = i + d[0], b = j + d[1], c = k + d[2];
          const bool other = a < nx && b < ny && c < nz && state[grid.Index(a, b, c)] != 0;
          forecast.crossings += in != other;
        }
        if (state[s] != 1) continue;
        state[s] = 2;
        stack.assign(1, s);
        int64_t region_size = 0;
        while (!stack.empty()) {
          const size_t t = stack.back();
          stack.pop_back();
          ++region_size;
          const int ti = static_cast<int>(t % nx);
          const int tj = static_cast<int>((t / nx) % ny);
          const int tk = static_cast<int>(t / (static_cast<size_t>(nx) * ny));
          for (const auto& d : kDirections) {
            for (int sign = -1; sign <= 1; sign += 2) {
              const int a = ti + sign * d[0], b = tj + sign * d[1], c = tk + sign * d[2];
              if (a < 0 || b < 0 || c < 0 || a >= nx || b >= ny || c >= nz) continue;
              const size_t u = grid.Index(a, b, c);
              if (state[u] != 1) continue;
              state[u] = 2;
              stack.push_back(u);
            }
          }
        }
        region_sizes.push_back(region_size);
      }
    }
  }
  int64_t inside = 0;
  for (int64_t size : region_sizes) inside += size;
  const int64_t significant = std::max<int64_t>(2, inside / 1000);
  for (int64_t size : region_sizes) forecast.regions += size >= significant;
  return forecast;
}

// Keeps the component of `mesh` with the most faces (FaceComponents).
void KeepLargest(TriangleMesh* mesh) {
  int count = 0;
  const std::vector<int> components = FaceComponents(*mesh, &count);
  if (count <= 1) return;
  std::vector<int> faces(count, 0);
  for (int c : components) ++faces[c];
  const int best = static_cast<int>(std::max_element(faces.begin(), faces.end()) - faces.begin());
  std::vector<bool> keep(components.size());
  for (size_t f = 0; f < components.size(); ++f) keep[f] = components[f] == best;
  *mesh = KeepFaces(*mesh, keep);
}

// The surface of `occupancy` (one 6-connected component when
// keep_largest_component) for HullOptions; see CarveVisualHull. The
// extraction spacing is searched for: start from the surface area's
// estimate; a spacing whose grid would cut the hull in pieces is refined
// (without extracting: Forecast), one whose forecast vertex count exceeds
// the bound is coarsened; then the surface is extracted, and the search goes
// on while it has too many vertices.
SurfaceOutcome ExtractHullSurface(const OccupancyGrid& occupancy, const GridRuns& runs,
                                  const HullOptions& options, int num_threads) {
  SurfaceOutcome outcome;
  const int nx = occupancy.nx, ny = occupancy.ny, nz = occupancy.nz;
  int lo[3] = {nx, ny, nz}, hi[3] = {-1, -1, -1};
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      const auto& row = runs.Row(j, k);
      if (row.empty()) continue;
      lo[0] = std::min(lo[0], row.front().first);
      hi[0] = std::max(hi[0], row.back().second);
      lo[1] = std::min(lo[1], j);
      hi[1] = std::max(hi[1], j);
      lo[2] = std::min(lo[2], k);
      hi[2] = std::max(hi[2], k);
    }
  }
  const double h = occupancy.spacing;
  const int max_vertices = options.max_vertices;
  // Vertices of the final mesh per grid edge crossed: edge collapse keeps
  // about 1 - 1.2 c of them (measured on spheres and humans, c <= 0.5);
  // updated after each extraction.
  double kept = std::max(0.35, 1.0 - 1.2 * options.collapse_edges_below);
  double step = 1.0;
  if (max_vertices > 0) {
    const Clock::time_point start = Clock::now();
    const double area = CountBoundaryFaces(runs, num_threads) * h * h / 1.5;
    step = std::max(1.0, SpacingForVertexCount(area, static_cast<int>(0.9 * max_vertices / kept)) / h);
    outcome.field_seconds += SecondsSince(start);
  }
  SurfaceOptions surface;
  surface.iso = (options.surface_offset - 0.5) * h;
  surface.min_component_faces = options.min_component_faces;
  const bool whole = options.keep_largest_component;
  // The search: the largest step seen to keep the hull whole (0: none yet),
  // the smallest seen to cut it, and the step of the last extraction.
  double whole_step = 0;
  double cut_step = std::numeric_limits<double>::infinity();
  double extracted_step = 0;
  const int kMaxPasses = 12;
  for (int pass = 0; pass < kMaxPasses; ++pass) {
    const Clock::time_point field_start = Clock::now();
    const double pad = options.surface_offset + step + 3.0 * options.blur_sigma + 1.0;
    const Axis axes[3] = {MakeAxis(lo[0], hi[0], step, pad), MakeAxis(lo[1], hi[1], step, pad),
                          MakeAxis(lo[2], hi[2], step, pad)};
    ScalarGrid grid;
    grid.nx = axes[0].count;
    grid.ny = axes[1].count;
    grid.nz = axes[2].count;
    grid.spacing = step * h;
    grid.origin = occupancy.origin +
                  h * Eigen::Vector3d(axes[0].first, axes[1].first, axes[2].first);
    grid.values = DistanceField(occupancy, runs, axes, num_threads);
    // The blur is given in voxels; on a coarse extraction grid it is a fraction
    // of a cell, and below a quarter of a cell it changes nothing visible.
    const double blur_cells = options.blur_sigma / step;
    if (blur_cells >= 0.25) {
      int n[3] = {grid.nx, grid.ny, grid.nz};
      BlurField(n, blur_cells, num_threads, &grid.values);
    }
    const GridForecast forecast = Forecast(grid, static_cast<float>(surface.iso));
    outcome.field_seconds += SecondsSince(field_start);
    outcome.passes = pass + 1;
    const bool last_pass = pass + 1 == kMaxPasses;
    // Past a cut, steps are searched for between the two bounds; when they
    // are this close, the whole one is taken.
    auto between = [&]() { return std::sqrt(whole_step * cut_step); };
    const bool bracketed = whole_step > 0 && cut_step < 1.05 * whole_step;
    if (whole && step > 1.0 && forecast.regions != 1 && !last_pass) {
      // The occupancy is one piece; this grid would cut a thin part (a wrist)
      // off, or lose the hull. Refine.
      cut_step = std::min(cut_step, step);
      if (whole_step == 0) {
        step = std::max(1.0, 0.85 * step);
      } else {
        step = cut_step < 1.05 * whole_step ? whole_step : between();
      }
      continue;
    }
    if (forecast.regions == 1 || !whole) whole_step = std::max(whole_step, step);
    const double predicted = kept * static_cast<double>(forecast.crossings);
    if (max_vertices > 0 && predicted > max_vertices && extracted_step != step && !last_pass &&
        !bracketed) {
      // Coarser, without extracting; never past a step that cuts the hull.
      double next = step * std::max(1.02, std::sqrt(predicted / (0.9 * max_vertices)));
      if (std::isfinite(cut_step)) next = std::min(next, between());
      if (next > step * 1.01) {
        step = next;
        continue;
      }
    }
    const Clock::time_point surface_start = Clock::now();
    TriangleMesh mesh = ExtractSurface(grid, surface);
    if (whole) KeepLargest(&mesh);
    const int64_t raw_vertices = mesh.NumVertices();
    if (options.collapse_edges_below > 0) {
      CollapseShortEdges(&mesh, options.collapse_edges_below * grid.spacing);
    }
    outcome.surface_seconds += SecondsSince(surface_start);
    if (raw_vertices > 0) kept = static_cast<double>(mesh.NumVertices()) / raw_vertices;
    extracted_step = step;
    const int vertices = mesh.NumVertices();
    outcome.mesh = std::move(mesh);
    outcome.spacing = grid.spacing;
    if (max_vertices == 0 || vertices <= max_vertices || last_pass || bracketed) break;
    double next = step * std::max(1.02, std::sqrt(vertices / (0.9 * max_vertices)));
    if (std::isfinite(cut_step)) next = std::min(next, between());
    if (next <= step * 1.01) break;  // coarser cuts the hull; keep it whole
    step = next;
  }
  outcome.bound_exceeded = max_vertices > 0 && outcome.mesh.NumVertices() > max_vertices;
  if (options.smoothing_iterations > 0) {
    const Clock::time_point start = Clock::now();
    TaubinSmooth(&outcome.mesh, options.smoothing_iterations);
    outcome.surface_seconds += SecondsSince(start);
  }
  return outcome;
}

}  // namespace

std::string ToString(OutsidePolicy policy) {
  return policy == OutsidePolicy::kEmpty ? "empty" : "occupied";
}

bool ParseOutsidePolicy(const std::string& name, OutsidePolicy* policy) {
  if (name == "empty") {
    *policy = OutsidePolicy::kEmpty;
  } else if (name == "occupied") {
    *policy = OutsidePolicy::kOccupied;
  } else {
    return false;
  }
  return true;
}

bool HullOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  if (resolution < 4 || resolution > 2048) {
    return fail("resolution must be in [4, 2048], got " + std::to_string(resolution));
  }
  if (!std::isfinite(voxel_size) || voxel_size < 0) {
    return fail("voxel_size must be >= 0 (0: use the resolution), got " +
                std::to_string(voxel_size));
  }
  if (bbox) {
    if (!bbox->min().allFinite() || !bbox->max().allFinite() ||
        !(bbox->min().array() < bbox->max().array()).all()) {
      return fail("bbox must be finite with min < max along every axis, got " +
                  VectorText(bbox->min()) + " to " + VectorText(bbox->max()));
    }
  }
  if (max_voxels < 1000 || max_voxels > 2147483647) {
    return fail("max_voxels must be in [1000, 2147483647], got " + std::to_string(max_voxels));
  }
  if (min_views < 1) return fail("min_views must be >= 1, got " + std::to_string(min_views));
  if (max_misses < 0 || max_misses > 8) {
    return fail("max_misses must be in [0, 8] views, got " + std::to_string(max_misses));
  }
  if (fill_holes_area < 0 || fill_holes_area > 100000) {
    return fail("fill_holes_area must be in [0, 100000] pixels, got " +
                std::to_string(fill_holes_area));
  }
  if (block_levels < 0 || block_levels > 10) {
    return fail("block_levels must be in [0, 10], got " + std::to_string(block_levels));
  }
  if (num_threads < 0 || num_threads > 1024) {
    return fail("num_threads must be in [0, 1024] (0: one per core), got " +
                std::to_string(num_threads));
  }
  if (!(surface_offset >= 0 && surface_offset <= 4)) {
    return fail("surface_offset must be in [0, 4] voxels, got " + std::to_string(surface_offset));
  }
  if (!(noisy_surface_offset >= 0 && noisy_surface_offset <= 4)) {
    return fail("noisy_surface_offset must be in [0, 4] voxels, got " +
                std::to_string(noisy_surface_offset));
  }
  if (!(noisy_uncovered > 0 && noisy_uncovered < 1)) {
    return fail("noisy_uncovered must be in (0, 1), got " + std::to_string(noisy_uncovered));
  }
  if (max_vertices != 0 && max_vertices < 100) {
    return fail("max_vertices must be 0 (no bound) or >= 100, got " +
                std::to_string(max_vertices));
  }
  if (!(blur_sigma >= 0 && blur_sigma <= 3)) {
    return fail("blur_sigma must be in [0, 3] voxels, got " + std::to_string(blur_sigma));
  }
  if (!(collapse_edges_below >= 0 && collapse_edges_below <= 0.5)) {
    return fail("collapse_edges_below must be in [0, 0.5], got " +
                std::to_string(collapse_edges_below));
  }
  if (smoothing_iterations < 0 || smoothing_iterations > 1000) {
    return fail("smoothing_iterations must be in [0, 1000], got " +
                std::to_string(smoothing_iterations));
  }
  if (min_component_faces < 0) {
    return fail("min_component_faces must be >= 0, got " + std::to_string(min_component_faces));
  }
  return true;
}

HullResult CarveVisualHull(const CameraSet& cameras, const std::vector<Mask>& masks,
                           const HullOptions& options) {
  const Clock::time_point start = Clock::now();
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("hull options: " + why);
  HullResult result;
  const int num_threads = ResolveThreads(options.num_threads);
  result.num_threads = num_threads;

  Clock::time_point step_start = Clock::now();
  std::vector<Mask> filled;  // outlives `views`, which point into it
  if (options.fill_holes_area > 0) {
    filled.resize(masks.size());
    ParallelFor(static_cast<int64_t>(masks.size()), num_threads, 1,
                [&](int64_t begin, int64_t end, int) {
                  for (int64_t i = begin; i < end; ++i) {
                    const Mask& mask = masks[i];
                    const bool consistent =
                        mask.width > 0 && mask.height > 0 &&
                        mask.pixels.size() == static_cast<size_t>(mask.width) * mask.height;
                    // An inconsistent mask is left for PrepareViews to report
                    // by view.
                    filled[i] = consistent ? FillSmallHoles(mask, options.fill_holes_area) : mask;
                  }
                });
  }
  const std::vector<View> views =
      PrepareViews(cameras, options.fill_holes_area > 0 ? filled : masks, num_threads);
  if (options.outside == OutsidePolicy::kOccupied &&
      options.min_views > static_cast<int>(views.size())) {
    throw std::invalid_argument("hull options: min_views is " + std::to_string(options.min_views) +
                                " but there are only " + std::to_string(views.size()) +
                                " views");
  }
  if (options.max_misses >= static_cast<int>(views.size())) {
    throw std::invalid_argument("hull options: max_misses is " +
                                std::to_string(options.max_misses) + " but there are only " +
                                std::to_string(views.size()) + " views");
  }
  result.timings.masks = SecondsSince(step_start);

  step_start = Clock::now();
  Eigen::AlignedBox3d box;
  if (options.bbox) {
    box = *options.bbox;
  } else {
    box = IntersectConesAllowingMisses(views, options.outside, options.max_misses);
    box = ShrinkToHull(views, box, options, num_threads);
    result.volume_from_silhouettes = true;
  }
  result.timings.volume = SecondsSince(step_start);

  step_start = Clock::now();
  const double spacing =
      options.voxel_size > 0 ? options.voxel_size : box.sizes().maxCoeff() / options.resolution;
  int n[3];
  Eigen::Vector3d origin;
  GridForBox(box, spacing, n, &origin);
  const double total = static_cast<double>(n[0]) * n[1] * n[2];
  if (!(total <= static_cast<double>(options.max_voxels))) {
    std::ostringstream message;
    message << "a grid of " << n[0] << " x " << n[1] << " x " << n[2] << " voxels of "
            << spacing << " over the working volume " << VectorText(box.min()) << " to "
            << VectorText(box.max()) << " is too large (" << total << " voxels, more than "
            << options.max_voxels
            << "; a coarser --voxel or --resolution, a --bbox, or --max-voxels raises "
               "the limit)";
    throw std::invalid_argument(message.str());
  }
  OccupancyGrid& occupancy = result.occupancy;
  occupancy.nx = n[0];
  occupancy.ny = n[1];
  occupancy.nz = n[2];
  occupancy.origin = origin;
  occupancy.spacing = spacing;
  occupancy.occupied.assign(static_cast<size_t>(total), 0);
  const CarveGrid grid = MakeCarveGrid(views, n, origin, spacing);
  CarveSettings settings;
  settings.outside = options.outside;
  settings.min_views = options.outside == OutsidePolicy::kOccupied ? options.min_views : 1;
  settings.block_levels = options.block_levels;
  settings.num_threads = num_threads;
  settings.max_misses = options.max_misses;
  const CarveStats stats = Carver(views, grid, settings, occupancy.occupied.data()).Run();
  result.timings.carve = SecondsSince(step_start);
  result.working_volume = Eigen::AlignedBox3d(
      origin - Eigen::Vector3d::Constant(0.5 * spacing),
      origin + spacing * (Eigen::Vector3d(n[0], n[1], n[2]) - Eigen::Vector3d::Constant(0.5)));
  result.num_voxels = static_cast<int64_t>(total);
  result.num_occupied = stats.occupied;
  result.num_block_tests = stats.block_tests;
  result.num_voxel_tests = stats.voxel_tests;
  result.occupied_volume = static_cast<double>(stats.occupied) * spacing * spacing * spacing;
  if (stats.occupied == 0) {
    std::ostringstream message;
    message << "hull is empty: no voxel centre of the working volume "
            << VectorText(result.working_volume.min()) << " to "
            << VectorText(result.working_volume.max()) << " (" << n[0] << " x " << n[1]
            << " x " << n[2] << " voxels) projects into every silhouette";
    if (options.max_misses > 0) message << " but " << options.max_misses;
    message << kSeeCamerasCheck;
    throw std::invalid_argument(message.str());
  }

  if (options.extract_surface) {
    step_start = Clock::now();
    OccupancyGrid largest;
    GridRuns runs = MakeGridRuns(occupancy, num_threads);
    result.num_components =
        VoxelComponents(occupancy, options.keep_largest_component, &runs, &largest);
    const bool filtered = options.keep_largest_component && result.num_components > 1;
    result.timings.field += SecondsSince(step_start);
    const OccupancyGrid& kept = filtered ? largest : occupancy;
    SurfaceOutcome surface = ExtractHullSurface(kept, runs, options, num_threads);
    result.surface_offset = options.surface_offset;
    if (options.noisy_surface_offset > options.surface_offset) {
      // The surface drawn back into the views, against the silhouettes the
      // carve used.
      const Clock::time_point check_start = Clock::now();
      RenderOptions render;
      render.num_threads = num_threads;
      const std::vector<Mask> drawn = RenderSilhouettes(surface.mesh, cameras, render);
      const std::vector<Mask>& used = options.fill_holes_area > 0 ? filled : masks;
      int64_t foreground = 0, uncovered = 0;
      for (size_t v = 0; v < drawn.size() && v < used.size(); ++v) {
        const std::vector<uint8_t>& want = used[v].pixels;
        const std::vector<uint8_t>& got = drawn[v].pixels;
        for (size_t p = 0; p < want.size() && p < got.size(); ++p) {
          if (!want[p]) continue;
          ++foreground;
          uncovered += got[p] == 0;
        }
      }
      result.uncovered_fraction =
          foreground > 0 ? static_cast<double>(uncovered) / static_cast<double>(foreground) : 0.0;
      const double check_seconds = SecondsSince(check_start);
      if (*result.uncovered_fraction > options.noisy_uncovered) {
        HullOptions padded = options;
        padded.surface_offset = options.noisy_surface_offset;
        const SurfaceOutcome first = std::move(surface);
        surface = ExtractHullSurface(kept, runs, padded, num_threads);
        surface.field_seconds += first.field_seconds;
        surface.surface_seconds += first.surface_seconds;
        result.surface_offset = padded.surface_offset;
      }
      surface.surface_seconds += check_seconds;
    }
    result.mesh = std::move(surface.mesh);
    result.surface_spacing = surface.spacing;
    result.surface_passes = surface.passes;
    result.max_vertices_exceeded = surface.bound_exceeded;
    result.timings.field += surface.field_seconds;
    result.timings.surface = surface.surface_seconds;
    result.mesh_volume = MeshVolume(result.mesh);
  }
  result.timings.total = SecondsSince(start);
  return result;
}

std::string HullSummary(const HullResult& result) {
  std::ostringstream out;
  out.precision(4);
  const OccupancyGrid& grid = result.occupancy;
  out << "grid " << grid.nx << " x " << grid.ny << " x " << grid.nz << " voxels of "
      << grid.spacing << ", working volume " << VectorText(result.working_volume.min())
      << " to " << VectorText(result.working_volume.max())
      << (result.volume_from_silhouettes ? " (from the silhouettes)" : " (given)") << "\n";
  out << "occupied " << result.num_occupied << " of " << result.num_voxels
      << " voxels, volume " << result.occupied_volume << " (" << result.num_block_tests
      << " block tests, " << result.num_voxel_tests << " voxel tests)\n";
  if (result.mesh.NumFaces() > 0) {
    out << "mesh " << result.mesh.NumVertices() << " vertices, " << result.mesh.NumFaces()
        << " faces, volume " << result.mesh_volume << ", "
        << AnalyzeMesh(result.mesh).Describe() << "; extracted at spacing "
        << result.surface_spacing << " (" << result.surface_passes
        << (result.surface_passes == 1 ? " pass" : " passes") << ")"
        << (result.max_vertices_exceeded
                ? "; more vertices than the bound, as coarser grids cut a thin part off"
                : "")
        << "\n";
  }
  out.precision(3);
  out << std::fixed;
  const HullTimings& t = result.timings;
  out << "time ms: masks " << 1e3 * t.masks << ", volume " << 1e3 * t.volume << ", carve "
      << 1e3 * t.carve << ", field " << 1e3 * t.field << ", surface " << 1e3 * t.surface
      << ", total " << 1e3 * t.total << " (" << result.num_threads << " threads)\n";
  return out.str();
}


// ---------------------------------------------------------------------------
// CheckViewCones.

namespace {

std::string PixelText(double x, double y) {
  std::ostringstream out;
  out << "(" << std::lround(std::max(-1e9, std::min(1e9, x))) << ", "
      << std::lround(std::max(-1e9, std::min(1e9, y))) << ")";
  return out.str();
}

std::string RectText(const Eigen::Vector4d& r) {
  std::ostringstream out;
  auto i = [](double v) { return std::lround(std::max(-1e9, std::min(1e9, v))); };
  out << "x " << i(r[0]) << ".." << i(r[2]) << ", y " << i(r[1]) << ".." << i(r[3]);
  return out.str();
}

std::string ViewList(const std::vector<int>& views) {
  std::string text = views.size() == 1 ? "view " : "views ";
  for (size_t i = 0; i < views.size(); ++i) {
    if (i > 0) text += i + 1 == views.size() ? " and " : ", ";
    text += std::to_string(views[i]);
  }
  return text;
}

// The cones of the views `used`, clipped from `start`.
std::vector<Polygon> ConeIntersection(const std::vector<std::vector<HalfSpace>>& spaces,
                                      const std::vector<int>& used,
                                      const Eigen::AlignedBox3d& start, double eps) {
  std::vector<Polygon> polyhedron = BoxPolyhedron(start);
  for (const int v : used) {
    for (const HalfSpace& space : spaces[v]) {
      ClipPolyhedron(space.normal, space.offset, eps, &polyhedron);
      if (polyhedron.empty()) return polyhedron;
    }
  }
  return polyhedron;
}

// The whole image's rectangle as a cone bound (the frustum).
ConeBounds ImageCone(const View& view) {
  View frame;
  frame.camera = view.camera;
  frame.distorted = view.distorted;
  frame.width = view.width;
  frame.height = view.height;
  frame.x0 = 0;
  frame.y0 = 0;
  frame.x1 = view.width - 1;
  frame.y1 = view.height - 1;
  return SilhouetteCone(frame, OutsidePolicy::kEmpty);
}

// The bounding rectangle of the projections of the vertices in front of
// the camera; unset when none is.
std::optional<Eigen::Vector4d> ProjectedRect(const View& view,
                                             const std::vector<Polygon>& polyhedron) {
  Eigen::Vector4d rect(std::numeric_limits<double>::infinity(),
                       std::numeric_limits<double>::infinity(),
                       -std::numeric_limits<double>::infinity(),
                       -std::numeric_limits<double>::infinity());
  bool any = false;
  for (const Polygon& polygon : polyhedron) {
    for (const Eigen::Vector3d& p : polygon) {
      if (!(view.camera->ToCamera(p).z() > 0)) continue;
      const Eigen::Vector2d q = view.camera->Project(p);
      if (!q.allFinite()) continue;
      rect[0] = std::min(rect[0], q.x());
      rect[1] = std::min(rect[1], q.y());
      rect[2] = std::max(rect[2], q.x());
      rect[3] = std::max(rect[3], q.y());
      any = true;
    }
  }
  if (!any) return std::nullopt;
  return rect;
}

// Why the view's cone misses `others` (their cones' intersection, not empty).
std::string ConeMissReason(const View& view, const std::vector<Polygon>& others, double eps,
                           const std::optional<Eigen::Vector4d>& where) {
  std::vector<Polygon> in_front = others;
  const std::vector<HalfSpace> frustum = ConeHalfSpaces(view, ImageCone(view));
  ClipPolyhedron(frustum[0].normal, frustum[0].offset, eps, &in_front);
  const std::string start = "its silhouette's cone shares no volume with the other views' (";
  if (in_front.empty()) {
    return start +
           "their common volume is behind this camera: an inverted extrinsic, world_from_camera "
           "given for camera_from_world, or a camera looking away?)";
  }
  std::vector<Polygon> seen = in_front;
  for (size_t s = 1; s < frustum.size() && !seen.empty(); ++s) {
    ClipPolyhedron(frustum[s].normal, frustum[s].offset, eps, &seen);
  }
  if (seen.empty()) {
    std::string text = start + "their common volume projects outside its image";
    if (where) {
      text += ", about " + PixelText(0.5 * ((*where)[0] + (*where)[2]),
                                     0.5 * ((*where)[1] + (*where)[3]));
    }
    return text + ": an inverted extrinsic, a wrong rotation or the wrong camera?)";
  }
  std::string text = start + "their common volume projects";
  const std::optional<Eigen::Vector4d> rect = ProjectedRect(view, seen);
  if (rect) text += " to " + RectText(*rect);
  text += " in its image, its silhouette lies at " +
          RectText(Eigen::Vector4d(view.x0, view.y0, view.x1, view.y1)) +
          ": a flipped image axis, a mirrored, shifted or wrong image, or a wrong rotation or "
          "principal point?)";
  return text;
}

// 1 when the cell (i, j, k) of `grid` reaches view v's foreground, 0 when it
// projects to background only, -1 when it lies outside the image or behind
// the camera. Conservative: the cell's cube; otherwise its centre.
int CellInView(const View& view, const CarveGrid& grid, int v, int i, int j, int k,
               bool conservative) {
  if (!conservative) return ClassifyPoint(view, grid, v, i, j, k);
  const double lo[3] = {i - 0.5, j - 0.5, k - 0.5};
  const double hi[3] = {i + 0.5, j + 0.5, k + 0.5};
  const BlockTest test = ClassifyBlock(view, grid, v, lo, hi, OutsidePolicy::kEmpty);
  if (test.visibility == Visibility::kNone) return -1;
  return test.decision == Decision::kReject ? 0 : 1;
}

struct FineTest {
  int64_t cells = 0;
  // The cells are those whose cube reaches every silhouette (no centre
  // projects into all of them).
  bool conservative = false;
  int64_t in_front = 0, in_image = 0, in_foreground = 0;
};

// Cells along the longest side of the others' box in the fine test: 32
// (5.6 cm for a standing adult) finds the torso and the thighs, and costs
// about a millisecond per view.
constexpr double kFineCells = 32.0;

// Carves the views `others` over `box` (kFineCells cells along its longest
// side) and counts the cells as view `v` sees them.
FineTest CarveOthers(const std::vector<View>& views, const std::vector<int>& others, int v,
                     const Eigen::AlignedBox3d& box, const HullOptions& options) {
  FineTest result;
  const double cell = box.sizes().maxCoeff() / kFineCells;
  if (!(cell > 0)) return result;
  int n[3];
  Eigen::Vector3d origin;
  GridForBox(box, cell, n, &origin);
  const CarveGrid grid = MakeCarveGrid(views, n, origin, cell);
  CarveSettings settings;
  settings.outside = options.outside;
  const int num_others = static_cast<int>(others.size());
  settings.min_views = options.outside == OutsidePolicy::kOccupied
                           ? std::max(1, std::min(options.min_views, num_others))
                           : 1;
  settings.block_levels = 3;
  settings.num_threads = 1;
  settings.max_misses = std::max(0, std::min(options.max_misses, num_others - 1));
  settings.used = others;
  std::vector<uint8_t> kept(static_cast<size_t>(n[0]) * n[1] * n[2], 0);
  bool conservative = false;
  if (Carver(views, grid, settings, kept.data()).Run().occupied == 0) {
    conservative = true;
    result.conservative = true;
    settings.conservative = true;
    Carver(views, grid, settings, kept.data()).Run();
  }
  const View& view = views[v];
  for (int k = 0; k < n[2]; ++k) {
    for (int j = 0; j < n[1]; ++j) {
      for (int i = 0; i < n[0]; ++i) {
        if (!kept[i + static_cast<size_t>(n[0]) * (j + static_cast<size_t>(n[1]) * k)]) continue;
        ++result.cells;
        const Eigen::Vector3d centre = grid.World(i, j, k);
        if (view.camera->ToCamera(centre).z() > 0) ++result.in_front;
        if (ClassifyPoint(view, grid, v, i, j, k) >= 0) ++result.in_image;
        if (CellInView(view, grid, v, i, j, k, conservative) > 0) ++result.in_foreground;
      }
    }
  }
  return result;
}

}  // namespace

// CheckViewCones: with OutsidePolicy::kEmpty, a view into whose image less
// than this fraction of the other views' common volume projects fails.
constexpr double kMinInImage = 0.5;

std::vector<ViewConeCheck> CheckViewCones(const CameraSet& cameras,
                                          const std::vector<Mask>& masks,
                                          const HullOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("hull options: " + why);
  CheckViewCount(cameras, masks);
  const int n = static_cast<int>(cameras.cameras.size());
  std::vector<ViewConeCheck> checks(n);
  std::vector<View> views(n);
  std::vector<int> usable;
  std::vector<std::string> problems(n);
  for (int i = 0; i < n; ++i) problems[i] = PrepareView(cameras, masks, i, &views[i]);
  ParallelFor(n, ResolveThreads(options.num_threads), 1, [&](int64_t begin, int64_t end, int) {
    for (int64_t i = begin; i < end; ++i) {
      if (problems[i].empty()) BuildTable(&views[i]);
    }
  });
  for (int i = 0; i < n; ++i) {
    std::string problem = problems[i];
    if (problem.empty() && views[i].x1 < 0) problem = kEmptySilhouette;
    checks[i].label = views[i].label;
    if (!problem.empty()) {
      checks[i].usable = false;
      checks[i].meets_others = false;
      checks[i].problem = problem;
      continue;
    }
    checks[i].silhouette_rect =
        Eigen::Vector4d(views[i].x0, views[i].y0, views[i].x1, views[i].y1);
    usable.push_back(i);
  }
  if (usable.empty()) return checks;

  // The cones, and the box they are clipped from.
  std::vector<Eigen::Vector3d> centres;
  for (const int v : usable) centres.push_back(views[v].camera->Center());
  const Eigen::AlignedBox3d start = options.bbox ? *options.bbox : StartBox(centres);
  const double eps = 1e-12 * 0.5 * start.sizes().maxCoeff();
  std::vector<std::vector<HalfSpace>> spaces(n);
  for (const int v : usable) spaces[v] = ConeHalfSpaces(views[v], SilhouetteCone(views[v], options.outside));
  auto without = [&](const std::vector<int>& set, const std::vector<int>& left_out) {
    std::vector<int> rest;
    for (const int v : set) {
      if (std::find(left_out.begin(), left_out.end(), v) == left_out.end()) rest.push_back(v);
    }
    return rest;
  };

  // Cones that miss the given box on their own.
  std::vector<int> outside_box;
  if (options.bbox) {
    for (const int v : usable) {
      if (!ConeIntersection(spaces, {v}, start, eps).empty()) continue;
      outside_box.push_back(v);
      checks[v].meets_others = false;
      checks[v].problem =
          "its silhouette's cone does not reach the given bounding box (--bbox): the box, or "
          "this camera, in another place or frame?";
    }
    if (outside_box.size() == usable.size()) return checks;
  }
  const std::vector<int> candidates = without(usable, outside_box);

  // The fewest views whose leaving out leaves cones that share a volume.
  std::vector<int> bad;
  std::vector<std::vector<int>> ties;
  const int m = static_cast<int>(candidates.size());
  if (ConeIntersection(spaces, candidates, start, eps).empty()) {
    double tried = 0;
    for (int k = 1; k <= 3 && m - k >= 2 && ties.empty(); ++k) {
      std::vector<int> pick(k);
      std::iota(pick.begin(), pick.end(), 0);
      while (tried < 5000) {
        ++tried;
        std::vector<int> left_out;
        for (const int p : pick) left_out.push_back(candidates[p]);
        if (!ConeIntersection(spaces, without(candidates, left_out), start, eps).empty()) {
          ties.push_back(left_out);
        }
        int i = k - 1;
        while (i >= 0 && pick[i] == m - k + i) --i;
        if (i < 0) break;
        ++pick[i];
        for (int j = i + 1; j < k; ++j) pick[j] = pick[j - 1] + 1;
      }
    }
    if (ties.empty()) {
      for (const int v : candidates) {
        checks[v].meets_others = false;
        checks[v].problem =
            "the silhouette cones of the views share no volume, and none is left leaving up to 3 "
            "views out (more than 3 bad views, or the whole camera set in another frame than the "
            "silhouettes?)";
      }
      return checks;
    }
    bad = ties.front();
  }

  std::vector<std::string> fine_problem(n);
  for (int round = 0; round < 4; ++round) {
    const std::vector<int> agreeing = without(candidates, bad);
    std::vector<int> fine_failures;
    for (const int v : candidates) {
      ViewConeCheck& check = checks[v];
      const bool is_bad = std::find(bad.begin(), bad.end(), v) != bad.end();
      check.others = without(agreeing, {v});
      check.others_box.setEmpty();
      check.others_bounded = false;
      check.others_cells = 0;
      check.in_front = check.in_image = check.in_foreground = -1;
      check.others_in_view.reset();
      check.meets_others = !is_bad;
      check.problem = is_bad ? fine_problem[v] : "";
      if (check.others.empty()) continue;
      const std::vector<Polygon> others = ConeIntersection(spaces, check.others, start, eps);
      if (others.empty()) continue;  // only when a view failed the fine test; tested again
      const Eigen::AlignedBox3d box = PolyhedronBox(others);
      check.others_in_view = ProjectedRect(views[v], others);
      if (options.bbox || !ReachesStart(box, start)) {
        check.others_bounded = true;
        check.others_box = box;
      }
      if (is_bad && fine_problem[v].empty()) {
        check.problem = ConeMissReason(views[v], others, eps, check.others_in_view);
      }
    }
    // The fine tests, views in parallel.
    std::vector<FineTest> fines(n);
    ParallelFor(static_cast<int64_t>(candidates.size()), ResolveThreads(options.num_threads), 1,
                [&](int64_t begin, int64_t end, int) {
                  for (int64_t c = begin; c < end; ++c) {
                    const int v = candidates[c];
                    if (!checks[v].others_bounded) continue;
                    fines[v] = CarveOthers(views, checks[v].others, v, checks[v].others_box,
                                           options);
                  }
                });
    for (const int v : candidates) {
      ViewConeCheck& check = checks[v];
      const bool is_bad = std::find(bad.begin(), bad.end(), v) != bad.end();
      const FineTest& fine = fines[v];
      check.others_cells = fine.cells;
      if (fine.cells == 0) continue;
      const double cells = static_cast<double>(fine.cells);
      check.in_front = fine.in_front / cells;
      check.in_image = fine.in_image / cells;
      check.in_foreground = fine.in_foreground / cells;
      // Only a carve that found the others' common volume (centres in every
      // other silhouette) tells against this view.
      if (!is_bad && fine.in_foreground == 0 && !fine.conservative) {
        std::ostringstream text;
        text << "none of the other views' common volume (" << fine.cells
             << " cells of a coarse carve";
        if (fine.in_image > 0) {
          text << ", " << std::lround(100.0 * check.in_image) << "% of them inside its image)"
               << " projects into its silhouette, which lies at "
               << RectText(*check.silhouette_rect)
               << ": a flipped image axis, a mirrored or wrong image?";
        } else if (fine.in_front > 0) {
          text << ") projects inside its image: a wrong rotation or the wrong camera?";
        } else {
          text << ") lies in front of this camera: an inverted extrinsic or a camera looking "
                  "away?";
        }
        fine_problem[v] = text.str();
        fine_failures.push_back(v);
      } else if (!is_bad && !fine.conservative && options.outside == OutsidePolicy::kEmpty &&
                 check.in_image < kMinInImage) {
        // With --outside empty the subject is inside every image: a view
        // that sees less than half of what the others agree on would carve
        // the rest away (a wrong intrinsic, extrinsic or image size).
        std::ostringstream text;
        // Rounded down, as `poseinit cameras check` prints the fractions.
        text << "only " << std::floor(100.0 * check.in_image + 1e-9)
             << "% of the other views' common volume projects inside its image (and "
             << std::floor(100.0 * check.in_foreground + 1e-9)
             << "% into its silhouette); with --outside empty the subject must be inside "
                "every image: a wrong camera (intrinsics, extrinsic, image size)?";
        fine_problem[v] = text.str();
        fine_failures.push_back(v);
      }
    }
    if (fine_failures.empty() || round == 3) {
      for (const int v : fine_failures) {
        checks[v].meets_others = false;
        checks[v].problem = fine_problem[v];
      }
      break;
    }
    // A view that fails the fine test spoils the others' volume of the views
    // it is among: only the failure tested against the largest volume (the
    // one least spoilt) is taken, and the rest tested again without it.
    int worst = fine_failures.front();
    for (const int v : fine_failures) {
      if (fines[v].cells > fines[worst].cells) worst = v;
    }
    bad.push_back(worst);
    std::sort(bad.begin(), bad.end());
  }
  if (ties.size() > 1) {
    std::string others;
    for (size_t t = 1; t < ties.size() && t < 4; ++t) {
      others += (t > 1 ? "; " : "") + ViewList(ties[t]);
    }
    for (const int v : ties.front()) {
      checks[v].problem += " (or, as the cones alone go, " + others +
                           " instead: too few views agree to tell)";
    }
  }
  return checks;
}

}  // namespace poseinit

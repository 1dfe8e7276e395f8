// Copyright poseinit authors.
//
// The rasteriser. Per view, every vertex is moved into the camera frame and,
// when in front of the near plane, projected once. Each triangle is then
// tested against the pixel centres of its bounding box with three edge
// functions. An edge function is always evaluated from the edge's
// lexicographically smaller endpoint, so two triangles sharing an edge
// compute bit-identical values of opposite sign: a centre on (or within
// rounding of) a shared edge is inside at least one of them, never in a
// crack. Triangles crossing the near plane are clipped in the camera frame;
// a clip point is computed from its edge's lower-index vertex, so that
// neighbours agree on it too.
//
// Also the mask type's PNG input and output.
#include "poseinit/visualhull/render.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <exception>
#include <filesystem>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "poseinit/core/file_write.h"

namespace poseinit {
namespace {

struct Point2 {
  double x, y;
};

bool LexLess(const Point2& a, const Point2& b) {
  return a.x < b.x || (a.x == b.x && a.y < b.y);
}

// e(p) = cross(to - from, p - from), evaluated from the smaller endpoint.
struct EdgeFunction {
  double ox, oy;  // origin: the lexicographically smaller endpoint
  double dx, dy;  // direction from the origin to the other endpoint
  double sign;    // +1 when the edge runs from the origin, else -1

  EdgeFunction(const Point2& from, const Point2& to) {
    const bool forward = LexLess(from, to);
    const Point2& o = forward ? from : to;
    const Point2& e = forward ? to : from;
    ox = o.x;
    oy = o.y;
    dx = e.x - o.x;
    dy = e.y - o.y;
    sign = forward ? 1.0 : -1.0;
  }
  // The part of e that depends on the row only.
  double Row(double y) const { return dx * (y - oy); }
  double Eval(double row, double x) const {
    return sign * (row - dy * (x - ox));
  }
};

// Fills the pixels whose centres lie in the closed triangle (a, b, c).
void RasterizeTriangle(Point2 a, Point2 b, Point2 c, int width, int height,
                       uint8_t* pixels) {
  const double min_x = std::min({a.x, b.x, c.x});
  const double max_x = std::max({a.x, b.x, c.x});
  const double min_y = std::min({a.y, b.y, c.y});
  const double max_y = std::max({a.y, b.y, c.y});
  // Also rejects NaN (a failed distorted projection).
  if (!(max_x >= 0.0 && min_x <= width - 1.0 && max_y >= 0.0 &&
        min_y <= height - 1.0)) {
    return;
  }
  const int x0 = static_cast<int>(std::ceil(std::max(min_x, 0.0)));
  const int x1 = static_cast<int>(std::floor(std::min(max_x, width - 1.0)));
  const int y0 = static_cast<int>(std::ceil(std::max(min_y, 0.0)));
  const int y1 = static_cast<int>(std::floor(std::min(max_y, height - 1.0)));
  if (x0 > x1 || y0 > y1) return;

  const double area2 = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  if (area2 < 0) std::swap(b, c);
  const EdgeFunction e0(a, b), e1(b, c), e2(c, a);
  if (area2 != 0) {
    for (int y = y0; y <= y1; ++y) {
      const double r0 = e0.Row(y), r1 = e1.Row(y), r2 = e2.Row(y);
      uint8_t* row = pixels + static_cast<size_t>(y) * width;
      for (int x = x0; x <= x1; ++x) {
        const bool inside = e0.Eval(r0, x) >= 0 && e1.Eval(r1, x) >= 0 &&
                            e2.Eval(r2, x) >= 0;
        if (inside) row[x] = 255;
      }
    }
    return;
  }
  // Seen edge-on: the projection is a segment (or a point); centres on it,
  // within its bounding box, are on it.
  for (int y = y0; y <= y1; ++y) {
    const double r0 = e0.Row(y), r1 = e1.Row(y), r2 = e2.Row(y);
    uint8_t* row = pixels + static_cast<size_t>(y) * width;
    for (int x = x0; x <= x1; ++x) {
      if (e0.Eval(r0, x) == 0 && e1.Eval(r1, x) == 0 && e2.Eval(r2, x) == 0) {
        row[x] = 255;
      }
    }
  }
}

bool HasDistortion(const Camera& camera) {
  for (const double k : camera.distortion) {
    if (k != 0.0) return true;
  }
  return false;
}

// What one thread reuses from view to view.
struct Workspace {
  std::vector<Eigen::Vector3d> in_camera;  // vertices in the camera frame
  std::vector<Point2> pixel;               // their projections (when in front)
};

class ViewRenderer {
 public:
  ViewRenderer(const TriangleMesh& mesh, const Camera& camera,
               const RenderOptions& options, Workspace* workspace)
      : mesh_(mesh),
        camera_(camera),
        options_(options),
        distorted_(HasDistortion(camera)),
        ws_(*workspace) {}

  Mask Render() {
    Mask mask(camera_.width, camera_.height);
    const int num_vertices = mesh_.NumVertices();
    ws_.in_camera.resize(num_vertices);
    ws_.pixel.resize(num_vertices);
    const Eigen::Matrix3d& rotation = camera_.camera_from_world_rotation;
    const Eigen::Vector3d& translation = camera_.camera_from_world_translation;
    for (int v = 0; v < num_vertices; ++v) {
      const Eigen::Vector3d world = mesh_.vertices.row(v);
      const Eigen::Vector3d p = rotation * world + translation;
      ws_.in_camera[v] = p;
      if (p.z() >= options_.near) ws_.pixel[v] = ProjectCamera(p, world);
    }
    uint8_t* pixels = mask.pixels.data();
    const int width = camera_.width, height = camera_.height;
    const double near = options_.near;
    for (int f = 0; f < mesh_.NumFaces(); ++f) {
      const int i = mesh_.faces(f, 0), j = mesh_.faces(f, 1),
                k = mesh_.faces(f, 2);
      const Eigen::Vector3d& a = ws_.in_camera[i];
      const Eigen::Vector3d& b = ws_.in_camera[j];
      const Eigen::Vector3d& c = ws_.in_camera[k];
      if (options_.cull_back_faces && (b - a).cross(c - a).dot(a) > 0) {
        continue;
      }
      const int num_front = (a.z() >= near) + (b.z() >= near) + (c.z() >= near);
      if (num_front == 3) {
        RasterizeTriangle(ws_.pixel[i], ws_.pixel[j], ws_.pixel[k], width,
                          height, pixels);
      } else if (num_front > 0) {
        RasterizeClipped({i, j, k}, width, height, pixels);
      }
    }
    return mask;
  }

 private:
  Point2 ProjectCamera(const Eigen::Vector3d& in_camera,
                       const Eigen::Vector3d& world) const {
    if (distorted_) {
      const Eigen::Vector2d p = camera_.Project(world);
      return {p.x(), p.y()};
    }
    return {camera_.fx * (in_camera.x() / in_camera.z()) + camera_.cx,
            camera_.fy * (in_camera.y() / in_camera.z()) + camera_.cy};
  }

  // The point of edge (u, v) on the near plane, from the lower-index vertex.
  Point2 ClipPoint(int u, int v) const {
    if (v < u) std::swap(u, v);
    const Eigen::Vector3d& p = ws_.in_camera[u];
    const Eigen::Vector3d& q = ws_.in_camera[v];
    const double s = (options_.near - p.z()) / (q.z() - p.z());
    Eigen::Vector3d in_camera = p + s * (q - p);
    in_camera.z() = options_.near;
    const Eigen::Vector3d world =
        Eigen::Vector3d(mesh_.vertices.row(u)) +
        s * (Eigen::Vector3d(mesh_.vertices.row(v)) -
             Eigen::Vector3d(mesh_.vertices.row(u)));
    return ProjectCamera(in_camera, world);
  }

  // Sutherland-Hodgman against z >= near, then a fan.
  void RasterizeClipped(const std::array<int, 3>& corners, int width,
                        int height, uint8_t* pixels) const {
    Point2 polygon[4];
    int size = 0;
    for (int m = 0; m < 3; ++m) {
      const int u = corners[m], v = corners[(m + 1) % 3];
      const bool u_in = ws_.in_camera[u].z() >= options_.near;
      const bool v_in = ws_.in_camera[v].z() >= options_.near;
      if (u_in) polygon[size++] = ws_.pixel[u];
      if (u_in != v_in) polygon[size++] = ClipPoint(u, v);
    }
    for (int m = 1; m + 1 < size; ++m) {
      RasterizeTriangle(polygon[0], polygon[m], polygon[m + 1], width, height,
                        pixels);
    }
  }

  const TriangleMesh& mesh_;
  const Camera& camera_;
  const RenderOptions& options_;
  const bool distorted_;
  Workspace& ws_;
};

std::string CameraLabel(const Camera& camera, int index) {
  std::string label = "camera " + std::to_string(index);
  if (!camera.name.empty()) label += " (" + camera.name + ")";
  return label;
}

void CheckInputs(const TriangleMesh& mesh, const RenderOptions& options) {
  std::string why;
  if (!options.Check(&why)) {
    throw std::invalid_argument("render options: " + why);
  }
  if (!mesh.vertices.allFinite()) {
    for (int v = 0; v < mesh.NumVertices(); ++v) {
      if (!mesh.vertices.row(v).allFinite()) {
        throw std::invalid_argument("mesh: vertex " + std::to_string(v) +
                                    " has a non-finite coordinate");
      }
    }
  }
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.faces(f, k);
      if (v < 0 || v >= mesh.NumVertices()) {
        throw std::invalid_argument(
            "mesh: face " + std::to_string(f) + " refers to vertex " +
            std::to_string(v) + " of " + std::to_string(mesh.NumVertices()));
      }
    }
  }
}

void CheckCamera(const Camera& camera, const std::string& label) {
  std::string why;
  if (!camera.Check(&why)) throw std::invalid_argument(label + ": " + why);
}

}  // namespace

bool RenderOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  if (!(std::isfinite(near) && near > 0)) {
    std::ostringstream value;
    value << near;
    return fail("near must be finite and positive, not " + value.str());
  }
  if (num_threads < 0) {
    return fail("num_threads must be >= 0, not " + std::to_string(num_threads));
  }
  return true;
}

Mask RenderSilhouette(const TriangleMesh& mesh, const Camera& camera,
                      const RenderOptions& options) {
  CheckInputs(mesh, options);
  CheckCamera(camera, "camera" + (camera.name.empty() ? std::string()
                                                      : " " + camera.name));
  Workspace workspace;
  return ViewRenderer(mesh, camera, options, &workspace).Render();
}

std::vector<Mask> RenderSilhouettes(const TriangleMesh& mesh,
                                    const CameraSet& cameras,
                                    const RenderOptions& options) {
  CheckInputs(mesh, options);
  const int num_views = static_cast<int>(cameras.cameras.size());
  for (int i = 0; i < num_views; ++i) {
    CheckCamera(cameras.cameras[i], CameraLabel(cameras.cameras[i], i));
  }
  std::vector<Mask> masks(num_views);
  int num_threads = options.num_threads > 0
                        ? options.num_threads
                        : static_cast<int>(std::thread::hardware_concurrency());
  num_threads = std::max(1, std::min(num_threads, num_views));

  std::atomic<int> next_view{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto work = [&]() {
    try {
      Workspace workspace;
      for (int view = next_view++; view < num_views; view = next_view++) {
        masks[view] = ViewRenderer(mesh, cameras.cameras[view], options,
                                   &workspace)
                          .Render();
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
    }
  };
  if (num_threads == 1) {
    work();
  } else {
    std::vector<std::thread> threads;
    threads.reserve(num_threads - 1);
    for (int t = 1; t < num_threads; ++t) threads.emplace_back(work);
    work();
    for (std::thread& thread : threads) thread.join();
  }
  if (failure) std::rethrow_exception(failure);
  return masks;
}

// ---------------------------------------------------------------------------
// Mask

int64_t Mask::CountForeground() const {
  int64_t count = 0;
  for (const uint8_t value : pixels) count += value != 0;
  return count;
}

// MaskReadOptions::Check and ReadMask: silhouette.cc.

void WriteMask(const std::string& path, const Mask& mask) {
  if (mask.width <= 0 || mask.height <= 0 ||
      mask.pixels.size() !=
          static_cast<size_t>(mask.width) * static_cast<size_t>(mask.height)) {
    throw std::invalid_argument(
        path + ": cannot write a mask of " + std::to_string(mask.width) + "x" +
        std::to_string(mask.height) + " with " +
        std::to_string(mask.pixels.size()) + " pixels");
  }
  cv::Mat image(mask.height, mask.width, CV_8UC1);
  for (int y = 0; y < mask.height; ++y) {
    for (int x = 0; x < mask.width; ++x) {
      image.at<uint8_t>(y, x) = mask.At(x, y) ? 255 : 0;
    }
  }
  // Encoded in memory, then one checked write: cv::imwrite does not
  // report a failed write (a full disk).
  const std::string ext = std::filesystem::path(path).extension().string();
  std::vector<uchar> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(ext.empty() ? ".png" : ext, image, bytes);
  } catch (const cv::Exception&) {
    throw std::invalid_argument(path + ": cannot encode the image as '" + ext + "'");
  }
  if (!ok) throw std::invalid_argument(path + ": cannot encode the image as '" + ext + "'");
  WriteFileBytes(path, std::string(bytes.begin(), bytes.end()));
}

}  // namespace poseinit

// Copyright poseinit authors.
#include "poseinit/pipeline/bench_render.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "poseinit/visualhull/camera.h"
#include "poseinit/visualhull/mesh_io.h"
#include "poseinit/visualhull/rig.h"

namespace poseinit {
namespace {

constexpr double kPi = 3.14159265358979323846;

// An ellipsoid around the segment p-q: semi-axis |q - p| / 2 + overlap
// along it, `across_x` and `across_z` across it (the first in the plane of
// the segment and world X where possible).
struct Part {
  Eigen::Vector3d p, q;
  double across_x, across_z;
};

// Appends a UV ellipsoid with `rings` latitude bands and `sectors`
// longitudes: 2 * sectors * (rings - 1) triangles, outward.
void AppendEllipsoid(const Part& part, int rings, int sectors,
                     std::vector<Eigen::Vector3d>* vertices,
                     std::vector<Eigen::Vector3i>* faces) {
  const Eigen::Vector3d centre = (part.p + part.q) / 2;
  const Eigen::Vector3d axis = (part.q - part.p).normalized();
  const double along = (part.q - part.p).norm() / 2 +
                       0.3 * std::min(part.across_x, part.across_z);
  Eigen::Vector3d e1 = axis.cross(Eigen::Vector3d::UnitZ());
  if (e1.norm() < 1e-6) e1 = axis.cross(Eigen::Vector3d::UnitX());
  e1.normalize();
  const Eigen::Vector3d e2 = axis.cross(e1);
  const int first = static_cast<int>(vertices->size());
  vertices->push_back(centre + along * axis);  // pole at theta = 0
  for (int i = 1; i < rings; ++i) {
    const double theta = kPi * i / rings;
    for (int j = 0; j < sectors; ++j) {
      const double phi = 2 * kPi * j / sectors;
      vertices->push_back(centre + along * std::cos(theta) * axis +
                          part.across_x * std::sin(theta) * std::cos(phi) * e1 +
                          part.across_z * std::sin(theta) * std::sin(phi) * e2);
    }
  }
  vertices->push_back(centre - along * axis);  // pole at theta = pi
  const int south = static_cast<int>(vertices->size()) - 1;
  auto ring = [first, sectors](int i, int j) {
    return first + 1 + (i - 1) * sectors + (j % sectors);
  };
  // (axis, e1, e2) is right-handed; increasing phi turns from e1 to e2, so
  // (pole, ring j + 1, ring j) faces out at the theta = 0 pole.
  const int start = static_cast<int>(faces->size());
  for (int j = 0; j < sectors; ++j) {
    faces->emplace_back(first, ring(1, j + 1), ring(1, j));
    faces->emplace_back(south, ring(rings - 1, j), ring(rings - 1, j + 1));
  }
  for (int i = 1; i + 1 < rings; ++i) {
    for (int j = 0; j < sectors; ++j) {
      faces->emplace_back(ring(i, j), ring(i, j + 1), ring(i + 1, j + 1));
      faces->emplace_back(ring(i, j), ring(i + 1, j + 1), ring(i + 1, j));
    }
  }
  // Make sure of the orientation: positive volume about the centre.
  double six_volume = 0;
  for (size_t f = start; f < faces->size(); ++f) {
    const Eigen::Vector3i& face = (*faces)[f];
    six_volume += ((*vertices)[face[0]] - centre)
                      .dot(((*vertices)[face[1]] - centre)
                               .cross((*vertices)[face[2]] - centre));
  }
  if (six_volume < 0) {
    for (size_t f = start; f < faces->size(); ++f) {
      std::swap((*faces)[f][1], (*faces)[f][2]);
    }
  }
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

}  // namespace

bool BenchRenderOptions::Check(std::string* why) const {
  std::ostringstream reason;
  std::string render_why;
  if (target_faces < 1000) {
    reason << "target_faces is " << target_faces << " (at least 1000)";
  } else if (num_cameras < 1) {
    reason << "num_cameras is " << num_cameras << " (at least 1)";
  } else if (width <= 0 || height <= 0) {
    reason << "image size " << width << "x" << height << " is not positive";
  } else if (!(fov_degrees > 0 && fov_degrees < 180)) {
    reason << "fov_degrees " << fov_degrees << " is not in (0, 180)";
  } else if (!(std::isfinite(radius) && radius > 0)) {
    reason << "radius " << radius << " is not positive and finite";
  } else if (!std::isfinite(camera_height)) {
    reason << "camera_height is not finite";
  } else if (repeat < 1) {
    reason << "repeat is " << repeat << " (at least 1)";
  } else if (warmup < 0) {
    reason << "warmup is " << warmup << " (at least 0)";
  } else if (!render.Check(&render_why)) {
    reason << "render options: " << render_why;
  } else {
    return true;
  }
  if (why != nullptr) *why = reason.str();
  return false;
}

TriangleMesh MakeBenchFigure(int target_faces) {
  // Joint positions of a 1.75 m figure (left is +X), arms out by ~15 deg.
  std::vector<Part> parts = {
      {{0, 1.56, 0.0}, {0, 1.73, 0.01}, 0.085, 0.10},   // head
      {{0, 1.44, 0.0}, {0, 1.56, 0.0}, 0.05, 0.05},     // neck
      {{0, 1.05, 0.0}, {0, 1.44, 0.0}, 0.16, 0.10},     // torso
      {{0, 0.86, 0.0}, {0, 1.04, 0.0}, 0.16, 0.10},     // pelvis
  };
  for (const double side : {1.0, -1.0}) {
    parts.push_back({{side * 0.20, 1.42, 0}, {side * 0.30, 1.15, 0}, 0.05, 0.05});
    parts.push_back({{side * 0.30, 1.15, 0}, {side * 0.38, 0.90, 0.03}, 0.04, 0.04});
    parts.push_back({{side * 0.38, 0.90, 0.03}, {side * 0.41, 0.74, 0.04}, 0.045, 0.02});
    parts.push_back({{side * 0.09, 0.90, 0}, {side * 0.11, 0.49, 0}, 0.075, 0.075});
    parts.push_back({{side * 0.11, 0.49, 0}, {side * 0.12, 0.08, -0.01}, 0.055, 0.055});
    parts.push_back({{side * 0.12, 0.04, -0.05}, {side * 0.13, 0.04, 0.17}, 0.045, 0.035});
  }
  // 2 s (r - 1) faces per part with s = 2 r sectors for r rings.
  const double per_part = static_cast<double>(target_faces) / parts.size();
  const int rings = std::max(3, static_cast<int>(std::lround(
                                    0.5 + std::sqrt(0.25 + per_part / 4.0))));
  const int sectors = std::max(
      3, static_cast<int>(std::lround(per_part / (2.0 * (rings - 1)))));
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> faces;
  for (const Part& part : parts) {
    AppendEllipsoid(part, rings, sectors, &vertices, &faces);
  }
  TriangleMesh mesh;
  mesh.vertices.resize(static_cast<Eigen::Index>(vertices.size()), 3);
  for (size_t i = 0; i < vertices.size(); ++i) {
    mesh.vertices.row(static_cast<Eigen::Index>(i)) = vertices[i];
  }
  mesh.faces.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i) {
    mesh.faces.row(static_cast<Eigen::Index>(i)) = faces[i];
  }
  return mesh;
}

BenchRenderResult RunBenchRender(const BenchRenderOptions& options) {
  std::string why;
  if (!options.Check(&why)) {
    throw std::invalid_argument("bench render options: " + why);
  }
  BenchRenderResult result;
  result.options = options;
  TriangleMesh mesh;
  if (options.mesh_path.empty()) {
    mesh = MakeBenchFigure(options.target_faces);
    result.mesh_source = "generated figure";
  } else {
    mesh = ReadMesh(options.mesh_path);
    result.mesh_source = options.mesh_path;
  }
  result.num_vertices = mesh.NumVertices();
  result.num_faces = mesh.NumFaces();

  RigOptions rig;
  rig.cameras = options.num_cameras;
  rig.radius = options.radius;
  rig.height = options.camera_height;
  if (!options.mesh_path.empty()) {
    // Centre the ring on the mesh's bounding box, at the same height above
    // its centre as for the generated figure.
    const Eigen::Vector3d centre =
        (mesh.vertices.colwise().minCoeff() + mesh.vertices.colwise().maxCoeff())
            .transpose() / 2;
    rig.height = centre.y() + (options.camera_height - rig.target.y());
    rig.target = centre;
  }
  rig.width = options.width;
  rig.height_px = options.height;
  rig.fov_degrees = options.fov_degrees;
  const CameraSet cameras = MakeRing(rig);
  result.num_views = static_cast<int>(cameras.cameras.size());
  result.width = options.width;
  result.height = options.height;
  result.num_threads =
      std::min(result.num_views,
               options.render.num_threads > 0
                   ? options.render.num_threads
                   : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));

  std::vector<Mask> masks;
  for (int i = 0; i < options.warmup; ++i) {
    masks = RenderSilhouettes(mesh, cameras, options.render);
  }
  for (int i = 0; i < options.repeat; ++i) {
    const auto start = std::chrono::steady_clock::now();
    masks = RenderSilhouettes(mesh, cameras, options.render);
    const auto stop = std::chrono::steady_clock::now();
    result.times_ms.push_back(
        std::chrono::duration<double, std::milli>(stop - start).count());
  }
  for (const Mask& mask : masks) {
    result.foreground_pixels.push_back(mask.CountForeground());
  }
  result.median_ms = Median(result.times_ms);
  result.best_ms = *std::min_element(result.times_ms.begin(), result.times_ms.end());
  result.worst_ms = *std::max_element(result.times_ms.begin(), result.times_ms.end());
  result.mean_ms =
      std::accumulate(result.times_ms.begin(), result.times_ms.end(), 0.0) /
      result.times_ms.size();
  return result;
}

std::string BenchRenderReport(const BenchRenderResult& result) {
  std::ostringstream out;
  out << "subject: " << result.mesh_source << ", " << result.num_vertices
      << " vertices, " << result.num_faces << " triangles\n";
  out << "views: " << result.num_views << " of " << result.width << "x"
      << result.height << ", " << result.num_threads << " threads; foreground";
  int64_t total = 0;
  for (const int64_t count : result.foreground_pixels) total += count;
  out << " " << total / std::max<size_t>(1, result.foreground_pixels.size())
      << " pixels per view on average\n";
  char line[200];
  std::snprintf(line, sizeof(line),
                "RenderSilhouettes, %zu calls: median %.2f ms, best %.2f ms, "
                "worst %.2f ms, mean %.2f ms (target: at most 50 ms)\n",
                result.times_ms.size(), result.median_ms, result.best_ms,
                result.worst_ms, result.mean_ms);
  out << line;
  return out.str();
}

std::string BenchRenderJson(const BenchRenderResult& result, int indent) {
  nlohmann::ordered_json json;
  const BenchRenderOptions& o = result.options;
  json["schema_version"] = 1;
  json["benchmark"] = "render";
  json["options"] = {{"target_faces", o.target_faces},
                     {"mesh_path", o.mesh_path},
                     {"num_cameras", o.num_cameras},
                     {"width", o.width},
                     {"height", o.height},
                     {"fov_degrees", o.fov_degrees},
                     {"radius", o.radius},
                     {"camera_height", o.camera_height},
                     {"repeat", o.repeat},
                     {"warmup", o.warmup},
                     {"num_threads", o.render.num_threads},
                     {"near", o.render.near},
                     {"cull_back_faces", o.render.cull_back_faces}};
  json["mesh"] = {{"source", result.mesh_source},
                  {"vertices", result.num_vertices},
                  {"faces", result.num_faces}};
  json["views"] = result.num_views;
  json["width"] = result.width;
  json["height"] = result.height;
  json["threads"] = result.num_threads;
  json["median_ms"] = result.median_ms;
  json["best_ms"] = result.best_ms;
  json["worst_ms"] = result.worst_ms;
  json["mean_ms"] = result.mean_ms;
  json["times_ms"] = result.times_ms;
  json["foreground_pixels"] = result.foreground_pixels;
  return json.dump(indent);
}

}  // namespace poseinit

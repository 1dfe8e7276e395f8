// Copyright poseinit authors.
#include "poseinit/pipeline/bench_hull.h"

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "poseinit/visualhull/camera.h"
#include "poseinit/visualhull/mesh.h"
#include "poseinit/visualhull/render.h"
#include "poseinit/visualhull/rig.h"
#include "poseinit/visualhull/synthetic_human.h"

namespace poseinit {
namespace {

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// An icosphere of 20 * 4^5 faces.
TriangleMesh MakeSphere(double radius, const Eigen::Vector3d& centre) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {
      {-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
      {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<Eigen::Vector3i> f = {
      {0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
      {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
      {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
      {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int level = 0; level < 5; ++level) {
    std::vector<Eigen::Vector3i> next;
    // Midpoints by edge: by_vertex[lo] lists (hi, midpoint index).
    std::vector<std::vector<std::pair<int, int>>> by_vertex(v.size());
    auto lookup = [&](int a, int b) {
      const int lo = std::min(a, b), hi = std::max(a, b);
      for (const auto& entry : by_vertex[lo]) {
        if (entry.first == hi) return entry.second;
      }
      v.push_back((v[a] + v[b]).normalized());
      const int index = static_cast<int>(v.size()) - 1;
      by_vertex[lo].emplace_back(hi, index);
      return index;
    };
    for (const Eigen::Vector3i& face : f) {
      const int a = lookup(face[0], face[1]);
      const int b = lookup(face[1], face[2]);
      const int c = lookup(face[2], face[0]);
      next.emplace_back(face[0], a, c);
      next.emplace_back(face[1], b, a);
      next.emplace_back(face[2], c, b);
      next.emplace_back(a, b, c);
    }
    f = next;
  }
  TriangleMesh mesh;
  mesh.vertices.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (size_t i = 0; i < v.size(); ++i) {
    mesh.vertices.row(static_cast<Eigen::Index>(i)) = (centre + radius * v[i]).transpose();
  }
  mesh.faces.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (size_t i = 0; i < f.size(); ++i) mesh.faces.row(static_cast<Eigen::Index>(i)) = f[i];
  return mesh;
}

nlohmann::json HullOptionsJson(const HullOptions& options) {
  nlohmann::json json = {
      {"resolution", options.resolution},
      {"voxel_size", options.voxel_size},
      {"outside", ToString(options.outside)},
      {"min_views", options.min_views},
      {"block_levels", options.block_levels},
      {"num_threads", options.num_threads},
      {"extract_surface", options.extract_surface},
      {"surface_offset", options.surface_offset},
      {"max_vertices", options.max_vertices},
      {"blur_sigma", options.blur_sigma},
      {"collapse_edges_below", options.collapse_edges_below},
      {"smoothing_iterations", options.smoothing_iterations},
      {"keep_largest_component", options.keep_largest_component},
      {"min_component_faces", options.min_component_faces},
  };
  if (options.bbox) {
    json["bbox"] = {options.bbox->min().x(), options.bbox->min().y(), options.bbox->min().z(),
                    options.bbox->max().x(), options.bbox->max().y(), options.bbox->max().z()};
  }
  return json;
}

}  // namespace

HullOptions DefaultBenchHullOptions() {
  HullOptions options;
  options.num_threads = 2;
  return options;
}

bool BenchHullOptions::Check(std::string* why) const {
  std::ostringstream reason;
  std::string hull_why;
  const std::vector<std::string>& poses = NamedPoseNames();
  if (subject != "human" && subject != "sphere") {
    reason << "subject '" << subject << "' is neither 'human' nor 'sphere'";
  } else if (subject == "human" && std::find(poses.begin(), poses.end(), pose) == poses.end()) {
    reason << "pose '" << pose << "' is not a named pose";
  } else if (resolutions.empty() || view_counts.empty()) {
    reason << "no resolution or no view count to time";
  } else if (std::any_of(resolutions.begin(), resolutions.end(),
                         [](int r) { return r < 4 || r > 2048; })) {
    reason << "a resolution is outside [4, 2048]";
  } else if (std::any_of(view_counts.begin(), view_counts.end(), [](int v) { return v < 2; })) {
    reason << "a view count is below 2";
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
  } else if (!hull.Check(&hull_why)) {
    reason << "hull options: " << hull_why;
  } else {
    return true;
  }
  if (why != nullptr) *why = reason.str();
  return false;
}

BenchHullResult RunBenchHull(const BenchHullOptions& options,
                             const std::function<void(const BenchHullProgress&)>& progress) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("bench hull options: " + why);
  BenchHullResult result;
  result.options = options;
  result.width = options.width;
  result.height = options.height;
  const Eigen::Vector3d target(0, 0.9, 0);
  TriangleMesh mesh;
  if (options.subject == "human") {
    mesh = MakeSyntheticHuman(NamedPose(options.pose), BodyShape()).mesh;
    result.subject = "human (" + options.pose + ")";
  } else {
    mesh = MakeSphere(0.5, target);
    result.subject = "sphere";
  }
  result.subject_vertices = mesh.NumVertices();

  const int count = static_cast<int>(options.view_counts.size() * options.resolutions.size());
  int index = 0;
  for (const int views : options.view_counts) {
    RigOptions rig;
    rig.cameras = views;
    rig.width = options.width;
    rig.height_px = options.height;
    rig.fov_degrees = options.fov_degrees;
    rig.radius = options.radius;
    rig.height = options.camera_height;
    rig.target = target;
    const CameraSet cameras = MakeRing(rig);
    const std::vector<Mask> masks = RenderSilhouettes(mesh, cameras);
    for (const int resolution : options.resolutions) {
      if (progress) progress({views, resolution, index, count});
      ++index;
      HullOptions hull = options.hull;
      hull.resolution = resolution;
      hull.voxel_size = 0;
      HullResult last;
      for (int i = 0; i < options.warmup; ++i) last = CarveVisualHull(cameras, masks, hull);
      std::vector<double> masks_ms, volume_ms, carve_ms, field_ms, surface_ms, total_ms;
      for (int i = 0; i < options.repeat; ++i) {
        const auto start = std::chrono::steady_clock::now();
        last = CarveVisualHull(cameras, masks, hull);
        const auto stop = std::chrono::steady_clock::now();
        total_ms.push_back(std::chrono::duration<double, std::milli>(stop - start).count());
        masks_ms.push_back(1e3 * last.timings.masks);
        volume_ms.push_back(1e3 * last.timings.volume);
        carve_ms.push_back(1e3 * last.timings.carve);
        field_ms.push_back(1e3 * last.timings.field);
        surface_ms.push_back(1e3 * last.timings.surface);
      }
      BenchHullRow row;
      row.views = views;
      row.resolution = resolution;
      row.nx = last.occupancy.nx;
      row.ny = last.occupancy.ny;
      row.nz = last.occupancy.nz;
      row.occupied = last.num_occupied;
      row.mesh_vertices = last.mesh.NumVertices();
      row.surface_passes = last.surface_passes;
      row.masks_ms = Median(masks_ms);
      row.volume_ms = Median(volume_ms);
      row.carve_ms = Median(carve_ms);
      row.field_ms = Median(field_ms);
      row.surface_ms = Median(surface_ms);
      row.total_ms = Median(total_ms);
      row.best_ms = *std::min_element(total_ms.begin(), total_ms.end());
      row.worst_ms = *std::max_element(total_ms.begin(), total_ms.end());
      result.rows.push_back(row);
      result.num_threads = last.num_threads;
    }
  }
  return result;
}

std::string BenchHullTable(const BenchHullResult& result) {
  std::ostringstream out;
  out << "CarveVisualHull with surface extraction: " << result.subject << " ("
      << result.subject_vertices << " vertices), views of " << result.width << "x"
      << result.height << ", " << result.num_threads << " threads, median of "
      << result.options.repeat << " calls (ms)\n";
  char line[256];
  std::snprintf(line, sizeof(line), "%5s %5s %15s %9s %6s %6s %6s %6s %6s %7s %7s %7s\n",
                "views", "res", "grid", "occupied", "verts", "masks", "volume", "carve",
                "field", "surface", "total", "worst");
  out << line;
  for (const BenchHullRow& row : result.rows) {
    const std::string grid = std::to_string(row.nx) + "x" + std::to_string(row.ny) + "x" +
                             std::to_string(row.nz);
    std::snprintf(line, sizeof(line),
                  "%5d %5d %15s %9lld %6d %6.1f %6.1f %6.1f %6.1f %7.1f %7.1f %7.1f%s\n",
                  row.views, row.resolution, grid.c_str(), static_cast<long long>(row.occupied),
                  row.mesh_vertices, row.masks_ms, row.volume_ms, row.carve_ms, row.field_ms,
                  row.surface_ms, row.total_ms, row.worst_ms,
                  row.views == 8 && row.resolution == 128
                      ? (row.total_ms <= 60.0 ? "  (target 60: met)" : "  (target 60: MISSED)")
                      : "");
    out << line;
  }
  return out.str();
}

std::string BenchHullJson(const BenchHullResult& result, int indent) {
  const BenchHullOptions& o = result.options;
  nlohmann::json json = {
      {"schema_version", 1},
      {"benchmark", "hull"},
      {"subject", result.subject},
      {"subject_vertices", result.subject_vertices},
      {"width", result.width},
      {"height", result.height},
      {"threads", result.num_threads},
      {"options",
       {{"subject", o.subject},
        {"pose", o.pose},
        {"resolutions", o.resolutions},
        {"view_counts", o.view_counts},
        {"width", o.width},
        {"height", o.height},
        {"fov_degrees", o.fov_degrees},
        {"radius", o.radius},
        {"camera_height", o.camera_height},
        {"repeat", o.repeat},
        {"warmup", o.warmup},
        {"hull", HullOptionsJson(o.hull)}}},
  };
  nlohmann::json rows = nlohmann::json::array();
  for (const BenchHullRow& row : result.rows) {
    rows.push_back({{"views", row.views},
                    {"resolution", row.resolution},
                    {"grid", {row.nx, row.ny, row.nz}},
                    {"occupied", row.occupied},
                    {"mesh_vertices", row.mesh_vertices},
                    {"surface_passes", row.surface_passes},
                    {"masks_ms", row.masks_ms},
                    {"volume_ms", row.volume_ms},
                    {"carve_ms", row.carve_ms},
                    {"field_ms", row.field_ms},
                    {"surface_ms", row.surface_ms},
                    {"total_ms", row.total_ms},
                    {"best_ms", row.best_ms},
                    {"worst_ms", row.worst_ms}});
  }
  json["results"] = rows;
  return json.dump(indent);
}

}  // namespace poseinit

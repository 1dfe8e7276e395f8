// Copyright poseinit authors. The renderer's benchmark: 8 silhouettes of
// 640 x 480 from a 50k-triangle subject (issue 3: at most 50 ms).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "poseinit/visualhull/mesh.h"
#include "poseinit/visualhull/render.h"

namespace poseinit {

/// Options of the render benchmark.
struct BenchRenderOptions {
  /// Triangles of the generated subject (MakeBenchFigure); about, >= 1000.
  int target_faces = 50000;
  /// Time this mesh instead of the generated one (OBJ, OFF, PLY, STL, glTF; +Y
  /// up, metres: the ring looks at the centre of its bounding box, from
  /// camera_height - 0.9 above it); empty for the generated subject.
  std::string mesh_path;
  /// The camera ring (rig.h, MakeRing): number of cameras, image size,
  /// horizontal field of view in degrees, distance from the vertical axis
  /// and height of the cameras, in metres; they look at (0, 0.9, 0).
  int num_cameras = 8;
  int width = 640;
  int height = 480;
  double fov_degrees = 60.0;
  double radius = 3.0;
  double camera_height = 1.2;
  /// RenderSilhouettes calls timed; the result reports their median and
  /// worst. Each call renders all views, in parallel per `render`.
  int repeat = 21;
  /// Untimed calls before timing.
  int warmup = 2;
  /// Passed to RenderSilhouettes (2 threads by default).
  RenderOptions render;

  /// False, with the reason, unless the counts and sizes are positive
  /// (warmup >= 0, target_faces >= 1000), the field of view in (0, 180) and
  /// `render` passes its own Check().
  bool Check(std::string* why = nullptr) const;
};

/// What RunBenchRender measured.
struct BenchRenderResult {
  /// "generated figure" or the mesh's path, and its size.
  std::string mesh_source;
  int num_vertices = 0;
  int num_faces = 0;
  /// Views rendered per call, their size, and the threads used.
  int num_views = 0;
  int width = 0;
  int height = 0;
  int num_threads = 0;
  /// Wall time of each timed RenderSilhouettes call, in milliseconds, in
  /// the order of the calls.
  std::vector<double> times_ms;
  /// Median, smallest, largest and mean of times_ms.
  double median_ms = 0.0;
  double best_ms = 0.0;
  double worst_ms = 0.0;
  double mean_ms = 0.0;
  /// Foreground pixels of each view (the same in every call).
  std::vector<int64_t> foreground_pixels;
  /// The options used.
  BenchRenderOptions options;
};

/// The benchmark's subject: a standing figure 1.75 m tall (+Y up, feet on
/// y = 0, facing +Z, arms slightly away from the body) made of 16
/// overlapping closed UV ellipsoids (head, neck, torso, pelvis, upper arms,
/// forearms, hands, thighs, shins, feet) of about target_faces triangles in
/// all. Overlapping, so not one manifold: a renderer's load, not a subject
/// for the later stages.
TriangleMesh MakeBenchFigure(int target_faces = 50000);

/// Builds the subject (or reads options.mesh_path) and the ring, renders
/// `warmup` times untimed, then times `repeat` calls of RenderSilhouettes
/// with std::chrono::steady_clock. Throws std::invalid_argument when the
/// options fail Check() or the mesh cannot be read.
BenchRenderResult RunBenchRender(const BenchRenderOptions& options);

/// A few lines of text: the subject, the views, and median / best / worst /
/// mean milliseconds per call, against the 50 ms target.
std::string BenchRenderReport(const BenchRenderResult& result);

/// One JSON object:
///   {"schema_version": 1, "benchmark": "render", "options": {...},
///    "mesh": {"source": ..., "vertices": ..., "faces": ...},
///    "views": 8, "width": 640, "height": 480, "threads": 2,
///    "median_ms": ..., "best_ms": ..., "worst_ms": ..., "mean_ms": ...,
///    "times_ms": [...], "foreground_pixels": [...]}
/// (indent < 0: one line).
std::string BenchRenderJson(const BenchRenderResult& result, int indent = 2);

}  // namespace poseinit

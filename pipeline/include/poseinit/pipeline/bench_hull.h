// Copyright poseinit authors. The visual hull's benchmark: CarveVisualHull,
// surface extraction included, against the grid resolution and the number
// of views (issue 4: 8 views of 640 x 480 into a 128^3 grid in at most 60 ms
// on 2 cores).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "poseinit/visualhull/hull.h"

namespace poseinit {

/// The hull options of the benchmark: the defaults with 2 threads.
HullOptions DefaultBenchHullOptions();

/// Options of the hull benchmark.
struct BenchHullOptions {
  /// The subject: "human" (MakeSyntheticHuman in `pose`, 1.75 m, +Y up) or
  /// "sphere" (radius 0.5 m at the ring's target: a cubic working volume,
  /// so that "128" is a full 128^3 grid).
  std::string subject = "human";
  /// A NamedPose name, for the human.
  std::string pose = "tpose";
  /// Grid resolutions (HullOptions::resolution: voxels along the longest
  /// side of the working volume) and numbers of views (cameras of the ring)
  /// to time, every combination.
  std::vector<int> resolutions = {64, 128, 256};
  std::vector<int> view_counts = {4, 8, 12};
  /// The camera ring (rig.h, MakeRing): image size, horizontal field of
  /// view in degrees, distance from the vertical axis and height of the
  /// cameras in metres; they look at (0, 0.9, 0).
  int width = 640;
  int height = 480;
  double fov_degrees = 60.0;
  double radius = 3.0;
  double camera_height = 1.2;
  /// Timed CarveVisualHull calls per combination (the rows give medians),
  /// and untimed calls before them.
  int repeat = 11;
  int warmup = 2;
  /// Passed to CarveVisualHull with `resolution` replaced (2 threads by
  /// default).
  HullOptions hull = DefaultBenchHullOptions();

  /// False, with the reason, unless the subject and pose are known, the
  /// lists are non-empty with resolutions in [4, 2048] and view counts >= 2,
  /// the sizes positive, the field of view in (0, 180), repeat >= 1, warmup
  /// >= 0, and `hull` passes its own Check().
  bool Check(std::string* why = nullptr) const;
};

/// The timings of one resolution and view count.
struct BenchHullRow {
  int views = 0;
  int resolution = 0;
  /// The grid, and what the carve and the surface came to (the same in
  /// every call).
  int nx = 0, ny = 0, nz = 0;
  int64_t occupied = 0;
  int mesh_vertices = 0;
  int surface_passes = 0;
  /// Medians over the timed calls, in milliseconds, of each step
  /// (HullTimings) and of the whole call.
  double masks_ms = 0.0;
  double volume_ms = 0.0;
  double carve_ms = 0.0;
  double field_ms = 0.0;
  double surface_ms = 0.0;
  double total_ms = 0.0;
  /// Smallest and largest total of the timed calls.
  double best_ms = 0.0;
  double worst_ms = 0.0;
};

/// What RunBenchHull measured.
struct BenchHullResult {
  /// "human (tpose)" or "sphere", with the true mesh's size.
  std::string subject;
  int subject_vertices = 0;
  /// One row per view count (in options order) and resolution (in options
  /// order).
  std::vector<BenchHullRow> rows;
  int width = 0;
  int height = 0;
  /// Threads CarveVisualHull used.
  int num_threads = 0;
  /// The options used.
  BenchHullOptions options;
};

/// Reported before each combination is timed.
struct BenchHullProgress {
  int views = 0;
  int resolution = 0;
  /// 0-based index of the combination, and their number.
  int index = 0;
  int count = 0;
};

/// Builds the subject, renders it once per view count through a ring
/// (RenderSilhouettes, untimed), then for each resolution calls
/// CarveVisualHull `warmup` times untimed and `repeat` times timed with
/// std::chrono::steady_clock (the whole call, and each step from
/// HullResult::timings). Throws std::invalid_argument when the options fail
/// Check().
BenchHullResult RunBenchHull(const BenchHullOptions& options,
                             const std::function<void(const BenchHullProgress&)>& progress = {});

/// A fixed-width text table: views, resolution, grid, occupied voxels, mesh
/// vertices, and the median milliseconds of each step and in total, with
/// the 60 ms target of 8 views at 128 noted; a header line first.
std::string BenchHullTable(const BenchHullResult& result);

/// One JSON object:
///   {"schema_version": 1, "benchmark": "hull", "subject": ...,
///    "subject_vertices": ..., "width": 640, "height": 480, "threads": 2,
///    "options": {...}, "results": [{"views": 8, "resolution": 128,
///    "grid": [nx, ny, nz], "occupied": ..., "mesh_vertices": ...,
///    "surface_passes": ..., "masks_ms": ..., "volume_ms": ..., "carve_ms":
///    ..., "field_ms": ..., "surface_ms": ..., "total_ms": ..., "best_ms":
///    ..., "worst_ms": ...}, ...]}
/// (indent < 0: one line).
std::string BenchHullJson(const BenchHullResult& result, int indent = 2);

}  // namespace poseinit

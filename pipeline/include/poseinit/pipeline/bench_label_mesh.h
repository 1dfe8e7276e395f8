// Copyright poseinit authors. The benchmark of labelling a mesh (issue 20):
// the whole LabelMesh, as `label-mesh MESH` with no options runs it, on a
// real 12k-vertex mesh in at most 1 s (median) on 2 cores, with the median
// of each stage (prepare, skeleton, tree, align, labels).
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "poseinit/pipeline/label.h"

namespace poseinit {

/// Options of the label-mesh benchmark.
struct BenchLabelMeshOptions {
  /// The mesh labelled (.ply, .obj, .off, .stl, .gltf, .glb); empty: a
  /// generated subject in `pose`, `height` metres tall (+Y up), with about
  /// `target_vertices` vertices (MakeSubjectWithVertexCount).
  std::string mesh_path;
  std::string pose = "standing";
  int target_vertices = 12000;
  double height = 1.75;
  /// Ground truth of mesh_path (a joints file or ground_truth.json) to
  /// score the labels against; empty: NAME_joints.json or
  /// NAME.ground_truth.json beside the mesh, else a *_joints.json of its
  /// folder that names it (GroundTruth::mesh), else none (not scored).
  /// A generated subject is scored against the generator's truth.
  std::string truth_path;
  /// Timed runs (the result gives their median, min and max) and untimed
  /// runs before them.
  int repeat = 5;
  int warmup = 1;
  /// LabelMesh's options: label-mesh's defaults (no up: estimated; the
  /// default preparation, with repair on). num_threads 0: one per core.
  LabelOptions label = [] {
    LabelOptions options;
    options.mesh_prep.repair = true;
    return options;
  }();
  /// The target of the issue: median at most this many milliseconds.
  double target_ms = 1000.0;

  /// False, with the reason ("bench label-mesh: ..."), for an unknown pose,
  /// target_vertices outside [200, 200000], a height outside (0, 3],
  /// repeat < 1, warmup < 0, a non-positive target_ms or label options that
  /// fail their Check().
  bool Check(std::string* why = nullptr) const;
};

/// What RunBenchLabelMesh measured.
struct BenchLabelMeshResult {
  /// The mesh's path, or "generated POSE" for a generated subject.
  std::string mesh;
  /// The input's size, and the size of the mesh the skeleton was made of
  /// (after preparation) with what preparation did ("repaired", "reduced",
  /// "refined", space separated; "as is").
  int mesh_vertices = 0;
  int mesh_faces = 0;
  int prepared_vertices = 0;
  std::string preparation;
  /// Milliseconds of each timed LabelMesh call (wall clock), in order, and
  /// their median, least and largest.
  std::vector<double> runs_ms;
  double median_ms = 0.0;
  double min_ms = 0.0;
  double max_ms = 0.0;
  /// Median process CPU milliseconds of a call (std::clock: all threads).
  double cpu_ms = 0.0;
  /// Median milliseconds of each stage of LabelResult::timings_ms (prepare,
  /// skeleton, tree, align, labels), in pipeline order.
  std::vector<std::pair<std::string, double>> stage_ms;
  /// Threads LabelMesh could use, and the up it took (SubjectInfo::up_source).
  int num_threads = 0;
  std::string up_source;
  /// Whether the labels were scored (ground truth known), and then whether
  /// every extremity was correct, and with its side (score.h's rule).
  bool scored = false;
  bool correct = false;
  bool side_correct = false;
  /// The ground truth used; empty when none (or generated).
  std::string truth_path;
  BenchLabelMeshOptions options;
};

/// Reads the mesh (or generates the subject), untimed; then runs LabelMesh
/// `warmup` times untimed and `repeat` times timed. `progress` (if set) gets
/// each run's index (from 0, warm-up runs first), their count and its
/// milliseconds. Throws std::invalid_argument when the options fail Check(),
/// the mesh or the truth cannot be read, or LabelMesh throws (its message).
BenchLabelMeshResult RunBenchLabelMesh(
    const BenchLabelMeshOptions& options,
    const std::function<void(int run, int runs, double ms)>& progress = {});

/// A few lines: the mesh and its size, the median, min and max against the
/// target ("median 812.3 ms (target 1000 ms on 2 cores: met)" or
/// "MISSED"), the stage medians, CPU time and the labels' score.
std::string BenchLabelMeshTable(const BenchLabelMeshResult& result);

/// One JSON object: {"schema_version": 1, "benchmark": "label-mesh",
/// "options": {...}, "target_ms": 1000, "mesh": ..., "median_ms": ...,
/// "stage_ms": {"prepare": ...}, "runs_ms": [...], ...} (indent < 0: one
/// line).
std::string BenchLabelMeshJson(const BenchLabelMeshResult& result, int indent = 2);

}  // namespace poseinit

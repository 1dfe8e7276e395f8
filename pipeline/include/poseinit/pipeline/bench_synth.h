// Copyright poseinit authors. The subject generator's benchmark (issue 3:
// generating a subject takes at most 0.5 s).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "poseinit/visualhull/synthetic_human.h"

namespace poseinit {

/// Options of the synthetic-subject benchmark.
struct BenchSynthOptions {
  /// Poses timed, in this order: names of NamedPoseNames() and "random"
  /// (which stands for `random_seeds` subjects, seeds seed, seed + 1, ...).
  std::vector<std::string> poses = {"tpose",  "apose",         "standing", "walking",
                                    "arms_up", "hands_on_hips", "crouch",   "random"};
  /// First seed and number of seeds of "random".
  uint32_t seed = 1;
  int random_seeds = 5;
  /// Timed runs per subject (after one untimed run).
  int repeat = 5;
  /// Passed to MakeSyntheticHuman.
  SyntheticHumanOptions subject;

  /// False, with the reason, for an unknown or repeated pose, a count below
  /// 1, or subject options failing their Check().
  bool Check(std::string* why = nullptr) const;
};

/// The timings of one subject.
struct BenchSynthRow {
  /// "tpose", ..., "random 3" (the seed).
  std::string pose;
  /// Median and largest of the `repeat` runs, milliseconds. A run is
  /// NamedPose or RandomPose followed by MakeSyntheticHuman.
  double median_ms = 0.0;
  double worst_ms = 0.0;
  /// The mesh generated.
  int num_vertices = 0;
  int num_faces = 0;
  int euler_characteristic = 0;
};

/// What RunBenchSynth measured.
struct BenchSynthResult {
  /// One row per subject, in the order of options.poses.
  std::vector<BenchSynthRow> rows;
  /// Over all timed runs of all subjects: median, largest and mean, ms.
  double median_ms = 0.0;
  double worst_ms = 0.0;
  double mean_ms = 0.0;
  /// Smallest and largest vertex count of the subjects.
  int min_vertices = 0;
  int max_vertices = 0;
  /// The options used.
  BenchSynthOptions options;
};

/// Times subject generation, single-threaded, with std::chrono::steady_clock.
/// Throws std::invalid_argument when the options fail Check().
BenchSynthResult RunBenchSynth(const BenchSynthOptions& options = BenchSynthOptions());

/// A fixed-width table: pose, vertices, faces, Euler characteristic, median
/// and worst ms; then a line with the overall median, worst and mean.
std::string BenchSynthTable(const BenchSynthResult& result);

/// One JSON object:
///   {"schema_version": 1, "benchmark": "synth", "options": {...},
///    "median_ms": 80.1, "worst_ms": 130.2, "mean_ms": 85.0,
///    "min_vertices": 11800, "max_vertices": 13900,
///    "results": [{"pose": "tpose", "vertices": 12045, "faces": 24086,
///                 "euler_characteristic": 2, "median_ms": 75.2,
///                 "worst_ms": 90.3}, ...]}
/// (indent < 0: one line).
std::string BenchSynthJson(const BenchSynthResult& result, int indent = 2);

}  // namespace poseinit

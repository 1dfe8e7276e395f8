// Copyright poseinit authors. The alignment benchmark of the paper (Raynal,
// Biri, Couprie, Sect. 5.2 and Fig. 3): alignments per second against the
// size of the data tree, for the four alignment modes.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "poseinit/core/alignment.h"
#include "poseinit/core/weighted_tree.h"

namespace poseinit {

/// One size of generated data trees.
struct BenchSize {
  /// Vertices of each data tree.
  int num_vertices = 7;
  /// Largest degree; every data tree has at least one vertex of exactly
  /// this degree.
  int max_degree = 4;
};

/// The paper's sizes, n = 7 .. 20 with degree at most 4, followed by
/// n = 25 with degree at most 6 (skeletons with separated fingers).
std::vector<BenchSize> DefaultBenchSizes();

/// Options of the alignment benchmark.
struct BenchAlignOptions {
  /// Seed of the std::mt19937 that draws every pattern and data tree.
  uint32_t seed = 1;
  /// Number of random patterns.
  int num_patterns = 32;
  /// Vertices of each pattern.
  int pattern_vertices = 7;
  /// Each pattern has exactly one vertex of this degree (and none higher);
  /// it is the pattern's root.
  int pattern_degree = 4;
  /// Data trees drawn per pattern and per size.
  int num_trees = 32;
  /// Sizes of the data trees; each num_vertices at most once.
  std::vector<BenchSize> sizes = DefaultBenchSizes();
  /// Edge weights of patterns and data trees are uniform in
  /// [min_weight, max_weight].
  double min_weight = 0.1;
  double max_weight = 1.0;
  /// Alignment modes to time, in this order.
  std::vector<AlignmentMode> modes = AllAlignmentModes();
  /// The edge cost.
  CostFunction cost = CostFunction::kAbs;
  /// Each pair is timed this many times (in as many passes over the pairs
  /// of its pattern); the pair's time is the median. 11 keeps the full run
  /// near 10 s on a 3 GHz core, with a stable median and worst case.
  int repeat = 11;
  /// Passed to each Aligner (AlignmentOptions::max_pattern_states).
  int max_pattern_states = 1 << 20;

  bool Check(std::string* why = nullptr) const;
};

/// The trees a benchmark times: distinct patterns and (pattern, data) pairs.
struct BenchPairs {
  struct Pair {
    /// Index into `patterns`.
    int pattern = 0;
    /// The data tree.
    WeightedTree data;
    /// Where the pair comes from, for error messages ("FILE line 3",
    /// "generated pair 17").
    std::string source;
  };
  std::vector<WeightedTree> patterns;
  std::vector<Pair> pairs;
  /// The file the pairs were read from (ReadBenchPairs); empty otherwise.
  std::string source;
};

/// Draws the benchmark's trees: for each of num_patterns patterns
/// (pattern_vertices vertices, exactly one of degree pattern_degree and none
/// higher) and each size, num_trees data trees (RandomTree with
/// required_degree = max_degree, so at least one vertex of that degree).
/// Weights are uniform in [min_weight, max_weight]. Pattern p is drawn by a
/// std::mt19937 seeded with std::seed_seq{seed, p}, its data trees of size n
/// and degree d by one seeded with std::seed_seq{seed, p, n, d}: a pattern's
/// trees do not depend on the other sizes listed, and fewer patterns give a
/// prefix of the same pairs. Both are specified exactly by the standard, so
/// the pairs are the same on every platform. Pairs are ordered by pattern,
/// then size, then tree.
///
/// Roots, used by the rooted modes and ignored by the unrooted ones: each
/// pattern is rooted at its degree-4 vertex (the torso of a body model);
/// each data tree at its first vertex (lowest id) of degree >=
/// min(pattern_degree, max_degree): a degree-4 vertex for the paper's
/// sizes, a vertex of degree 4 to 6 for n = 25. Such a vertex always
/// exists, and a rooted alignment can match the pattern's junction to it
/// without deleting edges; since vertex ids are a uniformly random labelling,
/// "lowest id" is a random choice among those vertices.
///
/// Throws std::invalid_argument when the options fail Check().
BenchPairs GenerateBenchPairs(const BenchAlignOptions& options);

/// Parses JSON Lines, one pair per non-blank line:
///   {"pattern": TREE, "data": TREE}
/// with TREE as in json_io.h (a "root" where rooted modes are to be timed).
/// Identical patterns (same JSON) share one entry of `patterns`. Throws
/// std::invalid_argument("<source> line N: <problem>") for malformed JSON, a
/// missing or non-object "pattern" or "data", or a tree that is not a tree,
/// and "<source>: no pair" for a file without pairs.
BenchPairs ParseBenchPairs(const std::string& text, const std::string& source);
/// Reads and parses a file (ParseBenchPairs with source = path); throws
/// std::invalid_argument naming the path when it cannot be read.
BenchPairs ReadBenchPairs(const std::string& path);
/// The pairs as JSON Lines (one line per pair, in order), readable by
/// ParseBenchPairs.
std::string BenchPairsToJsonl(const BenchPairs& pairs);
/// Writes BenchPairsToJsonl to `path`; throws std::runtime_error naming the
/// path when it cannot be written.
void WriteBenchPairs(const BenchPairs& pairs, const std::string& path);

/// The timings of one mode and one data-tree size.
struct BenchAlignRow {
  AlignmentMode mode = AlignmentMode::kRooted;
  /// Vertices of the data trees.
  int num_vertices = 0;
  /// Largest vertex degree among those data trees.
  int max_degree = 0;
  /// Number of (pattern, data) pairs timed.
  int pairs = 0;
  /// Median and largest over the pairs of the time of one Aligner::Align
  /// call, in microseconds (each pair's time being its median over
  /// `repeat` calls).
  double median_us = 0.0;
  double worst_us = 0.0;
  /// Mean over the pairs, in microseconds.
  double mean_us = 0.0;
  /// Alignments per second at the median: 1e6 / median_us.
  double per_second = 0.0;
};

/// What RunBenchAlign measured.
struct BenchAlignResult {
  /// One row per mode (in options order) and size (ascending).
  std::vector<BenchAlignRow> rows;
  /// The options used (for a --pairs run only modes, cost, repeat and
  /// max_pattern_states apply).
  BenchAlignOptions options;
  /// BenchPairs::source of the pairs timed: the file they came from, empty
  /// when they were generated.
  std::string pairs_source;
  /// Sum of all distances computed, as a check that two runs on the same
  /// pairs aligned the same trees.
  double distance_sum = 0.0;
};

/// Reported before each mode is timed.
struct BenchAlignProgress {
  AlignmentMode mode = AlignmentMode::kRooted;
  /// 0-based index of the mode in options.modes, and their number.
  int mode_index = 0;
  int num_modes = 0;
  /// Pairs to time for this mode, and the calls that makes (pairs x repeat).
  int num_pairs = 0;
  int64_t num_calls = 0;
};

/// Times Aligner::Align, single-threaded, on every pair for every mode in
/// options.modes. The Aligner of each pattern and mode is built once, outside
/// the timing (the pattern is fixed in real use), and aligns the pattern's
/// largest data tree once untimed so that its work space has grown before
/// timing starts. Each call is timed with std::chrono::steady_clock and
/// includes the data tree's validation and the certificate. The `repeat`
/// timings of a pair come from `repeat` passes over all pairs of its
/// pattern, so that consecutive calls align different trees (back-to-back
/// calls on one tree run hot in the caches and branch predictors and
/// measure faster than use). Rows group the pairs by data-tree size.
///
/// Throws std::invalid_argument when the options fail Check(), and when a
/// rooted mode meets a tree without root (the message names the pair's
/// source, e.g. "FILE line 4: ...").
BenchAlignResult RunBenchAlign(
    const BenchPairs& pairs, const BenchAlignOptions& options,
    const std::function<void(const BenchAlignProgress&)>& progress = {});
/// GenerateBenchPairs(options), then the above.
BenchAlignResult RunBenchAlign(
    const BenchAlignOptions& options,
    const std::function<void(const BenchAlignProgress&)>& progress = {});

/// A fixed-width text table: mode, n, pairs, median us, worst us,
/// alignments/s; one line per row, with a header line.
std::string BenchAlignTable(const BenchAlignResult& result);
/// CSV with header
/// "mode,n,max_degree,pairs,median_us,worst_us,mean_us,per_second".
std::string BenchAlignCsv(const BenchAlignResult& result);
/// One JSON object:
///   {"schema_version": 1, "benchmark": "align", "options": {...},
///    "results": [{"mode": "rooted", "n": 20, "max_degree": 4, "pairs": 1024,
///                 "median_us": 12.3, "worst_us": 40.1, "mean_us": 13.0,
///                 "per_second": 81300.0}, ...]}
/// (indent < 0: one line).
std::string BenchAlignJson(const BenchAlignResult& result, int indent = 2);

/// Fig. 3 of the paper as a PNG: alignments per second (log scale) against
/// the data-tree size, one line per mode. Sizes with a larger degree than
/// the paper's (n = 25, degree 6) are drawn as open markers not joined to
/// the line. Throws std::runtime_error naming the path when it cannot be
/// written.
void WriteBenchAlignPlot(const BenchAlignResult& result,
                         const std::string& png_path);

/// Writes `text` to `path`, creating missing parent folders; throws
/// std::runtime_error naming the path on failure.
void WriteBenchTextFile(const std::string& path, const std::string& text);

}  // namespace poseinit

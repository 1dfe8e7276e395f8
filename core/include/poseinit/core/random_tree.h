// Copyright poseinit authors. Seeded random weighted trees (no geometry), for
// benchmarks and tests: the paper's Sect. 5.2 experiment draws 7-vertex
// patterns with one degree-4 vertex and data trees of 7 to 20 vertices.
#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "poseinit/core/weighted_tree.h"

namespace poseinit {

/// How many vertices must reach RandomTreeOptions::required_degree.
enum class RequiredDegreeCount {
  kAtLeastOne,  ///< one or more vertices of degree >= required_degree
  kExactlyOne,  ///< exactly one vertex of degree >= required_degree
};

/// Options of RandomTree.
struct RandomTreeOptions {
  /// Number of vertices (>= 1). Ids are 0 .. num_vertices-1, in vertex order.
  int num_vertices = 7;
  /// No vertex has a degree above this (>= 2, or >= num_vertices-1 for
  /// trees of one or two vertices).
  int max_degree = 4;
  /// Degree that some vertex must reach (0: no requirement); at most
  /// max_degree and at most num_vertices-1.
  int required_degree = 0;
  /// Whether one or exactly one vertex has degree >= required_degree.
  RequiredDegreeCount required_count = RequiredDegreeCount::kAtLeastOne;
  /// Edge weights are uniform in [min_weight, max_weight] (0 <= min <= max).
  double min_weight = 0.1;
  double max_weight = 1.0;
  /// Gives up (throws) after this many draws that miss the required_degree
  /// rule.
  int max_attempts = 1000000;

  /// True when the options are consistent; otherwise false, with the
  /// reason in `*why` (if not null).
  bool Check(std::string* why = nullptr) const;
};

/// A random tree, uniform among the labelled trees on
/// options.num_vertices vertices that satisfy the degree constraints
/// (exactly so up to double rounding): a Pruefer sequence is drawn
/// uniformly among those whose trees have degree <= max_degree (vertex
/// counts by dynamic programming, then a random arrangement), and drawn
/// again until the required_degree / required_count rule holds. Edge
/// weights are independent and uniform in [min_weight, max_weight]. Vertex
/// ids are 0 .. num_vertices-1 and, the labelling being uniform, carry no
/// information about the shape. No root is set.
///
/// Deterministic for a given state of `rng` on every platform: integers and
/// reals are derived from the raw 32-bit outputs of std::mt19937 (not from
/// the standard library's distributions, whose outputs vary between
/// implementations). Advances `rng`.
///
/// Throws std::invalid_argument when the options fail Check(), and
/// std::runtime_error when max_attempts draws all fail the constraints.
WeightedTree RandomTree(const RandomTreeOptions& options, std::mt19937& rng);

/// Shorthand: RandomTree with required_count kAtLeastOne.
WeightedTree RandomTree(int num_vertices, int max_degree, int required_degree,
                        double min_weight, double max_weight,
                        std::mt19937& rng);

/// Uniform integer in [lo, hi] (lo <= hi) from the raw outputs of `rng`,
/// without modulo bias; identical on every platform.
int UniformInt(int lo, int hi, std::mt19937& rng);
/// Uniform real in [lo, hi] from one raw output of `rng`, identical on every
/// platform (a 32-bit grid: lo + (hi - lo) * k / (2^32 - 1)).
double UniformReal(double lo, double hi, std::mt19937& rng);

/// Degree of every vertex, by vertex index. Edges that name missing vertices
/// are ignored; meant for trees that pass WeightedTree::Check().
std::vector<int> VertexDegrees(const WeightedTree& tree);
/// Largest vertex degree (0 for a single vertex).
int MaxDegree(const WeightedTree& tree);
/// Number of vertices of degree >= `degree`.
int CountVerticesOfDegreeAtLeast(const WeightedTree& tree, int degree);
/// Id of the first vertex (in vertex order) of degree >= `min_degree`, or
/// nullopt when there is none.
std::optional<int> FirstVertexOfDegreeAtLeast(const WeightedTree& tree,
                                              int min_degree);
/// The tree rooted at FirstVertexOfDegreeAtLeast(tree, min_degree). Throws
/// std::invalid_argument when no vertex has that degree.
WeightedTree RootAtDegreeAtLeast(WeightedTree tree, int min_degree);

}  // namespace poseinit

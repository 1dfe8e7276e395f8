// Copyright poseinit authors.
#include "poseinit/core/random_tree.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>
#include <utility>

namespace poseinit {
namespace {

// Decodes a Pruefer sequence over 0 .. n-1 (n = sequence size + 2) into the
// n-1 edges of its tree, in the textbook linear-time order.
std::vector<std::pair<int, int>> DecodePruefer(const std::vector<int>& code,
                                               int n) {
  std::vector<int> degree(n, 1);
  for (const int v : code) ++degree[v];
  std::vector<std::pair<int, int>> edges;
  edges.reserve(n - 1);
  int pointer = 0;
  while (degree[pointer] != 1) ++pointer;
  int leaf = pointer;
  for (const int v : code) {
    edges.emplace_back(leaf, v);
    if (--degree[v] == 1 && v < pointer) {
      leaf = v;  // v just became the smallest leaf
    } else {
      ++pointer;
      while (degree[pointer] != 1) ++pointer;
      leaf = pointer;
    }
  }
  edges.emplace_back(leaf, n - 1);
  return edges;
}

// Uniform in [0, 1) on a 53-bit grid, from two raw outputs of `rng`.
double UniformReal53(std::mt19937& rng) {
  const uint64_t high = rng() >> 5;  // 27 bits
  const uint64_t low = rng() >> 6;   // 26 bits
  return static_cast<double>((high << 26) | low) / 9007199254740992.0;
}

}  // namespace

bool RandomTreeOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (num_vertices < 1) {
    return fail("num_vertices must be at least 1 (got " +
                std::to_string(num_vertices) + ")");
  }
  const int needed_degree = std::min(2, num_vertices - 1);
  if (max_degree < needed_degree) {
    return fail("max_degree " + std::to_string(max_degree) +
                " admits no tree on " + std::to_string(num_vertices) +
                " vertices (needs at least " + std::to_string(needed_degree) +
                ")");
  }
  if (required_degree < 0) {
    return fail("required_degree must be non-negative (got " +
                std::to_string(required_degree) + ")");
  }
  if (required_degree > max_degree) {
    return fail("required_degree " + std::to_string(required_degree) +
                " exceeds max_degree " + std::to_string(max_degree));
  }
  if (required_degree > num_vertices - 1) {
    return fail("required_degree " + std::to_string(required_degree) +
                " is impossible on " + std::to_string(num_vertices) +
                " vertices");
  }
  if (!std::isfinite(min_weight) || !std::isfinite(max_weight) ||
      min_weight < 0 || min_weight > max_weight) {
    return fail("weights need 0 <= min_weight <= max_weight, finite (got [" +
                std::to_string(min_weight) + ", " + std::to_string(max_weight) +
                "])");
  }
  if (max_attempts < 1) {
    return fail("max_attempts must be at least 1 (got " +
                std::to_string(max_attempts) + ")");
  }
  return true;
}

int UniformInt(int lo, int hi, std::mt19937& rng) {
  const uint64_t range = static_cast<uint64_t>(static_cast<int64_t>(hi) -
                                               static_cast<int64_t>(lo)) +
                         1;
  // Largest multiple of `range` that fits in 2^32; draws above it are
  // rejected so that every value is equally likely.
  const uint64_t limit = (uint64_t{1} << 32) / range * range;
  uint64_t draw = rng();
  while (draw >= limit) draw = rng();
  return static_cast<int>(static_cast<int64_t>(lo) +
                          static_cast<int64_t>(draw % range));
}

double UniformReal(double lo, double hi, std::mt19937& rng) {
  const double unit = static_cast<double>(rng()) / 4294967295.0;
  return lo + (hi - lo) * unit;
}

WeightedTree RandomTree(const RandomTreeOptions& options, std::mt19937& rng) {
  std::string why;
  if (!options.Check(&why)) {
    throw std::invalid_argument("RandomTree: " + why);
  }
  const int n = options.num_vertices;
  WeightedTree tree;
  for (int id = 0; id < n; ++id) tree.AddVertex(id);
  if (n == 1) return tree;

  // A vertex's degree is its number of occurrences in the Pruefer code plus
  // one, so degree <= max_degree caps each vertex's count at `cap`. The
  // codes of length `length` over `m` vertices with every count <= cap
  // number ways[m][length] = sum_j C(length, j) ways[m-1][length-j]; drawing
  // the counts vertex by vertex in proportion to that, then a random
  // arrangement of them, gives a uniform code among the capped ones.
  const int length = n - 2;
  const int cap = std::min(options.max_degree - 1, length);
  std::vector<std::vector<double>> binomial(length + 1);
  for (int l = 0; l <= length; ++l) {
    binomial[l].assign(l + 1, 1.0);
    for (int j = 1; j < l; ++j) {
      binomial[l][j] = binomial[l - 1][j - 1] + binomial[l - 1][j];
    }
  }
  std::vector<std::vector<double>> ways(n + 1,
                                        std::vector<double>(length + 1, 0.0));
  ways[0][0] = 1.0;
  for (int m = 1; m <= n; ++m) {
    for (int l = 0; l <= length; ++l) {
      for (int j = 0; j <= std::min(cap, l); ++j) {
        ways[m][l] += binomial[l][j] * ways[m - 1][l - j];
      }
    }
  }

  std::vector<int> count(n);
  std::vector<int> code;
  code.reserve(length);
  for (int attempt = 0; attempt < options.max_attempts; ++attempt) {
    int left = length;
    for (int v = 0; v < n; ++v) {
      const int rest = n - v - 1;
      double total = 0.0;
      for (int j = 0; j <= std::min(cap, left); ++j) {
        total += binomial[left][j] * ways[rest][left - j];
      }
      double draw = UniformReal53(rng) * total;
      int chosen = 0;
      for (int j = 0; j <= std::min(cap, left); ++j) {
        const double weight = binomial[left][j] * ways[rest][left - j];
        if (weight <= 0) continue;
        chosen = j;
        if (draw < weight) break;
        draw -= weight;
      }
      count[v] = chosen;
      left -= chosen;
    }
    if (options.required_degree > 0) {
      int reaching = 0;
      for (const int c : count) {
        if (c + 1 >= options.required_degree) ++reaching;
      }
      if (reaching == 0) continue;
      if (options.required_count == RequiredDegreeCount::kExactlyOne &&
          reaching != 1) {
        continue;
      }
    }
    code.clear();
    for (int v = 0; v < n; ++v) code.insert(code.end(), count[v], v);
    for (int i = length - 1; i > 0; --i) {  // Fisher-Yates
      std::swap(code[i], code[UniformInt(0, i, rng)]);
    }
    for (const auto& [u, v] : DecodePruefer(code, n)) {
      tree.AddEdge(u, v,
                   UniformReal(options.min_weight, options.max_weight, rng));
    }
    return tree;
  }
  throw std::runtime_error("RandomTree: no tree on " + std::to_string(n) +
                           " vertices met the degree constraints (max_degree " +
                           std::to_string(options.max_degree) +
                           ", required_degree " +
                           std::to_string(options.required_degree) + ") in " +
                           std::to_string(options.max_attempts) + " attempts");
}

WeightedTree RandomTree(int num_vertices, int max_degree, int required_degree,
                        double min_weight, double max_weight,
                        std::mt19937& rng) {
  RandomTreeOptions options;
  options.num_vertices = num_vertices;
  options.max_degree = max_degree;
  options.required_degree = required_degree;
  options.required_count = RequiredDegreeCount::kAtLeastOne;
  options.min_weight = min_weight;
  options.max_weight = max_weight;
  return RandomTree(options, rng);
}

std::vector<int> VertexDegrees(const WeightedTree& tree) {
  std::unordered_map<int, int> index;
  for (int i = 0; i < tree.NumVertices(); ++i) {
    index.emplace(tree.Vertex(i).id, i);
  }
  std::vector<int> degree(tree.NumVertices(), 0);
  for (const TreeEdge& edge : tree.Edges()) {
    const auto u = index.find(edge.u);
    const auto v = index.find(edge.v);
    if (u == index.end() || v == index.end()) continue;
    ++degree[u->second];
    ++degree[v->second];
  }
  return degree;
}

int MaxDegree(const WeightedTree& tree) {
  const std::vector<int> degree = VertexDegrees(tree);
  return degree.empty() ? 0 : *std::max_element(degree.begin(), degree.end());
}

int CountVerticesOfDegreeAtLeast(const WeightedTree& tree, int degree) {
  const std::vector<int> degrees = VertexDegrees(tree);
  return static_cast<int>(std::count_if(
      degrees.begin(), degrees.end(), [degree](int d) { return d >= degree; }));
}

std::optional<int> FirstVertexOfDegreeAtLeast(const WeightedTree& tree,
                                              int min_degree) {
  const std::vector<int> degree = VertexDegrees(tree);
  for (int i = 0; i < tree.NumVertices(); ++i) {
    if (degree[i] >= min_degree) return tree.Vertex(i).id;
  }
  return std::nullopt;
}

WeightedTree RootAtDegreeAtLeast(WeightedTree tree, int min_degree) {
  const std::optional<int> root = FirstVertexOfDegreeAtLeast(tree, min_degree);
  if (!root) {
    throw std::invalid_argument("RootAtDegreeAtLeast: no vertex of degree >= " +
                                std::to_string(min_degree));
  }
  tree.SetRoot(root);
  return tree;
}

}  // namespace poseinit

// Copyright poseinit authors.
#include "poseinit/skeleton/skeleton_tree.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "poseinit/core/disjoint_sets.h"

namespace poseinit {
namespace {

/// A skeleton-level graph; every vertex is in use.
struct Graph {
  std::vector<Eigen::Vector3d> positions;
  std::vector<double> radius;
  std::vector<std::array<int, 2>> edges;
};

struct Neighbor {
  int vertex;
  int edge;
};

/// A path between two nodes (vertices of degree != 2, or a vertex picked
/// on a cycle of degree-2 vertices): vertices[0] and vertices.back() are
/// nodes, edges[i] joins vertices[i] and vertices[i + 1].
struct Chain {
  std::vector<int> vertices;
  std::vector<int> edges;
  double length = 0;
  int front() const { return vertices.front(); }
  int back() const { return vertices.back(); }
};

std::vector<std::vector<Neighbor>> Adjacency(const Graph& graph,
                                             const std::vector<bool>* removed = nullptr) {
  std::vector<std::vector<Neighbor>> adjacency(graph.positions.size());
  for (int e = 0; e < static_cast<int>(graph.edges.size()); ++e) {
    if (removed != nullptr && (*removed)[e]) continue;
    adjacency[graph.edges[e][0]].push_back({graph.edges[e][1], e});
    adjacency[graph.edges[e][1]].push_back({graph.edges[e][0], e});
  }
  return adjacency;
}

/// Every chain of the graph (edges not in `removed`); `is_node` gets the
/// nodes.
std::vector<Chain> FindChains(const Graph& graph,
                              const std::vector<std::vector<Neighbor>>& adjacency,
                              std::vector<bool>* is_node) {
  const int n = static_cast<int>(graph.positions.size());
  is_node->assign(n, false);
  for (int v = 0; v < n; ++v) (*is_node)[v] = adjacency[v].size() != 2;
  std::vector<bool> visited(graph.edges.size(), false);
  std::vector<Chain> chains;
  auto walk = [&](int start, Neighbor first) {
    Chain chain;
    chain.vertices.push_back(start);
    int edge = first.edge;
    int current = first.vertex;
    int previous = start;
    while (true) {
      visited[edge] = true;
      chain.edges.push_back(edge);
      chain.vertices.push_back(current);
      chain.length += (graph.positions[current] - graph.positions[previous]).norm();
      if ((*is_node)[current]) break;
      const Neighbor& next =
          adjacency[current][0].edge == edge ? adjacency[current][1] : adjacency[current][0];
      previous = current;
      current = next.vertex;
      edge = next.edge;
    }
    chains.push_back(std::move(chain));
  };
  for (int v = 0; v < n; ++v) {
    if (!(*is_node)[v]) continue;
    for (const Neighbor& neighbor : adjacency[v]) {
      if (!visited[neighbor.edge]) walk(v, neighbor);
    }
  }
  // Cycles of degree-2 vertices only: make one of their vertices a node.
  for (int v = 0; v < n; ++v) {
    if ((*is_node)[v] || adjacency[v].empty() || visited[adjacency[v][0].edge]) continue;
    (*is_node)[v] = true;
    walk(v, adjacency[v][0]);
  }
  return chains;
}

/// The graph without the vertices and edges marked; vertices renumbered.
Graph Remove(const Graph& graph, const std::vector<bool>& vertex_removed,
             const std::vector<bool>& edge_removed) {
  Graph result;
  std::vector<int> index(graph.positions.size(), -1);
  for (size_t v = 0; v < graph.positions.size(); ++v) {
    if (vertex_removed[v]) continue;
    index[v] = static_cast<int>(result.positions.size());
    result.positions.push_back(graph.positions[v]);
    result.radius.push_back(graph.radius[v]);
  }
  for (size_t e = 0; e < graph.edges.size(); ++e) {
    if (edge_removed[e]) continue;
    result.edges.push_back({index[graph.edges[e][0]], index[graph.edges[e][1]]});
  }
  return result;
}

Graph PruneSpurs(const Graph& graph, double factor) {
  if (factor <= 0) return graph;
  const auto adjacency = Adjacency(graph);
  std::vector<bool> is_node;
  const std::vector<Chain> chains = FindChains(graph, adjacency, &is_node);
  // Spurs by junction: (reach, chain index), the reach being the chain's
  // length plus the local radius at its end point: how far from the
  // junction the spur's end ball reaches.
  std::map<int, std::vector<std::pair<double, int>>> spurs;
  for (int c = 0; c < static_cast<int>(chains.size()); ++c) {
    const Chain& chain = chains[c];
    const int degree_front = static_cast<int>(adjacency[chain.front()].size());
    const int degree_back = static_cast<int>(adjacency[chain.back()].size());
    if (degree_front >= 3 && degree_back == 1) {
      spurs[chain.front()].push_back({chain.length + graph.radius[chain.back()], c});
    } else if (degree_back >= 3 && degree_front == 1) {
      spurs[chain.back()].push_back({chain.length + graph.radius[chain.front()], c});
    }
  }
  std::vector<bool> vertex_removed(graph.positions.size(), false);
  std::vector<bool> edge_removed(graph.edges.size(), false);
  for (auto& [junction, list] : spurs) {
    std::sort(list.begin(), list.end());
    int degree = static_cast<int>(adjacency[junction].size());
    for (const auto& [reach, c] : list) {
      const Chain& chain = chains[c];
      if (degree <= 2) break;
      // A bump (its end's ball inside the junction's), or a stub too short
      // to have a ball of its own.
      if (!(reach < factor * graph.radius[junction]) &&
          !(chain.length < 0.25 * factor * graph.radius[junction])) {
        continue;
      }
      for (int v : chain.vertices) vertex_removed[v] = v != junction;
      for (int e : chain.edges) edge_removed[e] = true;
      --degree;
    }
  }
  return Remove(graph, vertex_removed, edge_removed);
}

Graph MergeJunctions(const Graph& graph, double factor) {
  if (factor <= 0) return graph;
  const auto adjacency = Adjacency(graph);
  std::vector<bool> is_node;
  const std::vector<Chain> chains = FindChains(graph, adjacency, &is_node);
  const int n = static_cast<int>(graph.positions.size());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<bool> merged_end(n, false);
  bool any = false;
  for (const Chain& chain : chains) {
    const int a = chain.front();
    const int b = chain.back();
    if (a == b || adjacency[a].size() < 3 || adjacency[b].size() < 3) continue;
    if (!(chain.length < factor * std::max(graph.radius[a], graph.radius[b]))) continue;
    for (int v : chain.vertices) {
      const int ra = FindRoot(parent, v);
      const int rb = FindRoot(parent, a);
      if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
    }
    merged_end[a] = merged_end[b] = true;
    any = true;
  }
  if (!any) return graph;
  Graph result;
  std::vector<int> index(n, -1);
  std::vector<Eigen::Vector3d> sum(n, Eigen::Vector3d::Zero());
  std::vector<int> count(n, 0);
  for (int v = 0; v < n; ++v) {
    const int root = FindRoot(parent, v);
    if (index[root] < 0) {
      index[root] = static_cast<int>(result.positions.size());
      result.positions.push_back(graph.positions[v]);
      result.radius.push_back(graph.radius[v]);
    }
    const int i = index[root];
    index[v] = i;
    result.radius[i] = std::max(result.radius[i], graph.radius[v]);
    if (merged_end[v]) {
      sum[i] += graph.positions[v];
      ++count[i];
    }
  }
  for (size_t i = 0; i < result.positions.size(); ++i) {
    if (count[i] > 0) result.positions[i] = sum[i] / count[i];
  }
  std::set<std::pair<int, int>> seen;
  for (const auto& edge : graph.edges) {
    const int a = index[edge[0]];
    const int b = index[edge[1]];
    if (a == b || !seen.insert({std::min(a, b), std::max(a, b)}).second) continue;
    result.edges.push_back({a, b});
  }
  return result;
}

SkeletonTree BuildTree(const Graph& graph, const std::vector<bool>& edge_removed) {
  const auto adjacency = Adjacency(graph, &edge_removed);
  std::vector<bool> is_node;
  const std::vector<Chain> chains = FindChains(graph, adjacency, &is_node);
  SkeletonTree result;
  std::vector<int> id(graph.positions.size(), -1);
  int next_id = 0;
  for (size_t v = 0; v < graph.positions.size(); ++v) {
    if (!is_node[v]) continue;
    id[v] = next_id++;
    const size_t degree = adjacency[v].size();
    const std::string label = degree == 0 ? "isolated" : degree == 1 ? "leaf" : "junction";
    const Eigen::Vector3d& p = graph.positions[v];
    result.tree.AddVertex(id[v], label, std::array<double, 3>{p.x(), p.y(), p.z()});
    result.radius.push_back(graph.radius[v]);
  }
  for (const Chain& chain : chains) {
    result.tree.AddEdge(id[chain.front()], id[chain.back()], chain.length);
    std::vector<Eigen::Vector3d> polyline;
    for (int v : chain.vertices) polyline.push_back(graph.positions[v]);
    result.polylines.push_back(std::move(polyline));
  }
  return result;
}

/// One way of breaking a loop: the edges first_edge .. last_edge of chain
/// `chain` removed (the vertices between them with them).
struct LoopCut {
  int chain;
  int first_edge;
  int last_edge;
  bool operator==(const LoopCut& other) const {
    return chain == other.chain && first_edge == other.first_edge &&
           last_edge == other.last_edge;
  }
};

/// The ways of cutting one chain of a loop: detached from its first or last
/// node, together with the chain's points inside that node's ball (so that
/// the new leaf is where the chain leaves the node's ball: for a hand held
/// against the body, at the body's surface where the hand is, not at the
/// junction deep inside the trunk); cut at its narrowest interior edge (where a hand
/// touching the body meets it, the union is thinnest) or at its middle; and
/// opened around its widest interior vertex, from that vertex to the first
/// one more than kGapRadii of its radius away, on either side (a hand
/// against the head: the skeleton runs from the neck through the head's
/// centre into the hand, and the head's leaf belongs at the centre, the
/// hand's beyond the head).
std::vector<LoopCut> CutsOfChain(const Graph& graph, const Chain& ch, int chain) {
  constexpr double kGapRadii = 1.25;
  const int n = static_cast<int>(ch.edges.size());
  const auto in_ball = [&](int node, int k) {
    return (graph.positions[ch.vertices[k]] - graph.positions[node]).norm() <=
           graph.radius[node];
  };
  int first_out = 1;  // the first chain point outside the front node's ball
  while (first_out < n && in_ball(ch.front(), first_out)) ++first_out;
  std::vector<LoopCut> cuts = {{chain, 0, first_out < n ? first_out - 1 : 0}};
  if (n > 1) {
    int last_out = n - 1;  // the last one outside the back node's ball
    while (last_out > 0 && in_ball(ch.back(), last_out)) --last_out;
    cuts.push_back({chain, last_out > 0 ? last_out : n - 1, n - 1});
  }
  if (n < 5) return cuts;
  auto add = [&](int first, int last) {
    if (first < 0 || last >= n || first > last) return;
    const LoopCut cut{chain, first, last};
    if (std::find(cuts.begin(), cuts.end(), cut) == cuts.end()) cuts.push_back(cut);
  };
  const int lo = std::max(1, n / 10);
  const int hi = std::min(n - 2, n - n / 10 - 1);
  int narrowest = -1;
  auto edge_radius = [&](int k) {
    return std::max(graph.radius[ch.vertices[k]], graph.radius[ch.vertices[k + 1]]);
  };
  for (int k = lo; k <= hi; ++k) {
    if (narrowest < 0 || edge_radius(k) < edge_radius(narrowest)) narrowest = k;
  }
  double walked = 0.0;
  int middle = n / 2;
  for (int k = 0; k < n; ++k) {
    walked += (graph.positions[ch.vertices[k + 1]] - graph.positions[ch.vertices[k]]).norm();
    if (walked >= 0.5 * ch.length) {
      middle = k;
      break;
    }
  }
  for (const int k : {narrowest, middle}) {
    if (k > 0 && k < n - 1) add(k, k);
  }
  int widest = -1;
  for (int k = lo; k <= hi; ++k) {
    if (widest < 0 || graph.radius[ch.vertices[k]] > graph.radius[ch.vertices[widest]]) {
      widest = k;
    }
  }
  if (widest > 0) {
    const Eigen::Vector3d& centre = graph.positions[ch.vertices[widest]];
    const double reach = kGapRadii * graph.radius[ch.vertices[widest]];
    int j = widest + 1;
    while (j < n && (graph.positions[ch.vertices[j]] - centre).norm() <= reach) ++j;
    if (j < n) add(widest, j - 1);
    j = widest - 1;
    while (j > 0 && (graph.positions[ch.vertices[j]] - centre).norm() <= reach) --j;
    if (j > 0) add(j, widest - 1);
  }
  return cuts;
}

}  // namespace

bool SkeletonTreeOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(spur_radius_factor >= 0 && std::isfinite(spur_radius_factor))) {
    return fail("spur_radius_factor must be finite and non-negative");
  }
  if (!(merge_radius_factor >= 0 && std::isfinite(merge_radius_factor))) {
    return fail("merge_radius_factor must be finite and non-negative");
  }
  if (max_candidates < 1) return fail("max_candidates must be at least 1");
  return true;
}

std::vector<SkeletonTree> SkeletonToTrees(const CurveSkeleton& skeleton,
                                          const SkeletonTreeOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("skeleton tree: options: " + why);
  const int n = static_cast<int>(skeleton.positions.size());
  if (n == 0) throw std::invalid_argument("skeleton tree: the skeleton has no vertex");
  if (skeleton.radius.size() != skeleton.positions.size()) {
    throw std::invalid_argument("skeleton tree: " + std::to_string(skeleton.radius.size()) +
                                " radii for " + std::to_string(n) + " vertices");
  }
  Graph graph;
  graph.positions = skeleton.positions;
  graph.radius = skeleton.radius;
  for (int v = 0; v < n; ++v) {
    if (!graph.positions[v].allFinite() || !std::isfinite(graph.radius[v])) {
      throw std::invalid_argument("skeleton tree: vertex " + std::to_string(v) +
                                  " has a non-finite position or radius");
    }
  }
  std::set<std::pair<int, int>> seen;
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (size_t e = 0; e < skeleton.edges.size(); ++e) {
    const int a = skeleton.edges[e][0];
    const int b = skeleton.edges[e][1];
    if (a < 0 || a >= n || b < 0 || b >= n) {
      throw std::invalid_argument("skeleton tree: edge " + std::to_string(e) +
                                  " has a vertex index outside [0, " + std::to_string(n) +
                                  ")");
    }
    if (a == b) {
      throw std::invalid_argument("skeleton tree: edge " + std::to_string(e) +
                                  " is a self-loop at vertex " + std::to_string(a));
    }
    if (!seen.insert({std::min(a, b), std::max(a, b)}).second) continue;
    graph.edges.push_back({a, b});
    const int ra = FindRoot(parent, a);
    const int rb = FindRoot(parent, b);
    if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
  }
  for (int v = 0; v < n; ++v) {
    if (FindRoot(parent, v) != 0) {
      throw std::invalid_argument("skeleton tree: the skeleton is not connected (vertex " +
                                  std::to_string(v) + " is not reachable from vertex 0)");
    }
  }

  graph = MergeJunctions(PruneSpurs(graph, options.spur_radius_factor),
                         options.merge_radius_factor);

  // Loops: the chains outside a spanning tree of the chain graph; each
  // closes one fundamental cycle.
  const auto adjacency = Adjacency(graph);
  std::vector<bool> is_node;
  const std::vector<Chain> chains = FindChains(graph, adjacency, &is_node);
  const int num_vertices = static_cast<int>(graph.positions.size());
  std::vector<int> node_parent(num_vertices);
  std::iota(node_parent.begin(), node_parent.end(), 0);
  std::vector<std::vector<std::pair<int, int>>> tree_adjacency(num_vertices);
  std::vector<int> loop_chains;
  for (int c = 0; c < static_cast<int>(chains.size()); ++c) {
    const int ra = FindRoot(node_parent, chains[c].front());
    const int rb = FindRoot(node_parent, chains[c].back());
    if (ra == rb) {
      loop_chains.push_back(c);
    } else {
      node_parent[std::max(ra, rb)] = std::min(ra, rb);
      tree_adjacency[chains[c].front()].push_back({chains[c].back(), c});
      tree_adjacency[chains[c].back()].push_back({chains[c].front(), c});
    }
  }
  // For each loop, the ways of breaking it.
  std::vector<std::vector<LoopCut>> ways;
  for (int c : loop_chains) {
    std::vector<int> cycle = {c};
    const int source = chains[c].front();
    const int target = chains[c].back();
    if (source != target) {
      std::vector<std::pair<int, int>> came_from(num_vertices, {-1, -1});
      std::vector<int> queue = {source};
      came_from[source] = {source, -1};
      for (size_t q = 0; q < queue.size(); ++q) {
        for (const auto& [next, chain] : tree_adjacency[queue[q]]) {
          if (came_from[next].first >= 0) continue;
          came_from[next] = {queue[q], chain};
          queue.push_back(next);
        }
      }
      for (int v = target; v != source; v = came_from[v].first) {
        cycle.push_back(came_from[v].second);
      }
    }
    std::vector<LoopCut> loop_ways;
    for (int chain : cycle) {
      for (const LoopCut& cut : CutsOfChain(graph, chains[chain], chain)) {
        if (std::find(loop_ways.begin(), loop_ways.end(), cut) == loop_ways.end()) {
          loop_ways.push_back(cut);
        }
      }
    }
    ways.push_back(std::move(loop_ways));
  }

  std::vector<SkeletonTree> candidates;
  std::vector<size_t> choice(ways.size(), 0);
  const long long kMaxTries = 100000;
  for (long long tries = 0; tries < kMaxTries; ++tries) {
    std::vector<bool> edge_removed(graph.edges.size(), false);
    std::vector<bool> vertex_removed(graph.positions.size(), false);
    std::vector<Eigen::Vector3d> cuts;
    for (size_t l = 0; l < ways.size(); ++l) {
      const LoopCut& way = ways[l][choice[l]];
      const Chain& chain = chains[way.chain];
      for (int k = way.first_edge; k <= way.last_edge; ++k) {
        edge_removed[chain.edges[k]] = true;
        if (k > way.first_edge) vertex_removed[chain.vertices[k]] = true;
      }
      // Where it was cut: the new leaf of a chain detached from a node, the
      // middle of the gap for a cut inside the chain.
      const int last = static_cast<int>(chain.edges.size()) - 1;
      cuts.push_back(way.first_edge == 0   ? graph.positions[chain.vertices[way.last_edge + 1]]
                     : way.last_edge == last ? graph.positions[chain.vertices[way.first_edge]]
                                     : 0.5 * (graph.positions[chain.vertices[way.first_edge]] +
                                              graph.positions[chain.vertices[way.last_edge + 1]]));
    }
    // A tree: connected, and one edge fewer than vertices.
    const Graph cut = Remove(graph, vertex_removed, edge_removed);
    const int num_left = static_cast<int>(cut.positions.size());
    bool is_tree = static_cast<int>(cut.edges.size()) == num_left - 1;
    if (is_tree) {
      std::vector<int> component(num_left);
      std::iota(component.begin(), component.end(), 0);
      int num_components = num_left;
      for (const auto& edge : cut.edges) {
        const int ra = FindRoot(component, edge[0]);
        const int rb = FindRoot(component, edge[1]);
        if (ra != rb) {
          component[std::max(ra, rb)] = std::min(ra, rb);
          --num_components;
        }
      }
      is_tree = num_components == 1;
    }
    if (is_tree) {
      SkeletonTree candidate = BuildTree(cut, std::vector<bool>(cut.edges.size(), false));
      candidate.num_loops_broken = static_cast<int>(ways.size());
      candidate.cuts = std::move(cuts);
      candidates.push_back(std::move(candidate));
      if (static_cast<int>(candidates.size()) >= options.max_candidates) break;
    }
    // Next combination (odometer); stop after the last.
    size_t l = 0;
    while (l < ways.size() && ++choice[l] == ways[l].size()) choice[l++] = 0;
    if (l == ways.size()) break;
  }
  if (candidates.empty()) {
    // Cannot happen for a connected graph (the spanning-tree choice, every
    // loop cut at its own chain, is always a tree); kept as a guard.
    throw std::logic_error("skeleton tree: no way of breaking the loops gave a tree");
  }
  return candidates;
}

SkeletonTree WithLeafAt(const SkeletonTree& tree, const Eigen::Vector3d& at, double at_radius,
                        const Eigen::Vector3d& leaf, double leaf_radius) {
  const WeightedTree& data = tree.tree;
  if (data.NumEdges() == 0) {
    throw std::invalid_argument("skeleton tree: no edge to attach a leaf to");
  }
  if (tree.polylines.size() != static_cast<size_t>(data.NumEdges()) ||
      tree.radius.size() != static_cast<size_t>(data.NumVertices())) {
    throw std::invalid_argument("skeleton tree: " + std::to_string(tree.polylines.size()) +
                                " polylines and " + std::to_string(tree.radius.size()) +
                                " radii for a tree of " + std::to_string(data.NumEdges()) +
                                " edges and " + std::to_string(data.NumVertices()) +
                                " vertices");
  }
  for (size_t e = 0; e < tree.polylines.size(); ++e) {
    if (tree.polylines[e].size() < 2) {
      throw std::invalid_argument("skeleton tree: the polyline of edge " + std::to_string(e) +
                                  " has fewer than two points");
    }
  }
  if (!at.allFinite() || !leaf.allFinite() || !std::isfinite(at_radius) ||
      !std::isfinite(leaf_radius)) {
    throw std::invalid_argument("skeleton tree: a non-finite point or radius for a new leaf");
  }
  // The nearest polyline point: edge `best_edge`, point `best_point`.
  int best_edge = 0;
  size_t best_point = 0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t e = 0; e < tree.polylines.size(); ++e) {
    for (size_t k = 0; k < tree.polylines[e].size(); ++k) {
      const double d = (tree.polylines[e][k] - at).squaredNorm();
      if (d < best) {
        best = d;
        best_edge = static_cast<int>(e);
        best_point = k;
      }
    }
  }
  const std::vector<std::vector<TreeNeighbor>> adjacency = data.Adjacency();
  const TreeEdge& split_edge = data.Edge(best_edge);
  std::vector<Eigen::Vector3d> split = tree.polylines[best_edge];
  const int end_id = best_point == 0 ? split_edge.u : split_edge.v;
  bool at_vertex = best_point == 0 || best_point + 1 == split.size();
  if (at_vertex && adjacency[data.IndexOf(end_id)].size() == 1) {
    // A leaf stays a leaf: the new one branches off its edge at the next
    // point in (the middle of the edge when it has no other).
    if (split.size() == 2) split.insert(split.begin() + 1, 0.5 * (split[0] + split[1]));
    best_point = best_point == 0 ? 1 : split.size() - 2;
    at_vertex = false;
  }
  const auto length = [](const std::vector<Eigen::Vector3d>& polyline) {
    double sum = 0;
    for (size_t k = 1; k < polyline.size(); ++k) sum += (polyline[k] - polyline[k - 1]).norm();
    return sum;
  };
  SkeletonTree result;
  result.num_loops_broken = tree.num_loops_broken;
  result.cuts = tree.cuts;
  result.added_leaves = tree.added_leaves;
  result.tree.SetRoot(data.Root());
  for (int i = 0; i < data.NumVertices(); ++i) {
    TreeVertex vertex = data.Vertex(i);
    if (at_vertex && vertex.id == end_id) vertex.label = "junction";
    result.tree.AddVertex(vertex.id, vertex.label, vertex.position);
    result.radius.push_back(tree.radius[i]);
  }
  for (int e = 0; e < data.NumEdges(); ++e) {
    if (e == best_edge && !at_vertex) continue;
    const TreeEdge& edge = data.Edge(e);
    result.tree.AddEdge(edge.u, edge.v, edge.weight);
    result.polylines.push_back(tree.polylines[e]);
  }
  int max_id = 0;
  for (const TreeVertex& v : data.Vertices()) max_id = std::max(max_id, v.id);
  int next_id = max_id + 1;
  const Eigen::Vector3d attach_point = split[best_point];
  const auto add_vertex = [&result](int id, const std::string& label, const Eigen::Vector3d& p,
                                    double radius) {
    result.tree.AddVertex(id, label, std::array<double, 3>{p.x(), p.y(), p.z()});
    result.radius.push_back(radius);
  };
  int attach_id = end_id;
  if (!at_vertex) {
    // The new junction's radius: `at_radius` where the split point is `at`,
    // else interpolated between the edge's ends by arc length.
    std::vector<Eigen::Vector3d> first(split.begin(), split.begin() + best_point + 1);
    std::vector<Eigen::Vector3d> second(split.begin() + best_point, split.end());
    const double first_length = length(first);
    const double second_length = length(second);
    double radius = at_radius;
    if ((attach_point - at).norm() > 1e-12 * (1.0 + at.norm())) {
      const double t = first_length / std::max(first_length + second_length, 1e-300);
      radius = (1 - t) * tree.radius[data.IndexOf(split_edge.u)] +
               t * tree.radius[data.IndexOf(split_edge.v)];
    }
    attach_id = next_id++;
    add_vertex(attach_id, "junction", attach_point, radius);
    result.tree.AddEdge(split_edge.u, attach_id, first_length);
    result.polylines.push_back(std::move(first));
    result.tree.AddEdge(attach_id, split_edge.v, second_length);
    result.polylines.push_back(std::move(second));
  }
  const int leaf_id = next_id;
  add_vertex(leaf_id, "leaf", leaf, leaf_radius);
  result.tree.AddEdge(attach_id, leaf_id, (leaf - attach_point).norm());
  result.polylines.push_back({attach_point, leaf});
  result.added_leaves.push_back(leaf_id);
  return result;
}

}  // namespace poseinit

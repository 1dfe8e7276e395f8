// Copyright poseinit authors.
//
// The checker recomputes everything from the two trees and the certificate's
// edge lists with its own contraction and kernel code; it shares nothing
// with the dynamic programming in alignment.cc beyond the small helpers of
// alignment.h (EdgeCost, PatternIsRooted, DataIsRooted).
#include "poseinit/core/alignment_check.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace poseinit {
namespace {

std::string Str(int id) { return std::to_string(id); }

std::string EdgeName(const EdgeIds& edge) {
  return "(" + Str(edge[0]) + ", " + Str(edge[1]) + ")";
}

std::string Number(double value) {
  std::ostringstream out;
  out.precision(15);
  out << value;
  return out.str();
}

/// Vertex and edge lookup by id for one (valid) tree.
class TreeIndex {
 public:
  explicit TreeIndex(const WeightedTree& tree) : tree_(tree) {
    for (int i = 0; i < tree.NumVertices(); ++i) {
      vertex_.emplace(tree.Vertex(i).id, i);
    }
    for (int e = 0; e < tree.NumEdges(); ++e) {
      edge_.emplace(Key(tree.Edge(e).u, tree.Edge(e).v), e);
    }
  }
  /// Index of the vertex with this id, or -1.
  int Vertex(int id) const {
    const auto it = vertex_.find(id);
    return it == vertex_.end() ? -1 : it->second;
  }
  /// Index of the edge between two ids (either order), or -1.
  int Edge(const EdgeIds& ids) const {
    const auto it = edge_.find(Key(ids[0], ids[1]));
    return it == edge_.end() ? -1 : it->second;
  }
  int Id(int vertex) const { return tree_.Vertex(vertex).id; }
  const WeightedTree& Tree() const { return tree_; }

 private:
  static std::pair<int, int> Key(int u, int v) {
    return {std::min(u, v), std::max(u, v)};
  }
  const WeightedTree& tree_;
  std::unordered_map<int, int> vertex_;
  std::map<std::pair<int, int>, int> edge_;
};

int Find(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

/// The rooted merging kernel of a subtree of a tree after contracting some
/// of its edges. Vertices and edges are indices into the original tree; a
/// vertex of the contracted tree (a "blob") is named by the union-find
/// representative of its original vertices.
struct Kernel {
  /// Per original vertex: its blob, or -1 when outside the subtree.
  std::vector<int> blob;
  /// Per blob: true when it is a vertex of the kernel (the root blob, or a
  /// blob whose number of children is not one).
  std::vector<bool> is_kernel;
  /// One edge of the kernel: the kernel blobs at its two ends and its
  /// original edges, top to bottom.
  struct Edge {
    int top = -1;
    int bottom = -1;
    std::vector<int> edges;
  };
  std::vector<Edge> edges;
  /// Per original edge: the kernel edge it was merged into, or -1 when it
  /// is deleted or outside the subtree.
  std::vector<int> kernel_edge_of;
  /// Per original edge of the kernel: its end nearer the root (an index).
  std::vector<int> upper_end;
};

/// The kernel of the subtree of `tree` on `in_subtree` (connected, holding
/// `root`), rooted at the blob of `root`, after contracting `deleted` (edges
/// with both ends in the subtree).
Kernel ComputeKernel(const WeightedTree& tree,
                     const std::vector<std::vector<TreeNeighbor>>& adjacency,
                     const std::vector<bool>& in_subtree,
                     const std::vector<bool>& deleted, int root) {
  const int n = tree.NumVertices();
  Kernel kernel;
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (int v = 0; v < n; ++v) {
    for (const TreeNeighbor& next : adjacency[v]) {
      if (deleted[next.edge]) parent[Find(parent, v)] = Find(parent, next.vertex);
    }
  }
  kernel.blob.assign(n, -1);
  for (int v = 0; v < n; ++v) {
    if (in_subtree[v]) kernel.blob[v] = Find(parent, v);
  }

  // Depth-first over the original vertices of the subtree: a deleted edge
  // stays inside a blob, a kept edge leads from a blob to a child blob.
  const int root_blob = kernel.blob[root];
  std::vector<int> parent_blob(n, -1);
  std::vector<int> parent_edge(n, -1);
  std::vector<int> num_children(n, 0);
  std::vector<int> blobs = {root_blob};  // parents before children
  std::vector<bool> visited(n, false);
  std::vector<int> stack = {root};
  kernel.upper_end.assign(tree.NumEdges(), -1);
  visited[root] = true;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (const TreeNeighbor& next : adjacency[v]) {
      if (!in_subtree[next.vertex] || visited[next.vertex]) continue;
      visited[next.vertex] = true;
      stack.push_back(next.vertex);
      if (deleted[next.edge]) continue;
      const int child = kernel.blob[next.vertex];
      parent_blob[child] = kernel.blob[v];
      parent_edge[child] = next.edge;
      kernel.upper_end[next.edge] = v;
      ++num_children[kernel.blob[v]];
      blobs.push_back(child);
    }
  }

  kernel.is_kernel.assign(n, false);
  for (const int b : blobs) {
    kernel.is_kernel[b] = b == root_blob || num_children[b] != 1;
  }
  kernel.kernel_edge_of.assign(tree.NumEdges(), -1);
  for (const int b : blobs) {
    if (b == root_blob || !kernel.is_kernel[b]) continue;
    Kernel::Edge edge;
    edge.bottom = b;
    int x = b;
    do {
      edge.edges.push_back(parent_edge[x]);
      x = parent_blob[x];
    } while (!kernel.is_kernel[x]);
    edge.top = x;
    std::reverse(edge.edges.begin(), edge.edges.end());
    for (const int e : edge.edges) {
      kernel.kernel_edge_of[e] = static_cast<int>(kernel.edges.size());
    }
    kernel.edges.push_back(std::move(edge));
  }
  return kernel;
}

/// "{(1, 4), (4, 5)}": a kernel edge's original edges, top to bottom, each
/// written upper end first.
std::string KernelEdgeName(const TreeIndex& index, const Kernel& kernel,
                           int kernel_edge) {
  std::string name = "{";
  for (const int e : kernel.edges[kernel_edge].edges) {
    const TreeEdge& edge = index.Tree().Edge(e);
    const int upper = index.Id(kernel.upper_end[e]);
    if (name.size() > 1) name += ", ";
    name += EdgeName({upper, upper == edge.u ? edge.v : edge.u});
  }
  return name + "}";
}

/// One side (pattern or data) of the certificate, for the checks that are
/// the same on both sides.
struct Side {
  const char* name;  // "pattern" or "data"
  const TreeIndex& index;
  const Kernel& kernel;
  const std::vector<bool>& in_subtree;
  const std::vector<bool>& deleted;
};

/// The kernel edge whose original edges are exactly `edges`, or -1 with the
/// reason in `*why`.
int GroupKernelEdge(const Side& side, int match, const std::vector<EdgeIds>& edges,
                    std::string* why) {
  const std::string where = " of match " + Str(match);
  const std::string side_name = side.name;
  if (edges.empty()) {
    *why = "match " + Str(match) + " has no " + side_name + " edge";
    return -1;
  }
  int kernel_edge = -1;
  std::vector<int> seen;
  for (size_t i = 0; i < edges.size(); ++i) {
    const int e = side.index.Edge(edges[i]);
    const std::string name = side_name + " edge " + EdgeName(edges[i]) + where;
    if (e < 0) {
      *why = name + " is not an edge of the " + side_name + " tree";
      return -1;
    }
    const TreeEdge& edge = side.index.Tree().Edge(e);
    if (!side.in_subtree[side.index.Vertex(edge.u)] ||
        !side.in_subtree[side.index.Vertex(edge.v)]) {
      *why = name + " is not inside the kept set";
      return -1;
    }
    if (side.deleted[e]) {
      *why = name + " is also listed as deleted";
      return -1;
    }
    if (std::find(seen.begin(), seen.end(), e) != seen.end()) {
      *why = name + " is listed twice";
      return -1;
    }
    seen.push_back(e);
    const int k = side.kernel.kernel_edge_of[e];
    if (kernel_edge < 0) {
      kernel_edge = k;
    } else if (k != kernel_edge) {
      *why = "match " + Str(match) + " groups " + side_name + " edges " +
             EdgeName(edges[0]) + " and " + EdgeName(edges[i]) +
             ", which lie on different edges of the " + side_name +
             " kernel (" + KernelEdgeName(side.index, side.kernel, kernel_edge) +
             " and " + KernelEdgeName(side.index, side.kernel, k) + ")";
      return -1;
    }
  }
  if (seen.size() != side.kernel.edges[kernel_edge].edges.size()) {
    *why = "match " + Str(match) + " lists " + Str(static_cast<int>(seen.size())) +
           " of the " + side_name + " edges of kernel edge " +
           KernelEdgeName(side.index, side.kernel, kernel_edge) +
           ", which has " +
           Str(static_cast<int>(side.kernel.edges[kernel_edge].edges.size()));
    return -1;
  }
  return kernel_edge;
}

}  // namespace

bool CheckAlignment(const WeightedTree& pattern, const WeightedTree& data,
                    const Alignment& alignment, std::string* why) {
  pattern.Validate("pattern tree");
  data.Validate("data tree");
  std::string reason;
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  const Alignment& a = alignment;

  // Mode, cost function and roots.
  const std::vector<AlignmentMode>& modes = AllAlignmentModes();
  if (std::find(modes.begin(), modes.end(), a.mode) == modes.end()) {
    return fail("unknown alignment mode " + Str(static_cast<int>(a.mode)));
  }
  if (a.cost != CostFunction::kAbs && a.cost != CostFunction::kSquared) {
    return fail("unknown cost function " + Str(static_cast<int>(a.cost)));
  }
  const TreeIndex p(pattern);
  const TreeIndex d(data);
  const int pattern_root = p.Vertex(a.pattern_root);
  if (pattern_root < 0) {
    return fail("pattern_root " + Str(a.pattern_root) + " is not a pattern vertex");
  }
  const int data_root = d.Vertex(a.data_root);
  if (data_root < 0) {
    return fail("data_root " + Str(a.data_root) + " is not a data vertex");
  }
  const std::string mode = ToString(a.mode);
  if (PatternIsRooted(a.mode)) {
    if (!pattern.Root()) {
      return fail("mode " + mode + " roots the pattern, but the pattern tree has no root");
    }
    if (*pattern.Root() != a.pattern_root) {
      return fail("pattern_root " + Str(a.pattern_root) +
                  " is not the pattern tree's root " + Str(*pattern.Root()) +
                  " (mode " + mode + ")");
    }
  }
  if (DataIsRooted(a.mode)) {
    if (!data.Root()) {
      return fail("mode " + mode + " roots the data, but the data tree has no root");
    }
    if (*data.Root() != a.data_root) {
      return fail("data_root " + Str(a.data_root) + " is not the data tree's root " +
                  Str(*data.Root()) + " (mode " + mode + ")");
    }
  }

  // The cut S: existing, distinct vertices, holding data_root, connected.
  std::vector<bool> in_s(data.NumVertices(), false);
  for (const int id : a.kept_data_vertices) {
    const int v = d.Vertex(id);
    if (v < 0) return fail("kept data vertex " + Str(id) + " is not a data vertex");
    if (in_s[v]) return fail("kept data vertex " + Str(id) + " is listed twice");
    in_s[v] = true;
  }
  if (!in_s[data_root]) {
    return fail("kept_data_vertices does not hold data_root " + Str(a.data_root));
  }
  const std::vector<std::vector<TreeNeighbor>> p_adjacency = pattern.Adjacency();
  const std::vector<std::vector<TreeNeighbor>> d_adjacency = data.Adjacency();
  {
    std::vector<bool> reached(data.NumVertices(), false);
    std::vector<int> stack = {data_root};
    reached[data_root] = true;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (const TreeNeighbor& next : d_adjacency[v]) {
        if (in_s[next.vertex] && !reached[next.vertex]) {
          reached[next.vertex] = true;
          stack.push_back(next.vertex);
        }
      }
    }
    for (const int id : a.kept_data_vertices) {
      if (!reached[d.Vertex(id)]) {
        return fail("the kept set is not connected: kept data vertex " + Str(id) +
                    " is not connected to data_root " + Str(a.data_root) +
                    " within it");
      }
    }
  }

  // XP and XS.
  std::vector<bool> p_deleted(pattern.NumEdges(), false);
  for (const EdgeIds& ids : a.deleted_pattern_edges) {
    const int e = p.Edge(ids);
    if (e < 0) {
      return fail("deleted pattern edge " + EdgeName(ids) +
                  " is not an edge of the pattern tree");
    }
    if (p_deleted[e]) {
      return fail("deleted pattern edge " + EdgeName(ids) + " is listed twice");
    }
    p_deleted[e] = true;
  }
  std::vector<bool> d_deleted(data.NumEdges(), false);
  for (const EdgeIds& ids : a.deleted_data_edges) {
    const int e = d.Edge(ids);
    if (e < 0) {
      return fail("deleted data edge " + EdgeName(ids) +
                  " is not an edge of the data tree");
    }
    if (!in_s[d.Vertex(ids[0])] || !in_s[d.Vertex(ids[1])]) {
      return fail("deleted data edge " + EdgeName(ids) +
                  " is not inside the kept set");
    }
    if (d_deleted[e]) {
      return fail("deleted data edge " + EdgeName(ids) + " is listed twice");
    }
    d_deleted[e] = true;
  }

  // The two kernels, and the matches as a bijection between their edges.
  const std::vector<bool> all_pattern(pattern.NumVertices(), true);
  const Kernel pk = ComputeKernel(pattern, p_adjacency, all_pattern, p_deleted,
                                  pattern_root);
  const Kernel dk = ComputeKernel(data, d_adjacency, in_s, d_deleted, data_root);
  const Side p_side{"pattern", p, pk, all_pattern, p_deleted};
  const Side d_side{"data", d, dk, in_s, d_deleted};
  std::vector<int> p_match(pk.edges.size(), -1);
  std::vector<int> d_match(dk.edges.size(), -1);
  std::vector<std::pair<int, int>> matched;  // per match: (pattern, data) edge
  for (size_t i = 0; i < a.matches.size(); ++i) {
    const int m = static_cast<int>(i);
    const int pe = GroupKernelEdge(p_side, m, a.matches[i].pattern_edges, &reason);
    if (pe < 0) return fail(reason);
    const int de = GroupKernelEdge(d_side, m, a.matches[i].data_edges, &reason);
    if (de < 0) return fail(reason);
    if (p_match[pe] >= 0) {
      return fail("matches " + Str(p_match[pe]) + " and " + Str(m) +
                  " both match pattern kernel edge " + KernelEdgeName(p, pk, pe));
    }
    if (d_match[de] >= 0) {
      return fail("matches " + Str(d_match[de]) + " and " + Str(m) +
                  " both match data kernel edge " + KernelEdgeName(d, dk, de));
    }
    p_match[pe] = m;
    d_match[de] = m;
    matched.emplace_back(pe, de);
  }
  for (size_t k = 0; k < pk.edges.size(); ++k) {
    if (p_match[k] < 0) {
      return fail("pattern kernel edge " + KernelEdgeName(p, pk, static_cast<int>(k)) +
                  " has no match");
    }
  }
  for (size_t k = 0; k < dk.edges.size(); ++k) {
    if (d_match[k] < 0) {
      return fail("data kernel edge " + KernelEdgeName(d, dk, static_cast<int>(k)) +
                  " is matched to no pattern kernel edge");
    }
  }

  // The vertex map: keys exactly the pattern vertices of P', values in S',
  // constant on each vertex of P', and a bijection of kernel vertices.
  std::vector<int> image(pattern.NumVertices(), -1);   // P' blob -> S' blob
  std::vector<int> image_key(pattern.NumVertices(), 0);  // a key giving it
  std::vector<int> preimage(data.NumVertices(), -1);   // S' blob -> P' blob
  for (const auto& [key, value] : a.vertex_map) {
    const std::string entry =
        "vertex_map sends " + Str(key) + " to " + Str(value) + ", ";
    const int u = p.Vertex(key);
    if (u < 0) return fail("vertex_map key " + Str(key) + " is not a pattern vertex");
    if (!pk.is_kernel[pk.blob[u]]) {
      return fail("vertex_map has a key for pattern vertex " + Str(key) +
                  ", which is merged away in P'");
    }
    const int v = d.Vertex(value);
    if (v < 0) return fail(entry + "which is not a data vertex");
    if (!in_s[v]) return fail(entry + "which is not a kept data vertex");
    if (!dk.is_kernel[dk.blob[v]]) return fail(entry + "which is merged away in S'");
    const int pb = pk.blob[u];
    const int db = dk.blob[v];
    if (image[pb] < 0) {
      image[pb] = db;
      image_key[pb] = key;
    } else if (image[pb] != db) {
      return fail("vertex_map sends " + Str(image_key[pb]) + " and " + Str(key) +
                  ", which are one vertex of P', into different vertices of S' (" +
                  Str(a.vertex_map.at(image_key[pb])) + " and " + Str(value) + ")");
    }
  }
  for (int u = 0; u < pattern.NumVertices(); ++u) {
    if (pk.is_kernel[pk.blob[u]] && a.vertex_map.count(p.Id(u)) == 0) {
      return fail("pattern vertex " + Str(p.Id(u)) +
                  " belongs to a vertex of P' but has no vertex_map key");
    }
  }
  for (int u = 0; u < pattern.NumVertices(); ++u) {
    const int pb = pk.blob[u];
    if (pb != u || !pk.is_kernel[pb]) continue;
    int& back = preimage[image[pb]];
    if (back >= 0 && back != pb) {
      return fail("vertex_map is not a bijection: " + Str(image_key[back]) + " and " +
                  Str(image_key[pb]) + ", in different vertices of P', both go to " +
                  "the vertex of S' that holds " +
                  Str(a.vertex_map.at(image_key[pb])));
    }
    back = pb;
  }
  for (const int id : a.kept_data_vertices) {
    const int db = dk.blob[d.Vertex(id)];
    if (dk.is_kernel[db] && preimage[db] < 0) {
      return fail("vertex_map is not a bijection: no pattern vertex goes to the "
                  "vertex of S' that holds data vertex " + Str(id));
    }
  }
  if (image[pk.blob[pattern_root]] != dk.blob[data_root]) {
    return fail("vertex_map sends pattern_root " + Str(a.pattern_root) + " to " +
                Str(a.vertex_map.at(image_key[pk.blob[pattern_root]])) +
                ", which is not in the vertex of S' that holds data_root " +
                Str(a.data_root));
  }
  for (size_t i = 0; i < matched.size(); ++i) {
    const Kernel::Edge& pe = pk.edges[matched[i].first];
    const Kernel::Edge& de = dk.edges[matched[i].second];
    if (image[pe.top] != de.top || image[pe.bottom] != de.bottom) {
      return fail("match " + Str(static_cast<int>(i)) + " pairs pattern kernel edge " +
                  KernelEdgeName(p, pk, matched[i].first) + " with data kernel edge " +
                  KernelEdgeName(d, dk, matched[i].second) +
                  ", but vertex_map does not send the upper and lower ends of the "
                  "one to those of the other");
    }
  }

  // Costs. The total deletion cost (for the tolerance) is summed here rather
  // than taken from alignment.cc, so that the check stays independent.
  if (!std::isfinite(a.distance)) {
    return fail("distance " + Number(a.distance) + " is not finite");
  }
  double total_deletion = 0;
  for (const TreeEdge& edge : pattern.Edges()) {
    total_deletion += EdgeCost(a.cost, edge.weight, 0);
  }
  const double tolerance =
      1e-9 * std::max({1.0, a.distance, total_deletion});
  double match_cost = 0;
  for (size_t i = 0; i < matched.size(); ++i) {
    double pattern_weight = 0;
    for (const int e : pk.edges[matched[i].first].edges) {
      pattern_weight += pattern.Edge(e).weight;
    }
    double data_weight = 0;
    for (const int e : dk.edges[matched[i].second].edges) {
      data_weight += data.Edge(e).weight;
    }
    const double g = EdgeCost(a.cost, pattern_weight, data_weight);
    const double declared = a.matches[i].cost;
    if (!(std::abs(declared - g) <= std::max(tolerance, 1e-9 * std::abs(g)))) {
      return fail("match " + Str(static_cast<int>(i)) + " has cost " +
                  Number(declared) + ", but g(" + Number(pattern_weight) + ", " +
                  Number(data_weight) + ") = " + Number(g));
    }
    match_cost += g;
  }
  double pattern_deletion = 0;
  for (int e = 0; e < pattern.NumEdges(); ++e) {
    if (p_deleted[e]) pattern_deletion += EdgeCost(a.cost, pattern.Edge(e).weight, 0);
  }
  double data_deletion = 0;
  for (int e = 0; e < data.NumEdges(); ++e) {
    if (d_deleted[e]) data_deletion += EdgeCost(a.cost, 0, data.Edge(e).weight);
  }
  const double total = match_cost + pattern_deletion + data_deletion;
  const std::string breakdown = " (matches " + Number(match_cost) +
                                ", pattern deletions " + Number(pattern_deletion) +
                                ", data deletions " + Number(data_deletion) + ")";
  if (!std::isfinite(total)) {
    return fail("the recomputed cost is not finite" + breakdown);
  }
  if (!(std::abs(total - a.distance) <= tolerance)) {
    return fail("distance " + Number(a.distance) + " differs from the recomputed cost " +
                Number(total) + breakdown);
  }
  return true;
}

}  // namespace poseinit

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

#include "poseinit/core/disjoint_sets.h"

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
  /// Per blob: its vertex nearest the root (the root itself for the root
  /// blob, else the lower end of the kept edge from its parent blob).
  std::vector<int> top;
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
      if (deleted[next.edge])
        parent[FindRoot(parent, v)] = FindRoot(parent, next.vertex);
    }
  }
  kernel.blob.assign(n, -1);
  for (int v = 0; v < n; ++v) {
    if (in_subtree[v]) kernel.blob[v] = FindRoot(parent, v);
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
  kernel.top.assign(n, -1);
  kernel.top[root_blob] = root;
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
      kernel.top[child] = next.vertex;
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
int GroupKernelEdge(const Side& side, int match,
                    const std::vector<EdgeIds>& edges, std::string* why) {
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
             " kernel (" +
             KernelEdgeName(side.index, side.kernel, kernel_edge) + " and " +
             KernelEdgeName(side.index, side.kernel, k) + ")";
      return -1;
    }
  }
  if (seen.size() != side.kernel.edges[kernel_edge].edges.size()) {
    *why =
        "match " + Str(match) + " lists " + Str(static_cast<int>(seen.size())) +
        " of the " + side_name + " edges of kernel edge " +
        KernelEdgeName(side.index, side.kernel, kernel_edge) + ", which has " +
        Str(static_cast<int>(side.kernel.edges[kernel_edge].edges.size()));
    return -1;
  }
  return kernel_edge;
}

/// The checks of one certificate, in the order of the spec's last
/// paragraph; each stage returns false with the reason in reason().
class CertificateCheck {
 public:
  CertificateCheck(const WeightedTree& pattern, const WeightedTree& data,
                   const Alignment& alignment,
                   const AlignmentConstraints& constraints)
      : pattern_(pattern),
        data_(data),
        a_(alignment),
        constraints_(constraints),
        p_(pattern),
        d_(data),
        p_adjacency_(pattern.Adjacency()),
        d_adjacency_(data.Adjacency()),
        all_pattern_(pattern.NumVertices(), true) {}

  bool Run() {
    return CheckModeAndRoots() && CheckKeptSet() &&
           ReadDeletedEdges("pattern", p_, a_.deleted_pattern_edges,
                            all_pattern_, &p_deleted_) &&
           ReadDeletedEdges("data", d_, a_.deleted_data_edges, in_s_,
                            &d_deleted_) &&
           CheckMatches() && CheckVertexMap() && CheckCosts() &&
           CheckConstraints();
  }

  const std::string& reason() const { return reason_; }

 private:
  bool Fail(const std::string& reason) {
    reason_ = reason;
    return false;
  }

  bool CheckModeAndRoots() {
    const std::vector<AlignmentMode>& modes = AllAlignmentModes();
    if (std::find(modes.begin(), modes.end(), a_.mode) == modes.end()) {
      return Fail("unknown alignment mode " + Str(static_cast<int>(a_.mode)));
    }
    if (a_.cost != CostFunction::kAbs && a_.cost != CostFunction::kSquared) {
      return Fail("unknown cost function " + Str(static_cast<int>(a_.cost)));
    }
    pattern_root_ = p_.Vertex(a_.pattern_root);
    if (pattern_root_ < 0) {
      return Fail("pattern_root " + Str(a_.pattern_root) +
                  " is not a pattern vertex");
    }
    data_root_ = d_.Vertex(a_.data_root);
    if (data_root_ < 0) {
      return Fail("data_root " + Str(a_.data_root) + " is not a data vertex");
    }
    return (!PatternIsRooted(a_.mode) ||
            CheckOwnRoot("pattern", pattern_, a_.pattern_root)) &&
           (!DataIsRooted(a_.mode) ||
            CheckOwnRoot("data", data_, a_.data_root));
  }

  /// In a mode that roots this side, the reported root is the tree's own.
  bool CheckOwnRoot(const std::string& side, const WeightedTree& tree,
                    int root) {
    const std::string mode = ToString(a_.mode);
    if (!tree.Root()) {
      return Fail("mode " + mode + " roots the " + side + ", but the " + side +
                  " tree has no root");
    }
    if (*tree.Root() != root) {
      return Fail(side + "_root " + Str(root) + " is not the " + side +
                  " tree's root " + Str(*tree.Root()) + " (mode " + mode + ")");
    }
    return true;
  }

  /// The cut S: existing, distinct vertices, holding data_root, connected.
  bool CheckKeptSet() {
    in_s_.assign(data_.NumVertices(), false);
    for (const int id : a_.kept_data_vertices) {
      const int v = d_.Vertex(id);
      if (v < 0) {
        return Fail("kept data vertex " + Str(id) + " is not a data vertex");
      }
      if (in_s_[v]) {
        return Fail("kept data vertex " + Str(id) + " is listed twice");
      }
      in_s_[v] = true;
    }
    if (!in_s_[data_root_]) {
      return Fail("kept_data_vertices does not hold data_root " +
                  Str(a_.data_root));
    }
    std::vector<bool> reached(data_.NumVertices(), false);
    std::vector<int> stack = {data_root_};
    reached[data_root_] = true;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (const TreeNeighbor& next : d_adjacency_[v]) {
        if (in_s_[next.vertex] && !reached[next.vertex]) {
          reached[next.vertex] = true;
          stack.push_back(next.vertex);
        }
      }
    }
    for (const int id : a_.kept_data_vertices) {
      if (!reached[d_.Vertex(id)]) {
        return Fail("the kept set is not connected: kept data vertex " +
                    Str(id) + " is not connected to data_root " +
                    Str(a_.data_root) + " within it");
      }
    }
    return true;
  }

  /// XP or XS: existing, distinct edges with both ends inside the subtree.
  bool ReadDeletedEdges(const std::string& side, const TreeIndex& index,
                        const std::vector<EdgeIds>& edges,
                        const std::vector<bool>& inside,
                        std::vector<bool>* deleted) {
    deleted->assign(index.Tree().NumEdges(), false);
    for (const EdgeIds& ids : edges) {
      const std::string name = "deleted " + side + " edge " + EdgeName(ids);
      const int e = index.Edge(ids);
      if (e < 0) return Fail(name + " is not an edge of the " + side + " tree");
      if (!inside[index.Vertex(ids[0])] || !inside[index.Vertex(ids[1])]) {
        return Fail(name + " is not inside the kept set");
      }
      if ((*deleted)[e]) return Fail(name + " is listed twice");
      (*deleted)[e] = true;
    }
    return true;
  }

  /// Computes the two kernels; the matches must pair their edges one to one.
  bool CheckMatches() {
    pk_ = ComputeKernel(pattern_, p_adjacency_, all_pattern_, p_deleted_,
                        pattern_root_);
    dk_ = ComputeKernel(data_, d_adjacency_, in_s_, d_deleted_, data_root_);
    const Side p_side{"pattern", p_, pk_, all_pattern_, p_deleted_};
    const Side d_side{"data", d_, dk_, in_s_, d_deleted_};
    std::vector<int> p_match(pk_.edges.size(), -1);
    std::vector<int> d_match(dk_.edges.size(), -1);
    std::string reason;
    for (size_t i = 0; i < a_.matches.size(); ++i) {
      const int m = static_cast<int>(i);
      const int pe =
          GroupKernelEdge(p_side, m, a_.matches[i].pattern_edges, &reason);
      if (pe < 0) return Fail(reason);
      const int de =
          GroupKernelEdge(d_side, m, a_.matches[i].data_edges, &reason);
      if (de < 0) return Fail(reason);
      if (p_match[pe] >= 0) {
        return Fail("matches " + Str(p_match[pe]) + " and " + Str(m) +
                    " both match pattern kernel edge " +
                    KernelEdgeName(p_, pk_, pe));
      }
      if (d_match[de] >= 0) {
        return Fail("matches " + Str(d_match[de]) + " and " + Str(m) +
                    " both match data kernel edge " +
                    KernelEdgeName(d_, dk_, de));
      }
      p_match[pe] = m;
      d_match[de] = m;
      matched_.emplace_back(pe, de);
    }
    for (size_t k = 0; k < pk_.edges.size(); ++k) {
      if (p_match[k] < 0) {
        return Fail("pattern kernel edge " +
                    KernelEdgeName(p_, pk_, static_cast<int>(k)) +
                    " has no match");
      }
    }
    for (size_t k = 0; k < dk_.edges.size(); ++k) {
      if (d_match[k] < 0) {
        return Fail("data kernel edge " +
                    KernelEdgeName(d_, dk_, static_cast<int>(k)) +
                    " is matched to no pattern kernel edge");
      }
    }
    return true;
  }

  /// The vertex map: keys exactly the pattern vertices of P', values in S',
  /// constant on each vertex of P', a bijection of kernel vertices that
  /// sends the root to the root and each matched edge's ends to the ends of
  /// its image.
  bool CheckVertexMap() {
    std::vector<int> image(pattern_.NumVertices(), -1);  // P' blob -> S' blob
    std::vector<int> image_key(pattern_.NumVertices(), 0);  // a key giving it
    for (const auto& [key, value] : a_.vertex_map) {
      const std::string entry =
          "vertex_map sends " + Str(key) + " to " + Str(value) + ", ";
      const int u = p_.Vertex(key);
      if (u < 0) {
        return Fail("vertex_map key " + Str(key) + " is not a pattern vertex");
      }
      if (!pk_.is_kernel[pk_.blob[u]]) {
        return Fail("vertex_map has a key for pattern vertex " + Str(key) +
                    ", which is merged away in P'");
      }
      const int v = d_.Vertex(value);
      if (v < 0) return Fail(entry + "which is not a data vertex");
      if (!in_s_[v]) return Fail(entry + "which is not a kept data vertex");
      if (!dk_.is_kernel[dk_.blob[v]]) {
        return Fail(entry + "which is merged away in S'");
      }
      const int pb = pk_.blob[u];
      const int db = dk_.blob[v];
      if (image[pb] < 0) {
        image[pb] = db;
        image_key[pb] = key;
      } else if (image[pb] != db) {
        return Fail(
            "vertex_map sends " + Str(image_key[pb]) + " and " + Str(key) +
            ", which are one vertex of P', into different vertices of S' (" +
            Str(a_.vertex_map.at(image_key[pb])) + " and " + Str(value) + ")");
      }
    }
    for (int u = 0; u < pattern_.NumVertices(); ++u) {
      if (pk_.is_kernel[pk_.blob[u]] && a_.vertex_map.count(p_.Id(u)) == 0) {
        return Fail("pattern vertex " + Str(p_.Id(u)) +
                    " belongs to a vertex of P' but has no vertex_map key");
      }
    }
    // Injective is enough: the matches pair the kernel edges one to one, so
    // P' and S' have as many vertices.
    std::vector<int> preimage(data_.NumVertices(), -1);  // S' blob -> P' blob
    for (int u = 0; u < pattern_.NumVertices(); ++u) {
      const int pb = pk_.blob[u];
      if (pb != u || !pk_.is_kernel[pb]) continue;
      int& back = preimage[image[pb]];
      if (back >= 0) {
        return Fail("vertex_map is not a bijection: " + Str(image_key[back]) +
                    " and " + Str(image_key[pb]) +
                    ", in different vertices of P', both go to the vertex of "
                    "S' that holds " +
                    Str(a_.vertex_map.at(image_key[pb])));
      }
      back = pb;
    }
    const int root_blob = pk_.blob[pattern_root_];
    if (image[root_blob] != dk_.blob[data_root_]) {
      return Fail("vertex_map sends pattern_root " + Str(a_.pattern_root) +
                  " to " + Str(a_.vertex_map.at(image_key[root_blob])) +
                  ", which is not in the vertex of S' that holds data_root " +
                  Str(a_.data_root));
    }
    for (size_t i = 0; i < matched_.size(); ++i) {
      const Kernel::Edge& pe = pk_.edges[matched_[i].first];
      const Kernel::Edge& de = dk_.edges[matched_[i].second];
      if (image[pe.top] != de.top || image[pe.bottom] != de.bottom) {
        return Fail("match " + Str(static_cast<int>(i)) +
                    " pairs pattern kernel edge " +
                    KernelEdgeName(p_, pk_, matched_[i].first) +
                    " with data kernel edge " +
                    KernelEdgeName(d_, dk_, matched_[i].second) +
                    ", but vertex_map does not send the upper and lower ends "
                    "of the one to those of the other");
      }
    }
    return true;
  }

  /// Each match's cost is g of its summed weights, and the distance is the
  /// sum of the matches and of every deletion, charged per original edge.
  bool CheckCosts() {
    if (!std::isfinite(a_.distance)) {
      return Fail("distance " + Number(a_.distance) + " is not finite");
    }
    // Summed here rather than taken from TotalDeletionCost in alignment.cc,
    // so that the check stays independent of the code it checks.
    double total_deletion = 0;
    for (const TreeEdge& edge : pattern_.Edges()) {
      total_deletion += EdgeCost(a_.cost, edge.weight, 0);
    }
    const double tolerance =
        1e-9 * std::max({1.0, a_.distance, total_deletion});
    double match_cost = 0;
    for (size_t i = 0; i < matched_.size(); ++i) {
      const double pattern_weight =
          KernelWeight(pattern_, pk_.edges[matched_[i].first]);
      const double data_weight =
          KernelWeight(data_, dk_.edges[matched_[i].second]);
      const double g = EdgeCost(a_.cost, pattern_weight, data_weight);
      const double declared = a_.matches[i].cost;
      if (!(std::abs(declared - g) <=
            std::max(tolerance, 1e-9 * std::abs(g)))) {
        return Fail("match " + Str(static_cast<int>(i)) + " has cost " +
                    Number(declared) + ", but g(" + Number(pattern_weight) +
                    ", " + Number(data_weight) + ") = " + Number(g));
      }
      match_cost += g;
    }
    double pattern_deletion = 0;
    for (int e = 0; e < pattern_.NumEdges(); ++e) {
      if (p_deleted_[e]) {
        pattern_deletion += EdgeCost(a_.cost, pattern_.Edge(e).weight, 0);
      }
    }
    double data_deletion = 0;
    for (int e = 0; e < data_.NumEdges(); ++e) {
      if (d_deleted_[e]) {
        data_deletion += EdgeCost(a_.cost, 0, data_.Edge(e).weight);
      }
    }
    const double total = match_cost + pattern_deletion + data_deletion;
    const std::string breakdown =
        " (matches " + Number(match_cost) + ", pattern deletions " +
        Number(pattern_deletion) + ", data deletions " + Number(data_deletion) +
        ")";
    if (!std::isfinite(total)) {
      return Fail("the recomputed cost is not finite" + breakdown);
    }
    if (!(std::abs(total - a_.distance) <= tolerance)) {
      return Fail("distance " + Number(a_.distance) +
                  " differs from the recomputed cost " + Number(total) +
                  breakdown);
    }
    return true;
  }

  /// No pattern vertex is mapped to a data vertex it is forbidden with: the
  /// image of a key is the top of the vertex of S' that holds its value.
  bool CheckConstraints() {
    for (const std::array<int, 2>& pair : constraints_.forbidden) {
      const std::string name =
          "forbidden pair (" + Str(pair[0]) + ", " + Str(pair[1]) + ")";
      if (p_.Vertex(pair[0]) < 0) {
        return Fail(name + " names " + Str(pair[0]) +
                    ", which is not a pattern vertex");
      }
      const int d = d_.Vertex(pair[1]);
      if (d < 0) {
        return Fail(name + " names " + Str(pair[1]) +
                    ", which is not a data vertex");
      }
      const auto it = a_.vertex_map.find(pair[0]);
      if (it == a_.vertex_map.end()) continue;  // merged away: unmapped
      const int value = d_.Vertex(it->second);
      if (dk_.top[dk_.blob[value]] != d) continue;
      return Fail("the alignment maps pattern vertex " + Str(pair[0]) +
                  " to data vertex " + Str(pair[1]) +
                  (it->second == pair[1]
                       ? std::string()
                       : " (the top of the vertex of S' that holds " +
                             Str(it->second) + ")") +
                  ", which " + name + " forbids");
    }
    return true;
  }

  static double KernelWeight(const WeightedTree& tree,
                             const Kernel::Edge& edge) {
    double weight = 0;
    for (const int e : edge.edges) weight += tree.Edge(e).weight;
    return weight;
  }

  const WeightedTree& pattern_;
  const WeightedTree& data_;
  const Alignment& a_;
  const AlignmentConstraints& constraints_;
  const TreeIndex p_;
  const TreeIndex d_;
  const std::vector<std::vector<TreeNeighbor>> p_adjacency_;
  const std::vector<std::vector<TreeNeighbor>> d_adjacency_;
  /// The pattern "subtree" is the whole pattern.
  const std::vector<bool> all_pattern_;
  int pattern_root_ = -1;  // vertex indices
  int data_root_ = -1;
  std::vector<bool> in_s_;       // per data vertex: in the cut S
  std::vector<bool> p_deleted_;  // per pattern edge: in XP
  std::vector<bool> d_deleted_;  // per data edge: in XS
  Kernel pk_;                    // P'
  Kernel dk_;                    // S'
  /// Per match: its pattern and data kernel edges.
  std::vector<std::pair<int, int>> matched_;
  std::string reason_;
};

}  // namespace

bool CheckAlignment(const WeightedTree& pattern, const WeightedTree& data,
                    const Alignment& alignment, std::string* why) {
  return CheckAlignment(pattern, data, alignment, AlignmentConstraints(), why);
}

bool CheckAlignment(const WeightedTree& pattern, const WeightedTree& data,
                    const Alignment& alignment,
                    const AlignmentConstraints& constraints, std::string* why) {
  pattern.Validate("pattern tree");
  data.Validate("data tree");
  CertificateCheck check(pattern, data, alignment, constraints);
  if (check.Run()) return true;
  if (why != nullptr) *why = check.reason();
  return false;
}

}  // namespace poseinit

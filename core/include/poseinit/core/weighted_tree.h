// Copyright poseinit authors. Weighted trees: the pattern (body model) and
// the data tree (from the skeleton) that the alignment matches.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace poseinit {

/// One vertex of a weighted tree.
struct TreeVertex {
  /// Identifier, unique within the tree; any integer.
  int id = 0;
  /// Optional name ("head", "left_hand", ...); empty when absent.
  std::string label;
  /// Optional 3D position, in the units of the tree's source (metres for
  /// the body model and for skeletons of meshes in metres).
  std::optional<std::array<double, 3>> position;
};

/// One undirected edge, between the vertices with ids `u` and `v`.
struct TreeEdge {
  int u = 0;
  int v = 0;
  /// Finite, non-negative length (same units as positions).
  double weight = 0.0;
};

/// A neighbour in the adjacency lists: the vertex's index (not id) and the
/// index of the edge that leads to it.
struct TreeNeighbor {
  int vertex = 0;
  int edge = 0;
};

/// A weighted tree with an optional root. Vertices and edges keep the order
/// in which they were added; algorithms address vertices by index
/// (0 .. NumVertices()-1) and report them by id.
///
/// The container does not enforce the tree property while it is built:
/// call Check() (or Validate()) once it is complete.
class WeightedTree {
 public:
  /// Appends a vertex and returns its index.
  int AddVertex(int id, std::string label = "",
                std::optional<std::array<double, 3>> position = std::nullopt);
  /// Appends an edge between the vertices with ids `u` and `v`.
  void AddEdge(int u, int v, double weight);
  /// Sets the root (a vertex id) or clears it.
  void SetRoot(std::optional<int> root_id) { root_ = root_id; }

  int NumVertices() const { return static_cast<int>(vertices_.size()); }
  int NumEdges() const { return static_cast<int>(edges_.size()); }
  const std::vector<TreeVertex>& Vertices() const { return vertices_; }
  const std::vector<TreeEdge>& Edges() const { return edges_; }
  const TreeVertex& Vertex(int index) const { return vertices_[index]; }
  const TreeEdge& Edge(int index) const { return edges_[index]; }
  /// The root's id, when the tree has one.
  const std::optional<int>& Root() const { return root_; }

  /// Index of the vertex with this id, or -1.
  int IndexOf(int id) const;
  /// Index of the vertex with this label, or -1 (first match).
  int IndexOfLabel(const std::string& label) const;
  /// Index of the edge between the two vertex ids (either order), or -1.
  int EdgeIndex(int u, int v) const;

  /// Adjacency lists by vertex index. Valid only for a tree that passes
  /// Check(); computed on each call, so keep the result.
  std::vector<std::vector<TreeNeighbor>> Adjacency() const;

  /// True when this is a tree: unique ids, every edge between two distinct
  /// existing vertices, no duplicate edge, finite non-negative weights,
  /// connected and acyclic (NumEdges() == NumVertices() - 1), at least one
  /// vertex, and a root (if set) that is a vertex. Otherwise false, with
  /// the reason naming the offending element in `*why` (if not null).
  bool Check(std::string* why = nullptr) const;
  /// Check(), throwing std::invalid_argument("<source>: <reason>") on
  /// failure. `source` names the tree's origin (usually a file path).
  void Validate(const std::string& source) const;

  /// Sum of all edge weights.
  double TotalWeight() const;

 private:
  std::vector<TreeVertex> vertices_;
  std::vector<TreeEdge> edges_;
  std::optional<int> root_;
};

/// The same tree with its root set to `root_id` (which must be a vertex).
WeightedTree WithRoot(WeightedTree tree, int root_id);

}  // namespace poseinit

// Copyright poseinit authors.
#include "poseinit/core/weighted_tree.h"

#include <cmath>
#include <numeric>
#include <set>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "poseinit/core/disjoint_sets.h"

namespace poseinit {
namespace {

}  // namespace

int WeightedTree::AddVertex(int id, std::string label,
                            std::optional<std::array<double, 3>> position) {
  vertices_.push_back({id, std::move(label), position});
  return NumVertices() - 1;
}

void WeightedTree::AddEdge(int u, int v, double weight) {
  edges_.push_back({u, v, weight});
}

int WeightedTree::IndexOf(int id) const {
  for (int i = 0; i < NumVertices(); ++i) {
    if (vertices_[i].id == id) return i;
  }
  return -1;
}

int WeightedTree::IndexOfLabel(const std::string& label) const {
  for (int i = 0; i < NumVertices(); ++i) {
    if (vertices_[i].label == label) return i;
  }
  return -1;
}

int WeightedTree::EdgeIndex(int u, int v) const {
  for (int e = 0; e < NumEdges(); ++e) {
    if ((edges_[e].u == u && edges_[e].v == v) ||
        (edges_[e].u == v && edges_[e].v == u)) {
      return e;
    }
  }
  return -1;
}

std::vector<std::vector<TreeNeighbor>> WeightedTree::Adjacency() const {
  std::unordered_map<int, int> index;
  for (int i = 0; i < NumVertices(); ++i) index.emplace(vertices_[i].id, i);
  std::vector<std::vector<TreeNeighbor>> adjacency(vertices_.size());
  for (int e = 0; e < NumEdges(); ++e) {
    const int a = index.at(edges_[e].u);
    const int b = index.at(edges_[e].v);
    adjacency[a].push_back({b, e});
    adjacency[b].push_back({a, e});
  }
  return adjacency;
}

bool WeightedTree::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (vertices_.empty()) return fail("the tree has no vertex");
  std::unordered_map<int, int> index;
  for (int i = 0; i < NumVertices(); ++i) {
    if (!index.emplace(vertices_[i].id, i).second) {
      return fail("duplicate vertex id " + std::to_string(vertices_[i].id));
    }
  }
  std::set<std::pair<int, int>> seen;
  std::vector<int> parent(vertices_.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (int e = 0; e < NumEdges(); ++e) {
    const TreeEdge& edge = edges_[e];
    const std::string name = "edge " + std::to_string(e) + " (" +
                             std::to_string(edge.u) + ", " +
                             std::to_string(edge.v) + ")";
    if (index.count(edge.u) == 0) {
      return fail(name + " names missing vertex " + std::to_string(edge.u));
    }
    if (index.count(edge.v) == 0) {
      return fail(name + " names missing vertex " + std::to_string(edge.v));
    }
    if (edge.u == edge.v) return fail(name + " is a self-loop");
    if (!std::isfinite(edge.weight)) {
      return fail(name + " has a weight that is not finite");
    }
    if (edge.weight < 0) {
      return fail(name + " has negative weight " + std::to_string(edge.weight));
    }
    if (!seen.emplace(std::min(edge.u, edge.v), std::max(edge.u, edge.v))
             .second) {
      return fail(name + " duplicates an earlier edge");
    }
    const int a = FindRoot(parent, index[edge.u]);
    const int b = FindRoot(parent, index[edge.v]);
    if (a == b) return fail(name + " closes a cycle");
    parent[a] = b;
  }
  const int component = FindRoot(parent, 0);
  for (int i = 1; i < NumVertices(); ++i) {
    if (FindRoot(parent, i) != component) {
      return fail("the graph is disconnected: vertex " +
                  std::to_string(vertices_[i].id) + " is not connected to " +
                  std::to_string(vertices_[0].id));
    }
  }
  if (root_ && index.count(*root_) == 0) {
    return fail("root " + std::to_string(*root_) + " is not a vertex");
  }
  return true;
}

void WeightedTree::Validate(const std::string& source) const {
  std::string why;
  if (!Check(&why)) throw std::invalid_argument(source + ": " + why);
}

double WeightedTree::TotalWeight() const {
  double total = 0;
  for (const TreeEdge& edge : edges_) total += edge.weight;
  return total;
}

WeightedTree WithRoot(WeightedTree tree, int root_id) {
  tree.SetRoot(root_id);
  return tree;
}

}  // namespace poseinit

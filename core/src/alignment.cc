// Copyright poseinit authors.
//
// The homeomorphic alignment with cuts, by dynamic programming.
//
// How this relates to the paper (Raynal, Biri, Couprie, Props. 2 to 7) and
// why it departs from the printed recurrences where it does:
//
// An alignment, read off the definition in shared/docs/alignment-spec.md,
// is made of *blobs* and *chains*. Contracting the deleted edges XP turns
// each connected group of pattern vertices into one vertex of P / XP (a
// blob); the kernel P' keeps the root blob and the blobs with zero or at
// least two children, and each kernel edge is a *chain*: a downward path of
// original edges whose first and last edges are kept, whose middle edges
// are kept or deleted, and whose intermediate vertices have every other
// branch deleted (pattern) or cut away (data; cutting is free, so it always
// beats deleting there). The same holds for S / XS. A matched pair of
// kernel vertices (blobs) then only needs a bijection between the
// outgoing kept edges of the pattern blob and those of the data blob; the
// cost is the sum over chains of g(kept pattern length, kept data length)
// plus every deletion, each charged per original edge.
//
// 1. Blob matching. Prop. 5 pairs a pattern subtree with a data subtree
//    only in a laminar way (a deleted pattern edge takes a subset of the
//    data subtrees, or a deleted data edge a subset of the pattern
//    subtrees). When both blobs absorb several vertices through deleted
//    edges, the definition also allows "crossing" bijections (two children
//    of a contracted pattern vertex going to two different contracted data
//    vertices while a sibling of the pattern vertex goes to one of them),
//    which that recursion cannot express. Since the pattern is small and
//    fixed, we instead enumerate the pattern blobs once (every connected
//    set U under a vertex; its outgoing edges O_U determine U), and match
//    the *set* O_U into the data blob by a subset convolution over the data
//    children (cut, start a chain, or delete the edge and recurse). This
//    is exact for any bijection.
// 2. Deleting merged chains. Prop. 3 deletes P(i, ia), a merged path, at
//    cost g(w(ia, i), 0); the definition charges per original edge, which
//    differs for `squared`. Whole-subtree deletion here sums per edge.
// 3. Deleting inside a chain. The printed recurrences keep every edge of a
//    chain. For `abs` that is no loss (|a + d - b| <= |a - b| + d), but for
//    `squared` deleting a middle edge can be strictly cheaper
//    ((2 - 1)^2 + 1 < (3 - 1)^2). For squared costs we minimise exactly
//    over the middle edges: at an optimum only one side deletes, and it
//    deletes its k smallest middle edges for some k (exchange argument:
//    with final difference d, restoring a deleted w changes the cost by
//    2dw, swapping a deleted w for a kept u by 2(w - u)(d - u)), so a scan
//    over k on each side is exact.
// 4. The count of children. A non-root kernel vertex never has exactly
//    one child (it would be merged); the pattern blobs with |O_U| = 1 are
//    therefore not allowed at non-root kernel vertices. The roots may have
//    any number of children (the spec: roots are never merged).
//
// Forbidden pairs (AlignmentConstraints). A pattern blob U matched with the
// data blob topped by the data vertex x maps every vertex of U to x (that is
// the certificate's vertex_map), and every kernel vertex of an alignment is
// such a pair: the root pair, or the pair at the bottom of a chain. So a
// constraint is exact as a filter on the shapes tried at x: a shape whose U
// holds a pattern vertex forbidden with x is skipped, in M's consumers (F at
// non-root views, the root table) and in the reconstruction alike. Nothing
// else changes; without constraints the loops are the unfiltered ones.
//
// Sharing across rootings (Sect. 4.2): a tree is seen through *views*, a
// vertex together with the neighbour it hangs from (or none, for a root).
// A rooted side has one view per vertex; an unrooted side has a root view
// per vertex and one view per directed edge, so every rooting reuses the
// same subtree results. Views are processed in increasing subtree size.

#include "poseinit/core/alignment.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>
#include <utility>

#include "poseinit/core/disjoint_sets.h"

namespace poseinit {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A tree in compressed adjacency form, by vertex index.
struct Csr {
  int n = 0;
  std::vector<int> offset;     // n + 1
  std::vector<int> neighbor;   // 2 (n - 1)
  std::vector<double> weight;  // weight of the edge to that neighbour
  std::vector<int> edge;       // index of that edge in the input tree
  std::vector<int> owner;      // the vertex each slot belongs to
};

// The rootings a side allows, as views (see the file comment).
struct Views {
  std::vector<int> vertex;        // per view
  std::vector<int> parent;        // vertex it hangs from, or -1
  std::vector<double> up_weight;  // weight of the edge to the parent
  std::vector<int> up_edge;       // input edge index to the parent, or -1
  std::vector<int> child_begin;   // children of view v: children[child_begin[v]..child_begin[v+1])
  std::vector<int> children;      // child view ids
  std::vector<int> order;         // processing order (children first)
  std::vector<int> root_views;    // views allowed as roots
  std::vector<int> leaves;        // childless vertices in the view's subtree
  std::vector<int> scratch;       // BFS queue and sizes

  int NumViews() const { return static_cast<int>(vertex.size()); }
  bool IsRoot(int v) const { return parent[v] < 0; }
};

// Validates `tree` cheaply and fills `csr`; throws with the tree's own
// message on failure. `index_of` maps ids to indices (sorted pairs).
void BuildCsr(const WeightedTree& tree, const std::string& source, Csr* csr,
              std::vector<std::pair<int, int>>* id_index) {
  const int n = tree.NumVertices();
  const int m = tree.NumEdges();
  auto fail = [&]() {
    std::string why;
    if (tree.Check(&why)) why = "not a tree";
    throw std::invalid_argument(source + ": " + why);
  };
  if (n == 0 || m != n - 1) fail();
  id_index->clear();
  for (int i = 0; i < n; ++i) id_index->emplace_back(tree.Vertex(i).id, i);
  std::sort(id_index->begin(), id_index->end());
  for (int i = 1; i < n; ++i) {
    if ((*id_index)[i].first == (*id_index)[i - 1].first) fail();
  }
  auto lookup = [&](int id) {
    auto it = std::lower_bound(id_index->begin(), id_index->end(),
                               std::make_pair(id, -1));
    return (it != id_index->end() && it->first == id) ? it->second : -1;
  };
  csr->n = n;
  csr->offset.assign(n + 1, 0);
  csr->owner.resize(2 * m);
  csr->neighbor.resize(2 * m);
  csr->weight.resize(2 * m);
  csr->edge.resize(2 * m);
  // Union-find on the scratch of `owner` before it is filled.
  std::vector<int>& parent = csr->owner;
  parent.resize(std::max(2 * m, n));
  std::iota(parent.begin(), parent.begin() + n, 0);
  auto find = [&](int x) { return FindRoot(parent, x); };
  for (int e = 0; e < m; ++e) {
    const TreeEdge& edge = tree.Edge(e);
    const int a = lookup(edge.u);
    const int b = lookup(edge.v);
    if (a < 0 || b < 0 || a == b || !std::isfinite(edge.weight) ||
        edge.weight < 0) {
      fail();
    }
    const int ra = find(a);
    const int rb = find(b);
    if (ra == rb) fail();  // a cycle or a duplicate edge
    parent[ra] = rb;
    ++csr->offset[a + 1];
    ++csr->offset[b + 1];
  }
  for (int i = 0; i < n; ++i) csr->offset[i + 1] += csr->offset[i];
  csr->owner.resize(2 * m);
  std::vector<int> fill(csr->offset.begin(), csr->offset.end() - 1);
  for (int e = 0; e < m; ++e) {
    const TreeEdge& edge = tree.Edge(e);
    const int a = lookup(edge.u);
    const int b = lookup(edge.v);
    const int sa = fill[a]++;
    const int sb = fill[b]++;
    csr->neighbor[sa] = b;
    csr->neighbor[sb] = a;
    csr->weight[sa] = csr->weight[sb] = edge.weight;
    csr->edge[sa] = csr->edge[sb] = e;
    csr->owner[sa] = a;
    csr->owner[sb] = b;
  }
  if (const std::optional<int>& root = tree.Root(); root && lookup(*root) < 0) {
    fail();
  }
}

// Rooted views: one per vertex, view id = vertex index.
void BuildRootedViews(const Csr& csr, int root, Views* views) {
  const int n = csr.n;
  views->vertex.resize(n);
  views->parent.assign(n, -1);
  views->up_weight.assign(n, 0.0);
  views->up_edge.assign(n, -1);
  std::vector<int>& queue = views->scratch;
  queue.clear();
  queue.push_back(root);
  for (size_t head = 0; head < queue.size(); ++head) {
    const int v = queue[head];
    for (int s = csr.offset[v]; s < csr.offset[v + 1]; ++s) {
      const int c = csr.neighbor[s];
      if (c == views->parent[v]) continue;
      views->parent[c] = v;
      views->up_weight[c] = csr.weight[s];
      views->up_edge[c] = csr.edge[s];
      queue.push_back(c);
    }
  }
  views->child_begin.assign(n + 1, 0);
  views->children.clear();
  for (int v = 0; v < n; ++v) {
    views->vertex[v] = v;
    views->child_begin[v] = static_cast<int>(views->children.size());
    for (int s = csr.offset[v]; s < csr.offset[v + 1]; ++s) {
      if (csr.neighbor[s] != views->parent[v]) {
        views->children.push_back(csr.neighbor[s]);
      }
    }
  }
  views->child_begin[n] = static_cast<int>(views->children.size());
  views->order.assign(queue.rbegin(), queue.rend());
  views->root_views.assign(1, root);
}

// Unrooted views: view v < n is vertex v as a root; view n + s is the
// neighbour csr.neighbor[s] hanging from csr.owner[s].
void BuildUnrootedViews(const Csr& csr, Views* views) {
  const int n = csr.n;
  const int slots = static_cast<int>(csr.neighbor.size());
  const int count = n + slots;
  views->vertex.resize(count);
  views->parent.resize(count);
  views->up_weight.resize(count);
  views->up_edge.resize(count);
  views->child_begin.resize(count + 1);
  views->children.clear();
  for (int v = 0; v < n; ++v) {
    views->vertex[v] = v;
    views->parent[v] = -1;
    views->up_weight[v] = 0.0;
    views->up_edge[v] = -1;
    views->child_begin[v] = static_cast<int>(views->children.size());
    for (int s = csr.offset[v]; s < csr.offset[v + 1]; ++s) {
      views->children.push_back(n + s);
    }
  }
  for (int s = 0; s < slots; ++s) {
    const int view = n + s;
    const int c = csr.neighbor[s];
    const int v = csr.owner[s];
    views->vertex[view] = c;
    views->parent[view] = v;
    views->up_weight[view] = csr.weight[s];
    views->up_edge[view] = csr.edge[s];
    views->child_begin[view] = static_cast<int>(views->children.size());
    for (int t = csr.offset[c]; t < csr.offset[c + 1]; ++t) {
      if (csr.neighbor[t] != v) views->children.push_back(n + t);
    }
  }
  views->child_begin[count] = static_cast<int>(views->children.size());
  // Subtree sizes from a rooting at vertex 0, then a counting sort of the
  // directed views by size; root views last.
  std::vector<int>& scratch = views->scratch;
  scratch.assign(3 * n, 0);
  int* queue = scratch.data();
  int* parent = scratch.data() + n;
  int* size = scratch.data() + 2 * n;
  int tail = 0;
  queue[tail++] = 0;
  parent[0] = -1;
  for (int head = 0; head < tail; ++head) {
    const int v = queue[head];
    for (int s = csr.offset[v]; s < csr.offset[v + 1]; ++s) {
      if (csr.neighbor[s] == parent[v]) continue;
      parent[csr.neighbor[s]] = v;
      queue[tail++] = csr.neighbor[s];
    }
  }
  for (int i = n - 1; i >= 0; --i) {
    const int v = queue[i];
    size[v] += 1;
    if (parent[v] >= 0) size[parent[v]] += size[v];
  }
  std::vector<int> bucket(n + 1, 0);
  auto view_size = [&](int s) {
    const int c = csr.neighbor[s];
    const int v = csr.owner[s];
    return parent[c] == v ? size[c] : n - size[v];
  };
  for (int s = 0; s < slots; ++s) ++bucket[view_size(s)];
  for (int k = 1; k <= n; ++k) bucket[k] += bucket[k - 1];
  views->order.resize(count);
  for (int s = slots - 1; s >= 0; --s) {
    views->order[--bucket[view_size(s)]] = n + s;
  }
  for (int v = 0; v < n; ++v) views->order[slots + v] = v;
  views->root_views.resize(n);
  std::iota(views->root_views.begin(), views->root_views.end(), 0);
}

void ComputeLeaves(Views* views) {
  views->leaves.assign(views->NumViews(), 0);
  for (int v : views->order) {
    const int begin = views->child_begin[v];
    const int end = views->child_begin[v + 1];
    if (begin == end) {
      views->leaves[v] = 1;
    } else {
      int total = 0;
      for (int k = begin; k < end; ++k) total += views->leaves[views->children[k]];
      views->leaves[v] = total;
    }
  }
}

// The squared cost of a chain whose pattern side has kept length `a` with
// deletable middle edges `pattern_mids` (ascending) and whose data side has
// length `b` with `data_mids` (ascending); see point 3 of the file comment.
double SquaredChainCost(double a, const double* pattern_mids, int num_pattern,
                        double b, const double* data_mids, int num_data,
                        int* best_side, int* best_k) {
  const double d = a - b;
  double best = d * d;
  *best_side = 0;
  *best_k = 0;
  double sum = 0;
  double squares = 0;
  for (int k = 0; k < num_pattern; ++k) {
    sum += pattern_mids[k];
    squares += pattern_mids[k] * pattern_mids[k];
    const double e = d - sum;
    const double cost = e * e + squares;
    if (cost < best) {
      best = cost;
      *best_side = 0;
      *best_k = k + 1;
    }
  }
  sum = 0;
  squares = 0;
  for (int k = 0; k < num_data; ++k) {
    sum += data_mids[k];
    squares += data_mids[k] * data_mids[k];
    const double e = d + sum;
    const double cost = e * e + squares;
    if (cost < best) {
      best = cost;
      *best_side = 1;
      *best_k = k + 1;
    }
  }
  return best;
}

}  // namespace

std::string ToString(AlignmentMode mode) {
  switch (mode) {
    case AlignmentMode::kRooted:
      return "rooted";
    case AlignmentMode::kRootedUnrooted:
      return "rooted-unrooted";
    case AlignmentMode::kUnrootedRooted:
      return "unrooted-rooted";
    case AlignmentMode::kUnrooted:
      return "unrooted";
  }
  return "unknown";
}

std::string ToString(CostFunction cost) {
  return cost == CostFunction::kAbs ? "abs" : "squared";
}

bool ParseAlignmentMode(const std::string& name, AlignmentMode* mode) {
  for (AlignmentMode candidate : AllAlignmentModes()) {
    if (ToString(candidate) == name) {
      *mode = candidate;
      return true;
    }
  }
  return false;
}

bool ParseCostFunction(const std::string& name, CostFunction* cost) {
  if (name == "abs") {
    *cost = CostFunction::kAbs;
    return true;
  }
  if (name == "squared") {
    *cost = CostFunction::kSquared;
    return true;
  }
  return false;
}

const std::vector<AlignmentMode>& AllAlignmentModes() {
  static const std::vector<AlignmentMode> modes = {
      AlignmentMode::kRooted, AlignmentMode::kRootedUnrooted,
      AlignmentMode::kUnrootedRooted, AlignmentMode::kUnrooted};
  return modes;
}

bool PatternIsRooted(AlignmentMode mode) {
  return mode == AlignmentMode::kRooted ||
         mode == AlignmentMode::kRootedUnrooted;
}

bool DataIsRooted(AlignmentMode mode) {
  return mode == AlignmentMode::kRooted ||
         mode == AlignmentMode::kUnrootedRooted;
}

bool AlignmentOptions::Check(std::string* why) const {
  if (max_pattern_states < 1) {
    if (why != nullptr) *why = "max_pattern_states must be at least 1";
    return false;
  }
  if (max_tree_vertices < 1) {
    if (why != nullptr) *why = "max_tree_vertices must be at least 1";
    return false;
  }
  if (!(max_alignment_work >= 1)) {
    if (why != nullptr) *why = "max_alignment_work must be at least 1";
    return false;
  }
  return true;
}

double TotalDeletionCost(const WeightedTree& pattern, CostFunction cost) {
  double total = 0;
  for (const TreeEdge& edge : pattern.Edges()) {
    total += EdgeCost(cost, edge.weight, 0.0);
  }
  return total;
}

// ---------------------------------------------------------------------------

struct Aligner::Impl {
  AlignmentOptions options;
  WeightedTree pattern;

  // ----- Pattern side, prepared once.
  Csr pcsr;
  Views pviews;
  // Views that can start a chain (non-root views) get a dense index.
  std::vector<int> chain_index;  // per pattern view, -1 for root views
  std::vector<int> chain_view;   // per chain index, the view
  int num_chains = 0;
  std::vector<double> delete_subtree;  // per view: sum g(w,0) below the vertex
  std::vector<double> delete_branch;   // per view: the above plus its up edge

  // One end of a pattern chain starting at a chain view.
  struct PatternEnd {
    int end_chain = 0;   // chain index of the view the chain ends in
    double length = 0;   // kept length with every middle edge kept
    double side = 0;     // cost of deleting the branches off the path
    int mids_begin = 0;  // middle-edge weights, ascending, in pattern_mids
    int mids_count = 0;
    std::vector<int> path_edges;   // input edges along the path, top down
    std::vector<int> side_edges;   // input edges deleted off the path
    std::vector<int> mid_edges;    // path edges that may be deleted
  };
  std::vector<int> pend_begin;  // per chain index, into pends
  std::vector<PatternEnd> pends;
  std::vector<double> pattern_mids;

  // Family of chain sets (the O_U and their subsets), sorted by size; set 0
  // is the empty set.
  std::vector<std::vector<int>> family;  // chain indices, ascending
  std::vector<int> family_size;
  std::vector<int> count_upto;  // number of sets of size <= k
  int max_set_size = 0;
  std::vector<int> single;      // per chain index, the family index of {c}
  std::vector<int> split_begin;  // per set
  std::vector<int> split_sub;
  std::vector<int> split_rest;

  struct Shape {
    int set = 0;       // family index of O_U
    double cost = 0;   // deletions inside U
  };
  std::vector<std::vector<Shape>> shapes_nonroot;  // per chain index
  std::vector<std::vector<Shape>> shapes_root;     // per pattern view (root views)
  // The vertex indices of U, parallel to the two lists above (constraints
  // only; kept apart so that the unconstrained loops stay compact).
  std::vector<std::vector<std::vector<int>>> shape_vertices_nonroot;
  std::vector<std::vector<std::vector<int>>> shape_vertices_root;
  std::vector<int> pattern_root_views;

  // ----- Data side, per call (kept between calls to avoid allocation).
  const WeightedTree* data = nullptr;
  Csr dcsr;
  Views dviews;
  std::vector<std::pair<int, int>> id_index;
  // Chain ends of each non-root data view.
  std::vector<int> dend_begin;  // per data view
  std::vector<int> dend_count;
  std::vector<int> dend_view;
  std::vector<double> dend_length;
  std::vector<int> dend_mids_begin;  // squared only
  std::vector<int> dend_mids_count;
  std::vector<double> data_mids;
  // Tables.
  std::vector<int> fu;        // per data view: sets [0, fu) may be finite
  std::vector<double> table;  // M: per data view, `family` entries
  std::vector<double> fnr;    // F at non-root pattern views: per data view x chains
  std::vector<double> chain;  // chain cost: per data view x chains
  std::vector<double> froot;  // per data view (root views) x pattern root views
  std::vector<double> acc;
  std::vector<double> child_cost;
  // Constraints of the current call: per data vertex index, a row of
  // `forbidden_rows` (one flag per pattern vertex index) or -1.
  bool constrained = false;
  std::vector<int> forbidden_row;
  std::vector<char> forbidden_rows;

  int NumSets() const { return static_cast<int>(family.size()); }

  void PreparePattern();
  void PrepareData(const WeightedTree& tree, const std::string& source);
  // The work Run and the data chain ends will take for dviews, counted
  // before they are built; CheckWork throws past options.max_alignment_work.
  double DataWork() const;
  void CheckWork(const std::string& source, double work) const;
  int IndexOfData(int id) const;
  void SetConstraints(const AlignmentConstraints& constraints,
                      const std::string& source);
  // True when the shape (of a root view or of a chain index, as `root`
  // says) may be matched with the data blob topped by `data_vertex`.
  bool ShapeAllowed(bool root, int owner, int shape, int data_vertex) const;
  // The least shape.cost + row[shape.set] over the allowed shapes, and the
  // shape's position in `*which` (-1 when none).
  double BestShape(bool root, int owner, const double* row, int limit,
                   int data_vertex, int* which) const;
  double Run();
  Alignment Infeasible() const;
  void ChildCost(int child, int limit, double* out) const;
  void Convolve(const double* in, const double* cost, int limit,
                double* out) const;
  double ChainCost(const PatternEnd& pe, int data_end, int* side, int* k) const;

  // Certificate reconstruction.
  struct Builder;
  Alignment Reconstruct(int pattern_root_view, int data_root_view,
                        double distance);
};

void Aligner::Impl::PreparePattern() {
  const CostFunction cost = options.cost;
  std::vector<std::pair<int, int>> ids;
  BuildCsr(pattern, "pattern", &pcsr, &ids);
  const bool rooted = PatternIsRooted(options.mode);
  if (rooted) {
    if (!pattern.Root()) {
      throw std::invalid_argument(
          "pattern: mode " + ToString(options.mode) +
          " needs a root in the pattern tree, and it has none");
    }
    BuildRootedViews(pcsr, pattern.IndexOf(*pattern.Root()), &pviews);
  } else {
    BuildUnrootedViews(pcsr, &pviews);
  }
  ComputeLeaves(&pviews);
  const int num_views = pviews.NumViews();
  chain_index.assign(num_views, -1);
  chain_view.clear();
  for (int v = 0; v < num_views; ++v) {
    if (!pviews.IsRoot(v)) {
      chain_index[v] = static_cast<int>(chain_view.size());
      chain_view.push_back(v);
    }
  }
  num_chains = static_cast<int>(chain_view.size());
  pattern_root_views = pviews.root_views;

  // Deletion costs of whole subtrees, charged per original edge.
  delete_subtree.assign(num_views, 0.0);
  delete_branch.assign(num_views, 0.0);
  for (int v : pviews.order) {
    double total = 0;
    for (int k = pviews.child_begin[v]; k < pviews.child_begin[v + 1]; ++k) {
      total += delete_branch[pviews.children[k]];
    }
    delete_subtree[v] = total;
    delete_branch[v] = total + (pviews.IsRoot(v)
                                    ? 0.0
                                    : EdgeCost(cost, pviews.up_weight[v], 0.0));
  }
  // Input edges below a view (for the certificate).
  std::vector<std::vector<int>> edges_below(num_views);
  for (int v : pviews.order) {
    for (int k = pviews.child_begin[v]; k < pviews.child_begin[v + 1]; ++k) {
      const int c = pviews.children[k];
      edges_below[v].push_back(pviews.up_edge[c]);
      edges_below[v].insert(edges_below[v].end(), edges_below[c].begin(),
                            edges_below[c].end());
    }
  }

  // Chain ends, children first.
  std::vector<std::vector<PatternEnd>> ends(num_views);
  for (int v : pviews.order) {
    if (pviews.IsRoot(v)) continue;
    std::vector<PatternEnd>& list = ends[v];
    PatternEnd self;
    self.end_chain = chain_index[v];
    self.length = pviews.up_weight[v];
    self.path_edges = {pviews.up_edge[v]};
    list.push_back(self);
    const int begin = pviews.child_begin[v];
    const int end = pviews.child_begin[v + 1];
    for (int k = begin; k < end; ++k) {
      const int c = pviews.children[k];
      double others = 0;
      std::vector<int> other_edges;
      for (int k2 = begin; k2 < end; ++k2) {
        if (k2 == k) continue;
        const int c2 = pviews.children[k2];
        others += delete_branch[c2];
        other_edges.push_back(pviews.up_edge[c2]);
        other_edges.insert(other_edges.end(), edges_below[c2].begin(),
                           edges_below[c2].end());
      }
      for (const PatternEnd& below : ends[c]) {
        PatternEnd e = below;
        e.length += pviews.up_weight[v];
        e.side += others;
        e.path_edges.insert(e.path_edges.begin(), pviews.up_edge[v]);
        e.side_edges.insert(e.side_edges.end(), other_edges.begin(),
                            other_edges.end());
        // The first edge of the chain below becomes a middle edge, unless
        // it is also that chain's last edge.
        if (below.end_chain != chain_index[c]) {
          e.mid_edges.push_back(pviews.up_edge[c]);
        }
        list.push_back(std::move(e));
      }
    }
  }
  pend_begin.assign(num_chains + 1, 0);
  pends.clear();
  pattern_mids.clear();
  for (int c = 0; c < num_chains; ++c) {
    pend_begin[c] = static_cast<int>(pends.size());
    for (PatternEnd e : ends[chain_view[c]]) {
      std::sort(e.mid_edges.begin(), e.mid_edges.end(), [&](int a, int b) {
        return pattern.Edge(a).weight < pattern.Edge(b).weight;
      });
      e.mids_begin = static_cast<int>(pattern_mids.size());
      e.mids_count = static_cast<int>(e.mid_edges.size());
      for (int edge : e.mid_edges) pattern_mids.push_back(pattern.Edge(edge).weight);
      pends.push_back(std::move(e));
    }
  }
  pend_begin[num_chains] = static_cast<int>(pends.size());

  // Blob shapes: every connected U under the view's vertex, described by
  // its outgoing chains O_U and the cost of the edges deleted inside it.
  struct RawShape {
    double cost;
    std::vector<int> out;
    std::vector<int> vertices;  // of U, pattern vertex indices
  };
  std::vector<std::vector<RawShape>> raw(num_views);
  long long work = 0;
  for (int v : pviews.order) {
    std::vector<RawShape> list = {{0.0, {}, {pviews.vertex[v]}}};
    for (int k = pviews.child_begin[v]; k < pviews.child_begin[v + 1]; ++k) {
      const int c = pviews.children[k];
      const double edge_cost = EdgeCost(cost, pviews.up_weight[c], 0.0);
      std::vector<RawShape> next;
      for (const RawShape& shape : list) {
        RawShape keep = shape;
        keep.out.push_back(chain_index[c]);
        next.push_back(std::move(keep));
        for (const RawShape& below : raw[c]) {
          RawShape merged = shape;
          merged.cost += edge_cost + below.cost;
          merged.out.insert(merged.out.end(), below.out.begin(), below.out.end());
          merged.vertices.insert(merged.vertices.end(), below.vertices.begin(),
                                 below.vertices.end());
          next.push_back(std::move(merged));
        }
        work += 1 + static_cast<long long>(raw[c].size());
        if (work > options.max_pattern_states) {
          throw std::invalid_argument(
              "pattern: too large for the exact alignment (more than " +
              std::to_string(options.max_pattern_states) +
              " blob shapes); use a smaller pattern");
        }
      }
      list = std::move(next);
    }
    for (RawShape& shape : list) std::sort(shape.out.begin(), shape.out.end());
    raw[v] = std::move(list);
  }

  // The family: all subsets of all O_U that can occur.
  std::map<std::vector<int>, int> index;
  auto add_subsets = [&](const std::vector<int>& set) {
    const int size = static_cast<int>(set.size());
    if (size > 20) {
      throw std::invalid_argument(
          "pattern: a vertex with more than 20 outgoing chains is not "
          "supported");
    }
    for (unsigned mask = 0; mask < (1u << size); ++mask) {
      std::vector<int> subset;
      for (int i = 0; i < size; ++i) {
        if (mask & (1u << i)) subset.push_back(set[i]);
      }
      index.emplace(std::move(subset), 0);
      if (static_cast<long long>(index.size()) > options.max_pattern_states) {
        throw std::invalid_argument(
            "pattern: too large for the exact alignment (more than " +
            std::to_string(options.max_pattern_states) + " chain sets)");
      }
    }
  };
  for (int v = 0; v < num_views; ++v) {
    for (const RawShape& shape : raw[v]) {
      if (index.count(shape.out) == 0) add_subsets(shape.out);
    }
  }
  family.clear();
  for (const auto& [set, unused] : index) family.push_back(set);
  std::stable_sort(family.begin(), family.end(),
                   [](const std::vector<int>& a, const std::vector<int>& b) {
                     return a.size() < b.size();
                   });
  for (int s = 0; s < NumSets(); ++s) index[family[s]] = s;
  family_size.resize(NumSets());
  max_set_size = 0;
  for (int s = 0; s < NumSets(); ++s) {
    family_size[s] = static_cast<int>(family[s].size());
    max_set_size = std::max(max_set_size, family_size[s]);
  }
  count_upto.assign(max_set_size + 1, 0);
  for (int s = 0; s < NumSets(); ++s) ++count_upto[family_size[s]];
  for (int k = 1; k <= max_set_size; ++k) count_upto[k] += count_upto[k - 1];
  single.assign(num_chains, -1);
  for (int c = 0; c < num_chains; ++c) {
    auto it = index.find({c});
    if (it != index.end()) single[c] = it->second;
  }
  split_begin.assign(NumSets() + 1, 0);
  split_sub.clear();
  split_rest.clear();
  long long splits = 0;
  for (int s = 0; s < NumSets(); ++s) {
    split_begin[s] = static_cast<int>(split_sub.size());
    const std::vector<int>& set = family[s];
    const int size = family_size[s];
    splits += 1ll << size;
    if (splits > options.max_pattern_states) {
      throw std::invalid_argument(
          "pattern: too large for the exact alignment (more than " +
          std::to_string(options.max_pattern_states) + " set splits)");
    }
    for (unsigned mask = 1; mask < (1u << size); ++mask) {
      std::vector<int> sub;
      std::vector<int> rest;
      for (int i = 0; i < size; ++i) {
        (mask & (1u << i) ? sub : rest).push_back(set[i]);
      }
      split_sub.push_back(index.at(sub));
      split_rest.push_back(index.at(rest));
    }
  }
  split_begin[NumSets()] = static_cast<int>(split_sub.size());

  shapes_nonroot.assign(num_chains, {});
  shapes_root.assign(num_views, {});
  shape_vertices_nonroot.assign(num_chains, {});
  shape_vertices_root.assign(num_views, {});
  for (int v = 0; v < num_views; ++v) {
    for (const RawShape& shape : raw[v]) {
      const Shape compact{index.at(shape.out), shape.cost};
      if (pviews.IsRoot(v)) {
        shapes_root[v].push_back(compact);
        shape_vertices_root[v].push_back(shape.vertices);
      } else if (shape.out.size() != 1) {
        shapes_nonroot[chain_index[v]].push_back(compact);
        shape_vertices_nonroot[chain_index[v]].push_back(shape.vertices);
      }
    }
  }
}

void Aligner::Impl::PrepareData(const WeightedTree& tree,
                                const std::string& source) {
  data = &tree;
  if (tree.NumVertices() > options.max_tree_vertices) {
    throw std::invalid_argument(
        source + ": " + std::to_string(tree.NumVertices()) +
        " vertices, more than the " + std::to_string(options.max_tree_vertices) +
        " a tree may have (max_tree_vertices; --max-tree-vertices raises it)");
  }
  BuildCsr(tree, source, &dcsr, &id_index);
  if (DataIsRooted(options.mode)) {
    if (!tree.Root()) {
      throw std::invalid_argument(source + ": mode " + ToString(options.mode) +
                                  " needs a root in the data tree, and it has "
                                  "none");
    }
    auto it = std::lower_bound(id_index.begin(), id_index.end(),
                               std::make_pair(*tree.Root(), -1));
    BuildRootedViews(dcsr, it->second, &dviews);
  } else {
    // The unrooted views hold sum deg(c) (deg(c) - 1) child links (n^2 for
    // a star): count them before building them.
    double links = static_cast<double>(dcsr.neighbor.size());
    for (int c = 0; c < dcsr.n; ++c) {
      const double degree = dcsr.offset[c + 1] - dcsr.offset[c];
      links += degree * (degree - 1);
    }
    CheckWork(source, links * (static_cast<double>(NumSets()) +
                               static_cast<double>(split_sub.size()) + num_chains));
    BuildUnrootedViews(dcsr, &dviews);
  }
  ComputeLeaves(&dviews);
  const int num_views = dviews.NumViews();
  const bool squared = options.cost == CostFunction::kSquared;
  CheckWork(source, DataWork());
  // Chain ends of every non-root view: the view itself and the ends of its
  // children's chains, extended by the view's up edge.
  dend_begin.assign(num_views, 0);
  dend_view.clear();
  dend_length.clear();
  dend_mids_begin.clear();
  dend_mids_count.clear();
  data_mids.clear();
  // Ends are laid out in processing order: view v's block starts at
  // dend_begin[v] and holds dend_count[v] entries.
  dend_count.assign(num_views, 0);
  for (int v : dviews.order) {
    if (dviews.IsRoot(v)) continue;
    const int start = static_cast<int>(dend_view.size());
    dend_begin[v] = start;
    const double up = dviews.up_weight[v];
    dend_view.push_back(v);
    dend_length.push_back(up);
    if (squared) {
      dend_mids_begin.push_back(static_cast<int>(data_mids.size()));
      dend_mids_count.push_back(0);
    }
    for (int k = dviews.child_begin[v]; k < dviews.child_begin[v + 1]; ++k) {
      const int c = dviews.children[k];
      const int cb = dend_begin[c];
      const int ce = cb + dend_count[c];
      for (int e = cb; e < ce; ++e) {
        dend_view.push_back(dend_view[e]);
        dend_length.push_back(dend_length[e] + up);
        if (squared) {
          const int mb = dend_mids_begin[e];
          const int mc = dend_mids_count[e];
          const int nb = static_cast<int>(data_mids.size());
          for (int i = 0; i < mc; ++i) data_mids.push_back(data_mids[mb + i]);
          int count = mc;
          if (dend_view[e] != c) {
            // Edge (v, c) becomes a middle edge; keep the list ascending.
            const double w = dviews.up_weight[c];
            data_mids.push_back(w);
            for (int i = nb + mc; i > nb && data_mids[i - 1] > w; --i) {
              std::swap(data_mids[i], data_mids[i - 1]);
            }
            ++count;
          }
          dend_mids_begin.push_back(nb);
          dend_mids_count.push_back(count);
        }
      }
    }
    dend_count[v] = static_cast<int>(dend_view.size()) - start;
  }
}

double Aligner::Impl::DataWork() const {
  // Per non-root view: its number of chain ends (itself and its children's
  // ends, extended) and, for the squared cost, their middle edges in total.
  // Doubles: a chain of n vertices has about n^2 ends and n^3 middle edges.
  const int num_views = dviews.NumViews();
  std::vector<double> ends(num_views, 0.0);
  std::vector<double> mids(num_views, 0.0);
  double total_ends = 0;
  double total_mids = 0;
  double total_children = 0;
  for (int v : dviews.order) {
    const int begin = dviews.child_begin[v];
    const int end = dviews.child_begin[v + 1];
    total_children += end - begin;
    if (dviews.IsRoot(v)) continue;
    double e = 1;
    double m = 0;
    for (int k = begin; k < end; ++k) {
      const int c = dviews.children[k];
      e += ends[c];
      m += mids[c] + ends[c] - 1;  // every end but c itself gains (v, c)
    }
    ends[v] = e;
    mids[v] = m;
    total_ends += e;
    total_mids += m;
  }
  const double pattern_ends = static_cast<double>(pends.size());
  double pattern_mid_count = 0;
  for (const PatternEnd& pe : pends) pattern_mid_count += pe.mids_count;
  // Weights, in steps of the table loops (about 1.3e9 a second), measured
  // with the body model on chains and stars of 500 to 5,000 vertices: a data
  // chain end costs about 150 to build, an end pair 3, a middle edge (kept,
  // copied, then scanned per pattern end with the squared cost) 13.
  double work = 150 * total_ends + 3 * pattern_ends * total_ends;
  if (options.cost == CostFunction::kSquared) {
    work += 13 * (total_mids + pattern_ends * total_mids +
                  pattern_mid_count * total_ends);
  }
  // ChildCost, Convolve and the shape minima at each child.
  double shapes = 0;
  for (const auto& list : shapes_nonroot) shapes += static_cast<double>(list.size());
  work += total_children * (static_cast<double>(NumSets()) +
                            static_cast<double>(split_sub.size()) + num_chains) +
          static_cast<double>(num_views) * (shapes + num_chains);
  return work;
}

void Aligner::Impl::CheckWork(const std::string& source, double work) const {
  if (work <= options.max_alignment_work) return;
  char text[64];
  std::snprintf(text, sizeof(text), "%.2g steps, more than the %.2g allowed",
                work, options.max_alignment_work);
  throw std::invalid_argument(
      source + ": aligning the pattern (" + std::to_string(pattern.NumVertices()) +
      " vertices) into this tree (" + std::to_string(data->NumVertices()) +
      " vertices) would take about " + text +
      " (max_alignment_work; --max-alignment-work raises it)");
}

int Aligner::Impl::IndexOfData(int id) const {
  auto it = std::lower_bound(id_index.begin(), id_index.end(),
                             std::make_pair(id, -1));
  return it->second;
}

void Aligner::Impl::SetConstraints(const AlignmentConstraints& constraints,
                                   const std::string& source) {
  constrained = !constraints.Empty();
  if (!constrained) return;
  const int np = pcsr.n;
  std::vector<int> unknown_pattern, unknown_data;
  auto note = [](std::vector<int>* list, int id) {
    if (std::find(list->begin(), list->end(), id) == list->end()) {
      list->push_back(id);
    }
  };
  forbidden_row.assign(dcsr.n, -1);
  forbidden_rows.clear();
  int rows = 0;
  for (const std::array<int, 2>& pair : constraints.forbidden) {
    const int p = pattern.IndexOf(pair[0]);
    auto it = std::lower_bound(id_index.begin(), id_index.end(),
                               std::make_pair(pair[1], -1));
    const int d = (it != id_index.end() && it->first == pair[1]) ? it->second : -1;
    if (p < 0) note(&unknown_pattern, pair[0]);
    if (d < 0) note(&unknown_data, pair[1]);
    if (p < 0 || d < 0) continue;
    if (forbidden_row[d] < 0) {
      forbidden_row[d] = rows++;
      forbidden_rows.resize(static_cast<size_t>(rows) * np, 0);
    }
    forbidden_rows[static_cast<size_t>(forbidden_row[d]) * np + p] = 1;
  }
  if (unknown_pattern.empty() && unknown_data.empty()) return;
  auto join = [](const std::vector<int>& ids) {
    std::string text;
    for (int id : ids) text += (text.empty() ? "" : ", ") + std::to_string(id);
    return text;
  };
  std::string why = "alignment constraints: forbidden pairs name";
  if (!unknown_pattern.empty()) {
    why += " pattern vertex id(s) " + join(unknown_pattern) +
           " that are not in the pattern";
  }
  if (!unknown_data.empty()) {
    if (!unknown_pattern.empty()) why += ", and";
    why += " data vertex id(s) " + join(unknown_data) + " that are not in " +
           source;
  }
  throw std::invalid_argument(why);
}

bool Aligner::Impl::ShapeAllowed(bool root, int owner, int shape,
                                 int data_vertex) const {
  if (!constrained || forbidden_row[data_vertex] < 0) return true;
  const char* row =
      forbidden_rows.data() +
      static_cast<size_t>(forbidden_row[data_vertex]) * pcsr.n;
  const std::vector<int>& vertices =
      root ? shape_vertices_root[owner][shape]
           : shape_vertices_nonroot[owner][shape];
  for (int u : vertices) {
    if (row[u]) return false;
  }
  return true;
}

double Aligner::Impl::BestShape(bool root, int owner, const double* row,
                                int limit, int data_vertex, int* which) const {
  const std::vector<Shape>& shapes =
      root ? shapes_root[owner] : shapes_nonroot[owner];
  double best = kInf;
  *which = -1;
  const int count = static_cast<int>(shapes.size());
  for (int i = 0; i < count; ++i) {
    const Shape& shape = shapes[i];
    if (shape.set >= limit) continue;
    const double value = shape.cost + row[shape.set];
    if (value < best && ShapeAllowed(root, owner, i, data_vertex)) {
      best = value;
      *which = i;
    }
  }
  return best;
}

void Aligner::Impl::ChildCost(int child, int limit, double* out) const {
  // Cost of the data child `child` (a view) receiving each chain set:
  // nothing (cut away, free), one chain that starts on its up edge, or its
  // up edge deleted and the set matched further down.
  const int sets = NumSets();
  const double del = EdgeCost(options.cost, 0.0, dviews.up_weight[child]);
  const double* below = table.data() + static_cast<size_t>(child) * sets;
  const int child_limit = fu[child];
  out[0] = 0.0;
  const int finite = std::min(limit, child_limit);
  for (int s = 1; s < finite; ++s) out[s] = del + below[s];
  for (int s = std::max(1, finite); s < limit; ++s) out[s] = kInf;
  const double* chains = chain.data() + static_cast<size_t>(child) * num_chains;
  for (int c = 0; c < num_chains; ++c) {
    const int s = single[c];
    if (s >= 0 && s < limit) out[s] = std::min(out[s], chains[c]);
  }
}

void Aligner::Impl::Convolve(const double* in, const double* cost, int limit,
                             double* out) const {
  out[0] = in[0] + cost[0];
  for (int s = 1; s < limit; ++s) {
    double best = in[s];
    for (int k = split_begin[s]; k < split_begin[s + 1]; ++k) {
      const double candidate = in[split_rest[k]] + cost[split_sub[k]];
      if (candidate < best) best = candidate;
    }
    out[s] = best;
  }
}

double Aligner::Impl::ChainCost(const PatternEnd& pe, int data_end, int* side,
                                int* k) const {
  *side = 0;
  *k = 0;
  if (options.cost == CostFunction::kAbs) {
    return std::fabs(pe.length - dend_length[data_end]);
  }
  return SquaredChainCost(pe.length, pattern_mids.data() + pe.mids_begin,
                          pe.mids_count, dend_length[data_end],
                          data_mids.data() + dend_mids_begin[data_end],
                          dend_mids_count[data_end], side, k);
}

double Aligner::Impl::Run() {
  const int num_views = dviews.NumViews();
  const int sets = NumSets();
  const int num_roots = static_cast<int>(pattern_root_views.size());
  table.resize(static_cast<size_t>(num_views) * sets);
  fnr.resize(static_cast<size_t>(num_views) * num_chains);
  chain.resize(static_cast<size_t>(num_views) * num_chains);
  froot.resize(static_cast<size_t>(num_views) * num_roots);
  acc.resize(sets);
  child_cost.resize(sets);
  fu.assign(num_views, 1);
  const bool abs_cost = options.cost == CostFunction::kAbs;
  double best = kInf;

  for (int v : dviews.order) {
    // M: the data blob topped by v receiving each chain set.
    double* row = table.data() + static_cast<size_t>(v) * sets;
    const int begin = dviews.child_begin[v];
    const int end = dviews.child_begin[v + 1];
    int limit = 1;
    row[0] = 0.0;
    if (begin != end) {
      limit = count_upto[std::min(dviews.leaves[v], max_set_size)];
      for (int k = begin; k < end; ++k) {
        const int c = dviews.children[k];
        if (k == begin) {
          ChildCost(c, limit, row);
        } else {
          ChildCost(c, limit, child_cost.data());
          std::copy(row, row + limit, acc.data());
          Convolve(acc.data(), child_cost.data(), limit, row);
        }
      }
    }
    fu[v] = limit;

    const int x = dviews.vertex[v];
    const bool filter = constrained && forbidden_row[x] >= 0;
    if (dviews.IsRoot(v)) {
      double* out = froot.data() + static_cast<size_t>(v) * num_roots;
      for (int r = 0; r < num_roots; ++r) {
        double value = kInf;
        if (filter) {
          int which;
          value = BestShape(true, pattern_root_views[r], row, limit, x, &which);
        } else {
          for (const Shape& shape : shapes_root[pattern_root_views[r]]) {
            if (shape.set < limit) value = std::min(value, shape.cost + row[shape.set]);
          }
        }
        out[r] = value;
        best = std::min(best, value);
      }
      continue;
    }

    // F: a non-root pattern blob matched with the data blob at v.
    double* f = fnr.data() + static_cast<size_t>(v) * num_chains;
    for (int c = 0; c < num_chains; ++c) {
      double value = kInf;
      if (filter) {
        int which;
        value = BestShape(false, c, row, limit, x, &which);
      } else {
        for (const Shape& shape : shapes_nonroot[c]) {
          if (shape.set < limit) value = std::min(value, shape.cost + row[shape.set]);
        }
      }
      f[c] = value;
    }

    // Chains that start on v's up edge, for every pattern chain start.
    double* ch = chain.data() + static_cast<size_t>(v) * num_chains;
    const int eb = dend_begin[v];
    const int ee = eb + dend_count[v];
    for (int c = 0; c < num_chains; ++c) {
      double value = kInf;
      for (int p = pend_begin[c]; p < pend_begin[c + 1]; ++p) {
        const PatternEnd& pe = pends[p];
        for (int e = eb; e < ee; ++e) {
          const double blob =
              fnr[static_cast<size_t>(dend_view[e]) * num_chains + pe.end_chain];
          if (blob == kInf) continue;
          double link;
          if (abs_cost) {
            link = std::fabs(pe.length - dend_length[e]);
          } else {
            int side, k;
            link = ChainCost(pe, e, &side, &k);
          }
          const double candidate = link + pe.side + blob;
          if (candidate < value) value = candidate;
        }
      }
      ch[c] = value;
    }
  }
  return best;
}

// ---------------------------------------------------------------------------
// Certificate.

struct Aligner::Impl::Builder {
  const Impl& impl;
  const WeightedTree& data;
  Alignment* out;
  std::vector<char> kept;

  EdgeIds PatternEdge(int e) const {
    return {impl.pattern.Edge(e).u, impl.pattern.Edge(e).v};
  }
  EdgeIds DataEdge(int e) const { return {data.Edge(e).u, data.Edge(e).v}; }
  int DataId(int vertex) const { return data.Vertex(vertex).id; }

  // Pattern blob of `view` with outgoing chains `set`: deleted edges and the
  // vertex map.
  void PatternBlob(int view, int set, int data_vertex) {
    const std::vector<int>& outgoing = impl.family[set];
    std::vector<int> stack = {view};
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      out->vertex_map[impl.pattern.Vertex(impl.pviews.vertex[v]).id] =
          DataId(data_vertex);
      for (int k = impl.pviews.child_begin[v]; k < impl.pviews.child_begin[v + 1];
           ++k) {
        const int c = impl.pviews.children[k];
        if (std::binary_search(outgoing.begin(), outgoing.end(),
                               impl.chain_index[c])) {
          continue;
        }
        out->deleted_pattern_edges.push_back(PatternEdge(impl.pviews.up_edge[c]));
        stack.push_back(c);
      }
    }
  }

  void BlobPair(int pattern_view, int data_view) {
    const int limit = impl.fu[data_view];
    const double* row =
        impl.table.data() + static_cast<size_t>(data_view) * impl.NumSets();
    const bool root = impl.pviews.IsRoot(pattern_view);
    const int owner = root ? pattern_view : impl.chain_index[pattern_view];
    int which;
    impl.BestShape(root, owner, row, limit, impl.dviews.vertex[data_view], &which);
    if (which < 0) throw std::logic_error("alignment: no blob to rebuild");
    const int best_set = (root ? impl.shapes_root[owner]
                               : impl.shapes_nonroot[owner])[which].set;
    PatternBlob(pattern_view, best_set, impl.dviews.vertex[data_view]);
    DataBlob(data_view, best_set);
  }

  void DataBlob(int view, int set) {
    kept[impl.dviews.vertex[view]] = 1;
    if (set == 0) return;
    const int limit = impl.fu[view];
    const int begin = impl.dviews.child_begin[view];
    const int end = impl.dviews.child_begin[view + 1];
    const int count = end - begin;
    // Redo the convolution, keeping every step.
    std::vector<std::vector<double>> steps(count + 1, std::vector<double>(limit, kInf));
    std::vector<std::vector<double>> costs(count, std::vector<double>(limit));
    steps[0][0] = 0.0;
    for (int t = 0; t < count; ++t) {
      impl.ChildCost(impl.dviews.children[begin + t], limit, costs[t].data());
      if (t == 0) {
        steps[1] = costs[0];
      } else {
        impl.Convolve(steps[t].data(), costs[t].data(), limit, steps[t + 1].data());
      }
    }
    int current = set;
    for (int t = count - 1; t >= 0; --t) {
      // Which subset did child t take?
      int sub = 0;
      int rest = current;
      double best = steps[t][current];
      for (int k = impl.split_begin[current]; k < impl.split_begin[current + 1];
           ++k) {
        const double value =
            steps[t][impl.split_rest[k]] + costs[t][impl.split_sub[k]];
        if (value < best) {
          best = value;
          sub = impl.split_sub[k];
          rest = impl.split_rest[k];
        }
      }
      if (sub != 0) Child(impl.dviews.children[begin + t], sub);
      current = rest;
    }
  }

  // The data child `child` receives the chain set `sub`: either one chain
  // starts on its up edge, or the edge is deleted and the set goes deeper.
  void Child(int child, int sub) {
    const int sets = impl.NumSets();
    const double del = EdgeCost(impl.options.cost, 0.0, impl.dviews.up_weight[child]);
    const double via_delete =
        sub < impl.fu[child]
            ? del + impl.table[static_cast<size_t>(child) * sets + sub]
            : kInf;
    if (impl.family_size[sub] == 1) {
      const int c = impl.family[sub][0];
      const double via_chain =
          impl.chain[static_cast<size_t>(child) * impl.num_chains + c];
      if (via_chain <= via_delete) {
        Chain(c, child);
        return;
      }
    }
    out->deleted_data_edges.push_back(DataEdge(impl.dviews.up_edge[child]));
    DataBlob(child, sub);
  }

  // The data path from the parent of `start_view` down to the vertex of
  // `end_view`, as input edge indices top down.
  std::vector<int> DataPath(int start_view, int end_view) const {
    const Csr& csr = impl.dcsr;
    const int top = impl.dviews.parent[start_view];
    const int bottom = impl.dviews.vertex[end_view];
    // Walk up from the bottom vertex towards `top`, never through `top`'s
    // other side: a BFS from `top` restricted to the start view's side.
    std::vector<int> parent(csr.n, -2), parent_edge(csr.n, -1);
    std::vector<int> queue = {impl.dviews.vertex[start_view]};
    parent[top] = -1;
    parent[queue[0]] = top;
    parent_edge[queue[0]] = impl.dviews.up_edge[start_view];
    for (size_t head = 0; head < queue.size(); ++head) {
      const int v = queue[head];
      for (int s = csr.offset[v]; s < csr.offset[v + 1]; ++s) {
        const int c = csr.neighbor[s];
        if (parent[c] != -2) continue;
        parent[c] = v;
        parent_edge[c] = csr.edge[s];
        queue.push_back(c);
      }
    }
    std::vector<int> path;
    for (int v = bottom; v != top; v = parent[v]) path.push_back(parent_edge[v]);
    std::reverse(path.begin(), path.end());
    return path;
  }

  void Chain(int chain_start, int data_view) {
    // Find the best pair of ends again.
    const int eb = impl.dend_begin[data_view];
    const int ee = eb + impl.dend_count[data_view];
    double best = kInf;
    int best_p = -1, best_e = -1, best_side = 0, best_k = 0;
    for (int p = impl.pend_begin[chain_start]; p < impl.pend_begin[chain_start + 1];
         ++p) {
      const PatternEnd& pe = impl.pends[p];
      for (int e = eb; e < ee; ++e) {
        const double blob = impl.fnr[static_cast<size_t>(impl.dend_view[e]) *
                                         impl.num_chains +
                                     pe.end_chain];
        if (blob == kInf) continue;
        int side, k;
        const double candidate = impl.ChainCost(pe, e, &side, &k) + pe.side + blob;
        if (candidate < best) {
          best = candidate;
          best_p = p;
          best_e = e;
          best_side = side;
          best_k = k;
        }
      }
    }
    if (best_p < 0) throw std::logic_error("alignment: no chain to rebuild");
    const PatternEnd& pe = impl.pends[best_p];
    const int end_view = impl.dend_view[best_e];
    AlignmentMatch match;
    // Pattern side: middle edges deleted (the k smallest) or kept.
    std::vector<int> deleted_p, deleted_d;
    if (best_side == 0) {
      deleted_p.assign(pe.mid_edges.begin(), pe.mid_edges.begin() + best_k);
    }
    double a = 0;
    for (int e : pe.path_edges) {
      if (std::find(deleted_p.begin(), deleted_p.end(), e) != deleted_p.end()) {
        out->deleted_pattern_edges.push_back(PatternEdge(e));
      } else {
        match.pattern_edges.push_back(PatternEdge(e));
        a += impl.pattern.Edge(e).weight;
      }
    }
    for (int e : pe.side_edges) out->deleted_pattern_edges.push_back(PatternEdge(e));
    // Data side.
    const std::vector<int> path = DataPath(data_view, end_view);
    if (best_side == 1 && best_k > 0) {
      std::vector<int> mids(path.begin() + 1, path.end() - 1);
      std::stable_sort(mids.begin(), mids.end(), [&](int x, int y) {
        return data.Edge(x).weight < data.Edge(y).weight;
      });
      deleted_d.assign(mids.begin(), mids.begin() + best_k);
    }
    double b = 0;
    for (int e : path) {
      const int u = impl.IndexOfData(data.Edge(e).u);
      const int v = impl.IndexOfData(data.Edge(e).v);
      kept[u] = kept[v] = 1;
      if (std::find(deleted_d.begin(), deleted_d.end(), e) != deleted_d.end()) {
        out->deleted_data_edges.push_back(DataEdge(e));
      } else {
        match.data_edges.push_back(DataEdge(e));
        b += data.Edge(e).weight;
      }
    }
    match.cost = EdgeCost(impl.options.cost, a, b);
    out->matches.push_back(std::move(match));
    BlobPair(impl.chain_view[pe.end_chain], end_view);
  }
};

Alignment Aligner::Impl::Reconstruct(int pattern_root_view, int data_root_view,
                                     double distance) {
  Alignment result;
  result.mode = options.mode;
  result.cost = options.cost;
  result.distance = distance;
  result.pattern_root = pattern.Vertex(pviews.vertex[pattern_root_view]).id;
  result.data_root = data->Vertex(dviews.vertex[data_root_view]).id;
  Builder builder{*this, *data, &result, std::vector<char>(dcsr.n, 0)};
  builder.BlobPair(pattern_root_view, data_root_view);
  for (int v = 0; v < dcsr.n; ++v) {
    if (builder.kept[v]) result.kept_data_vertices.push_back(data->Vertex(v).id);
  }
  std::sort(result.kept_data_vertices.begin(), result.kept_data_vertices.end());
  return result;
}

// ---------------------------------------------------------------------------

Aligner::Aligner(const WeightedTree& pattern, const AlignmentOptions& options)
    : impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("alignment options: " + why);
  if (pattern.NumVertices() > options.max_tree_vertices) {
    throw std::invalid_argument(
        "pattern: " + std::to_string(pattern.NumVertices()) +
        " vertices, more than the " + std::to_string(options.max_tree_vertices) +
        " a tree may have (max_tree_vertices; --max-tree-vertices raises it)");
  }
  impl_->options = options;
  impl_->pattern = pattern;
  impl_->PreparePattern();
}

Aligner::~Aligner() = default;
Aligner::Aligner(Aligner&&) noexcept = default;
Aligner& Aligner::operator=(Aligner&&) noexcept = default;

const AlignmentOptions& Aligner::Options() const { return impl_->options; }

Alignment Aligner::Impl::Infeasible() const {
  Alignment result;
  result.mode = options.mode;
  result.cost = options.cost;
  result.distance = kInf;
  result.pattern_root = pattern.Root() && PatternIsRooted(options.mode)
                            ? *pattern.Root()
                            : pattern.Vertex(0).id;
  result.data_root = data->Root() && DataIsRooted(options.mode)
                         ? *data->Root()
                         : data->Vertex(0).id;
  return result;
}

double Aligner::Distance(const WeightedTree& data, const std::string& data_source) {
  return Distance(data, AlignmentConstraints(), data_source);
}

Alignment Aligner::Align(const WeightedTree& data, const std::string& data_source) {
  return Align(data, AlignmentConstraints(), data_source);
}

double Aligner::Distance(const WeightedTree& data,
                         const AlignmentConstraints& constraints,
                         const std::string& data_source) {
  impl_->PrepareData(data, data_source);
  impl_->SetConstraints(constraints, data_source);
  return impl_->Run();
}

Alignment Aligner::Align(const WeightedTree& data,
                         const AlignmentConstraints& constraints,
                         const std::string& data_source) {
  Impl& impl = *impl_;
  impl.PrepareData(data, data_source);
  impl.SetConstraints(constraints, data_source);
  const double distance = impl.Run();
  if (distance == kInf) return impl.Infeasible();
  // The root pair that gave the distance (first in order).
  const int num_roots = static_cast<int>(impl.pattern_root_views.size());
  for (int dr : impl.dviews.root_views) {
    for (int r = 0; r < num_roots; ++r) {
      if (impl.froot[static_cast<size_t>(dr) * num_roots + r] == distance) {
        return impl.Reconstruct(impl.pattern_root_views[r], dr, distance);
      }
    }
  }
  throw std::logic_error("alignment: no root pair reaches the distance");
}

Alignment AlignTrees(const WeightedTree& pattern, const WeightedTree& data,
                     const AlignmentOptions& options) {
  return Aligner(pattern, options).Align(data);
}

}  // namespace poseinit

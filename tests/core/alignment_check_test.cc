// Copyright poseinit authors.
//
// Certificates written by hand from the spec's definition (each comment
// works out the kernels and the cost), corrupted copies of them, and the
// certificates that the dynamic programming produces on random pairs.
#include "poseinit/core/alignment_check.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "poseinit/core/alignment.h"
#include "poseinit/core/json_io.h"

namespace poseinit {
namespace {

// --- Fixtures ----------------------------------------------------------------

/// A 7-vertex body: torso 1 (the root) with head 0, hands 2 and 3 and
/// pelvis 4; pelvis with feet 5 and 6.
WeightedTree BodyPattern() {
  WeightedTree tree;
  const char* labels[] = {"head",   "torso",     "left_hand", "right_hand",
                          "pelvis", "left_foot", "right_foot"};
  for (int id = 0; id < 7; ++id) tree.AddVertex(id, labels[id]);
  tree.AddEdge(1, 0, 0.2);
  tree.AddEdge(1, 2, 0.5);
  tree.AddEdge(1, 3, 0.5);
  tree.AddEdge(1, 4, 0.3);
  tree.AddEdge(4, 5, 0.8);
  tree.AddEdge(4, 6, 0.8);
  tree.SetRoot(1);
  return tree;
}

/// A skeleton of the same body: neck 10 (the root), head 11, elbow 12 on the
/// left arm (a subdivided edge), left hand 13, right hand 14, pelvis 15,
/// feet 16 and 17, a spur 18 at the pelvis, and 19 beyond the left hand.
WeightedTree BodyData() {
  WeightedTree tree;
  for (int id = 10; id < 20; ++id) tree.AddVertex(id);
  tree.AddEdge(10, 11, 0.25);
  tree.AddEdge(10, 12, 0.2);
  tree.AddEdge(12, 13, 0.3);
  tree.AddEdge(10, 14, 0.45);
  tree.AddEdge(10, 15, 0.3);
  tree.AddEdge(15, 16, 0.75);
  tree.AddEdge(15, 17, 0.8);
  tree.AddEdge(15, 18, 0.1);
  tree.AddEdge(13, 19, 0.05);
  tree.SetRoot(10);
  return tree;
}

AlignmentMatch Match(std::vector<EdgeIds> pattern_edges,
                     std::vector<EdgeIds> data_edges, double cost) {
  return {std::move(pattern_edges), std::move(data_edges), cost};
}

/// Cut 18 and 19 away, delete nothing. S' merges elbow 12 (one child), so
/// the left arm's two data edges form one kernel edge (0.5 vs 0.5).
/// Cost: head |0.2-0.25| + right hand |0.5-0.45| + left foot |0.8-0.75|.
Alignment SubdividedEdgeCertificate() {
  Alignment a;
  a.mode = AlignmentMode::kRootedUnrooted;
  a.cost = CostFunction::kAbs;
  a.distance = 0.15;
  a.pattern_root = 1;
  a.data_root = 10;
  a.kept_data_vertices = {10, 11, 12, 13, 14, 15, 16, 17};
  a.matches = {Match({{1, 0}}, {{10, 11}}, 0.05),
               Match({{1, 2}}, {{10, 12}, {12, 13}}, 0.0),
               Match({{1, 3}}, {{10, 14}}, 0.05),
               Match({{1, 4}}, {{10, 15}}, 0.0),
               Match({{4, 5}}, {{15, 16}}, 0.05),
               Match({{4, 6}}, {{15, 17}}, 0.0)};
  a.vertex_map = {{0, 11}, {1, 10}, {2, 13}, {3, 14},
                  {4, 15}, {5, 16}, {6, 17}};
  return a;
}

/// As above, but the spur 18 is kept and its edge deleted (g(0, 0.1)); the
/// pelvis blob {15, 18} may be named by either vertex.
Alignment DeletedDataEdgeCertificate() {
  Alignment a = SubdividedEdgeCertificate();
  a.distance = 0.25;
  a.kept_data_vertices = {10, 11, 12, 13, 14, 15, 16, 17, 18};
  a.deleted_data_edges = {{18, 15}};
  a.vertex_map[4] = 18;
  return a;
}

/// The head's edge deleted (g(0.2, 0)) and the data head cut away; head 0 is
/// contracted into the torso and maps where the torso maps. Edge ids are
/// given in both orders.
Alignment DeletedPatternEdgeCertificate() {
  Alignment a;
  a.mode = AlignmentMode::kRootedUnrooted;
  a.cost = CostFunction::kAbs;
  a.distance = 0.3;  // 0.2 + 0.05 + 0.05
  a.pattern_root = 1;
  a.data_root = 10;
  a.kept_data_vertices = {10, 12, 13, 14, 15, 16, 17};
  a.deleted_pattern_edges = {{0, 1}};
  a.matches = {
      Match({{2, 1}}, {{13, 12}, {12, 10}}, 0.0),
      Match({{1, 3}}, {{14, 10}}, 0.05), Match({{1, 4}}, {{10, 15}}, 0.0),
      Match({{4, 5}}, {{15, 16}}, 0.05), Match({{6, 4}}, {{15, 17}}, 0.0)};
  a.vertex_map = {{0, 10}, {1, 10}, {2, 13}, {3, 14},
                  {4, 15}, {5, 16}, {6, 17}};
  return a;
}

/// The right leg (4, 6) deleted (g(0.8, 0)): the blob {4, 6} then has one
/// child and is merged, so (1, 4) and (4, 5) form one kernel edge of weight
/// 1.1, and neither 4 nor 6 has a key. In the data, the right foot and the
/// spur are cut so that 15 is merged too: (10, 15) + (15, 16) = 1.05.
/// Cost: 0.05 (head) + 0 + 0.05 (right hand) + 0.05 (leg) + 0.8.
Alignment MergedPatternVertexCertificate() {
  Alignment a;
  a.mode = AlignmentMode::kRootedUnrooted;
  a.cost = CostFunction::kAbs;
  a.distance = 0.95;
  a.pattern_root = 1;
  a.data_root = 10;
  a.kept_data_vertices = {10, 11, 12, 13, 14, 15, 16};
  a.deleted_pattern_edges = {{4, 6}};
  a.matches = {Match({{1, 0}}, {{10, 11}}, 0.05),
               Match({{1, 2}}, {{10, 12}, {12, 13}}, 0.0),
               Match({{1, 3}}, {{10, 14}}, 0.05),
               // Listed bottom to top: the checker compares sets.
               Match({{5, 4}, {4, 1}}, {{16, 15}, {15, 10}}, 0.05)};
  a.vertex_map = {{0, 11}, {1, 10}, {2, 13}, {3, 14}, {5, 16}};
  return a;
}

/// Squared cost, both legs deleted: deletions are charged per original edge,
/// 0.8^2 + 0.8^2 = 1.28 (not (0.8 + 0.8)^2 = 2.56). Matches: head
/// (0.2-0.25)^2 = 0.0025, right hand (0.5-0.45)^2 = 0.0025.
Alignment SquaredDeletionCertificate() {
  Alignment a;
  a.mode = AlignmentMode::kRootedUnrooted;
  a.cost = CostFunction::kSquared;
  a.distance = 1.285;
  a.pattern_root = 1;
  a.data_root = 10;
  a.kept_data_vertices = {10, 11, 12, 13, 14, 15};
  a.deleted_pattern_edges = {{4, 5}, {4, 6}};
  a.matches = {Match({{1, 0}}, {{10, 11}}, 0.0025),
               Match({{1, 2}}, {{10, 12}, {12, 13}}, 0.0),
               Match({{1, 3}}, {{10, 14}}, 0.0025),
               Match({{1, 4}}, {{10, 15}}, 0.0)};
  a.vertex_map = {{0, 11}, {1, 10}, {2, 13}, {3, 14},
                  {4, 15}, {5, 15}, {6, 15}};
  return a;
}

/// Everything deleted and S a single leaf, in the unrooted mode where any
/// pair of roots may be reported. Cost: the total pattern deletion, 3.1.
Alignment EverythingDeletedCertificate() {
  Alignment a;
  a.mode = AlignmentMode::kUnrooted;
  a.cost = CostFunction::kAbs;
  a.distance = 3.1;
  a.pattern_root = 4;
  a.data_root = 19;
  a.kept_data_vertices = {19};
  a.deleted_pattern_edges = {{1, 0}, {1, 2}, {1, 3}, {1, 4}, {4, 5}, {4, 6}};
  for (int id = 0; id < 7; ++id) a.vertex_map[id] = 19;
  return a;
}

/// Unrooted mode, rooted at pelvis 4 and at 15 after deleting (4, 6): the
/// root blob {4, 6} has two children, 5 and 1, and is not merged because it
/// is the root, so (4, 1) and (4, 5) are separate kernel edges. In the data,
/// 15 keeps two children (16 and 10). Cost: 0.05 + 0.05 + 0.05 + 0.8.
Alignment DegreeTwoRootCertificate() {
  Alignment a;
  a.mode = AlignmentMode::kUnrooted;
  a.cost = CostFunction::kAbs;
  a.distance = 0.95;
  a.pattern_root = 4;
  a.data_root = 15;
  a.kept_data_vertices = {10, 11, 12, 13, 14, 15, 16};
  a.deleted_pattern_edges = {{4, 6}};
  a.matches = {Match({{4, 5}}, {{15, 16}}, 0.05),
               Match({{4, 1}}, {{15, 10}}, 0.0),
               Match({{1, 0}}, {{10, 11}}, 0.05),
               Match({{1, 2}}, {{10, 12}, {12, 13}}, 0.0),
               Match({{1, 3}}, {{10, 14}}, 0.05)};
  a.vertex_map = {{0, 11}, {1, 10}, {2, 13}, {3, 14},
                  {4, 15}, {5, 16}, {6, 15}};
  return a;
}

/// All the valid hand-written certificates, by name.
std::vector<std::pair<std::string, Alignment>> HandCertificates() {
  return {{"subdivided edge", SubdividedEdgeCertificate()},
          {"deleted data edge", DeletedDataEdgeCertificate()},
          {"deleted pattern edge", DeletedPatternEdgeCertificate()},
          {"merged pattern vertex", MergedPatternVertexCertificate()},
          {"squared deletion", SquaredDeletionCertificate()},
          {"everything deleted", EverythingDeletedCertificate()},
          {"degree-two root", DegreeTwoRootCertificate()}};
}

// --- Assertions
// ----------------------------------------------------------------

::testing::AssertionResult Accepted(const WeightedTree& pattern,
                                    const WeightedTree& data,
                                    const Alignment& alignment) {
  std::string why;
  if (CheckAlignment(pattern, data, alignment, &why)) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "rejected: " << why << "\n"
                                       << AlignmentToJson(alignment, -1);
}

/// Rejected, with `part` in the reason (any reason when `part` is empty).
::testing::AssertionResult Rejected(const WeightedTree& pattern,
                                    const WeightedTree& data,
                                    const Alignment& alignment,
                                    const std::string& part) {
  std::string why;
  if (CheckAlignment(pattern, data, alignment, &why)) {
    return ::testing::AssertionFailure() << "accepted";
  }
  if (why.empty()) return ::testing::AssertionFailure() << "no reason given";
  if (why.find(part) == std::string::npos) {
    return ::testing::AssertionFailure()
           << "reason \"" << why << "\" lacks \"" << part << "\"";
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult Rejected(const Alignment& alignment,
                                    const std::string& part) {
  return Rejected(BodyPattern(), BodyData(), alignment, part);
}

// --- Generic corruptions -----------------------------------------------------

int MaxId(const WeightedTree& tree) {
  int max_id = std::numeric_limits<int>::min();
  for (const TreeVertex& v : tree.Vertices()) max_id = std::max(max_id, v.id);
  return max_id;
}

/// The data vertex ids joined to `id` by deleted data edges (its blob).
std::set<int> DataBlob(const Alignment& a, int id) {
  std::set<int> blob = {id};
  for (bool grew = true; grew;) {
    grew = false;
    for (const EdgeIds& e : a.deleted_data_edges) {
      const bool in0 = blob.count(e[0]) > 0;
      const bool in1 = blob.count(e[1]) > 0;
      if (in0 != in1) {
        blob.insert(in0 ? e[1] : e[0]);
        grew = true;
      }
    }
  }
  return blob;
}

/// Every way of corrupting a valid certificate (of any shape) that applies
/// to this one; each result must be rejected. Built from the certificate and
/// the trees only, without knowing the kernels.
std::vector<std::pair<std::string, Alignment>> Corruptions(
    const WeightedTree& pattern, const WeightedTree& data, const Alignment& a) {
  std::vector<std::pair<std::string, Alignment>> out;
  auto add = [&](const std::string& name,
                 std::function<void(Alignment&)> edit) {
    Alignment corrupted = a;
    edit(corrupted);
    out.emplace_back(name, std::move(corrupted));
  };
  const std::set<int> kept(a.kept_data_vertices.begin(),
                           a.kept_data_vertices.end());
  // Far beyond the checker's tolerance (1e-9 relative).
  const double shift = 1e-3 * std::max(1.0, a.distance);

  add("wrong distance (higher)", [&](Alignment& c) { c.distance += shift; });
  add("wrong distance (lower)", [&](Alignment& c) { c.distance -= shift; });
  if (!a.matches.empty()) {
    add("wrong match cost",
        [&](Alignment& c) { c.matches.back().cost += shift; });
    add("missing match", [&](Alignment& c) { c.matches.pop_back(); });
    add("extra match (a repeat)",
        [&](Alignment& c) { c.matches.push_back(c.matches.front()); });
  }
  if (!pattern.Edges().empty()) {
    const EdgeIds first = {pattern.Edge(0).u, pattern.Edge(0).v};
    const EdgeIds other_data = data.NumEdges() > 0
                                   ? EdgeIds{data.Edge(0).u, data.Edge(0).v}
                                   : EdgeIds{a.data_root, a.data_root};
    add("extra match (of a pattern edge already used or deleted)",
        [&](Alignment& c) {
          c.matches.push_back(Match({first}, {other_data}, 0));
        });
  }
  // Wrong grouping: take the last edge off a group of two or more, and put
  // it in another match or in a match of its own.
  for (size_t i = 0; i < a.matches.size(); ++i) {
    for (const bool pattern_side : {true, false}) {
      const auto& edges =
          pattern_side ? a.matches[i].pattern_edges : a.matches[i].data_edges;
      if (edges.size() < 2) continue;
      add("wrong grouping (moved)", [&](Alignment& c) {
        auto& from =
            pattern_side ? c.matches[i].pattern_edges : c.matches[i].data_edges;
        const EdgeIds moved = from.back();
        from.pop_back();
        if (c.matches.size() > 1) {
          const size_t j = (i + 1) % c.matches.size();
          (pattern_side ? c.matches[j].pattern_edges : c.matches[j].data_edges)
              .push_back(moved);
        } else {
          AlignmentMatch split = c.matches[i];
          (pattern_side ? split.pattern_edges : split.data_edges) = {moved};
          c.matches.push_back(split);
        }
      });
      add("wrong grouping (dropped)", [&](Alignment& c) {
        (pattern_side ? c.matches[i].pattern_edges : c.matches[i].data_edges)
            .pop_back();
      });
    }
  }
  // Disconnected S: add a vertex that touches no kept vertex, or remove a
  // kept vertex (not the root) with two kept neighbours.
  for (const TreeVertex& v : data.Vertices()) {
    if (kept.count(v.id)) continue;
    bool touches = false;
    for (const TreeEdge& e : data.Edges()) {
      touches |=
          (e.u == v.id && kept.count(e.v)) || (e.v == v.id && kept.count(e.u));
    }
    if (!touches) {
      add("disconnected kept set (far vertex added)",
          [&](Alignment& c) { c.kept_data_vertices.push_back(v.id); });
      break;
    }
  }
  for (const int id : a.kept_data_vertices) {
    int kept_neighbours = 0;
    for (const TreeEdge& e : data.Edges()) {
      kept_neighbours +=
          (e.u == id && kept.count(e.v)) || (e.v == id && kept.count(e.u));
    }
    if (id != a.data_root && kept_neighbours >= 2) {
      add("disconnected kept set (middle vertex removed)", [id](Alignment& c) {
        auto& k = c.kept_data_vertices;
        k.erase(std::remove(k.begin(), k.end(), id), k.end());
      });
      break;
    }
  }
  add("kept set without data_root", [&](Alignment& c) {
    auto& k = c.kept_data_vertices;
    k.erase(std::remove(k.begin(), k.end(), a.data_root), k.end());
  });
  add("kept vertex listed twice",
      [&](Alignment& c) { c.kept_data_vertices.push_back(a.data_root); });
  add("kept vertex that does not exist",
      [&](Alignment& c) { c.kept_data_vertices.push_back(MaxId(data) + 1); });
  for (const TreeEdge& e : data.Edges()) {
    if (kept.count(e.u) != kept.count(e.v)) {
      add("deleted data edge outside S", [e](Alignment& c) {
        c.deleted_data_edges.push_back({e.u, e.v});
      });
      break;
    }
  }
  if (!a.deleted_data_edges.empty()) {
    add("deleted data edge listed twice (reversed)", [&](Alignment& c) {
      const EdgeIds e = c.deleted_data_edges.front();
      c.deleted_data_edges.push_back({e[1], e[0]});
    });
  }
  if (!a.deleted_pattern_edges.empty()) {
    add("deleted pattern edge also matched", [&](Alignment& c) {
      if (c.matches.empty()) {
        c.matches.push_back(Match({c.deleted_pattern_edges.front()}, {}, 0));
      } else {
        c.matches.front().pattern_edges.push_back(
            c.deleted_pattern_edges.front());
      }
    });
  }
  const int no_pattern_id = MaxId(pattern) + 1;
  const int no_data_id = MaxId(data) + 1;
  add("non-existent deleted pattern edge", [&](Alignment& c) {
    c.deleted_pattern_edges.push_back({no_pattern_id, no_pattern_id + 1});
  });
  add("non-existent deleted data edge", [&](Alignment& c) {
    c.deleted_data_edges.push_back({a.data_root, no_data_id});
  });
  if (!a.matches.empty()) {
    add("non-existent matched pattern edge", [&](Alignment& c) {
      c.matches.front().pattern_edges.front() = {no_pattern_id, a.pattern_root};
    });
    add("non-existent matched data edge", [&](Alignment& c) {
      c.matches.front().data_edges.front() = {no_data_id, no_data_id + 1};
    });
  }
  // The vertex map. A key whose value lies outside data_root's blob belongs
  // to a vertex of P' other than the root's.
  const std::set<int> root_blob = DataBlob(a, a.data_root);
  const int root_image = a.vertex_map.count(a.pattern_root)
                             ? a.vertex_map.at(a.pattern_root)
                             : a.data_root;
  for (const auto& [key, value] : a.vertex_map) {
    if (root_blob.count(value)) continue;
    add("vertex map not a bijection",
        [&, key = key](Alignment& c) { c.vertex_map[key] = root_image; });
    // Swap the images of the root's vertex and of this one: a bijection
    // still, but the root is no longer sent to the root.
    const std::set<int> other_blob = DataBlob(a, value);
    add("root not sent to root", [&, value = value, other_blob](Alignment& c) {
      for (auto& entry : c.vertex_map) {
        if (root_blob.count(entry.second)) {
          entry.second = value;
        } else if (other_blob.count(entry.second)) {
          entry.second = a.data_root;
        }
      }
    });
    break;
  }
  for (const TreeVertex& v : pattern.Vertices()) {
    if (a.vertex_map.count(v.id) == 0) {
      add("merged-away vertex given a key",
          [&, id = v.id](Alignment& c) { c.vertex_map[id] = root_image; });
      break;
    }
  }
  add("missing vertex_map key",
      [&](Alignment& c) { c.vertex_map.erase(a.pattern_root); });
  add("vertex_map key that is not a pattern vertex",
      [&](Alignment& c) { c.vertex_map[no_pattern_id] = root_image; });
  add("vertex_map value that is not kept",
      [&](Alignment& c) { c.vertex_map[a.pattern_root] = no_data_id; });
  add("pattern_root that does not exist",
      [&](Alignment& c) { c.pattern_root = no_pattern_id; });
  return out;
}

/// Corruptions of the roots against the rooted modes; they need other trees
/// (or another mode), so they come as (pattern, data, alignment).
struct RootCorruption {
  std::string name;
  WeightedTree pattern;
  WeightedTree data;
  Alignment alignment;
};

std::vector<RootCorruption> RootCorruptions(const WeightedTree& pattern,
                                            const WeightedTree& data,
                                            const Alignment& a) {
  std::vector<RootCorruption> out;
  const int other_pattern =
      pattern.Vertex(0).id == a.pattern_root && pattern.NumVertices() > 1
          ? pattern.Vertex(1).id
          : pattern.Vertex(0).id;
  const int other_data =
      data.Vertex(0).id == a.data_root && data.NumVertices() > 1
          ? data.Vertex(1).id
          : data.Vertex(0).id;
  if (PatternIsRooted(a.mode)) {
    if (other_pattern != a.pattern_root) {
      out.push_back({"pattern rooted elsewhere",
                     WithRoot(pattern, other_pattern), data, a});
    }
    WeightedTree unrooted = pattern;
    unrooted.SetRoot(std::nullopt);
    out.push_back({"pattern without root", unrooted, data, a});
  } else if (!pattern.Root() || *pattern.Root() != a.pattern_root) {
    Alignment rooted = a;
    rooted.mode = DataIsRooted(a.mode) ? AlignmentMode::kRooted
                                       : AlignmentMode::kRootedUnrooted;
    out.push_back(
        {"rooted pattern mode, root not the pattern's", pattern, data, rooted});
  }
  if (DataIsRooted(a.mode)) {
    if (other_data != a.data_root) {
      out.push_back(
          {"data rooted elsewhere", pattern, WithRoot(data, other_data), a});
    }
    WeightedTree unrooted = data;
    unrooted.SetRoot(std::nullopt);
    out.push_back({"data without root", pattern, unrooted, a});
  } else if (!data.Root() || *data.Root() != a.data_root) {
    Alignment rooted = a;
    rooted.mode = PatternIsRooted(a.mode) ? AlignmentMode::kRooted
                                          : AlignmentMode::kUnrootedRooted;
    out.push_back(
        {"rooted data mode, root not the data's", pattern, data, rooted});
  }
  return out;
}

void ExpectAllCorruptionsRejected(const WeightedTree& pattern,
                                  const WeightedTree& data,
                                  const Alignment& a) {
  for (const auto& [name, corrupted] : Corruptions(pattern, data, a)) {
    EXPECT_TRUE(Rejected(pattern, data, corrupted, ""))
        << name << "\n"
        << AlignmentToJson(a, -1);
  }
  for (const RootCorruption& c : RootCorruptions(pattern, data, a)) {
    EXPECT_TRUE(Rejected(c.pattern, c.data, c.alignment, "")) << c.name;
  }
}

// --- Hand-written certificates that pass -------------------------------------

TEST(AlignmentCheckTest, AcceptsHandWrittenCertificates) {
  for (const auto& [name, a] : HandCertificates()) {
    EXPECT_TRUE(Accepted(BodyPattern(), BodyData(), a)) << name;
  }
}

TEST(AlignmentCheckTest, AcceptsWithoutReasonPointerAndLeavesReasonAlone) {
  EXPECT_TRUE(
      CheckAlignment(BodyPattern(), BodyData(), SubdividedEdgeCertificate()));
  EXPECT_FALSE(CheckAlignment(BodyPattern(), BodyData(), Alignment()));
  std::string why = "untouched";
  EXPECT_TRUE(CheckAlignment(BodyPattern(), BodyData(),
                             SubdividedEdgeCertificate(), &why));
  EXPECT_EQ(why, "untouched");
}

TEST(AlignmentCheckTest, AcceptsEveryListingOrder) {
  Alignment a = MergedPatternVertexCertificate();
  std::reverse(a.matches.begin(), a.matches.end());
  std::reverse(a.kept_data_vertices.begin(), a.kept_data_vertices.end());
  for (AlignmentMatch& m : a.matches) {
    std::reverse(m.pattern_edges.begin(), m.pattern_edges.end());
    std::reverse(m.data_edges.begin(), m.data_edges.end());
    for (EdgeIds& e : m.data_edges) std::swap(e[0], e[1]);
  }
  EXPECT_TRUE(Accepted(BodyPattern(), BodyData(), a));
}

TEST(AlignmentCheckTest, RootedModeAcceptsTheTreesOwnRoots) {
  Alignment a = SubdividedEdgeCertificate();
  a.mode = AlignmentMode::kRooted;
  EXPECT_TRUE(Accepted(BodyPattern(), BodyData(), a));
  a.mode = AlignmentMode::kUnrootedRooted;
  EXPECT_TRUE(Accepted(BodyPattern(), BodyData(), a));
  // The unrooted modes do not need roots in the files.
  WeightedTree pattern = BodyPattern();
  WeightedTree data = BodyData();
  pattern.SetRoot(std::nullopt);
  data.SetRoot(std::nullopt);
  a.mode = AlignmentMode::kUnrooted;
  EXPECT_TRUE(Accepted(pattern, data, a));
}

TEST(AlignmentCheckTest, UnrootedModeAcceptsOtherRoots) {
  // The subdivided-edge alignment read at roots (4, 15): no vertex changes
  // its number of children in a way that changes a group, so the same
  // matches hold.
  Alignment a = SubdividedEdgeCertificate();
  a.mode = AlignmentMode::kUnrooted;
  a.pattern_root = 4;
  a.data_root = 15;
  EXPECT_TRUE(Accepted(BodyPattern(), BodyData(), a));
}

TEST(AlignmentCheckTest, ToleranceScalesWithDistanceAndDeletionCost) {
  // The body pattern costs 3.1 to delete, so the tolerance is 3.1e-9 even
  // where the distance is 0.15.
  Alignment a = SubdividedEdgeCertificate();
  a.distance = 0.15 + 2e-9;
  EXPECT_TRUE(Accepted(BodyPattern(), BodyData(), a));
  a.distance = 0.15 + 5e-9;
  EXPECT_TRUE(Rejected(a, "differs from the recomputed cost"));
  a = EverythingDeletedCertificate();
  a.distance = 3.1 - 2e-9;
  EXPECT_TRUE(Accepted(BodyPattern(), BodyData(), a));
  a.distance = 3.1 - 5e-9;
  EXPECT_TRUE(Rejected(a, "differs from the recomputed cost"));

  // A point pattern costs nothing to delete: the tolerance is 1e-9 for a
  // small distance, and 1e-9 * distance for a large one.
  WeightedTree point;
  point.AddVertex(0);
  WeightedTree stick;
  stick.AddVertex(1);
  stick.AddVertex(2);
  stick.AddEdge(1, 2, 0.25);
  Alignment b;
  b.mode = AlignmentMode::kUnrooted;
  b.pattern_root = 0;
  b.data_root = 1;
  b.kept_data_vertices = {1, 2};
  b.deleted_data_edges = {{1, 2}};
  b.vertex_map = {{0, 2}};
  b.distance = 0.25 + 5e-10;
  EXPECT_TRUE(Accepted(point, stick, b));
  b.distance = 0.25 + 2e-9;
  EXPECT_TRUE(Rejected(point, stick, b, "distance 0.250000002 differs"));
  WeightedTree long_stick;
  long_stick.AddVertex(1);
  long_stick.AddVertex(2);
  long_stick.AddEdge(1, 2, 1000.0);
  b.distance = 1000.0 + 5e-7;
  EXPECT_TRUE(Accepted(point, long_stick, b));
  b.distance = 1000.0 + 2e-6;
  EXPECT_TRUE(
      Rejected(point, long_stick, b, "differs from the recomputed cost"));
}

TEST(AlignmentCheckTest, SingleVertexTrees) {
  WeightedTree point;
  point.AddVertex(3);
  point.SetRoot(3);
  Alignment a;
  a.mode = AlignmentMode::kRooted;
  a.pattern_root = 3;
  a.data_root = 3;
  a.kept_data_vertices = {3};
  a.vertex_map = {{3, 3}};
  EXPECT_TRUE(Accepted(point, point, a));
  // A point pattern in a body: S must be one vertex (the kernel of S' must
  // be a single vertex too), or everything kept deleted.
  a.mode = AlignmentMode::kUnrooted;
  a.data_root = 15;
  a.kept_data_vertices = {15};
  a.vertex_map = {{3, 15}};
  EXPECT_TRUE(Accepted(point, BodyData(), a));
  a.kept_data_vertices = {15, 18};
  a.deleted_data_edges = {{15, 18}};
  a.distance = 0.1;
  EXPECT_TRUE(Accepted(point, BodyData(), a));
  a.deleted_data_edges.clear();
  EXPECT_TRUE(
      Rejected(point, BodyData(), a, "data kernel edge {(15, 18)} is matched"));
}

// --- Hand-written certificates, corrupted ------------------------------------

TEST(AlignmentCheckTest, RejectsWrongDistance) {
  Alignment a = SubdividedEdgeCertificate();
  a.distance = 0.25;
  EXPECT_TRUE(
      Rejected(a, "distance 0.25 differs from the recomputed cost 0.15"));
  // Squared deletions charged as one merged chain: (0.8 + 0.8)^2.
  a = SquaredDeletionCertificate();
  a.distance = 0.005 + 2.56;
  EXPECT_TRUE(Rejected(a, "pattern deletions 1.28"));
  a.distance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(Rejected(a, "distance nan is not finite"));
  a.distance = -std::numeric_limits<double>::infinity();
  EXPECT_TRUE(Rejected(a, "is not finite"));
}

TEST(AlignmentCheckTest, RejectsWrongMatchCost) {
  Alignment a = SubdividedEdgeCertificate();
  a.matches[2].cost = 0.0;
  EXPECT_TRUE(Rejected(a, "match 2 has cost 0, but g(0.5, 0.45) = 0.05"));
  a = SquaredDeletionCertificate();
  a.matches[0].cost = 0.05;  // |a - b| instead of (a - b)^2
  EXPECT_TRUE(Rejected(a, "match 0 has cost 0.05"));
  a = MergedPatternVertexCertificate();
  a.matches[3].cost = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(Rejected(a, "match 3 has cost nan, but g(1.1, 1.05)"));
}

TEST(AlignmentCheckTest, RejectsMissingMatch) {
  Alignment a = SubdividedEdgeCertificate();
  a.matches.erase(a.matches.begin() + 5);
  a.distance = 0.15;
  EXPECT_TRUE(Rejected(a, "pattern kernel edge {(4, 6)} has no match"));
  a = SubdividedEdgeCertificate();
  a.matches.clear();
  EXPECT_TRUE(Rejected(a, "has no match"));
}

TEST(AlignmentCheckTest, RejectsExtraMatch) {
  Alignment a = SubdividedEdgeCertificate();
  a.matches.push_back(a.matches[0]);
  EXPECT_TRUE(
      Rejected(a, "matches 0 and 6 both match pattern kernel edge {(1, 0)}"));
  a = SubdividedEdgeCertificate();
  a.matches[5].data_edges = {{15, 16}};
  EXPECT_TRUE(
      Rejected(a, "matches 4 and 5 both match data kernel edge {(15, 16)}"));
  a = DeletedPatternEdgeCertificate();
  a.matches.push_back(Match({{1, 0}}, {{10, 12}}, 0.0));
  EXPECT_TRUE(
      Rejected(a, "pattern edge (1, 0) of match 5 is also listed as deleted"));
  // A data edge that S' has, matched to nothing: the spur kept, not deleted.
  a = SubdividedEdgeCertificate();
  a.kept_data_vertices.push_back(18);
  EXPECT_TRUE(
      Rejected(a, "data kernel edge {(15, 18)} is matched to no pattern"));
  a = SubdividedEdgeCertificate();
  a.matches.push_back(Match({}, {{15, 17}}, 0.0));
  EXPECT_TRUE(Rejected(a, "match 6 has no pattern edge"));
}

TEST(AlignmentCheckTest, RejectsWrongGrouping) {
  // Edges of two kernel edges in one match.
  Alignment a = SubdividedEdgeCertificate();
  a.matches[1].data_edges = {{10, 12}, {10, 14}};
  a.matches[2].data_edges = {{12, 13}};
  EXPECT_TRUE(Rejected(a,
                       "match 1 groups data edges (10, 12) and (10, 14), which "
                       "lie on different edges of the data kernel"));
  // Part of a kernel edge.
  a = SubdividedEdgeCertificate();
  a.matches[1].data_edges = {{10, 12}};
  EXPECT_TRUE(Rejected(a,
                       "match 1 lists 1 of the data edges of kernel edge "
                       "{(10, 12), (12, 13)}, which has 2"));
  // The merged pattern chain split in two matches.
  a = MergedPatternVertexCertificate();
  a.matches[3].pattern_edges = {{4, 1}};
  a.matches.push_back(Match({{4, 5}}, {{10, 15}}, 0.0));
  EXPECT_TRUE(Rejected(a,
                       "match 3 lists 1 of the pattern edges of kernel edge "
                       "{(1, 4), (4, 5)}, which has 2"));
  // A degree-two root is never merged: (4, 1) and (4, 5) stay apart.
  a = DegreeTwoRootCertificate();
  a.matches.erase(a.matches.begin());
  a.matches[0] = Match({{4, 1}, {4, 5}}, {{15, 10}, {15, 16}}, 0.05);
  EXPECT_TRUE(Rejected(a, "match 0 groups pattern edges (4, 1) and (4, 5)"));
  // An edge listed twice in one group.
  a = SubdividedEdgeCertificate();
  a.matches[1].data_edges = {{10, 12}, {12, 13}, {13, 12}};
  EXPECT_TRUE(Rejected(a, "data edge (13, 12) of match 1 is listed twice"));
}

TEST(AlignmentCheckTest, RejectsDisconnectedKeptSet) {
  Alignment a = SubdividedEdgeCertificate();
  a.kept_data_vertices = {10, 11, 12, 13, 14, 16, 17};  // without pelvis 15
  EXPECT_TRUE(
      Rejected(a, "the kept set is not connected: kept data vertex 16"));
  // Keeping 19 too is connected, but lengthens the arm's kernel edge.
  a = SubdividedEdgeCertificate();
  a.kept_data_vertices.push_back(19);
  EXPECT_TRUE(Rejected(a,
                       "match 1 lists 2 of the data edges of kernel edge "
                       "{(10, 12), (12, 13), (13, 19)}, which has 3"));
  a = SubdividedEdgeCertificate();
  a.kept_data_vertices = {10, 11, 12, 14, 15, 16, 17, 19};  // hand 13 cut
  EXPECT_TRUE(
      Rejected(a, "kept data vertex 19 is not connected to data_root 10"));
}

TEST(AlignmentCheckTest, RejectsKeptSetWithoutDataRoot) {
  Alignment a = EverythingDeletedCertificate();
  a.kept_data_vertices = {13};
  EXPECT_TRUE(Rejected(a, "kept_data_vertices does not hold data_root 19"));
  a.kept_data_vertices.clear();
  EXPECT_TRUE(Rejected(a, "kept_data_vertices does not hold data_root 19"));
}

TEST(AlignmentCheckTest, RejectsDeletedDataEdgeOutsideKeptSet) {
  Alignment a = SubdividedEdgeCertificate();
  a.deleted_data_edges = {{15, 18}};
  a.distance = 0.25;
  EXPECT_TRUE(
      Rejected(a, "deleted data edge (15, 18) is not inside the kept set"));
}

TEST(AlignmentCheckTest, RejectsNonExistentElements) {
  Alignment a = SubdividedEdgeCertificate();
  a.deleted_pattern_edges = {{0, 5}};
  EXPECT_TRUE(
      Rejected(a, "deleted pattern edge (0, 5) is not an edge of the pattern"));
  a = SubdividedEdgeCertificate();
  a.deleted_data_edges = {{10, 99}};
  EXPECT_TRUE(
      Rejected(a, "deleted data edge (10, 99) is not an edge of the data"));
  a = SubdividedEdgeCertificate();
  a.matches[4].data_edges = {{10, 16}};
  EXPECT_TRUE(
      Rejected(a, "data edge (10, 16) of match 4 is not an edge of the data"));
  a = SubdividedEdgeCertificate();
  a.matches[4].data_edges = {{13, 19}};
  EXPECT_TRUE(
      Rejected(a, "data edge (13, 19) of match 4 is not inside the kept set"));
  a = SubdividedEdgeCertificate();
  a.kept_data_vertices.push_back(-5);
  EXPECT_TRUE(Rejected(a, "kept data vertex -5 is not a data vertex"));
  a = SubdividedEdgeCertificate();
  a.pattern_root = 10;
  EXPECT_TRUE(Rejected(a, "pattern_root 10 is not a pattern vertex"));
  a = SubdividedEdgeCertificate();
  a.data_root = 1;
  EXPECT_TRUE(Rejected(a, "data_root 1 is not a data vertex"));
  a = SubdividedEdgeCertificate();
  a.vertex_map[42] = 10;
  EXPECT_TRUE(Rejected(a, "vertex_map key 42 is not a pattern vertex"));
  a = SubdividedEdgeCertificate();
  a.vertex_map[5] = 99;
  EXPECT_TRUE(
      Rejected(a, "vertex_map sends 5 to 99, which is not a data vertex"));
  a = SubdividedEdgeCertificate();
  a.vertex_map[5] = 18;
  EXPECT_TRUE(
      Rejected(a, "vertex_map sends 5 to 18, which is not a kept data vertex"));
}

TEST(AlignmentCheckTest, RejectsDuplicates) {
  Alignment a = DeletedDataEdgeCertificate();
  a.deleted_data_edges.push_back({15, 18});
  EXPECT_TRUE(Rejected(a, "deleted data edge (15, 18) is listed twice"));
  a = DeletedPatternEdgeCertificate();
  a.deleted_pattern_edges.push_back({1, 0});
  EXPECT_TRUE(Rejected(a, "deleted pattern edge (1, 0) is listed twice"));
  a = SubdividedEdgeCertificate();
  a.kept_data_vertices.push_back(12);
  EXPECT_TRUE(Rejected(a, "kept data vertex 12 is listed twice"));
}

TEST(AlignmentCheckTest, RejectsNonBijectiveVertexMap) {
  Alignment a = SubdividedEdgeCertificate();
  a.vertex_map[6] = 16;  // both feet to one foot
  EXPECT_TRUE(Rejected(a, "vertex_map is not a bijection: 5 and 6"));
  // One vertex of P' ({4, 5, 6}) sent to two vertices of S'.
  a = SquaredDeletionCertificate();
  a.vertex_map[5] = 13;
  EXPECT_TRUE(Rejected(a,
                       "vertex_map sends 4 and 5, which are one vertex of P', "
                       "into different vertices of S' (15 and 13)"));
  // A value merged away in S' (elbow 12).
  a = SubdividedEdgeCertificate();
  a.vertex_map[2] = 12;
  EXPECT_TRUE(
      Rejected(a, "vertex_map sends 2 to 12, which is merged away in S'"));
  // A pattern vertex of P' without a key.
  a = SubdividedEdgeCertificate();
  a.vertex_map.erase(3);
  EXPECT_TRUE(
      Rejected(a, "pattern vertex 3 belongs to a vertex of P' but has no"));
  // A contracted vertex must map too.
  a = DeletedPatternEdgeCertificate();
  a.vertex_map.erase(0);
  EXPECT_TRUE(Rejected(a, "pattern vertex 0 belongs to a vertex of P'"));
}

TEST(AlignmentCheckTest, RejectsRootNotSentToRoot) {
  Alignment a = SubdividedEdgeCertificate();
  a.vertex_map[1] = 15;  // torso and pelvis swapped: still a bijection
  a.vertex_map[4] = 10;
  EXPECT_TRUE(Rejected(a,
                       "vertex_map sends pattern_root 1 to 15, which is not in "
                       "the vertex of S' that holds data_root 10"));
}

TEST(AlignmentCheckTest, RejectsEndsNotMatchingTheMatchedEdges) {
  Alignment a = SubdividedEdgeCertificate();
  a.vertex_map[5] = 17;  // feet swapped against the matches
  a.vertex_map[6] = 16;
  EXPECT_TRUE(Rejected(a,
                       "match 4 pairs pattern kernel edge {(4, 5)} with data "
                       "kernel edge {(15, 16)}, but vertex_map"));
}

TEST(AlignmentCheckTest, RejectsMergedAwayVertexWithKey) {
  Alignment a = MergedPatternVertexCertificate();
  a.vertex_map[4] = 15;
  EXPECT_TRUE(Rejected(a,
                       "vertex_map has a key for pattern vertex 4, which is "
                       "merged away in P'"));
  a = MergedPatternVertexCertificate();
  a.vertex_map[6] = 10;
  EXPECT_TRUE(Rejected(a, "pattern vertex 6, which is merged away"));
}

TEST(AlignmentCheckTest, RejectsRootedModeWithOtherRoots) {
  Alignment a = SubdividedEdgeCertificate();
  a.mode = AlignmentMode::kUnrooted;
  a.pattern_root = 4;
  a.data_root = 15;
  ASSERT_TRUE(Accepted(BodyPattern(), BodyData(), a));
  a.mode = AlignmentMode::kRootedUnrooted;
  EXPECT_TRUE(Rejected(a,
                       "pattern_root 4 is not the pattern tree's root 1 "
                       "(mode rooted-unrooted)"));
  a.mode = AlignmentMode::kUnrootedRooted;
  EXPECT_TRUE(Rejected(a,
                       "data_root 15 is not the data tree's root 10 "
                       "(mode unrooted-rooted)"));
  a.mode = AlignmentMode::kRooted;
  EXPECT_TRUE(Rejected(a, "is not the pattern tree's root"));
  // A rooted mode on a tree without a root.
  WeightedTree pattern = BodyPattern();
  pattern.SetRoot(std::nullopt);
  a = SubdividedEdgeCertificate();
  EXPECT_TRUE(Rejected(pattern, BodyData(), a, "the pattern tree has no root"));
  WeightedTree data = BodyData();
  data.SetRoot(std::nullopt);
  a.mode = AlignmentMode::kRooted;
  EXPECT_TRUE(Rejected(BodyPattern(), data, a, "the data tree has no root"));
}

TEST(AlignmentCheckTest, EveryGenericCorruptionOfHandCertificatesIsRejected) {
  for (const auto& [name, a] : HandCertificates()) {
    SCOPED_TRACE(name);
    ExpectAllCorruptionsRejected(BodyPattern(), BodyData(), a);
  }
}

TEST(AlignmentCheckTest, SurvivesGarbage) {
  const WeightedTree pattern = BodyPattern();
  const WeightedTree data = BodyData();
  std::string why;
  EXPECT_FALSE(CheckAlignment(pattern, data, Alignment(), &why));
  EXPECT_FALSE(why.empty());
  Alignment a = SubdividedEdgeCertificate();
  a.mode = static_cast<AlignmentMode>(42);
  EXPECT_TRUE(Rejected(a, "unknown alignment mode 42"));
  a = SubdividedEdgeCertificate();
  a.cost = static_cast<CostFunction>(-1);
  EXPECT_TRUE(Rejected(a, "unknown cost function"));
  a = SubdividedEdgeCertificate();
  a.matches[0].pattern_edges = {{0, 0}};
  EXPECT_TRUE(Rejected(a, "pattern edge (0, 0) of match 0 is not an edge"));
  a.matches[0].pattern_edges.clear();
  a.matches[0].data_edges.clear();
  EXPECT_TRUE(Rejected(a, "match 0 has no pattern edge"));
  a = SubdividedEdgeCertificate();
  a.matches[0].data_edges.clear();
  EXPECT_TRUE(Rejected(a, "match 0 has no data edge"));
  a = SubdividedEdgeCertificate();
  a.vertex_map.clear();
  EXPECT_TRUE(Rejected(a, "has no vertex_map key"));
  a.kept_data_vertices = {std::numeric_limits<int>::min(),
                          std::numeric_limits<int>::max()};
  EXPECT_TRUE(Rejected(a, "is not a data vertex"));

  // Random edits with ids in and out of the trees: the checker returns (no
  // crash, no exception) and gives a reason whenever it refuses.
  std::mt19937 rng(7);
  for (int trial = 0; trial < 2000; ++trial) {
    Alignment b = HandCertificates()[trial % 7].second;
    std::uniform_int_distribution<int> id(-2, 21);
    for (int edits = 1 + trial % 3; edits > 0; --edits) {
      switch (rng() % 7) {
        case 0:
          b.kept_data_vertices.push_back(id(rng));
          break;
        case 1:
          b.deleted_pattern_edges.push_back({id(rng), id(rng)});
          break;
        case 2:
          b.deleted_data_edges.push_back({id(rng), id(rng)});
          break;
        case 3:
          if (!b.matches.empty())
            b.matches[rng() % b.matches.size()].data_edges.push_back(
                {id(rng), id(rng)});
          break;
        case 4:
          b.vertex_map[id(rng)] = id(rng);
          break;
        case 5:
          b.pattern_root = id(rng);
          b.data_root = id(rng);
          break;
        case 6:
          if (!b.kept_data_vertices.empty())
            b.kept_data_vertices.erase(b.kept_data_vertices.begin() +
                                       rng() % b.kept_data_vertices.size());
          break;
      }
    }
    std::string reason;
    const bool ok = CheckAlignment(pattern, data, b, &reason);
    EXPECT_TRUE(ok || !reason.empty());
  }
}

TEST(AlignmentCheckTest, TreesThatAreNotTreesThrow) {
  WeightedTree cyclic = BodyPattern();
  cyclic.AddEdge(0, 2, 1.0);
  EXPECT_THROW(CheckAlignment(cyclic, BodyData(), SubdividedEdgeCertificate()),
               std::invalid_argument);
  WeightedTree negative = BodyData();
  negative.AddVertex(20);
  negative.AddEdge(19, 20, -1.0);
  EXPECT_THROW(
      CheckAlignment(BodyPattern(), negative, SubdividedEdgeCertificate()),
      std::invalid_argument);
}

TEST(AlignmentCheckTest, CertificatesSurviveJson) {
  for (const auto& [name, a] : HandCertificates()) {
    const Alignment back = ParseAlignmentJson(AlignmentToJson(a), name);
    EXPECT_TRUE(Accepted(BodyPattern(), BodyData(), back)) << name;
  }
}

// --- Certificates from the dynamic programming
// --------------------------------

/// A random tree on `n` vertices with ids offset + 3 * k (shuffled, so ids
/// are not indices), random edge orientation, weights multiples of 0.05
/// (zero included), rooted at a random vertex.
WeightedTree ShuffledIdTree(std::mt19937& rng, int n, int offset) {
  std::vector<int> ids(n);
  std::iota(ids.begin(), ids.end(), 0);
  std::shuffle(ids.begin(), ids.end(), rng);
  WeightedTree tree;
  for (int& id : ids) {
    id = offset + 3 * id;
    tree.AddVertex(id);
  }
  std::uniform_int_distribution<int> weight(0, 20);
  for (int i = 1; i < n; ++i) {
    const int parent = std::uniform_int_distribution<int>(0, i - 1)(rng);
    const double w = 0.05 * weight(rng);
    if (rng() % 2) {
      tree.AddEdge(ids[parent], ids[i], w);
    } else {
      tree.AddEdge(ids[i], ids[parent], w);
    }
  }
  tree.SetRoot(ids[std::uniform_int_distribution<int>(0, n - 1)(rng)]);
  return tree;
}

TEST(AlignmentCheckTest, DynamicProgrammingCertificatesPassAndCorruptionsFail) {
  std::mt19937 rng(20240611);
  int checked = 0;
  for (const AlignmentMode mode : AllAlignmentModes()) {
    for (const CostFunction cost :
         {CostFunction::kAbs, CostFunction::kSquared}) {
      AlignmentOptions options;
      options.mode = mode;
      options.cost = cost;
      for (int trial = 0; trial < 50; ++trial) {
        const WeightedTree pattern = ShuffledIdTree(rng, 1 + trial % 6, 0);
        const WeightedTree data =
            ShuffledIdTree(rng, 1 + (trial * 7) % 10, 100);
        SCOPED_TRACE(ToString(mode) + " " + ToString(cost) + " trial " +
                     std::to_string(trial) + "\npattern " +
                     TreeToJson(pattern, -1) + "\ndata " +
                     TreeToJson(data, -1));
        const Alignment a = AlignTrees(pattern, data, options);
        EXPECT_EQ(a.mode, mode);
        EXPECT_EQ(a.cost, cost);
        ASSERT_TRUE(Accepted(pattern, data, a));
        EXPECT_TRUE(Accepted(pattern, data,
                             ParseAlignmentJson(AlignmentToJson(a), "json")));
        EXPECT_LE(a.distance,
                  TotalDeletionCost(pattern, cost) * (1 + 1e-9) + 1e-12);
        ExpectAllCorruptionsRejected(pattern, data, a);
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 400);
}

TEST(AlignmentCheckTest, DynamicProgrammingIsNoWorseThanHandCertificates) {
  // Each hand certificate is a valid alignment, so eta_cut is at most its
  // cost in its own mode and cost function.
  for (const auto& [name, hand] : HandCertificates()) {
    SCOPED_TRACE(name);
    AlignmentOptions options;
    options.mode = hand.mode;
    options.cost = hand.cost;
    const Alignment a = AlignTrees(BodyPattern(), BodyData(), options);
    EXPECT_TRUE(Accepted(BodyPattern(), BodyData(), a));
    EXPECT_LE(a.distance, hand.distance + 1e-9);
  }
}

}  // namespace
}  // namespace poseinit

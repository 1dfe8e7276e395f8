// Copyright poseinit authors. The pipeline from a silhouette set or a mesh to
// labelled extremities.
#include "poseinit/pipeline/label.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "poseinit/core/alignment_check.h"
#include "poseinit/core/body_model.h"
#include "poseinit/pipeline/skeleton_io.h"
#include "poseinit/pipeline/subject.h"
#include "poseinit/visualhull/parallel.h"

namespace poseinit {
namespace {

using Clock = std::chrono::steady_clock;

double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}


// "head", "hand" or "foot" for an extremity label; "" otherwise.
std::string PartType(const std::string& label) {
  if (label == "head") return "head";
  if (label == "left_hand" || label == "right_hand") return "hand";
  if (label == "left_foot" || label == "right_foot") return "foot";
  return "";
}

// A unit vector perpendicular to `up`, as close to `hint` as possible.
Eigen::Vector3d Horizontal(const Eigen::Vector3d& hint, const Eigen::Vector3d& up) {
  Eigen::Vector3d h = hint - hint.dot(up) * up;
  if (h.norm() < 1e-6) {
    h = up.unitOrthogonal();
  }
  return h.normalized();
}

// The labels of `alignment`: one per pattern vertex, in pattern order.
// A pattern vertex is found when the alignment keeps it as a vertex of its
// own: it is in the vertex map and the edge to its parent (towards the
// pattern's root) was not deleted. A vertex whose parent edge was deleted is
// contracted into its parent's image (the spec maps it where its parent
// goes) and is reported not found rather than placed there.
std::vector<PartLabel> LabelsOf(const WeightedTree& pattern, const WeightedTree& data,
                                const Alignment& alignment) {
  std::set<std::pair<int, int>> deleted;
  for (const EdgeIds& e : alignment.deleted_pattern_edges) {
    deleted.insert({std::min(e[0], e[1]), std::max(e[0], e[1])});
  }
  const std::vector<std::vector<TreeNeighbor>> adjacency = pattern.Adjacency();
  std::vector<int> parent(pattern.NumVertices(), -1);
  const int root = pattern.Root() ? std::max(0, pattern.IndexOf(*pattern.Root())) : 0;
  std::vector<int> stack = {root};
  std::vector<bool> seen(pattern.NumVertices(), false);
  seen[root] = true;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (const TreeNeighbor& n : adjacency[v]) {
      if (seen[n.vertex]) continue;
      seen[n.vertex] = true;
      parent[n.vertex] = v;
      stack.push_back(n.vertex);
    }
  }
  std::vector<PartLabel> labels;
  for (int index = 0; index < pattern.NumVertices(); ++index) {
    const TreeVertex& vertex = pattern.Vertex(index);
    PartLabel label;
    label.name = vertex.label.empty() ? "vertex_" + std::to_string(vertex.id) : vertex.label;
    label.pattern_vertex = vertex.id;
    const auto it = alignment.vertex_map.find(vertex.id);
    bool own_vertex = true;
    if (parent[index] >= 0) {
      const int a = vertex.id;
      const int b = pattern.Vertex(parent[index]).id;
      own_vertex = deleted.count({std::min(a, b), std::max(a, b)}) == 0;
    }
    if (it != alignment.vertex_map.end() && own_vertex) {
      const int index = data.IndexOf(it->second);
      if (index >= 0) {
        label.found = true;
        label.data_vertex = it->second;
        const TreeVertex& d = data.Vertex(index);
        if (d.position) label.position = ToEigen(*d.position);
      }
    }
    labels.push_back(label);
  }
  return labels;
}

// Exchanges pattern vertices a and b everywhere in the certificate.
Alignment ExchangePatternVertices(Alignment alignment, int a, int b) {
  const auto swap_id = [a, b](int id) { return id == a ? b : id == b ? a : id; };
  const auto swap_edge = [&](EdgeIds e) { return EdgeIds{swap_id(e[0]), swap_id(e[1])}; };
  std::map<int, int> vertex_map;
  for (const auto& [p, d] : alignment.vertex_map) vertex_map[swap_id(p)] = d;
  alignment.vertex_map = std::move(vertex_map);
  for (EdgeIds& e : alignment.deleted_pattern_edges) e = swap_edge(e);
  for (AlignmentMatch& match : alignment.matches) {
    for (EdgeIds& e : match.pattern_edges) e = swap_edge(e);
  }
  if (alignment.pattern_root == a || alignment.pattern_root == b) {
    alignment.pattern_root = swap_id(alignment.pattern_root);
  }
  return alignment;
}

}  // namespace

HullOptions LabelHullOptions() {
  HullOptions options;
  options.surface_offset = 0.5;
  options.noisy_surface_offset = 1.0;
  return options;
}

bool LabelOptions::Check(std::string* why) const {
  const auto fail = [why](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  if (height && !(std::isfinite(*height) && *height > 0)) {
    return fail("height must be positive and finite");
  }
  if (up && !(up->allFinite() && up->norm() > 0)) return fail("up must be a non-zero vector");
  if (facing && !(facing->allFinite() && facing->norm() > 0)) {
    return fail("facing must be a non-zero vector");
  }
  if (num_threads < 0) return fail("num_threads must be >= 0");
  std::string reason;
  if (!hull.Check(&reason)) return fail("hull: " + reason);
  if (!skeleton.Check(&reason)) return fail("skeleton: " + reason);
  if (!tree.Check(&reason)) return fail("tree: " + reason);
  if (pattern) {
    if (!pattern->Check(&reason)) return fail("pattern: " + reason);
    if (PatternIsRooted(mode) && !pattern->Root()) {
      return fail("pattern has no root, and mode " + ToString(mode) + " roots it");
    }
  }
  return true;
}

const PartLabel* LabelResult::Find(const std::string& name) const {
  for (const PartLabel& label : labels) {
    if (label.name == name) return &label;
  }
  return nullptr;
}

namespace {

// The stages after the skeleton and its trees (the trees' peaks, the
// alignment, the labels) under result->subject.up, with the subject's
// height when known (0: the shape's extent along up). `trees`: the
// skeleton's candidate trees (SkeletonToTrees), which do not depend on up;
// each run works on its own copy.
void LabelFromSkeleton(const TriangleMesh& mesh, const LabelOptions& options,
                       const std::vector<SkeletonTree>& trees, LabelResult* result);

// LabelFromSkeleton under every candidate up (UpCandidates), keeping the
// fit of least relative cost.
void EstimateUpAndLabel(const TriangleMesh& mesh, const LabelOptions& options,
                        const std::vector<SkeletonTree>& trees, LabelResult* result);

}  // namespace

void LabelFromMesh(const TriangleMesh& mesh, const LabelOptions& options,
                   LabelResult* result) {
  const std::string& source = result->source;
  result->skeleton_mesh = mesh;

  // Skeleton. A prepared mesh flows in its shape's frame and the skeleton
  // is turned back: CGAL's flow sizes its edges from the axis-aligned box
  // and rounds differently when turned (the same Greenman gave 102 to 120
  // skeleton vertices in four orientations, 119 in all four in the frame).
  auto start = Clock::now();
  const PreparedMesh* prepared = result->preparation ? &*result->preparation : nullptr;
  const bool in_frame = prepared && &prepared->mesh == &mesh &&
                        prepared->canonical_mesh.NumVertices() == mesh.NumVertices() &&
                        prepared->canonical_mesh.NumFaces() == mesh.NumFaces();
  const TriangleMesh& flow_mesh = in_frame ? prepared->canonical_mesh : mesh;
  const std::string cache_path =
      options.skeleton_cache.empty()
          ? ""
          : (std::filesystem::path(options.skeleton_cache) /
             SkeletonCacheName(flow_mesh.vertices, flow_mesh.faces, options.skeleton))
                .string();
  bool cached = false;
  if (!cache_path.empty()) {
    try {
      cached = ReadCachedSkeleton(cache_path, &result->skeleton);
    } catch (const std::invalid_argument&) {
      cached = false;  // a damaged file: computed again and replaced below
    }
  }
  if (!cached) {
    try {
      result->skeleton =
          ComputeCurveSkeleton(flow_mesh.vertices, flow_mesh.faces, options.skeleton);
    } catch (const std::invalid_argument& error) {
      throw std::invalid_argument(source + ": " + error.what());
    }
    if (!cache_path.empty()) WriteCachedSkeleton(cache_path, result->skeleton);
  }
  if (in_frame) FromShapeFrame(prepared->frame, &result->skeleton.positions);
  result->timings_ms.push_back({"skeleton", MillisecondsSince(start)});

  // Trees, once whatever the up: the stages after them run once per up.
  start = Clock::now();
  const std::vector<SkeletonTree> trees = SkeletonToTrees(result->skeleton, options.tree);
  int num_junctions = 0;
  for (const TreeVertex& vertex : trees.front().tree.Vertices()) {
    num_junctions += vertex.label == "junction";
  }
  if (num_junctions == 0) {
    throw std::invalid_argument(
        source + ": the skeleton has no junction (" +
        std::to_string(trees.front().tree.NumVertices()) +
        " end points): the shape is one limb or blob, not a body");
  }
  const double trees_ms = MillisecondsSince(start);
  if (result->subject.up_source == "estimated") {
    EstimateUpAndLabel(mesh, options, trees, result);
  } else {
    LabelFromSkeleton(mesh, options, trees, result);
  }
  for (auto& [stage, ms] : result->timings_ms) {
    if (stage == "tree") ms += trees_ms;
  }
}

namespace {

void LabelFromSkeleton(const TriangleMesh& mesh, const LabelOptions& options,
                       const std::vector<SkeletonTree>& trees, LabelResult* result) {
  const std::string& source = result->source;
  SubjectInfo& subject = result->subject;
  subject.up = subject.up.normalized();
  if (subject.height <= 0) {
    subject.height = ExtentAlong(mesh.vertices, subject.up);
    subject.height_estimated = true;
  }
  if (!(subject.height > 0)) {
    throw std::invalid_argument(source + ": the shape has no extent along up");
  }
  result->pattern = options.pattern ? *options.pattern : BodyModel(subject.height);

  // The trees' peaks.
  auto start = Clock::now();
  std::vector<SkeletonTree> candidates = trees;
  // The shape's peaks (its top, and every point from which one must descend
  // at least 0.05 x height to reach higher ground) as leaves where no leaf reaches
  // them (AddPeakLeaf: a hand held on the head took the head's branch).
  // Upright subjects only: it is the up prior's assumption. Measured on
  // cached skeletons, 8 views, success / side-correct: seeds 1-600 89.7 /
  // 89.0 to 92.7 / 91.8% (the crown alone 91.8 / 91.0%), held out (seeds
  // 1001-1400) 90.2 / 89.2 to 92.2 / 91.2% (the crown alone 91.5 / 90.5%);
  // strong noise (200) 86.5 / 82.0 to 87.0 / 83.0%. A leaf at the crown
  // whatever the distance gained as much as the crown's rule but moved the
  // head's label on frames that were right (median error 0.0036 to 0.0098
  // x height); 0.05 to 0.12 x height beyond the leaves' radii gained less;
  // peaks from 0.03, 0.07 or 0.1 x height gained a frame less.
  if (options.up_prior) {
    for (const ShapePeak& peak : FindPeaks(result->skeleton, mesh.vertices, mesh.faces, subject.up,
                                           subject.height, 0.05 * subject.height)) {
      for (SkeletonTree& candidate : candidates) AddPeakLeaf(peak, subject.height, &candidate);
    }
  }
  result->timings_ms.push_back({"tree", MillisecondsSince(start)});

  // Alignment: the candidate tree that aligns best (under the up prior).
  start = Clock::now();
  AlignmentOptions align_options;
  align_options.mode = options.mode;
  align_options.cost = options.cost;
  const WeightedTree& pattern = result->pattern;  // reassigned below, same object
  const Eigen::VectorXd along_up = mesh.vertices * subject.up;
  const double floor = along_up.minCoeff();
  const double middle = 0.5 * (floor + along_up.maxCoeff());
  // The up prior as forbidden pairs: the head only in the upper half of
  // the shape, the feet only in the lower half; and, for each placement t
  // of the torso on a data vertex that is not a leaf, the head at least
  // 0.06 of the height above t and the crotch not above it. The best
  // placement wins (a few runs of about 20 us each).
  const auto height_of = [&](const TreeVertex& d) { return ToEigen(*d.position).dot(subject.up); };
  int torso_id = -1;
  int crotch_id = -1;
  int head_id = -1;
  for (const TreeVertex& p : pattern.Vertices()) {
    if (p.label == "torso") torso_id = p.id;
    if (p.label == "crotch") crotch_id = p.id;
    if (p.label == "head") head_id = p.id;
  }
  // `height`: the subject's height for the head's margin above the torso
  // (the measured one while fitting, the winning fit's for its alignment).
  const auto under_prior = [&](Aligner& a, const WeightedTree& data,
                               const AlignmentConstraints& extra, double height,
                               AlignmentConstraints* used) {
    AlignmentConstraints base = extra;
    if (!options.up_prior) {
      if (used) *used = base;
      return a.Distance(data, base, source + " data tree");
    }
    for (const TreeVertex& p : pattern.Vertices()) {
      const bool head = p.id == head_id;
      const bool foot = PartType(p.label) == "foot";
      if (!head && !foot) continue;
      for (const TreeVertex& d : data.Vertices()) {
        if (!d.position) continue;
        const double h = height_of(d);
        if ((head && h < middle) || (foot && h > middle)) base.forbidden.push_back({p.id, d.id});
      }
    }
    double best_cost = std::numeric_limits<double>::infinity();
    if (used) *used = base;
    if (torso_id < 0) {
      best_cost = a.Distance(data, base, source + " data tree");
      return best_cost;
    }
    const std::vector<std::vector<TreeNeighbor>> adjacency = data.Adjacency();
    for (int t = 0; t < data.NumVertices(); ++t) {
      const TreeVertex& torso = data.Vertex(t);
      if (adjacency[t].size() < 2 || !torso.position) continue;
      AlignmentConstraints constraints = base;
      for (const TreeVertex& d : data.Vertices()) {
        if (d.id != torso.id) constraints.forbidden.push_back({torso_id, d.id});
        if (!d.position) continue;
        if (head_id >= 0 && height_of(d) < height_of(torso) + 0.06 * height) {
          constraints.forbidden.push_back({head_id, d.id});
        }
        if (crotch_id >= 0 && height_of(d) > height_of(torso)) {
          constraints.forbidden.push_back({crotch_id, d.id});
        }
      }
      const double cost = a.Distance(data, constraints, source + " data tree");
      if (cost < best_cost) {
        best_cost = cost;
        if (used) *used = constraints;
      }
    }
    return best_cost;
  };
  // The head never on a leaf within 0.04 x height of a loop cut: such a
  // leaf is where a loop was broken at a contact (a cut inside the chain
  // that runs from the neck through the head into a hand held on it), and
  // a head placed there lands against the hand. Opening the loop around
  // the head's widest point leaves the head a leaf of its own, farther
  // from the cut. (0.03-0.05 measured alike on cached skeletons; 0.06
  // loses what it gains.)
  // The distance is of the shape's height as measured, the same for every
  // trial height below and for the final alignment: one list per candidate.
  const double measured_height = subject.height;  // before the trial heights
  // Per candidate, what the blobs' fallback below gave it: the leaves
  // added at ground contacts (none for a tree as the skeleton gave it), the
  // tree's own leaves that reach a contact, and the height of the junction
  // the added ones hang from.
  struct Grounding {
    std::vector<int> added;
    std::vector<int> reaching;
    double junction_height = 0.0;
  };
  std::vector<Grounding> grounding(candidates.size());
  std::vector<AlignmentConstraints> off_cuts;
  std::vector<AlignmentConstraints> off_spurs;
  std::vector<bool> has_spurs;
  const double spur_price = EdgeCost(options.cost, 0.06 * measured_height, 0.0);
  const auto make_rules = [&]() {
    off_cuts.assign(candidates.size(), AlignmentConstraints());
    for (size_t i = 0; i < candidates.size(); ++i) {
      if (head_id >= 0) {
        for (const int leaf : LeavesNearCuts(candidates[i], 0.04 * measured_height)) {
          off_cuts[i].forbidden.push_back({head_id, leaf});
        }
      }
      // The feet on the leaves added at the ground contacts and nowhere
      // else, neither the head nor a hand on a leaf at the ground, and the
      // legs hanging from the torso or below it.
      const Grounding& g = grounding[i];
      if (g.added.empty()) continue;
      const std::set<int> added(g.added.begin(), g.added.end());
      const std::set<int> grounded(g.reaching.begin(), g.reaching.end());
      for (const TreeVertex& d : candidates[i].tree.Vertices()) {
        for (const TreeVertex& p : pattern.Vertices()) {
          const bool foot = PartType(p.label) == "foot";
          if (foot != (added.count(d.id) > 0) ||
              (!foot && !PartType(p.label).empty() && grounded.count(d.id)) ||
              (p.id == torso_id && d.position && height_of(d) < g.junction_height)) {
            off_cuts[i].forbidden.push_back({p.id, d.id});
          }
        }
      }
    }
    // A hand on a folded elbow's point beside a loop-cut leaf
    // (SpursBesideCutLeaves: 0.04 x height from the cuts, at least 0.03 x
    // height thick) costs 0.06 x height more: each such candidate is also
    // aligned with the hands kept off those leaves, and costs the least of
    // that and its plain cost plus the price. The elbow's branch and the
    // hand's are of about the same length on a folded arm, so the plain
    // alignment picks either; a real hand beside a cut stub (an arm bridged
    // to the body) is thin, or much cheaper than the alternative. (Measured
    // on cached skeletons: prices of 0.06 to 0.12 x height within a point of
    // each other; without the thickness bound the rule gains less than half
    // as much.)
    off_spurs = off_cuts;
    has_spurs.assign(candidates.size(), false);
    for (size_t i = 0; i < candidates.size(); ++i) {
      for (const int leaf :
           SpursBesideCutLeaves(candidates[i], 0.04 * measured_height, 0.03 * measured_height)) {
        for (const TreeVertex& p : pattern.Vertices()) {
          if (PartType(p.label) == "hand") off_spurs[i].forbidden.push_back({p.id, leaf});
        }
        has_spurs[i] = true;
      }
    }
  };
  make_rules();
  // Candidate i's cost under `a`; `off` tells whether the hands' staying
  // off the spurs won.
  const auto candidate_cost = [&](Aligner& a, const WeightedTree& data, size_t i, bool& off) {
    const double plain = under_prior(a, data, off_cuts[i], measured_height, nullptr);
    off = false;
    if (!has_spurs[i]) return plain;
    const double kept_off = under_prior(a, data, off_spurs[i], measured_height, nullptr);
    off = kept_off <= plain + spur_price;
    return std::min(plain + spur_price, kept_off);
  };
  // Heights to try: the given one, or the body model scaled to the shape's
  // extent along up and to larger and smaller multiples of it (a crouching
  // subject is shorter than its height, one with raised arms taller); the
  // fit with the least cost relative to the model's weight wins.
  std::vector<double> heights = {subject.height};
  if (subject.height_estimated && !options.pattern) {
    for (const double factor : {0.85, 1.15, 1.3, 1.45, 1.6}) {
      heights.push_back(factor * subject.height);
    }
  }
  // The best candidate tree and height for body models of the given
  // proportions.
  struct Fit {
    double relative = std::numeric_limits<double>::infinity();
    double height = 0.0;
    int candidate = 0;
    bool hands_off_spurs = false;  // for that candidate at that height
    std::vector<double> costs;     // of every candidate at that height
  };
  const auto fit_models = [&](const BodyProportions& proportions) {
    Fit fit;
    fit.height = subject.height;
    for (const double height : heights) {
      const WeightedTree model = options.pattern ? *options.pattern : BodyModel(height, proportions);
      Aligner height_aligner(model, align_options);
      const double weight = TotalDeletionCost(model, options.cost);
      std::vector<double> costs;
      for (size_t i = 0; i < candidates.size(); ++i) {
        bool off = false;
        costs.push_back(candidate_cost(height_aligner, candidates[i].tree, i, off));
        const double relative = weight > 0 ? costs.back() / weight : costs.back();
        if (relative < fit.relative) {
          fit.relative = relative;
          fit.height = height;
          fit.candidate = static_cast<int>(i);
          fit.hands_off_spurs = off;
        }
      }
      result->height_fits.push_back({height, options.pattern ? 0.0 : proportions.leg,
                                     *std::min_element(costs.begin(), costs.end()) /
                                         (weight > 0 ? weight : 1.0)});
      if (height == fit.height) fit.costs = costs;
    }
    return fit;
  };
  // A fit's alignment (under the prior; without it where it forbids
  // everything) and the rules of its candidate.
  const auto align_fit = [&](const Fit& fit, const WeightedTree& model,
                             AlignmentConstraints* rules) {
    Aligner aligner(model, align_options);
    const WeightedTree& data = candidates[fit.candidate].tree;
    *rules = fit.hands_off_spurs ? off_spurs[fit.candidate] : off_cuts[fit.candidate];
    AlignmentConstraints prior_constraints;
    under_prior(aligner, data, *rules, fit.height, &prior_constraints);
    Alignment alignment = aligner.Align(data, prior_constraints, source + " data tree");
    if (!std::isfinite(alignment.distance)) {
      // The prior forbids everything (no data vertex in the upper half,
      // say): fall back to the alignment without it (the head still off the
      // cuts, the hands off the spurs if that won), and to the plain one if
      // even that is infinite.
      alignment = aligner.Align(data, *rules, source + " data tree");
      if (!std::isfinite(alignment.distance)) {
        alignment = aligner.Align(data, source + " data tree");
      }
    }
    return alignment;
  };
  // How many extremities (head, hands, feet) an alignment leaves unlabelled.
  const auto num_missing = [&](const WeightedTree& model, const Alignment& alignment,
                               int candidate) {
    int missing = 0;
    for (const PartLabel& label : LabelsOf(model, candidates[candidate].tree, alignment)) {
      missing += !PartType(label.name).empty() && !label.found;
    }
    return missing;
  };
  const auto all_found = [&](const WeightedTree& model, const Alignment& alignment, int candidate) {
    return num_missing(model, alignment, candidate) == 0;
  };
  // The fit of the body model (and of the short-legged one, see below) to
  // the candidates as they are.
  struct Choice {
    Fit fit;
    WeightedTree model;
    Alignment alignment;
    AlignmentConstraints rules;  // the chosen candidate's
  };
  const auto choose = [&]() {
    Choice choice;
    choice.fit = fit_models(BodyProportions());
    choice.model = options.pattern ? *options.pattern : BodyModel(choice.fit.height);
    choice.alignment = align_fit(choice.fit, choice.model, &choice.rules);
    // Short legs: when the body model leaves an extremity unlabelled (it
    // deleted a leg rather than stretch it over a short one), a model whose
    // legs are a third as long (the trunk longer by as much: the same
    // shoulder height) is fitted too, and wins when it fits better and
    // labels every extremity. Legs joined in the mesh down to the ankles
    // (Rigged Figure's rest pose) or a cartoon's stubs give such a tree.
    // (Tried as a free choice among all fits, the short model lost 5-6
    // points on generated subjects.)
    constexpr double kShortLegScale = 1.0 / 3.0;
    if (!options.pattern && !all_found(choice.model, choice.alignment, choice.fit.candidate)) {
      BodyProportions short_legs;
      short_legs.leg = kShortLegScale * short_legs.leg;
      short_legs.trunk = BodyProportions().trunk + BodyProportions().leg - short_legs.leg;
      Choice short_choice;
      short_choice.fit = fit_models(short_legs);
      if (short_choice.fit.relative < choice.fit.relative) {
        short_choice.model = BodyModel(short_choice.fit.height, short_legs);
        short_choice.alignment =
            align_fit(short_choice.fit, short_choice.model, &short_choice.rules);
        if (all_found(short_choice.model, short_choice.alignment, short_choice.fit.candidate)) {
          choice = std::move(short_choice);
        }
      }
    }
    return choice;
  };
  Choice choice = choose();
  // Blobs: when the tree chosen has no leaf within 0.15 x height of the
  // floor, or its fit is poor, the shape's ground contacts
  // (FindGroundContacts: troughs of at least 0.05 x height, two or more)
  // become leaves hanging from one junction (AddGroundContactLeaves), each
  // candidate tree giving one more candidate per junction. On those the
  // feet go to the added leaves and nowhere else, neither the head nor a
  // hand goes to a leaf at the ground, and the torso is not below the
  // junction the legs hang from. The model is fitted again to all the
  // candidates, the plain ones among them; the new fit wins when it labels
  // more extremities than the old, or as many at less cost. A
  // body whose legs are lobes (Greenman: 2.7 m wide, its feet the corners
  // of its body) flows into a skeleton with the head and the arms alone,
  // and the body model took the hands for the feet. (Hung from the
  // junction nearest to where the flow took a contact, or from the
  // thickest, the feet went to a stub's junction on an arm or to the
  // head's in one run of Greenman's in ten; with the torso free to lie
  // below their junction, the head's won in 4 runs of 16. Tried also when
  // an extremity was not found, it put hands on legs in 2 of 400 generated
  // frames.) Measured: no frame of 600 + 400 generated subjects (8 views,
  // clean), 200 under mild or strong noise, or 200 at 4 or 6 views is
  // changed, on cached skeletons.
  bool legless = true;  // no leaf of the chosen tree within 0.15 x height of the floor
  {
    const WeightedTree& tree = candidates[choice.fit.candidate].tree;
    const std::vector<std::vector<TreeNeighbor>> adjacency = tree.Adjacency();
    for (int i = 0; i < tree.NumVertices(); ++i) {
      const TreeVertex& d = tree.Vertex(i);
      if (adjacency[i].size() == 1 && d.position &&
          height_of(d) < floor + 0.15 * measured_height) {
        legless = false;
      }
    }
  }
  if ((choice.fit.relative > kPoorFitRelativeCost || legless) && options.up_prior &&
      !options.pattern) {
    const std::vector<ShapePeak> contacts =
        FindGroundContacts(result->skeleton, mesh.vertices, mesh.faces, subject.up,
                           measured_height, 0.05 * measured_height);
    std::vector<Eigen::Vector3d> points;
    for (const ShapePeak& contact : contacts) points.push_back(contact.point);
    const size_t num_plain = candidates.size();
    for (size_t i = 0; i < num_plain && contacts.size() >= 2; ++i) {
      const std::vector<std::vector<TreeNeighbor>> adjacency = candidates[i].tree.Adjacency();
      const std::vector<int> reaching = LeavesReachingAny(candidates[i], points, measured_height);
      for (int j = 0; j < candidates[i].tree.NumVertices(); ++j) {
        const TreeVertex& junction = candidates[i].tree.Vertex(j);
        if (adjacency[j].size() < 3 || !junction.position ||
            j >= static_cast<int>(candidates[i].radius.size())) {
          continue;
        }
        SkeletonTree hung = candidates[i];
        Grounding g;
        g.added = AddGroundContactLeaves(contacts, ToEigen(*junction.position),
                                         candidates[i].radius[j], &hung);
        if (g.added.empty()) continue;
        g.reaching = reaching;
        g.junction_height = height_of(junction);  // before candidates grow
        candidates.push_back(std::move(hung));
        grounding.push_back(std::move(g));
      }
    }
    if (candidates.size() > num_plain) {
      const size_t plain_fits = result->height_fits.size();
      const int plain_missing =
          num_missing(choice.model, choice.alignment, choice.fit.candidate);
      make_rules();
      Choice grounded = choose();
      // More extremities labelled first, then the fit; and only an
      // alignment that keeps the rules above (align_fit's last resort, an
      // unconstrained one, does not count).
      const int missing = num_missing(grounded.model, grounded.alignment, grounded.fit.candidate);
      if ((missing < plain_missing ||
           (missing == plain_missing && grounded.fit.relative < choice.fit.relative)) &&
          CheckAlignment(grounded.model, candidates[grounded.fit.candidate].tree,
                         grounded.alignment, grounded.rules)) {
        choice = std::move(grounded);
        result->height_fits.erase(result->height_fits.begin(),
                                  result->height_fits.begin() + plain_fits);
        result->contact_leaves = grounding[choice.fit.candidate].added;
      } else {
        candidates.resize(num_plain);
        grounding.resize(num_plain);
        make_rules();
        result->height_fits.resize(plain_fits);
      }
    }
  }
  const Fit& fit = choice.fit;
  result->pattern = std::move(choice.model);
  result->alignment = std::move(choice.alignment);
  const AlignmentConstraints& candidate_rules = choice.rules;
  subject.height = fit.height;
  Aligner aligner(result->pattern, align_options);
  result->candidate_costs = fit.costs;
  result->candidate_index = fit.candidate;
  result->tree = std::move(candidates[fit.candidate]);
  const WeightedTree& data = result->tree.tree;
  result->timings_ms.push_back({"align", MillisecondsSince(start)});

  // Labels, then left and right.
  start = Clock::now();
  result->labels = LabelsOf(pattern, data, result->alignment);
  LabelConfidence& confidence = result->confidence;
  const auto find = [result](const std::string& name) -> PartLabel* {
    for (PartLabel& label : result->labels) {
      if (label.name == name) return &label;
    }
    return nullptr;
  };
  // A head or hand whose leaf a loop cut made (within 0.08 x height of a
  // cut) sits where the two touched: its label goes one leaf radius back
  // along the branch towards the torso, inside the head or the hand
  // (CutLeafPosition). Measured on cached skeletons: the head, 3 frames of
  // 600 and 1 of 400 right that were wrong, none lost, 0.5 to 1.5 radii
  // alike; the hands too (a hand held on the face, its label on the face
  // nearer the head's axis than the hand's), 4 of 600 and 3 of 400 more,
  // none lost, strong and mild noise unchanged, 0.04 to 0.12 x height alike.
  {
    const PartLabel* torso = find("torso");
    for (const char* name : {"head", "left_hand", "right_hand"}) {
      PartLabel* part = find(name);
      if (part && part->found && torso && torso->found) {
        part->position = CutLeafPosition(result->tree, data.IndexOf(part->data_vertex),
                                         data.IndexOf(torso->data_vertex), 0.08 * measured_height);
      }
    }
  }
  if (options.facing) {
    subject.facing = Horizontal(options.facing->normalized(), subject.up);
    subject.facing_source = "option";
    confidence.facing_agreement = 1.0;
  } else {
    std::vector<int> feet;
    for (const char* name : {"left_foot", "right_foot"}) {
      const PartLabel* foot = find(name);
      if (foot && foot->found) feet.push_back(data.IndexOf(foot->data_vertex));
    }
    FacingEstimate estimate =
        EstimateFacingFromFeet(result->tree, feet, mesh.vertices, subject.up, subject.height);
    // And the knees, which bend forward (KneeBend), with the feet counted
    // at about what a foot reaches ahead of its leg: a foot that lost its
    // toes to the silhouettes' noise no longer decides alone, and short
    // soles pointing away from bent knees give way to them
    // (FacingFromFeetAndKnees). Measured (8 views, cached skeletons):
    // under strong noise the feet alone faced more than 90 degrees off in
    // 113 of 199 frames, the knees alone in 7; the rule took side-correct
    // from 69.5 to 82.0% (200 subjects; held out, seeds 1001-1200: 64.0 to
    // 76.5%). Clean silhouettes: seeds 1-600 unchanged, one frame of 400
    // held out lost (its knees bend backwards), as is one of 200 under mild
    // noise.
    const PartLabel* crotch_label = find("crotch");
    bool knees_over_feet = false;
    if (crotch_label && crotch_label->found) {
      Eigen::Vector3d knees = Eigen::Vector3d::Zero();
      for (const int foot : feet) {
        knees += KneeBend(result->tree, data.IndexOf(crotch_label->data_vertex), foot, subject.up,
                          subject.height);
      }
      const LegsFacing legs = FacingFromFeetAndKnees(estimate, static_cast<int>(feet.size()),
                                                     knees, subject.height);
      estimate = legs.estimate;
      knees_over_feet = legs.knees_over_feet;
    }
    // Across the hips, where silhouette noise took the toes: unless the
    // feet agree (two feet on the ground agreeing to 0.9, or one), a legs'
    // facing more than 45 degrees from the perpendicular to the hips, on
    // the side that the legs and the hands vote for (FacingAcrossHips),
    // gives way to it: the hands' vote can reverse the legs.
    // Measured (200 subjects, 8 views, cached skeletons): strong noise,
    // side-correct 64.0 -> 69.5% (held out, seeds 1001-1200: 57.0 ->
    // 64.0%); clean silhouettes unchanged (seeds 1-600 and 1001-1400).
    // Without the feet's veto it gained twice as much under noise, but a
    // walking stride turns the hips' line (one thigh ahead, one behind):
    // Cesium Man at 1.0 s came out facing 55 degrees off and its hands
    // swapped. The line between the shoulders was worse still (90 degrees
    // off in some clean frames).
    bool across_hips = false;
    {
      const PartLabel* crotch = crotch_label;
      const PartLabel* left_foot = find("left_foot");
      const PartLabel* right_foot = find("right_foot");
      const PartLabel* torso = find("torso");
      if (crotch && crotch->found && left_foot && left_foot->found && right_foot &&
          right_foot->found) {
        std::vector<int> hands;
        for (const char* name : {"left_hand", "right_hand"}) {
          const PartLabel* hand = find(name);
          if (hand && hand->found && torso && torso->found) {
            hands.push_back(data.IndexOf(hand->data_vertex));
          }
        }
        const Eigen::Vector3d across = FacingAcrossHips(
            result->tree, data.IndexOf(crotch->data_vertex),
            data.IndexOf(left_foot->data_vertex), data.IndexOf(right_foot->data_vertex),
            torso && torso->found ? data.IndexOf(torso->data_vertex) : 0, hands, subject.up,
            subject.height, estimate.found ? estimate.facing : Eigen::Vector3d::Zero());
        const double kKeep = std::cos(45.0 * 3.14159265358979323846 / 180.0);
        const bool legs_agree = estimate.found && estimate.agreement >= 0.9;
        if (across.norm() > 0 && !legs_agree &&
            !(estimate.found && estimate.facing.dot(across) > kKeep)) {
          estimate.facing = across;
          across_hips = true;
        }
      }
    }
    // Then the ankles, when they say it: each foot's corner between shin
    // and foot opens forward (AnkleBend), however the leg is pitched, and
    // needs no floor. Where both feet's corners agree (or there is one)
    // and together bend at least 0.004 x height^2, they give the facing,
    // unless the knees' rule found toes lost (short soles pointing away
    // from bent knees: a foot's leaf at its heel turns its corner
    // backwards too). The rules above are the fallback (a leg without a
    // foot, legs not found, toes lost). The ankles fix what the
    // floor-based rules cannot: the splits (feet pointing away from each
    // other, the hips' line front to back) and a subject leaning or lying.
    // Not the knees against them otherwise: a straight leg's skeleton bows
    // back at the calf (0.02 x height and more).
    bool by_ankles = false;
    {
      constexpr double kMinAnkleBend = 0.004;  // x height^2, both feet together
      const PartLabel* torso = find("torso");
      const PartLabel* base = crotch_label && crotch_label->found ? crotch_label
                              : torso && torso->found            ? torso
                                                                 : nullptr;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      double total = 0.0;
      std::vector<Eigen::Vector3d> bends;
      if (base) {
        for (const int foot : feet) {
          bends.push_back(AnkleBend(result->tree, foot, data.IndexOf(base->data_vertex),
                                    subject.up, subject.height));
          sum += bends.back();
          total += bends.back().norm();
        }
      }
      const bool agree = bends.size() < 2 || bends[0].dot(bends[1]) > 0;
      const Eigen::Vector3d facing = sum.cross(subject.up.normalized()).normalized();
      if (agree && !knees_over_feet &&
          sum.norm() >= kMinAnkleBend * subject.height * subject.height) {
        estimate.facing = facing;
        estimate.found = true;
        estimate.agreement = sum.norm() / total;
        across_hips = false;
        by_ankles = true;
      }
    }
    if (across_hips || estimate.found) {
      subject.facing = estimate.facing;
      subject.facing_source = across_hips ? "hips" : by_ankles ? "ankles" : knees_over_feet ? "knees" : "legs";
      confidence.facing_agreement = estimate.agreement;  // 0 when the feet gave nothing
    } else {
      subject.facing = Horizontal(Eigen::Vector3d::UnitZ(), subject.up);
      subject.facing_source = "default";
      confidence.facing_agreement = 0.0;
    }
  }
  subject.left = subject.up.cross(subject.facing).normalized();
  for (const auto& [left_name, right_name, margin] :
       {std::tuple<const char*, const char*, double*>{"left_hand", "right_hand",
                                                      &confidence.hands_side_margin},
        {"left_foot", "right_foot", &confidence.feet_side_margin}}) {
    PartLabel* left = find(left_name);
    PartLabel* right = find(right_name);
    if (!left || !right || (!left->found && !right->found)) continue;
    if (!left->found || !right->found) {
      // One of the pair: its side relative to the body's midline (the
      // torso's data vertex, else the crotch's).
      PartLabel* one = left->found ? left : right;
      const PartLabel* torso = find("torso");
      const PartLabel* crotch = find("crotch");
      const PartLabel* middle = torso && torso->found ? torso : crotch && crotch->found ? crotch : nullptr;
      if (!middle) continue;
      const SideDecision decision =
          DecideSides(one->position, middle->position, subject.left, subject.height);
      *margin = decision.margin;
      const bool is_left = !decision.swap;
      if ((one == left) == is_left) continue;
      PartLabel* other = one == left ? right : left;
      std::swap(one->found, other->found);
      std::swap(one->data_vertex, other->data_vertex);
      std::swap(one->position, other->position);
      const Alignment swapped =
          ExchangePatternVertices(result->alignment, left->pattern_vertex, right->pattern_vertex);
      if (CheckAlignment(pattern, data, swapped)) result->alignment = swapped;
      continue;
    }
    // Both found: by where the limbs leave the body (the upper arms, the
    // thighs), which crossed arms or legs do not exchange.
    const PartLabel* base = find(std::string(left_name) == "left_hand" ? "torso" : "crotch");
    SideDecision decision =
        DecideSides(left->position, right->position, subject.left, subject.height);
    if (base && base->found) {
      const double start = 0.04 * subject.height;
      const double end = 0.16 * subject.height;
      // From where the two limbs' paths part: a torso placed above the
      // junction the arms leave (a blob's head) would otherwise sample the
      // path they share, which tells no side.
      const int from = BranchVertex(result->tree, data.IndexOf(base->data_vertex),
                                    data.IndexOf(left->data_vertex),
                                    data.IndexOf(right->data_vertex));
      const Eigen::Vector3d left_root =
          PointsAlongPath(result->tree, from, data.IndexOf(left->data_vertex), start, end);
      const Eigen::Vector3d right_root =
          PointsAlongPath(result->tree, from, data.IndexOf(right->data_vertex), start, end);
      decision = DecideSides(left_root, right_root, subject.left, subject.height);
    }
    *margin = decision.margin;
    if (!decision.swap) continue;
    std::swap(left->found, right->found);
    std::swap(left->data_vertex, right->data_vertex);
    std::swap(left->position, right->position);
    const Alignment swapped =
        ExchangePatternVertices(result->alignment, left->pattern_vertex, right->pattern_vertex);
    // A pattern whose two sides differ would make the exchanged certificate
    // invalid; the body model's sides are equal.
    if (CheckAlignment(pattern, data, swapped)) result->alignment = swapped;
  }

  // Confidence: cost, and the margin to the best different labelling.
  confidence.cost = result->alignment.distance;
  confidence.pattern_weight = TotalDeletionCost(pattern, options.cost);
  confidence.relative_cost =
      confidence.pattern_weight > 0 ? confidence.cost / confidence.pattern_weight : 0.0;
  confidence.poor_fit = confidence.relative_cost > kPoorFitRelativeCost;
  std::map<std::string, std::vector<int>> groups;  // type -> pattern vertex ids
  for (const PartLabel& label : result->labels) {
    const std::string type = PartType(label.name);
    if (!type.empty()) groups[type].push_back(label.pattern_vertex);
  }
  double best_alternative = std::numeric_limits<double>::infinity();
  AlignmentConstraints best_constraints;
  for (const auto& [type, members] : groups) {
    std::set<int> given;
    for (const PartLabel& label : result->labels) {
      if (label.found && PartType(label.name) == type) given.insert(label.data_vertex);
    }
    for (const int d : given) {
      AlignmentConstraints group;
      for (const int p : members) group.forbidden.push_back({p, d});
      AlignmentConstraints constraints;
      group.forbidden.insert(group.forbidden.end(), candidate_rules.forbidden.begin(),
                             candidate_rules.forbidden.end());
      const double cost = under_prior(aligner, data, group, subject.height, &constraints);
      if (cost < best_alternative) {
        best_alternative = cost;
        best_constraints = constraints;
        confidence.runner_up_part = type;
      }
    }
  }
  confidence.margin = best_alternative - confidence.cost;
  confidence.relative_margin = confidence.pattern_weight > 0
                                   ? confidence.margin / confidence.pattern_weight
                                   : confidence.margin;
  if (std::isfinite(best_alternative)) {
    const Alignment runner_up = aligner.Align(data, best_constraints, source + " data tree");
    for (const auto& [p, d] : runner_up.vertex_map) {
      const int index = pattern.IndexOf(p);
      const std::string& name = pattern.Vertex(index).label;
      if (!PartType(name).empty()) confidence.runner_up_vertices[name] = d;
    }
  }
  result->timings_ms.push_back({"labels", MillisecondsSince(start)});
}

// `first` (the cameras' up, or +Y), then the coordinate axes and the
// shape's principal axes, both ways, each where it is more than
// kSameUpDegrees from every one before it.
std::vector<Eigen::Vector3d> UpCandidates(const TriangleMesh& mesh, const Eigen::Vector3d& first) {
  const double same = std::cos(kSameUpDegrees * M_PI / 180.0);
  std::vector<Eigen::Vector3d> ups;
  const auto add = [&](const Eigen::Vector3d& up) {
    if (!up.allFinite()) return;
    for (const Eigen::Vector3d& other : ups) {
      if (other.dot(up) > same) return;
    }
    ups.push_back(up);
  };
  add(first.normalized());
  for (const int k : {1, 2, 0}) {  // Y, Z, X
    add(Eigen::Vector3d::Unit(k));
    add(-Eigen::Vector3d::Unit(k));
  }
  const Eigen::RowVector3d mean = mesh.vertices.colwise().mean();
  const Eigen::MatrixXd centred = mesh.vertices.rowwise() - mean;
  const Eigen::Matrix3d covariance = centred.transpose() * centred;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  for (int k = 2; k >= 0; --k) {  // longest axis first
    Eigen::Vector3d axis = solver.eigenvectors().col(k).normalized();
    // A fixed sign (the largest component positive) for the same answer on
    // every run whatever the solver's choice.
    int largest = 0;
    axis.cwiseAbs().maxCoeff(&largest);
    if (axis[largest] < 0) axis = -axis;
    add(axis);
    add(-axis);
  }
  return ups;
}

void EstimateUpAndLabel(const TriangleMesh& mesh, const LabelOptions& options,
                        const std::vector<SkeletonTree>& trees, LabelResult* result) {
  const double given_height = result->subject.height_estimated ? 0.0 : result->subject.height;
  const LabelResult start = *result;
  std::vector<SubjectInfo::UpFit> fits;
  std::string first_error;
  std::map<std::string, double> stage_ms;
  // The stages after the skeleton under `up`, into `trial`; the error's
  // text when they throw std::invalid_argument. Touches nothing shared, so
  // that candidates can run on several threads.
  const auto run_under = [&](const Eigen::Vector3d& up, LabelResult* trial) -> std::string {
    *trial = start;
    trial->subject.up = up;
    trial->subject.height = given_height;
    trial->subject.height_estimated = false;
    try {
      LabelFromSkeleton(mesh, options, trees, trial);
    } catch (const std::invalid_argument& error) {
      return error.what();
    }
    return "";
  };
  // A trial's fit and stage times recorded, in the candidates' order; false
  // (the first error kept) when it threw.
  const auto record = [&](const Eigen::Vector3d& up, const std::string& error,
                          const LabelResult& trial, SubjectInfo::UpFit* fit) {
    if (!error.empty()) {
      if (first_error.empty()) first_error = error;
      return false;
    }
    for (size_t i = start.timings_ms.size(); i < trial.timings_ms.size(); ++i) {
      stage_ms[trial.timings_ms[i].first] += trial.timings_ms[i].second;
    }
    fit->up = up;
    fit->relative_cost = trial.confidence.relative_cost;
    fit->poor_fit = trial.confidence.poor_fit;
    fit->ground_contacts = !trial.contact_leaves.empty();
    fits.push_back(*fit);
    return true;
  };
  const auto label_under = [&](const Eigen::Vector3d& up, LabelResult* trial,
                               SubjectInfo::UpFit* fit) {
    return record(up, run_under(up, trial), *trial, fit);
  };
  // The order of fits (kSameUpDegrees' comment in label.h): less is better.
  const auto kind = [](const SubjectInfo::UpFit& f) {
    return std::make_pair(f.poor_fit, f.ground_contacts);
  };
  const auto key = [&](const SubjectInfo::UpFit& f) {
    return std::make_pair(kind(f), f.relative_cost);
  };
  // The first candidate (the cameras' image up, or +Y: how most files come)
  // loses only to a fit of a better kind, or of its kind and cheaper by more
  // than kFirstUpMargin; the others by the order alone.
  const auto better = [&](const SubjectInfo::UpFit& a, bool a_first, const SubjectInfo::UpFit& b,
                          bool b_first) {
    if (kind(a) != kind(b)) return kind(a) < kind(b);
    const double margin = a_first ? -kFirstUpMargin : b_first ? kFirstUpMargin : 0.0;
    return a.relative_cost + margin < b.relative_cost;
  };
  // Every candidate's trial, on up to options.num_threads threads (0: one
  // per core); then chosen in the candidates' order, so that the answer is
  // the same whatever the thread count.
  const std::vector<Eigen::Vector3d> candidates = UpCandidates(mesh, start.subject.up);
  const int num_candidates = static_cast<int>(candidates.size());
  std::vector<LabelResult> trials(num_candidates);
  std::vector<std::string> errors(num_candidates);
  std::vector<std::exception_ptr> fatal(num_candidates);
  {
    const auto wall = Clock::now();
    const int threads = std::min(num_candidates, ResolveThreads(options.num_threads));
    ParallelFor(num_candidates, threads, 1, [&](int64_t begin, int64_t end, int) {
      for (int64_t i = begin; i < end; ++i) {
        try {
          errors[i] = run_under(candidates[i], &trials[i]);
        } catch (...) {
          fatal[i] = std::current_exception();
        }
      }
    });
    for (const std::exception_ptr& error : fatal) {
      if (error) std::rethrow_exception(error);
    }
    // On several threads the trials' stage times overlap: they are scaled
    // to share the wall time of the whole phase.
    double summed = 0.0;
    for (int i = 0; i < num_candidates; ++i) {
      if (!errors[i].empty()) continue;
      for (size_t k = start.timings_ms.size(); k < trials[i].timings_ms.size(); ++k) {
        summed += trials[i].timings_ms[k].second;
      }
    }
    const double elapsed = MillisecondsSince(wall);
    if (threads > 1 && summed > elapsed) {
      for (LabelResult& trial : trials) {
        for (size_t k = start.timings_ms.size(); k < trial.timings_ms.size(); ++k) {
          trial.timings_ms[k].second *= elapsed / summed;
        }
      }
    }
  }
  std::optional<LabelResult> best;
  SubjectInfo::UpFit best_fit;
  bool best_first = false;
  for (int i = 0; i < num_candidates; ++i) {
    SubjectInfo::UpFit fit;
    const bool is_first = i == 0;
    if (!record(candidates[i], errors[i], trials[i], &fit)) continue;
    if (!best || better(fit, is_first, best_fit, best_first)) {
      best = std::move(trials[i]);
      best_fit = fit;
      best_first = is_first;
    }
  }
  if (!best) throw std::invalid_argument(first_error);
  // The fits tell the head's end from the feet's, but hardly a tilt: under
  // an up 30-60 degrees off a body's, the up prior still admits the right
  // labels and the fit costs as much (on the real corpus tilted by 20-30
  // degrees, the least cost's up was a median 25 and up to 70 degrees off
  // the truth). The trunk of that fit, from the crotch's vertex (or the
  // feet's, where the crotch was deleted) to the torso's, was a median 4
  // and at most 25 degrees off: it is the up, or
  // the coordinate axis within kSnapUpDegrees of it (exporters' frames), and
  // the stages run once more under it unless it is the up already; kept
  // unless its fit is of a worse kind (poor, or on ground contacts) or
  // costs more than kTrunkUpMargin more (a trunk of wrong labels). Up to
  // three times, as the trunk of a fit under a better up is nearer the
  // body's.
  for (int round = 0; round < 3; ++round) {
    // The crotch's vertex, or where the model deleted it (contracted into
    // the torso), between the feet found.
    const PartLabel* torso = best->Find("torso");
    const PartLabel* crotch = best->Find("crotch");
    std::optional<Eigen::Vector3d> bottom;
    if (crotch && crotch->found) {
      bottom = crotch->position;
    } else {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int feet = 0;
      for (const char* name : {"left_foot", "right_foot"}) {
        const PartLabel* foot = best->Find(name);
        if (foot && foot->found) {
          sum += foot->position;
          ++feet;
        }
      }
      if (feet > 0) bottom = sum / feet;
    }
    if (!torso || !torso->found || !bottom || !((torso->position - *bottom).norm() > 0)) break;
    Eigen::Vector3d trunk = (torso->position - *bottom).normalized();
    int axis = 0;
    trunk.cwiseAbs().maxCoeff(&axis);
    if (std::abs(trunk[axis]) > std::cos(kSnapUpDegrees * M_PI / 180.0)) {
      trunk = Eigen::Vector3d::Unit(axis) * (trunk[axis] > 0 ? 1.0 : -1.0);
    }
    if (trunk.dot(best->subject.up) >= std::cos(1.0 * M_PI / 180.0)) break;
    LabelResult trial;
    SubjectInfo::UpFit fit;
    if (!label_under(trunk, &trial, &fit) || kind(best_fit) < kind(fit) ||
        fit.relative_cost > best_fit.relative_cost + kTrunkUpMargin) {
      break;
    }
    best = std::move(trial);
    best_fit = fit;
  }
  SubjectInfo& subject = best->subject;
  subject.up_source = "estimated";
  subject.up_fits = fits;
  // The runner-up: the best fit under an up far from the winner's; the
  // estimate is uncertain when it is of the same kind (poor or not, on
  // ground contacts or not) and within kUpAmbiguousMargin.
  const double same = std::cos(kOtherUpDegrees * M_PI / 180.0);
  std::optional<SubjectInfo::UpFit> runner_up;
  for (const SubjectInfo::UpFit& fit : fits) {
    if (fit.up.dot(subject.up) > same) continue;
    if (!runner_up || key(fit) < key(*runner_up)) runner_up = fit;
  }
  if (runner_up) {
    subject.up_runner_up = runner_up->up;
    subject.up_runner_up_relative_cost = runner_up->relative_cost;
    subject.up_ambiguous = runner_up->poor_fit == best_fit.poor_fit &&
                           runner_up->ground_contacts == best_fit.ground_contacts &&
                           runner_up->relative_cost - best_fit.relative_cost < kUpAmbiguousMargin;
  }
  // The stages after the skeleton took the time of all the trials.
  best->timings_ms.resize(start.timings_ms.size());
  for (const char* stage : {"tree", "align", "labels"}) {
    best->timings_ms.push_back({stage, stage_ms[stage]});
  }
  *result = std::move(*best);
}

}  // namespace

namespace {

LabelResult StartResult(const std::string& source, const std::string& kind,
                        const LabelOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("options: " + why);
  LabelResult result;
  result.source = source;
  result.input_kind = kind;
  result.options = options;
  if (options.height) result.subject.height = *options.height;
  return result;
}

}  // namespace

LabelResult LabelSilhouettes(const SilhouetteSet& set, const std::string& source,
                             const LabelOptions& options) {
  LabelResult result = StartResult(source, "silhouettes", options);
  if (options.up) {
    result.subject.up = *options.up;
    result.subject.up_source = "given";
  } else if (set.cameras.up) {
    result.subject.up = *set.cameras.up;
    result.subject.up_source = "camera file";
  } else {
    // Estimated, trying first the cameras' mean image up (-y of each
    // camera's image, in the world: cameras are mostly mounted upright).
    Eigen::Vector3d image_up = Eigen::Vector3d::Zero();
    for (const Camera& camera : set.cameras.cameras) {
      image_up -= camera.camera_from_world_rotation.row(1).transpose();
    }
    result.subject.up = image_up.norm() > 1e-9 ? image_up.normalized() : Eigen::Vector3d::UnitY();
    result.subject.up_source = "estimated";
  }
  const auto start = Clock::now();
  HullOptions hull_options = options.hull;
  hull_options.extract_surface = true;
  hull_options.num_threads = options.num_threads;
  HullResult hull;
  try {
    hull = CarveVisualHull(set.cameras, set.masks, hull_options);
  } catch (const std::invalid_argument& error) {
    throw std::invalid_argument(source + ": visual hull: " + error.what());
  }
  result.timings_ms.push_back({"hull", MillisecondsSince(start)});
  result.hull = hull.mesh;
  result.hull_surface_offset = hull.surface_offset;
  result.hull_uncovered_fraction = hull.uncovered_fraction;  // set when checked
  LabelFromMesh(hull.mesh, options, &result);
  return result;
}

LabelResult LabelMesh(const TriangleMesh& mesh, const std::string& source,
                      const LabelOptions& options) {
  LabelResult result = StartResult(source, "mesh", options);
  result.subject.up = options.up ? *options.up : Eigen::Vector3d::UnitY();
  result.subject.up_source = options.up ? "given" : "estimated";
  if (options.up && !options.height) {
    result.subject.height = ExtentAlong(mesh.vertices, result.subject.up);
    result.subject.height_estimated = true;
  }
  const auto start = Clock::now();
  result.preparation = PrepareMeshForSkeleton(mesh, source, options.mesh_prep);
  result.timings_ms.push_back({"prepare", MillisecondsSince(start)});
  LabelFromMesh(result.preparation->mesh, options, &result);
  return result;
}

CameraSet RingAroundMesh(const TriangleMesh& mesh, const Eigen::Vector3d& up,
                         int num_cameras, int width, int height) {
  if (mesh.NumVertices() == 0) throw std::invalid_argument("RingAroundMesh: empty mesh");
  const Eigen::Vector3d u = up.normalized();
  const Eigen::Vector3d lo = mesh.vertices.colwise().minCoeff().transpose();
  const Eigen::Vector3d hi = mesh.vertices.colwise().maxCoeff().transpose();
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double radius = std::max(0.5 * (hi - lo).norm(), 1e-9);
  RigOptions rig;
  rig.cameras = num_cameras;
  rig.width = width;
  rig.height_px = height;
  rig.fov_degrees = 60.0;
  const double half_fov_x = 0.5 * rig.fov_degrees * M_PI / 180.0;
  const double half_fov_y = std::atan(std::tan(half_fov_x) * height / width);
  const double distance = 1.05 * radius / std::sin(std::min(half_fov_x, half_fov_y));
  const double elevation = 30.0 * M_PI / 180.0;
  rig.radius = distance * std::cos(elevation);
  rig.height = centre.dot(u) + distance * std::sin(elevation);
  rig.target = centre;
  rig.up = u;
  return MakeRing(rig);
}

}  // namespace poseinit

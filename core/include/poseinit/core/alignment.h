// Copyright poseinit authors. The homeomorphic alignment with cuts
// (Raynal, Biri, Couprie), computed exactly as shared/docs/alignment-spec.md
// defines it.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "poseinit/core/weighted_tree.h"

namespace poseinit {

/// Which trees are rooted (pattern first, data second); see the spec.
enum class AlignmentMode { kRooted, kRootedUnrooted, kUnrootedRooted, kUnrooted };

/// The edge cost g(a, b).
enum class CostFunction {
  kAbs,      ///< |a - b| (a metric; the default)
  kSquared,  ///< (a - b)^2
};

/// "rooted", "rooted-unrooted", "unrooted-rooted", "unrooted".
std::string ToString(AlignmentMode mode);
/// "abs", "squared".
std::string ToString(CostFunction cost);
/// Parses the names above; false (and `*mode` untouched) when unknown.
bool ParseAlignmentMode(const std::string& name, AlignmentMode* mode);
bool ParseCostFunction(const std::string& name, CostFunction* cost);
/// All four modes, in the order of the spec's table.
const std::vector<AlignmentMode>& AllAlignmentModes();
/// True when the mode roots the pattern (resp. the data) at its own root.
bool PatternIsRooted(AlignmentMode mode);
bool DataIsRooted(AlignmentMode mode);

/// g(a, b) for the cost function.
inline double EdgeCost(CostFunction cost, double a, double b) {
  const double d = a - b;
  return cost == CostFunction::kAbs ? (d < 0 ? -d : d) : d * d;
}

/// An undirected edge named by its two vertex ids.
using EdgeIds = std::array<int, 2>;

/// One edge of the pattern kernel P' matched to one edge of S'.
struct AlignmentMatch {
  /// The original pattern edges merged into the kernel edge, top to bottom.
  std::vector<EdgeIds> pattern_edges;
  /// The original data edges merged into its image, top to bottom.
  std::vector<EdgeIds> data_edges;
  /// g(sum of pattern weights, sum of data weights).
  double cost = 0.0;
};

/// An alignment with its certificate (the spec's JSON, as a struct).
struct Alignment {
  AlignmentMode mode = AlignmentMode::kRootedUnrooted;
  CostFunction cost = CostFunction::kAbs;
  /// The alignment's cost: eta_cut(P, D) when produced by Aligner.
  double distance = 0.0;
  /// Roots (vertex ids) of the rooted alignment that gave `distance`.
  int pattern_root = 0;
  int data_root = 0;
  /// The vertex set (ids) of the cut S, ascending.
  std::vector<int> kept_data_vertices;
  /// XP and XS.
  std::vector<EdgeIds> deleted_pattern_edges;
  std::vector<EdgeIds> deleted_data_edges;
  /// One entry per edge of P'.
  std::vector<AlignmentMatch> matches;
  /// Pattern vertex id -> data vertex id, for the pattern vertices that
  /// belong to a vertex of P' (merged-away vertices have no entry).
  std::map<int, int> vertex_map;
};

/// Pairs of vertices that an alignment must not match, for the second-best
/// alignments of a confidence margin ("no hand on the data vertex that the
/// optimum gave a hand").
///
/// An alignment *maps* pattern vertex p to data vertex d when p belongs to a
/// vertex of P' (p is a key of the certificate's vertex_map) and d is the
/// top of that vertex's image: of the data vertices contracted into the
/// matched vertex of S', the one nearest data_root (for the image of the
/// root, data_root itself). That is the vertex Aligner reports in
/// vertex_map. Pattern vertices merged away (degree 2 after the deletions)
/// are mapped to nothing and so never violate a pair; a pattern vertex
/// contracted into another is mapped where that one is. A data vertex that
/// is contracted into an image below its top, cut away, or merged inside a
/// chain is not "mapped to" by any pattern vertex.
struct AlignmentConstraints {
  /// Each entry {p, d} is a pattern vertex id p and a data vertex id d:
  /// the alignment must not map p to d. Order and repeats do not matter.
  std::vector<std::array<int, 2>> forbidden;

  bool Empty() const { return forbidden.empty(); }
};

/// Options of the alignment.
struct AlignmentOptions {
  /// Which trees are rooted.
  AlignmentMode mode = AlignmentMode::kRootedUnrooted;
  /// The edge cost.
  CostFunction cost = CostFunction::kAbs;
  /// Upper bound on the pattern-side work (blob shapes and their subsets);
  /// patterns beyond it are refused rather than run for hours. The 7-vertex
  /// body model needs a few hundred.
  int max_pattern_states = 1 << 20;
  /// Largest tree (pattern or data) aligned, in vertices; a larger one is
  /// refused before any work, naming the tree, its count and this limit.
  /// Skeleton data trees have tens of vertices, the body model 7.
  int max_tree_vertices = kDefaultMaxTreeVertices;
  /// Upper bound on the data-side work of one alignment, in elementary steps
  /// (pattern chain ends x data chain ends, plus middle edges with the
  /// squared cost, plus the table work), counted in O(#data views) before
  /// the tables are built; beyond it the data tree is refused, naming it.
  /// About 1.3e9 steps run in a second; the body model into a 1,000-vertex
  /// unrooted star takes 3.4e8 steps, into a skeleton's tree far fewer.
  double max_alignment_work = kDefaultMaxAlignmentWork;

  static constexpr int kDefaultMaxTreeVertices = 5000;
  static constexpr double kDefaultMaxAlignmentWork = 1.5e9;

  bool Check(std::string* why = nullptr) const;
};

/// Computes eta_cut(pattern, data) and an optimal alignment by dynamic
/// programming. The pattern side is prepared once in the constructor and
/// reused for every data tree, so keep one Aligner per pattern; it also
/// keeps its work space between calls (not thread-safe: one per thread).
///
/// Throws std::invalid_argument when a tree is not a tree, when a rooted
/// side has no root, or when the pattern exceeds max_pattern_states.
class Aligner {
 public:
  Aligner(const WeightedTree& pattern, const AlignmentOptions& options);
  ~Aligner();
  Aligner(Aligner&&) noexcept;
  Aligner& operator=(Aligner&&) noexcept;

  /// The optimal alignment of the pattern into `data`, with certificate.
  /// `data_source` names the data tree in error messages.
  Alignment Align(const WeightedTree& data,
                  const std::string& data_source = "data tree");
  /// Only eta_cut(pattern, data), without the certificate.
  double Distance(const WeightedTree& data,
                  const std::string& data_source = "data tree");

  /// The least-cost alignment among those that map no pattern vertex to a
  /// data vertex it is forbidden with (see AlignmentConstraints), with its
  /// certificate (in `vertex_map`, each value is the top of the image, so
  /// no forbidden pair appears there). With no pairs this is Align(data).
  ///
  /// When no alignment satisfies the constraints (e.g. rooted mode with
  /// {pattern root, data root} forbidden: the roots are always matched),
  /// returns an Alignment with `distance` = +infinity, `mode` and `cost`
  /// set, the two roots set to the trees' own roots on the rooted sides
  /// (else to their first vertices) and every list and map empty; such a
  /// result is not a certificate (CheckAlignment rejects it).
  ///
  /// Throws std::invalid_argument, naming them, when a pair names a pattern
  /// vertex id that is not in the pattern or a data vertex id that is not
  /// in `data`; and as Align(data) for bad trees.
  Alignment Align(const WeightedTree& data,
                  const AlignmentConstraints& constraints,
                  const std::string& data_source = "data tree");
  /// The cost of the alignment above: +infinity when none exists. Throws as
  /// the constrained Align.
  double Distance(const WeightedTree& data,
                  const AlignmentConstraints& constraints,
                  const std::string& data_source = "data tree");

  const AlignmentOptions& Options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One-shot convenience: Aligner(pattern, options).Align(data).
Alignment AlignTrees(const WeightedTree& pattern, const WeightedTree& data,
                     const AlignmentOptions& options);

/// Sum of g(w, 0) over the pattern's edges: the cost of deleting all of it,
/// an upper bound of eta_cut.
double TotalDeletionCost(const WeightedTree& pattern, CostFunction cost);

}  // namespace poseinit

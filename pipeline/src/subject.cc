// Copyright poseinit authors.
#include "poseinit/pipeline/subject.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "poseinit/core/disjoint_sets.h"

namespace poseinit {

double ExtentAlong(const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& points,
                   const Eigen::Vector3d& direction) {
  if (!(direction.norm() > 0)) throw std::invalid_argument("ExtentAlong: zero direction");
  if (points.rows() == 0) return 0.0;
  const Eigen::VectorXd along = points * direction.normalized();
  return along.maxCoeff() - along.minCoeff();
}

Eigen::Vector3d ToEigen(const std::array<double, 3>& p) { return {p[0], p[1], p[2]}; }

namespace {

// The part of `v` across unit vector `u` (horizontal, for u = up).
Eigen::Vector3d Across(const Eigen::Vector3d& v, const Eigen::Vector3d& u) {
  return v - v.dot(u) * u;
}

// The point `length` along `polyline` from its first point (the last point
// when the polyline is shorter).
Eigen::Vector3d PointAlong(const std::vector<Eigen::Vector3d>& polyline, double length) {
  double walked = 0.0;
  for (size_t i = 1; i < polyline.size(); ++i) {
    const double step = (polyline[i] - polyline[i - 1]).norm();
    if (walked + step >= length && step > 0) {
      const double t = (length - walked) / step;
      return polyline[i - 1] + t * (polyline[i] - polyline[i - 1]);
    }
    walked += step;
  }
  return polyline.back();
}

// Breadth-first from vertex index `from` of `tree`: for each vertex index,
// the vertex it was reached from (`from` for itself, -1 when not connected)
// and the edge index it was reached by (-1 for `from` and the unconnected).
struct ParentsTowards {
  ParentsTowards(const SkeletonTree& tree, int from)
      : vertex(tree.tree.NumVertices(), -1), edge(tree.tree.NumVertices(), -1) {
    const std::vector<std::vector<TreeNeighbor>> adjacency = tree.tree.Adjacency();
    vertex[from] = from;
    std::vector<int> queue = {from};
    for (size_t q = 0; q < queue.size(); ++q) {
      for (const TreeNeighbor& next : adjacency[queue[q]]) {
        if (vertex[next.vertex] >= 0) continue;
        vertex[next.vertex] = queue[q];
        edge[next.vertex] = next.edge;
        queue.push_back(next.vertex);
      }
    }
  }
  std::vector<int> vertex;
  std::vector<int> edge;
};

// The skeleton path of `tree` from vertex index `from` to index `to`, the
// polylines of its edges end to end (repeated junction points kept); the
// vertex alone when from == to.
std::vector<Eigen::Vector3d> PathPolyline(const SkeletonTree& tree, int from, int to,
                                          const char* caller) {
  const int n = tree.tree.NumVertices();
  if (from < 0 || from >= n || to < 0 || to >= n) {
    throw std::invalid_argument(std::string(caller) + ": vertex index outside [0, " +
                                std::to_string(n) + ")");
  }
  const ParentsTowards parents(tree, from);
  const std::vector<int>& came_from = parents.vertex;
  const std::vector<int>& came_by = parents.edge;
  std::vector<Eigen::Vector3d> path;
  for (int v = to; v != from && came_from[v] >= 0; v = came_from[v]) {
    const TreeEdge& edge = tree.tree.Edge(came_by[v]);
    std::vector<Eigen::Vector3d> polyline = tree.polylines[came_by[v]];
    // Oriented from v back towards `from`.
    if (tree.tree.IndexOf(edge.u) != v) std::reverse(polyline.begin(), polyline.end());
    path.insert(path.end(), polyline.begin(), polyline.end());
  }
  std::reverse(path.begin(), path.end());
  if (path.empty()) {
    const TreeVertex& vertex = tree.tree.Vertex(from);
    path.push_back(vertex.position ? ToEigen(*vertex.position) : Eigen::Vector3d::Zero());
  }
  return path;
}

// The vertices that share an edge with each of the `n` vertices (repeated
// once per face); throws std::invalid_argument naming `caller` for a face
// index outside [0, n).
std::vector<std::vector<int>> MeshNeighbours(
    int n, const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>& faces,
    const char* caller) {
  std::vector<std::vector<int>> neighbours(n);
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = faces(f, k);
      const int b = faces(f, (k + 1) % 3);
      if (a < 0 || a >= n || b < 0 || b >= n) {
        throw std::invalid_argument(std::string(caller) + ": face " + std::to_string(f) +
                                    " has a vertex index outside [0, " + std::to_string(n) +
                                    ")");
      }
      neighbours[a].push_back(b);
      neighbours[b].push_back(a);
    }
  }
  return neighbours;
}

}  // namespace

FacingEstimate EstimateFacingFromFeet(
    const SkeletonTree& tree, const std::vector<int>& foot_vertices,
    const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& mesh_vertices,
    const Eigen::Vector3d& up, double height) {
  FacingEstimate estimate;
  const Eigen::Vector3d u = up.normalized();
  if (mesh_vertices.rows() == 0 || !(height > 0)) return estimate;
  const Eigen::VectorXd along = mesh_vertices * u;
  const double floor = along.minCoeff();
  const auto height_of = [&](const Eigen::Vector3d& p) { return p.dot(u) - floor; };

  // The ankle of each foot: the first point of its chain, from the leaf,
  // at least kAnkle above the floor.
  // Fractions of the height.
  constexpr double kAnkle = 0.05;
  constexpr double kFoot = 0.04;
  constexpr double kLeg = 0.10;
  constexpr double kSlice = 0.02;
  constexpr double kLegRadius = 0.05;
  constexpr double kAbove = 0.15;
  constexpr double kGround = 0.05;
  constexpr double kReach = 0.15;
  constexpr double kSpur = 0.1;
  std::vector<Eigen::Vector3d> ankles;
  std::vector<std::vector<Eigen::Vector3d>> chains;  // from the leaf
  std::vector<double> leaf_heights;
  for (const int foot : foot_vertices) {
    if (foot < 0 || foot >= tree.tree.NumVertices() || !tree.tree.Vertex(foot).position) continue;
    const int foot_id = tree.tree.Vertex(foot).id;  // edges name their ends by id
    // The foot's edge: its only one, or, for a foot on a junction whose
    // other edges are spurs (a toe or heel branch that the alignment cut),
    // its longest.
    int edge_index = -1;
    int degree = 0;
    double longest = -1.0;
    double second = -1.0;
    for (int e = 0; e < tree.tree.NumEdges(); ++e) {
      const TreeEdge& edge = tree.tree.Edge(e);
      if (edge.u != foot_id && edge.v != foot_id) continue;
      ++degree;
      if (edge.weight > longest) {
        second = longest;
        longest = edge.weight;
        edge_index = e;
      } else {
        second = std::max(second, edge.weight);
      }
    }
    if (degree == 0 || (degree > 1 && second > kSpur * height) ||
        edge_index >= static_cast<int>(tree.polylines.size())) {
      continue;
    }
    std::vector<Eigen::Vector3d> polyline = tree.polylines[edge_index];
    if (polyline.empty()) continue;
    if (tree.tree.Edge(edge_index).v == foot_id) std::reverse(polyline.begin(), polyline.end());
    Eigen::Vector3d ankle = polyline.back();
    for (const Eigen::Vector3d& p : polyline) {
      if (height_of(p) >= kAnkle * height) {
        ankle = p;
        break;
      }
    }
    ankles.push_back(ankle);
    chains.push_back(polyline);
    leaf_heights.push_back(height_of(polyline.front()));
  }
  if (ankles.empty()) return estimate;
  const double lowest = *std::min_element(leaf_heights.begin(), leaf_heights.end());
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double total_length = 0.0;
  for (size_t f = 0; f < ankles.size(); ++f) {
    // A foot swinging off the ground points anywhere.
    if (leaf_heights[f] > lowest + kGround * height) continue;
    // The foot's own mesh vertices: within reach of this ankle, nearer to
    // it than to the other ankles, not far above it.
    std::vector<Eigen::Vector3d> own;
    double low = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < mesh_vertices.rows(); ++i) {
      const Eigen::Vector3d p = mesh_vertices.row(i).transpose();
      if (height_of(p) > height_of(ankles[f]) + kAbove * height) continue;
      const double distance = Across(p - ankles[f], u).norm();
      if (distance > kReach * height) continue;
      bool nearest = true;
      for (size_t g = 0; g < ankles.size() && nearest; ++g) {
        nearest = g == f || Across(p - ankles[g], u).norm() >= distance;
      }
      if (!nearest) continue;
      own.push_back(p);
      low = std::min(low, height_of(p));
    }
    // The foot: up to kFoot above its lowest point (flat, on its heel or
    // on its toes). The leg: where the skeleton's chain, followed down from
    // the body, first comes within kLeg of that point (the shin, above any
    // raised toes or heel). A foot reaches further forward (toes) than back
    // (heel), so the foot's centroid lies ahead of the leg, however it is
    // pitched.
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    std::vector<Eigen::Vector3d> sole;
    for (const Eigen::Vector3d& p : own) {
      if (height_of(p) - low > kFoot * height) continue;
      centroid += p;
      sole.push_back(p);
    }
    if (sole.empty()) continue;
    const int count = static_cast<int>(sole.size());
    // The sole's length: its extent along its principal horizontal axis.
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const Eigen::Vector3d& p : sole) {
      const Eigen::Vector3d q = Across(p - centroid / count, u);
      scatter += q * q.transpose();
    }
    const Eigen::Vector3d axis =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors().col(2);
    double first = std::numeric_limits<double>::infinity();
    double last = -first;
    for (const Eigen::Vector3d& p : sole) {
      first = std::min(first, p.dot(axis));
      last = std::max(last, p.dot(axis));
    }
    Eigen::Vector3d origin = ankles[f];
    const std::vector<Eigen::Vector3d>& chain = chains[f];
    for (size_t i = chain.size() - 1; i > 0; --i) {
      const double top = height_of(chain[i]) - low - kLeg * height;
      const double bottom = height_of(chain[i - 1]) - low - kLeg * height;
      if (top >= 0 && bottom < 0) {
        origin = chain[i] + top / (top - bottom) * (chain[i - 1] - chain[i]);
        break;
      }
    }
    // The leg's cross-section there: the mesh vertices of that slice near
    // the chain.
    Eigen::Vector3d section = Eigen::Vector3d::Zero();
    int section_count = 0;
    for (const Eigen::Vector3d& p : own) {
      const double above = height_of(p) - low;
      if (std::abs(above - kLeg * height) > kSlice * height) continue;
      if (Across(p - origin, u).norm() > kLegRadius * height) continue;
      section += p;
      ++section_count;
    }
    if (section_count > 0) origin = section / section_count;
    const Eigen::Vector3d direction = Across(centroid / count - origin, u);
    sum += direction;
    total_length += direction.norm();
    estimate.longest_sole = std::max(estimate.longest_sole, last - first);
  }
  if (!(total_length > 0) || !(sum.norm() > 1e-9 * height)) return FacingEstimate();
  estimate.found = true;
  estimate.facing = sum.normalized();
  estimate.agreement = std::min(1.0, sum.norm() / total_length);
  return estimate;
}

std::vector<int> LeavesNearCuts(const SkeletonTree& tree, double distance) {
  std::vector<int> leaves;
  if (tree.cuts.empty()) return leaves;
  const std::vector<std::vector<TreeNeighbor>> adjacency = tree.tree.Adjacency();
  for (int i = 0; i < tree.tree.NumVertices(); ++i) {
    const TreeVertex& vertex = tree.tree.Vertex(i);
    if (adjacency[i].size() != 1 || !vertex.position) continue;
    const Eigen::Vector3d p = ToEigen(*vertex.position);
    for (const Eigen::Vector3d& cut : tree.cuts) {
      if ((p - cut).norm() < distance) {
        leaves.push_back(vertex.id);
        break;
      }
    }
  }
  return leaves;
}

namespace {

// FindPeaks on the mesh's vertex neighbours (MeshNeighbours).
std::vector<ShapePeak> PeaksOf(
    const CurveSkeleton& skeleton,
    const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& vertices,
    const std::vector<std::vector<int>>& neighbours, const Eigen::Vector3d& up, double height,
    double min_prominence) {
  const int n = static_cast<int>(vertices.rows());
  std::vector<ShapePeak> peaks;
  if (n == 0) return peaks;
  // Prominence by a sweep from the top down: each vertex joins the regions
  // of its neighbours already swept; where two regions meet, the one with
  // the lower summit ends there, its summit's prominence the drop to here.
  const Eigen::VectorXd h = vertices * up.normalized();
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&h](int a, int b) { return h[a] > h[b]; });
  std::vector<int> rank(n);  // place in the sweep: ties in height broken by it
  for (int i = 0; i < n; ++i) rank[order[i]] = i;
  std::vector<int> parent(n, -1);
  std::vector<int> summit(n, -1);
  std::vector<double> prominence(n, -1.0);
  const auto find = [&parent](int x) { return FindRoot(parent, x); };
  for (const int v : order) {
    parent[v] = v;
    summit[v] = v;
    for (const int w : neighbours[v]) {
      if (parent[w] < 0) continue;  // not swept yet
      const int a = find(v);
      const int b = find(w);
      if (a == b) continue;
      const int lower = rank[summit[a]] > rank[summit[b]] ? a : b;
      const int higher = lower == a ? b : a;
      if (summit[lower] != v) prominence[summit[lower]] = h[summit[lower]] - h[v];
      parent[lower] = higher;
    }
  }
  prominence[order.front()] = h[order.front()] - h[order.back()];
  std::vector<int> owner(n, -1);
  for (size_t s = 0; s < skeleton.mesh_vertices.size() && s < skeleton.positions.size() &&
                     s < skeleton.radius.size();
       ++s) {
    for (const int m : skeleton.mesh_vertices[s]) {
      if (m >= 0 && m < n) owner[m] = static_cast<int>(s);
    }
  }
  for (int v = 0; v < n; ++v) {
    if (owner[v] < 0 || (v != order.front() && prominence[v] < min_prominence)) continue;
    ShapePeak peak;
    peak.vertex = v;
    peak.point = vertices.row(v).transpose();
    peak.prominence = prominence[v];
    peak.at = skeleton.positions[owner[v]];
    peak.at_radius = skeleton.radius[owner[v]];
    const Eigen::Vector3d inward = peak.at - peak.point;
    const double gap = inward.norm();
    peak.leaf = peak.point;
    if (gap > 0) peak.leaf += std::min(kPeakInset * height, 0.5 * gap) / gap * inward;
    peaks.push_back(peak);
  }
  std::stable_sort(peaks.begin(), peaks.end(), [](const ShapePeak& a, const ShapePeak& b) {
    return a.prominence > b.prominence;
  });
  return peaks;
}

}  // namespace

std::vector<ShapePeak> FindPeaks(
    const CurveSkeleton& skeleton,
    const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& vertices,
    const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>& faces, const Eigen::Vector3d& up,
    double height, double min_prominence) {
  const int n = static_cast<int>(vertices.rows());
  return PeaksOf(skeleton, vertices, MeshNeighbours(n, faces, "FindPeaks"), up, height,
                 min_prominence);
}

std::vector<int> LeavesReachingAny(const SkeletonTree& tree,
                                   const std::vector<Eigen::Vector3d>& points, double height) {
  std::vector<int> reaching;
  const std::vector<std::vector<TreeNeighbor>> adjacency = tree.tree.Adjacency();
  const std::set<int> added(tree.added_leaves.begin(), tree.added_leaves.end());
  for (int i = 0; i < tree.tree.NumVertices(); ++i) {
    const TreeVertex& vertex = tree.tree.Vertex(i);
    if (adjacency[i].size() != 1 || !vertex.position) continue;
    double reach = i < static_cast<int>(tree.radius.size()) ? tree.radius[i] : 0.0;
    if (added.count(vertex.id)) reach = std::max(reach, kPeakInset * height);
    for (const Eigen::Vector3d& point : points) {
      if ((ToEigen(*vertex.position) - point).norm() <= reach + 0.03 * height) {
        reaching.push_back(vertex.id);
        break;
      }
    }
  }
  return reaching;
}

bool AddPeakLeaf(const ShapePeak& peak, double height, SkeletonTree* tree) {
  if (tree->tree.NumEdges() == 0 || !LeavesReachingAny(*tree, {peak.point}, height).empty()) {
    return false;
  }
  *tree = WithLeafAt(*tree, peak.at, peak.at_radius, peak.leaf, 0.0);
  return true;
}

std::vector<ShapePeak> FindGroundContacts(
    const CurveSkeleton& skeleton,
    const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& vertices,
    const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>& faces, const Eigen::Vector3d& up,
    double height, double min_prominence) {
  const Eigen::Vector3d u = up.normalized();
  const int n = static_cast<int>(vertices.rows());
  const std::vector<std::vector<int>> neighbours = MeshNeighbours(n, faces, "FindGroundContacts");
  std::vector<ShapePeak> contacts =
      PeaksOf(skeleton, vertices, neighbours, -u, height, min_prominence);
  const Eigen::VectorXd h = vertices * u;
  for (ShapePeak& contact : contacts) {
    // The sole: the vertices joined to the trough through vertices at most
    // kSoleHeight x height above it.
    const int trough = contact.vertex;
    const double top = h[trough] + kSoleHeight * height;
    std::vector<int> sole = {trough};
    std::vector<bool> seen(n, false);
    seen[trough] = true;
    for (size_t i = 0; i < sole.size(); ++i) {
      for (const int w : neighbours[sole[i]]) {
        if (seen[w] || h[w] > top) continue;
        seen[w] = true;
        sole.push_back(w);
      }
    }
    // The largest ball resting on the sole: at a sole vertex p, the ball of
    // centre p + r up holds no vertex q inside when r <= |p - q|^2 / (2
    // (q - p).up) for every q above p (none lower can be inside).
    double best_radius = -1.0;
    for (const int p : sole) {
      const Eigen::Vector3d at = vertices.row(p).transpose();
      double radius = 0.5 * height;
      for (int q = 0; q < n; ++q) {
        const double rise = h[q] - h[p];
        if (rise <= 0) continue;
        radius = std::min(radius, (vertices.row(q).transpose() - at).squaredNorm() / (2 * rise));
      }
      if (radius > best_radius) {
        best_radius = radius;
        contact.leaf = at + radius * u;
      }
    }
    contact.leaf_radius = best_radius;
  }
  return contacts;
}

std::vector<int> AddGroundContactLeaves(const std::vector<ShapePeak>& contacts,
                                        const Eigen::Vector3d& at, double at_radius,
                                        SkeletonTree* tree) {
  std::vector<int> added;
  if (tree->tree.NumEdges() == 0) return added;
  for (const ShapePeak& contact : contacts) {
    *tree = WithLeafAt(*tree, at, at_radius, contact.leaf, contact.leaf_radius);
    added.push_back(tree->added_leaves.back());
  }
  return added;
}

Eigen::Vector3d CutLeafPosition(const SkeletonTree& tree, int leaf, int torso,
                                double cut_distance) {
  const std::vector<Eigen::Vector3d> path = PathPolyline(tree, leaf, torso, "CutLeafPosition");
  const TreeVertex& vertex = tree.tree.Vertex(leaf);
  const std::vector<int> near = LeavesNearCuts(tree, cut_distance);
  if (std::find(near.begin(), near.end(), vertex.id) != near.end() &&
      leaf < static_cast<int>(tree.radius.size())) {
    return PointAlong(path, tree.radius[leaf]);
  }
  return vertex.position ? ToEigen(*vertex.position) : path.front();
}

std::vector<int> SpursBesideCutLeaves(const SkeletonTree& tree, double cut_distance,
                                      double min_radius) {
  std::vector<int> spurs;
  const std::vector<int> near_ids = LeavesNearCuts(tree, cut_distance);
  if (near_ids.empty()) return spurs;
  const std::set<int> near(near_ids.begin(), near_ids.end());
  const WeightedTree& data = tree.tree;
  const std::vector<std::vector<TreeNeighbor>> adjacency = data.Adjacency();
  for (int i = 0; i < data.NumVertices(); ++i) {
    if (adjacency[i].size() != 1 || near.count(data.Vertex(i).id) ||
        i >= static_cast<int>(tree.radius.size()) || !(tree.radius[i] >= min_radius)) {
      continue;
    }
    const int junction = adjacency[i][0].vertex;
    for (const TreeNeighbor& sibling : adjacency[junction]) {
      if (sibling.vertex != i && adjacency[sibling.vertex].size() == 1 &&
          near.count(data.Vertex(sibling.vertex).id)) {
        spurs.push_back(data.Vertex(i).id);
        break;
      }
    }
  }
  return spurs;
}

LegsFacing FacingFromFeetAndKnees(const FacingEstimate& feet, int num_feet,
                                  const Eigen::Vector3d& knees, double height) {
  // Fractions of the height.
  constexpr double kFootReach = 0.04;
  constexpr double kShortSole = 0.08;
  constexpr double kBentKnees = 0.02;
  LegsFacing legs;
  legs.estimate = feet;
  legs.knees_over_feet = feet.found && feet.longest_sole < kShortSole * height &&
                         knees.norm() >= kBentKnees * height && feet.facing.dot(knees) < 0;
  Eigen::Vector3d combined = knees;
  if (feet.found && !legs.knees_over_feet) combined += feet.facing * kFootReach * height * num_feet;
  if (combined.norm() > 1e-9 * height) {
    legs.estimate.facing = combined.normalized();
    legs.estimate.found = true;
  }
  return legs;
}

int BranchVertex(const SkeletonTree& tree, int from, int a, int b) {
  const int n = tree.tree.NumVertices();
  for (const int v : {from, a, b}) {
    if (v < 0 || v >= n) {
      throw std::invalid_argument("BranchVertex: vertex index outside [0, " + std::to_string(n) +
                                  ")");
    }
  }
  const std::vector<int> parent = ParentsTowards(tree, from).vertex;
  std::vector<bool> on_path(n, false);  // from `a` back to `from`
  for (int v = a; parent[v] >= 0; v = parent[v]) {
    on_path[v] = true;
    if (v == from) break;
  }
  for (int v = b; parent[v] >= 0; v = parent[v]) {
    if (on_path[v]) return v;
    if (v == from) break;
  }
  return from;  // not connected: the paths part at the start
}

Eigen::Vector3d PointsAlongPath(const SkeletonTree& tree, int from, int to, double start,
                                double end) {
  const std::vector<Eigen::Vector3d> path = PathPolyline(tree, from, to, "PointsAlongPath");
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  constexpr int kSamples = 9;
  for (int i = 0; i < kSamples; ++i) {
    sum += PointAlong(path, start + (end - start) * i / (kSamples - 1));
  }
  return sum / kSamples;
}

Eigen::Vector3d KneeBend(const SkeletonTree& tree, int crotch, int foot,
                         const Eigen::Vector3d& up, double height) {
  const std::vector<Eigen::Vector3d> path = PathPolyline(tree, crotch, foot, "KneeBend");
  std::vector<double> along(path.size(), 0.0);
  for (size_t i = 1; i < path.size(); ++i) along[i] = along[i - 1] + (path[i] - path[i - 1]).norm();
  const double length = along.back();
  const double hip_at = 0.05 * height;
  const double ankle_at = length - 0.06 * height;
  if (!(ankle_at > hip_at + 0.2 * height)) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d hip = PointAlong(path, hip_at);
  const Eigen::Vector3d ankle = PointAlong(path, ankle_at);
  const Eigen::Vector3d chord = (ankle - hip).normalized();
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < path.size(); ++i) {
    if (along[i] <= hip_at || along[i] >= ankle_at) continue;
    const Eigen::Vector3d off = (path[i] - hip) - (path[i] - hip).dot(chord) * chord;
    if (off.norm() > best.norm()) best = off;
  }
  const Eigen::Vector3d u = up.normalized();
  return Across(best, u);
}

Eigen::Vector3d AnkleBend(const SkeletonTree& tree, int foot, int base, const Eigen::Vector3d& up,
                          double height) {
  // Fractions of the height, along the path from the toe.
  constexpr double kAnkle = 0.08;
  constexpr double kShin = 0.25;
  constexpr double kMinPath = 0.3;
  const std::vector<Eigen::Vector3d> path = PathPolyline(tree, foot, base, "AnkleBend");
  double length = 0.0;
  for (size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  if (!(height > 0) || length < kMinPath * height) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d toe = path.front();
  const Eigen::Vector3d ankle = PointAlong(path, kAnkle * height);
  const Eigen::Vector3d shin = PointAlong(path, kShin * height);
  return Across((toe - shin).cross(ankle - shin), up.normalized());
}

Eigen::Vector3d FacingAcrossHips(const SkeletonTree& tree, int crotch, int foot_a, int foot_b,
                                 int torso, const std::vector<int>& hands,
                                 const Eigen::Vector3d& up, double height,
                                 const Eigen::Vector3d& hint) {
  // Fractions of the height.
  constexpr double kStart = 0.04;
  constexpr double kEnd = 0.16;
  constexpr double kMinApart = 0.05;
  constexpr double kHandWeight = 3.0;
  const Eigen::Vector3d u = up.normalized();
  const Eigen::Vector3d across =
      Across(PointsAlongPath(tree, crotch, foot_a, kStart * height, kEnd * height) -
                 PointsAlongPath(tree, crotch, foot_b, kStart * height, kEnd * height),
             u);
  if (!(height > 0) || across.norm() < kMinApart * height) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d forward = u.cross(across).normalized();
  double vote = forward.dot(hint);
  for (const int hand : hands) {
    if (hand < 0) continue;
    const Eigen::Vector3d shoulder =
        PointsAlongPath(tree, torso, hand, kStart * height, kEnd * height);
    if (!tree.tree.Vertex(hand).position) continue;
    const Eigen::Vector3d reach = ToEigen(*tree.tree.Vertex(hand).position) - shoulder;
    vote += kHandWeight * forward.dot(Across(reach, u)) / height;
  }
  if (vote == 0) return Eigen::Vector3d::Zero();
  return vote > 0 ? forward : Eigen::Vector3d(-forward);
}

SideDecision DecideSides(const Eigen::Vector3d& first, const Eigen::Vector3d& second,
                         const Eigen::Vector3d& left, double scale) {
  SideDecision decision;
  const double across = (first - second).dot(left.normalized());
  decision.swap = across < 0;
  decision.margin = std::abs(across) / (scale > 0 ? scale : 1.0);
  return decision;
}

}  // namespace poseinit

// Copyright poseinit authors. The only translation unit that includes CGAL.
#include "poseinit/skeleton/mcf_skeleton.h"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Mean_curvature_flow_skeletonization.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <CGAL/version.h>

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace poseinit {
namespace mcf_internal {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;

// AMD ordering of a matrix whose pattern is already symmetric, as
// SimplicialLDLT passes it (Eigen's AMDOrdering first adds the transpose).
struct SymmetricAmdOrdering {
  using PermutationType = Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int>;
  template <typename MatrixType>
  void operator()(const MatrixType& matrix, PermutationType& permutation) const {
    Eigen::SparseMatrix<double, Eigen::ColMajor, int> pattern = matrix;  // AMD consumes it
    Eigen::internal::minimum_degree_ordering(pattern, permutation);
  }
};

// CGAL's default solver of the flow (Eigen_solver_traits<SimplicialLDLT>)
// solves A^T A x = A^T b by a sparse LDLT with AMD ordering, refactored at
// every iteration (the mesh changes). The same factorisation with fewer
// copies: A^T is formed once per iteration (not once for the product and
// once per right-hand side), A^T A goes straight into row-major storage
// (which Eigen's product sorts with one transposition instead of two; it is
// symmetric, so the factorisation reads it as it is), and the ordering skips
// the symmetrisation. Being our own type, it also makes the skeletonisation
// class below our own instantiation, whose members this file specialises.
class NormalEquationSolver {
 public:
  using Matrix = CGAL::Eigen_sparse_matrix<double>;
  using Vector = CGAL::Eigen_vector<double>;
  using NT = double;

  bool normal_equation_factor(const Matrix& a) {
    at_ = a.eigen_object().transpose();
    ata_ = at_ * a.eigen_object();
    ldlt_.compute(ata_);
    return ldlt_.info() == Eigen::Success;
  }

  bool normal_equation_solver(const Vector& b, Vector& x) {
    x.eigen_object() = ldlt_.solve(at_ * b.eigen_object());
    return ldlt_.info() == Eigen::Success;
  }

 private:
  using RowMajorMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor>;
  Eigen::SparseMatrix<double> at_;
  RowMajorMatrix ata_;
  Eigen::SimplicialLDLT<RowMajorMatrix, Eigen::Lower, SymmetricAmdOrdering> ldlt_;
};

using Skeletonization = CGAL::Mean_curvature_flow_skeletonization<Mesh, CGAL::Default,
                                                                  CGAL::Default,
                                                                  NormalEquationSolver>;
using Skeleton = Skeletonization::Skeleton;

}  // namespace mcf_internal
}  // namespace poseinit

// Faster versions of three steps of CGAL 5.5's flow, for our instantiation
// only (explicit specialisations of members; the rest is CGAL's). Each does
// what CGAL's does, in the same order, so the flow is the same:
//   - contract_geometry: CGAL builds an AABB tree of the meso-skeleton and
//     tests every pole for being inside twice per iteration (once for each
//     side of the linear system) and maps vertex ids to rows with a
//     std::map; here one tree and one test per pole, and a vector.
//   - compute_voronoi_pole (first iteration): CGAL's Delaunay
//     triangulation of the vertices uses exact constructions (Epeck) whose
//     circumcentres are then rounded to double; here the triangulation
//     uses exact predicates with inexact constructions (Epick), so it is
//     the same triangulation, and circumcentres are computed in double.
//   - split_flat_triangles: CGAL computes every triangle angle with acos
//     at each pass only to compare angles with each other and with the
//     threshold; here cosines are compared (acos is decreasing), NaN where
//     CGAL's acos would give NaN.
// They use CGAL's private members, so they are compiled for the 5.5 series
// only (checked against 5.5.1's header); other versions run CGAL's own.
#if CGAL_VERSION_NR >= 1050500000 && CGAL_VERSION_NR < 1050600000
namespace CGAL {

// Declared before any use, so that nothing instantiates CGAL's versions.
template <>
void poseinit::mcf_internal::Skeletonization::contract_geometry();
template <>
void poseinit::mcf_internal::Skeletonization::compute_voronoi_pole();
template <>
std::size_t poseinit::mcf_internal::Skeletonization::split_flat_triangles();
template <>
std::size_t poseinit::mcf_internal::Skeletonization::collapse_short_edges();

template <>
void poseinit::mcf_internal::Skeletonization::contract_geometry() {
  compute_edge_weight();
  const int nver = static_cast<int>(num_vertices(m_tmesh));
  int nrows = nver * 2;
  if (m_is_medially_centered) {
    nrows = nver * 3;
    if (!m_are_poles_computed) compute_voronoi_pole();
  }
  // Row of each vertex: its rank in the traversal (CGAL's update_vertex_id).
  std::vector<int> row(static_cast<std::size_t>(m_vertex_id_count), -1);
  std::vector<vertex_descriptor> order;
  order.reserve(static_cast<std::size_t>(nver));
  for (vertex_descriptor vd : vertices(m_tmesh)) {
    row[get(m_vertex_id_pmap, vd)] = static_cast<int>(order.size());
    order.push_back(vd);
  }

  // Left-hand side, in CGAL's order: the attraction rows, then the
  // Laplacian rows.
  SolverTraits::Matrix A(nrows, nver);
  std::vector<char> pole_term(static_cast<std::size_t>(nver), 0);
  {
    Side_of_triangle_mesh<mTriangleMesh, Traits> test_inside(m_tmesh);
    for (int i = 0; i < nver; ++i) {
      const vertex_descriptor vd = order[i];
      if (vd->is_fixed) {
        A.set_coef(i + nver, i, 1.0 / m_zero_TH, true);
        continue;
      }
      A.set_coef(i + nver, i, m_omega_H, true);
      if (m_is_medially_centered && static_cast<int>(get(m_vertex_id_pmap, vd)) < m_max_id &&
          test_inside(vd->pole) == CGAL::ON_BOUNDED_SIDE) {
        A.set_coef(i + nver * 2, i, m_omega_P, true);
        pole_term[i] = 1;
      }
    }
  }
  for (int i = 0; i < nver; ++i) {
    const vertex_descriptor vd = order[i];
    const double L = vd->is_fixed ? 0.0 : 1.0;
    double diagonal = 0;
    for (edge_descriptor ed : in_edges(vd, m_tmesh)) {
      const vertex_descriptor vj = source(ed, m_tmesh);
      const double wij = m_edge_weight[get(m_hedge_id_pmap, halfedge(ed, m_tmesh))] * 2.0;
      const int j = row[get(m_vertex_id_pmap, vj)];
      A.set_coef(i, j, wij * L, true);
      diagonal += -wij;
    }
    A.set_coef(i, i, diagonal, true);
  }

  // Right-hand side.
  SolverTraits::Vector X(nver), Bx(nrows);
  SolverTraits::Vector Y(nver), By(nrows);
  SolverTraits::Vector Z(nver), Bz(nrows);
  for (int i = 0; i < nver; ++i) {
    Bx[i] = 0;
    By[i] = 0;
    Bz[i] = 0;
  }
  for (int i = 0; i < nver; ++i) {
    const vertex_descriptor vd = order[i];
    const double oh = vd->is_fixed ? 1.0 / m_zero_TH : m_omega_H;
    const double op = pole_term[i] ? m_omega_P : 0.0;
    const Point& p = get(m_tmesh_point_pmap, vd);
    Bx[i + nver] = get_x(p) * oh;
    By[i + nver] = get_y(p) * oh;
    Bz[i + nver] = get_z(p) * oh;
    if (m_is_medially_centered) {
      Bx[i + nver * 2] = get_x(vd->pole) * op;
      By[i + nver * 2] = get_y(vd->pole) * op;
      Bz[i + nver * 2] = get_z(vd->pole) * op;
    }
  }

  m_solver.normal_equation_factor(A);
  m_solver.normal_equation_solver(Bx, X);
  m_solver.normal_equation_solver(By, Y);
  m_solver.normal_equation_solver(Bz, Z);

  for (int i = 0; i < nver; ++i) {
    put(m_tmesh_point_pmap, order[i], m_traits.construct_point_3_object()(X[i], Y[i], Z[i]));
  }
}

template <>
void poseinit::mcf_internal::Skeletonization::compute_voronoi_pole() {
  using K = CGAL::Epick;
  using Vb = CGAL::Triangulation_vertex_base_with_info_3<vertex_descriptor, K>;
  using Cb = CGAL::Delaunay_triangulation_cell_base_3<K>;
  using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
  using Dt = CGAL::Delaunay_triangulation_3<K, Tds>;
  compute_vertex_normal();

  std::vector<std::pair<K::Point_3, vertex_descriptor>> points;
  points.reserve(num_vertices(m_tmesh));
  std::vector<std::vector<int>> point_to_pole(num_vertices(m_tmesh));
  for (vertex_descriptor v : vertices(m_tmesh)) {
    const Point& p = get(m_tmesh_point_pmap, v);
    points.emplace_back(K::Point_3(get_x(p), get_y(p), get_z(p)), v);
  }
  Dt T(points.begin(), points.end());

  std::vector<Point> cell_dual;
  cell_dual.reserve(T.number_of_cells());
  int cell_id = 0;
  for (auto cell = T.finite_cells_begin(); cell != T.finite_cells_end(); ++cell) {
    const K::Point_3 dual = T.dual(cell);
    cell_dual.push_back(m_traits.construct_point_3_object()(dual.x(), dual.y(), dual.z()));
    for (int i = 0; i < 4; ++i) {
      point_to_pole[get(m_vertex_id_pmap, cell->vertex(i)->info())].push_back(cell_id);
    }
    ++cell_id;
  }

  // The pole of a vertex: the Voronoi vertex of its cell farthest along
  // the inward normal. A duplicated point (only one is in the
  // triangulation) takes the pole of the one that is.
  std::vector<const std::pair<K::Point_3, vertex_descriptor>*> duplicated;
  for (const auto& p : points) {
    const std::size_t vid = get(m_vertex_id_pmap, p.second);
    const Point& surface_point = get(m_tmesh_point_pmap, p.second);
    double max_neg_t = 1;
    int max_neg_i = -1;
    for (const int pole_id : point_to_pole[vid]) {
      const Vector vt =
          m_traits.construct_vector_3_object()(surface_point, cell_dual[pole_id]);
      const double t = m_traits.compute_scalar_product_3_object()(vt, m_normals[vid]);
      if (t < 0 && t < max_neg_t) {
        max_neg_i = pole_id;
        max_neg_t = t;
      }
    }
    if (max_neg_i != -1) {
      p.second->pole = cell_dual[max_neg_i];
    } else {
      duplicated.push_back(&p);
    }
  }
  for (const auto* p : duplicated) {
    Dt::Locate_type lt;
    int li, lj;
    const Dt::Cell_handle cell = T.locate(p->first, lt, li, lj);
    p->second->pole = cell->vertex(li)->info()->pole;
  }
  m_are_poles_computed = true;
}

template <>
std::size_t poseinit::mcf_internal::Skeletonization::split_flat_triangles() {
  // m_halfedge_angle holds, per halfedge, the cosine of the angle opposite
  // it in its face; 2 (a smaller angle than any) for a border halfedge or
  // a degenerate face, which CGAL marks with the angle -1.
  const double cos_threshold = std::cos(m_alpha_TH);
  m_halfedge_angle.assign(2 * num_edges(m_tmesh), 2.0);
  int idx = 0;
  for (halfedge_descriptor hd : halfedges(m_tmesh)) {
    put(m_hedge_id_pmap, hd, idx++);
    if (is_border(hd, m_tmesh)) continue;
    const Point& pi = get(m_tmesh_point_pmap, source(hd, m_tmesh));
    const Point& pj = get(m_tmesh_point_pmap, target(hd, m_tmesh));
    const Point& pk = get(m_tmesh_point_pmap, target(next(hd, m_tmesh), m_tmesh));
    const double dis2_ij = m_traits.compute_squared_distance_3_object()(pi, pj);
    const double dis2_ik = m_traits.compute_squared_distance_3_object()(pi, pk);
    const double dis2_jk = m_traits.compute_squared_distance_3_object()(pj, pk);
    const double dis_ij = std::sqrt(dis2_ij);
    const double dis_ik = std::sqrt(dis2_ik);
    const double dis_jk = std::sqrt(dis2_jk);
    if (dis_ij < m_zero_TH || dis_ik < m_zero_TH || dis_jk < m_zero_TH) continue;
    const double c = (dis2_ik + dis2_jk - dis2_ij) / (2.0 * dis_ik * dis_jk);
    // acos is NaN outside [-1, 1]: no comparison holds.
    m_halfedge_angle[idx - 1] =
        (c >= -1.0 && c <= 1.0) ? c : std::numeric_limits<double>::quiet_NaN();
  }

  // Split the edges whose both opposite angles exceed the threshold.
  std::vector<edge_descriptor> edges_to_split;
  for (edge_descriptor ed : edges(m_tmesh)) {
    const halfedge_descriptor ei = halfedge(ed, m_tmesh);
    const halfedge_descriptor ej = opposite(ei, m_tmesh);
    if (m_halfedge_angle[get(m_hedge_id_pmap, ei)] <= cos_threshold &&
        m_halfedge_angle[get(m_hedge_id_pmap, ej)] <= cos_threshold) {
      edges_to_split.push_back(ed);
    }
  }
  std::size_t cnt = 0;
  for (edge_descriptor ed : edges_to_split) {
    const halfedge_descriptor ei = halfedge(ed, m_tmesh);
    const halfedge_descriptor ej = opposite(ei, m_tmesh);
    const vertex_descriptor vs = source(ei, m_tmesh);
    const vertex_descriptor vt = target(ei, m_tmesh);
    // The larger angle has the smaller cosine.
    const double cos_i = m_halfedge_angle[get(m_hedge_id_pmap, ei)];
    const double cos_j = m_halfedge_angle[get(m_hedge_id_pmap, ej)];
    const halfedge_descriptor ek = next(cos_i < cos_j ? ei : ej, m_tmesh);
    const vertex_descriptor vk = target(ek, m_tmesh);

    const halfedge_descriptor en = m_tmesh.split_edge(ei);
    Euler::split_face(en, next(ei, m_tmesh), m_tmesh);
    if (!is_border(ej, m_tmesh)) {
      Euler::split_face(ej, next(next(ej, m_tmesh), m_tmesh), m_tmesh);
    }
    put(m_vertex_id_pmap, target(en, m_tmesh), m_vertex_id_count++);
    const Point pn = project_vertex(vs, vt, vk, target(en, m_tmesh));
    put(m_tmesh_point_pmap, target(en, m_tmesh), pn);
    target(en, m_tmesh)->vertices.clear();
    ++cnt;
  }
  return cnt;
}

template <>
std::size_t poseinit::mcf_internal::Skeletonization::collapse_short_edges() {
  // CGAL keeps the edges waiting to be collapsed in a std::set<edge_descriptor>,
  // which orders them by the addresses of their halfedges. The order of the
  // collapses, and so the skeleton, then depended on where the allocator had
  // put the meso-skeleton's halfedges, which depends on everything the process
  // (and its other threads) allocated before: the same hull gave a different
  // skeleton on every run of `label`. Here the shortest edge is collapsed
  // first (its length when it was queued), ties broken by the rank of the
  // edge's first halfedge in the mesh's halfedge list, which is the same on
  // every run (the list keeps insertion order); otherwise the steps are
  // CGAL's. (Rank order alone labelled seeds 1-800 as well, 95.4 against
  // 95.2%, but broke the hands-on-hips subject's skeleton.)
  std::vector<halfedge_descriptor> by_rank;
  by_rank.reserve(num_halfedges(m_tmesh));
  auto number_halfedges = [&] {
    by_rank.clear();
    std::size_t rank = 0;
    for (halfedge_descriptor hd : halfedges(m_tmesh)) {
      put(m_hedge_id_pmap, hd, rank++);
      by_rank.push_back(hd);
    }
  };
  number_halfedges();
  auto key = [&](halfedge_descriptor h) -> std::size_t {
    return std::min<std::size_t>(get(m_hedge_id_pmap, h),
                                 get(m_hedge_id_pmap, opposite(h, m_tmesh)));
  };
  auto edge_at = [&](std::size_t k) { return edge(by_rank[k], m_tmesh); };

  // A queue of (squared length when queued, key).
  struct Queue {
    std::set<std::pair<double, std::size_t>> order;
    std::vector<double> queued_as;  // per key; NaN when not queued
    void Insert(std::size_t k, double length2) {
      if (!std::isnan(queued_as[k])) order.erase({queued_as[k], k});
      queued_as[k] = length2;
      order.insert({length2, k});
    }
    void Erase(std::size_t k) {
      if (std::isnan(queued_as[k])) return;
      order.erase({queued_as[k], k});
      queued_as[k] = std::numeric_limits<double>::quiet_NaN();
    }
  };
  auto length2 = [&](halfedge_descriptor h) {
    return m_traits.compute_squared_distance_3_object()(
        get(vertex_point, m_tmesh, source(h, m_tmesh)), get(vertex_point, m_tmesh, target(h, m_tmesh)));
  };
  Queue edges_to_collapse, non_topologically_valid_collapses;
  edges_to_collapse.queued_as.assign(by_rank.size(), std::numeric_limits<double>::quiet_NaN());
  non_topologically_valid_collapses.queued_as = edges_to_collapse.queued_as;
  auto queue = [&](Queue& q, halfedge_descriptor h) { q.Insert(key(h), length2(h)); };
  std::size_t cnt = 0, prev_cnt = 0;
  for (edge_descriptor ed : edges(m_tmesh)) {
    if (edge_should_be_collapsed(ed)) queue(edges_to_collapse, halfedge(ed, m_tmesh));
  }
  do {
    prev_cnt = cnt;
    while (!edges_to_collapse.order.empty()) {
      const std::size_t k = edges_to_collapse.order.begin()->second;
      edges_to_collapse.Erase(k);
      const edge_descriptor ed = edge_at(k);
      if (!edge_should_be_collapsed(ed)) continue;
      if (!Euler::does_satisfy_link_condition(ed, m_tmesh)) {
        queue(non_topologically_valid_collapses, halfedge(ed, m_tmesh));
        continue;
      }
      const halfedge_descriptor h = halfedge(ed, m_tmesh);
      const vertex_descriptor vi = source(h, m_tmesh);
      const vertex_descriptor vj = target(h, m_tmesh);
      const Point p = m_traits.construct_midpoint_3_object()(get(vertex_point, m_tmesh, vi),
                                                             get(vertex_point, m_tmesh, vj));
      const std::size_t removed_a = key(prev(h, m_tmesh));
      const std::size_t removed_b = key(prev(opposite(h, m_tmesh), m_tmesh));
      edges_to_collapse.Erase(removed_a);
      edges_to_collapse.Erase(removed_b);
      non_topologically_valid_collapses.Erase(k);
      non_topologically_valid_collapses.Erase(removed_a);
      non_topologically_valid_collapses.Erase(removed_b);
      put(m_tmesh_point_pmap, vj, p);
      std::vector<Input_vertex_descriptor>& vec_kept = vj->vertices;
      std::vector<Input_vertex_descriptor>& vec_removed = vi->vertices;
      vec_kept.insert(vec_kept.end(), vec_removed.begin(), vec_removed.end());
      if (vi->is_fixed) vj->is_fixed = true;
      update_pole(vi, vj);
      const vertex_descriptor v = Euler::collapse_edge(ed, m_tmesh);
      for (edge_descriptor oed : out_edges(v, m_tmesh)) {
        if (edge_should_be_collapsed(oed)) queue(edges_to_collapse, halfedge(oed, m_tmesh));
      }
      ++cnt;
    }
    if (prev_cnt == cnt) break;
    std::swap(edges_to_collapse, non_topologically_valid_collapses);
  } while (!edges_to_collapse.order.empty());
  // Halfedge ids back to their ranks, without the removed ones, as the
  // flow's next steps expect them.
  number_halfedges();
  return cnt;
}

}  // namespace CGAL
#endif  // CGAL 5.5

namespace poseinit {

using mcf_internal::Kernel;
using mcf_internal::Mesh;
using mcf_internal::Point;
using mcf_internal::Skeleton;
using mcf_internal::Skeletonization;

bool SkeletonOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(max_triangle_angle > 0 && max_triangle_angle < 180)) {
    return fail("max_triangle_angle must be in (0, 180) degrees");
  }
  if (!(min_edge_length > 0 && std::isfinite(min_edge_length))) {
    return fail("min_edge_length must be positive");
  }
  if (!(quality_speed_tradeoff > 0 && std::isfinite(quality_speed_tradeoff))) {
    return fail("quality_speed_tradeoff must be positive");
  }
  if (!(medially_centered_speed_tradeoff > 0 &&
        std::isfinite(medially_centered_speed_tradeoff))) {
    return fail("medially_centered_speed_tradeoff must be positive");
  }
  if (!(area_variation_factor > 0 && area_variation_factor < 1)) {
    return fail("area_variation_factor must be in (0, 1)");
  }
  if (max_iterations < 1) return fail("max_iterations must be at least 1");
  if (max_vertices < 0) return fail("max_vertices must not be negative");
  return true;
}

CurveSkeleton ComputeCurveSkeleton(const SkeletonMeshVertices& vertices,
                                   const SkeletonMeshFaces& faces,
                                   const SkeletonOptions& options) {
  std::string why;
  if (!options.Check(&why)) {
    throw std::invalid_argument("skeleton: options: " + why);
  }
  if (options.max_vertices > 0 && vertices.rows() > options.max_vertices) {
    throw std::invalid_argument(
        "skeleton: mesh has " + std::to_string(vertices.rows()) +
        " vertices, more than max_vertices " + std::to_string(options.max_vertices) +
        " (extract or simplify the mesh at a coarser resolution)");
  }
  const MeshPreconditions check = CheckSkeletonPreconditions(vertices, faces);
  if (!check.Ok()) {
    throw std::invalid_argument("skeleton: mesh is " + check.message);
  }

  Mesh mesh;
  mesh.reserve(static_cast<Mesh::size_type>(vertices.rows()),
               static_cast<Mesh::size_type>(3 * faces.rows() / 2),
               static_cast<Mesh::size_type>(faces.rows()));
  for (Eigen::Index i = 0; i < vertices.rows(); ++i) {
    mesh.add_vertex(Point(vertices(i, 0), vertices(i, 1), vertices(i, 2)));
  }
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const Mesh::Face_index face =
        mesh.add_face(Mesh::Vertex_index(faces(f, 0)), Mesh::Vertex_index(faces(f, 1)),
                      Mesh::Vertex_index(faces(f, 2)));
    if (face == Mesh::null_face()) {
      // Orientation flips between neighbouring faces end up here.
      throw std::invalid_argument("skeleton: mesh is " +
                                  MeshPreconditionName(MeshPrecondition::kNonManifold) +
                                  ": face " + std::to_string(f) +
                                  " cannot be added (inconsistent orientation?)");
    }
  }

  const Eigen::Vector3d lo = vertices.colwise().minCoeff();
  const Eigen::Vector3d hi = vertices.colwise().maxCoeff();
  const double diagonal = (hi - lo).norm();

  Skeletonization mcs(mesh);
  mcs.set_max_triangle_angle(options.max_triangle_angle * M_PI / 180.0);
  mcs.set_min_edge_length(options.min_edge_length * diagonal);
  mcs.set_quality_speed_tradeoff(options.quality_speed_tradeoff);
  mcs.set_medially_centered_speed_tradeoff(options.medially_centered_speed_tradeoff);
  mcs.set_area_variation_factor(options.area_variation_factor);
  mcs.set_max_iterations(static_cast<std::size_t>(options.max_iterations));
  mcs.set_is_medially_centered(options.is_medially_centered);
  Skeleton skeleton;
  mcs(skeleton);

  CurveSkeleton result;
  const std::size_t n = boost::num_vertices(skeleton);
  result.positions.resize(n);
  result.radius.assign(n, 0.0);
  result.mesh_vertices.resize(n);
  std::vector<bool> has_radius(n, false);
  for (std::size_t v = 0; v < n; ++v) {
    const Point& p = skeleton[v].point;
    result.positions[v] = Eigen::Vector3d(p.x(), p.y(), p.z());
    double sum = 0;
    for (const auto& mv : skeleton[v].vertices) {
      const int index = static_cast<int>(mv.idx());
      result.mesh_vertices[v].push_back(index);
      sum += (vertices.row(index).transpose() - result.positions[v]).norm();
    }
    if (!skeleton[v].vertices.empty()) {
      result.radius[v] = sum / static_cast<double>(skeleton[v].vertices.size());
      has_radius[v] = true;
    }
  }
  for (auto [e, end] = boost::edges(skeleton); e != end; ++e) {
    result.edges.push_back({static_cast<int>(boost::source(*e, skeleton)),
                            static_cast<int>(boost::target(*e, skeleton))});
  }
  // Vertices without mesh vertices take the mean radius of their neighbours
  // that have one, repeatedly, so that radii spread along chains.
  bool changed = true;
  while (changed) {
    changed = false;
    std::vector<double> sum(n, 0.0);
    std::vector<int> count(n, 0);
    for (const auto& edge : result.edges) {
      for (int side = 0; side < 2; ++side) {
        const int a = edge[side];
        const int b = edge[1 - side];
        if (!has_radius[a] && has_radius[b]) {
          sum[a] += result.radius[b];
          ++count[a];
        }
      }
    }
    for (std::size_t v = 0; v < n; ++v) {
      if (count[v] > 0) {
        result.radius[v] = sum[v] / count[v];
        has_radius[v] = true;
        changed = true;
      }
    }
  }
  return result;
}

}  // namespace poseinit

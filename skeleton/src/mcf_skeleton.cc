// Copyright poseinit authors. The only translation unit that includes CGAL.
#include "poseinit/skeleton/mcf_skeleton.h"

#include <CGAL/Mean_curvature_flow_skeletonization.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace poseinit {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Skeletonization = CGAL::Mean_curvature_flow_skeletonization<Mesh>;
using Skeleton = Skeletonization::Skeleton;

}  // namespace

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

// Copyright poseinit authors. poseinit skeleton MESH --out tree.json.
#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "app_util.h"
#include "commands.h"
#include "poseinit/pipeline/skeleton_io.h"
#include "poseinit/skeleton/mcf_skeleton.h"
#include "poseinit/skeleton/skeleton_tree.h"
#include "poseinit/visualhull/mesh_io.h"

namespace poseinit {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int RunSkeleton(int argc, char** argv) {
  CLI::App app(
      "Computes the mean-curvature-flow curve skeleton (CGAL) of a closed, "
      "2-manifold, single-component triangle mesh and writes its data tree as "
      "tree JSON: vertices at end points and junctions, edges weighted by the "
      "length along the skeleton, with each edge's polyline and each vertex's "
      "local radius. Prints the counts and the time of each step.",
      argv[0]);
  std::string mesh_path;
  std::string out_path;
  std::string ply_path;
  bool no_cleanup = false;
  SkeletonOptions options;
  SkeletonTreeOptions tree_options;
  app.add_option("MESH", mesh_path, "closed triangle mesh (.ply, .obj, .off or .stl)")
      ->required();
  app.add_option("--out", out_path, "the data tree JSON to write ('-': stdout)")
      ->required();
  app.add_option("--ply", ply_path,
                 "also write the skeleton as PLY (vertices and edges; red leaves, "
                 "blue junctions)");
  app.add_option("--max-vertices", options.max_vertices,
                 "refuse meshes with more vertices (0: no bound)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--max-triangle-angle", options.max_triangle_angle,
                 "split triangles with an angle above this, degrees")
      ->capture_default_str();
  app.add_option("--min-edge-length", options.min_edge_length,
                 "collapse edges shorter than this fraction of the bounding-box "
                 "diagonal")
      ->capture_default_str();
  app.add_option("--quality-speed-tradeoff", options.quality_speed_tradeoff,
                 "weight of mesh quality against the speed of the flow")
      ->capture_default_str();
  app.add_option("--medially-centered-speed-tradeoff",
                 options.medially_centered_speed_tradeoff,
                 "weight of medial centring against the speed of the flow")
      ->capture_default_str();
  app.add_option("--area-variation-factor", options.area_variation_factor,
                 "stop when the area changes by less than this fraction in one "
                 "iteration")
      ->capture_default_str();
  app.add_option("--max-iterations", options.max_iterations,
                 "most contraction iterations")
      ->capture_default_str();
  app.add_flag("--no-cleanup", no_cleanup,
               "keep every spur and junction (no pruning of short spurs, no "
               "merging of close junctions)");
  app.footer(
      "Clean-up (unless --no-cleanup): a spur shorter than the local radius at its "
      "junction is pruned; junctions joined by a chain shorter than half the larger "
      "local radius are merged. A skeleton with loops gives several candidate trees "
      "(each way of breaking each loop); the first is written and the count printed.");
  CLI11_PARSE(app, argc, argv);

  if (no_cleanup) {
    tree_options.spur_radius_factor = 0.0;
    tree_options.merge_radius_factor = 0.0;
  }
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);
  if (!tree_options.Check(&why)) throw std::invalid_argument(why);

  SkeletonRunInfo info;
  info.mesh_path = mesh_path;
  info.skeleton_options = options;
  info.tree_options = tree_options;

  auto start = std::chrono::steady_clock::now();
  const TriangleMesh mesh = ReadMesh(mesh_path);
  info.read_seconds = SecondsSince(start);
  info.num_mesh_vertices = mesh.NumVertices();
  info.num_mesh_faces = mesh.NumFaces();

  const MeshPreconditions preconditions =
      CheckSkeletonPreconditions(mesh.vertices, mesh.faces);
  if (!preconditions.Ok()) {
    throw std::invalid_argument(mesh_path + ": the mesh is " + preconditions.message +
                                " (the skeleton needs a closed, 2-manifold, "
                                "single-component triangle mesh)");
  }
  if (options.max_vertices > 0 && mesh.NumVertices() > options.max_vertices) {
    throw std::invalid_argument(mesh_path + ": " + std::to_string(mesh.NumVertices()) +
                                " vertices, more than --max-vertices " +
                                std::to_string(options.max_vertices));
  }

  start = std::chrono::steady_clock::now();
  const CurveSkeleton skeleton = ComputeCurveSkeleton(mesh.vertices, mesh.faces, options);
  info.skeleton_seconds = SecondsSince(start);

  start = std::chrono::steady_clock::now();
  const std::vector<SkeletonTree> trees = SkeletonToTrees(skeleton, tree_options);
  info.tree_seconds = SecondsSince(start);
  if (trees.empty()) throw std::logic_error("internal error: no tree from the skeleton");
  info.num_candidates = static_cast<int>(trees.size());
  info.candidate_index = 0;
  const SkeletonTree& tree = trees.front();

  WriteText(out_path, DataTreeJson(tree, skeleton, info) + "\n");
  if (!ply_path.empty()) WriteSkeletonPly(ply_path, skeleton, tree);

  int num_leaves = 0;
  int num_junctions = 0;
  for (const TreeVertex& vertex : tree.tree.Vertices()) {
    num_leaves += vertex.label == "leaf";
    num_junctions += vertex.label == "junction";
  }
  // With --out -, the JSON owns stdout; the summary goes to stderr.
  std::ostream& report = out_path == "-" ? std::cerr : std::cout;
  report << mesh_path << ": " << mesh.NumVertices() << " vertices, " << mesh.NumFaces()
         << " faces\n"
         << "skeleton: " << skeleton.positions.size() << " vertices, "
         << skeleton.edges.size() << " edges\n"
         << "tree: " << tree.tree.NumVertices() << " vertices (" << num_leaves
         << " leaves, " << num_junctions << " junctions), " << tree.tree.NumEdges()
         << " edges\n";
  if (trees.size() > 1 || tree.num_loops_broken > 0) {
    report << "loops: " << tree.num_loops_broken << " broken; " << trees.size()
           << " candidate trees, wrote the first\n";
  }
  report << "time: read " << info.read_seconds << " s, skeleton " << info.skeleton_seconds
         << " s, tree " << info.tree_seconds << " s\n"
         << "wrote " << out_path;
  if (!ply_path.empty()) report << " and " << ply_path;
  report << "\n";
  return 0;
}

}  // namespace poseinit

// Copyright poseinit authors. poseinit skeleton MESH --out tree.json.
#include <CLI/CLI.hpp>
#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "app_util.h"
#include "commands.h"
#include "poseinit/core/alignment.h"
#include "poseinit/core/body_model.h"
#include "poseinit/pipeline/mesh_prep.h"
#include "poseinit/pipeline/skeleton_io.h"
#include "poseinit/pipeline/tree_choice.h"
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
      "local radius. A mesh that fails those conditions is repaired first "
      "(--no-repair: refused); one with more than --target-vertices is reduced "
      "to about that size and one with fewer than 1000 subdivided, keeping its "
      "topology. Prints the counts and the time of each step.",
      argv[0]);
  std::string mesh_path;
  std::string out_path;
  std::string ply_path;
  std::string prepared_path;
  bool no_cleanup = false;
  MeshPrepOptions prep_options;
  double height = 0.0;
  std::string up_text = "0,1,0";
  std::string mode_name = "rooted-unrooted";
  std::string cost_name = "abs";
  SkeletonOptions options;
  SkeletonTreeOptions tree_options;
  app.add_option("MESH", mesh_path, "closed triangle mesh (.ply, .obj, .off, .stl, .gltf or .glb)")
      ->required();
  app.add_option("--out", out_path, "the data tree JSON to write ('-': stdout)")
      ->required();
  MeshReadOptions mesh_read;
  AddMeshReadOptions(&app, &mesh_read);
  app.add_option("--ply", ply_path,
                 "also write the skeleton as PLY (vertices and edges; red leaves, "
                 "blue junctions)");
  app.add_flag("--repair,!--no-repair", prep_options.repair,
               "a mesh that is open, non-manifold or in several parts is repaired (the "
               "default: holes filled, seams welded, parts apart or enclosed dropped, "
               "the rest merged), or with --no-repair refused");
  app.add_option("--target-vertices", prep_options.target_vertices,
                 "reduce larger meshes to about this many vertices, keeping their "
                 "topology (0: never reduce)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--prepared-mesh", prepared_path,
                 "also write the mesh that was skeletonised (.ply, .obj, .off, .stl)");
  app.add_option("--height", height,
                 "subject height for the body model that chooses among loop "
                 "candidates (mesh units; default: the mesh's extent along --up)");
  app.add_option("--up", up_text, "the subject's up direction, x,y,z")->capture_default_str();
  app.add_option("--mode", mode_name,
                 "alignment mode for choosing among candidates: rooted-unrooted or "
                 "unrooted (a skeleton tree has no root)")
      ->capture_default_str();
  app.add_option("--cost", cost_name, "edge cost for choosing: abs | squared")
      ->capture_default_str();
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
      "(each way of breaking each loop); the one that aligns best with the body "
      "model (scaled to --height) is written, and every candidate's cost is "
      "recorded.");
  POSEINIT_PARSE(app, argc, argv);

  if (no_cleanup) {
    tree_options.spur_radius_factor = 0.0;
    tree_options.merge_radius_factor = 0.0;
  }
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);
  if (!tree_options.Check(&why)) throw std::invalid_argument(why);
  if (!prep_options.Check(&why)) throw std::invalid_argument("--target-vertices: " + why);
  AlignmentOptions align_options;
  if (!ParseAlignmentMode(mode_name, &align_options.mode)) {
    throw std::invalid_argument("--mode: unknown mode '" + mode_name +
                                "' (rooted, rooted-unrooted, unrooted-rooted, unrooted)");
  }
  if (!ParseCostFunction(cost_name, &align_options.cost)) {
    throw std::invalid_argument("--cost: unknown cost '" + cost_name + "' (abs, squared)");
  }
  if (DataIsRooted(align_options.mode)) {
    throw std::invalid_argument("--mode: " + mode_name +
                                " roots the data tree, which a skeleton tree has no root for");
  }
  Eigen::Vector3d up = ParseVector3("--up", up_text);
  if (!(up.norm() > 0)) throw std::invalid_argument("--up: must not be zero");
  up.normalize();
  if (app.count("--height") > 0 && !(height > 0 && std::isfinite(height))) {
    throw std::invalid_argument("--height: must be positive, got " + std::to_string(height));
  }

  SkeletonRunInfo info;
  info.mesh_path = mesh_path;
  info.skeleton_options = options;
  info.tree_options = tree_options;

  auto start = std::chrono::steady_clock::now();
  const TriangleMesh mesh = ReadMesh(mesh_path, mesh_read);
  info.read_seconds = SecondsSince(start);
  info.num_mesh_vertices = mesh.NumVertices();
  info.num_mesh_faces = mesh.NumFaces();

  const PreparedMesh prepared = PrepareMeshForSkeleton(mesh, mesh_path, prep_options);
  info.repaired = prepared.repaired;
  info.reduced = prepared.reduced;
  info.refined = prepared.refined;
  info.input_problem = prepared.input_problem;
  info.prepared_vertices = prepared.output_vertices;
  info.prepared_faces = prepared.output_faces;
  info.remesh_spacing = prepared.remesh_spacing;
  info.parts_dropped = prepared.num_parts_dropped;
  info.target_vertices = prep_options.target_vertices;
  info.prepare_seconds = prepared.seconds;
  const TriangleMesh& skeleton_mesh = prepared.mesh;
  if (options.max_vertices > 0 && skeleton_mesh.NumVertices() > options.max_vertices) {
    throw std::invalid_argument(mesh_path + ": " +
                                std::to_string(skeleton_mesh.NumVertices()) +
                                " vertices, more than --max-vertices " +
                                std::to_string(options.max_vertices));
  }
  if (!prepared_path.empty()) WriteMesh(prepared_path, skeleton_mesh);

  start = std::chrono::steady_clock::now();
  // In the shape's frame, turned back, as label-mesh does (LabelFromMesh).
  CurveSkeleton skeleton = ComputeCurveSkeleton(prepared.canonical_mesh.vertices,
                                                prepared.canonical_mesh.faces, options);
  FromShapeFrame(prepared.frame, &skeleton.positions);
  info.skeleton_seconds = SecondsSince(start);

  start = std::chrono::steady_clock::now();
  const std::vector<SkeletonTree> trees = SkeletonToTrees(skeleton, tree_options);
  info.tree_seconds = SecondsSince(start);
  if (trees.empty()) throw std::logic_error("internal error: no tree from the skeleton");
  info.num_candidates = static_cast<int>(trees.size());
  info.candidate_index = 0;
  {
    // The body model at the subject's height chooses among the candidates
    // (with one candidate, its cost is still worth recording: about 1 ms).
    if (app.count("--height") == 0) {
      const Eigen::VectorXd along = skeleton_mesh.vertices * up;
      height = along.maxCoeff() - along.minCoeff();
      if (!(height > 0)) {
        throw std::invalid_argument(mesh_path +
                                    ": the mesh has no extent along --up; give --height");
      }
    }
    start = std::chrono::steady_clock::now();
    const TreeChoice choice = ChooseCandidateTree(trees, BodyModel(height), align_options);
    info.choose_seconds = SecondsSince(start);
    info.candidate_index = choice.index;
    info.candidate_costs = choice.costs;
    info.choice_pattern = "body model, height " + std::to_string(height);
    info.choice_mode = ToString(align_options.mode);
    info.choice_cost = ToString(align_options.cost);
  }
  const SkeletonTree& tree = trees[info.candidate_index];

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
         << " faces\n";
  if (prepared.repaired || prepared.reduced || prepared.refined) {
    report << "prepared: "
           << (prepared.repaired ? "repaired (" + prepared.input_problem + ")"
               : prepared.reduced ? std::string("reduced")
                                  : std::string("refined"))
           << ", " << prepared.input_vertices << " -> " << prepared.output_vertices
           << " vertices";
    if (prepared.num_parts_dropped > 0) {
      report << ", " << prepared.num_parts_dropped << " parts dropped";
    }
    report << "\n";
  }
  report
         << "skeleton: " << skeleton.positions.size() << " vertices, "
         << skeleton.edges.size() << " edges\n"
         << "tree: " << tree.tree.NumVertices() << " vertices (" << num_leaves
         << " leaves, " << num_junctions << " junctions), " << tree.tree.NumEdges()
         << " edges\n";
  if (trees.size() > 1 || tree.num_loops_broken > 0) {
    report << "loops: " << tree.num_loops_broken << " broken; " << trees.size()
           << " candidate trees, chose " << info.candidate_index;
    if (!info.candidate_costs.empty()) {
      report << " (" << info.choice_pattern << ", " << info.choice_mode << ", "
             << info.choice_cost << "); costs";
      for (size_t c = 0; c < info.candidate_costs.size(); ++c) {
        report << (c == 0 ? " " : ", ") << info.candidate_costs[c];
      }
    }
    report << "\n";
  } else if (!info.candidate_costs.empty()) {
    report << "body model: cost " << info.candidate_costs.front() << " ("
           << info.choice_pattern << ", " << info.choice_mode << ", " << info.choice_cost
           << ")\n";
  }
  report << "time: read " << info.read_seconds << " s, prepare " << info.prepare_seconds
         << " s, skeleton " << info.skeleton_seconds << " s, tree " << info.tree_seconds
         << " s, choose " << info.choose_seconds << " s\n"
         << "wrote " << out_path;
  if (!ply_path.empty()) report << " and " << ply_path;
  if (!prepared_path.empty()) report << " and " << prepared_path;
  report << "\n";
  return 0;
}

}  // namespace poseinit

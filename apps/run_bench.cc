// Copyright poseinit authors. `poseinit bench`: benchmarks. `bench align`
// repeats the experiment of the paper's Sect. 5.2 (Fig. 3).
#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "app_util.h"
#include "commands.h"
#include "poseinit/core/alignment.h"
#include "poseinit/pipeline/bench_align.h"
#include "poseinit/pipeline/bench_hull.h"
#include "poseinit/pipeline/bench_label_mesh.h"
#include "poseinit/pipeline/bench_render.h"
#include "poseinit/pipeline/bench_pipeline.h"
#include "poseinit/pipeline/bench_skeleton.h"
#include "poseinit/pipeline/bench_synth.h"

namespace poseinit {
namespace {

struct Benchmark {
  const char* name;
  const char* summary;
};

constexpr Benchmark kBenchmarks[] = {
    {"align",
     "alignments per second against data-tree size, four modes (the paper's "
     "Sect. 5.2 and Fig. 3)"},
    {"render", "8 silhouettes of 640x480 from a 50k-triangle subject"},
    {"synth", "generating synthetic subjects in every named pose"},
    {"hull", "visual hull with surface, against resolution and view count"},
    {"skeleton",
     "curve skeleton plus data tree of generated subjects, against mesh "
     "size"},
    {"pipeline",
     "8 silhouettes of 640x480 on disk to a written labels.json, per stage"},
    {"label-mesh",
     "the whole LabelMesh (label-mesh with no options) on a 12k-vertex mesh, "
     "per stage"},
};

void PrintBenchmarks(std::ostream& out) {
  out << "Usage: poseinit bench BENCHMARK [OPTIONS]\n\nBenchmarks:\n";
  for (const Benchmark& benchmark : kBenchmarks) {
    out << "  " << benchmark.name
        << std::string(
               12 - std::min<size_t>(11, std::string(benchmark.name).size()),
               ' ')
        << benchmark.summary << "\n";
  }
  out << "\n'poseinit bench BENCHMARK --help' describes one benchmark.\n";
}

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

int RunBench(int argc, char** argv) {
  CLI::App app{"Benchmarks of poseinit.", "poseinit bench"};
  app.footer("Without a benchmark name, lists the benchmarks.");

  BenchAlignOptions options;
  std::vector<std::string> mode_names;
  std::string cost_name = ToString(options.cost);
  std::string pairs_path;
  std::string write_pairs_path;
  std::string out_dir = "out/bench";
  std::string csv_path;
  std::string png_path;
  bool json = false;

  CLI::App* align = app.add_subcommand(
      "align",
      "Alignments per second of Aligner::Align (with certificate, single "
      "thread) against the data-tree size n, for each alignment mode: "
      "--patterns random 7-vertex patterns with one degree-4 vertex, times "
      "--trees random data trees per size (n = 7..20 with degree <= 4 and a "
      "degree-4 vertex, and n = 25 with degree <= 6 and a degree-6 vertex; "
      "weights uniform in [0.1, 1]). Rooted sides: patterns are rooted at "
      "their degree-4 vertex, data trees at their lowest-id vertex of degree "
      ">= 4. Prints a table (or --json), writes a CSV and the plot of the "
      "paper's Fig. 3.");
  align->add_option("--seed", options.seed, "seed of the random trees")
      ->capture_default_str();
  align->add_option("--patterns", options.num_patterns, "number of patterns")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  align
      ->add_option("--trees", options.num_trees,
                   "data trees per pattern and size")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  align
      ->add_option("--repeat", options.repeat,
                   "calls timed per pair; the pair's time is their median")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  align
      ->add_option("--modes", mode_names,
                   "comma-separated modes (default: all four): rooted, "
                   "rooted-unrooted, unrooted-rooted, unrooted")
      ->delimiter(',')
      ->check([](const std::string& name) {
        AlignmentMode mode;
        return ParseAlignmentMode(name, &mode)
                   ? std::string()
                   : "unknown mode '" + name +
                         "' (rooted, rooted-unrooted, unrooted-rooted, "
                         "unrooted)";
      });
  align->add_option("--cost", cost_name, "edge cost")
      ->capture_default_str()
      ->check(CLI::IsMember({"abs", "squared"}));
  align->add_option("--pairs", pairs_path,
                    "time the pairs of this JSON Lines file instead, one "
                    "{\"pattern\": TREE, \"data\": TREE} per line, grouped by "
                    "data-tree size (--seed, --patterns, --trees then do not "
                    "apply)");
  align->add_option("--write-pairs", write_pairs_path,
                    "also write the pairs timed to this JSON Lines file (the "
                    "--pairs format), so that other implementations can be "
                    "timed on the same input");
  align->add_flag("--json", json,
                  "print the results as one JSON object instead of the table");
  align->add_option("--out", out_dir, "folder of the CSV and the plot")
      ->capture_default_str();
  align->add_option("--csv", csv_path,
                    "CSV of the results (default: OUT/bench_align.csv)");
  align->add_option("--plot", png_path,
                    "PNG of the plot (default: OUT/bench_align.png)");

  BenchRenderOptions render_options;
  bool render_json = false;
  CLI::App* render = app.add_subcommand(
      "render",
      "Milliseconds per RenderSilhouettes call (all views, in parallel): a "
      "generated 50k-triangle figure (or --mesh) seen by a ring of cameras.");
  render->add_option("--faces", render_options.target_faces,
                     "triangles of the generated figure")
      ->capture_default_str();
  render->add_option("--mesh", render_options.mesh_path,
                     "time this mesh instead (OBJ, OFF, PLY, STL, glTF)");
  render->add_option("--views", render_options.num_cameras, "cameras in the ring")
      ->capture_default_str();
  render->add_option("--repeat", render_options.repeat, "timed calls")
      ->capture_default_str();
  render->add_option("--threads", render_options.render.num_threads,
                     "render threads (0: one per core)")
      ->capture_default_str();
  render->add_flag("--json", render_json, "print one JSON object");

  BenchSynthOptions synth_options;
  bool synth_json = false;
  std::vector<std::string> synth_poses;
  CLI::App* synth = app.add_subcommand(
      "synth",
      "Milliseconds to generate a synthetic subject (pose and closed mesh), "
      "for every named pose and some random ones, single thread.");
  synth->add_option("--poses", synth_poses,
                    "comma-separated poses (default: every named pose and "
                    "random)")
      ->delimiter(',');
  synth->add_option("--seed", synth_options.seed, "first seed of 'random'")
      ->capture_default_str();
  synth->add_option("--random", synth_options.random_seeds,
                    "random subjects timed")
      ->capture_default_str();
  synth->add_option("--repeat", synth_options.repeat, "timed runs per subject")
      ->capture_default_str();
  synth->add_flag("--json", synth_json, "print one JSON object");

  BenchHullOptions hull_options;
  bool hull_json = false;
  CLI::App* hull = app.add_subcommand(
      "hull",
      "Milliseconds per CarveVisualHull call (carving and surface "
      "extraction), for every resolution and view count: a synthetic "
      "subject rendered through a ring of 640x480 cameras.");
  hull->add_option("--subject", hull_options.subject, "human or sphere")
      ->capture_default_str()
      ->check(CLI::IsMember({"human", "sphere"}));
  hull->add_option("--pose", hull_options.pose, "pose of the human")
      ->capture_default_str();
  hull->add_option("--resolutions", hull_options.resolutions,
                   "comma-separated voxel counts along the longest side")
      ->delimiter(',');
  hull->add_option("--views", hull_options.view_counts,
                   "comma-separated numbers of views")
      ->delimiter(',');
  hull->add_option("--repeat", hull_options.repeat, "timed calls")
      ->capture_default_str();
  hull->add_flag("--json", hull_json, "print one JSON object");

  BenchSkeletonOptions skeleton_options;
  bool skeleton_json = false;
  std::string skeleton_csv;
  CLI::App* skeleton = app.add_subcommand(
      "skeleton",
      "Milliseconds of ComputeCurveSkeleton (CGAL's mean-curvature flow) and "
      "SkeletonToTrees, single thread, for generated subjects in each pose "
      "with about each number of mesh vertices (the grid spacing is chosen "
      "for it); marks the 5,000-vertex rows against the 300 ms target.");
  skeleton
      ->add_option("--sizes", skeleton_options.sizes,
                   "comma-separated target mesh vertex counts")
      ->capture_default_str()
      ->delimiter(',');
  skeleton
      ->add_option("--poses", skeleton_options.poses,
                   "comma-separated named poses")
      ->capture_default_str()
      ->delimiter(',');
  skeleton
      ->add_option("--repeats,--repeat", skeleton_options.repeat,
                   "timed runs per pose and size (the table gives medians)")
      ->capture_default_str();
  skeleton
      ->add_option("--warmup", skeleton_options.warmup,
                   "untimed runs before them")
      ->capture_default_str();
  skeleton->add_option("--csv", skeleton_csv, "also write the rows as CSV");
  skeleton->add_flag("--json", skeleton_json,
                     "print one JSON object instead of the table");

  BenchPipelineOptions pipeline_options;
  CLI::App* pipeline = app.add_subcommand(
      "pipeline",
      "Milliseconds of the whole pipeline (poseinit label) from a silhouette set "
      "on disk (cameras.yaml and PNGs, rendered once from a generated subject) to "
      "labels.json, skeleton.ply and hull.ply written, with the median of each "
      "stage, per pose; also the time of drawing the overlays, and whether the "
      "labels were right against the subject's ground truth.");
  pipeline->add_option("--poses", pipeline_options.poses, "named poses, one row each")
      ->delimiter(',');
  pipeline->add_option("--views", pipeline_options.views, "cameras of the ring")
      ->capture_default_str();
  pipeline->add_option("--repeats,--repeat", pipeline_options.repeat, "timed runs per pose")
      ->capture_default_str();
  pipeline->add_option("--warmup", pipeline_options.warmup, "untimed runs first")
      ->capture_default_str();
  pipeline->add_flag("--overlays", pipeline_options.overlays,
                     "draw the overlays inside the timed run too");
  pipeline->add_option("--threads", pipeline_options.label.num_threads,
                       "threads of the hull (0: one per core)")
      ->capture_default_str();

  BenchLabelMeshOptions label_mesh_options;
  bool label_mesh_json = false;
  CLI::App* label_mesh = app.add_subcommand(
      "label-mesh",
      "Milliseconds of the whole LabelMesh (preparation, skeleton, trees, "
      "alignment, labels; not reading the file) as 'label-mesh MESH' with no "
      "options runs it: median, min and max of --runs calls, the median of "
      "each stage, and whether the labels were right when the ground truth "
      "is known. Default: a generated subject with about 12,000 vertices; "
      "target: median at most 1000 ms on 2 cores.");
  label_mesh->add_option("--mesh", label_mesh_options.mesh_path,
                         "time this mesh instead (e.g. "
                         "../shared/data/makehuman/makehuman_body.obj; OBJ, "
                         "OFF, PLY, STL, glTF)");
  label_mesh->add_option("--truth", label_mesh_options.truth_path,
                         "ground truth of --mesh (default: NAME_joints.json "
                         "or NAME.ground_truth.json beside it, or a joints "
                         "file of its folder naming it)");
  label_mesh->add_option("--vertices", label_mesh_options.target_vertices,
                         "vertices of the generated subject")
      ->capture_default_str();
  label_mesh->add_option("--pose", label_mesh_options.pose,
                         "named pose of the generated subject")
      ->capture_default_str();
  label_mesh
      ->add_option("--runs,--repeat", label_mesh_options.repeat,
                   "timed runs (median, min, max)")
      ->capture_default_str();
  label_mesh
      ->add_option("--warmup", label_mesh_options.warmup,
                   "untimed runs first")
      ->capture_default_str();
  label_mesh
      ->add_option("--threads", label_mesh_options.label.num_threads,
                   "threads of LabelMesh (0: one per core)")
      ->capture_default_str();
  label_mesh->add_flag("--json", label_mesh_json, "print one JSON object");

  if (argc >= 2 && argv[1][0] != '-') {
    const std::string name = argv[1];
    bool known = false;
    for (const Benchmark& benchmark : kBenchmarks) {
      known = known || name == benchmark.name;
    }
    if (!known) {
      std::cerr << "poseinit bench: unknown benchmark '" << name << "'\n\n";
      PrintBenchmarks(std::cerr);
      return 2;
    }
  }
  app.failure_message(OneLineFailure);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    const int code = app.exit(error);
    return code == 0 ? 0 : 2;
  }
  if (render->parsed()) {
    const BenchRenderResult result = RunBenchRender(render_options);
    std::cout << (render_json ? BenchRenderJson(result) + "\n"
                              : BenchRenderReport(result));
    return 0;
  }
  if (hull->parsed()) {
    const BenchHullResult result =
        RunBenchHull(hull_options, [](const BenchHullProgress& progress) {
          std::cerr << "bench hull: [" << progress.index + 1 << "/"
                    << progress.count << "] " << progress.views << " views, "
                    << progress.resolution << "^3\n";
        });
    std::cout << (hull_json ? BenchHullJson(result) + "\n"
                            : BenchHullTable(result));
    return 0;
  }
  if (skeleton->parsed()) {
    std::string why;
    if (!skeleton_options.Check(&why)) {
      std::cerr << "poseinit " << why << "\n";
      return 2;
    }
    const BenchSkeletonResult result = RunBenchSkeleton(
        skeleton_options, [](const BenchSkeletonProgress& progress) {
          std::cerr << "bench skeleton: [" << progress.index + 1 << "/"
                    << progress.count << "] " << progress.pose << ", "
                    << progress.mesh_vertices << " vertices (target "
                    << progress.target_vertices << ")\n";
        });
    if (!skeleton_csv.empty()) {
      WriteBenchTextFile(skeleton_csv, BenchSkeletonCsv(result));
      std::cerr << "bench skeleton: wrote " << skeleton_csv << "\n";
    }
    std::cout << (skeleton_json ? BenchSkeletonJson(result) + "\n"
                                : BenchSkeletonTable(result));
    return 0;
  }
  if (pipeline->parsed()) {
    std::string why;
    if (!pipeline_options.Check(&why)) {
      std::cerr << "poseinit " << why << "\n";
      return 2;
    }
    const BenchPipelineResult result =
        RunBenchPipeline(pipeline_options, [](const std::string& pose) {
          std::cerr << "bench pipeline: " << pose << "\n";
        });
    std::cout << BenchPipelineTable(result);
    return 0;
  }
  if (label_mesh->parsed()) {
    std::string why;
    if (!label_mesh_options.Check(&why)) {
      std::cerr << "poseinit " << why << "\n";
      return 2;
    }
    const BenchLabelMeshResult result = RunBenchLabelMesh(
        label_mesh_options, [](int run, int runs, double ms) {
          std::cerr << "bench label-mesh: [" << run + 1 << "/" << runs << "] "
                    << static_cast<int>(ms + 0.5) << " ms\n";
        });
    std::cout << (label_mesh_json ? BenchLabelMeshJson(result) + "\n"
                                  : BenchLabelMeshTable(result));
    return 0;
  }
  if (synth->parsed()) {
    if (!synth_poses.empty()) synth_options.poses = synth_poses;
    const BenchSynthResult result = RunBenchSynth(synth_options);
    std::cout << (synth_json ? BenchSynthJson(result) + "\n"
                             : BenchSynthTable(result));
    return 0;
  }
  if (!align->parsed()) {
    PrintBenchmarks(std::cout);
    return 2;
  }

  if (!mode_names.empty()) {
    options.modes.clear();
    for (const std::string& name : mode_names) {
      AlignmentMode mode;
      ParseAlignmentMode(name, &mode);  // checked by CLI11 above
      options.modes.push_back(mode);
    }
  }
  ParseCostFunction(cost_name, &options.cost);
  std::string why;
  if (!options.Check(&why)) {
    std::cerr << "poseinit bench align: " << why << "\n";
    return 2;
  }
  const std::filesystem::path out(out_dir);
  if (csv_path.empty()) csv_path = (out / "bench_align.csv").string();
  if (png_path.empty()) png_path = (out / "bench_align.png").string();

  const auto start = std::chrono::steady_clock::now();
  BenchPairs pairs;
  if (!pairs_path.empty()) {
    pairs = ReadBenchPairs(pairs_path);
    std::cerr << "bench align: read " << pairs.pairs.size() << " pairs ("
              << pairs.patterns.size() << " distinct patterns) from "
              << pairs_path << "\n";
  } else {
    pairs = GenerateBenchPairs(options);
    std::cerr << "bench align: generated " << pairs.patterns.size()
              << " patterns x " << options.num_trees << " data trees x "
              << options.sizes.size() << " sizes = " << pairs.pairs.size()
              << " pairs (seed " << options.seed << ")\n";
  }
  if (!write_pairs_path.empty()) {
    WriteBenchPairs(pairs, write_pairs_path);
    std::cerr << "bench align: wrote " << write_pairs_path << "\n";
  }

  const BenchAlignResult result = RunBenchAlign(
      pairs, options, [&start](const BenchAlignProgress& progress) {
        std::cerr << "bench align: [" << progress.mode_index + 1 << "/"
                  << progress.num_modes << "] " << ToString(progress.mode)
                  << ": " << progress.num_calls
                  << " timed calls (t = " << static_cast<int>(Seconds(start))
                  << " s)\n";
      });

  WriteBenchTextFile(csv_path, BenchAlignCsv(result));
  WriteBenchAlignPlot(result, png_path);
  std::cerr << "bench align: done in " << static_cast<int>(Seconds(start) + 0.5)
            << " s; wrote " << csv_path << " and " << png_path << "\n";
  if (json) {
    std::cout << BenchAlignJson(result) << "\n";
  } else {
    std::cout << BenchAlignTable(result);
  }
  return 0;
}

}  // namespace poseinit

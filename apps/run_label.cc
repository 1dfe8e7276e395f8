// Copyright poseinit authors. poseinit label, label-mesh and inspect.
#include <CLI/CLI.hpp>
#include <fnmatch.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "app_util.h"
#include "commands.h"
#include "poseinit/core/json_io.h"
#include "poseinit/pipeline/label.h"
#include "poseinit/pipeline/labels_io.h"
#include "poseinit/visualhull/mesh_io.h"
#include "poseinit/visualhull/render.h"
#include "poseinit/visualhull/silhouette_set.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;

// The command-line options shared by label and label-mesh.
struct CommonOptions {
  std::string body = "body";
  double height = 0.0;
  std::string up;
  std::string facing;
  std::string mode = "rooted-unrooted";
  std::string cost = "abs";
  bool no_cleanup = false;
  bool no_up_prior = false;
  bool no_overlays = false;
  int threads = 0;
  LabelOptions label;
};

void AddCommonOptions(CLI::App* app, CommonOptions* o) {
  app->add_option("--body", o->body,
                  "the pattern: 'body' (the 7-vertex body model at the subject's "
                  "height) or a tree JSON whose vertex labels name the parts")
      ->capture_default_str();
  app->add_option("--height", o->height,
                  "subject height, in the input's units (default: the shape's extent "
                  "along up)")
      ->check(CLI::PositiveNumber);
  app->add_option("--up", o->up, "the up direction x,y,z (default: the camera file's, else 0,1,0)");
  app->add_option("--facing", o->facing,
                  "where the subject faces, x,y,z (default: estimated from the feet)");
  app->add_option("--mode", o->mode,
                  "alignment mode: rooted, rooted-unrooted, unrooted-rooted, unrooted")
      ->capture_default_str();
  app->add_option("--cost", o->cost, "edge cost: abs or squared")->capture_default_str();
  app->add_option("--resolution", o->label.hull.resolution,
                  "voxels along the longest side of the hull's working volume")
      ->capture_default_str();
  AddLabelHullOptions(app, &o->label.hull);
  app->add_option("--hull-max-vertices", o->label.hull.max_vertices,
                  "most vertices of the hull mesh given to the skeleton")
      ->capture_default_str();
  app->add_flag("--no-cleanup", o->no_cleanup,
                "keep every skeleton spur and junction (no pruning, no merging)");
  app->add_flag("--no-up-prior", o->no_up_prior,
                "let the alignment put the head low and the feet high (by default the "
                "head is only placed in the upper half of the shape, the feet in the lower)");
  app->add_flag("--no-overlays", o->no_overlays, "do not draw overlay_NN.png and the contact sheet");
  app->add_option("--threads", o->threads, "threads (0: one per core)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
}

// Turns the command-line strings into LabelOptions.
LabelOptions Finish(CommonOptions* o) {
  LabelOptions& options = o->label;
  if (!ParseAlignmentMode(o->mode, &options.mode)) {
    throw std::invalid_argument("--mode: unknown mode '" + o->mode + "'");
  }
  if (!ParseCostFunction(o->cost, &options.cost)) {
    throw std::invalid_argument("--cost: unknown cost '" + o->cost + "'");
  }
  if (o->height > 0) options.height = o->height;
  if (!o->up.empty()) options.up = ParseVector3("--up", o->up);
  if (!o->facing.empty()) options.facing = ParseVector3("--facing", o->facing);
  if (o->body != "body") {
    WeightedTree pattern = ReadTreeJson(o->body);
    pattern.Validate(o->body);
    options.pattern = pattern;
  }
  if (o->no_cleanup) {
    options.tree.spur_radius_factor = 0.0;
    options.tree.merge_radius_factor = 0.0;
  }
  options.up_prior = !o->no_up_prior;
  options.num_threads = o->threads;
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);
  return options;
}

void PrintResult(std::ostream& out, const LabelResult& result, const std::string& dir) {
  out << result.source << ":\n";
  for (const PartLabel& label : result.labels) {
    out << "  " << std::left << std::setw(11) << label.name << std::right;
    if (label.found) {
      out << std::fixed << std::setprecision(3) << " (" << label.position.x() << ", "
          << label.position.y() << ", " << label.position.z() << ")\n";
    } else {
      out << " not found\n";
    }
  }
  const LabelConfidence& c = result.confidence;
  out << std::setprecision(1) << "  cost " << 100 * c.relative_cost
      << "% of the model, margin " << 100 * c.relative_margin << "%; sides: hands "
      << std::setprecision(3) << c.hands_side_margin << ", feet " << c.feet_side_margin
      << " of the height apart\n";
  if (!result.contact_leaves.empty()) {
    out << "  feet at the shape's ground contacts (the skeleton has no legs the body model "
           "fits; see labels.json, candidates.added_leaves)\n";
  }
  out << "  time (ms):";
  double total = 0;
  for (const auto& [stage, ms] : result.timings_ms) {
    out << " " << stage << " " << std::setprecision(1) << ms;
    total += ms;
  }
  out << ", total " << total << "\n  wrote " << dir << "/labels.json\n";
}

// One warning line on stderr for a poor fit (LabelConfidence::poor_fit).
void WarnIfPoorFit(const LabelResult& result) {
  if (!result.confidence.poor_fit) return;
  std::ostringstream line;  // its own format, not std::cerr's
  line << std::fixed << std::setprecision(1) << "warning: " << result.source
       << ": poor fit: the body model's cost is " << 100 * result.confidence.relative_cost
       << "% of its weight (above " << 100 * kPoorFitRelativeCost
       << "%): the shape may not be a body the model can match (limbs missing, merged "
          "or stubs); the labels are unreliable\n";
  std::cerr << line.str();
}

// The frames of a sequence: sub-folders of `dir` whose names match `glob`.
std::vector<std::string> FindFrames(const std::string& dir, const std::string& glob) {
  std::error_code error;
  if (!fs::is_directory(dir, error)) {
    throw std::invalid_argument(dir + ": not a folder");
  }
  std::vector<std::string> frames;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, error)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && fnmatch(glob.c_str(), name.c_str(), 0) == 0) {
      frames.push_back(name);
    }
  }
  if (error) throw std::invalid_argument(dir + ": " + error.message());
  std::sort(frames.begin(), frames.end());
  if (frames.empty()) {
    throw std::invalid_argument(dir + ": no sub-folder matches --frames '" + glob + "'");
  }
  return frames;
}

int RunSequence(const std::string& dir, const std::string& glob, const std::string& out_dir,
                LabelOptions options, bool overlays, int threads) {
  const std::vector<std::string> frames = FindFrames(dir, glob);
  const int num_workers = std::max(
      1, std::min<int>(static_cast<int>(frames.size()),
                       threads > 0 ? threads
                                   : static_cast<int>(std::thread::hardware_concurrency())));
  options.num_threads = 1;  // parallel over frames, not inside them
  std::vector<std::string> errors(frames.size());
  std::vector<double> total_ms(frames.size(), 0.0);
  std::vector<char> poor_fit(frames.size(), 0);  // char, not bool: written by several threads
  std::atomic<int> next{0};
  std::atomic<int> done{0};
  std::atomic<int> failed{0};
  std::mutex print;
  const bool tty = isatty(2);
  const auto progress = [&]() {
    std::lock_guard<std::mutex> lock(print);
    const int n = static_cast<int>(frames.size());
    const int width = 30;
    const int filled = width * done / n;
    std::cerr << (tty ? "\r" : "") << "[" << std::string(filled, '#')
              << std::string(width - filled, ' ') << "] " << done << "/" << n << " frames";
    if (failed > 0) std::cerr << ", " << failed << " failed";
    std::cerr << (tty ? "" : "\n") << std::flush;
  };
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> workers;
  for (int w = 0; w < num_workers; ++w) {
    workers.emplace_back([&]() {
      for (int i = next++; i < static_cast<int>(frames.size()); i = next++) {
        try {
          const LabelResult result =
              LabelSilhouetteFolder(dir + "/" + frames[i], out_dir + "/" + frames[i], options, overlays);
          for (const auto& [stage, ms] : result.timings_ms) total_ms[i] += ms;
          poor_fit[i] = result.confidence.poor_fit;
        } catch (const std::exception& error) {
          errors[i] = error.what();
          ++failed;
        }
        ++done;
        progress();
      }
    });
  }
  for (std::thread& worker : workers) worker.join();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (tty) std::cerr << "\n";

  nlohmann::ordered_json summary;
  summary["frames"] = frames.size();
  summary["labelled"] = frames.size() - failed;
  summary["failed"] = failed.load();
  summary["wall_s"] = wall_s;
  summary["workers"] = num_workers;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (size_t i = 0; i < frames.size(); ++i) {
    nlohmann::ordered_json frame = {{"frame", frames[i]}, {"ok", errors[i].empty()}};
    if (errors[i].empty()) {
      frame["labels"] = out_dir + "/" + frames[i] + "/labels.json";
      frame["total_ms"] = total_ms[i];
      frame["poor_fit"] = static_cast<bool>(poor_fit[i]);
    } else {
      frame["error"] = errors[i];
    }
    list.push_back(frame);
  }
  summary["results"] = list;
  std::error_code error;
  fs::create_directories(out_dir, error);
  WriteText(out_dir + "/summary.json", summary.dump(2) + "\n");

  std::cout << frames.size() << " frames: " << frames.size() - failed << " labelled, " << failed
            << " failed, in " << std::fixed << std::setprecision(1) << wall_s << " s on "
            << num_workers << " workers\n";
  for (size_t i = 0; i < frames.size(); ++i) {
    if (!errors[i].empty()) std::cout << "  failed: " << errors[i] << "\n";
  }
  const long poor = std::count(poor_fit.begin(), poor_fit.end(), 1);
  if (poor > 0) {
    std::cerr << "warning: " << poor << " frame(s) with a poor fit (their labels are "
              << "unreliable; \"poor_fit\" in summary.json)\n";
  }
  std::cout << "wrote " << out_dir << "/summary.json\n";
  return failed > 0 ? 1 : 0;
}

}  // namespace

int RunLabel(int argc, char** argv) {
  CLI::App app(
      "Labels the head, hands and feet of a subject seen in a silhouette set: "
      "visual hull, curve skeleton, data tree, alignment to the body model. Writes "
      "labels.json, skeleton.ply, hull.ply and overlay_NN.png / contact_sheet.png "
      "into the output folder. With --frames, labels every matching sub-folder of "
      "a sequence folder in parallel.",
      argv[0]);
  std::string path;
  std::string out_dir;
  std::string frames;
  CommonOptions common;
  app.add_option("VIEWS_DIR", path,
                 "silhouette set (a folder with its camera file, or the camera file); "
                 "with --frames, the folder of the frames")
      ->required();
  app.add_option("--out", out_dir, "output folder")->required();
  app.add_option("--frames", frames,
                 "sequence mode: label every sub-folder whose name matches this glob "
                 "('frame_*'), results in OUT/<frame>/ and OUT/summary.json");
  AddCommonOptions(&app, &common);
  POSEINIT_PARSE(app, argc, argv);
  const LabelOptions options = Finish(&common);
  if (!frames.empty()) {
    return RunSequence(path, frames, out_dir, options, !common.no_overlays, common.threads);
  }
  const LabelResult result = LabelSilhouetteFolder(path, out_dir, options, !common.no_overlays);
  PrintResult(std::cout, result, out_dir);
  WarnIfPoorFit(result);
  return 0;
}

int RunLabelMesh(int argc, char** argv) {
  CLI::App app(
      "Labels the head, hands and feet of a subject given as a mesh: the mesh is "
      "skeletonised directly when it is closed, 2-manifold and one piece (reduced "
      "first when large), repaired with --repair otherwise; --via-silhouettes "
      "renders it from a camera ring and goes through the visual hull instead. "
      "Writes labels.json, skeleton.ply and overlays of rendered views.",
      argv[0]);
  std::string mesh_path;
  std::string out_dir;
  bool via_silhouettes = false;
  int views = 8;
  CommonOptions common;
  app.add_option("MESH", mesh_path, "the mesh (.ply, .obj, .off or .stl)")->required();
  app.add_option("--out", out_dir, "output folder")->required();
  app.add_flag("--repair", common.label.mesh_prep.repair,
               "rebuild a closed mesh (voxels) when the mesh is open, non-manifold or in "
               "several parts");
  app.add_option("--target-vertices", common.label.mesh_prep.target_vertices,
                 "re-extract larger meshes at about this many vertices (0: never)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--via-silhouettes", via_silhouettes,
               "render the mesh from a camera ring and label through the visual hull");
  app.add_option("--views", views, "cameras of the ring (overlays and --via-silhouettes)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  AddCommonOptions(&app, &common);
  POSEINIT_PARSE(app, argc, argv);
  const LabelOptions options = Finish(&common);

  const auto start = std::chrono::steady_clock::now();
  const TriangleMesh mesh = ReadMesh(mesh_path);
  const double read_ms = std::chrono::duration<double, std::milli>(
                             std::chrono::steady_clock::now() - start)
                             .count();
  const Eigen::Vector3d up = options.up ? *options.up : Eigen::Vector3d::UnitY();
  // The ring's silhouettes: the input of --via-silhouettes, and the
  // backgrounds of the overlays; not rendered when neither is wanted.
  SilhouetteSet set;
  double render_ms = 0.0;
  if (via_silhouettes || !common.no_overlays) {
    set.cameras = RingAroundMesh(mesh, up, views);
    set.camera_file = mesh_path;
    const auto render_start = std::chrono::steady_clock::now();
    set.masks = RenderSilhouettes(mesh, set.cameras);
    render_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() -
                                                          render_start)
                    .count();
  }
  LabelResult result = via_silhouettes ? LabelSilhouettes(set, mesh_path, options)
                                       : LabelMesh(mesh, mesh_path, options);
  result.timings_ms.insert(result.timings_ms.begin(), {"read", read_ms});
  if (via_silhouettes) result.timings_ms.insert(result.timings_ms.begin() + 1, {"render", render_ms});
  WriteLabelOutputs(out_dir, &result, ViewsOf(set), !common.no_overlays);
  PrintResult(std::cout, result, out_dir);
  WarnIfPoorFit(result);
  return 0;
}

int RunInspect(int argc, char** argv) {
  CLI::App app("Prints a readable summary of a labels.json: labels, confidence, timings.",
               argv[0]);
  std::string path;
  app.add_option("LABELS_JSON", path, "a labels.json written by poseinit label")->required();
  POSEINIT_PARSE(app, argc, argv);
  std::cout << InspectLabelsJson(ReadTextFile(path), path);
  return 0;
}

}  // namespace poseinit

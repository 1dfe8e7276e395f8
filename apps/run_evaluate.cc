// Copyright poseinit authors. poseinit evaluate (success rate, speed and
// failures on generated subjects or meshes with ground truth) and poseinit
// truth (the ground-truth converter).
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "app_util.h"
#include "commands.h"
#include "poseinit/pipeline/evaluate.h"
#include "poseinit/pipeline/score.h"

namespace poseinit {
namespace {

std::vector<std::string> SplitList(const std::string& option, const std::string& text) {
  std::vector<std::string> items;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const size_t a = item.find_first_not_of(" \t");
    const size_t b = item.find_last_not_of(" \t");
    if (a == std::string::npos) throw std::invalid_argument(option + ": empty item in '" + text + "'");
    items.push_back(item.substr(a, b - a + 1));
  }
  if (items.empty() || text.back() == ',') {
    throw std::invalid_argument(option + ": empty item in '" + text + "'");
  }
  return items;
}

std::vector<int> IntList(const std::string& option, const std::string& text) {
  std::vector<int> values;
  for (const std::string& item : SplitList(option, text)) {
    size_t used = 0;
    int value = 0;
    try {
      value = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || used == 0) {
      throw std::invalid_argument(option + ": '" + item + "' is not an integer");
    }
    values.push_back(value);
  }
  return values;
}

}  // namespace

int RunEvaluate(int argc, char** argv) {
  CLI::App app(
      "Measures how often the pipeline labels head, hands and feet right, how fast, and "
      "at which stage it fails: generates subjects (random poses and body proportions), "
      "renders them through a camera ring, labels and scores every frame for every "
      "condition of the grid (the cross product of the lists). With --meshes, labels "
      "every mesh with a ground-truth file instead, as label-mesh with no options would "
      "(up estimated, the default repair), and with --via-silhouettes through rendered "
      "views too; --orientations turns every subject (mesh and ground truth together) "
      "to each of 8 orientations. Writes report.md, report.csv, "
      "report.json, plots and a gallery of the worst failures into --out.",
      argv[0]);
  EvaluateOptions options;
  std::string out_dir;
  std::string views = "8";
  std::string noise = "none";
  std::string resolutions = "128";
  std::string modes = "rooted-unrooted";
  std::string costs = "abs";
  std::string cleanup = "on";
  std::string shapes = "random";
  std::string hull_ratio = "0.75,2.2";
  app.add_option("--subjects", options.num_subjects, "generated subjects")
      ->capture_default_str();
  app.add_option("--seed", options.seed, "seed of the first subject (subject i: seed + i)")
      ->capture_default_str();
  app.add_option("--out", out_dir, "output folder")->required();
  app.add_option("--views", views, "cameras on the ring, a list (e.g. 4,6,8,12)")
      ->capture_default_str();
  app.add_option("--noise", noise, "silhouette noise levels, a list of none, mild, strong")
      ->capture_default_str();
  app.add_option("--resolution", resolutions, "voxel resolutions of the hull, a list")
      ->capture_default_str();
  AddLabelHullOptions(&app, &options.label.hull);
  app.add_option("--modes", modes,
                 "alignment modes, a list of rooted, rooted-unrooted, unrooted-rooted, unrooted")
      ->capture_default_str();
  app.add_option("--costs", costs, "edge costs, a list of abs, squared")->capture_default_str();
  app.add_option("--cleanup", cleanup, "skeleton clean-up, a list of on, off")
      ->capture_default_str();
  app.add_option("--shapes", shapes,
                 "body proportions: random (RandomBodyShape's mix of kinds and heights) or "
                 "default (the adult defaults, 1.75 m)")
      ->capture_default_str();
  app.add_option("--meshes", options.meshes_dir,
                 "score label-mesh (no options: up estimated, the default repair) on every "
                 "mesh under this folder that has a ground-truth file (NAME_joints.json, "
                 "NAME.ground_truth.json, ground_truth.json) instead of generated subjects");
  app.add_flag("--repair,!--no-repair", options.label.mesh_prep.repair,
               "with --meshes: a mesh that is open, non-manifold or in several parts is "
               "repaired, as label-mesh does by default; --no-repair refuses it (a failure "
               "of the skeleton stage)");
  app.add_flag("--via-silhouettes", options.via_silhouettes,
               "with --meshes: also label each mesh through --views cameras rendered around "
               "it (label-mesh --via-silhouettes; the camera set's up left out, so up is "
               "estimated), each --noise level and --resolution; separate conditions");
  std::string orientations;
  std::string orientation_help =
      "turn every subject, mesh and ground truth together about the mesh's bounding-box "
      "centre, to each orientation of the list (no list: all 8), each a condition: ";
  for (const SubjectOrientation& o : SubjectOrientations()) {
    orientation_help += o.name + ": " + o.description + "; ";
  }
  orientation_help +=
      "for a subject standing with +Y up, facing +Z, in its own frame otherwise. Generated "
      "subjects' views then have no up either, so that up is estimated";
  app.add_option("--orientations", orientations, orientation_help)->expected(0, 1);
  app.add_option("--threads", options.num_threads, "frames in parallel (0: one per core)")
      ->capture_default_str();
  app.add_option("--gallery", options.gallery_size, "worst failures drawn (0: none)")
      ->capture_default_str();
  app.add_option("--tolerance", options.tolerance_fraction,
                 "scoring tolerance, fraction of the height")
      ->capture_default_str();
  app.add_option("--hull-ratio", hull_ratio,
                 "MIN,MAX: a failed frame's hull is to blame when its volume over the true "
                 "volume is outside [MIN, MAX]")
      ->capture_default_str();
  app.add_option("--skeleton-cache", options.label.skeleton_cache,
                 "a folder for the curve skeletons (made if missing): a skeleton computed once "
                 "is read back in later runs instead of computed again (about 3 times "
                 "faster when only the stages after the skeleton change)");
  POSEINIT_PARSE(app, argc, argv);

  if (!options.label.skeleton_cache.empty()) {
    std::error_code error;
    std::filesystem::create_directories(options.label.skeleton_cache, error);
    if (error || !std::filesystem::is_directory(options.label.skeleton_cache)) {
      throw std::invalid_argument(
          "--skeleton-cache: " + options.label.skeleton_cache + ": cannot make the folder (" +
          (error ? error.message() : std::string("a file of that name is in the way")) + ")");
    }
  }
  if (!options.meshes_dir.empty()) {
    for (const char* option : {"--subjects", "--shapes"}) {
      if (app.count(option) > 0) {
        throw std::invalid_argument(std::string(option) + ": not used with --meshes");
      }
    }
    if (!options.via_silhouettes) {
      for (const char* option :
           {"--views", "--noise", "--resolution", "--fill-holes", "--max-misses"}) {
        if (app.count(option) > 0) {
          throw std::invalid_argument(std::string(option) +
                                      ": not used with --meshes without --via-silhouettes");
        }
      }
    }
  } else if (app.count("--repair") + app.count("--no-repair") > 0) {
    throw std::invalid_argument("--repair, --no-repair: only with --meshes");
  } else if (options.via_silhouettes) {
    throw std::invalid_argument(
        "--via-silhouettes: only with --meshes (generated subjects are always seen through "
        "views)");
  }
  if (app.count("--orientations") > 0) {
    options.orientations = orientations.empty()
                               ? SplitList("--orientations", OrientationNames())
                               : SplitList("--orientations", orientations);
    for (const std::string& name : options.orientations) FindOrientation(name);
    options.estimate_up = true;
  }
  options.views = IntList("--views", views);
  options.noise = SplitList("--noise", noise);
  options.resolutions = IntList("--resolution", resolutions);
  options.modes.clear();
  for (const std::string& name : SplitList("--modes", modes)) {
    AlignmentMode mode;
    if (!ParseAlignmentMode(name, &mode)) {
      throw std::invalid_argument("--modes: unknown mode '" + name +
                                  "' (rooted, rooted-unrooted, unrooted-rooted, unrooted)");
    }
    options.modes.push_back(mode);
  }
  options.costs.clear();
  for (const std::string& name : SplitList("--costs", costs)) {
    CostFunction cost;
    if (!ParseCostFunction(name, &cost)) {
      throw std::invalid_argument("--costs: unknown cost '" + name + "' (abs, squared)");
    }
    options.costs.push_back(cost);
  }
  options.cleanup.clear();
  for (const std::string& name : SplitList("--cleanup", cleanup)) {
    if (name != "on" && name != "off") {
      throw std::invalid_argument("--cleanup: '" + name + "' is neither on nor off");
    }
    options.cleanup.push_back(name == "on");
  }
  if (shapes != "random" && shapes != "default") {
    throw std::invalid_argument("--shapes: '" + shapes + "' is neither random nor default");
  }
  options.random_shapes = shapes == "random";
  {
    const std::vector<std::string> bounds = SplitList("--hull-ratio", hull_ratio);
    if (bounds.size() != 2) throw std::invalid_argument("--hull-ratio: give MIN,MAX");
    try {
      options.rule.min_hull_ratio = std::stod(bounds[0]);
      options.rule.max_hull_ratio = std::stod(bounds[1]);
    } catch (const std::exception&) {
      throw std::invalid_argument("--hull-ratio: '" + hull_ratio + "' is not two numbers");
    }
  }
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);

  const bool tty = isatty(2);
  const auto progress = [tty](int done, int total, int failed) {
    if (!tty && done != total && done % 10 != 0) return;
    const int width = 30;
    const int filled = total > 0 ? width * done / total : width;
    std::cerr << (tty ? "\r" : "") << "[" << std::string(filled, '#')
              << std::string(width - filled, ' ') << "] " << done << "/" << total
              << " frames, " << failed << " not side-correct" << (tty ? "" : "\n") << std::flush;
  };
  EvaluationReport report = RunEvaluation(options, out_dir, progress);
  if (tty) std::cerr << "\n";
  std::string command = "poseinit evaluate";
  for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
  report.command = command;
  const std::vector<std::string> written = WriteEvaluationReport(report, out_dir);

  std::cout << std::fixed << std::setprecision(1);
  std::cout << report.frames.size() << " frames in " << report.wall_s << " s on "
            << report.num_workers << " workers\n";
  for (const ConditionSummary& s : SummarizeConditions(report)) {
    std::cout << "  " << s.condition.Name() << ": success "
              << 100.0 * s.scores.success_rate << "%, side-correct "
              << 100.0 * s.scores.side_correct_rate << "%, median " << s.median_total_ms
              << " ms; failures";
    for (const auto& [failure, count] : s.failures) std::cout << " " << ToString(failure) << " " << count;
    std::cout << "; poor fits " << s.num_poor_fit << " (" << s.num_poor_fit_failed
              << " failed); feet at ground contacts " << s.num_grounded << " ("
              << s.num_grounded_failed << " failed)\n";
  }
  for (const std::string& skipped : report.skipped) std::cout << "  skipped: " << skipped << "\n";
  std::cout << "wrote";
  for (const std::string& path : written) std::cout << " " << path;
  std::cout << "\n";
  return 0;
}

int RunTruth(int argc, char** argv) {
  CLI::App app(
      "Converts a joints file of ../shared/data (NAME_joints.json) or a ground-truth file "
      "into the ground_truth.json format of poseinit synth (base and tip of head, hands "
      "and feet, height, frame), which poseinit evaluate --meshes reads.",
      argv[0]);
  std::string in_path;
  std::string out_path;
  app.add_option("JOINTS", in_path, "a joints file or a ground-truth file")->required();
  app.add_option("--out", out_path, "the ground_truth.json to write")->required();
  POSEINIT_PARSE(app, argc, argv);
  const GroundTruth truth = ConvertGroundTruth(in_path, out_path);
  std::cout << std::fixed << std::setprecision(3) << truth.source << ": height " << truth.height
            << ", up (" << truth.up.x() << ", " << truth.up.y() << ", " << truth.up.z() << ")";
  if (!truth.mesh.empty()) std::cout << ", mesh " << truth.mesh;
  std::cout << "\n";
  for (const TruePart& part : truth.parts) {
    std::cout << "  " << std::left << std::setw(11) << part.name << std::right << " base ("
              << part.base.x() << ", " << part.base.y() << ", " << part.base.z() << ") tip ("
              << part.tip.x() << ", " << part.tip.y() << ", " << part.tip.z() << ")"
              << (part.base_joint.empty() ? "" : "  from " + part.base_joint) << "\n";
  }
  std::cout << "wrote " << out_path << "\n";
  return 0;
}

}  // namespace poseinit

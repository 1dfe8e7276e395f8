// Copyright poseinit authors.
#include "poseinit/pipeline/bench_label_mesh.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "poseinit/pipeline/bench_skeleton.h"
#include "poseinit/pipeline/evaluate.h"
#include "poseinit/pipeline/score.h"
#include "poseinit/visualhull/mesh_io.h"
#include "poseinit/visualhull/synthetic_human.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// The ground truth of `mesh_path` beside it (see truth_path), or empty.
std::string TruthBeside(const std::string& mesh_path) {
  const fs::path mesh(mesh_path);
  const fs::path folder = mesh.parent_path().empty() ? fs::path(".") : mesh.parent_path();
  const std::string stem = mesh.stem().string();
  std::error_code error;
  for (const std::string suffix : {"_joints.json", ".ground_truth.json"}) {
    const fs::path candidate = folder / (stem + suffix);
    if (fs::is_regular_file(candidate, error)) return candidate.string();
  }
  // A joints file of the folder whose mesh is this one.
  std::vector<fs::path> joints;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder, error)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 12 && name.compare(name.size() - 12, 12, "_joints.json") == 0) {
      joints.push_back(entry.path());
    }
  }
  std::sort(joints.begin(), joints.end());
  const fs::path wanted = fs::weakly_canonical(mesh, error);
  for (const fs::path& file : joints) {
    try {
      const GroundTruth truth = ReadGroundTruth(file.string());
      if (!truth.mesh.empty() && fs::weakly_canonical(truth.mesh, error) == wanted) {
        return file.string();
      }
    } catch (const std::invalid_argument&) {
      // Not a usable joints file: not this mesh's truth.
    }
  }
  return "";
}

std::string Fixed(double value, int digits) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << value;
  return out.str();
}

}  // namespace

bool BenchLabelMeshOptions::Check(std::string* why) const {
  const auto fail = [why](const std::string& reason) {
    if (why) *why = "bench label-mesh: " + reason;
    return false;
  };
  if (mesh_path.empty()) {
    const std::vector<std::string>& known = NamedPoseNames();
    if (std::find(known.begin(), known.end(), pose) == known.end()) {
      return fail("unknown pose '" + pose + "'");
    }
    if (target_vertices < 200 || target_vertices > 200000) {
      return fail("vertices " + std::to_string(target_vertices) + " is outside [200, 200000]");
    }
    if (!(height > 0.0 && height <= 3.0)) return fail("height must be in (0, 3] metres");
  }
  if (repeat < 1) return fail("runs is " + std::to_string(repeat) + ", must be >= 1");
  if (warmup < 0) return fail("warmup is " + std::to_string(warmup) + ", must be >= 0");
  if (!(target_ms > 0.0 && std::isfinite(target_ms))) return fail("target_ms must be positive");
  std::string reason;
  if (!label.Check(&reason)) return fail("label options: " + reason);
  return true;
}

BenchLabelMeshResult RunBenchLabelMesh(const BenchLabelMeshOptions& options,
                                       const std::function<void(int, int, double)>& progress) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);
  BenchLabelMeshResult result;
  result.options = options;
  result.num_threads = options.label.num_threads > 0
                           ? options.label.num_threads
                           : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  TriangleMesh mesh;
  std::optional<GroundTruth> truth;
  if (options.mesh_path.empty()) {
    const SyntheticHuman human =
        MakeSubjectWithVertexCount(options.pose, options.target_vertices, options.height);
    mesh = human.mesh;
    truth = TruthOfSubject(human);
    result.mesh = "generated " + options.pose;
  } else {
    mesh = ReadMesh(options.mesh_path);
    result.mesh = options.mesh_path;
    result.truth_path =
        options.truth_path.empty() ? TruthBeside(options.mesh_path) : options.truth_path;
    if (!result.truth_path.empty()) truth = ReadGroundTruth(result.truth_path);
  }
  result.mesh_vertices = mesh.NumVertices();
  result.mesh_faces = mesh.NumFaces();

  std::vector<double> cpu;
  std::vector<std::string> stages;
  std::map<std::string, std::vector<double>> stage_samples;
  LabelResult last;
  const int runs = options.warmup + options.repeat;
  for (int run = 0; run < runs; ++run) {
    const std::clock_t cpu_start = std::clock();
    const auto start = Clock::now();
    LabelResult labelled = LabelMesh(mesh, result.mesh, options.label);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    const double cpu_ms = 1000.0 * static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    if (progress) progress(run, runs, ms);
    if (run < options.warmup) continue;
    result.runs_ms.push_back(ms);
    cpu.push_back(cpu_ms);
    for (const auto& [stage, stage_ms] : labelled.timings_ms) {
      if (!stage_samples.count(stage)) stages.push_back(stage);
      stage_samples[stage].push_back(stage_ms);
    }
    last = std::move(labelled);
  }
  result.median_ms = Median(result.runs_ms);
  result.min_ms = *std::min_element(result.runs_ms.begin(), result.runs_ms.end());
  result.max_ms = *std::max_element(result.runs_ms.begin(), result.runs_ms.end());
  result.cpu_ms = Median(cpu);
  for (const std::string& stage : stages) {
    result.stage_ms.push_back({stage, Median(stage_samples[stage])});
  }
  result.up_source = last.subject.up_source;
  result.prepared_vertices = last.skeleton_mesh.NumVertices();
  if (last.preparation) {
    std::vector<std::string> done;
    if (last.preparation->repaired) done.push_back("repaired");
    if (last.preparation->reduced) done.push_back("reduced");
    if (last.preparation->refined) done.push_back("refined");
    for (const std::string& d : done) {
      result.preparation += (result.preparation.empty() ? "" : " ") + d;
    }
  }
  if (result.preparation.empty()) result.preparation = "as is";
  if (truth) {
    std::map<std::string, PredictedPoint> predictions;
    for (const PartLabel& label : last.labels) {
      predictions[label.name] = {label.found, label.position};
    }
    const FrameScore score = ScoreFrame(*truth, predictions);
    result.scored = true;
    result.correct = score.success;
    result.side_correct = score.side_correct;
  }
  return result;
}

std::string BenchLabelMeshTable(const BenchLabelMeshResult& result) {
  std::ostringstream out;
  const BenchLabelMeshOptions& o = result.options;
  out << "label-mesh: " << result.mesh << ", " << result.mesh_vertices << " vertices, "
      << result.mesh_faces << " faces (prepared: " << result.preparation << ", "
      << result.prepared_vertices << " vertices); LabelMesh as label-mesh with no options, "
      << result.num_threads << " thread(s), " << o.warmup << " untimed + " << o.repeat
      << " timed runs\n";
  const bool met = result.median_ms <= o.target_ms;
  out << "  median " << Fixed(result.median_ms, 1) << " ms (target " << Fixed(o.target_ms, 0)
      << " ms on 2 cores: " << (met ? "met" : "MISSED") << "), min " << Fixed(result.min_ms, 1)
      << ", max " << Fixed(result.max_ms, 1) << ", CPU " << Fixed(result.cpu_ms, 1) << " ms\n";
  out << "  stages (median ms):";
  for (const auto& [stage, ms] : result.stage_ms) out << " " << stage << " " << Fixed(ms, 1);
  out << "\n  up: " << (result.up_source.empty() ? "-" : result.up_source) << "; labels: ";
  if (!result.scored) {
    out << "not scored (no ground truth)";
  } else {
    out << (result.side_correct ? "side-correct"
            : result.correct    ? "correct, sides exchanged"
                                : "WRONG")
        << (result.truth_path.empty() ? " (generator's truth)" : " (" + result.truth_path + ")");
  }
  out << "\n";
  return out.str();
}

std::string BenchLabelMeshJson(const BenchLabelMeshResult& result, int indent) {
  const BenchLabelMeshOptions& o = result.options;
  nlohmann::ordered_json options;
  options["mesh"] = o.mesh_path;
  if (o.mesh_path.empty()) {
    options["pose"] = o.pose;
    options["vertices"] = o.target_vertices;
    options["height"] = o.height;
  }
  options["truth"] = o.truth_path;
  options["runs"] = o.repeat;
  options["warmup"] = o.warmup;
  options["threads"] = o.label.num_threads;
  options["repair"] = o.label.mesh_prep.repair;
  options["target_vertices"] = o.label.mesh_prep.target_vertices;
  nlohmann::ordered_json json;
  json["schema_version"] = 1;
  json["benchmark"] = "label-mesh";
  json["options"] = options;
  json["target_ms"] = o.target_ms;
  json["mesh"] = result.mesh;
  json["mesh_vertices"] = result.mesh_vertices;
  json["mesh_faces"] = result.mesh_faces;
  json["preparation"] = result.preparation;
  json["prepared_vertices"] = result.prepared_vertices;
  json["threads"] = result.num_threads;
  json["median_ms"] = result.median_ms;
  json["min_ms"] = result.min_ms;
  json["max_ms"] = result.max_ms;
  json["cpu_ms"] = result.cpu_ms;
  json["target_met"] = result.median_ms <= o.target_ms;
  nlohmann::ordered_json stages = nlohmann::ordered_json::object();
  for (const auto& [stage, ms] : result.stage_ms) stages[stage] = ms;
  json["stage_ms"] = stages;
  json["runs_ms"] = result.runs_ms;
  json["up_source"] = result.up_source;
  json["scored"] = result.scored;
  if (result.scored) {
    json["correct"] = result.correct;
    json["side_correct"] = result.side_correct;
    json["truth"] = result.truth_path;
  }
  return json.dump(indent);
}

}  // namespace poseinit

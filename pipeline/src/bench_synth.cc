// Copyright poseinit authors.
#include "poseinit/pipeline/bench_synth.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numeric>
#include <set>
#include <stdexcept>

#include "poseinit/visualhull/mesh_check.h"

namespace poseinit {
namespace {

using OrderedJson = nlohmann::ordered_json;

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const size_t mid = values.size() / 2;
  return values.size() % 2 == 1 ? values[mid] : 0.5 * (values[mid - 1] + values[mid]);
}

double Round(double value, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::round(value * scale) / scale;
}

}  // namespace

bool BenchSynthOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = "bench synth: " + message;
    return false;
  };
  if (poses.empty()) return fail("no pose to time");
  std::set<std::string> seen;
  for (const std::string& pose : poses) {
    const auto& names = NamedPoseNames();
    if (pose != "random" && std::find(names.begin(), names.end(), pose) == names.end()) {
      return fail("unknown pose '" + pose + "'");
    }
    if (!seen.insert(pose).second) return fail("pose '" + pose + "' listed twice");
  }
  if (random_seeds < 1) return fail("random_seeds must be >= 1");
  if (repeat < 1) return fail("repeat must be >= 1");
  std::string subject_why;
  if (!subject.Check(&subject_why)) return fail(subject_why);
  return true;
}

BenchSynthResult RunBenchSynth(const BenchSynthOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);
  BenchSynthResult result;
  result.options = options;
  // (label, named pose or "", seed)
  struct Subject {
    std::string label;
    std::string name;
    uint32_t seed;
  };
  std::vector<Subject> subjects;
  for (const std::string& pose : options.poses) {
    if (pose == "random") {
      for (int i = 0; i < options.random_seeds; ++i) {
        const uint32_t seed = options.seed + static_cast<uint32_t>(i);
        subjects.push_back({"random " + std::to_string(seed), "", seed});
      }
    } else {
      subjects.push_back({pose, pose, 0});
    }
  }
  std::vector<double> all;
  for (const Subject& subject : subjects) {
    auto generate = [&]() {
      const BodyShape shape;
      const BodyPose pose =
          subject.name.empty() ? RandomPose(subject.seed, shape) : NamedPose(subject.name, shape);
      return MakeSyntheticHuman(pose, shape, options.subject);
    };
    const SyntheticHuman warm = generate();
    const MeshTopology topology = AnalyzeMesh(warm.mesh);
    std::vector<double> times;
    for (int run = 0; run < options.repeat; ++run) {
      const auto start = std::chrono::steady_clock::now();
      const SyntheticHuman human = generate();
      times.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count());
    }
    BenchSynthRow row;
    row.pose = subject.label;
    row.median_ms = Median(times);
    row.worst_ms = *std::max_element(times.begin(), times.end());
    row.num_vertices = topology.num_vertices;
    row.num_faces = topology.num_faces;
    row.euler_characteristic = topology.euler_characteristic;
    result.rows.push_back(row);
    all.insert(all.end(), times.begin(), times.end());
  }
  result.median_ms = Median(all);
  result.worst_ms = *std::max_element(all.begin(), all.end());
  result.mean_ms = std::accumulate(all.begin(), all.end(), 0.0) / all.size();
  result.min_vertices = result.rows.front().num_vertices;
  result.max_vertices = result.rows.front().num_vertices;
  for (const BenchSynthRow& row : result.rows) {
    result.min_vertices = std::min(result.min_vertices, row.num_vertices);
    result.max_vertices = std::max(result.max_vertices, row.num_vertices);
  }
  return result;
}

std::string BenchSynthTable(const BenchSynthResult& result) {
  std::string text;
  char line[160];
  std::snprintf(line, sizeof(line), "%-16s %9s %9s %6s %10s %10s\n", "pose", "vertices",
                "faces", "euler", "median ms", "worst ms");
  text += line;
  for (const BenchSynthRow& row : result.rows) {
    std::snprintf(line, sizeof(line), "%-16s %9d %9d %6d %10.1f %10.1f\n", row.pose.c_str(),
                  row.num_vertices, row.num_faces, row.euler_characteristic, row.median_ms,
                  row.worst_ms);
    text += line;
  }
  std::snprintf(line, sizeof(line),
                "all %zu subjects x %d runs: median %.1f ms, worst %.1f ms, mean %.1f ms; "
                "%d to %d vertices\n",
                result.rows.size(), result.options.repeat, result.median_ms, result.worst_ms,
                result.mean_ms, result.min_vertices, result.max_vertices);
  text += line;
  return text;
}

std::string BenchSynthJson(const BenchSynthResult& result, int indent) {
  const BenchSynthOptions& o = result.options;
  OrderedJson root;
  root["schema_version"] = 1;
  root["benchmark"] = "synth";
  root["options"] = {{"poses", o.poses},
                     {"seed", o.seed},
                     {"random_seeds", o.random_seeds},
                     {"repeat", o.repeat},
                     {"height", o.subject.height},
                     {"up", {o.subject.up.x(), o.subject.up.y(), o.subject.up.z()}},
                     {"grid_spacing", o.subject.grid_spacing},
                     {"collapse_edges", o.subject.collapse_edges},
                     {"blend", o.subject.blend},
                     {"smoothing_iterations", o.subject.smoothing_iterations}};
  root["median_ms"] = Round(result.median_ms, 3);
  root["worst_ms"] = Round(result.worst_ms, 3);
  root["mean_ms"] = Round(result.mean_ms, 3);
  root["min_vertices"] = result.min_vertices;
  root["max_vertices"] = result.max_vertices;
  OrderedJson rows = OrderedJson::array();
  for (const BenchSynthRow& row : result.rows) {
    rows.push_back({{"pose", row.pose},
                    {"vertices", row.num_vertices},
                    {"faces", row.num_faces},
                    {"euler_characteristic", row.euler_characteristic},
                    {"median_ms", Round(row.median_ms, 3)},
                    {"worst_ms", Round(row.worst_ms, 3)}});
  }
  root["results"] = rows;
  return root.dump(indent);
}

}  // namespace poseinit

// Copyright poseinit authors. The label-mesh benchmark: its options check, a
// tiny run on a generated subject (runs, stages, score against the
// generator's truth), and a mesh file whose ground truth lies beside it (no
// timing assertions: the machine is shared).
#include "poseinit/pipeline/bench_label_mesh.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "poseinit/pipeline/bench_skeleton.h"
#include "poseinit/pipeline/evaluate.h"
#include "poseinit/pipeline/score.h"
#include "poseinit/visualhull/mesh_io.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;

std::string Why(const BenchLabelMeshOptions& options) {
  std::string why;
  return options.Check(&why) ? std::string() : why;
}

TEST(BenchLabelMeshOptionsTest, DefaultsPassAndAreLabelMeshs) {
  const BenchLabelMeshOptions options;
  EXPECT_TRUE(options.Check()) << Why(options);
  EXPECT_EQ(options.target_vertices, 12000);
  EXPECT_EQ(options.target_ms, 1000.0);
  // As label-mesh with no options: no up given.
  EXPECT_FALSE(options.label.up.has_value());
  EXPECT_TRUE(options.label.mesh_prep.repair) << "label-mesh repairs by default";
}

TEST(BenchLabelMeshOptionsTest, EachProblemIsNamed) {
  struct Case {
    std::function<void(BenchLabelMeshOptions*)> change;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {[](BenchLabelMeshOptions* o) { o->pose = "dab"; }, "unknown pose 'dab'"},
      {[](BenchLabelMeshOptions* o) { o->target_vertices = 100; }, "vertices 100 is outside"},
      {[](BenchLabelMeshOptions* o) { o->height = 0; }, "height"},
      {[](BenchLabelMeshOptions* o) { o->height = NAN; }, "height"},
      {[](BenchLabelMeshOptions* o) { o->repeat = 0; }, "runs is 0"},
      {[](BenchLabelMeshOptions* o) { o->warmup = -1; }, "warmup is -1"},
      {[](BenchLabelMeshOptions* o) { o->target_ms = 0; }, "target_ms"},
      {[](BenchLabelMeshOptions* o) { o->label.num_threads = -1; }, "label options"},
  };
  for (const Case& c : cases) {
    BenchLabelMeshOptions options;
    c.change(&options);
    const std::string why = Why(options);
    EXPECT_EQ(why.rfind("bench label-mesh: ", 0), 0u) << why;
    EXPECT_NE(why.find(c.expected), std::string::npos) << why << " (expected " << c.expected << ")";
    EXPECT_THROW(RunBenchLabelMesh(options), std::invalid_argument) << c.expected;
  }
  // A mesh given: the generated subject's fields are not used.
  BenchLabelMeshOptions options;
  options.mesh_path = "whatever.obj";
  options.pose = "dab";
  EXPECT_TRUE(options.Check()) << Why(options);
  try {
    RunBenchLabelMesh(options);
    ADD_FAILURE() << "a missing mesh was read";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("whatever.obj"), std::string::npos) << error.what();
  }
}

TEST(BenchLabelMeshRunTest, GeneratedSubject) {
  BenchLabelMeshOptions options;
  options.target_vertices = 2000;
  options.repeat = 2;
  options.warmup = 1;
  std::vector<int> seen;
  const BenchLabelMeshResult result =
      RunBenchLabelMesh(options, [&](int run, int runs, double ms) {
        EXPECT_EQ(runs, 3);
        EXPECT_GT(ms, 0.0);
        seen.push_back(run);
      });
  EXPECT_EQ(seen, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(result.mesh, "generated standing");
  const SyntheticHuman human = MakeSubjectWithVertexCount("standing", 2000);
  EXPECT_EQ(result.mesh_vertices, human.mesh.NumVertices());
  EXPECT_EQ(result.mesh_faces, human.mesh.NumFaces());
  ASSERT_EQ(result.runs_ms.size(), 2u);
  EXPECT_EQ(result.min_ms, std::min(result.runs_ms[0], result.runs_ms[1]));
  EXPECT_EQ(result.max_ms, std::max(result.runs_ms[0], result.runs_ms[1]));
  EXPECT_DOUBLE_EQ(result.median_ms, 0.5 * (result.runs_ms[0] + result.runs_ms[1]));
  EXPECT_GT(result.cpu_ms, 0.0);
  std::vector<std::string> stages;
  double stage_sum = 0.0;
  for (const auto& [stage, ms] : result.stage_ms) {
    stages.push_back(stage);
    EXPECT_GE(ms, 0.0) << stage;
    stage_sum += ms;
  }
  for (const std::string stage : {"prepare", "skeleton", "tree", "align", "labels"}) {
    EXPECT_NE(std::find(stages.begin(), stages.end(), stage), stages.end()) << stage;
  }
  // The stages are inside the call (medians of parts <= about the whole).
  EXPECT_LE(stage_sum, 1.5 * result.max_ms);
  EXPECT_GT(result.prepared_vertices, 100);
  EXPECT_FALSE(result.preparation.empty());
  EXPECT_FALSE(result.up_source.empty());
  // Scored against the generator's truth, the same way ScoreFrame does.
  EXPECT_TRUE(result.scored);
  EXPECT_TRUE(result.truth_path.empty());
  EXPECT_TRUE(result.correct) << "a standing default body";

  const std::string table = BenchLabelMeshTable(result);
  EXPECT_NE(table.find("generated standing"), std::string::npos) << table;
  EXPECT_NE(table.find("(target 1000 ms on 2 cores: "), std::string::npos) << table;
  EXPECT_NE(table.find("skeleton"), std::string::npos) << table;

  const nlohmann::json json = nlohmann::json::parse(BenchLabelMeshJson(result));
  EXPECT_EQ(json["benchmark"], "label-mesh");
  EXPECT_EQ(json["schema_version"], 1);
  EXPECT_EQ(json["mesh_vertices"], result.mesh_vertices);
  EXPECT_EQ(json["runs_ms"].size(), 2u);
  EXPECT_DOUBLE_EQ(json["median_ms"].get<double>(), result.median_ms);
  EXPECT_TRUE(json["stage_ms"].contains("skeleton"));
  EXPECT_EQ(json["target_met"], result.median_ms <= 1000.0);
}

// A mesh file with NAME.ground_truth.json beside it is scored against it.
TEST(BenchLabelMeshRunTest, MeshFileWithTruthBeside) {
  const fs::path dir =
      fs::temp_directory_path() / ("poseinit_bench_label_mesh_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const SyntheticHuman human = MakeSubjectWithVertexCount("walking", 1500);
  WriteMesh((dir / "walker.ply").string(), human.mesh);
  GroundTruth truth = TruthOfSubject(human);
  truth.source = "walker";
  std::ofstream(dir / "walker.ground_truth.json") << GroundTruthToJson(truth);

  BenchLabelMeshOptions options;
  options.mesh_path = (dir / "walker.ply").string();
  options.repeat = 1;
  options.warmup = 0;
  const BenchLabelMeshResult result = RunBenchLabelMesh(options);
  EXPECT_EQ(result.mesh, options.mesh_path);
  EXPECT_EQ(result.mesh_vertices, human.mesh.NumVertices());
  EXPECT_EQ(result.median_ms, result.runs_ms.at(0));
  EXPECT_TRUE(result.scored);
  EXPECT_EQ(fs::path(result.truth_path).filename(), "walker.ground_truth.json");

  // Without truth: timed, not scored.
  fs::remove(dir / "walker.ground_truth.json");
  const BenchLabelMeshResult bare = RunBenchLabelMesh(options);
  EXPECT_FALSE(bare.scored);
  EXPECT_NE(BenchLabelMeshTable(bare).find("not scored"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace poseinit

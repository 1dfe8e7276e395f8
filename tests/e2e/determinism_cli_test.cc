// Copyright poseinit authors. Same input, same answer: the commands a user
// runs give byte-identical files (the timings in labels.json aside) run
// after run, with one thread or two, and a frame inside a 2-worker evaluate
// scores as it does alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;

using testing_cli::Quoted;
using testing_cli::RunResult;
using testing_cli::Slurp;

// A JSON output without its timings (labels.json's "timings_ms", the
// skeleton tree's "timings"): the one part that may differ.
std::string WithoutTimings(const fs::path& path, const std::string& key = "timings_ms") {
  nlohmann::json json = nlohmann::json::parse(Slurp(path));
  EXPECT_TRUE(json.contains(key)) << path;
  json.erase(key);
  return json.dump(1);
}

// Every file of a result folder but labels.json, by name.
std::vector<std::string> OtherFiles(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && name != "labels.json") names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

void ExpectSameResult(const fs::path& first, const fs::path& other) {
  EXPECT_EQ(WithoutTimings(other / "labels.json"), WithoutTimings(first / "labels.json"))
      << other << " differs from " << first;
  const std::vector<std::string> names = OtherFiles(first);
  EXPECT_EQ(OtherFiles(other), names) << other;
  for (const std::string& name : names) {
    EXPECT_TRUE(Slurp(other / name) == Slurp(first / name))
        << other / name << " differs from " << first / name;
  }
}

// The columns of an evaluate CSV row that are not times.
std::string RowWithoutTimes(const std::string& header, const std::string& row) {
  std::stringstream names(header), values(row);
  std::string name, value, kept;
  while (std::getline(names, name, ',') && std::getline(values, value, ',')) {
    if (name.size() > 3 && name.compare(name.size() - 3, 3, "_ms") == 0) continue;
    kept += name + "=" + value + ";";
  }
  return kept;
}

// seed -> the row without times, from an evaluate report.csv.
std::map<std::string, std::string> RowsBySeed(const fs::path& csv) {
  std::stringstream lines(Slurp(csv));
  std::string header, line;
  std::getline(lines, header);
  std::map<std::string, std::string> rows;
  while (std::getline(lines, line)) {
    if (line.empty()) continue;
    const std::string seed = line.substr(line.find(',') + 1, line.find(',', line.find(',') + 1) -
                                                                 line.find(',') - 1);
    rows[seed] = RowWithoutTimes(header, line);
  }
  return rows;
}

class DeterminismCliTest : public testing_cli::CliFixture {};

// The check: a random pose seen by 8 cameras and one above,
// labelled five times with one thread and five with two.
TEST_F(DeterminismCliTest, LabelGivesTheSameFilesEveryRunWhateverTheThreads) {
  ASSERT_EQ(Run("synth --pose random --seed 4242 --out " + Quoted(dir_ / "subject")).exit_code, 0);
  ASSERT_EQ(Run("rig --cameras 8 --top --out " + Quoted(dir_ / "rig.yaml")).exit_code, 0);
  const RunResult render = Run("render " + Quoted(dir_ / "subject" / "subject.ply") +
                               " --cameras " + Quoted(dir_ / "rig.yaml") + " --out " +
                               Quoted(dir_ / "views"));
  ASSERT_EQ(render.exit_code, 0) << render.err;
  std::vector<fs::path> results;
  for (const int threads : {1, 2}) {
    for (int run = 0; run < 5; ++run) {
      const fs::path out = dir_ / ("t" + std::to_string(threads) + "_" + std::to_string(run));
      // Overlays on the first run of each thread count (they take longer).
      const RunResult label = Run("label " + Quoted(dir_ / "views") + " --out " + Quoted(out) +
                                  " --threads " + std::to_string(threads) +
                                  (run == 0 ? "" : " --no-overlays"));
      ASSERT_EQ(label.exit_code, 0) << label.err;
      results.push_back(out);
    }
  }
  // With overlays: every file; without (labels.json's "outputs" then lists
  // fewer files): every file of the first such run.
  ExpectSameResult(results[0], results[5]);
  for (size_t i = 2; i < results.size(); ++i) {
    if (i != 5) ExpectSameResult(results[1], results[i]);
  }
  EXPECT_TRUE(Slurp(results[1] / "skeleton.ply") == Slurp(results[0] / "skeleton.ply"));
}

TEST_F(DeterminismCliTest, LabelMeshSkeletonAndHullGiveTheSameFiles) {
  const std::string mesh = Quoted(fs::path(POSEINIT_TESTDATA) / "cesium_man_t0.50.obj");
  for (const int threads : {1, 2, 1}) {
    const fs::path out = dir_ / ("mesh_" + std::to_string(threads) + "_" +
                                 std::to_string(fs::exists(dir_ / "mesh_1_0")));
    const RunResult label = Run("label-mesh " + mesh + " --out " + Quoted(out) +
                                " --threads " + std::to_string(threads));
    ASSERT_EQ(label.exit_code, 0) << label.err;
    if (out != dir_ / "mesh_1_0") ExpectSameResult(dir_ / "mesh_1_0", out);
  }

  ASSERT_EQ(Run("synth --pose walking --out " + Quoted(dir_ / "subject")).exit_code, 0);
  ASSERT_EQ(Run("rig --cameras 8 --out " + Quoted(dir_ / "rig.yaml")).exit_code, 0);
  ASSERT_EQ(Run("render " + Quoted(dir_ / "subject" / "subject.ply") + " --cameras " +
                Quoted(dir_ / "rig.yaml") + " --out " + Quoted(dir_ / "views"))
                .exit_code,
            0);
  std::vector<std::string> hulls, trees;
  for (int run = 0; run < 3; ++run) {
    const fs::path hull = dir_ / ("hull_" + std::to_string(run) + ".ply");
    const fs::path tree = dir_ / ("tree_" + std::to_string(run) + ".json");
    ASSERT_EQ(Run("hull " + Quoted(dir_ / "views") + " --out " + Quoted(hull) + " --threads " +
                  std::to_string(1 + run % 2))
                  .exit_code,
              0);
    const RunResult skeleton = Run("skeleton " + Quoted(dir_ / "subject" / "subject.ply") +
                                   " --out " + Quoted(tree));
    ASSERT_EQ(skeleton.exit_code, 0) << skeleton.err;
    hulls.push_back(Slurp(hull));
    trees.push_back(WithoutTimings(tree, "timings"));
  }
  for (int run = 1; run < 3; ++run) {
    EXPECT_TRUE(hulls[run] == hulls[0]) << "hull run " << run;
    EXPECT_TRUE(trees[run] == trees[0]) << "skeleton run " << run;
  }
}

// A frame's score does not depend on which frames run beside it, nor on how
// many workers: subject 202 alone on one worker, and among four on two.
TEST_F(DeterminismCliTest, EvaluateScoresAFrameAsItDoesAlone) {
  const RunResult alone = Run("evaluate --subjects 1 --seed 202 --threads 1 --gallery 0 --out " +
                              Quoted(dir_ / "alone"));
  ASSERT_EQ(alone.exit_code, 0) << alone.err;
  const RunResult four = Run("evaluate --subjects 4 --seed 200 --threads 2 --gallery 0 --out " +
                             Quoted(dir_ / "four"));
  ASSERT_EQ(four.exit_code, 0) << four.err;
  const auto rows_alone = RowsBySeed(dir_ / "alone" / "report.csv");
  const auto rows_four = RowsBySeed(dir_ / "four" / "report.csv");
  ASSERT_EQ(rows_alone.size(), 1u);
  ASSERT_EQ(rows_four.size(), 4u);
  ASSERT_TRUE(rows_four.count("202"));
  EXPECT_EQ(rows_four.at("202"), rows_alone.at("202"));
  EXPECT_NE(rows_alone.at("202").find("leaves="), std::string::npos);
}

}  // namespace
}  // namespace poseinit

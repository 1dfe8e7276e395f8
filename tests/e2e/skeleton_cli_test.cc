// Copyright poseinit authors. 'poseinit skeleton' as a user runs it: a
// generated subject gives a data tree with its five extremities and a PLY;
// meshes that fail the preconditions give one line naming the failure.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_fixture.h"
#include "poseinit/core/json_io.h"
#include "poseinit/core/weighted_tree.h"

#include <array>
#include <cmath>
#include <iostream>

namespace poseinit {
namespace {

namespace fs = std::filesystem;

using testing_cli::RunResult;
using testing_cli::Slurp;

class SkeletonCliTest : public testing_cli::CliFixture {
 protected:
  std::string Quoted(const fs::path& path) const { return "'" + path.string() + "'"; }

  /// Leaf positions of the tree JSON at `path`.
  std::vector<std::array<double, 3>> LeavesOf(const fs::path& path) {
    const WeightedTree tree = ParseTreeJson(Slurp(path), path.string());
    std::vector<std::array<double, 3>> leaves;
    for (const TreeVertex& vertex : tree.Vertices()) {
      if (vertex.label == "leaf" && vertex.position) leaves.push_back(*vertex.position);
    }
    return leaves;
  }
};

/// A closed unit-radius octahedron-like sphere with one face removed: open.
std::string OpenOctahedronObj() {
  return "v 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1\n"
         "f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\n";
}

std::array<double, 3> Point(const nlohmann::json& p) {
  return {p[0].get<double>(), p[1].get<double>(), p[2].get<double>()};
}

double Distance(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

TEST_F(SkeletonCliTest, GeneratedSubjectGivesTreeWithFiveExtremitiesAndPly) {
  const fs::path subject_dir = dir_ / "subject";
  const RunResult synth = Run("synth --pose tpose --out " + Quoted(subject_dir));
  ASSERT_EQ(synth.exit_code, 0) << synth.err;
  const fs::path tree_path = dir_ / "t.json";
  const fs::path ply_path = dir_ / "s.ply";
  const RunResult run = Run("skeleton " + Quoted(subject_dir / "subject.ply") + " --out " +
                            Quoted(tree_path) + " --ply " + Quoted(ply_path));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("leaves"), std::string::npos) << run.out;

  const WeightedTree tree = ParseTreeJson(Slurp(tree_path), tree_path.string());
  int num_leaves = 0;
  for (const TreeVertex& vertex : tree.Vertices()) {
    num_leaves += vertex.label == "leaf";
    EXPECT_TRUE(vertex.position.has_value()) << "vertex " << vertex.id;
  }
  EXPECT_GE(num_leaves, 5);
  const std::string json = Slurp(tree_path);
  for (const char* key : {"\"polyline\"", "\"radius\"", "\"options\"", "\"timings\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }

  const std::string ply = Slurp(ply_path);
  EXPECT_EQ(ply.rfind("ply\n", 0), 0u);
  EXPECT_NE(ply.find("format ascii 1.0"), std::string::npos);
  EXPECT_NE(ply.find("element vertex "), std::string::npos);
  EXPECT_NE(ply.find("element edge "), std::string::npos);
  EXPECT_NE(ply.find("end_header"), std::string::npos);
}

TEST_F(SkeletonCliTest, OpenMeshIsRefused) {
  const fs::path mesh = Write("triangle.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  ExpectOneLineError(
      Run("skeleton " + Quoted(mesh) + " --no-repair --out " + Quoted(dir_ / "t.json")),
      mesh.string(), "open");
  EXPECT_FALSE(fs::exists(dir_ / "t.json"));
  // Repaired by default: a sheet encloses nothing, which the one line says.
  const RunResult repaired = Run("skeleton " + Quoted(mesh) + " --out " + Quoted(dir_ / "t.json"));
  ExpectOneLineError(repaired, mesh.string(), "open");
  EXPECT_NE(repaired.err.find("mesh repair failed"), std::string::npos) << repaired.err;
  EXPECT_FALSE(fs::exists(dir_ / "t.json"));
}

TEST_F(SkeletonCliTest, OpenMeshIsRepairedWithRepair) {
  // A generated subject with a few faces removed: open, then repaired.
  const fs::path subject_dir = dir_ / "subject";
  ASSERT_EQ(Run("synth --pose tpose --format obj --out " + Quoted(subject_dir)).exit_code, 0);
  std::ifstream in(subject_dir / "subject.obj");
  std::ostringstream open;
  std::string line;
  int face = 0;
  while (std::getline(in, line)) {
    if (line.rfind("f ", 0) == 0 && face++ % 500 == 0) continue;  // 1 in 500 faces dropped
    open << line << "\n";
  }
  const fs::path mesh = Write("open.obj", open.str());
  ExpectOneLineError(
      Run("skeleton " + Quoted(mesh) + " --no-repair --out " + Quoted(dir_ / "t.json")),
      mesh.string(), "open");
  const fs::path tree_path = dir_ / "t.json";
  const fs::path prepared = dir_ / "prepared.ply";
  const RunResult run = Run("skeleton " + Quoted(mesh) + " --repair --out " +
                            Quoted(tree_path) + " --prepared-mesh " + Quoted(prepared));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("repaired"), std::string::npos) << run.out;
  EXPECT_GE(LeavesOf(tree_path).size(), 5u);
  EXPECT_TRUE(fs::exists(prepared));
  const nlohmann::json json = nlohmann::json::parse(Slurp(tree_path));
  EXPECT_TRUE(json["preparation"]["repaired"].get<bool>());
  EXPECT_NE(json["preparation"]["input_problem"].get<std::string>().find("open"),
            std::string::npos);
  EXPECT_GT(json["preparation"]["vertices_after"].get<int>(), 0);
  // A tiny open mesh (an octahedron without one face): its hole is filled,
  // and the closed octahedron has a leaf at each of its 6 corners.
  const fs::path tiny = Write("tiny.obj", OpenOctahedronObj());
  const RunResult tiny_run =
      Run("skeleton " + Quoted(tiny) + " --out " + Quoted(dir_ / "u.json"));
  ASSERT_EQ(tiny_run.exit_code, 0) << tiny_run.err;
  const nlohmann::json tiny_json = nlohmann::json::parse(Slurp(dir_ / "u.json"));
  EXPECT_TRUE(tiny_json["preparation"]["repaired"].get<bool>());
  EXPECT_EQ(LeavesOf(dir_ / "u.json").size(), 6u);
}

TEST_F(SkeletonCliTest, EmptyMeshFileIsNamed) {
  const fs::path off = Write("empty.off", "OFF\n0 0 0\n");
  ExpectOneLineError(Run("skeleton " + Quoted(off) + " --out " + Quoted(dir_ / "t.json")),
                     off.string(), "no faces");
  const fs::path ply = Write("empty.ply",
                             "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                             "property float y\nproperty float z\nelement face 0\n"
                             "property list uchar int vertex_indices\nend_header\n");
  ExpectOneLineError(
      Run("skeleton " + Quoted(ply) + " --repair --out " + Quoted(dir_ / "t.json")),
      ply.string(), "no faces");
}

// Leaves matched one-to-one to the true extremities, within the library
// test's tolerance (9 cm of the tip or 4 cm of the part centre).
class SkeletonPoseCliTest : public SkeletonCliTest,
                            public ::testing::WithParamInterface<std::string> {};

TEST_P(SkeletonPoseCliTest, LeavesMatchTheTrueExtremities) {
  const fs::path subject_dir = dir_ / "subject";
  ASSERT_EQ(Run("synth --pose " + GetParam() + " --out " + Quoted(subject_dir)).exit_code, 0);
  const fs::path tree_path = dir_ / "t.json";
  const RunResult run =
      Run("skeleton " + Quoted(subject_dir / "subject.ply") + " --out " + Quoted(tree_path));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::vector<std::array<double, 3>> leaves = LeavesOf(tree_path);
  ASSERT_EQ(leaves.size(), 5u) << run.out;
  const nlohmann::json truth =
      nlohmann::json::parse(Slurp(subject_dir / "ground_truth.json"));
  std::vector<bool> taken(leaves.size(), false);
  for (const auto& [name, extremity] : truth["extremities"].items()) {
    const std::array<double, 3> tip = Point(extremity["tip"]);
    const std::array<double, 3> centre = Point(extremity["centre"]);
    int best = -1;
    double best_score = 1e18;
    for (size_t l = 0; l < leaves.size(); ++l) {
      const double score =
          std::min(Distance(leaves[l], tip) / 0.09, Distance(leaves[l], centre) / 0.04);
      if (score < best_score) {
        best_score = score;
        best = static_cast<int>(l);
      }
    }
    EXPECT_LT(best_score, 1.0) << name;
    EXPECT_FALSE(taken[best]) << name << " shares its leaf";
    taken[best] = true;
  }
}

INSTANTIATE_TEST_SUITE_P(Poses, SkeletonPoseCliTest, ::testing::Values("apose", "walking"));

// Hands on the hips make loops: several candidates, each with a recorded
// cost; the chosen one is of least cost and has the body's five leaves.
TEST_F(SkeletonCliTest, HandsOnHipsChoosesAmongCandidates) {
  const fs::path subject_dir = dir_ / "subject";
  ASSERT_EQ(Run("synth --pose hands_on_hips --out " + Quoted(subject_dir)).exit_code, 0);
  const fs::path tree_path = dir_ / "t.json";
  const RunResult run =
      Run("skeleton " + Quoted(subject_dir / "subject.ply") + " --out " + Quoted(tree_path));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("costs"), std::string::npos) << run.out;
  const nlohmann::json json = nlohmann::json::parse(Slurp(tree_path));
  const nlohmann::json& candidates = json["candidates"];
  const int count = candidates["count"].get<int>();
  ASSERT_GT(count, 1);
  ASSERT_EQ(static_cast<int>(candidates["costs"].size()), count);
  const int index = candidates["index"].get<int>();
  for (int c = 0; c < count; ++c) {
    EXPECT_LE(candidates["costs"][index].get<double>(), candidates["costs"][c].get<double>());
  }
  const size_t num_leaves = LeavesOf(tree_path).size();
  std::cout << "hands_on_hips: " << count << " candidates, chose " << index << " with "
            << num_leaves << " leaves\n";
  EXPECT_EQ(num_leaves, 5u);
  EXPECT_TRUE(json["preparation"]["reduced"].get<bool>());
}

TEST_F(SkeletonCliTest, MissingFileIsNamed) {
  const fs::path mesh = dir_ / "no_such_mesh.ply";
  ExpectOneLineError(Run("skeleton " + Quoted(mesh) + " --out " + Quoted(dir_ / "t.json")),
                     mesh.string(), "no_such_mesh.ply");
}

TEST_F(SkeletonCliTest, TwoComponentsAreRefused) {
  // Two disjoint, consistently oriented tetrahedra.
  const fs::path mesh = Write("two.obj",
                              "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                              "v 5 0 0\nv 6 0 0\nv 5 1 0\nv 5 0 1\n"
                              "f 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n"
                              "f 5 7 6\nf 5 6 8\nf 6 7 8\nf 7 5 8\n");
  ExpectOneLineError(
      Run("skeleton " + Quoted(mesh) + " --no-repair --out " + Quoted(dir_ / "t.json")),
      mesh.string(), "component");
  // Repaired by default: keeping one would lose half the surface.
  ExpectOneLineError(Run("skeleton " + Quoted(mesh) + " --out " + Quoted(dir_ / "t.json")),
                     mesh.string(), "would lose 50% of the surface area");
}

}  // namespace
}  // namespace poseinit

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

#include "cli_fixture.h"
#include "poseinit/core/json_io.h"
#include "poseinit/core/weighted_tree.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;

using testing_cli::RunResult;
using testing_cli::Slurp;

class SkeletonCliTest : public testing_cli::CliFixture {
 protected:
  std::string Quoted(const fs::path& path) const { return "'" + path.string() + "'"; }
};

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
  ExpectOneLineError(Run("skeleton " + Quoted(mesh) + " --out " + Quoted(dir_ / "t.json")),
                     mesh.string(), "open");
  EXPECT_FALSE(fs::exists(dir_ / "t.json"));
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
  ExpectOneLineError(Run("skeleton " + Quoted(mesh) + " --out " + Quoted(dir_ / "t.json")),
                     mesh.string(), "component");
}

}  // namespace
}  // namespace poseinit

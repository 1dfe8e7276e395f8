// Copyright poseinit authors. The command line on hostile JSON inputs: files
// nested hundreds of thousands of levels deep, trees of 100,000 vertices,
// numbers too large for a double, files that are not files. Each must end
// with exit code 1 and one stderr line naming the file, never a crash or a
// hang. The files are generated here.
#include <sys/stat.h>

#include <chrono>
#include <string>

#include "cli_fixture.h"

namespace poseinit {
namespace {

using testing_cli::CliFixture;
using testing_cli::RunResult;

class JsonLimitsCliTest : public CliFixture {
 protected:
  /// Runs and checks: exit 1 (not a crash: that is 128 + signal), one line
  /// on stderr naming `file` and `problem`, within a generous 30 s.
  void ExpectRefused(const std::string& args, const std::string& file,
                     const std::string& problem) {
    SCOPED_TRACE(args);
    const auto start = std::chrono::steady_clock::now();
    const RunResult result = Run(args);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(result.exit_code, 1) << result.err;
    ExpectOneLineError(result, file, problem);
    EXPECT_EQ(result.err.find("json.exception"), std::string::npos) << result.err;
    EXPECT_LT(seconds, 30.0);
  }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  static std::string Deep(int depth, const std::string& open, const std::string& inner,
                          const std::string& close) {
    std::string text;
    text.reserve(depth * (open.size() + close.size()) + inner.size());
    for (int i = 0; i < depth; ++i) text += open;
    text += inner;
    for (int i = 0; i < depth; ++i) text += close;
    return text;
  }

  /// A tree JSON: a chain (star = false) or a star of n vertices.
  static std::string Tree(int n, bool star) {
    std::string text = "{\"vertices\": [";
    for (int i = 0; i < n; ++i) {
      text += (i ? ",{\"id\":" : "{\"id\":") + std::to_string(i) + "}";
    }
    text += "], \"edges\": [";
    for (int i = 1; i < n; ++i) {
      text += (i > 1 ? ",{\"u\":" : "{\"u\":") + std::to_string(star ? 0 : i - 1) +
              ",\"v\":" + std::to_string(i) + ",\"weight\":0.1}";
    }
    return text + "]}";
  }
};

TEST_F(JsonLimitsCliTest, DeeplyNestedTreesAreRefused) {
  Write("deep_arrays.json", Deep(300000, "[", "", "]"));
  Write("deep_objects.json", Deep(300000, "{\"a\":", "1", "}"));
  Write("deep_value.json", "{\"vertices\": [{\"id\": " + Deep(300000, "[", "", "]") +
                               "}], \"edges\": []}");
  const std::string problem = "JSON nested deeper than 64 levels";
  ExpectRefused("align body " + Path("deep_arrays.json"), "deep_arrays.json", problem);
  ExpectRefused("align body " + Path("deep_objects.json"), "deep_objects.json", problem);
  ExpectRefused("align body " + Path("deep_value.json"), "deep_value.json", problem);
  Write("tree.json", Tree(3, false));
  ExpectRefused("align " + Path("deep_objects.json") + " " + Path("tree.json"),
                "deep_objects.json", problem);
  // The --body pattern of label-mesh is read before the mesh.
  ExpectRefused("label-mesh " + Path("missing.ply") + " --body " + Path("deep_arrays.json") +
                    " --out " + Path("out"),
                "deep_arrays.json", problem);
}

TEST_F(JsonLimitsCliTest, HugeTreesAreRefusedByCount) {
  Write("chain100k.json", Tree(100000, false));
  Write("star100k.json", Tree(100000, true));
  ExpectRefused("align body " + Path("chain100k.json"), "chain100k.json",
                "100000 vertices, more than the 5000 a tree may have");
  ExpectRefused("align body " + Path("star100k.json"), "star100k.json", "--max-tree-vertices");
  // Within the vertex limit, the work bound: a 5,000-vertex star.
  Write("star5000.json", Tree(5000, true));
  ExpectRefused("align body " + Path("star5000.json"), "star5000.json",
                "--max-alignment-work");
  // The option raises and lowers the limit.
  Write("chain60.json", Tree(60, false));
  ExpectRefused("align body " + Path("chain60.json") + " --max-tree-vertices 50",
                "chain60.json", "60 vertices, more than the 50");
  const RunResult ok = Run("align body " + Path("chain60.json") + " --max-tree-vertices 60");
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.out.find("\"distance\""), std::string::npos);
}

TEST_F(JsonLimitsCliTest, PoseFilesNameTheKey) {
  Write("pose_1e400.json", R"({"joints": {"left_knee": {"flexion": 1e400}}})");
  ExpectRefused("synth --pose-file " + Path("pose_1e400.json") + " --out " + Path("s"),
                "pose_1e400.json", "joints.left_knee.flexion: 1e400 is not a finite number");
  Write("pose_type.json", R"({"joints": {"left_knee": {"flexion": {"deg": 30}}}})");
  ExpectRefused("synth --pose-file " + Path("pose_type.json") + " --out " + Path("s"),
                "pose_type.json", "joints.left_knee.flexion: must be a number");
  Write("pose_deep.json", "{\"height\": " + Deep(300000, "[", "", "]") + "}");
  ExpectRefused("synth --pose-file " + Path("pose_deep.json") + " --out " + Path("s"),
                "pose_deep.json", "JSON nested deeper than 64 levels");
}

TEST_F(JsonLimitsCliTest, GroundTruthAndPairsFilesAreBounded) {
  Write("truth_deep.json", "{\"extremities\": " + Deep(300000, "{\"a\":", "1", "}") + "}");
  ExpectRefused("truth " + Path("truth_deep.json") + " --out " + Path("gt.json"),
                "truth_deep.json", "JSON nested deeper than 64 levels");
  Write("truth_1e400.json", R"({"extremities": {}, "height": 1e400})");
  ExpectRefused("truth " + Path("truth_1e400.json") + " --out " + Path("gt.json"),
                "truth_1e400.json", "height: 1e400 is not a finite number");
  Write("pairs.jsonl", "{\"pattern\": " + Tree(3, false) + ", \"data\": " +
                           Deep(300000, "[", "", "]") + "}\n");
  ExpectRefused("bench align --pairs " + Path("pairs.jsonl") + " --out " + Path("bench"),
                "pairs.jsonl line 1", "JSON nested deeper than 64 levels");
}

TEST_F(JsonLimitsCliTest, FilesThatAreNotFilesAreRefusedAtOnce) {
  std::filesystem::create_directories(dir_ / "a_folder");
  ExpectRefused("align body " + Path("a_folder"), "a_folder", "not a regular file (a directory)");
  ASSERT_EQ(::mkfifo(Path("a_fifo").c_str(), 0600), 0);
  ExpectRefused("align body " + Path("a_fifo"), "a_fifo", "not a regular file (a FIFO)");
  ExpectRefused("synth --pose-file " + Path("a_fifo") + " --out " + Path("s"), "a_fifo",
                "not a regular file (a FIFO)");
  ExpectRefused("align body /dev/zero", "/dev/zero", "not a regular file (a character device)");
  Write("empty.json", "");
  ExpectRefused("align body " + Path("empty.json"), "empty.json", "malformed JSON");
  Write("garbage.json", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\xff\xfe", 18));
  ExpectRefused("align body " + Path("garbage.json"), "garbage.json",
                "malformed JSON at line 1, column 1");
  Write("ids.json", R"({"vertices": [{"id": 99999999999}], "edges": []})");
  ExpectRefused("align body " + Path("ids.json"), "ids.json",
                "vertices[0].id 99999999999 is out of the range of int");
}

}  // namespace
}  // namespace poseinit

// Copyright poseinit authors. glTF meshes through the commands that read a
// mesh, as a user runs them: label-mesh on the committed RiggedFigure.glb
// (scored against its joints file through 'poseinit truth'), a .gltf with an
// external buffer, skeleton and render on a .glb, and malformed files (one
// line, exit 1).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_fixture.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;
using testing_cli::Quoted;
using testing_cli::RunResult;
using testing_cli::Slurp;

const fs::path kTestData = POSEINIT_TESTDATA;

// The distance from point p to the segment a-b (JSON arrays of 3).
double SegmentDistance(const nlohmann::json& p, const nlohmann::json& a, const nlohmann::json& b) {
  double ab[3], ap[3], ab2 = 0, t = 0;
  for (int i = 0; i < 3; ++i) {
    ab[i] = b[i].get<double>() - a[i].get<double>();
    ap[i] = p[i].get<double>() - a[i].get<double>();
    ab2 += ab[i] * ab[i];
    t += ab[i] * ap[i];
  }
  t = ab2 > 0 ? std::clamp(t / ab2, 0.0, 1.0) : 0.0;
  double sum = 0;
  for (int i = 0; i < 3; ++i) sum += (ap[i] - t * ab[i]) * (ap[i] - t * ab[i]);
  return std::sqrt(sum);
}

class GltfCliTest : public testing_cli::CliFixture {
 protected:
  // Every extremity of labels.json within 0.1 of the height of the segment
  // from the part's base to its tip in ground_truth.json (written by
  // 'poseinit truth'): the scoring rule of 'poseinit evaluate'.
  void ExpectLabelsMatchTruth(const fs::path& labels_path, const fs::path& truth_path) {
    const nlohmann::json labels = nlohmann::json::parse(Slurp(labels_path));
    const nlohmann::json truth = nlohmann::json::parse(Slurp(truth_path));
    const double height = truth["height"].get<double>();
    for (const char* name : {"head", "left_hand", "right_hand", "left_foot", "right_foot"}) {
      const nlohmann::json& label = labels["labels"][name];
      ASSERT_TRUE(label["found"].get<bool>()) << name;
      const nlohmann::json& part = truth["extremities"][name];
      const double d = SegmentDistance(label["position"], part["base"], part["tip"]);
      EXPECT_LT(d, 0.1 * height) << name << " in " << labels_path;
    }
  }

  std::vector<uint8_t> Bytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
  }
  fs::path WriteBytes(const std::string& name, const std::vector<uint8_t>& bytes) {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
    return path;
  }
};

TEST_F(GltfCliTest, LabelMeshReadsTheGlbSample) {
  const fs::path glb = kTestData / "meshes" / "RiggedFigure.glb";
  ASSERT_TRUE(fs::exists(glb)) << glb;
  const RunResult truth = Run("truth " + Quoted(kTestData / "meshes" / "RiggedFigure_joints.json") +
                              " --out " + Quoted(dir_ / "ground_truth.json"));
  ASSERT_EQ(truth.exit_code, 0) << truth.err;
  const fs::path out = dir_ / "result";
  const RunResult run = Run("label-mesh " + Quoted(glb) + " --out " + Quoted(out));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  ASSERT_TRUE(fs::exists(out / "labels.json"));
  ExpectLabelsMatchTruth(out / "labels.json", dir_ / "ground_truth.json");
}

// The same model as .gltf with its buffer in a .bin beside it (the GLB's
// JSON chunk and BIN chunk taken apart here): the same labels.
TEST_F(GltfCliTest, GltfWithAnExternalBufferLabelsAsTheGlb) {
  const std::vector<uint8_t> glb = Bytes(kTestData / "meshes" / "RiggedFigure.glb");
  ASSERT_GT(glb.size(), 28u);
  const auto le32 = [&](size_t at) {
    return static_cast<uint32_t>(glb[at] | glb[at + 1] << 8 | glb[at + 2] << 16 |
                                 static_cast<uint32_t>(glb[at + 3]) << 24);
  };
  const uint32_t json_length = le32(12);
  const uint32_t bin_length = le32(20 + json_length);
  nlohmann::json doc = nlohmann::json::parse(glb.begin() + 20, glb.begin() + 20 + json_length);
  ASSERT_EQ(doc["buffers"].size(), 1u);
  doc["buffers"][0]["uri"] = "rigged figure.bin";
  doc.erase("images");  // none in this model; no texture needed either way
  Write("rigged.gltf", doc.dump());
  WriteBytes("rigged figure.bin",
             std::vector<uint8_t>(glb.begin() + 28 + json_length,
                                  glb.begin() + 28 + json_length + bin_length));
  const RunResult from_gltf = Run("label-mesh " + Quoted(dir_ / "rigged.gltf") +
                                  " --no-overlays --out " + Quoted(dir_ / "gltf"));
  ASSERT_EQ(from_gltf.exit_code, 0) << from_gltf.err;
  const RunResult from_glb = Run("label-mesh " + Quoted(kTestData / "meshes" / "RiggedFigure.glb") +
                                 " --no-overlays --out " + Quoted(dir_ / "glb"));
  ASSERT_EQ(from_glb.exit_code, 0) << from_glb.err;
  const nlohmann::json a = nlohmann::json::parse(Slurp(dir_ / "gltf" / "labels.json"));
  const nlohmann::json b = nlohmann::json::parse(Slurp(dir_ / "glb" / "labels.json"));
  EXPECT_EQ(a["labels"].dump(), b["labels"].dump());
}

TEST_F(GltfCliTest, SkeletonAndRenderReadGlb) {
  const fs::path glb = kTestData / "meshes" / "RiggedFigure.glb";
  const RunResult skeleton =
      Run("skeleton " + Quoted(glb) + " --out " + Quoted(dir_ / "tree.json"));
  EXPECT_EQ(skeleton.exit_code, 0) << skeleton.err;
  EXPECT_TRUE(fs::exists(dir_ / "tree.json"));
  ASSERT_EQ(Run("rig --cameras 4 --out " + Quoted(dir_ / "rig.yaml")).exit_code, 0);
  const RunResult render = Run("render " + Quoted(glb) + " --cameras " + Quoted(dir_ / "rig.yaml") +
                               " --out " + Quoted(dir_ / "views"));
  EXPECT_EQ(render.exit_code, 0) << render.err;
}

TEST_F(GltfCliTest, MalformedGlbIsOneLineAndExit1) {
  const std::vector<uint8_t> glb = Bytes(kTestData / "meshes" / "RiggedFigure.glb");
  ASSERT_GT(glb.size(), 1000u);
  const fs::path truncated =
      WriteBytes("truncated.glb", std::vector<uint8_t>(glb.begin(), glb.begin() + glb.size() / 2));
  RunResult run = Run("label-mesh " + Quoted(truncated) + " --out " + Quoted(dir_ / "a"));
  EXPECT_EQ(run.exit_code, 1);
  ExpectOneLineError(run, truncated.string(), "truncated");

  std::vector<uint8_t> bad_magic = glb;
  bad_magic[1] = 'X';
  const fs::path magic = WriteBytes("magic.glb", bad_magic);
  run = Run("label-mesh " + Quoted(magic) + " --out " + Quoted(dir_ / "b"));
  EXPECT_EQ(run.exit_code, 1);
  ExpectOneLineError(run, magic.string(), "not a binary glTF");

  const fs::path escape = Write(
      "escape.gltf",
      R"({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 12, "uri": "../../etc/passwd"}]})");
  run = Run("skeleton " + Quoted(escape) + " --out " + Quoted(dir_ / "t.json"));
  EXPECT_EQ(run.exit_code, 1);
  ExpectOneLineError(run, escape.string(), "leaves the glTF's folder");

  const fs::path limited = kTestData / "meshes" / "RiggedFigure.glb";
  run =
      Run("label-mesh " + Quoted(limited) + " --max-mesh-vertices 100 --out " + Quoted(dir_ / "c"));
  EXPECT_EQ(run.exit_code, 1);
  ExpectOneLineError(run, limited.string(), "--max-mesh-vertices");
}

}  // namespace
}  // namespace poseinit

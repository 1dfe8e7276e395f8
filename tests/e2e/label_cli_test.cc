// Copyright poseinit authors. 'poseinit label', 'label-mesh' and 'inspect' as
// a user runs them: generated subjects through both commands, the files they
// write and how they agree, sequence mode with a broken frame, and bad input.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "../lobed_blob.h"
#include "cli_fixture.h"
#include "labels_json.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;

using testing_cli::Distance;
using testing_cli::Quoted;
using testing_cli::RunResult;
using testing_cli::Slurp;

class LabelCliTest : public testing_cli::CliFixture {
 protected:
  // Every extremity of labels.json within 0.1 of the height of the true tip
  // or of the segment from its base joint to its tip (the scoring rule's
  // distance, here simplified to the two ends and the centre), same side.
  void ExpectLabelsMatchTruth(const fs::path& labels_path, const fs::path& truth_path) {
    const nlohmann::json labels = nlohmann::json::parse(Slurp(labels_path));
    const nlohmann::json truth = nlohmann::json::parse(Slurp(truth_path));
    const double height = truth["height"].get<double>();
    for (const char* name : {"head", "left_hand", "right_hand", "left_foot", "right_foot"}) {
      const nlohmann::json& label = labels["labels"][name];
      ASSERT_TRUE(label["found"].get<bool>()) << name;
      const nlohmann::json& part = truth["extremities"][name];
      const double d = std::min({Distance(label["position"], part["tip"]),
                                 Distance(label["position"], part["centre"]),
                                 Distance(label["position"], part["base"])});
      EXPECT_LT(d, 0.1 * height) << name << " in " << labels_path;
    }
  }
};

TEST_F(LabelCliTest, SilhouetteSetGivesConsistentFiles) {
  const fs::path base = MakeViews("walking", "walking");
  const fs::path out = dir_ / "result";
  const RunResult run = Run("label " + Quoted(base / "views") + " --out " + Quoted(out));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("left_hand"), std::string::npos) << run.out;
  ExpectLabelsMatchTruth(out / "labels.json", base / "subject" / "ground_truth.json");

  // The files exist and agree: labels sit on data tree vertices, the
  // certificate maps the same vertices, the PLY has the skeleton's size.
  for (const char* file : {"labels.json", "skeleton.ply", "hull.ply", "overlay_00.png",
                           "overlay_07.png", "contact_sheet.png"}) {
    EXPECT_TRUE(fs::exists(out / file)) << file;
  }
  const nlohmann::json labels = nlohmann::json::parse(Slurp(out / "labels.json"));
  ASSERT_EQ(labels["schema_version"], 1);
  for (const char* key : {"labels", "confidence", "alignment", "data_tree", "subject",
                          "timings_ms"}) {
    EXPECT_TRUE(labels.contains(key)) << key;
  }
  // The label pipeline's hull lies at the voxels' faces (LabelHullOptions).
  EXPECT_EQ(labels["options"]["hull"]["surface_offset"].get<double>(), 0.5);
  EXPECT_EQ(labels["options"]["hull"]["noisy_surface_offset"].get<double>(), 1.0);
  // Clean rendered silhouettes: the surface stays at the faces.
  EXPECT_EQ(labels["source"]["hull_surface_offset"].get<double>(), 0.5);
  EXPECT_LT(labels["source"]["hull_uncovered_fraction"].get<double>(), 0.07);
  const nlohmann::json& tree = labels["data_tree"];
  const nlohmann::json& map = labels["alignment"]["vertex_map"];
  const nlohmann::json& pattern = labels["pattern"];
  for (const auto& [name, label] : labels["labels"].items()) {
    if (!label["found"].get<bool>()) continue;
    const int vertex = label["data_vertex"].get<int>();
    bool on_tree = false;
    for (const nlohmann::json& v : tree["vertices"]) {
      if (v["id"] == vertex) {
        on_tree = true;
        EXPECT_LT(Distance(v["position"], label["position"]), 1e-9) << name;
      }
    }
    EXPECT_TRUE(on_tree) << name;
    int pattern_id = -1;
    for (const nlohmann::json& v : pattern["vertices"]) {
      if (v["label"] == name) pattern_id = v["id"].get<int>();
    }
    const std::string key = std::to_string(pattern_id);
    ASSERT_TRUE(map.contains(key)) << name << " " << map.dump();
    EXPECT_EQ(map[key].get<int>(), vertex) << name;
  }
  const std::string ply = Slurp(out / "skeleton.ply");
  EXPECT_NE(ply.find("element vertex " +
                     std::to_string(labels["source"]["skeleton_vertices"].get<int>())),
            std::string::npos);

  const RunResult inspect = Run("inspect " + Quoted(out / "labels.json"));
  ASSERT_EQ(inspect.exit_code, 0) << inspect.err;
  for (const char* text : {"head", "right_foot", "trees: ", "confidence", "timings"}) {
    EXPECT_NE(inspect.out.find(text), std::string::npos) << inspect.out;
  }
}

TEST_F(LabelCliTest, MeshDirectlyAndViaSilhouettes) {
  const fs::path base = MakeViews("apose", "apose");
  const fs::path mesh = base / "subject" / "subject.ply";
  const fs::path truth = base / "subject" / "ground_truth.json";
  const RunResult direct = Run("label-mesh " + Quoted(mesh) + " --out " + Quoted(dir_ / "m"));
  ASSERT_EQ(direct.exit_code, 0) << direct.err;
  ExpectLabelsMatchTruth(dir_ / "m" / "labels.json", truth);
  EXPECT_TRUE(fs::exists(dir_ / "m" / "overlay_00.png"));
  EXPECT_FALSE(fs::exists(dir_ / "m" / "hull.ply"));
  const RunResult via = Run("label-mesh " + Quoted(mesh) + " --via-silhouettes --out " +
                            Quoted(dir_ / "v"));
  ASSERT_EQ(via.exit_code, 0) << via.err;
  ExpectLabelsMatchTruth(dir_ / "v" / "labels.json", truth);
  EXPECT_TRUE(fs::exists(dir_ / "v" / "hull.ply"));
}

TEST_F(LabelCliTest, SequenceLabelsEveryFrameAndReportsTheBrokenOne) {
  const fs::path sequence = dir_ / "sequence";
  fs::create_directories(sequence);
  const fs::path a = MakeViews("standing", "a");
  const fs::path b = MakeViews("tpose", "b");
  fs::rename(a / "views", sequence / "frame_000");
  fs::rename(b / "views", sequence / "frame_002");
  fs::create_directories(sequence / "frame_001");  // no cameras
  fs::create_directories(sequence / "other");      // does not match
  const RunResult run = Run("label " + Quoted(sequence) + " --frames 'frame_*' --out " +
                            Quoted(dir_ / "results") + " --no-overlays");
  EXPECT_EQ(run.exit_code, 1) << run.out << run.err;
  EXPECT_NE(run.out.find("3 frames: 2 labelled, 1 failed"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("frame_001"), std::string::npos) << run.out;
  EXPECT_TRUE(fs::exists(dir_ / "results" / "frame_000" / "labels.json"));
  EXPECT_TRUE(fs::exists(dir_ / "results" / "frame_002" / "labels.json"));
  EXPECT_FALSE(fs::exists(dir_ / "results" / "other"));
  const nlohmann::json summary = nlohmann::json::parse(Slurp(dir_ / "results" / "summary.json"));
  EXPECT_EQ(summary["labelled"], 2);
  EXPECT_EQ(summary["failed"], 1);
  ExpectLabelsMatchTruth(dir_ / "results" / "frame_000" / "labels.json",
                         a / "subject" / "ground_truth.json");
}

TEST_F(LabelCliTest, FolderWithoutCamerasIsOneLine) {
  fs::create_directories(dir_ / "empty");
  ExpectOneLineError(Run("label " + Quoted(dir_ / "empty") + " --out " + Quoted(dir_ / "r")),
                     "empty", "camera");
}

TEST_F(LabelCliTest, HullOffsetIsRecordedAndCheckedForRange) {
  const fs::path base = MakeViews("tpose", "offset");
  const RunResult run = Run("label " + Quoted(base / "views") + " --hull-offset 1 --no-overlays --out " +
                            Quoted(dir_ / "offset_1"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json labels = nlohmann::json::parse(Slurp(dir_ / "offset_1" / "labels.json"));
  EXPECT_EQ(labels["options"]["hull"]["surface_offset"].get<double>(), 1.0);
  // Not thinner where the silhouettes disagree: no check, no fraction.
  EXPECT_EQ(labels["source"]["hull_surface_offset"].get<double>(), 1.0);
  EXPECT_FALSE(labels["source"].contains("hull_uncovered_fraction"));
  ExpectLabelsMatchTruth(dir_ / "offset_1" / "labels.json",
                         base / "subject" / "ground_truth.json");
  ExpectOneLineError(Run("label " + Quoted(base / "views") + " --hull-offset 5 --out " +
                         Quoted(dir_ / "offset_5")),
                     "--hull-offset", "not in range");
}

TEST_F(LabelCliTest, ABlobStandsOnItsGroundContacts) {
  // The lobed blob's five overlapping boxes (testing_blob; see
  // LabelTest.ABlobWhoseLegsAreLobesStandsOnItsFeet), one OBJ that --repair
  // makes one closed surface.
  std::string obj;
  int base = 1;
  for (const auto& b : testing_blob::kLobedBlobBoxes) {
    for (int i = 0; i < 8; ++i) {
      obj += "v " + std::to_string(b[(i & 1) ? 3 : 0]) + " " + std::to_string(b[(i & 2) ? 4 : 1]) +
             " " + std::to_string(b[(i & 4) ? 5 : 2]) + "\n";
    }
    for (const auto& q : {std::array<int, 4>{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                          {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}}) {
      obj += "f " + std::to_string(base + q[0]) + " " + std::to_string(base + q[1]) + " " +
             std::to_string(base + q[2]) + "\nf " + std::to_string(base + q[0]) + " " +
             std::to_string(base + q[2]) + " " + std::to_string(base + q[3]) + "\n";
    }
    base += 8;
  }
  const fs::path mesh = Write("blob.obj", obj);
  const RunResult run = Run("label-mesh " + Quoted(mesh) + " --repair --facing 0,0,1 " +
                            "--no-overlays --out " + Quoted(dir_ / "blob"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("feet at the shape's ground contacts"), std::string::npos) << run.out;
  const nlohmann::json labels = nlohmann::json::parse(Slurp(dir_ / "blob" / "labels.json"));
  int contacts = 0;
  for (const auto& leaf : labels["candidates"]["added_leaves"]) {
    contacts += leaf["at"] == "ground contact";
  }
  EXPECT_EQ(contacts, 2);
  EXPECT_GT(labels["labels"]["left_foot"]["position"][0].get<double>(), 0.12);
  EXPECT_LT(labels["labels"]["right_foot"]["position"][0].get<double>(), -0.12);
  const RunResult inspect = Run("inspect " + Quoted(dir_ / "blob" / "labels.json"));
  EXPECT_NE(inspect.out.find("2 at its ground contacts (the feet)"), std::string::npos)
      << inspect.out;
}

TEST_F(LabelCliTest, MeshThatDoesNotParseIsOneLine) {
  const fs::path bad = Write("bad.off", "OFF\n3 1 0\n0 0 0\n1 0\n");
  ExpectOneLineError(Run("label-mesh " + Quoted(bad) + " --out " + Quoted(dir_ / "r")),
                     "bad.off", "");
}

TEST_F(LabelCliTest, OpenMeshIsRefusedWithNoRepair) {
  // A tetrahedron without one face: open.
  const fs::path open = Write("open.off", "OFF\n4 3 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
                                          "3 0 2 1\n3 0 1 3\n3 1 2 3\n");
  ExpectOneLineError(
      Run("label-mesh " + Quoted(open) + " --no-repair --out " + Quoted(dir_ / "r")),
      "open.off", "open");
  // Repaired by default (its hole filled), with one warning line saying so
  // and labels.json recording it.
  const RunResult run = Run("label-mesh " + Quoted(open) + " --no-overlays --out " +
                            Quoted(dir_ / "r2"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.err.find("warning: " + open.string() + ": the mesh is open"), std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("mesh repaired: filled 1 hole"), std::string::npos) << run.err;
  const nlohmann::json labels = nlohmann::json::parse(Slurp(dir_ / "r2" / "labels.json"));
  const nlohmann::json& prep = labels["source"]["mesh_preparation"];
  EXPECT_TRUE(prep["repaired"].get<bool>());
  EXPECT_EQ(prep["repair"]["lost_area_fraction"].get<double>(), 0.0);
  EXPECT_EQ(prep["output_genus"].get<int>(), 0);
  EXPECT_EQ(prep["output_parts"].get<int>(), 1);
}

TEST_F(LabelCliTest, InspectOfSomethingElseIsOneLine) {
  const fs::path other = Write("tree.json", "{\"schema_version\": 1, \"vertices\": []}");
  ExpectOneLineError(Run("inspect " + Quoted(other)), "tree.json", "labels.json");
  ExpectOneLineError(Run("inspect " + Quoted(dir_ / "missing.json")), "missing.json", "");
}

}  // namespace
}  // namespace poseinit

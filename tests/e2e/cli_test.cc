// Copyright poseinit authors. The poseinit command as a user runs it: exit
// codes, one-line errors naming the file, outputs that parse and check.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_fixture.h"
#include "poseinit/core/alignment.h"
#include "poseinit/core/alignment_check.h"
#include "poseinit/core/body_model.h"
#include "poseinit/core/json_io.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;

using testing_cli::RunResult;

class CliTest : public testing_cli::CliFixture {};

const char* kGoodData = R"({"schema_version": 1, "root": 10,
  "vertices": [{"id": 10}, {"id": 11}, {"id": 12}, {"id": 13}],
  "edges": [{"u": 10, "v": 11, "weight": 0.5}, {"u": 11, "v": 12, "weight": 0.4},
            {"u": 11, "v": 13, "weight": 0.3}]})";

TEST_F(CliTest, HelpListsCommands) {
  const RunResult result = Run("help");
  EXPECT_EQ(result.exit_code, 0);
  for (const char* command : {"align", "body", "bench"}) {
    EXPECT_NE(result.out.find(command), std::string::npos) << command;
  }
  EXPECT_EQ(Run("align --help").exit_code, 0);
  EXPECT_NE(Run("align --help").out.find("--mode"), std::string::npos);
  EXPECT_NE(Run("no-such-command").exit_code, 0);
}

TEST_F(CliTest, BodyWritesTheModel) {
  const RunResult result = Run("body --height 2");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const WeightedTree tree = ParseTreeJson(result.out, "stdout");
  EXPECT_EQ(tree.NumVertices(), 7);
  EXPECT_EQ(tree.Root(), kTorso);
  EXPECT_NEAR(tree.TotalWeight(), BodyModel(2.0).TotalWeight(), 1e-9);
  ExpectOneLineError(Run("body --height -1"), "height", "positive");
}

TEST_F(CliTest, AlignBodyIntoBundledJointTreeChecks) {
  const std::string data = std::string(POSEINIT_TESTDATA) +
                           "/cesium_man_t0.50_joint_tree.json";
  for (const char* mode : {"rooted", "rooted-unrooted", "unrooted-rooted", "unrooted"}) {
    const RunResult result =
        Run(std::string("align body '") + data + "' --height 1.5 --mode " + mode);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const Alignment alignment = ParseAlignmentJson(result.out, "stdout");
    std::string why;
    EXPECT_TRUE(CheckAlignment(BodyModel(1.5), ReadTreeJson(data), alignment, &why))
        << why;
    EXPECT_EQ(ToString(alignment.mode), mode);
  }
}

TEST_F(CliTest, AlignFromFilesAndSquaredCost) {
  const fs::path pattern = Write("pattern.json", kGoodData);
  const fs::path data = Write("data.json", kGoodData);
  const RunResult result = Run("align '" + pattern.string() + "' '" +
                               data.string() + "' --mode rooted --cost squared");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(ParseAlignmentJson(result.out, "stdout").distance, 0.0);
}

TEST_F(CliTest, BadInputGivesOneClearLine) {
  const fs::path good = Write("good.json", kGoodData);
  struct Case {
    const char* name;
    const char* text;
    const char* problem;
  };
  const Case cases[] = {
      {"malformed.json", "{\"vertices\": [", "malformed JSON at line 1"},
      {"cycle.json",
       R"({"vertices": [{"id": 1}, {"id": 2}, {"id": 3}],
           "edges": [{"u": 1, "v": 2, "weight": 1}, {"u": 2, "v": 3, "weight": 1},
                     {"u": 3, "v": 1, "weight": 1}]})",
       "cycle"},
      {"negative.json",
       R"({"vertices": [{"id": 1}, {"id": 2}], "edges": [{"u": 1, "v": 2, "weight": -1}]})",
       "negative"},
      {"unknown_root.json",
       R"({"root": 7, "vertices": [{"id": 1}, {"id": 2}], "edges": [{"u": 1, "v": 2, "weight": 1}]})",
       "root"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path bad = Write(c.name, c.text);
    ExpectOneLineError(Run("align body '" + bad.string() + "'"), c.name, c.problem);
    ExpectOneLineError(Run("align '" + bad.string() + "' '" + good.string() + "'"),
                       c.name, c.problem);
  }
  const fs::path rootless = Write(
      "rootless.json",
      R"({"vertices": [{"id": 1}, {"id": 2}], "edges": [{"u": 1, "v": 2, "weight": 1}]})");
  ExpectOneLineError(Run("align body '" + rootless.string() + "' --mode rooted"),
                     "rootless.json", "root");
  ExpectOneLineError(Run("align '" + rootless.string() + "' '" + good.string() +
                         "' --mode rooted-unrooted"),
                     "rootless.json", "root");
  ExpectOneLineError(Run("align body '" + (dir_ / "missing.json").string() + "'"),
                     "missing.json", "open");
  ExpectOneLineError(Run("align body '" + good.string() + "' --mode sideways"),
                     "--mode", "sideways");
  ExpectOneLineError(Run("align body '" + good.string() + "' --cost cubic"),
                     "--cost", "cubic");
  // CLI11's own errors, one line too: a value out of range, an unknown
  // option, a missing required one, and the same in a benchmark.
  ExpectOneLineError(Run("hull '" + dir_.string() + "' --offset 9 --out x.ply"), "--offset",
                     "not in range");
  ExpectOneLineError(Run("align body '" + good.string() + "' --frobnicate"), "--frobnicate", "");
  ExpectOneLineError(Run("evaluate --subjects 2"), "--out", "required");
  ExpectOneLineError(Run("bench align --frobnicate"), "--frobnicate", "");
}

}  // namespace
}  // namespace poseinit

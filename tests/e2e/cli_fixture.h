// Copyright poseinit authors. A GoogleTest fixture that runs the poseinit
// executable (POSEINIT_EXE) as a user would, in a scratch folder per test.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace poseinit {
namespace testing_cli {

/// What a run printed and how it ended.
struct RunResult {
  int exit_code = -1;  ///< -1 when the process did not exit normally (crash)
  std::string out;
  std::string err;
};

/// The whole file as a string ("" when it cannot be read).
inline std::string Slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

/// A path in single quotes, for a shell command line.
inline std::string Quoted(const std::filesystem::path& path) { return "'" + path.string() + "'"; }

/// Base fixture: dir_ is a fresh folder per test, removed afterwards.
class CliFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("poseinit_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  /// Writes `text` to dir_/name and returns the path.
  std::filesystem::path Write(const std::string& name, const std::string& text) {
    const std::filesystem::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  /// Runs "poseinit ARGS" with no standard input.
  RunResult Run(const std::string& args) {
    const std::filesystem::path out = dir_ / "stdout.txt";
    const std::filesystem::path err = dir_ / "stderr.txt";
    const std::string command = std::string("'") + POSEINIT_EXE + "' " + args +
                                " >'" + out.string() + "' 2>'" + err.string() +
                                "' </dev/null";
    const int status = std::system(command.c_str());
    RunResult result;
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    result.out = Slurp(out);
    result.err = Slurp(err);
    return result;
  }

  /// synth POSE into dir_/NAME/subject, rendered by an 8-camera ring
  /// (dir_/NAME/rig.yaml) into dir_/NAME/views; returns dir_/NAME.
  std::filesystem::path MakeViews(const std::string& pose, const std::string& name) {
    const std::filesystem::path base = dir_ / name;
    EXPECT_EQ(Run("synth --pose " + pose + " --out " + Quoted(base / "subject")).exit_code, 0);
    EXPECT_EQ(Run("rig --cameras 8 --out " + Quoted(base / "rig.yaml")).exit_code, 0);
    const RunResult render = Run("render " + Quoted(base / "subject" / "subject.ply") +
                                 " --cameras " + Quoted(base / "rig.yaml") + " --out " +
                                 Quoted(base / "views"));
    EXPECT_EQ(render.exit_code, 0) << render.err;
    return base;
  }

  /// A failed run: non-zero exit (not a crash), exactly one line on stderr
  /// containing `needle` (the file name, say) and `problem`, nothing on
  /// stdout.
  void ExpectOneLineError(const RunResult& result, const std::string& needle,
                          const std::string& problem) {
    EXPECT_NE(result.exit_code, 0);
    EXPECT_NE(result.exit_code, -1) << "crashed";
    EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1)
        << result.err;
    EXPECT_NE(result.err.find(needle), std::string::npos) << result.err;
    EXPECT_NE(result.err.find(problem), std::string::npos) << result.err;
    EXPECT_TRUE(result.out.empty()) << result.out;
  }

  std::filesystem::path dir_;
};

}  // namespace testing_cli
}  // namespace poseinit

// Copyright poseinit authors. What poseinit writes, when writing goes wrong:
// a full disk or a closed stdout is one error line and exit 1; a label
// result folder is the old result or the new one whenever the run is
// killed (SIGKILL at many points); a second run into a folder being written
// is refused; a sequence survives a frame that crashes, aborts or runs out
// of memory, and a killed sequence keeps its finished frames.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "cli_fixture.h"

extern char** environ;

namespace poseinit {
namespace {

namespace fs = std::filesystem;

using testing_cli::Quoted;
using testing_cli::RunResult;
using testing_cli::Slurp;

// 64-bit FNV-1a of a file, as 16 hex digits: the test's own, to check the
// hashes labels.json records.
std::string Fnv1a64(const fs::path& path) {
  const std::string bytes = Slurp(path);
  uint64_t hash = 14695981039346656037ull;
  for (const unsigned char c : bytes) hash = (hash ^ c) * 1099511628211ull;
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(hash));
  return hex;
}

// The names labels.json's result may hold (the files `label` writes).
bool IsResultFile(const std::string& name) {
  return name == "labels.json" || name == "skeleton.ply" || name == "hull.ply" ||
         name == "contact_sheet.png" ||
         (name.rfind("overlay_", 0) == 0 && name.size() > 12 &&
          name.compare(name.size() - 4, 4, ".png") == 0);
}

// How a result folder looks after a run ended (or was killed).
enum class FolderState { kConsistent, kNoResult, kMixed };

// kConsistent: labels.json lists every result file in the folder, each with
// the bytes and hash it records; kNoResult: no labels.json; kMixed
// otherwise (`why` says what).
FolderState Inspect(const fs::path& dir, std::string* why, int* resolution = nullptr) {
  std::set<std::string> present;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (IsResultFile(name)) present.insert(name);
  }
  if (!present.count("labels.json")) {
    *why = "no labels.json";
    return FolderState::kNoResult;
  }
  nlohmann::json labels;
  try {
    labels = nlohmann::json::parse(Slurp(dir / "labels.json"));
  } catch (const std::exception& error) {
    *why = std::string("labels.json unreadable: ") + error.what();
    return FolderState::kMixed;
  }
  if (resolution != nullptr) *resolution = labels["options"]["hull"]["resolution"].get<int>();
  std::set<std::string> listed = {"labels.json"};
  for (const nlohmann::json& output : labels["outputs"]) {
    const std::string name = output["file"].get<std::string>();
    listed.insert(name);
    if (!present.count(name)) {
      *why = name + " missing";
      return FolderState::kMixed;
    }
    if (fs::file_size(dir / name) != output["bytes"].get<uint64_t>() ||
        Fnv1a64(dir / name) != output["fnv1a64"].get<std::string>()) {
      *why = name + " is not the file labels.json describes";
      return FolderState::kMixed;
    }
  }
  if (listed != present) {
    *why = "a result file labels.json does not list";
    return FolderState::kMixed;
  }
  return FolderState::kConsistent;
}

// Starts "poseinit ARGS..." with no stdin, stdout and stderr to /dev/null.
pid_t Start(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  std::string exe = POSEINIT_EXE;
  argv.push_back(exe.data());
  std::vector<std::string> copy = args;
  for (std::string& arg : copy) argv.push_back(arg.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  EXPECT_EQ(posix_spawn(&pid, POSEINIT_EXE, &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  if (pid <= 0) std::abort();  // never kill(-1, ...) below
  return pid;
}

int Wait(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

class OutputsCliTest : public testing_cli::CliFixture {
 protected:
  // Runs "poseinit ARGS" through sh with its stdout to /dev/full.
  RunResult RunToFullStdout(const std::string& args) {
    const fs::path err = dir_ / "stderr.txt";
    const std::string command = std::string("'") + POSEINIT_EXE + "' " + args +
                                " >/dev/full 2>'" + err.string() + "' </dev/null";
    const int status = std::system(command.c_str());
    RunResult result;
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    result.err = Slurp(err);
    return result;
  }
};

TEST_F(OutputsCliTest, FullDiskIsOneErrorLineNamingThePath) {
  const fs::path views = MakeViews("standing", "a") / "views";
  const fs::path out = dir_ / "out";
  fs::create_directories(out);
  fs::create_symlink("/dev/full", out / "hull.ply");
  ExpectOneLineError(Run("hull " + Quoted(views) + " --out " + Quoted(out / "hull.ply")),
                     "hull.ply: cannot write", "No space left on device");

  fs::create_directories(out / "synth");
  fs::create_symlink("/dev/full", out / "synth" / "subject.ply");
  ExpectOneLineError(Run("synth --pose standing --out " + Quoted(out / "synth")),
                     "subject.ply: cannot write", "No space left on device");

  fs::create_directories(out / "render");
  fs::create_symlink("/dev/full", out / "render" / "cam00.png");
  ExpectOneLineError(Run("render " + Quoted(dir_ / "a" / "subject" / "subject.ply") +
                         " --cameras " + Quoted(dir_ / "a" / "rig.yaml") + " --out " +
                         Quoted(out / "render")),
                     "cam00.png: cannot write", "No space left on device");

  fs::create_symlink("/dev/full", out / "rig.yaml");
  ExpectOneLineError(Run("rig --cameras 4 --out " + Quoted(out / "rig.yaml")),
                     "rig.yaml: cannot write", "No space left on device");

  // stdout on a full disk: align's certificate, skeleton --out -, inspect.
  ASSERT_EQ(Run("body --out " + Quoted(dir_ / "body.json")).exit_code, 0);
  for (const std::string& args : std::vector<std::string>{
           "align body " + Quoted(dir_ / "body.json"),
        "skeleton " + Quoted(dir_ / "a" / "subject" / "subject.ply") + " --out -",
        "body --out -"}) {
    const RunResult run = RunToFullStdout(args);
    EXPECT_EQ(run.exit_code, 1) << args;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
    EXPECT_NE(run.err.find("stdout: cannot write: No space left on device"), std::string::npos)
        << args << ": " << run.err;
  }
}

TEST_F(OutputsCliTest, LabelOnAFullDiskFailsAndKeepsTheOldResult) {
  const fs::path views = MakeViews("standing", "a") / "views";
  const fs::path out = dir_ / "r";
  ASSERT_EQ(Run("label " + Quoted(views) + " --out " + Quoted(out)).exit_code, 0);
  std::string why;
  ASSERT_EQ(Inspect(out, &why), FolderState::kConsistent) << why;
  const std::string old_labels = Slurp(out / "labels.json");
  // A file size limit of 64 KiB with SIGXFSZ ignored: writes past it fail
  // (EFBIG) as on a full disk; the overlays and hull are larger.
  const fs::path err = dir_ / "err.txt";
  const std::string command = std::string("trap '' XFSZ; ulimit -f 64; '") + POSEINIT_EXE +
                              "' label " + Quoted(views) + " --resolution 100 --out " +
                              Quoted(out) + " >/dev/null 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::string message = Slurp(err);
  EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << message;
  EXPECT_NE(message.find("cannot write: File too large"), std::string::npos) << message;
  EXPECT_NE(message.find(out.string() + "/"), std::string::npos) << message;
  EXPECT_EQ(message.find(".tmp-"), std::string::npos) << "names the temporary: " << message;
  EXPECT_EQ(Slurp(out / "labels.json"), old_labels);
  EXPECT_EQ(Inspect(out, &why), FolderState::kConsistent) << why;
  for (const fs::directory_entry& entry : fs::directory_iterator(out)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos)
        << entry.path() << " left behind";
  }
}

TEST_F(OutputsCliTest, SecondRunIntoAFolderBeingWrittenIsRefused) {
  const fs::path views = MakeViews("standing", "a") / "views";
  const fs::path out = dir_ / "r";
  fs::create_directories(out);
  // This test holds the folder's lock as a running poseinit would.
  const int fd = ::open((out / ".poseinit.lock").c_str(), O_RDWR | O_CREAT, 0666);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  ASSERT_EQ(::write(fd, "4242\n", 5), 5);
  ExpectOneLineError(Run("label " + Quoted(views) + " --out " + Quoted(out) + " --no-overlays"),
                     out.string() + ": another poseinit is writing here", "(pid 4242)");
  EXPECT_FALSE(fs::exists(out / "labels.json"));
  ::close(fd);  // as the holder dying: the lock goes with it
  const RunResult run =
      Run("label " + Quoted(views) + " --out " + Quoted(out) + " --no-overlays");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(fs::exists(out / "labels.json"));
  EXPECT_FALSE(fs::exists(out / ".poseinit.lock")) << "the lock file is removed at the end";

  // Two real runs at once: the later one is refused while the first runs.
  const pid_t first = Start({"label", views.string(), "--out", (dir_ / "two").string()});
  bool refused = false;
  for (int i = 0; i < 200 && !refused; ++i) {
    if (fs::exists(dir_ / "two" / ".poseinit.lock")) {
      const RunResult second = Run("label " + Quoted(views) + " --out " + Quoted(dir_ / "two"));
      refused = second.exit_code == 1 &&
                second.err.find("another poseinit is writing here (pid " +
                                std::to_string(first) + ")") != std::string::npos;
      if (second.exit_code == 0) break;  // the first had finished: nothing to learn
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const int status = Wait(first);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_TRUE(refused);
}

TEST_F(OutputsCliTest, KilledLabelLeavesTheOldResultOrTheNewNeverAMix) {
  const fs::path views = MakeViews("tpose", "a") / "views";
  const fs::path out = dir_ / "r";
  // Two results that differ in every file: resolution 64 with overlays and
  // resolution 48 without (whose commit also removes the overlays).
  const std::vector<std::vector<std::string>> runs = {
      {"label", views.string(), "--out", out.string(), "--resolution", "64"},
      {"label", views.string(), "--out", out.string(), "--resolution", "48", "--no-overlays"}};
  // How long the longer run takes, to spread the kills over it.
  int run_ms = 0;
  std::string why;
  for (const std::vector<std::string>& run : runs) {
    const auto start = std::chrono::steady_clock::now();
    ASSERT_EQ(Wait(Start(run)), 0);
    ASSERT_EQ(Inspect(out, &why), FolderState::kConsistent) << why;
    run_ms = std::max(run_ms, static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                                   std::chrono::steady_clock::now() - start)
                                                   .count()));
  }
  const int kKills = 30;
  int consistent = 0, no_result = 0, killed = 0;
  std::set<int> seen;  // resolutions of the results found
  for (int i = 0; i < kKills; ++i) {
    const pid_t pid = Start(runs[i % 2]);
    std::this_thread::sleep_for(std::chrono::milliseconds(i * (run_ms + 300) / kKills));
    ::kill(pid, SIGKILL);
    const int status = Wait(pid);
    killed += WIFSIGNALED(status);
    int resolution = 0;
    const FolderState state = Inspect(out, &why, &resolution);
    ASSERT_NE(state, FolderState::kMixed) << "kill " << i << " after "
                                          << i * (run_ms + 300) / kKills << " ms: " << why;
    if (state == FolderState::kConsistent) {
      ++consistent;
      seen.insert(resolution);
    } else {
      ++no_result;
    }
  }
  // Killed within the commit (a few renames): no labels.json, until the
  // next run commits (so one such kill may count for the next kills too).
  EXPECT_LE(no_result, kKills / 3);
  EXPECT_GE(killed, kKills / 3);
  EXPECT_FALSE(seen.empty());
  // The next run clears what the killed ones left.
  ASSERT_EQ(Wait(Start(runs[0])), 0);
  EXPECT_EQ(Inspect(out, &why), FolderState::kConsistent) << why;
  for (const fs::directory_entry& entry : fs::directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(IsResultFile(name)) << name << " left behind";
  }
  std::cout << consistent << " consistent, " << no_result << " without labels.json, "
            << killed << " of " << kKills << " killed\n";
}

class SequenceCliTest : public OutputsCliTest {
 protected:
  // Four frames (one rendered subject, copied) in dir_/seq.
  fs::path MakeSequence() {
    const fs::path views = MakeViews("standing", "a") / "views";
    const fs::path sequence = dir_ / "seq";
    for (const char* frame : {"frame_0001", "frame_0002", "frame_0003", "frame_0004"}) {
      fs::create_directories(sequence);
      fs::copy(views, sequence / frame, fs::copy_options::recursive);
    }
    return sequence;
  }

  RunResult RunCrashing(const std::string& crash, const std::string& args) {
    ::setenv("POSEINIT_TEST_CRASH_FRAME", crash.c_str(), 1);
    const RunResult run = Run(args);
    ::unsetenv("POSEINIT_TEST_CRASH_FRAME");
    return run;
  }
};

TEST_F(SequenceCliTest, AFrameThatCrashesIsThatFramesFailure) {
  const fs::path sequence = MakeSequence();
  const fs::path out = dir_ / "r";
  const std::string args = "label " + Quoted(sequence) + " --frames 'frame_*' --out " +
                           Quoted(out) + " --no-overlays --threads 2";
  const RunResult run = RunCrashing("frame_0002", args);
  EXPECT_EQ(run.exit_code, 1) << run.out << run.err;
  EXPECT_NE(run.out.find("4 frames: 3 labelled, 1 failed (1 crashed)"), std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("frame_0002: crashed (signal 11"), std::string::npos) << run.out;
  const std::string summary_text = Slurp(out / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(summary_text);
  EXPECT_EQ(summary["frames"], 4);
  EXPECT_EQ(summary["labelled"], 3);
  EXPECT_EQ(summary["failed"], 1);
  EXPECT_EQ(summary["crashed"], 1);
  ASSERT_EQ(summary["results"].size(), 4u);
  const std::vector<std::string> expected = {"ok", "crashed", "ok", "ok"};
  for (int i = 0; i < 4; ++i) {
    const nlohmann::json& frame = summary["results"][i];
    EXPECT_EQ(frame["frame"], "frame_000" + std::to_string(i + 1));
    EXPECT_EQ(frame["status"], expected[i]) << frame;
    std::string why;
    if (expected[i] == "ok") {
      EXPECT_EQ(Inspect(out / frame["frame"].get<std::string>(), &why), FolderState::kConsistent)
          << why;
    }
  }
  EXPECT_EQ(summary["results"][1]["signal"], 11);
  EXPECT_FALSE(fs::exists(out / "frame_0002")) << "the crashed frame's new folder is removed";
  EXPECT_EQ(summary_text.find("wall_s"), std::string::npos) << "no timings in summary.json";

  // The same input, the same summary.json.
  EXPECT_EQ(RunCrashing("frame_0002", args).exit_code, 1);
  EXPECT_EQ(Slurp(out / "summary.json"), summary_text);

  // An abort, and running out of memory under --frame-memory-limit.
  const RunResult aborted = RunCrashing("frame_0003:abort", args);
  EXPECT_NE(aborted.out.find("frame_0003: crashed (signal 6"), std::string::npos) << aborted.out;
  const RunResult oom = RunCrashing("frame_0004:oom", args + " --frame-memory-limit 1500");
  EXPECT_NE(oom.out.find("frame_0004: out of memory (more than --frame-memory-limit 1500 MiB)"),
            std::string::npos)
      << oom.out;
  const nlohmann::json oom_summary = nlohmann::json::parse(Slurp(out / "summary.json"));
  EXPECT_EQ(oom_summary["results"][3]["status"], "failed");
  EXPECT_EQ(oom_summary["labelled"], 3);
  // The frames the earlier run labelled keep their results.
  std::string why;
  EXPECT_EQ(Inspect(out / "frame_0004", &why), FolderState::kConsistent) << why;
}

TEST_F(SequenceCliTest, KilledSequenceKeepsItsFinishedFrames) {
  const fs::path sequence = MakeSequence();
  const fs::path out = dir_ / "r";
  const pid_t pid = Start({"label", sequence.string(), "--frames", "frame_*", "--out",
                           out.string(), "--threads", "1"});
  bool first_done = false;
  for (int i = 0; i < 6000 && !first_done; ++i) {
    first_done = fs::exists(out / "frame_0001" / "labels.json");
    if (!first_done) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, SIGKILL);
  Wait(pid);
  ASSERT_TRUE(first_done);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // a worker would go on
  std::string why;
  EXPECT_EQ(Inspect(out / "frame_0001", &why), FolderState::kConsistent) << why;
  // The workers die with the sequence: no frame is finished after the kill.
  int finished = 0;
  for (const char* frame : {"frame_0001", "frame_0002", "frame_0003", "frame_0004"}) {
    if (!fs::exists(out / frame)) continue;
    const FolderState state = Inspect(out / frame, &why);
    EXPECT_NE(state, FolderState::kMixed) << frame << ": " << why;
    finished += state == FolderState::kConsistent;
  }
  EXPECT_LE(finished, 2);
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  int later = 0;
  for (const char* frame : {"frame_0001", "frame_0002", "frame_0003", "frame_0004"}) {
    later += fs::exists(out / frame / "labels.json");
  }
  EXPECT_EQ(later, finished) << "a worker went on after the sequence was killed";
}

TEST_F(OutputsCliTest, InspectNamesTheKeyOfAWrongType) {
  const fs::path views = MakeViews("standing", "a") / "views";
  ASSERT_EQ(Run("label " + Quoted(views) + " --no-overlays --out " + Quoted(dir_ / "r")).exit_code,
            0);
  nlohmann::json labels = nlohmann::json::parse(Slurp(dir_ / "r" / "labels.json"));
  labels["subject"]["height"] = "tall";
  const fs::path bad = Write("bad_height.json", labels.dump());
  ExpectOneLineError(Run("inspect " + Quoted(bad)), "bad_height.json",
                     "subject.height: not a number (a string)");
  labels = nlohmann::json::parse(Slurp(dir_ / "r" / "labels.json"));
  labels["labels"]["head"]["data_vertex"] = nlohmann::json::array();
  const fs::path bad_vertex = Write("bad_vertex.json", labels.dump());
  ExpectOneLineError(Run("inspect " + Quoted(bad_vertex)), "bad_vertex.json",
                     "labels.head.data_vertex: not an integer (an array)");
  labels = nlohmann::json::parse(Slurp(dir_ / "r" / "labels.json"));
  labels["confidence"]["sides"] = 3;
  const fs::path bad_sides = Write("bad_sides.json", labels.dump());
  ExpectOneLineError(Run("inspect " + Quoted(bad_sides)), "bad_sides.json",
                     "confidence.sides: not an object (a number)");
  const RunResult deep = Run("inspect " + Quoted(Write("deep.json", std::string(100000, '['))));
  ExpectOneLineError(deep, "deep.json", "nested deeper than");
}

}  // namespace
}  // namespace poseinit

// Copyright poseinit authors. poseinit label, label-mesh and inspect.
#include <CLI/CLI.hpp>
#include <fcntl.h>
#include <fnmatch.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <cstring>
#include <new>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "app_util.h"
#include "commands.h"
#include "poseinit/core/file_write.h"
#include "poseinit/core/json_io.h"
#include "poseinit/pipeline/label.h"
#include "poseinit/pipeline/labels_io.h"
#include "poseinit/visualhull/mesh_io.h"
#include "poseinit/visualhull/render.h"
#include "poseinit/visualhull/silhouette_set.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;

// The command-line options shared by label and label-mesh.
struct CommonOptions {
  std::string body = "body";
  double height = 0.0;
  std::string up;
  std::string facing;
  std::string mode = "rooted-unrooted";
  std::string cost = "abs";
  bool no_cleanup = false;
  bool no_up_prior = false;
  bool no_overlays = false;
  int threads = 0;
  LabelOptions label;
};

void AddCommonOptions(CLI::App* app, CommonOptions* o) {
  app->add_option("--body", o->body,
                  "the pattern: 'body' (the 7-vertex body model at the subject's "
                  "height) or a tree JSON whose vertex labels name the parts")
      ->capture_default_str();
  app->add_option("--height", o->height,
                  "subject height, in the input's units (default: the shape's extent "
                  "along up)")
      ->check(CLI::PositiveNumber);
  app->add_option("--up", o->up, "the up direction x,y,z (default: the camera file's, else estimated: the best fit of the body model over the coordinate and principal axes, both ways)");
  app->add_option("--facing", o->facing,
                  "where the subject faces, x,y,z (default: estimated from the feet)");
  app->add_option("--mode", o->mode,
                  "alignment mode: rooted, rooted-unrooted, unrooted-rooted, unrooted")
      ->capture_default_str();
  app->add_option("--cost", o->cost, "edge cost: abs or squared")->capture_default_str();
  app->add_option("--resolution", o->label.hull.resolution,
                  "voxels along the longest side of the hull's working volume")
      ->capture_default_str();
  AddLabelHullOptions(app, &o->label.hull);
  app->add_option("--hull-max-vertices", o->label.hull.max_vertices,
                  "most vertices of the hull mesh given to the skeleton")
      ->capture_default_str();
  app->add_option("--max-voxels", o->label.hull.max_voxels,
                  "most voxels of the hull's grid; a larger one is refused")
      ->capture_default_str()
      ->check(CLI::Range(int64_t{1000}, int64_t{2147483647}));
  app->add_flag("--no-cleanup", o->no_cleanup,
                "keep every skeleton spur and junction (no pruning, no merging)");
  app->add_flag("--no-up-prior", o->no_up_prior,
                "let the alignment put the head low and the feet high (by default the "
                "head is only placed in the upper half of the shape, the feet in the lower)");
  app->add_flag("--no-overlays", o->no_overlays, "do not draw overlay_NN.png and the contact sheet");
  app->add_option("--threads", o->threads, "threads (0: one per core)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
}

// Turns the command-line strings into LabelOptions.
LabelOptions Finish(CommonOptions* o) {
  LabelOptions& options = o->label;
  if (!ParseAlignmentMode(o->mode, &options.mode)) {
    throw std::invalid_argument("--mode: unknown mode '" + o->mode + "'");
  }
  if (!ParseCostFunction(o->cost, &options.cost)) {
    throw std::invalid_argument("--cost: unknown cost '" + o->cost + "'");
  }
  if (o->height > 0) options.height = o->height;
  if (!o->up.empty()) options.up = ParseVector3("--up", o->up);
  if (!o->facing.empty()) options.facing = ParseVector3("--facing", o->facing);
  if (o->body != "body") {
    WeightedTree pattern = ReadTreeJson(o->body);
    pattern.Validate(o->body);
    options.pattern = pattern;
  }
  if (o->no_cleanup) {
    options.tree.spur_radius_factor = 0.0;
    options.tree.merge_radius_factor = 0.0;
  }
  options.up_prior = !o->no_up_prior;
  options.num_threads = o->threads;
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);
  return options;
}

void PrintResult(std::ostream& out, const LabelResult& result, const std::string& dir) {
  out << result.source << ":\n";
  if (result.silhouettes) {
    const SilhouetteSetRecord& set = *result.silhouettes;
    out << "  " << set.view_indices.size() << " views";
    if (!set.skipped.empty()) out << " (" << set.skipped.size() << " left out)";
    if (!set.options.masks.empty()) {
      out << ", masks " << set.pairing << " from " << set.options.masks;
    } else if (set.pairing != "camera images") {
      out << ", masks " << set.pairing;
    }
    if (!set.threshold_summary.empty()) out << ", " << set.threshold_summary;
    out << "\n";
  }
  for (const PartLabel& label : result.labels) {
    out << "  " << std::left << std::setw(11) << label.name << std::right;
    if (label.found) {
      out << std::fixed << std::setprecision(3) << " (" << label.position.x() << ", "
          << label.position.y() << ", " << label.position.z() << ")\n";
    } else {
      out << " not found\n";
    }
  }
  const LabelConfidence& c = result.confidence;
  out << std::setprecision(1) << "  cost " << 100 * c.relative_cost
      << "% of the model, margin " << 100 * c.relative_margin << "%; sides: hands "
      << std::setprecision(3) << c.hands_side_margin << ", feet " << c.feet_side_margin
      << " of the height apart\n";
  if (!result.contact_leaves.empty()) {
    out << "  feet at the shape's ground contacts (the skeleton has no legs the body model "
           "fits; see labels.json, candidates.added_leaves)\n";
  }
  out << "  time (ms):";
  double total = 0;
  for (const auto& [stage, ms] : result.timings_ms) {
    out << " " << stage << " " << std::setprecision(1) << ms;
    total += ms;
  }
  out << ", total " << total << "\n  wrote " << dir << "/labels.json\n";
}

// One warning line on stderr for a poor fit (LabelConfidence::poor_fit).
void WarnIfPoorFit(const LabelResult& result) {
  if (!result.confidence.poor_fit) return;
  std::ostringstream line;  // its own format, not std::cerr's
  line << std::fixed << std::setprecision(1) << "warning: " << result.source
       << ": poor fit: the body model's cost is " << 100 * result.confidence.relative_cost
       << "% of its weight (above " << 100 * kPoorFitRelativeCost
       << "%): the shape may not be a body the model can match (limbs missing, merged "
          "or stubs); the labels are unreliable\n";
  std::cerr << line.str();
}

// One warning line on stderr when the estimated up is uncertain
// (SubjectInfo::up_ambiguous): another orientation fits almost as well.
void WarnIfUpAmbiguous(const LabelResult& result) {
  const SubjectInfo& subject = result.subject;
  if (subject.up_source != "estimated" || !subject.up_ambiguous) return;
  std::ostringstream line;
  line << std::fixed << std::setprecision(2) << "warning: " << result.source
       << ": up estimated as (" << subject.up.x() << ", " << subject.up.y() << ", "
       << subject.up.z() << ") but (" << subject.up_runner_up.x() << ", "
       << subject.up_runner_up.y() << ", " << subject.up_runner_up.z()
       << ") fits almost as well (relative cost " << std::setprecision(3)
       << result.confidence.relative_cost << " against " << subject.up_runner_up_relative_cost
       << "); give --up X,Y,Z if the labels are upside down or on the wrong limbs\n";
  std::cerr << line.str();
}

// Prints the warning line of each view left out of a set just read.
void WarnSkippedViews(const SilhouetteSet& set) {
  std::cerr << SkippedViewWarnings(set.camera_file, set.skipped) << std::flush;
}

// The frames of a sequence: sub-folders of `dir` whose names match `glob`.
std::vector<std::string> FindFrames(const std::string& dir, const std::string& glob) {
  std::error_code error;
  if (!fs::is_directory(dir, error)) {
    throw std::invalid_argument(dir + ": not a folder");
  }
  std::vector<std::string> frames;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, error)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && fnmatch(glob.c_str(), name.c_str(), 0) == 0) {
      frames.push_back(name);
    }
  }
  if (error) throw std::invalid_argument(dir + ": " + error.message());
  std::sort(frames.begin(), frames.end());
  if (frames.empty()) {
    throw std::invalid_argument(dir + ": no sub-folder matches --frames '" + glob + "'");
  }
  return frames;
}

// How one frame's worker process ended.
struct FrameOutcome {
  std::string status;  // "ok", "poor fit", "failed" or "crashed"
  std::string error;   // the frame's error line (failed, crashed)
  int signal = 0;      // the signal that ended it (crashed)
};

// The child's last error line (its stderr without warnings and without
// "poseinit label: error: ").
std::string LastErrorLine(const std::string& err) {
  std::istringstream lines(err);
  std::string line, last;
  while (std::getline(lines, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line.rfind("warning:", 0) == 0) continue;
    last = line;
  }
  const std::string prefix = "poseinit label: error: ";
  if (last.rfind(prefix, 0) == 0) last = last.substr(prefix.size());
  return last;
}

// Runs `args` (argv[0] aside) as a child of /proc/self/exe, stdout to
// /dev/null, stderr captured; waits for it.
FrameOutcome RunFrameProcess(const std::vector<std::string>& args, const std::string& frame) {
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) {
    return {"failed", frame + ": cannot start its process: " + std::strerror(errno), 0};
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 2);
  std::vector<char*> argv;
  for (const std::string& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int spawned =
      posix_spawn(&pid, "/proc/self/exe", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[1]);
  if (spawned != 0) {
    ::close(pipe_fds[0]);
    return {"failed", frame + ": cannot start its process: " + std::strerror(spawned), 0};
  }
  std::string err;
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(pipe_fds[0], buffer, sizeof(buffer));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    err.append(buffer, static_cast<size_t>(n));
    if (err.size() > (1 << 16)) err.erase(0, err.size() - (1 << 15));  // the end matters
  }
  ::close(pipe_fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    const char* name = ::strsignal(sig);
    std::string error = frame + ": crashed (signal " + std::to_string(sig) +
                        (name != nullptr ? std::string(", ") + name : std::string()) + ")";
    if (sig == SIGKILL) error += "; killed, perhaps for memory (see --frame-memory-limit)";
    return {"crashed", error, sig};
  }
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code == 0) return {"ok", "", 0};
  std::string error = LastErrorLine(err);
  if (error.empty()) error = frame + ": exited with code " + std::to_string(code);
  return {"failed", error, 0};
}

// Writes `text` to `path` under a temporary name in its folder, renamed
// into place: a reader sees the old file or the new one.
void WriteTextAtomically(const std::string& path, const std::string& text) {
  const std::string temporary = TemporaryPathFor(path);
  try {
    WriteText(temporary, text);
  } catch (const std::invalid_argument&) {
    ::unlink(temporary.c_str());
    WriteText(path, text);  // the same error, naming `path`
    return;
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int why = errno;
    ::unlink(temporary.c_str());
    throw std::invalid_argument(path + ": cannot put in place: " + std::strerror(why));
  }
}

int DefaultFrameMemoryLimit(int num_workers);

// Sequence mode: every frame in a worker process of its own (this program
// again, with the same arguments and --frame NAME), at most `threads` at
// once, so that a frame that crashes, aborts or runs out of memory is that
// frame's failure and the others are written.
int RunSequence(const std::string& dir, const std::string& glob, const std::string& out_dir,
                int threads, int memory_limit_mib, const std::vector<std::string>& arguments) {
  const OutputFolderLock lock(out_dir);
  RemoveAbandonedTemporaries(out_dir);
  const std::vector<std::string> frames = FindFrames(dir, glob);
  const int num_workers = std::max(
      1, std::min<int>(static_cast<int>(frames.size()),
                       threads > 0 ? threads
                                   : static_cast<int>(std::thread::hardware_concurrency())));
  if (memory_limit_mib < 0) memory_limit_mib = DefaultFrameMemoryLimit(num_workers);
  std::vector<FrameOutcome> outcomes(frames.size());
  std::atomic<int> next{0};
  std::atomic<int> done{0};
  std::atomic<int> failed{0};
  std::mutex print;
  const bool tty = isatty(2);
  const auto progress = [&]() {
    std::lock_guard<std::mutex> lock(print);
    const int n = static_cast<int>(frames.size());
    const int width = 30;
    const int filled = width * done / n;
    std::cerr << (tty ? "\r" : "") << "[" << std::string(filled, '#')
              << std::string(width - filled, ' ') << "] " << done << "/" << n << " frames";
    if (failed > 0) std::cerr << ", " << failed << " failed";
    std::cerr << (tty ? "" : "\n") << std::flush;
  };
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> workers;
  for (int w = 0; w < num_workers; ++w) {
    workers.emplace_back([&]() {
      for (int i = next++; i < static_cast<int>(frames.size()); i = next++) {
        std::vector<std::string> args = {"poseinit", "label"};
        args.insert(args.end(), arguments.begin(), arguments.end());
        args.push_back("--frame-memory-limit");  // the last one counts
        args.push_back(std::to_string(memory_limit_mib));
        args.push_back("--frame");
        args.push_back(frames[i]);
        FrameOutcome outcome = RunFrameProcess(args, frames[i]);
        const std::string frame_dir = out_dir + "/" + frames[i];
        if (outcome.status == "crashed") {
          // What the dead worker left: its temporaries, its lock file, and
          // the folder when it was new (the last result stays otherwise).
          RemoveAbandonedTemporaries(frame_dir);
          try {
            const OutputFolderLock relock(frame_dir);
          } catch (const std::exception&) {
          }
          ::rmdir(frame_dir.c_str());  // only when empty
        }
        if (outcome.status == "ok") {
          try {
            const nlohmann::json labels =
                ParseJsonText(ReadTextFile(frame_dir + "/labels.json"), frame_dir + "/labels.json");
            if (labels.at("confidence").at("poor_fit").get<bool>()) outcome.status = "poor fit";
          } catch (const std::exception& error) {
            outcome = {"failed", frame_dir + "/labels.json: not written (" + error.what() + ")", 0};
          }
        }
        if (outcome.status == "failed" || outcome.status == "crashed") ++failed;
        outcomes[i] = outcome;
        ++done;
        progress();
      }
    });
  }
  for (std::thread& worker : workers) worker.join();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (tty) std::cerr << "\n";

  // The same input gives the same summary.json: no timings, no worker
  // count (both on stdout).
  int crashed = 0, poor = 0;
  for (const FrameOutcome& outcome : outcomes) {
    crashed += outcome.status == "crashed";
    poor += outcome.status == "poor fit";
  }
  nlohmann::ordered_json summary;
  summary["schema_version"] = 1;
  summary["frames"] = frames.size();
  summary["labelled"] = frames.size() - failed;
  summary["failed"] = failed.load();
  summary["crashed"] = crashed;
  summary["poor_fits"] = poor;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (size_t i = 0; i < frames.size(); ++i) {
    const FrameOutcome& outcome = outcomes[i];
    const bool ok = outcome.status == "ok" || outcome.status == "poor fit";
    nlohmann::ordered_json frame = {{"frame", frames[i]}, {"status", outcome.status}, {"ok", ok}};
    if (ok) {
      frame["labels"] = out_dir + "/" + frames[i] + "/labels.json";
      frame["poor_fit"] = outcome.status == "poor fit";
    } else {
      frame["error"] = outcome.error;
      if (outcome.signal != 0) frame["signal"] = outcome.signal;
    }
    list.push_back(frame);
  }
  summary["results"] = list;
  WriteTextAtomically(out_dir + "/summary.json", summary.dump(2) + "\n");

  std::cout << frames.size() << " frames: " << frames.size() - failed << " labelled, " << failed
            << " failed";
  if (crashed > 0) std::cout << " (" << crashed << " crashed)";
  std::cout << ", in " << std::fixed << std::setprecision(1) << wall_s << " s on "
            << num_workers << " workers\n";
  for (const FrameOutcome& outcome : outcomes) {
    if (!outcome.error.empty()) std::cout << "  failed: " << outcome.error << "\n";
  }
  if (poor > 0) {
    std::cerr << "warning: " << poor << " frame(s) with a poor fit (their labels are "
              << "unreliable; \"poor_fit\" in summary.json)\n";
  }
  std::cout << "wrote " << out_dir << "/summary.json\n";
  return failed > 0 ? 1 : 0;
}

// One frame of a sequence, in its worker process (RunSequence).
int RunSequenceFrame(const std::string& dir, const std::string& frame,
                     const std::string& out_dir, LabelOptions options, bool overlays,
                     int memory_limit_mib, SilhouetteSetReadOptions read) {
  // The worker dies with its sequence (kill -9 of the sequence stops it).
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer reserves terabytes of address space: a limit on it
  // would stop every worker at start (sanitizer builds are for tests).
  memory_limit_mib = 0;
#endif
  if (memory_limit_mib > 0) {
    struct rlimit limit;
    limit.rlim_cur = limit.rlim_max = static_cast<rlim_t>(memory_limit_mib) << 20;
    ::setrlimit(RLIMIT_AS, &limit);
  }
  const std::string frame_out = out_dir + "/" + frame;
  const OutputFolderLock lock(frame_out);
  options.num_threads = 1;  // parallel over frames, not inside them
  try {
    // Test only: POSEINIT_TEST_CRASH_FRAME=NAME[:segv|abort|oom] makes the
    // worker of frame NAME crash (SIGSEGV), abort, or allocate until memory
    // runs out (with --frame-memory-limit), right before labelling: how the
    // tests check that a sequence survives its frames. No effect unless set
    // to this frame's name.
    if (const char* crash = std::getenv("POSEINIT_TEST_CRASH_FRAME")) {
      const std::string spec = crash;
      const size_t colon = spec.find(':');
      const std::string name = spec.substr(0, colon);
      const std::string how = colon == std::string::npos ? "segv" : spec.substr(colon + 1);
      if (name == frame) {
        if (how == "abort") std::abort();
        if (how == "oom") {
          std::vector<std::unique_ptr<char[]>> hog;
          for (;;) hog.emplace_back(new char[64 << 20]);
        }
        std::signal(SIGSEGV, SIG_DFL);
        std::raise(SIGSEGV);
      }
    }
    // A relative --masks is a folder or glob inside each frame's folder.
    if (!read.masks.empty() && fs::path(read.masks).is_relative()) {
      read.masks = (fs::path(dir) / frame / read.masks).string();
    }
    const LabelResult result = LabelSilhouetteFolder(dir + "/" + frame, frame_out, options,
                                                     overlays, read, WarnSkippedViews);
    WarnIfPoorFit(result);
    WarnIfUpAmbiguous(result);
  } catch (const std::exception& error) {
    // std::bad_alloc, or OpenCV's allocator's own (-4: Insufficient memory).
    if (dynamic_cast<const std::bad_alloc*>(&error) == nullptr &&
        std::strstr(error.what(), "Insufficient memory") == nullptr) {
      throw;
    }
    throw std::invalid_argument(
        frame + ": out of memory" +
        (memory_limit_mib > 0
             ? " (more than --frame-memory-limit " + std::to_string(memory_limit_mib) + " MiB)"
             : std::string()));
  }
  return 0;
}

// --frame-memory-limit's default: the machine's memory shared by the
// workers, at least 1 GiB each; 0 when it cannot be known.
int DefaultFrameMemoryLimit(int num_workers) {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page_size = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_size <= 0) return 0;
  const double mib = static_cast<double>(pages) * static_cast<double>(page_size) / (1 << 20);
  return static_cast<int>(std::min(1e9, std::max(1024.0, mib / std::max(1, num_workers))));
}

}  // namespace

int RunLabel(int argc, char** argv) {
  CLI::App app(
      "Labels the head, hands and feet of a subject seen in a silhouette set: "
      "visual hull, curve skeleton, data tree, alignment to the body model. Writes "
      "labels.json, skeleton.ply, hull.ply and overlay_NN.png / contact_sheet.png "
      "into the output folder. With --frames, labels every matching sub-folder of "
      "a sequence folder in parallel.",
      argv[0]);
  std::string path;
  std::string out_dir;
  std::string frames;
  CommonOptions common;
  app.add_option("VIEWS_DIR", path,
                 "silhouette set (a folder with its camera file, or the camera file); "
                 "with --frames, the folder of the frames")
      ->required();
  app.add_option("--out", out_dir, "output folder")->required();
  app.add_option("--frames", frames,
                 "sequence mode: label every sub-folder whose name matches this glob "
                 "('frame_*'), results in OUT/<frame>/ and OUT/summary.json; each frame "
                 "in a process of its own, --threads at once");
  int frame_memory_limit = -1;
  app.add_option("--frame-memory-limit", frame_memory_limit,
                 "sequence mode: the most memory (address space, MiB) one frame's process "
                 "may take; a frame over it fails as out of memory (0: no limit; default: "
                 "the machine's memory divided by the workers, at least 1024)")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast)
      ->check(CLI::Range(0, 1 << 30));
  std::string frame;
  app.add_option("--frame", frame,
                 "internal: one frame of a --frames sequence, run by its worker process")
      ->group("");
  SilhouetteSetReadOptions read;
  AddSilhouetteReadOptions(&app, &read);
  AddMaskAndVolumeOptions(&app, &read, &common.label.hull);
  AddCommonOptions(&app, &common);
  app.footer(
      "With --frames, a relative --masks is a folder or glob inside each frame's folder.");
  POSEINIT_PARSE(app, argc, argv);
  const LabelOptions options = Finish(&common);
  if (read.confine_to_folder && (frames.empty() || !frame.empty())) {
    SilhouetteSetReadOptions confined = read;
    if (!frame.empty() && !confined.masks.empty() && fs::path(confined.masks).is_relative()) {
      confined.masks = (fs::path(path) / frame / confined.masks).string();
    }
    SilhouetteSetImages(frame.empty() ? path : path + "/" + frame, confined);
  }
  if (!frames.empty() && !frame.empty()) {
    return RunSequenceFrame(path, frame, out_dir, options, !common.no_overlays,
                            frame_memory_limit, read);
  }
  if (!frame.empty()) throw std::invalid_argument("--frame: only with --frames");
  if (!frames.empty()) {
    return RunSequence(path, frames, out_dir, common.threads, frame_memory_limit,
                       std::vector<std::string>(argv + 1, argv + argc));
  }
  const OutputFolderLock lock(out_dir);
  const LabelResult result = LabelSilhouetteFolder(path, out_dir, options, !common.no_overlays,
                                                   read, WarnSkippedViews);
  PrintResult(std::cout, result, out_dir);
  WarnIfPoorFit(result);
  WarnIfUpAmbiguous(result);
  return 0;
}

int RunLabelMesh(int argc, char** argv) {
  CLI::App app(
      "Labels the head, hands and feet of a subject given as a mesh: the mesh is "
      "skeletonised when it is closed, 2-manifold and one piece (reduced by edge "
      "collapse when large, subdivided when coarse), repaired first otherwise "
      "(--no-repair: refused). Its up is estimated unless --up is given. "
      "--via-silhouettes renders it from a camera ring and goes through the visual "
      "hull instead. "
      "Writes labels.json, skeleton.ply and overlays of rendered views.",
      argv[0]);
  std::string mesh_path;
  std::string out_dir;
  bool via_silhouettes = false;
  int views = 8;
  CommonOptions common;
  app.add_option("MESH", mesh_path, "the mesh (.ply, .obj, .off, .stl, .gltf or .glb)")->required();
  app.add_option("--out", out_dir, "output folder")->required();
  app.add_flag("--repair,!--no-repair", common.label.mesh_prep.repair,
               "a mesh that is open, non-manifold or in several parts is repaired (the "
               "default; one warning line says what was done), or with --no-repair refused");
  app.add_option("--target-vertices", common.label.mesh_prep.target_vertices,
                 "reduce larger meshes to about this many vertices, keeping their "
                 "topology (0: never)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  MeshReadOptions mesh_read;
  AddMeshReadOptions(&app, &mesh_read);
  app.add_flag("--via-silhouettes", via_silhouettes,
               "render the mesh from a camera ring and label through the visual hull");
  app.add_option("--views", views, "cameras of the ring (overlays and --via-silhouettes)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  AddCommonOptions(&app, &common);
  POSEINIT_PARSE(app, argc, argv);
  const LabelOptions options = Finish(&common);
  const OutputFolderLock lock(out_dir);

  const auto start = std::chrono::steady_clock::now();
  const TriangleMesh mesh = ReadMesh(mesh_path, mesh_read);
  const double read_ms = std::chrono::duration<double, std::milli>(
                             std::chrono::steady_clock::now() - start)
                             .count();
  // The ring's silhouettes: the input of --via-silhouettes (a ring level
  // about --up, else about +Y with the up left to the estimate), and the
  // backgrounds of the overlays (about the up used); not rendered when
  // neither is wanted.
  SilhouetteSet set;
  double render_ms = 0.0;
  const auto render = [&](const Eigen::Vector3d& up) {
    set.cameras = RingAroundMesh(mesh, up, views);
    if (!options.up) set.cameras.up.reset();
    set.camera_file = mesh_path;
    const auto render_start = std::chrono::steady_clock::now();
    set.masks = RenderSilhouettes(mesh, set.cameras);
    render_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() -
                                                          render_start)
                    .count();
  };
  if (via_silhouettes) render(options.up ? *options.up : Eigen::Vector3d::UnitY());
  LabelResult result = via_silhouettes ? LabelSilhouettes(set, mesh_path, options)
                                       : LabelMesh(mesh, mesh_path, options);
  if (!via_silhouettes && !common.no_overlays) render(result.subject.up);
  result.timings_ms.insert(result.timings_ms.begin(), {"read", read_ms});
  if (via_silhouettes) result.timings_ms.insert(result.timings_ms.begin() + 1, {"render", render_ms});
  if (result.preparation && result.preparation->repaired) {
    const PreparedMesh& prep = *result.preparation;
    std::cerr << "warning: " << mesh_path << ": the mesh is " << prep.input_problem << "; "
              << (prep.repair_summary.empty() ? "unreferenced vertices dropped"
                                              : prep.repair_summary)
              << " (" << prep.input_vertices << " -> " << prep.output_vertices
              << " vertices; source.mesh_preparation in labels.json; --no-repair refuses such "
                 "meshes)\n";
  }
  WriteLabelOutputs(out_dir, &result, ViewsOf(set), !common.no_overlays);
  PrintResult(std::cout, result, out_dir);
  WarnIfPoorFit(result);
  WarnIfUpAmbiguous(result);
  return 0;
}

int RunInspect(int argc, char** argv) {
  CLI::App app("Prints a readable summary of a labels.json: labels, confidence, timings.",
               argv[0]);
  std::string path;
  app.add_option("LABELS_JSON", path, "a labels.json written by poseinit label")->required();
  POSEINIT_PARSE(app, argc, argv);
  std::cout << InspectLabelsJson(ReadTextFile(path), path);
  return 0;
}

}  // namespace poseinit

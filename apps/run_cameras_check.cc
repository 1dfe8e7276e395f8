// Copyright poseinit authors. poseinit cameras check VIEWS [--out DIR]: does
// every view's silhouette cone meet the others'? One line per view, and
// with --out a picture per view and a contact sheet.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <regex>
#include <set>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "app_util.h"
#include "commands.h"
#include "poseinit/pipeline/camera_check.h"
#include "poseinit/pipeline/labels_io.h"
#include "poseinit/pipeline/overlay.h"
#include "poseinit/visualhull/hull.h"
#include "poseinit/visualhull/silhouette_set.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;

// Writes `image` to dir/name through a temporary name and a rename.
void WritePngInPlace(const fs::path& dir, const std::string& name, const RgbImage& image) {
  const std::string path = (dir / name).string();
  const std::string temporary = TemporaryPathFor(path);
  WritePng(temporary, image);
  std::error_code error;
  fs::rename(temporary, path, error);
  if (error) {
    fs::remove(temporary, error);
    throw std::invalid_argument(path + ": cannot write: " + error.message());
  }
}

// "3 (cam03)", "3".
std::string Named(int index, const std::string& name) {
  return std::to_string(index) + (name.empty() ? "" : " (" + name + ")");
}

}  // namespace

int RunCamerasCheck(int argc, char** argv) {
  CLI::App app(
      "Checks a silhouette set's cameras before carving: for each view, whether the "
      "cone of its silhouette meets the other views' (and whether the others' common "
      "volume projects into its silhouette). Prints one line per view; with --out, "
      "draws on every mask the other cameras' centres and the others' working volume "
      "(DIR/check_NN.png) and all of them on DIR/contact_sheet.png. Exit 0 when every "
      "view meets the others', 1 when one does not (the last line names them).",
      argv[0]);
  std::string views_path;
  std::string out_dir;
  HullOptions hull;
  SilhouetteSetReadOptions read;
  app.add_option("VIEWS", views_path,
                 "silhouette set: a folder (cameras.yaml, else the only camera file) or a "
                 "camera file, as label and hull take it")
      ->required();
  app.add_option("--out", out_dir,
                 "the folder for check_NN.png (one per view) and contact_sheet.png "
                 "(default: print only)");
  AddSilhouetteReadOptions(&app, &read);
  AddMaskAndVolumeOptions(&app, &read, &hull);
  AddSilhouetteNoiseOptions(&app, &hull);
  app.add_option("--threads", hull.num_threads, "threads (0: one per core)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  app.footer(
      "A view whose line says MISSES has a camera or an image that disagrees with the "
      "others: its picture shows where the others' volume (the box) lies in its image "
      "and where its silhouette is. The box above or below the silhouette: a flipped "
      "image axis; beside it, mirrored: a flipped x axis or a mirrored image; no box, "
      "its line saying the others' volume is behind it: an inverted extrinsic (the camera "
      "looks away). A view that meets the others' with less of their volume in its "
      "silhouette than the other views is flagged 'low' (exit 0). A missing, unreadable or empty mask is reported on its view's line "
      "(NOT CHECKED) and the other views are checked without it (--skip-bad-views is "
      "implied). Middlebury's dino: --threshold 48 --outside occupied.");
  POSEINIT_PARSE(app, argc, argv);
  std::string why;
  if (!hull.Check(&why)) throw std::invalid_argument(why);

  // Every view that can be read is checked; the others are reported.
  read.skip_bad_views = true;
  std::unique_ptr<OutputFolderLock> lock;
  if (!out_dir.empty()) lock = std::make_unique<OutputFolderLock>(out_dir);
  const SilhouetteSet set = ReadSilhouetteSet(views_path, read);
  const std::vector<ViewConeCheck> checks = CheckViewCones(set.cameras, set.masks, hull);

  // Camera numbers in the file, for the kept views and the skipped ones.
  std::vector<int> indices = set.view_indices;
  if (indices.size() != set.cameras.cameras.size()) {
    indices.clear();
    for (size_t v = 0; v < set.cameras.cameras.size(); ++v) indices.push_back(static_cast<int>(v));
  }
  struct Line {
    int index;
    std::string text;
    bool bad;
    std::string name;
  };
  // (No "low" flags beside views left out: see MedianInForeground.)
  const double median = set.skipped.empty() ? MedianInForeground(checks) : -1;
  std::vector<Line> lines;
  std::vector<std::string> low;
  for (size_t v = 0; v < checks.size(); ++v) {
    const std::string& name = set.cameras.cameras[v].name;
    lines.push_back({indices[v], ViewCheckLine(indices[v], name, checks[v], median),
                     !checks[v].meets_others, name});
    if (LowInForeground(checks[v], median)) low.push_back(Named(indices[v], name));
  }
  for (const SkippedView& skipped : set.skipped) {
    ViewConeCheck unread;
    unread.usable = false;
    unread.meets_others = false;
    unread.problem = skipped.reason;
    lines.push_back({skipped.index, ViewCheckLine(skipped.index, skipped.name, unread), true,
                     skipped.name});
  }
  std::stable_sort(lines.begin(), lines.end(),
                   [](const Line& a, const Line& b) { return a.index < b.index; });

  std::vector<std::string> written;
  if (!out_dir.empty()) {
    RemoveAbandonedTemporaries(out_dir);
    std::vector<RgbImage> pictures;
    std::set<std::string> names;
    for (size_t v = 0; v < checks.size(); ++v) {
      pictures.push_back(
          DrawViewCheck(set.cameras, v, set.masks[v], checks[v], indices, median));
      const std::string name = ViewCheckFileName(indices[v]);
      WritePngInPlace(out_dir, name, pictures.back());
      names.insert(name);
      written.push_back((fs::path(out_dir) / name).string());
    }
    if (!pictures.empty()) {
      WritePngInPlace(out_dir, "contact_sheet.png", ContactSheet(pictures));
      written.push_back((fs::path(out_dir) / "contact_sheet.png").string());
    }
    // Pictures of an earlier check of another set would mislead.
    const std::regex picture("check_[0-9]+\\.png");
    std::vector<fs::path> stale;
    for (const fs::directory_entry& entry : fs::directory_iterator(out_dir)) {
      const std::string file = entry.path().filename().string();
      if (std::regex_match(file, picture) && names.count(file) == 0) stale.push_back(entry.path());
    }
    for (const fs::path& path : stale) {
      std::error_code ignored;
      fs::remove(path, ignored);
    }
  }

  std::cout << SetSummaryLine(set, read);
  std::vector<std::string> bad;
  for (const Line& line : lines) {
    std::cout << line.text << "\n";
    if (line.bad) bad.push_back(Named(line.index, line.name));
  }
  if (!written.empty()) {
    std::cout << "wrote " << written.size() - 1 << " view pictures and " << written.back()
              << "\n";
  }
  const size_t total = lines.size();
  if (bad.empty()) {
    std::cout << "all " << total << " views meet the others'";
    if (!low.empty()) {
      std::string list;
      for (size_t i = 0; i < low.size(); ++i) list += (i > 0 ? ", " : "") + low[i];
      std::cout << "; low in the silhouette: " << list << " (see " << (low.size() == 1 ? "its line" : "their lines") << ")";
    }
    std::cout << "\n";
    return 0;
  }
  std::string list;
  for (size_t i = 0; i < bad.size(); ++i) list += (i > 0 ? ", " : "") + bad[i];
  std::cout << bad.size() << " of " << total << " views do not meet the others': " << list
            << "\n";
  return 1;
}

}  // namespace poseinit

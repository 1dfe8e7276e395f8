// Copyright poseinit authors.
#include "poseinit/visualhull/silhouette_set.h"

#include <fnmatch.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "poseinit/visualhull/camera_io.h"
#include "poseinit/visualhull/render.h"

namespace poseinit {

namespace fs = std::filesystem;

namespace {

std::string SizeText(int64_t width, int64_t height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

std::string CameraText(size_t i, const Camera& camera) {
  return "camera #" + std::to_string(i) + (camera.name.empty() ? "" : " (" + camera.name + ")");
}

std::string CameraLabelOf(const SilhouetteSet& set, size_t i) {
  return set.camera_file + ": " + CameraText(i, set.cameras.cameras[i]);
}

std::string Lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

// Name order with runs of digits compared by value: sil_2 < sil_10.
bool NaturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    const bool da = std::isdigit(static_cast<unsigned char>(a[i]));
    const bool db = std::isdigit(static_cast<unsigned char>(b[j]));
    if (da && db) {
      size_t ei = i, ej = j;
      while (ei < a.size() && std::isdigit(static_cast<unsigned char>(a[ei]))) ++ei;
      while (ej < b.size() && std::isdigit(static_cast<unsigned char>(b[ej]))) ++ej;
      size_t si = i, sj = j;  // leading zeros aside
      while (si + 1 < ei && a[si] == '0') ++si;
      while (sj + 1 < ej && b[sj] == '0') ++sj;
      if (ei - si != ej - sj) return ei - si < ej - sj;
      const int order = a.compare(si, ei - si, b, sj, ej - sj);
      if (order != 0) return order < 0;
      i = ei;
      j = ej;
    } else {
      if (a[i] != b[j]) return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
      ++i;
      ++j;
    }
  }
  if ((a.size() - i) != (b.size() - j)) return a.size() - i < b.size() - j;
  return a < b;  // equal but for leading zeros: a total order all the same
}

bool IsImageName(const std::string& name) {
  static const std::set<std::string> kExtensions = {".png", ".pgm", ".pbm", ".pnm",  ".ppm",
                                                    ".jpg", ".jpeg", ".tif", ".tiff", ".bmp",
                                                    ".webp"};
  return kExtensions.count(Lower(fs::path(name).extension().string())) > 0;
}

// The folder ListMasks reads for `masks` (the folder itself, or a glob's).
fs::path MasksFolder(const std::string& masks) {
  std::error_code error;
  if (fs::is_directory(masks, error)) return fs::path(masks);
  const fs::path parent = fs::path(masks).parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

// The camera file of `dir_or_camera_file` and its cameras.
SilhouetteSet ReadSetCameras(const std::string& dir_or_camera_file,
                             const CameraReadOptions& camera_options) {
  std::error_code error;
  SilhouetteSet set;
  set.camera_file = fs::is_directory(dir_or_camera_file, error)
                        ? FindCameraFile(dir_or_camera_file)
                        : dir_or_camera_file;
  CameraReadOptions options = camera_options;
  options.allow_unknown_size = true;
  set.cameras = ReadCameraSet(set.camera_file, options);
  if (set.cameras.cameras.empty()) {
    throw std::invalid_argument(set.camera_file + ": no cameras");
  }
  set.num_cameras = static_cast<int>(set.cameras.cameras.size());
  return set;
}

// Throws unless `path` resolves inside `folder_of` (--confine).
void Confine(const std::string& label, const std::string& shown, const std::string& path,
             const fs::path& folder_of, const std::string& folder_kind) {
  std::error_code error;
  const fs::path folder = fs::weakly_canonical(
      fs::absolute(folder_of.empty() ? fs::path(".") : folder_of, error), error);
  const fs::path resolved = fs::weakly_canonical(fs::absolute(path, error), error);
  const fs::path relative = resolved.lexically_relative(folder);
  const std::string first = relative.empty() ? std::string("..") : relative.begin()->string();
  if (error || first == ".." || relative.is_absolute()) {
    throw std::invalid_argument(label + ": image " + shown + " resolves to " +
                                resolved.string() + ", outside " + folder_kind + " " +
                                folder.string() + " (refused by --confine)");
  }
}

// The mask path of every camera ("" for a camera without one), with
// set->pairing; throws for a camera without an image only when `strict`.
std::vector<std::string> MaskPaths(SilhouetteSet* set, const SilhouetteSetReadOptions& options,
                                   bool strict) {
  const size_t n = set->cameras.cameras.size();
  std::vector<std::string> paths(n);
  if (options.masks.empty()) {
    set->pairing = "camera images";
    // A camera without an image takes the one image beside the camera file
    // with its name's stem; one whose image is missing, the one image of
    // the image's stem in the image's folder, of another extension (a
    // projection list naming photos "david_00.jpg" beside masks
    // "david_00.pgm"). Never another stem: that could be another frame's.
    std::map<std::string, std::vector<std::string>> listed;  // folder -> images
    const auto images_in = [&](const fs::path& folder) -> const std::vector<std::string>& {
      const std::string key = folder.empty() ? std::string(".") : folder.string();
      auto it = listed.find(key);
      if (it == listed.end()) {
        std::vector<std::string> images;
        try {
          images = ListMasks(key);
        } catch (const std::invalid_argument&) {
          // no folder or no image in it: the camera's own error below
        }
        it = listed.emplace(key, std::move(images)).first;
      }
      return it->second;
    };
    bool found_beside = false;
    for (size_t i = 0; i < n; ++i) {
      Camera& camera = set->cameras.cameras[i];
      std::error_code error;
      std::set<std::string> keys;
      fs::path folder;
      std::string named;
      if (camera.image.empty()) {
        if (camera.name.empty()) continue;
        keys = {camera.name, fs::path(camera.name).stem().string()};
        folder = set->cameras.base_dir.empty() ? fs::path(set->camera_file).parent_path()
                                               : fs::path(set->cameras.base_dir);
      } else {
        const fs::path image = set->cameras.ImagePath(camera);
        if (fs::exists(image, error)) continue;
        keys = {image.stem().string()};
        folder = image.parent_path();
        named = image.filename().string();
      }
      std::vector<std::string> matches;
      for (const std::string& mask : images_in(folder)) {
        const fs::path path(mask);
        if (keys.count(path.stem().string()) && path.filename().string() != named) {
          matches.push_back(mask);
        }
      }
      if (matches.size() != 1) continue;
      // Relative to the folder images are resolved against, when it can be.
      const fs::path mask = fs::absolute(matches[0], error);
      const fs::path base = fs::absolute(
          set->cameras.base_dir.empty() ? fs::path(".") : fs::path(set->cameras.base_dir), error);
      const fs::path relative = mask.lexically_normal().lexically_relative(base.lexically_normal());
      camera.image = relative.empty() ? mask.string() : relative.string();
      found_beside = true;
    }
    if (found_beside) set->pairing = "by name stem beside the camera file";
    for (size_t i = 0; i < n; ++i) {
      const Camera& camera = set->cameras.cameras[i];
      if (camera.image.empty()) {
        if (strict) {
          throw std::invalid_argument(CameraLabelOf(*set, i) +
                                      ": no image (every camera of a silhouette set needs its "
                                      "silhouette; --masks DIR_OR_GLOB reads masks apart from "
                                      "the cameras)");
        }
        continue;
      }
      paths[i] = set->cameras.ImagePath(camera);
      if (options.confine_to_folder) {
        Confine(CameraLabelOf(*set, i), camera.image, paths[i],
                fs::path(set->camera_file).parent_path(), "the camera file's folder");
      }
    }
    return paths;
  }
  const std::vector<std::string> masks = ListMasks(options.masks);
  const std::vector<size_t> pairs =
      PairMasks(set->cameras, masks, options.masks, &set->pairing, options.skip_bad_views);
  for (size_t i = 0; i < n; ++i) {
    if (pairs[i] == std::numeric_limits<size_t>::max()) continue;
    paths[i] = masks[pairs[i]];
    if (options.confine_to_folder) {
      Confine(CameraLabelOf(*set, i), paths[i], paths[i], MasksFolder(options.masks),
              "the masks' folder");
    }
  }
  return paths;
}

// Reads view i's mask (fills an unknown camera size from it); a problem of
// the view is returned as its reason ("" when the view is good), a problem
// of the camera file is thrown.
std::string ReadView(SilhouetteSet* set, size_t i, const std::string& path,
                     const SilhouetteSetReadOptions& options, Mask* mask, MaskReadInfo* info,
                     std::string* hint) {
  Camera& camera = set->cameras.cameras[i];
  const bool elsewhere = !options.masks.empty();
  if (path.empty()) {
    if (elsewhere) return "no mask of its name in " + options.masks;
    *hint = "every camera of a silhouette set needs its silhouette: --masks DIR_OR_GLOB reads "
            "masks apart from the cameras";
    return "no image";
  }
  const bool unknown_size = camera.width <= 0 && camera.height <= 0;
  ImageHeader header;
  try {
    header = CheckImageFile(path, options.max_image_pixels);
  } catch (const std::invalid_argument& e) {
    if (!elsewhere && !std::filesystem::exists(path)) {
      *hint = "--masks DIR_OR_GLOB reads masks apart from the cameras";
    }
    return std::string("image ") + e.what();
  }
  if (!header.format.empty() && !unknown_size &&
      (header.width != camera.width || header.height != camera.height)) {
    return "image " + path + " is " + SizeText(header.width, header.height) +
           " pixels but the camera's is " + SizeText(camera.width, camera.height);
  }
  try {
    *mask = ReadMask(path, options.mask, info);
  } catch (const std::invalid_argument& e) {
    return std::string("image ") + e.what();
  }
  if (unknown_size) {
    camera.width = mask->width;
    camera.height = mask->height;
    std::string why;
    if (!camera.Check(&why)) {
      throw std::invalid_argument(CameraLabelOf(*set, i) + ": with the size of its mask " +
                                  path + " (" + SizeText(mask->width, mask->height) +
                                  "): " + why);
    }
  }
  if (mask->width != camera.width || mask->height != camera.height) {
    return "image " + path + " is " + SizeText(mask->width, mask->height) +
           " pixels but the camera's is " + SizeText(camera.width, camera.height);
  }
  *mask = DilateErodeMask(*mask, options.dilate_pixels, options.erode_pixels);
  if (mask->CountForeground() == 0) {
    std::string how = info->source == "otsu" ? "Otsu's threshold " : "threshold ";
    how += std::to_string(info->threshold);
    if (options.erode_pixels > 0) how += ", --erode " + std::to_string(options.erode_pixels);
    return "image " + path + ": the silhouette is empty (no foreground pixel at " + how + ")";
  }
  return "";
}

// Keeps the views of `set` not in `drop` (indices into set->masks).
void KeepViews(SilhouetteSet* set, const std::vector<bool>& drop) {
  CameraSet cameras = set->cameras;
  cameras.cameras.clear();
  std::vector<Mask> masks;
  std::vector<int> indices;
  std::vector<std::string> images;
  std::vector<MaskReadInfo> thresholds;
  for (size_t v = 0; v < set->masks.size(); ++v) {
    if (drop[v]) continue;
    cameras.cameras.push_back(set->cameras.cameras[v]);
    masks.push_back(std::move(set->masks[v]));
    if (v < set->view_indices.size()) indices.push_back(set->view_indices[v]);
    if (v < set->images.size()) images.push_back(set->images[v]);
    if (v < set->thresholds.size()) thresholds.push_back(set->thresholds[v]);
  }
  set->cameras = std::move(cameras);
  set->masks = std::move(masks);
  set->view_indices = std::move(indices);
  set->images = std::move(images);
  set->thresholds = std::move(thresholds);
}

// Throws when views were left out and fewer than kMinViewsLeft remain.
void RequireEnoughViews(const SilhouetteSet& set) {
  if (set.skipped.empty() || static_cast<int>(set.masks.size()) >= kMinViewsLeft) return;
  std::string message = set.camera_file + ": only " + std::to_string(set.masks.size()) +
                        " of " + std::to_string(set.num_cameras) + " views left after leaving " +
                        std::to_string(set.skipped.size()) + " out (";
  for (size_t k = 0; k < set.skipped.size(); ++k) {
    const SkippedView& view = set.skipped[k];
    message += (k ? "; #" : "#") + std::to_string(view.index) +
               (view.name.empty() ? "" : " (" + view.name + ")") + ": " + view.reason;
  }
  throw std::invalid_argument(message + "); at least " + std::to_string(kMinViewsLeft) +
                              " are needed");
}

}  // namespace

std::vector<std::string> ListMasks(const std::string& masks) {
  std::error_code error;
  const bool folder = fs::is_directory(masks, error);
  const fs::path dir = MasksFolder(masks);
  const std::string pattern = folder ? std::string() : fs::path(masks).filename().string();
  if (!folder && pattern.find_first_of("*?[") == std::string::npos) {
    throw std::invalid_argument(masks + ": --masks: no such folder (and not a glob)");
  }
  if (!fs::is_directory(dir, error)) {
    throw std::invalid_argument(masks + ": --masks: no such folder" +
                                (folder ? std::string() : " (" + dir.string() + ")"));
  }
  std::vector<std::string> names;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, error)) {
    const std::string name = entry.path().filename().string();
    std::error_code type_error;
    if (entry.is_directory(type_error)) continue;
    if (folder ? IsImageName(name) : fnmatch(pattern.c_str(), name.c_str(), 0) == 0) {
      names.push_back(name);
    }
  }
  if (error) throw std::invalid_argument(masks + ": --masks: " + error.message());
  if (names.empty()) {
    throw std::invalid_argument(masks + ": --masks: " +
                                (folder ? std::string("no image file in the folder (.png, .pgm, "
                                                      ".jpg, .tif, .bmp, ...)")
                                        : std::string("no file matches")));
  }
  std::sort(names.begin(), names.end(), NaturalLess);
  std::vector<std::string> paths;
  for (const std::string& name : names) paths.push_back((dir / name).string());
  return paths;
}

std::vector<size_t> PairMasks(const CameraSet& cameras, const std::vector<std::string>& masks,
                              const std::string& source, std::string* pairing,
                              bool allow_unmatched) {
  const size_t none = std::numeric_limits<size_t>::max();
  const size_t n = cameras.cameras.size();
  std::multimap<std::string, size_t> by_stem;
  for (size_t m = 0; m < masks.size(); ++m) {
    by_stem.emplace(fs::path(masks[m]).stem().string(), m);
  }
  std::vector<size_t> pairs(n, none);
  std::vector<size_t> unmatched;
  std::set<size_t> used;
  bool by_stem_ok = true;
  bool ambiguous = false;
  std::vector<size_t> named(n, none);  // the one mask of a camera's name
  for (size_t i = 0; i < n; ++i) {
    const Camera& camera = cameras.cameras[i];
    std::set<std::string> keys;
    if (!camera.image.empty()) keys.insert(fs::path(camera.image).stem().string());
    if (!camera.name.empty()) {
      keys.insert(camera.name);
      keys.insert(fs::path(camera.name).stem().string());
    }
    std::set<size_t> found;
    for (const std::string& key : keys) {
      const auto [begin, end] = by_stem.equal_range(key);
      for (auto it = begin; it != end; ++it) found.insert(it->second);
    }
    if (found.size() == 1) named[i] = *found.begin();
    if (found.size() == 1 && !used.count(*found.begin())) {
      pairs[i] = *found.begin();
      used.insert(pairs[i]);
    } else {
      by_stem_ok = false;
      if (found.empty()) {
        unmatched.push_back(i);
      } else {
        ambiguous = true;
      }
    }
  }
  if (by_stem_ok) {
    if (pairing) *pairing = "by name stem";
    return pairs;
  }
  // In order, unless that gives a camera another mask than the one of its
  // name (a mask missing and an extra one: the order would shift).
  size_t contradiction = none;
  for (size_t i = 0; i < n && contradiction == none; ++i) {
    if (named[i] != none && named[i] != i) contradiction = i;
  }
  if (masks.size() == n && contradiction == none) {
    for (size_t i = 0; i < n; ++i) pairs[i] = i;
    if (pairing) *pairing = "by order";
    return pairs;
  }
  if (allow_unmatched && !ambiguous && unmatched.size() < n) {
    if (pairing) *pairing = "by name stem";
    return pairs;  // the unmatched cameras without a mask
  }
  std::string message = source + ": --masks: " + std::to_string(masks.size()) + " masks for " +
                        std::to_string(n) + " cameras, and ";
  if (masks.size() == n) {
    message += "in order " + CameraText(contradiction, cameras.cameras[contradiction]) +
               " would take " + fs::path(masks[contradiction]).filename().string() +
               " though " + fs::path(masks[named[contradiction]]).filename().string() +
               " has its name; ";
  }
  if (unmatched.empty()) {
    message += "several cameras' names match the same masks";
  } else if (unmatched.size() == n) {
    message += "no camera's image or name has the stem of a mask";
  } else {
    message += std::to_string(unmatched.size()) + " of the cameras match no mask by name (";
    for (size_t k = 0; k < unmatched.size() && k < 8; ++k) {
      message += (k ? ", " : "") + CameraText(unmatched[k], cameras.cameras[unmatched[k]]);
    }
    if (unmatched.size() > 8) message += ", ...";
    message += ")";
  }
  throw std::invalid_argument(message +
                              ": masks pair with cameras by name stem (cam03.jpg and cam03.png) "
                              "or, as many as the cameras, in order");
}

bool SilhouetteSetReadOptions::Check(std::string* why) const {
  if (!mask.Check(why)) return false;
  if (max_image_pixels <= 0) {
    if (why) *why = "max_image_pixels must be > 0, got " + std::to_string(max_image_pixels);
    return false;
  }
  if (dilate_pixels < 0 || dilate_pixels > 1000 || erode_pixels < 0 || erode_pixels > 1000) {
    if (why) {
      *why = "dilate_pixels and erode_pixels must be in 0..1000, got " +
             std::to_string(dilate_pixels) + " and " + std::to_string(erode_pixels);
    }
    return false;
  }
  return true;
}

std::vector<std::string> SilhouetteSetImages(const std::string& dir_or_camera_file,
                                             const SilhouetteSetReadOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("silhouette set options: " + why);
  SilhouetteSet set = ReadSetCameras(dir_or_camera_file, options.cameras);
  return MaskPaths(&set, options, /*strict=*/true);
}

SilhouetteSet ReadSilhouetteSet(const std::string& dir_or_camera_file,
                                const SilhouetteSetReadOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("silhouette set options: " + why);
  SilhouetteSet set = ReadSetCameras(dir_or_camera_file, options.cameras);
  const std::vector<std::string> paths = MaskPaths(&set, options, /*strict=*/false);
  std::vector<bool> drop(paths.size(), false);
  set.masks.resize(paths.size());
  set.thresholds.resize(paths.size());
  for (size_t i = 0; i < paths.size(); ++i) {
    set.view_indices.push_back(static_cast<int>(i));
    set.images.push_back(paths[i]);
    std::string hint;
    const std::string reason =
        ReadView(&set, i, paths[i], options, &set.masks[i], &set.thresholds[i], &hint);
    if (reason.empty()) continue;
    if (!options.skip_bad_views) {
      throw std::invalid_argument(CameraLabelOf(set, i) + ": " + reason + " (" +
                                  (hint.empty() ? "" : hint + "; ") +
                                  "--skip-bad-views leaves such a view out)");
    }
    drop[i] = true;
    set.skipped.push_back(
        {static_cast<int>(i), set.cameras.cameras[i].name, paths[i], reason});
  }
  KeepViews(&set, drop);
  RequireEnoughViews(set);
  return set;
}

SilhouetteSet ReadSilhouetteSet(const std::string& dir_or_camera_file,
                                const MaskReadOptions& options) {
  SilhouetteSetReadOptions read;
  read.mask = options;
  return ReadSilhouetteSet(dir_or_camera_file, read);
}

void LeaveOutViewsOutsideTheOthersCones(SilhouetteSet* set, const HullOptions& hull, bool skip) {
  if (set->masks.size() < 3) return;
  const std::vector<ViewConeCheck> checks = CheckViewCones(set->cameras, set->masks, hull);
  std::vector<bool> drop(set->masks.size(), false);
  bool any = false;
  for (size_t v = 0; v < checks.size() && v < set->masks.size(); ++v) {
    if (checks[v].meets_others) continue;
    const int index = v < set->view_indices.size() ? set->view_indices[v] : static_cast<int>(v);
    const std::string reason =
        checks[v].problem.empty()
            ? std::string("its silhouette's cone shares no volume with the other views'")
            : checks[v].problem;
    if (!skip) {
      throw std::invalid_argument(set->camera_file + ": " +
                                  CameraText(index, set->cameras.cameras[v]) + ": " + reason +
                                  " (poseinit cameras check shows it; --skip-bad-views leaves "
                                  "such a view out)");
    }
    drop[v] = true;
    any = true;
    set->skipped.push_back({index, set->cameras.cameras[v].name,
                            v < set->images.size() ? set->images[v] : std::string(), reason});
  }
  if (!any) return;
  std::sort(set->skipped.begin(), set->skipped.end(),
            [](const SkippedView& a, const SkippedView& b) { return a.index < b.index; });
  KeepViews(set, drop);
  RequireEnoughViews(*set);
}

std::string ThresholdSummary(const SilhouetteSet& set) {
  if (set.thresholds.empty()) return "";
  int given = 0, binary = 0, otsu = 0, low = 255, high = -1;
  for (const MaskReadInfo& info : set.thresholds) {
    if (info.source == "otsu") {
      ++otsu;
      low = std::min(low, info.threshold);
      high = std::max(high, info.threshold);
    } else if (info.source == "binary") {
      ++binary;
    } else {
      ++given;
    }
  }
  if (given > 0) return "threshold " + std::to_string(set.thresholds[0].threshold) + " (given)";
  if (otsu == 0) return "threshold 0 (binary masks)";
  std::string text = "threshold: Otsu, " + std::to_string(low) +
                     (low == high ? "" : ".." + std::to_string(high)) + " over " +
                     std::to_string(otsu) + (otsu == 1 ? " view" : " views");
  if (binary > 0) text += "; 0 (binary) for " + std::to_string(binary);
  return text;
}

SilhouetteSetRecord RecordOf(const SilhouetteSet& set, const SilhouetteSetReadOptions& options) {
  SilhouetteSetRecord record;
  record.camera_file = set.camera_file;
  record.num_cameras = set.num_cameras;
  record.view_indices = set.view_indices;
  record.images = set.images;
  record.thresholds = set.thresholds;
  record.skipped = set.skipped;
  record.pairing = set.pairing;
  record.threshold_summary = ThresholdSummary(set);
  record.options = options;
  return record;
}

std::string SkippedViewWarnings(const std::string& camera_file,
                                const std::vector<SkippedView>& skipped) {
  std::string lines;
  for (const SkippedView& view : skipped) {
    lines += "warning: " + camera_file + ": camera #" + std::to_string(view.index) +
             (view.name.empty() ? "" : " (" + view.name + ")") + ": " + view.reason +
             "; view left out\n";
  }
  return lines;
}

}  // namespace poseinit

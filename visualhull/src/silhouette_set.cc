// Copyright poseinit authors.
#include "poseinit/visualhull/silhouette_set.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "poseinit/visualhull/camera_io.h"
#include "poseinit/visualhull/render.h"

namespace poseinit {
namespace {

std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

}  // namespace

namespace fs = std::filesystem;

namespace {

std::string CameraLabelOf(const SilhouetteSet& set, size_t i) {
  const Camera& camera = set.cameras.cameras[i];
  return set.camera_file + ": camera #" + std::to_string(i) +
         (camera.name.empty() ? "" : " (" + camera.name + ")");
}

// The camera file of `dir_or_camera_file` and its cameras.
SilhouetteSet ReadSetCameras(const std::string& dir_or_camera_file) {
  std::error_code error;
  SilhouetteSet set;
  set.camera_file = fs::is_directory(dir_or_camera_file, error)
                        ? FindCameraFile(dir_or_camera_file)
                        : dir_or_camera_file;
  set.cameras = ReadCameraSet(set.camera_file);
  if (set.cameras.cameras.empty()) {
    throw std::invalid_argument(set.camera_file + ": no cameras");
  }
  return set;
}

// The image path of camera i; with `confine`, refused unless it resolves
// inside the camera file's folder.
std::string SetImagePath(const SilhouetteSet& set, size_t i, bool confine) {
  const Camera& camera = set.cameras.cameras[i];
  const std::string label = CameraLabelOf(set, i);
  if (camera.image.empty()) {
    throw std::invalid_argument(label + ": no image (every camera of a silhouette set "
                                        "needs its silhouette)");
  }
  const std::string path = set.cameras.ImagePath(camera);
  if (confine) {
    std::error_code error;
    const fs::path folder_of = fs::path(set.camera_file).parent_path();
    const fs::path folder = fs::weakly_canonical(
        fs::absolute(folder_of.empty() ? fs::path(".") : folder_of, error), error);
    const fs::path resolved = fs::weakly_canonical(fs::absolute(path, error), error);
    const fs::path relative = resolved.lexically_relative(folder);
    const std::string first = relative.empty() ? std::string("..") : relative.begin()->string();
    if (error || first == ".." || relative.is_absolute()) {
      throw std::invalid_argument(label + ": image " + camera.image + " resolves to " +
                                  resolved.string() + ", outside the camera file's folder " +
                                  folder.string() + " (refused by --confine)");
    }
  }
  return path;
}

}  // namespace

bool SilhouetteSetReadOptions::Check(std::string* why) const {
  if (!mask.Check(why)) return false;
  if (max_image_pixels <= 0) {
    if (why) *why = "max_image_pixels must be > 0, got " + std::to_string(max_image_pixels);
    return false;
  }
  return true;
}

std::vector<std::string> SilhouetteSetImages(const std::string& dir_or_camera_file,
                                             const SilhouetteSetReadOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("silhouette set options: " + why);
  const SilhouetteSet set = ReadSetCameras(dir_or_camera_file);
  std::vector<std::string> paths;
  for (size_t i = 0; i < set.cameras.cameras.size(); ++i) {
    paths.push_back(SetImagePath(set, i, options.confine_to_folder));
  }
  return paths;
}

SilhouetteSet ReadSilhouetteSet(const std::string& dir_or_camera_file,
                                const SilhouetteSetReadOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("silhouette set options: " + why);
  SilhouetteSet set = ReadSetCameras(dir_or_camera_file);
  for (size_t i = 0; i < set.cameras.cameras.size(); ++i) {
    const Camera& camera = set.cameras.cameras[i];
    const std::string label = CameraLabelOf(set, i);
    const std::string path = SetImagePath(set, i, options.confine_to_folder);
    ImageHeader header;
    try {
      header = CheckImageFile(path, options.max_image_pixels);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(label + ": image " + e.what());
    }
    if (!header.format.empty() &&
        (header.width != camera.width || header.height != camera.height)) {
      throw std::invalid_argument(label + ": image " + path + " is " +
                                  std::to_string(header.width) + "x" +
                                  std::to_string(header.height) +
                                  " pixels but the camera's is " +
                                  SizeText(camera.width, camera.height));
    }
    Mask mask;
    try {
      mask = ReadMask(path, options.mask);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(label + ": image " + e.what());
    }
    if (mask.width != camera.width || mask.height != camera.height) {
      throw std::invalid_argument(label + ": image " + path + " is " +
                                  SizeText(mask.width, mask.height) +
                                  " pixels but the camera's is " +
                                  SizeText(camera.width, camera.height));
    }
    set.masks.push_back(std::move(mask));
  }
  return set;
}

SilhouetteSet ReadSilhouetteSet(const std::string& dir_or_camera_file,
                                const MaskReadOptions& options) {
  SilhouetteSetReadOptions read;
  read.mask = options;
  return ReadSilhouetteSet(dir_or_camera_file, read);
}

}  // namespace poseinit

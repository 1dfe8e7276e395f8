// Copyright poseinit authors. A silhouette set: a camera file and the mask
// of every camera, as `poseinit render` writes them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "poseinit/visualhull/camera.h"
#include "poseinit/visualhull/camera_io.h"
#include "poseinit/visualhull/silhouette.h"

namespace poseinit {

/// Cameras and their silhouettes, masks[i] for cameras.cameras[i].
struct SilhouetteSet {
  CameraSet cameras;
  std::vector<Mask> masks;
  /// The camera file read.
  std::string camera_file;
};

/// Reads a silhouette set: `dir_or_camera_file` is a folder (its camera
/// file found by FindCameraFile) or a camera file (any format ReadCameraSet
/// reads); every camera's image is read with ReadMask(options), relative
/// paths against the camera file's folder. Throws std::invalid_argument
/// naming the camera file, the camera ("camera #3 (cam03)") and the image
/// when: the camera file cannot be read (ReadCameraSet's errors); it has no
/// camera; a camera has no image; an image file is missing or not an image;
/// an image's size differs from the camera's (both sizes given).
SilhouetteSet ReadSilhouetteSet(const std::string& dir_or_camera_file,
                                const MaskReadOptions& options = MaskReadOptions());

/// How ReadSilhouetteSet reads a set.
struct SilhouetteSetReadOptions {
  /// How each image becomes a mask.
  MaskReadOptions mask;
  /// Most pixels of one image (> 0), checked from its header before it is
  /// decoded (CheckImageFile); `--max-image-pixels`.
  int64_t max_image_pixels = kDefaultMaxImagePixels;
  /// For services reading uploaded sets (`--confine`): refuse every image
  /// whose path, resolved (canonical, symbolic links followed), lies
  /// outside the camera file's folder ("../../etc/passwd", "/etc/shadow").
  bool confine_to_folder = false;

  /// False, with the reason, when a field is out of range.
  bool Check(std::string* why = nullptr) const;
};

/// ReadSilhouetteSet with every option: each image is checked by
/// CheckImageFile (a regular file, its header's size within
/// max_image_pixels and equal to the camera's) before it is decoded, and
/// confined with confine_to_folder. (An empty silhouette reads;
/// CarveVisualHull names its view and image.)
SilhouetteSet ReadSilhouetteSet(const std::string& dir_or_camera_file,
                                const SilhouetteSetReadOptions& options);

/// The image of every camera of a silhouette set, resolved, without
/// reading the images: what ReadSilhouetteSet would read. With
/// options.confine_to_folder, throws as ReadSilhouetteSet does for an image
/// outside the camera file's folder; and for a camera without an image.
/// (For commands that read the set through another function, to refuse it
/// early.)
std::vector<std::string> SilhouetteSetImages(const std::string& dir_or_camera_file,
                                             const SilhouetteSetReadOptions& options);

}  // namespace poseinit

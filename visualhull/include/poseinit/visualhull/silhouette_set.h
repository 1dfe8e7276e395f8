// Copyright poseinit authors. A silhouette set: a camera file and the mask
// of every camera, as `poseinit render` writes them.
#pragma once

#include <string>
#include <vector>

#include "poseinit/visualhull/camera.h"
#include "poseinit/visualhull/silhouette.h"

namespace poseinit {

/// Cameras and their silhouettes, masks[i] for cameras.cameras[i].
struct SilhouetteSet {
  CameraSet cameras;
  std::vector<Mask> masks;
  /// The camera file read.
  std::string camera_file;
};

/// The camera file of a silhouette-set folder: `cameras.yaml` when present,
/// else the only `*.yaml` / `*.yml`, else the only `*_par.txt` (Middlebury).
/// Throws std::invalid_argument("<dir>: ...") when the folder does not exist,
/// has none of these, or has several candidates of the first kind found
/// (naming them).
std::string FindCameraFile(const std::string& dir);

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

}  // namespace poseinit

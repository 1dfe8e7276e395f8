// Copyright poseinit authors. A silhouette set: a camera file and the mask
// of every camera, as `poseinit render` writes them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "poseinit/visualhull/camera.h"
#include "poseinit/visualhull/camera_io.h"
#include "poseinit/visualhull/hull.h"
#include "poseinit/visualhull/silhouette.h"

namespace poseinit {

/// A view left out of a silhouette set (SilhouetteSetReadOptions::
/// skip_bad_views).
struct SkippedView {
  /// The camera's index in the camera file, and its name.
  int index = 0;
  std::string name;
  /// Its mask's path ("" when it has none).
  std::string image;
  /// Why, in one phrase ("image cam03.png: no such file").
  std::string reason;
};

/// Cameras and their silhouettes, masks[i] for cameras.cameras[i].
struct SilhouetteSet {
  CameraSet cameras;
  std::vector<Mask> masks;
  /// The camera file read.
  std::string camera_file;
  /// Per view kept (as masks): the index of its camera in the camera file,
  /// its mask's path and how it was thresholded. Empty for sets made in
  /// code (then view i is camera i).
  std::vector<int> view_indices;
  std::vector<std::string> images;
  std::vector<MaskReadInfo> thresholds;
  /// The views left out, in camera order (empty unless skip_bad_views).
  std::vector<SkippedView> skipped;
  /// How masks were found: "camera images" (each camera's image), "by name
  /// stem" or "by order" (SilhouetteSetReadOptions::masks), or "by name stem
  /// beside the camera file" (without masks, for cameras whose image is
  /// missing or unnamed: the one image beside the camera file with the stem
  /// of the camera's image or name, "david_00.jpg" -> "david_00.pgm").
  std::string pairing = "camera images";
  /// The cameras in the camera file.
  int num_cameras = 0;
};

/// The masks that `masks` names: a folder (its image files: .png, .pgm,
/// .pbm, .pnm, .ppm, .jpg, .jpeg, .tif, .tiff, .bmp, .webp, any case) or a
/// glob (fnmatch on the file names of its folder: "sil/*_mask.png"), sorted
/// by name with digit runs compared by value (sil_2 before sil_10).
/// Throws std::invalid_argument naming `masks` when the folder does not
/// exist or nothing matches.
std::vector<std::string> ListMasks(const std::string& masks);

/// Which mask (an index into `masks`, as ListMasks returns them) belongs to
/// each camera, and how: "by name stem" when every camera's image stem, or
/// its name, equals the stem of exactly one mask, each mask used at most
/// once (cam03.jpg and cam03.png); else "by order" when there are as many
/// masks as cameras (david_00.jpg and sil_00.png). Throws
/// std::invalid_argument("<source>: ...") naming both counts and the
/// cameras no mask matches by name otherwise; but with `allow_unmatched`
/// (skip_bad_views), when some cameras match one mask each and the others
/// none, "by name stem" with SIZE_MAX for the cameras without a mask.
std::vector<size_t> PairMasks(const CameraSet& cameras, const std::vector<std::string>& masks,
                              const std::string& source, std::string* pairing,
                              bool allow_unmatched = false);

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
  /// The masks, apart from the cameras (`--masks`): a folder or a glob (see
  /// ListMasks), paired with the cameras by PairMasks; "": each camera's
  /// image.
  std::string masks;
  /// How the camera file is read (`--camera-format`, `--image-size`);
  /// allow_unknown_size is always set: a camera without a size takes its
  /// mask's.
  CameraReadOptions cameras;
  /// Each mask is dilated, then eroded, by this many pixels (DilateErodeMask;
  /// `--dilate`, `--erode`), in [0, 1000].
  int dilate_pixels = 0;
  int erode_pixels = 0;
  /// Leave out a view whose mask is missing, unreadable, of the wrong size
  /// or empty (no foreground pixel after the clean-up), recorded in
  /// SilhouetteSet::skipped, instead of throwing (`--skip-bad-views`); the
  /// set still fails when fewer than 3 views are left.
  bool skip_bad_views = false;
  /// Most pixels of one image (> 0), checked from its header before it is
  /// decoded (CheckImageFile); `--max-image-pixels`.
  int64_t max_image_pixels = kDefaultMaxImagePixels;
  /// For services reading uploaded sets (`--confine`): refuse every image
  /// whose path, resolved (canonical, symbolic links followed), lies
  /// outside the camera file's folder ("../../etc/passwd", "/etc/shadow"),
  /// or with `masks`, outside the masks' folder.
  bool confine_to_folder = false;

  /// False, with the reason, when a field is out of range.
  bool Check(std::string* why = nullptr) const;
};

/// Fewest views a set keeps when views are left out (skip_bad_views).
constexpr int kMinViewsLeft = 3;

/// ReadSilhouetteSet with every option. Cameras are read with
/// options.cameras (allow_unknown_size set); each mask is the camera's
/// image (when that is unnamed or missing, the one image beside the camera
/// file with its stem, if there is exactly one) or, with options.masks, the
/// one PairMasks gives it. Each image is
/// checked by CheckImageFile (a regular file, its header's size within
/// max_image_pixels and equal to the camera's) before it is decoded, and
/// confined with confine_to_folder; a camera without a size takes its
/// mask's and is checked then (Camera::Check). Then each mask is cleaned
/// (dilate_pixels, erode_pixels) and must have a foreground pixel. A view
/// that fails one of these is an error naming the camera file, the camera
/// and the image, which mentions --skip-bad-views; with skip_bad_views it
/// is left out (SilhouetteSet::skipped) and the set fails only when views
/// were left out and fewer than kMinViewsLeft remain (or none).
SilhouetteSet ReadSilhouetteSet(const std::string& dir_or_camera_file,
                                const SilhouetteSetReadOptions& options);

/// Leaves out the views of `set` whose silhouette cone shares no volume
/// with the other views' (CheckViewCones with `hull`'s outside and bbox),
/// recorded in set->skipped; throws std::invalid_argument naming the first
/// such view (and `poseinit cameras check` and --skip-bad-views) unless
/// `skip`, or when fewer than kMinViewsLeft views would remain. Does
/// nothing for fewer than 3 views.
void LeaveOutViewsOutsideTheOthersCones(SilhouetteSet* set, const HullOptions& hull, bool skip);

/// What a set read from files says of itself, without its masks (for
/// labels.json).
struct SilhouetteSetRecord {
  std::string camera_file;
  int num_cameras = 0;
  /// Per view kept: its camera's index, its mask's path, its threshold.
  std::vector<int> view_indices;
  std::vector<std::string> images;
  std::vector<MaskReadInfo> thresholds;
  std::vector<SkippedView> skipped;
  std::string pairing;
  /// ThresholdSummary.
  std::string threshold_summary;
  /// The options it was read with.
  SilhouetteSetReadOptions options;
};

/// The record of `set`, read with `options`.
SilhouetteSetRecord RecordOf(const SilhouetteSet& set, const SilhouetteSetReadOptions& options);

/// One line on the thresholds used: "threshold 127 (given)", "threshold 0
/// (binary masks)", "threshold: Otsu, 37..52 over 16 views", or a mix
/// ("threshold: Otsu, 37..52 over 12 views; 0 (binary) for 4"); "" for a
/// set made in code.
std::string ThresholdSummary(const SilhouetteSet& set);

/// The lines a command prints to stderr for the views left out: "warning:
/// CAMERA_FILE: camera #3 (cam03): REASON; view left out\n" each.
std::string SkippedViewWarnings(const std::string& camera_file,
                                const std::vector<SkippedView>& skipped);

/// The image of every camera of a silhouette set, resolved, without
/// reading the images: what ReadSilhouetteSet would read. With
/// options.confine_to_folder, throws as ReadSilhouetteSet does for an image
/// outside the camera file's folder; and for a camera without an image.
/// (For commands that read the set through another function, to refuse it
/// early.)
std::vector<std::string> SilhouetteSetImages(const std::string& dir_or_camera_file,
                                             const SilhouetteSetReadOptions& options);

}  // namespace poseinit

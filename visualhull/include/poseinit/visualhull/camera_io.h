// Copyright poseinit authors. Reading and writing camera sets.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>

#include "poseinit/visualhull/camera.h"

namespace poseinit {

/// The camera file formats ReadCameraSet reads (`--camera-format`).
enum class CameraFormat {
  /// Chosen from the file's content (and name where the content allows two).
  kAuto,
  /// poseinit's YAML / XML (OpenCV FileStorage), with or without `%YAML:1.0`.
  kPoseinit,
  /// Middlebury `*_par.txt`: count, then `name` + 21 numbers (K, R, t).
  kMiddlebury,
  /// poseinit's projection-matrix blocks: `name width height [image]` then
  /// three rows of four numbers.
  kMatrixBlocks,
  /// Projection-matrix lists: count, then `name` + 12 numbers (P row-major).
  kProjectionList,
  /// COLMAP sparse model: a folder with cameras + images (.txt or .bin).
  kColmap,
  /// OpenCV calibration files (camera_matrix, distortion_coefficients, ...).
  kOpenCv,
  /// anipose / Pose2Sim calibration TOML.
  kToml,
};

/// "auto", "poseinit", "middlebury", "matrices", "projections", "colmap",
/// "opencv", "toml".
std::string ToString(CameraFormat format);
/// The format named `name` (ToString's names); false when there is none.
bool ParseCameraFormat(const std::string& name, CameraFormat* format);

/// How ReadCameraSet reads a file.
struct CameraReadOptions {
  CameraFormat format = CameraFormat::kAuto;
  /// Formats that carry no image size (projection-matrix lists, ...) take
  /// it from the camera's image beside the file; when that is missing,
  /// from here when set (`--image-size WxH`).
  std::optional<std::pair<int, int>> image_size;
  /// When no size can be found: true leaves width = height = 0 (and skips
  /// the checks that need the size) for the caller to fill from the
  /// camera's mask and check then (ReadSilhouetteSet does); false throws.
  bool allow_unknown_size = false;
};

/// Reads a camera set from `path`, in `options.format`, or (kAuto) in the
/// format its content shows (its name only breaks ties: `_par.txt`,
/// `cameras.txt`, `.toml`, ...). base_dir is the file's folder (a COLMAP
/// model's: its folder). Every camera is checked with Camera::Check (but for
/// a size left unknown, see allow_unknown_size). All formats, detection
/// rules and conventions (x_camera = R x_world + t, pixel (0, 0) the centre
/// of the top-left pixel, unless said):
/// - kPoseinit: YAML or XML (OpenCV FileStorage) with `schema_version: 1`,
///   an optional `up` of 3 numbers, and `cameras`, a sequence of maps with
///   `name` and `image` (optional strings), `width` and `height`
///   (integers), `K` (3x3, no skew, K(2,2) = 1), `distortion` (optional, up
///   to 8 numbers), `R` (3x3 camera_from_world rotation) and `t` (3x1); K,
///   R, t are flat row-major sequences or opencv-matrix maps. The YAML may
///   start with OpenCV's `%YAML:1.0`, a standard `%YAML 1.0/1.1/1.2`, a
///   `---`, or nothing (line numbers in messages are the file's own).
///   Detected: a first character '<' (XML), `%YAML`/`---`, or `key: value`
///   text; a YAML/XML file without schema_version but with camera_matrix /
///   K / M1 is read as kOpenCv.
/// - kMiddlebury: "N", then N lines "name k11..k33 r11..r33 t1 t2 t3" (22
///   fields). Detected: a count line followed by a line of 22 fields (or a
///   `_par.txt` name). The name is the image: its size is read from it
///   (see image sizes below).
/// - kProjectionList (ETH / Oxford visual-hull exercises): "N", then N lines
///   "name p11 p12 p13 p14 p21 ... p34" (13 fields), P = s K [R | t] up to
///   scale and sign (decomposed by CameraFromProjectionMatrix). Detected: a
///   count line followed by a line of 13 fields.
/// - kMatrixBlocks: per camera "name width height [image]" then 3 rows of 4
///   numbers (P); '#' comments. Detected: a first line of 3 or 4 fields with
///   integers second and third.
/// - kColmap: a COLMAP sparse model, text (cameras.txt + images.txt) or
///   binary (cameras.bin + images.bin, little endian); `path` is the model's
///   folder, a folder holding sparse/0 or sparse, or the model's cameras or
///   images file. Camera models SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL,
///   RADIAL, OPENCV (their k as OpenCV's k1 k2, p1 p2); others are refused
///   naming the camera and the model. Poses camera_from_world (qw qx qy qz,
///   tx ty tz). COLMAP puts the centre of the top-left pixel at (0.5, 0.5):
///   cx, cy are read as cx - 0.5, cy - 0.5. One camera per image, in the
///   order of the image ids; name and image are the image's name (image
///   relative to the first folder among the model's and its three parents,
///   each itself or its `images`, where the first image exists). Detected: a
///   folder with a model, a binary file, or a first line "id MODEL w h ...".
/// - kOpenCv: OpenCV calibration files, YAML or XML, as calibration.cpp and
///   stereoCalibrate users write them: per camera a map with camera_matrix
///   (or cameraMatrix, K, M1, M), optional distortion_coefficients (or
///   dist_coeffs, distCoeffs, D, D1, distortion; up to 14, those past 8 must
///   be 0), the pose camera_from_world as rvec + tvec (Rodrigues) or R + T
///   (R 3x3, or 3 numbers: Rodrigues), the size as image_width +
///   image_height, width + height or image_size / size [w, h], optional name
///   and image. Layouts: the file's top level is one camera (named after
///   the file); or holds maps, one per camera (named by their keys, in the
///   file's order); or a `cameras` sequence of them; or stereoCalibrate's
///   M1 D1 M2 D2 R T (camera 1 at the origin, camera 2 at R, T). `path` may
///   also be a folder of such files (*.yaml, *.yml, *.xml) or a glob
///   ("calib/cam*.yml"), read in name order. calibration.cpp's
///   extrinsic_parameters are the board's poses: a file without a camera
///   pose is an error.
/// - kToml (anipose, Pose2Sim): tables with `matrix` (3x3, in the file's
///   order; others such as [metadata] ignored) holding `name` (default: the
///   table's key), `size = [w, h]`, `matrix`, `distortions` (0 to 8: k1 k2
///   p1 p2 [k3]), `rotation` (Rodrigues, camera_from_world), `translation`,
///   optional `fisheye` (true is refused). Detected: a first line `[table]`
///   or `key = value`.
/// Image sizes of formats without them (Middlebury, projection lists,
/// OpenCV files without a size): the image `name` (or name + .png, .jpg,
/// .jpeg, .pgm, .ppm, .pbm, .tif, .tiff, .bmp) beside the file, which also
/// becomes the camera's image; else options.image_size; else with
/// options.allow_unknown_size width = height = 0; else an error naming the
/// camera that says to give --image-size WxH or the masks. All-zero
/// distortion from COLMAP, OpenCV and TOML files is read as none. An R that
/// is a rotation only to within 1e-4 is replaced by the nearest rotation.
/// Throws std::invalid_argument "<path>: camera #<index> (<name>)[, line
/// <n>]: <problem>" (or "<path>: <problem>" for the file as a whole): a
/// missing file, malformed content, a missing key, a wrong count, a
/// non-number, NaN, an unknown model, a truncated binary, a count larger
/// than the file can hold or than 10000 cameras, a camera that fails
/// Camera::Check, a skewed K.
CameraSet ReadCameraSet(const std::string& path, const CameraReadOptions& options);

/// ReadCameraSet with the default options (format chosen by content, sizes
/// required).
CameraSet ReadCameraSet(const std::string& path);

/// The camera file of a silhouette-set folder, the first kind found of:
/// `cameras.yaml`; the only `*.yaml` / `*.yml` (several, all OpenCV
/// calibration files and no `*.xml`: the folder itself, one camera a file); the only `*_par.txt`
/// (Middlebury); a COLMAP model in dir, dir/sparse/0 or dir/sparse (its
/// cameras.txt or cameras.bin); the only `*.toml`; the only `*.xml`; the
/// only projection-matrix list `*.txt`. Throws std::invalid_argument
/// ("<dir>: ...") when the folder does not exist, has none of these (the
/// message lists what is looked for, and names --camera-format and
/// `poseinit cameras convert`), or has several candidates of the first kind
/// found (naming them all).
std::string FindCameraFile(const std::string& dir);

/// Writes a camera set: `.yaml` / `.yml` as poseinit's YAML that both
/// OpenCV's FileStorage and standard YAML readers read (a `%YAML 1.1`
/// directive, which OpenCV accepts, instead of OpenCV's `%YAML:1.0`, which
/// is no YAML; K, R, t as flat row-major sequences instead of
/// `!!opencv-matrix` tags; strings double-quoted; reals always with a '.'),
/// `.xml` as OpenCV's XML; doubles with 17 significant digits so that
/// ReadCameraSet gives back exactly the same cameras. Image paths are
/// written as they are (relative ones are read back against the new file's
/// folder). base_dir is not written. Throws std::invalid_argument naming the
/// file when it cannot be written, has another extension, the set is empty,
/// a camera fails Camera::Check or a name or image holds a control
/// character.
void WriteCameraSet(const std::string& path, const CameraSet& cameras);
/// Writes the cameras in the plain projection-matrix text format that
/// ReadCameraSet reads from other `.txt` files (17 significant digits).
/// Throws std::invalid_argument naming the file when it cannot be written
/// or a camera cannot be expressed: distortion, a name or image with white
/// space (an empty name is written as "camera<index>").
void WriteProjectionMatrices(const std::string& path, const CameraSet& cameras);

/// A camera from a 3x4 projection matrix P = s K [R | t], s any non-zero
/// scale (RQ decomposition; the sign of P is chosen so that det(K R) > 0,
/// which puts points with camera z > 0 in front; K with positive diagonal
/// and K(2,2) = 1, R a rotation); `width` by `height` pixels. A skew of K is
/// dropped when it moves no pixel of the image by more than 0.01 px.
/// Throws std::invalid_argument (without a file name; readers add it) when
/// P is not finite, its left 3x3 block is singular, the skew is larger, or
/// the size is not positive.
Camera CameraFromProjectionMatrix(const Eigen::Matrix<double, 3, 4>& projection,
                                  int width, int height);

}  // namespace poseinit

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

/// ReadCameraSet with options (the one-argument form uses the defaults).
CameraSet ReadCameraSet(const std::string& path, const CameraReadOptions& options);

/// Reads a camera set. By the file:
/// - `.yaml`, `.yml`, `.xml`: poseinit's OpenCV FileStorage format (see the
///   README, "Camera sets"): `schema_version: 1`, an optional `up` of 3
///   numbers, and `cameras`, a sequence of maps with `name` and `image`
///   (optional strings), `width` and `height` (integers), `K` (3x3, no
///   skew, K(2,2) = 1), `distortion` (optional, up to 8 numbers), `R` (3x3
///   camera_from_world rotation) and `t` (3x1). K, R and t are
///   opencv-matrix entries or flat row-major sequences of numbers.
/// - `*_par.txt`, or any `.txt` whose first line is a single integer:
///   Middlebury ("N" then lines "name k11..k33 r11..r33 t1 t2 t3", P = K
///   [R | t]); image sizes are read from the named images beside the file,
///   which must exist; the name is also the camera's image.
/// - other `.txt`: plain 3x4 projection matrices (see the README): per
///   camera a line "name width height [image]" then three lines of four
///   numbers, P = K [R | t] up to scale and sign; lines starting with '#'
///   and blank lines are ignored. Decomposed by CameraFromProjectionMatrix.
/// An R that is a rotation only to within 1e-4 (files that print it with
/// few digits; the Middlebury dino's are orthonormal to 1.4e-6) is replaced
/// by the nearest rotation; an R that passes Camera::Check (1e-6) is kept
/// as written. base_dir is set to the file's folder. Throws std::invalid_argument
/// "<path>: camera #<index> (<name>)[, line <n>]: <problem>" (or
/// "<path>: <problem>" for the file as a whole): missing file, malformed
/// content, a missing key, a camera that fails Camera::Check (zero image
/// size, R not a rotation, ...), a missing Middlebury image, a skewed K.
CameraSet ReadCameraSet(const std::string& path);

/// The camera file of a silhouette-set folder: `cameras.yaml` when present,
/// else the only `*.yaml` / `*.yml`, else the only `*_par.txt` (Middlebury).
/// Throws std::invalid_argument("<dir>: ...") when the folder does not exist,
/// has none of these, or has several candidates of the first kind found
/// (naming them).
std::string FindCameraFile(const std::string& dir);

/// Writes a camera set in the YAML format (`.yaml` or `.yml`; `.xml` writes
/// the same in OpenCV's XML), doubles with 17 significant digits so that
/// ReadCameraSet gives back exactly the same cameras. Image paths are written
/// as they are (relative ones are read back against the new file's folder).
/// base_dir is not written. Throws std::invalid_argument naming the file
/// when it cannot be written, has another extension, the set is empty or a
/// camera fails Camera::Check.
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

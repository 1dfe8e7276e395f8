// Copyright poseinit authors. Private to camera_io.cc and camera_formats.cc:
// the helpers both use and the importers of camera_formats.cc.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "poseinit/visualhull/camera.h"
#include "poseinit/visualhull/camera_io.h"

namespace poseinit {
namespace camera_internal {

/// More cameras than this in one file are refused (before allocating).
constexpr size_t kMaxCameras = 10000;

/// `text` for a one-line message: control characters as '?', at most 80
/// characters (then "...").
std::string Printable(const std::string& text);
/// "camera #3 (cam03)" or "camera #3" (the name Printable).
std::string CameraLabel(size_t index, const std::string& name);
/// Throws std::invalid_argument("<path>: <problem>").
[[noreturn]] void Fail(const std::string& path, const std::string& problem);
std::string Lower(std::string s);
bool EndsWith(const std::string& s, const std::string& suffix);
/// Throws unless `path` is an existing regular file.
void RequireFile(const std::string& path);
/// The whole text file (at most 16 MB, no NUL byte, not blank).
std::string ReadCameraText(const std::string& path);
/// True for an integer token outside int's range.
bool IsLargeInteger(const std::string& token);
/// The folder of `path`.
std::string BaseDir(const std::string& path);
/// Throws "<path>: <where>: <why>" unless the camera passes Check().
void CheckCamera(const Camera& camera, const std::string& path, const std::string& where);
/// Replaces a matrix that is a rotation to within 1e-4 by the nearest one.
void SnapRotation(Eigen::Matrix3d* r);

/// A line of a text file that holds something, split at white space.
struct TextLine {
  int number = 0;  // 1-based
  std::vector<std::string> tokens;
};
/// The file's lines that hold something; with `comments`, without those
/// starting with '#'.
std::vector<TextLine> ReadTokenLines(const std::string& path, bool comments);
/// A finite double / an int, the whole token; false otherwise.
bool ParseDouble(const std::string& token, double* value);
bool ParseInt(const std::string& token, int* value);
/// tokens[index] as a finite number; throws naming `where`, the line and `what`.
double NumberAt(const TextLine& line, size_t index, const std::string& path,
                const std::string& where, const std::string& what);
/// The size of an image file; throws naming `path` and `where`.
void ImageSize(const std::string& image_path, const std::string& path, const std::string& where,
               int* width, int* height);
/// A camera from K (upper triangular, any positive scale), R, t; throws
/// std::invalid_argument without a file name.
Camera CameraFromKRt(Eigen::Matrix3d k, const Eigen::Matrix3d& r, const Eigen::Vector3d& t,
                     int width, int height);

/// CameraFromProjectionMatrix without Camera::Check (for a size still unknown).
Camera DecomposeProjectionMatrix(const Eigen::Matrix<double, 3, 4>& projection, int width,
                                 int height);
/// The image of a camera named `name` beside the file: `base_dir/name`, or
/// `name` + .png, .jpg, ...; empty when there is none.
std::string FindImage(const std::string& base_dir, const std::string& name);
/// The image size of a camera named `name` in a format without sizes: from
/// the image `base_dir/name` (or `name` + .png, .jpg, ... ) when it exists,
/// which also becomes *image; else options.image_size; else 0 x 0 with
/// options.allow_unknown_size; else throws "<path>: <where>: ...".
void ResolveImageSize(const std::string& base_dir, const std::string& name,
                      const std::string& path, const std::string& where,
                      const CameraReadOptions& options, int* width, int* height,
                      std::string* image);
/// CheckCamera, skipped for a camera whose size is unknown (0 x 0, left for
/// the caller to fill and check).
void CheckCameraUnlessUnsized(const Camera& camera, const std::string& path,
                              const std::string& where);

/// One camera's YAML problem; the reader prefixes the file and camera.
struct NodeError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// map[key], throws NodeError("<key>: missing") when absent.
cv::FileNode Required(const cv::FileNode& map, const std::string& key);
double ReadReal(const cv::FileNode& node, const std::string& key);
int ReadInt(const cv::FileNode& node, const std::string& key);
std::string ReadString(const cv::FileNode& node, const std::string& key);
/// A rows x cols matrix: an opencv-matrix or a flat row-major sequence.
Eigen::MatrixXd ReadMatrix(const cv::FileNode& node, const std::string& key, int rows, int cols);
/// Distortion coefficients: absent, a number, a sequence or a one-row matrix.
std::vector<double> ReadDistortion(const cv::FileNode& node, const std::string& key);

/// Opens a YAML or XML camera file with OpenCV (after the checks that keep
/// OpenCV's parser from hanging or crashing); *line_shift is the number of
/// lines prepended (the `%YAML:1.0` directive of a file without one).
void OpenStorage(const std::string& path, cv::FileStorage* storage, int* line_shift);
/// "malformed camera file: line N: ..." from OpenCV's exception.
std::string ParseProblem(const cv::Exception& e, int line_shift);

// Importers (camera_formats.cc).

/// Projection-matrix list: count, then per camera `name p11 ... p34`.
CameraSet ReadProjectionList(const std::string& path, const CameraReadOptions& options);
/// A COLMAP sparse model: `path` is its folder (or a folder holding
/// sparse/0 or sparse), or its cameras / images file (.txt or .bin).
CameraSet ReadColmap(const std::string& path, const CameraReadOptions& options);
/// The cameras file of the COLMAP model at `dir` (dir, dir/sparse/0,
/// dir/sparse; cameras.txt preferred to cameras.bin); empty when none.
std::string FindColmapModel(const std::string& dir);
/// OpenCV calibration files: a file (one camera, or maps / a `cameras`
/// sequence of cameras) or a folder of such files.
CameraSet ReadOpenCvCalibration(const std::string& path, const CameraReadOptions& options);
/// The OpenCV calibration cameras of an opened file.
CameraSet ReadOpenCvStorage(const std::string& path, const cv::FileStorage& storage,
                            int line_shift, const CameraReadOptions& options);
/// True when the opened file's top level looks like an OpenCV calibration
/// (a camera_matrix / K / M1 key, at the top or in its maps or sequence).
bool LooksLikeOpenCv(const cv::FileStorage& storage);
/// anipose / Pose2Sim calibration TOML.
CameraSet ReadToml(const std::string& path, const CameraReadOptions& options);
/// The format of a file or folder, from its content (its name for ties);
/// kAuto when none fits.
CameraFormat DetectCameraFormat(const std::string& path);

}  // namespace camera_internal
}  // namespace poseinit

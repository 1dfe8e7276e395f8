// Copyright poseinit authors. poseinit cameras convert: any camera file
// poseinit reads, written as poseinit's YAML (or XML).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>

#include "app_util.h"
#include "commands.h"
#include "poseinit/visualhull/camera_io.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;

// A camera's image path as seen from the folder `to` (relative paths stay
// relative, so that the written file finds the same images).
std::string Rebase(const std::string& image, const std::string& from, const std::string& to) {
  if (image.empty() || fs::path(image).is_absolute()) return image;
  const fs::path target = fs::absolute(fs::path(from) / image).lexically_normal();
  const fs::path base = fs::absolute(to.empty() ? fs::path(".") : fs::path(to)).lexically_normal();
  // Absolute when the two share nothing but the root ("../../../../data/a.png").
  const auto first = [](const fs::path& p) {
    auto it = p.begin();
    return it != p.end() && ++it != p.end() ? *it : fs::path();
  };
  const fs::path relative = target.lexically_relative(base);
  if (relative.empty() || first(target) != first(base)) return target.string();
  return relative.string();
}

// Reads IN: a camera file, or a folder (its camera file as a silhouette set's
// is found, else the folder itself: a COLMAP model or OpenCV calibration
// files).
CameraSet ReadInput(const std::string& in, const CameraReadOptions& options) {
  std::error_code error;
  if (options.format != CameraFormat::kAuto || !fs::is_directory(in, error)) {
    return ReadCameraSet(in, options);
  }
  std::string file;
  try {
    file = FindCameraFile(in);
  } catch (const std::invalid_argument& find_error) {
    try {
      return ReadCameraSet(in, options);
    } catch (const std::invalid_argument&) {
      throw find_error;
    }
  }
  return ReadCameraSet(file, options);
}

}  // namespace

int RunCamerasConvert(int argc, char** argv) {
  CLI::App app(
      "Reads a camera file of any format poseinit reads (poseinit YAML/XML, Middlebury "
      "*_par.txt, projection-matrix lists and blocks, COLMAP sparse models, OpenCV "
      "calibration files, anipose/Pose2Sim TOML; chosen from its content) and writes it as "
      "poseinit's YAML (.yaml/.yml; .xml: OpenCV XML), which OpenCV's FileStorage and "
      "standard YAML readers read. Prints one line per camera. Relative image paths are "
      "rewritten relative to the output file's folder.",
      argv[0]);
  std::string in;
  std::string out;
  CameraReadOptions options;
  app.add_option("IN", in,
                 "the camera file, or a folder: a COLMAP model (or a project with sparse/0), "
                 "OpenCV calibration files, or a silhouette folder (its camera file)")
      ->required();
  app.add_option("--out", out, "the poseinit camera set to write (.yaml, .yml or .xml)")
      ->required();
  AddCameraReadOptions(&app, &options,
                       "WIDTHxHEIGHT of the images, for formats without sizes whose images "
                       "are not beside the file (projection lists, Middlebury, OpenCV files "
                       "without image_width)");
  POSEINIT_PARSE(app, argc, argv);

  CameraSet cameras = ReadInput(in, options);
  const std::string out_dir = fs::path(out).parent_path().string();
  for (Camera& camera : cameras.cameras) {
    camera.image = Rebase(camera.image, cameras.base_dir, out_dir);
  }
  cameras.base_dir = out_dir;
  WriteCameraSet(out, cameras);
  for (size_t i = 0; i < cameras.cameras.size(); ++i) {
    const Camera& c = cameras.cameras[i];
    char line[512];
    std::snprintf(line, sizeof(line),
                  "%zu %s: %dx%d, f %.6g x %.6g px, centre (%.6g, %.6g)%s%s\n", i,
                  c.name.empty() ? "-" : c.name.c_str(), c.width, c.height, c.fx, c.fy, c.cx,
                  c.cy, c.distortion.empty() ? "" : ", distortion",
                  c.image.empty() ? "" : (", image " + c.image).c_str());
    std::cout << line;
  }
  std::cout << out << ": " << cameras.cameras.size() << " cameras from " << in << "\n";
  return 0;
}

}  // namespace poseinit

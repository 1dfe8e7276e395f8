// Copyright poseinit authors. poseinit rig: a ring of cameras as a camera set.
#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <regex>
#include <stdexcept>
#include <string>

#include "app_util.h"
#include "commands.h"
#include "poseinit/visualhull/camera_io.h"
#include "poseinit/visualhull/rig.h"

namespace poseinit {
namespace {

// "640x480" -> width, height (positive integers).
void ParseSize(const std::string& text, int* width, int* height) {
  static const std::regex kSize("([0-9]{1,6})[xX]([0-9]{1,6})");
  std::smatch match;
  if (!std::regex_match(text, match, kSize)) {
    throw std::invalid_argument("--size: '" + text +
                                "' is not WIDTHxHEIGHT in pixels (e.g. 640x480)");
  }
  *width = std::stoi(match[1].str());
  *height = std::stoi(match[2].str());
  if (*width <= 0 || *height <= 0) {
    throw std::invalid_argument("--size: '" + text + "': width and height must be positive");
  }
}


}  // namespace

int RunRig(int argc, char** argv) {
  CLI::App app(
      "Writes a ring of cameras looking at a subject, as a camera set YAML "
      "(images cam00.png, cam01.png, ... to be rendered by 'poseinit render'). "
      "Heights are along --up; the ring is centred on the vertical line "
      "through --target.",
      argv[0]);
  RigOptions options;
  std::string size = "640x480";
  std::string target = "0,0.9,0";
  std::string up = "0,1,0";
  std::string front;
  double top_distance = 0;
  std::string out_path;
  app.add_option("--cameras", options.cameras, "number of cameras on the ring")
      ->capture_default_str();
  app.add_option("--radius", options.radius,
                 "distance of the ring from the vertical through the target")
      ->capture_default_str();
  app.add_option("--height", options.height, "height of the ring cameras")
      ->capture_default_str();
  app.add_option("--size", size, "image size WIDTHxHEIGHT in pixels")->capture_default_str();
  app.add_option("--fov", options.fov_degrees, "horizontal field of view, degrees")
      ->capture_default_str();
  app.add_flag("--top", options.top, "add a camera above the target looking down");
  app.add_option("--top-distance", top_distance,
                 "distance of the top camera above the target (default: the ring "
                 "cameras' distance to the target)");
  app.add_option("--target", target, "the point the cameras look at, x,y,z")
      ->capture_default_str();
  app.add_option("--up", up, "the world's up direction, x,y,z")->capture_default_str();
  app.add_option("--front", front,
                 "direction from the target to camera 0, x,y,z (default: +Z, or -Y "
                 "when up is near Z)");
  app.add_option("--out", out_path, "the camera set to write (.yaml)")->required();
  POSEINIT_PARSE(app, argc, argv);

  ParseSize(size, &options.width, &options.height_px);
  options.target = ParseVector3("--target", target);
  options.up = ParseVector3("--up", up);
  if (!front.empty()) options.front = ParseVector3("--front", front);
  if (app.count("--top-distance") > 0) options.top_distance = top_distance;
  WriteCameraSet(out_path, MakeRing(options));
  return 0;
}

}  // namespace poseinit

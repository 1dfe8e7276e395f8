// Copyright poseinit authors. poseinit render MESH --cameras FILE --out DIR.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "app_util.h"
#include "commands.h"
#include "poseinit/visualhull/camera_io.h"
#include "poseinit/visualhull/mesh_io.h"
#include "poseinit/visualhull/noise.h"
#include "poseinit/visualhull/render.h"
#include "poseinit/visualhull/silhouette.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;

// The silhouette's file name for camera `index`: the file name of its
// `image` with the extension .png, or camNN.png.
std::string SilhouetteName(const Camera& camera, size_t index) {
  if (!camera.image.empty()) {
    fs::path name = fs::path(camera.image).filename();
    if (!name.empty() && name != "." && name != "..") {
      return name.replace_extension(".png").string();
    }
  }
  char name[32];
  std::snprintf(name, sizeof(name), "cam%02zu.png", index);
  return name;
}

}  // namespace

int RunRender(int argc, char** argv) {
  CLI::App app(
      "Renders the exact binary silhouettes of MESH (OBJ, OFF, PLY, STL or glTF) "
      "through every camera of a camera set, optionally with seeded "
      "segmentation noise. Writes one PNG per camera into OUT (named after the "
      "camera's image file, or camNN.png) and the camera set beside them, so "
      "that OUT is a complete silhouette set; prints the foreground pixels of "
      "each view.",
      argv[0]);
  std::string mesh_path;
  std::string cameras_path;
  std::string out_dir;
  std::string camera_file = "cameras.yaml";
  RenderOptions render;
  SilhouetteNoiseOptions noise;
  app.add_option("MESH", mesh_path, "the mesh (.obj, .off, .ply, .stl, .gltf, .glb)")->required();
  app.add_option("--cameras", cameras_path,
                 "camera set: poseinit YAML, Middlebury *_par.txt or 3x4 "
                 "matrices .txt")
      ->required();
  app.add_option("--out", out_dir, "folder of the silhouettes (created if missing)")
      ->required();
  MeshReadOptions mesh_read;
  AddMeshReadOptions(&app, &mesh_read);
  app.add_option("--camera-file", camera_file,
                 "name of the camera set written into OUT (.yaml, .yml or .xml)")
      ->capture_default_str();
  app.add_option("--erode", noise.erode_pixels,
                 "noise: erode the silhouettes' boundary by this many pixels")
      ->capture_default_str();
  app.add_option("--dilate", noise.dilate_pixels,
                 "noise: dilate the silhouettes' boundary by this many pixels")
      ->capture_default_str();
  app.add_option("--missed-tips", noise.missed_tips,
                 "noise: erase a disc at this many limb tips per view (the "
                 "foreground pixel farthest from the centroid, then the next "
                 "farthest beyond 4 radii of it, ...)")
      ->capture_default_str();
  app.add_option("--tip-radius", noise.tip_radius, "radius of a missed tip, pixels")
      ->capture_default_str();
  app.add_option("--holes", noise.num_holes,
                 "noise: erase this many discs at random foreground pixels per view")
      ->capture_default_str();
  app.add_option("--hole-radius", noise.hole_radius, "radius of a hole, pixels")
      ->capture_default_str();
  app.add_option("--salt-pepper", noise.salt_pepper,
                 "noise: flip each pixel with this probability, in [0, 1)")
      ->capture_default_str();
  app.add_option("--seed", noise.seed,
                 "seed of the noise (view i draws from std::mt19937 seeded with "
                 "{seed, i})")
      ->capture_default_str();
  app.add_option("--near", render.near,
                 "near plane: camera depth below which the mesh is clipped "
                 "away, in mesh units")
      ->capture_default_str();
  app.add_option("--threads", render.num_threads,
                 "views rendered in parallel (0: one per core)")
      ->capture_default_str();
  app.footer(
      "Noise is applied in this order: erosion or dilation, missed tips, holes, "
      "salt-and-pepper. Without noise options the silhouettes are exact: a pixel "
      "is foreground when its centre lies inside or on the projection of a "
      "triangle.");
  POSEINIT_PARSE(app, argc, argv);

  std::string why;
  if (!noise.Check(&why)) throw std::invalid_argument("noise options: " + why);
  if (!render.Check(&why)) throw std::invalid_argument(why);
  const std::string camera_ext = fs::path(camera_file).extension().string();
  if (camera_file.empty() || fs::path(camera_file).has_parent_path() ||
      (camera_ext != ".yaml" && camera_ext != ".yml" && camera_ext != ".xml")) {
    throw std::invalid_argument("--camera-file: '" + camera_file +
                                "' is not a file name ending in .yaml, .yml or .xml");
  }

  const TriangleMesh mesh = ReadMesh(mesh_path, mesh_read);
  CameraSet cameras = ReadCameraSet(cameras_path);
  if (cameras.cameras.empty()) {
    throw std::invalid_argument(cameras_path + ": no cameras");
  }
  std::set<std::string> names;
  for (size_t i = 0; i < cameras.cameras.size(); ++i) {
    Camera& camera = cameras.cameras[i];
    const std::string name = SilhouetteName(camera, i);
    if (name == camera_file || !names.insert(name).second) {
      throw std::invalid_argument(
          cameras_path + ": camera " + std::to_string(i) +
          (camera.name.empty() ? "" : " (" + camera.name + ")") +
          ": its silhouette " + name + " would overwrite another output file");
    }
    camera.image = name;
  }

  std::error_code error;
  fs::create_directories(out_dir, error);
  if (!fs::is_directory(out_dir)) {
    throw std::invalid_argument(out_dir + ": cannot create the output folder" +
                                (error ? " (" + error.message() + ")" : ""));
  }
  cameras.base_dir = out_dir;

  std::vector<Mask> masks = RenderSilhouettes(mesh, cameras, render);
  for (size_t i = 0; i < masks.size(); ++i) {
    if (!noise.IsNoiseFree()) {
      masks[i] = AddSilhouetteNoise(masks[i], noise, static_cast<uint32_t>(i));
    }
    const Camera& camera = cameras.cameras[i];
    WriteMask(cameras.ImagePath(camera), masks[i]);
    std::cout << camera.image << ": " << masks[i].CountForeground()
              << " foreground pixels of " << camera.width << "x" << camera.height
              << "\n";
  }
  const std::string written = (fs::path(out_dir) / camera_file).string();
  WriteCameraSet(written, cameras);
  std::cout << "wrote " << masks.size() << " silhouettes and " << written << "\n";
  return 0;
}

}  // namespace poseinit

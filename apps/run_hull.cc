// Copyright poseinit authors. poseinit hull VIEWS_DIR --out hull.ply.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "app_util.h"
#include "commands.h"
#include "poseinit/visualhull/hull.h"
#include "poseinit/visualhull/mesh_io.h"
#include "poseinit/visualhull/noise.h"
#include "poseinit/visualhull/silhouette_set.h"

namespace poseinit {

int RunHull(int argc, char** argv) {
  CLI::App app(
      "Carves the visual hull of a silhouette set (a camera file and one mask per "
      "camera, as 'poseinit render' writes them) into a voxel grid, coarse to fine "
      "on all cores, and writes its closed, 2-manifold, single-component surface "
      "(PLY, or OBJ / OFF / STL by extension). Prints the voxel counts, volumes and "
      "the time of each step.",
      argv[0]);
  std::string views_path;
  std::string out_path;
  HullOptions options;
  SilhouetteSetReadOptions read_options;
  MaskReadOptions& mask_options = read_options.mask;
  std::vector<double> bbox;
  std::string outside = ToString(options.outside);
  app.add_option("VIEWS_DIR", views_path,
                 "silhouette set: a folder (cameras.yaml, else the only *.yaml / "
                 "*.yml, else the only *_par.txt) or a camera file")
      ->required();
  app.add_option("--out", out_path, "the mesh to write (.ply, .obj, .off or .stl)")
      ->required();
  CLI::Option* resolution =
      app.add_option("--resolution", options.resolution,
                     "voxels along the longest side of the working volume")
          ->capture_default_str()
          ->check(CLI::Range(4, 2048));
  CLI::Option* voxel =
      app.add_option("--voxel", options.voxel_size,
                     "voxel edge length, in the cameras' units (instead of --resolution)")
          ->check(CLI::PositiveNumber);
  resolution->excludes(voxel);
  voxel->excludes(resolution);
  app.add_option("--bbox", bbox,
                 "working volume xmin,ymin,zmin,xmax,ymax,zmax (default: found from "
                 "the silhouettes)")
      ->delimiter(',')
      ->expected(6);
  app.add_option("--threshold", mask_options.threshold,
                 "a pixel is foreground when its value (largest channel) is greater "
                 "than this, 0..254")
      ->capture_default_str()
      ->check(CLI::Range(0, 254));
  AddSilhouetteNoiseOptions(&app, &options);
  int dilate = 0;
  int erode = 0;
  app.add_option("--dilate", dilate,
                 "clean the masks: dilate them by this many pixels (before --erode)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  app.add_option("--erode", erode, "clean the masks: then erode them by this many pixels")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  app.add_option("--outside", outside,
                 "a voxel projecting outside an image counts as 'empty' (subjects "
                 "inside every image) or 'occupied' (unknown: subjects leaving some "
                 "images)")
      ->capture_default_str();
  app.add_option("--min-views", options.min_views,
                 "with --outside occupied: images a voxel must project into")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--smooth", options.smoothing_iterations,
                 "Taubin smoothing iterations of the mesh")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  app.add_option("--max-vertices", options.max_vertices,
                 "most vertices of the mesh, for the skeleton stage (0: no bound, "
                 "extracted at the voxel size)")
      ->capture_default_str();
  app.add_option("--offset", options.surface_offset,
                 "the surface's distance outside the outermost occupied voxel centres, "
                 "in voxels (0.5: the voxels' faces; 1: half a voxel more, so that "
                 "the mesh contains the subject)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 4.0));
  app.add_option("--blur", options.blur_sigma,
                 "Gaussian blur of the field before extraction, sigma in voxels")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 3.0));
  app.add_option("--levels", options.block_levels,
                 "coarse to fine: blocks of 2^levels voxels are tested first (0: "
                 "every voxel on its own)")
      ->capture_default_str()
      ->check(CLI::Range(0, 10));
  app.add_option("--max-voxels", options.max_voxels,
                 "most voxels of the grid; a larger one is refused before it is allocated")
      ->capture_default_str()
      ->check(CLI::Range(int64_t{1000}, int64_t{2147483647}));
  app.add_option("--max-image-pixels", read_options.max_image_pixels,
                 "most pixels of one silhouette image, checked from its header")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_flag("--confine", read_options.confine_to_folder,
               "refuse images whose path resolves (symbolic links followed) outside the "
               "camera file's folder (for services reading uploaded sets)");
  app.add_option("--threads", options.num_threads, "threads (0: one per core)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  app.footer(
      "A voxel is occupied when its centre projects to a foreground pixel in every "
      "view. The mesh lies --offset voxels outside the outermost occupied voxel "
      "centres, keeps the largest component, and is extracted on a grid coarse "
      "enough for --max-vertices (finer if that would cut a thin part off). "
      "Middlebury's recipe for its dino: --threshold 48 --dilate 10 --erode 7 "
      "--outside occupied.");
  POSEINIT_PARSE(app, argc, argv);

  if (!ParseOutsidePolicy(outside, &options.outside)) {
    throw std::invalid_argument("--outside: '" + outside + "' is neither 'empty' nor 'occupied'");
  }
  if (!bbox.empty()) {
    options.bbox = Eigen::AlignedBox3d(Eigen::Vector3d(bbox[0], bbox[1], bbox[2]),
                                       Eigen::Vector3d(bbox[3], bbox[4], bbox[5]));
  }
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);
  std::string ext = std::filesystem::path(out_path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext != ".ply" && ext != ".obj" && ext != ".off" && ext != ".stl") {
    throw std::invalid_argument("--out: " + out_path +
                                ": the extension must be .ply, .obj, .off or .stl");
  }

  SilhouetteSet set = ReadSilhouetteSet(views_path, read_options);
  for (size_t i = 0; i < set.masks.size(); ++i) {
    if (dilate > 0) {
      SilhouetteNoiseOptions grow;
      grow.dilate_pixels = dilate;
      set.masks[i] = AddSilhouetteNoise(set.masks[i], grow);
    }
    if (erode > 0) {
      SilhouetteNoiseOptions shrink;
      shrink.erode_pixels = erode;
      set.masks[i] = AddSilhouetteNoise(set.masks[i], shrink);
    }
  }
  const HullResult hull = CarveVisualHull(set.cameras, set.masks, options);
  WriteMesh(out_path, hull.mesh);
  std::cout << set.camera_file << ": " << set.masks.size() << " views\n"
            << HullSummary(hull) << "wrote " << out_path << "\n";
  return 0;
}

}  // namespace poseinit

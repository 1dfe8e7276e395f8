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
  AddMaskAndVolumeOptions(&app, &read_options, &options);
  AddSilhouetteNoiseOptions(&app, &options);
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
  AddSilhouetteReadOptions(&app, &read_options);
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
  // Always checked (milliseconds): see LabelSilhouetteFolder.
  LeaveOutViewsOutsideTheOthersCones(&set, options, read_options.skip_bad_views);
  std::cerr << SkippedViewWarnings(set.camera_file, set.skipped);
  const HullResult hull = CarveVisualHull(set.cameras, set.masks, options);
  WriteMesh(out_path, hull.mesh);
  std::cout << SetSummaryLine(set, read_options) << HullSummary(hull) << "wrote " << out_path << "\n";
  return 0;
}

}  // namespace poseinit

// Copyright poseinit authors.
#include "app_util.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "poseinit/core/body_model.h"
#include "poseinit/core/file_write.h"
#include "poseinit/core/json_io.h"

namespace poseinit {

WeightedTree LoadPattern(const std::string& spec, double height, int max_vertices) {
  if (spec == "body") return BodyModel(height);
  return ReadTreeJson(spec, max_vertices);
}

std::string OneLineFailure(const CLI::App* app, const CLI::Error& error) {
  return app->get_name() + ": error: " + error.what() + "\n";
}

void AddMeshReadOptions(CLI::App* app, MeshReadOptions* options) {
  app->add_option("--max-mesh-vertices", options->max_vertices,
                  "most vertices of the mesh read; a file declaring more is refused")
      ->capture_default_str()
      ->check(CLI::Range(int64_t{3}, int64_t{2147483647}));
  app->add_option("--max-mesh-faces", options->max_faces,
                  "most triangles of the mesh read (polygons triangulated)")
      ->capture_default_str()
      ->check(CLI::Range(int64_t{1}, int64_t{2147483647}));
}

void AddSilhouetteNoiseOptions(CLI::App* app, HullOptions* hull) {
  app->add_option("--fill-holes", hull->fill_holes_area,
                  "fill holes of at most this many pixels in each silhouette (background "
                  "not connected to the image border: segmentation noise) before carving; "
                  "0: none")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  app->add_option("--max-misses", hull->max_misses,
                  "keep a voxel that at most this many views reject (0: the visual hull; 1 "
                  "survives a limb tip one silhouette missed)")
      ->capture_default_str()
      ->check(CLI::Range(0, 8));
}

void AddLabelHullOptions(CLI::App* app, HullOptions* hull) {
  AddSilhouetteNoiseOptions(app, hull);
  app->add_option("--hull-offset", hull->surface_offset,
                  "the hull's surface, in voxels outside the outermost occupied voxel "
                  "centres (0.5: the voxels' faces; 1: half a voxel more, better for "
                  "eroded, noisy silhouettes)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 4.0));
  app->add_option("--hull-noisy-offset", hull->noisy_surface_offset,
                  "the hull's surface offset when the silhouettes disagree (the surface "
                  "at --hull-offset, drawn back into the views, leaves more than 7% of "
                  "their foreground uncovered); 0: never")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 4.0));
}

Eigen::Vector3d ParseVector3(const std::string& option, const std::string& text) {
  const std::string message = option + ": '" + text + "' is not three numbers x,y,z";
  Eigen::Vector3d v;
  size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    const size_t comma = text.find(',', start);
    if ((i < 2) != (comma != std::string::npos)) throw std::invalid_argument(message);
    const std::string part =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    char* end = nullptr;
    errno = 0;
    v[i] = std::strtod(part.c_str(), &end);
    if (part.empty() || end != part.c_str() + part.size() || errno == ERANGE ||
        !std::isfinite(v[i])) {
      throw std::invalid_argument(message);
    }
    start = comma + 1;
  }
  return v;
}

void WriteText(const std::string& path, const std::string& text) {
  WriteFileBytes(path, text);
}

}  // namespace poseinit

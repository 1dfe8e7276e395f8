// Copyright poseinit authors.
#include "app_util.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <vector>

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

void AddCameraReadOptions(CLI::App* app, CameraReadOptions* cameras,
                          const std::string& image_size_help) {
  app->add_option_function<std::string>(
      "--camera-format",
      [cameras](const std::string& name) {
        if (!ParseCameraFormat(name, &cameras->format)) {
          throw CLI::ValidationError("--camera-format",
                                     "'" + name +
                                         "' is none of auto, poseinit, middlebury, matrices, "
                                         "projections, colmap, opencv, toml");
        }
      },
      "the camera file's format (auto: chosen from its content): auto, poseinit, "
      "middlebury, matrices, projections, colmap, opencv, toml");
  app->add_option_function<std::string>(
      "--image-size",
      [cameras](const std::string& text) {
        const size_t x = text.find_first_of("xX");
        int width = 0, height = 0;
        size_t used_w = 0, used_h = 0;
        try {
          if (x == std::string::npos) throw std::invalid_argument(text);
          width = std::stoi(text.substr(0, x), &used_w);
          height = std::stoi(text.substr(x + 1), &used_h);
        } catch (const std::exception&) {
          used_w = 0;
        }
        if (used_w == 0 || used_w != x || used_h != text.size() - x - 1 || width <= 0 ||
            height <= 0) {
          throw CLI::ValidationError("--image-size", "'" + text + "' is not WIDTHxHEIGHT (640x480)");
        }
        cameras->image_size = std::make_pair(width, height);
      },
      image_size_help);
}

void AddSilhouetteReadOptions(CLI::App* app, SilhouetteSetReadOptions* read) {
  app->add_option("--masks", read->masks,
                  "the masks, apart from the cameras: a folder (its image files) or a glob "
                  "('sil/*.png'), sorted by name; paired with the cameras by name stem "
                  "(cam03.jpg and cam03.png) when every camera matches one, else in order "
                  "when the counts are equal (default: each camera's image)");
  AddCameraReadOptions(app, &read->cameras,
                       "WIDTHxHEIGHT of the cameras' images, for camera files without sizes "
                       "(default: each camera's mask's)");
  app->add_option("--max-image-pixels", read->max_image_pixels,
                  "most pixels of one silhouette image, checked from its header")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app->add_flag("--confine", read->confine_to_folder,
                "refuse images whose path resolves (symbolic links followed) outside the "
                "camera file's folder, or the --masks folder (for services reading uploaded "
                "sets)");
}

void AddMaskAndVolumeOptions(CLI::App* app, SilhouetteSetReadOptions* read, HullOptions* hull) {
  read->mask.automatic_threshold = true;
  app->add_option_function<int>(
         "--threshold",
         [read](int threshold) {
           read->mask.threshold = threshold;
           read->mask.automatic_threshold = false;
         },
         "a pixel is foreground when its value (alpha, else the largest channel) is "
         "greater than this, 0..254, for every mask (default: 0 for binary masks, Otsu's "
         "threshold for soft ones)")
      ->check(CLI::Range(0, 254));
  app->add_option("--dilate", read->dilate_pixels,
                  "clean the masks: dilate them by this many pixels (before --erode)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  app->add_option("--erode", read->erode_pixels,
                  "clean the masks: then erode them by this many pixels")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  app->add_option_function<std::string>(
         "--outside",
         [hull](const std::string& text) {
           if (!ParseOutsidePolicy(text, &hull->outside)) {
             throw CLI::ValidationError("--outside",
                                        "'" + text + "' is neither 'empty' nor 'occupied'");
           }
         },
         "a voxel projecting outside an image counts as 'empty' (subjects inside every "
         "image) or 'occupied' (unknown: subjects leaving some images); default " +
             ToString(hull->outside));
  app->add_option("--min-views", hull->min_views,
                  "with --outside occupied: images a voxel must project into")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app->add_option_function<std::vector<double>>(
         "--bbox",
         [hull](const std::vector<double>& b) {
           const Eigen::AlignedBox3d box(Eigen::Vector3d(b[0], b[1], b[2]),
                                         Eigen::Vector3d(b[3], b[4], b[5]));
           if (!box.min().allFinite() || !box.max().allFinite() ||
               !(box.max().array() > box.min().array()).all()) {
             throw CLI::ValidationError("--bbox",
                                        "the working volume needs finite bounds with "
                                        "xmin < xmax, ymin < ymax and zmin < zmax");
           }
           hull->bbox = box;
         },
         "working volume xmin,ymin,zmin,xmax,ymax,zmax (default: found from the "
         "silhouettes)")
      ->delimiter(',')
      ->expected(6);
  app->add_flag("--skip-bad-views", read->skip_bad_views,
                "leave out a view whose mask is missing, unreadable, of the wrong size or "
                "empty, or whose cone shares no volume with the others' (one warning each; "
                "fails below 3 views)");
}

std::string SetSummaryLine(const SilhouetteSet& set, const SilhouetteSetReadOptions& read) {
  std::string line = set.camera_file + ": " + std::to_string(set.masks.size()) + " views";
  if (!set.skipped.empty()) line += " (" + std::to_string(set.skipped.size()) + " left out)";
  if (!read.masks.empty()) {
    line += ", masks " + set.pairing + " from " + read.masks;
  } else if (set.pairing != "camera images") {
    line += ", masks " + set.pairing;
  }
  const std::string threshold = ThresholdSummary(set);
  if (!threshold.empty()) line += ", " + threshold;
  return line + "\n";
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

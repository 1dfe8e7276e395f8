// Copyright poseinit authors. Small helpers shared by the subcommands.
#pragma once

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <limits>
#include <string>

#include "poseinit/core/weighted_tree.h"
#include "poseinit/visualhull/hull.h"
#include "poseinit/visualhull/mesh_io.h"
#include "poseinit/visualhull/silhouette_set.h"

namespace poseinit {

/// CLI11's failure message in one line (CLI11's own adds "Run with --help
/// for more information." on a second): the command-line error is one
/// line, as every other error.
std::string OneLineFailure(const CLI::App* app, const CLI::Error& error);

/// CLI11_PARSE with OneLineFailure.
#define POSEINIT_PARSE(app, argc, argv)              \
  do {                                               \
    (app).failure_message(::poseinit::OneLineFailure); \
    CLI11_PARSE(app, argc, argv);                    \
  } while (false)

/// The pattern named on a command line: "body" (the body model for a
/// subject `height` tall) or the path of a tree JSON file, refused past
/// `max_vertices` vertices (see ReadTreeJson).
WeightedTree LoadPattern(const std::string& spec, double height,
                         int max_vertices = std::numeric_limits<int>::max());

/// Parses "x,y,z" into three finite numbers; throws std::invalid_argument
/// naming `option` otherwise.
Eigen::Vector3d ParseVector3(const std::string& option, const std::string& text);

/// The hull options that mend the silhouettes' segmentation noise, shared
/// by hull, label and evaluate: --fill-holes (HullOptions::fill_holes_area)
/// and --max-misses (HullOptions::max_misses).
void AddSilhouetteNoiseOptions(CLI::App* app, HullOptions* hull);
/// AddSilhouetteNoiseOptions, --hull-offset and --hull-noisy-offset (label,
/// label-mesh, evaluate).
void AddLabelHullOptions(CLI::App* app, HullOptions* hull);

/// How a camera file is read (cameras convert, and through
/// AddSilhouetteReadOptions hull, label, cameras check): --camera-format
/// NAME (CameraReadOptions::format: auto, poseinit, middlebury, matrices,
/// projections, colmap, opencv, toml) and --image-size WxH
/// (CameraReadOptions::image_size, described by `image_size_help`), parsed
/// as they are read (a bad value is CLI11's one-line error).
void AddCameraReadOptions(CLI::App* app, CameraReadOptions* cameras,
                          const std::string& image_size_help);

/// How a silhouette set is found and read (hull, label, cameras check):
/// --masks DIR_OR_GLOB (SilhouetteSetReadOptions::masks: masks apart from
/// the cameras, paired by name stem or order), AddCameraReadOptions's
/// --camera-format and --image-size, --max-image-pixels and --confine.
/// The option values are parsed as they are read (a bad one is CLI11's
/// one-line error); nothing to finish after parsing.
void AddSilhouetteReadOptions(CLI::App* app, SilhouetteSetReadOptions* read);

/// The mask and volume options shared by hull and label, with the same
/// names and defaults: --threshold N (given: MaskReadOptions::threshold for
/// every mask; default: automatic, 0 for binary masks and Otsu's for the
/// others), --dilate N, --erode N (SilhouetteSetReadOptions), --outside
/// empty|occupied (default empty), --min-views N (default 2), --bbox
/// xmin,ymin,zmin,xmax,ymax,zmax (HullOptions) and --skip-bad-views. (The
/// commands add --fill-holes and --max-misses with
/// AddSilhouetteNoiseOptions.) Sets read->mask.automatic_threshold.
void AddMaskAndVolumeOptions(CLI::App* app, SilhouetteSetReadOptions* read, HullOptions* hull);

/// What a command prints on stdout about a set read, one line ending in a
/// newline: "PATH: 16 views (1 left out), masks by order from DIR,
/// threshold: Otsu, 37..52 over 16 views". (The warnings of the views left
/// out: SkippedViewWarnings, on stderr.)
std::string SetSummaryLine(const SilhouetteSet& set, const SilhouetteSetReadOptions& read);

/// --max-mesh-vertices and --max-mesh-faces (skeleton, render, label-mesh):
/// the mesh readers' size limits.
void AddMeshReadOptions(CLI::App* app, MeshReadOptions* options);

/// Writes `text` to `path` ("-" for stdout), every write checked; throws
/// "PATH: cannot write: <reason>" (WriteFileBytes) when it fails.
void WriteText(const std::string& path, const std::string& text);

}  // namespace poseinit

// Copyright poseinit authors. Small helpers shared by the subcommands.
#pragma once

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <limits>
#include <string>

#include "poseinit/core/weighted_tree.h"
#include "poseinit/visualhull/hull.h"
#include "poseinit/visualhull/mesh_io.h"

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

/// --max-mesh-vertices and --max-mesh-faces (skeleton, render, label-mesh):
/// the mesh readers' size limits.
void AddMeshReadOptions(CLI::App* app, MeshReadOptions* options);

/// Writes `text` to `path` ("-" for stdout), every write checked; throws
/// "PATH: cannot write: <reason>" (WriteFileBytes) when it fails.
void WriteText(const std::string& path, const std::string& text);

}  // namespace poseinit

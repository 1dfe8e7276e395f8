// Copyright poseinit authors. Small helpers shared by the subcommands.
#pragma once

#include <Eigen/Core>
#include <string>

#include "poseinit/core/weighted_tree.h"

namespace poseinit {

/// The pattern named on a command line: "body" (the body model for a
/// subject `height` tall) or the path of a tree JSON file.
WeightedTree LoadPattern(const std::string& spec, double height);

/// Parses "x,y,z" into three finite numbers; throws std::invalid_argument
/// naming `option` otherwise.
Eigen::Vector3d ParseVector3(const std::string& option, const std::string& text);

/// Writes `text` to `path` ("-" for stdout); throws naming the path when
/// the file cannot be written.
void WriteText(const std::string& path, const std::string& text);

}  // namespace poseinit

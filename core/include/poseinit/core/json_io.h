// Copyright poseinit authors. Trees and alignment certificates as JSON.
#pragma once

#include <string>

#include "poseinit/core/alignment.h"
#include "poseinit/core/weighted_tree.h"

namespace poseinit {

/// Tree JSON (schema_version 1):
///   {"schema_version": 1, "root": 1,            // root optional
///    "vertices": [{"id": 0, "label": "head", "position": [x, y, z]}, ...],
///    "edges": [{"u": 0, "v": 1, "weight": 0.3}, ...]}
/// "label" and "position" are optional; unknown keys are ignored.
/// Parses and validates (WeightedTree::Validate); throws
/// std::invalid_argument("<source>: <problem>") on malformed JSON, missing
/// or mistyped fields, or a graph that is not a tree.
WeightedTree ParseTreeJson(const std::string& text, const std::string& source);
/// Reads and parses a file; a missing or unreadable file throws too.
WeightedTree ReadTreeJson(const std::string& path);
/// Serialises a tree (indent < 0: one line).
std::string TreeToJson(const WeightedTree& tree, int indent = 2);

/// The certificate JSON of the spec.
std::string AlignmentToJson(const Alignment& alignment, int indent = 2);
/// Parses a certificate; throws std::invalid_argument naming `source` and
/// the field on malformed input.
Alignment ParseAlignmentJson(const std::string& text, const std::string& source);

/// Whole file as a string; throws std::invalid_argument("<path>: cannot
/// open ...") when it cannot be read.
std::string ReadTextFile(const std::string& path);

}  // namespace poseinit

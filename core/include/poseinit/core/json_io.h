// Copyright poseinit authors. Trees and alignment certificates as JSON.
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

#include "poseinit/core/alignment.h"
#include "poseinit/core/weighted_tree.h"

namespace poseinit {

/// Largest nesting depth of a JSON document poseinit reads (objects and arrays).
constexpr int kMaxJsonDepth = 64;

/// The byte after the bracket that opens nesting level max_depth + 1 of a
/// JSON text (strings skipped), without parsing it; std::string_view::npos
/// when the text nests at most max_depth deep. For the message of a document nested
/// too deep, and for texts handed to another parser (TinyGLTF's copies
/// recurse once per level).
size_t JsonTooDeepAt(std::string_view text, int max_depth);

/// Parses JSON text with nlohmann, refusing documents nested deeper than
/// max_depth (checked while parsing, through nlohmann's SAX interface, so
/// nothing deep is ever built, and nothing recursive ever walks it). Throws
/// std::invalid_argument, never nlohmann's "[json.exception...]" tags:
///   "<source>: malformed JSON: the text is empty",
///   "<source>: malformed JSON at line L, column C: <what>",
///   "<source>: <key path>: 1e400 is not a finite number (line L, column C)",
///   "<source>: JSON nested deeper than 64 levels (at line L, column C)".
/// The result's type is nlohmann::json; include <nlohmann/json.hpp> to use it.
nlohmann::json ParseJsonText(const std::string& text, const std::string& source,
                             int max_depth = kMaxJsonDepth);

/// Tree JSON (schema_version 1):
///   {"schema_version": 1, "root": 1,            // root optional
///    "vertices": [{"id": 0, "label": "head", "position": [x, y, z]}, ...],
///    "edges": [{"u": 0, "v": 1, "weight": 0.3}, ...]}
/// "label" and "position" are optional (null counts as absent); unknown keys
/// are ignored. A missing "schema_version" is read as 1; any other value is
/// refused. Ids must be integers that fit an int; weights and coordinates
/// finite numbers (a literal too large for a double, like 1e400, is
/// refused). Parses and validates (WeightedTree::Validate); throws
/// std::invalid_argument("<source>: <problem>") on malformed JSON (with
/// nlohmann's line and column), missing or mistyped fields (named by path,
/// e.g. "edges[2] (0, 5) weight is not a number"), or a graph that is not a
/// tree.
/// A document with more than `max_vertices` entries in "vertices" is
/// refused right after parsing ("<source>: N vertices, more than the M a
/// tree may have (max_tree_vertices; --max-tree-vertices raises it)"),
/// before the tree is built and validated.
WeightedTree ParseTreeJson(const std::string& text, const std::string& source,
                           int max_vertices = std::numeric_limits<int>::max());
/// Reads (ReadTextFile: a regular file) and parses a tree file of at most
/// `max_vertices` vertices (default 5,000, AlignmentOptions'
/// max_tree_vertices); a file longer than TreeFileMaxBytes(max_vertices)
/// is refused before it is parsed. A missing or unreadable file throws too.
WeightedTree ReadTreeJson(
    const std::string& path,
    int max_vertices = AlignmentOptions::kDefaultMaxTreeVertices);
/// The longest tree file ReadTreeJson reads for trees of at most
/// `max_vertices` vertices: 2 KiB a vertex, at least 1 MiB (10 MiB for the
/// default 5,000), at most 64 MiB when max_vertices is unbounded (INT_MAX).
/// Bounds the parse to about 1.5 s and 400 MB whatever the file holds.
size_t TreeFileMaxBytes(int max_vertices);
/// Serialises a tree (indent < 0: one line).
std::string TreeToJson(const WeightedTree& tree, int indent = 2);

/// The certificate JSON of the spec.
std::string AlignmentToJson(const Alignment& alignment, int indent = 2);
/// Parses a certificate; every field of the spec is required (a missing
/// "schema_version" is read as 1). Throws std::invalid_argument naming
/// `source` and the field on malformed input. Only the form is checked
/// here; CheckAlignment judges the content against the two trees.
Alignment ParseAlignmentJson(const std::string& text, const std::string& source);

/// Largest text file ReadTextFile reads by default (64 MiB).
constexpr size_t kMaxTextFileBytes = size_t{64} << 20;

/// Whole file as a string. Throws std::invalid_argument naming `path`:
/// "not a regular file (a directory | a FIFO | a character device ...)"
/// (so /dev/zero or a FIFO never hangs), "cannot open: <reason>", or
/// "N bytes, more than the <max_bytes> (64 MiB) a text file poseinit reads
/// may have".
/// `limit_hint`, when given, is appended to the too-large message in
/// parentheses (e.g. the option that raises the limit).
std::string ReadTextFile(const std::string& path,
                         size_t max_bytes = kMaxTextFileBytes,
                         const std::string& limit_hint = "");

}  // namespace poseinit

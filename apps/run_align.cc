// Copyright poseinit authors. poseinit align PATTERN DATA.
#include <CLI/CLI.hpp>
#include <iostream>
#include <stdexcept>
#include <string>

#include "app_util.h"
#include "commands.h"
#include "poseinit/core/alignment.h"
#include "poseinit/core/alignment_check.h"
#include "poseinit/core/json_io.h"

namespace poseinit {
namespace {

std::string Name(const TreeVertex& vertex) {
  return vertex.label.empty() ? std::to_string(vertex.id)
                              : vertex.label + " (" + std::to_string(vertex.id) + ")";
}

// One line per pattern vertex: the data vertex it went to, or why none.
void PrintReport(const WeightedTree& pattern, const WeightedTree& data,
                 const Alignment& alignment, std::ostream& out) {
  out << "distance " << alignment.distance << " (" << ToString(alignment.mode)
      << ", " << ToString(alignment.cost) << "), of at most "
      << TotalDeletionCost(pattern, alignment.cost) << "\n";
  for (const TreeVertex& vertex : pattern.Vertices()) {
    out << "  " << Name(vertex) << " -> ";
    const auto it = alignment.vertex_map.find(vertex.id);
    bool deleted_leaf = false;
    for (const EdgeIds& edge : alignment.deleted_pattern_edges) {
      if (edge[0] == vertex.id || edge[1] == vertex.id) {
        int degree = 0;
        for (const TreeEdge& e : pattern.Edges()) {
          degree += (e.u == vertex.id || e.v == vertex.id);
        }
        deleted_leaf = deleted_leaf || degree == 1;
      }
    }
    if (it == alignment.vertex_map.end()) {
      out << "not found (merged into a chain)\n";
    } else if (deleted_leaf) {
      out << "not found (its edge was deleted)\n";
    } else {
      const TreeVertex& target = data.Vertex(data.IndexOf(it->second));
      out << "data vertex " << Name(target);
      if (target.position) {
        const auto& p = *target.position;
        out << " at (" << p[0] << ", " << p[1] << ", " << p[2] << ")";
      }
      out << "\n";
    }
  }
}

}  // namespace

int RunAlign(int argc, char** argv) {
  CLI::App app(
      "Aligns PATTERN into DATA with the homeomorphic alignment with cuts and "
      "prints the alignment certificate (JSON) on stdout. PATTERN is 'body' "
      "(the 7-vertex body model) or a tree JSON file; DATA is a tree JSON "
      "file.",
      argv[0]);
  std::string pattern_spec;
  std::string data_path;
  std::string mode_name = "rooted-unrooted";
  std::string cost_name = "abs";
  std::string out_path = "-";
  double height = 1.75;
  bool report = false;
  app.add_option("PATTERN", pattern_spec, "'body' or a pattern tree JSON file")
      ->required();
  app.add_option("DATA", data_path, "data tree JSON file")->required();
  app.add_option("--mode", mode_name,
                 "rooted | rooted-unrooted | unrooted-rooted | unrooted")
      ->capture_default_str();
  app.add_option("--cost", cost_name, "abs | squared")->capture_default_str();
  app.add_option("--height", height,
                 "subject height for the body model (same unit as DATA)")
      ->capture_default_str();
  app.add_option("--out", out_path, "write the certificate here ('-': stdout)")
      ->capture_default_str();
  app.add_flag("--report", report,
               "also print, on stderr, where each pattern vertex went");
  AlignmentOptions options;
  app.add_option("--max-tree-vertices", options.max_tree_vertices,
                 "refuse a pattern or data tree with more vertices than this")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000000));
  app.add_option("--max-alignment-work", options.max_alignment_work,
                 "refuse an alignment estimated to take more steps than this "
                 "(about 1.3e9 a second)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1e18));
  POSEINIT_PARSE(app, argc, argv);

  if (!ParseAlignmentMode(mode_name, &options.mode)) {
    throw std::invalid_argument("--mode: unknown mode '" + mode_name +
                                "' (rooted, rooted-unrooted, unrooted-rooted, "
                                "unrooted)");
  }
  if (!ParseCostFunction(cost_name, &options.cost)) {
    throw std::invalid_argument("--cost: unknown cost '" + cost_name +
                                "' (abs, squared)");
  }
  // Trees past --max-tree-vertices are refused right after parsing, before
  // the tree is built and checked.
  const WeightedTree pattern =
      LoadPattern(pattern_spec, height, options.max_tree_vertices);
  const WeightedTree data = ReadTreeJson(data_path, options.max_tree_vertices);
  // Name the file in the errors about roots.
  const std::string pattern_source = pattern_spec == "body" ? "body model" : pattern_spec;
  if (PatternIsRooted(options.mode) && !pattern.Root()) {
    throw std::invalid_argument(pattern_source + ": mode " + mode_name +
                                " needs a \"root\" in the pattern tree");
  }
  // The library names the pattern "pattern"; name its file instead.
  Aligner aligner = [&] {
    try {
      return Aligner(pattern, options);
    } catch (const std::invalid_argument& error) {
      std::string what = error.what();
      const std::string prefix = "pattern: ";
      if (what.compare(0, prefix.size(), prefix) == 0) {
        what = pattern_source + ": " + what.substr(prefix.size());
      }
      throw std::invalid_argument(what);
    }
  }();
  const Alignment alignment = aligner.Align(data, data_path);
  std::string why;
  if (!CheckAlignment(pattern, data, alignment, &why)) {
    throw std::logic_error("internal error: the alignment fails its own check: " + why);
  }
  WriteText(out_path, AlignmentToJson(alignment) + "\n");
  if (report) PrintReport(pattern, data, alignment, std::cerr);
  return 0;
}

}  // namespace poseinit

// Copyright poseinit authors.
#include "poseinit/pipeline/bench_align.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "poseinit/core/json_io.h"
#include "poseinit/core/random_tree.h"
#include "poseinit/pipeline/plot.h"

namespace poseinit {
namespace {

using Json = nlohmann::json;
// Output keeps its keys in the order written.
using OrderedJson = nlohmann::ordered_json;

// Median of a non-empty vector (the mean of the two middle values for an
// even count). Reorders `values`.
double Median(std::vector<double>& values) {
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  const double lower = *std::max_element(values.begin(), values.begin() + mid);
  return 0.5 * (lower + upper);
}

// `value` rounded to `decimals` decimals (for readable JSON).
double Round(double value, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::round(value * scale) / scale;
}

std::string Fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

RandomTreeOptions PatternTreeOptions(const BenchAlignOptions& options) {
  RandomTreeOptions tree;
  tree.num_vertices = options.pattern_vertices;
  tree.max_degree = options.pattern_degree;
  tree.required_degree = options.pattern_degree;
  tree.required_count = RequiredDegreeCount::kExactlyOne;
  tree.min_weight = options.min_weight;
  tree.max_weight = options.max_weight;
  return tree;
}

RandomTreeOptions DataTreeOptions(const BenchAlignOptions& options,
                                  const BenchSize& size) {
  RandomTreeOptions tree;
  tree.num_vertices = size.num_vertices;
  tree.max_degree = size.max_degree;
  tree.required_degree = size.max_degree;
  tree.required_count = RequiredDegreeCount::kAtLeastOne;
  tree.min_weight = options.min_weight;
  tree.max_weight = options.max_weight;
  return tree;
}

// Throws when `mode` needs a root that a tree of the pair lacks.
void CheckRoots(const BenchPairs& pairs, AlignmentMode mode) {
  for (const BenchPairs::Pair& pair : pairs.pairs) {
    if (PatternIsRooted(mode) && !pairs.patterns[pair.pattern].Root()) {
      throw std::invalid_argument(pair.source + ": mode '" + ToString(mode) +
                                  "' needs a root in the pattern tree");
    }
    if (DataIsRooted(mode) && !pair.data.Root()) {
      throw std::invalid_argument(pair.source + ": mode '" + ToString(mode) +
                                  "' needs a root in the data tree");
    }
  }
}

}  // namespace

std::vector<BenchSize> DefaultBenchSizes() {
  std::vector<BenchSize> sizes;
  for (int n = 7; n <= 20; ++n) sizes.push_back({n, 4});
  sizes.push_back({25, 6});
  return sizes;
}

bool BenchAlignOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (num_patterns < 1) {
    return fail("num_patterns must be at least 1 (got " +
                std::to_string(num_patterns) + ")");
  }
  if (num_trees < 1) {
    return fail("num_trees must be at least 1 (got " +
                std::to_string(num_trees) + ")");
  }
  std::string reason;
  if (!PatternTreeOptions(*this).Check(&reason)) {
    return fail("pattern trees: " + reason);
  }
  if (sizes.empty()) return fail("no data-tree size");
  std::set<int> seen;
  for (const BenchSize& size : sizes) {
    if (!DataTreeOptions(*this, size).Check(&reason)) {
      return fail("data trees of " + std::to_string(size.num_vertices) +
                  " vertices: " + reason);
    }
    if (!seen.insert(size.num_vertices).second) {
      return fail("data-tree size " + std::to_string(size.num_vertices) +
                  " is listed twice");
    }
  }
  if (modes.empty()) return fail("no alignment mode");
  std::set<AlignmentMode> seen_modes;
  for (const AlignmentMode mode : modes) {
    if (!seen_modes.insert(mode).second) {
      return fail("mode '" + ToString(mode) + "' is listed twice");
    }
  }
  if (repeat < 1) {
    return fail("repeat must be at least 1 (got " + std::to_string(repeat) +
                ")");
  }
  AlignmentOptions alignment;
  alignment.cost = cost;
  alignment.max_pattern_states = max_pattern_states;
  if (!alignment.Check(&reason)) return fail(reason);
  return true;
}

BenchPairs GenerateBenchPairs(const BenchAlignOptions& options) {
  std::string why;
  if (!options.Check(&why)) {
    throw std::invalid_argument("bench align options: " + why);
  }
  BenchPairs result;
  for (int p = 0; p < options.num_patterns; ++p) {
    std::seed_seq pattern_seed{options.seed, static_cast<uint32_t>(p)};
    std::mt19937 pattern_rng(pattern_seed);
    result.patterns.push_back(RootAtDegreeAtLeast(
        RandomTree(PatternTreeOptions(options), pattern_rng),
        options.pattern_degree));
    for (const BenchSize& size : options.sizes) {
      std::seed_seq data_seed{options.seed, static_cast<uint32_t>(p),
                              static_cast<uint32_t>(size.num_vertices),
                              static_cast<uint32_t>(size.max_degree)};
      std::mt19937 data_rng(data_seed);
      const RandomTreeOptions tree_options = DataTreeOptions(options, size);
      const int root_degree = std::min(options.pattern_degree, size.max_degree);
      for (int t = 0; t < options.num_trees; ++t) {
        BenchPairs::Pair pair;
        pair.pattern = p;
        pair.data = RootAtDegreeAtLeast(RandomTree(tree_options, data_rng),
                                        root_degree);
        pair.source = "generated pair " + std::to_string(result.pairs.size()) +
                      " (pattern " + std::to_string(p) +
                      ", n = " + std::to_string(size.num_vertices) + ", tree " +
                      std::to_string(t) + ")";
        result.pairs.push_back(std::move(pair));
      }
    }
  }
  return result;
}

namespace {
constexpr int kMaxTreeVertices = AlignmentOptions::kDefaultMaxTreeVertices;
}  // namespace

BenchPairs ParseBenchPairs(const std::string& text, const std::string& source) {
  BenchPairs result;
  std::map<std::string, int> pattern_index;  // pattern JSON -> index
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r\n") == std::string::npos) continue;
    const std::string where = source + " line " + std::to_string(line_number);
    // A pair of trees of at most max_tree_vertices vertices each: bounded,
    // so that one huge line cannot take seconds and gigabytes to parse.
    const size_t max_line = 2 * TreeFileMaxBytes(kMaxTreeVertices);
    if (line.size() > max_line) {
      throw std::invalid_argument(
          where + ": " + std::to_string(line.size()) + " bytes, more than the " +
          std::to_string(max_line) + " a pair of trees of at most " +
          std::to_string(kMaxTreeVertices) + " vertices may have");
    }
    // Depth-limited; errors carry the column and no nlohmann tag.
    const Json object = ParseJsonText(line, where);
    if (!object.is_object()) {
      throw std::invalid_argument(
          where + ": expected an object {\"pattern\": TREE, \"data\": TREE}");
    }
    for (const char* key : {"pattern", "data"}) {
      const auto found = object.find(key);
      if (found == object.end()) {
        throw std::invalid_argument(where + ": missing \"" + key + "\"");
      }
      if (!found->is_object()) {
        throw std::invalid_argument(where + ": \"" + key +
                                    "\" is not a tree object");
      }
    }
    const std::string pattern_text = object["pattern"].dump();
    auto [entry, inserted] = pattern_index.emplace(
        pattern_text, static_cast<int>(result.patterns.size()));
    if (inserted) {
      result.patterns.push_back(
          ParseTreeJson(pattern_text, where + " (pattern)", kMaxTreeVertices));
    }
    BenchPairs::Pair pair;
    pair.pattern = entry->second;
    pair.data = ParseTreeJson(object["data"].dump(), where + " (data)",
                              kMaxTreeVertices);
    pair.source = where;
    result.pairs.push_back(std::move(pair));
  }
  if (result.pairs.empty()) {
    throw std::invalid_argument(source +
                                ": no pair (expected one JSON object "
                                "{\"pattern\": TREE, \"data\": TREE} "
                                "per line)");
  }
  return result;
}

BenchPairs ReadBenchPairs(const std::string& path) {
  BenchPairs pairs = ParseBenchPairs(ReadTextFile(path), path);
  pairs.source = path;
  return pairs;
}

std::string BenchPairsToJsonl(const BenchPairs& pairs) {
  std::vector<std::string> patterns;
  patterns.reserve(pairs.patterns.size());
  for (const WeightedTree& pattern : pairs.patterns) {
    patterns.push_back(TreeToJson(pattern, -1));
  }
  std::string text;
  for (const BenchPairs::Pair& pair : pairs.pairs) {
    text += "{\"pattern\": " + patterns.at(pair.pattern) +
            ", \"data\": " + TreeToJson(pair.data, -1) + "}\n";
  }
  return text;
}

void WriteBenchPairs(const BenchPairs& pairs, const std::string& path) {
  WriteBenchTextFile(path, BenchPairsToJsonl(pairs));
}

BenchAlignResult RunBenchAlign(
    const BenchPairs& pairs, const BenchAlignOptions& options,
    const std::function<void(const BenchAlignProgress&)>& progress) {
  std::string why;
  if (!options.Check(&why)) {
    throw std::invalid_argument("bench align options: " + why);
  }
  for (const BenchPairs::Pair& pair : pairs.pairs) {
    if (pair.pattern < 0 ||
        pair.pattern >= static_cast<int>(pairs.patterns.size())) {
      throw std::invalid_argument(pair.source + ": pattern index " +
                                  std::to_string(pair.pattern) +
                                  " is out of range");
    }
  }
  // Every mode is checked before anything is timed.
  for (const AlignmentMode mode : options.modes) CheckRoots(pairs, mode);

  BenchAlignResult result;
  result.options = options;
  result.pairs_source = pairs.source;

  // Pairs by pattern (each pattern's Aligner serves them) and by size.
  std::vector<std::vector<int>> by_pattern(pairs.patterns.size());
  std::map<int, std::vector<int>> by_size;
  for (int i = 0; i < static_cast<int>(pairs.pairs.size()); ++i) {
    by_pattern[pairs.pairs[i].pattern].push_back(i);
    by_size[pairs.pairs[i].data.NumVertices()].push_back(i);
  }

  using Clock = std::chrono::steady_clock;
  std::vector<double> pair_us(pairs.pairs.size(), 0.0);
  std::vector<double> call_us;
  double distance_sum = 0.0;
  for (size_t m = 0; m < options.modes.size(); ++m) {
    const AlignmentMode mode = options.modes[m];
    if (progress) {
      BenchAlignProgress report;
      report.mode = mode;
      report.mode_index = static_cast<int>(m);
      report.num_modes = static_cast<int>(options.modes.size());
      report.num_pairs = static_cast<int>(pairs.pairs.size());
      report.num_calls =
          static_cast<int64_t>(pairs.pairs.size()) * options.repeat;
      progress(report);
    }
    AlignmentOptions alignment_options;
    alignment_options.mode = mode;
    alignment_options.cost = options.cost;
    alignment_options.max_pattern_states = options.max_pattern_states;
    for (size_t p = 0; p < pairs.patterns.size(); ++p) {
      if (by_pattern[p].empty()) continue;
      // Outside the timing: the pattern side, and a first call on the
      // largest data tree so that the work space has its final size.
      std::optional<Aligner> built;
      try {
        built.emplace(pairs.patterns[p], alignment_options);
      } catch (const std::invalid_argument& error) {
        throw std::invalid_argument(pairs.pairs[by_pattern[p].front()].source +
                                    " (pattern): " + error.what());
      }
      Aligner& aligner = *built;
      int largest = by_pattern[p].front();
      for (const int i : by_pattern[p]) {
        if (pairs.pairs[i].data.NumVertices() >
            pairs.pairs[largest].data.NumVertices()) {
          largest = i;
        }
      }
      aligner.Align(pairs.pairs[largest].data, pairs.pairs[largest].source);

      // Repeats are whole passes over the pattern's pairs rather than
      // back-to-back calls on one pair: consecutive calls then see different
      // data trees, as in use, instead of an input already hot in the caches
      // and branch predictors (which measured up to 40% faster here).
      const std::vector<int>& members = by_pattern[p];
      const size_t count = members.size();
      call_us.resize(count * options.repeat);
      for (int r = 0; r < options.repeat; ++r) {
        for (size_t k = 0; k < count; ++k) {
          const BenchPairs::Pair& pair = pairs.pairs[members[k]];
          const Clock::time_point start = Clock::now();
          const Alignment alignment = aligner.Align(pair.data, pair.source);
          const Clock::time_point stop = Clock::now();
          call_us[k * options.repeat + r] =
              std::chrono::duration<double, std::micro>(stop - start).count();
          if (r == 0) distance_sum += alignment.distance;
        }
      }
      std::vector<double> repeats(options.repeat);
      for (size_t k = 0; k < count; ++k) {
        std::copy(call_us.begin() + k * options.repeat,
                  call_us.begin() + (k + 1) * options.repeat, repeats.begin());
        pair_us[members[k]] = Median(repeats);
      }
    }

    for (const auto& [n, members] : by_size) {
      BenchAlignRow row;
      row.mode = mode;
      row.num_vertices = n;
      row.pairs = static_cast<int>(members.size());
      std::vector<double> times;
      times.reserve(members.size());
      double total = 0.0;
      for (const int i : members) {
        times.push_back(pair_us[i]);
        total += pair_us[i];
        row.max_degree =
            std::max(row.max_degree, MaxDegree(pairs.pairs[i].data));
      }
      row.worst_us = *std::max_element(times.begin(), times.end());
      row.mean_us = total / static_cast<double>(times.size());
      row.median_us = Median(times);
      row.per_second = row.median_us > 0 ? 1e6 / row.median_us : 0.0;
      result.rows.push_back(row);
    }
  }
  result.distance_sum = distance_sum;
  return result;
}

BenchAlignResult RunBenchAlign(
    const BenchAlignOptions& options,
    const std::function<void(const BenchAlignProgress&)>& progress) {
  return RunBenchAlign(GenerateBenchPairs(options), options, progress);
}

std::string BenchAlignTable(const BenchAlignResult& result) {
  std::string text;
  char line[160];
  std::snprintf(line, sizeof(line), "%-16s %4s %4s %6s %11s %11s %14s\n",
                "mode", "n", "deg", "pairs", "median_us", "worst_us",
                "alignments/s");
  text += line;
  for (const BenchAlignRow& row : result.rows) {
    std::snprintf(line, sizeof(line),
                  "%-16s %4d %4d %6d %11.2f %11.2f %14.0f\n",
                  ToString(row.mode).c_str(), row.num_vertices, row.max_degree,
                  row.pairs, row.median_us, row.worst_us, row.per_second);
    text += line;
  }
  return text;
}

std::string BenchAlignCsv(const BenchAlignResult& result) {
  std::string text =
      "mode,n,max_degree,pairs,median_us,worst_us,mean_us,per_second\n";
  for (const BenchAlignRow& row : result.rows) {
    text += ToString(row.mode) + "," + std::to_string(row.num_vertices) + "," +
            std::to_string(row.max_degree) + "," + std::to_string(row.pairs) +
            "," + Fixed(row.median_us, 3) + "," + Fixed(row.worst_us, 3) + "," +
            Fixed(row.mean_us, 3) + "," + Fixed(row.per_second, 1) + "\n";
  }
  return text;
}

std::string BenchAlignJson(const BenchAlignResult& result, int indent) {
  const BenchAlignOptions& options = result.options;
  OrderedJson json_options = OrderedJson::object();
  if (result.pairs_source.empty()) {
    json_options["seed"] = options.seed;
    json_options["patterns"] = options.num_patterns;
    json_options["pattern_vertices"] = options.pattern_vertices;
    json_options["pattern_degree"] = options.pattern_degree;
    json_options["trees"] = options.num_trees;
    OrderedJson sizes = OrderedJson::array();
    for (const BenchSize& size : options.sizes) {
      sizes.push_back(
          {{"n", size.num_vertices}, {"max_degree", size.max_degree}});
    }
    json_options["sizes"] = sizes;
    json_options["min_weight"] = options.min_weight;
    json_options["max_weight"] = options.max_weight;
  } else {
    json_options["pairs"] = result.pairs_source;
  }
  OrderedJson modes = OrderedJson::array();
  for (const AlignmentMode mode : options.modes) {
    modes.push_back(ToString(mode));
  }
  json_options["modes"] = modes;
  json_options["cost"] = ToString(options.cost);
  json_options["repeat"] = options.repeat;
  json_options["timing"] =
      "one Aligner::Align call with certificate, single thread, "
      "std::chrono::steady_clock; per pair the median of 'repeat' calls made "
      "in as many passes over the pairs of its pattern";

  OrderedJson rows = OrderedJson::array();
  for (const BenchAlignRow& row : result.rows) {
    rows.push_back({{"mode", ToString(row.mode)},
                    {"n", row.num_vertices},
                    {"max_degree", row.max_degree},
                    {"pairs", row.pairs},
                    {"median_us", Round(row.median_us, 3)},
                    {"worst_us", Round(row.worst_us, 3)},
                    {"mean_us", Round(row.mean_us, 3)},
                    {"per_second", Round(row.per_second, 1)}});
  }
  OrderedJson json;
  json["schema_version"] = 1;
  json["benchmark"] = "align";
  json["options"] = json_options;
  json["distance_sum"] = result.distance_sum;
  json["results"] = rows;
  return json.dump(indent);
}

void WriteBenchAlignPlot(const BenchAlignResult& result,
                         const std::string& png_path) {
  const int main_degree = result.options.pattern_degree;
  std::vector<PlotSeries> series;
  std::vector<PlotSeries> extra;
  int extra_degree = 0;
  std::set<int> extra_sizes;
  int pairs_per_size = 0;
  bool same_pairs = true;
  for (size_t m = 0; m < result.options.modes.size(); ++m) {
    const AlignmentMode mode = result.options.modes[m];
    PlotSeries line;
    line.name = ToString(mode);
    line.auto_color = false;
    line.rgb = PaletteColor(static_cast<int>(m));
    PlotSeries open = line;
    open.name.clear();
    open.lines = false;
    open.open_markers = true;
    for (const BenchAlignRow& row : result.rows) {
      if (row.mode != mode) continue;
      if (pairs_per_size == 0) pairs_per_size = row.pairs;
      same_pairs = same_pairs && row.pairs == pairs_per_size;
      PlotSeries& target = row.max_degree > main_degree ? open : line;
      target.x.push_back(row.num_vertices);
      target.y.push_back(row.per_second);
      if (row.max_degree > main_degree) {
        extra_degree = std::max(extra_degree, row.max_degree);
        extra_sizes.insert(row.num_vertices);
      }
    }
    series.push_back(line);
    if (!open.x.empty()) extra.push_back(open);
  }
  series.insert(series.end(), extra.begin(), extra.end());
  if (!extra.empty()) {
    // A legend entry only: what the open markers are.
    PlotSeries key;
    std::string sizes;
    for (const int n : extra_sizes) {
      sizes += (sizes.empty() ? "n = " : ", ") + std::to_string(n);
    }
    key.name = sizes + ", degree <= " + std::to_string(extra_degree);
    key.auto_color = false;
    key.rgb = {110, 110, 110};
    key.lines = false;
    key.open_markers = true;
    series.push_back(key);
  }

  LinePlotOptions plot;
  plot.title = "Homeomorphic alignment: alignments per second (cf. Fig. 3)";
  plot.x_label = "data tree size n (vertices)";
  plot.y_label = "frequency (alignments / s)";
  plot.log_y = true;
  plot.integer_x = true;
  std::string note = "single thread, median over ";
  note += same_pairs && pairs_per_size > 0
              ? std::to_string(pairs_per_size) + " pairs per n"
              : "the pairs of each n";
  if (result.pairs_source.empty()) {
    note += "\n" + std::to_string(result.options.pattern_vertices) +
            "-vertex patterns; lines: data degree <= " +
            std::to_string(main_degree);
  }
  plot.note = note;
  WriteLinePlotPng(series, plot, png_path);
}

void WriteBenchTextFile(const std::string& path, const std::string& text) {
  const std::filesystem::path file(path);
  if (file.has_parent_path()) {
    std::error_code error;
    std::filesystem::create_directories(file.parent_path(), error);
    if (error) {
      throw std::runtime_error(path + ": cannot create folder " +
                               file.parent_path().string() + " (" +
                               error.message() + ")");
    }
  }
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  out << text;
  out.close();
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace poseinit

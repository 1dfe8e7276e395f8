// Copyright poseinit authors.
#include "poseinit/core/json_io.h"

#include "poseinit/core/json_reader.h"

#include <algorithm>
#include <array>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace poseinit {
namespace {

using Json = nlohmann::json;
// Written documents keep their keys in the order of the spec.
using OrderedJson = nlohmann::ordered_json;

constexpr int kSchemaVersion = 1;

using Reader = JsonReader;

/// [u, v], two vertex ids.
EdgeIds Pair(const Reader& reader, const Json& value, const std::string& path) {
  if (!value.is_array() || value.size() != 2) {
    reader.Fail(path + " is not a pair of vertex ids: " + Reader::Show(value));
  }
  return {reader.Int(value[0], path + "[0]"), reader.Int(value[1], path + "[1]")};
}

std::vector<EdgeIds> Pairs(const Reader& reader, const Json& value,
                           const std::string& path) {
  std::vector<EdgeIds> pairs;
  for (size_t i = 0; i < reader.Array(value, path).size(); ++i) {
    pairs.push_back(Pair(reader, value[i], path + "[" + std::to_string(i) + "]"));
  }
  return pairs;
}

/// An optional member; null counts as absent.
const Json* Optional(const Json& object, const std::string& key) {
  const auto it = object.find(key);
  return it == object.end() || it->is_null() ? nullptr : &*it;
}

std::string Index(const std::string& array, size_t i) {
  return array + "[" + std::to_string(i) + "]";
}

OrderedJson PairsToJson(const std::vector<EdgeIds>& pairs) {
  OrderedJson array = OrderedJson::array();
  for (const EdgeIds& pair : pairs) array.push_back({pair[0], pair[1]});
  return array;
}

/// Drops a leading "[json.exception.parse_error.101] " tag from nlohmann's
/// message, and any position clause (the caller reports its own).
std::string PlainWhat(const std::string& what) {
  std::string text = what;
  const size_t tag_end = text.find("] ");
  if (!text.empty() && text[0] == '[' && tag_end != std::string::npos) {
    text = text.substr(tag_end + 2);
  }
  // "parse error at line 1, column 5: syntax error ..." -> "syntax error ..."
  const std::string prefix = "parse error at line ";
  if (text.compare(0, prefix.size(), prefix) == 0) {
    const size_t colon = text.find(": ");
    if (colon != std::string::npos) text = text.substr(colon + 2);
  } else if (text.compare(0, 13, "parse error: ") == 0) {
    text = text.substr(13);
  }
  return text;
}

/// Keeps a message on one printable ASCII line (binary garbage in the input
/// echoes into nlohmann's "last read: '...'").
std::string Printable(const std::string& text, size_t max_length = 160) {
  std::string out;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    out += byte >= 0x20 && byte < 0x7f ? c : '?';
    if (out.size() >= max_length) {
      out += "...";
      break;
    }
  }
  return out;
}

/// "line L, column C" of byte `position` (nlohmann counts the byte after
/// the offending token; clamp to the text).
std::string LineColumn(const std::string& text, size_t position) {
  position = std::min(position, text.size());
  size_t line = 1;
  size_t line_start = 0;
  for (size_t i = 0; i < position; ++i) {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  const size_t column = position - line_start;
  return "line " + std::to_string(line) + ", column " +
         std::to_string(column == 0 ? 1 : column);
}

/// Builds the document like nlohmann's own DOM parser, but refuses to open a
/// container deeper than max_depth, and knows the key path of the value
/// being read, for errors.
class DepthLimitedBuilder : public nlohmann::json_sax<Json> {
 public:
  explicit DepthLimitedBuilder(int max_depth) : max_depth_(max_depth) {}

  bool null() override { return Put(Json(nullptr)); }
  bool boolean(bool value) override { return Put(Json(value)); }
  bool number_integer(number_integer_t value) override {
    return Put(Json(value));
  }
  bool number_unsigned(number_unsigned_t value) override {
    return Put(Json(value));
  }
  bool number_float(number_float_t value, const string_t& /*text*/) override {
    return Put(Json(value));
  }
  bool string(string_t& value) override { return Put(Json(std::move(value))); }
  bool binary(binary_t& value) override {
    return Put(Json::binary(std::move(value)));
  }
  bool start_object(std::size_t /*elements*/) override {
    return Open(Json::object());
  }
  bool key(string_t& value) override {
    frames_.back().key = value;
    return true;
  }
  bool end_object() override { return Close(); }
  bool start_array(std::size_t /*elements*/) override {
    return Open(Json::array());
  }
  bool end_array() override { return Close(); }
  bool parse_error(std::size_t position, const std::string& /*last_token*/,
                   const nlohmann::detail::exception& error) override {
    error_position_ = position;
    error_what_ = error.what();
    error_is_overflow_ = error.id == 406;
    return false;
  }

  bool too_deep() const { return too_deep_; }
  size_t error_position() const { return error_position_; }
  const std::string& error_what() const { return error_what_; }
  bool error_is_overflow() const { return error_is_overflow_; }
  Json TakeDocument() { return std::move(document_); }

  /// The key path of the value being read, like "pose.left_knee[1]"; empty
  /// at the top level.
  std::string Path() const {
    std::string path;
    for (size_t i = 0; i < frames_.size(); ++i) {
      const Frame& frame = frames_[i];
      if (frame.value->is_array()) {
        // The deeper frame is the array's last element; otherwise the value
        // being read would be the next one.
        size_t index = frame.value->size();
        if (i + 1 < frames_.size() && index > 0) --index;
        path += "[" + std::to_string(index) + "]";
      } else {
        path += (path.empty() ? "" : ".") + frame.key;
      }
    }
    return path;
  }

 private:
  struct Frame {
    Json* value;
    std::string key;  // the current member's key, for objects
  };

  /// Stores `value` where the parser is and returns where it went.
  Json* Store(Json value) {
    if (frames_.empty()) {
      document_ = std::move(value);
      return &document_;
    }
    Frame& frame = frames_.back();
    if (frame.value->is_array()) {
      frame.value->push_back(std::move(value));
      return &frame.value->back();
    }
    Json& slot = (*frame.value)[frame.key];
    slot = std::move(value);
    return &slot;
  }

  bool Put(Json value) {
    Store(std::move(value));
    return true;
  }

  bool Open(Json container) {
    if (static_cast<int>(frames_.size()) >= max_depth_) {
      too_deep_ = true;
      return false;
    }
    frames_.push_back({Store(std::move(container)), {}});
    return true;
  }

  bool Close() {
    frames_.pop_back();
    return true;
  }

  int max_depth_;
  Json document_;
  std::vector<Frame> frames_;
  bool too_deep_ = false;
  size_t error_position_ = 0;
  std::string error_what_;
  bool error_is_overflow_ = false;
};

std::string MiB(size_t bytes) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3g MiB", static_cast<double>(bytes) / (1 << 20));
  return text;
}

std::string Dump(const OrderedJson& document, int indent) {
  return document.dump(indent < 0 ? -1 : indent, ' ', false,
                       OrderedJson::error_handler_t::replace);
}

}  // namespace

size_t JsonTooDeepAt(std::string_view text, int max_depth) {
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) return i + 1;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return std::string_view::npos;
}

nlohmann::json ParseJsonText(const std::string& text, const std::string& source,
                             int max_depth) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw std::invalid_argument(source + ": malformed JSON: the text is empty");
  }
  DepthLimitedBuilder builder(max_depth);
  // No nlohmann exception escapes: errors go to builder.parse_error().
  const bool ok = Json::sax_parse(text, &builder);
  if (builder.too_deep()) {
    throw std::invalid_argument(source + ": JSON nested deeper than " +
                                std::to_string(max_depth) + " levels (at " +
                                LineColumn(text, JsonTooDeepAt(text, max_depth)) +
                                ")");
  }
  if (!ok) {
    const std::string where = LineColumn(text, builder.error_position());
    if (builder.error_is_overflow()) {
      // The overflowing literal ends at the error position.
      size_t end = std::min(builder.error_position(), text.size());
      size_t begin = end;
      while (begin > 0 && std::strchr("0123456789+-.eE", text[begin - 1])) {
        --begin;
      }
      const std::string literal = Printable(text.substr(begin, end - begin));
      const std::string at = LineColumn(text, begin + 1);
      const std::string path = builder.Path();
      throw std::invalid_argument(source + ": " +
                                  (path.empty() ? "" : path + ": ") + literal +
                                  " is not a finite number (" + at + ")");
    }
    throw std::invalid_argument(source + ": malformed JSON at " + where +
                                ": " + Printable(PlainWhat(builder.error_what())));
  }
  return builder.TakeDocument();
}

WeightedTree ParseTreeJson(const std::string& text, const std::string& source,
                           int max_vertices) {
  const Reader reader(source);
  const Json document = reader.Parse(text);
  reader.CheckSchemaVersion(document);
  WeightedTree tree;

  const Json& vertices =
      reader.Array(reader.Member(document, "vertices", ""), "\"vertices\"");
  if (vertices.size() > static_cast<size_t>(std::max(max_vertices, 0))) {
    reader.Fail(std::to_string(vertices.size()) + " vertices, more than the " +
                std::to_string(max_vertices) +
                " a tree may have (max_tree_vertices; --max-tree-vertices "
                "raises it)");
  }
  for (size_t i = 0; i < vertices.size(); ++i) {
    const std::string path = Index("vertices", i);
    const Json& vertex = reader.Object(vertices[i], path);
    const int id = reader.Int(reader.Member(vertex, "id", path), path + ".id");
    std::string label;
    if (const Json* value = Optional(vertex, "label")) {
      label = reader.String(*value, path + ".label");
    }
    std::optional<std::array<double, 3>> position;
    if (const Json* value = Optional(vertex, "position")) {
      if (!value->is_array() || value->size() != 3) {
        reader.Fail(path + ".position is not an array of 3 numbers: " +
                    Reader::Show(*value));
      }
      position.emplace();
      for (size_t k = 0; k < 3; ++k) {
        (*position)[k] =
            reader.Number((*value)[k], Index(path + ".position", k));
      }
    }
    tree.AddVertex(id, std::move(label), position);
  }

  const Json& edges =
      reader.Array(reader.Member(document, "edges", ""), "\"edges\"");
  for (size_t i = 0; i < edges.size(); ++i) {
    const std::string path = Index("edges", i);
    const Json& edge = reader.Object(edges[i], path);
    const int u = reader.Int(reader.Member(edge, "u", path), path + ".u");
    const int v = reader.Int(reader.Member(edge, "v", path), path + ".v");
    const std::string name =
        path + " (" + std::to_string(u) + ", " + std::to_string(v) + ")";
    const double weight =
        reader.Number(reader.Member(edge, "weight", name), name + " weight");
    tree.AddEdge(u, v, weight);
  }

  if (const Json* root = Optional(document, "root")) {
    tree.SetRoot(reader.Int(*root, "root"));
  }
  tree.Validate(source);
  return tree;
}

size_t TreeFileMaxBytes(int max_vertices) {
  if (max_vertices == std::numeric_limits<int>::max()) return kMaxTextFileBytes;
  return std::max<size_t>(size_t{1} << 20,
                          size_t{2048} * static_cast<size_t>(std::max(max_vertices, 0)));
}

WeightedTree ReadTreeJson(const std::string& path, int max_vertices) {
  const std::string text = ReadTextFile(
      path, TreeFileMaxBytes(max_vertices),
      "a tree of at most " + std::to_string(max_vertices) +
          " vertices; --max-tree-vertices raises it");
  return ParseTreeJson(text, path, max_vertices);
}

std::string TreeToJson(const WeightedTree& tree, int indent) {
  OrderedJson document;
  document["schema_version"] = kSchemaVersion;
  if (tree.Root()) document["root"] = *tree.Root();
  OrderedJson vertices = OrderedJson::array();
  for (const TreeVertex& vertex : tree.Vertices()) {
    OrderedJson entry;
    entry["id"] = vertex.id;
    if (!vertex.label.empty()) entry["label"] = vertex.label;
    if (vertex.position) entry["position"] = *vertex.position;
    vertices.push_back(std::move(entry));
  }
  document["vertices"] = std::move(vertices);
  OrderedJson edges = OrderedJson::array();
  for (const TreeEdge& edge : tree.Edges()) {
    edges.push_back({{"u", edge.u}, {"v", edge.v}, {"weight", edge.weight}});
  }
  document["edges"] = std::move(edges);
  return Dump(document, indent);
}

std::string AlignmentToJson(const Alignment& alignment, int indent) {
  OrderedJson document;
  document["schema_version"] = kSchemaVersion;
  document["mode"] = ToString(alignment.mode);
  document["cost"] = ToString(alignment.cost);
  document["distance"] = alignment.distance;
  document["pattern_root"] = alignment.pattern_root;
  document["data_root"] = alignment.data_root;
  document["kept_data_vertices"] = alignment.kept_data_vertices;
  document["deleted_pattern_edges"] =
      PairsToJson(alignment.deleted_pattern_edges);
  document["deleted_data_edges"] = PairsToJson(alignment.deleted_data_edges);
  OrderedJson matches = OrderedJson::array();
  for (const AlignmentMatch& match : alignment.matches) {
    OrderedJson entry;
    entry["pattern_edges"] = PairsToJson(match.pattern_edges);
    entry["data_edges"] = PairsToJson(match.data_edges);
    entry["cost"] = match.cost;
    matches.push_back(std::move(entry));
  }
  document["matches"] = std::move(matches);
  OrderedJson vertex_map = OrderedJson::object();
  for (const auto& [pattern_vertex, data_vertex] : alignment.vertex_map) {
    vertex_map[std::to_string(pattern_vertex)] = data_vertex;
  }
  document["vertex_map"] = std::move(vertex_map);
  return Dump(document, indent);
}

Alignment ParseAlignmentJson(const std::string& text,
                             const std::string& source) {
  const Reader reader(source);
  const Json document = reader.Parse(text);
  reader.CheckSchemaVersion(document);
  auto member = [&](const std::string& key) -> const Json& {
    return reader.Member(document, key, "");
  };
  Alignment alignment;

  const std::string mode = reader.String(member("mode"), "mode");
  if (!ParseAlignmentMode(mode, &alignment.mode)) {
    std::string known;
    for (const AlignmentMode m : AllAlignmentModes()) {
      known += (known.empty() ? "" : ", ") + ToString(m);
    }
    reader.Fail("mode \"" + mode + "\" is not one of " + known);
  }
  const std::string cost = reader.String(member("cost"), "cost");
  if (!ParseCostFunction(cost, &alignment.cost)) {
    reader.Fail("cost \"" + cost + "\" is not one of " +
                ToString(CostFunction::kAbs) + ", " +
                ToString(CostFunction::kSquared));
  }
  alignment.distance = reader.Number(member("distance"), "distance");
  alignment.pattern_root = reader.Int(member("pattern_root"), "pattern_root");
  alignment.data_root = reader.Int(member("data_root"), "data_root");

  const Json& kept =
      reader.Array(member("kept_data_vertices"), "kept_data_vertices");
  for (size_t i = 0; i < kept.size(); ++i) {
    alignment.kept_data_vertices.push_back(
        reader.Int(kept[i], Index("kept_data_vertices", i)));
  }
  alignment.deleted_pattern_edges =
      Pairs(reader, member("deleted_pattern_edges"), "deleted_pattern_edges");
  alignment.deleted_data_edges =
      Pairs(reader, member("deleted_data_edges"), "deleted_data_edges");

  const Json& matches = reader.Array(member("matches"), "matches");
  for (size_t i = 0; i < matches.size(); ++i) {
    const std::string path = Index("matches", i);
    const Json& entry = reader.Object(matches[i], path);
    AlignmentMatch match;
    match.pattern_edges = Pairs(reader, 
        reader.Member(entry, "pattern_edges", path), path + ".pattern_edges");
    match.data_edges = Pairs(reader, reader.Member(entry, "data_edges", path),
                                    path + ".data_edges");
    match.cost =
        reader.Number(reader.Member(entry, "cost", path), path + ".cost");
    alignment.matches.push_back(std::move(match));
  }

  const Json& vertex_map = reader.Object(member("vertex_map"), "vertex_map");
  for (const auto& [key, value] : vertex_map.items()) {
    const std::string path = "vertex_map[\"" + key + "\"]";
    int pattern_vertex = 0;
    const char* end = key.data() + key.size();
    const auto [stop, error] = std::from_chars(key.data(), end, pattern_vertex);
    if (key.empty() || error != std::errc() || stop != end) {
      reader.Fail("vertex_map key \"" + key + "\" is not an integer vertex id");
    }
    const int data_vertex = reader.Int(value, path);
    if (!alignment.vertex_map.emplace(pattern_vertex, data_vertex).second) {
      reader.Fail("vertex_map key \"" + key + "\" repeats pattern vertex " +
                  std::to_string(pattern_vertex));
    }
  }
  return alignment;
}

std::string ReadTextFile(const std::string& path, size_t max_bytes,
                         const std::string& limit_hint) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer; the file type is
  // judged on the open descriptor, so nothing can swap it in between.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int error = errno;
    struct stat info {};
    if (error == EISDIR ||
        (::stat(path.c_str(), &info) == 0 && S_ISDIR(info.st_mode))) {
      throw std::invalid_argument(path + ": not a regular file (a directory)");
    }
    throw std::invalid_argument(path + ": cannot open: " + std::strerror(error));
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat info {};
  if (::fstat(fd, &info) != 0) {
    throw std::invalid_argument(path + ": cannot read: " + std::strerror(errno));
  }
  if (!S_ISREG(info.st_mode)) {
    const char* kind = S_ISDIR(info.st_mode)    ? "a directory"
                       : S_ISFIFO(info.st_mode) ? "a FIFO"
                       : S_ISCHR(info.st_mode)  ? "a character device"
                       : S_ISBLK(info.st_mode)  ? "a block device"
                       : S_ISSOCK(info.st_mode) ? "a socket"
                                                : "not a file";
    throw std::invalid_argument(path + ": not a regular file (" + kind + ")");
  }
  auto too_large = [&](const std::string& size) {
    return std::invalid_argument(
        path + ": " + size + " bytes, more than the " +
        std::to_string(max_bytes) + " (" + MiB(max_bytes) +
        ") this file may have" +
        (limit_hint.empty() ? std::string() : " (" + limit_hint + ")"));
  };
  if (static_cast<uint64_t>(info.st_size) > max_bytes) {
    throw too_large(std::to_string(info.st_size));
  }
  std::string text;
  text.reserve(static_cast<size_t>(info.st_size));
  char buffer[1 << 16];
  for (;;) {
    const ssize_t got = ::read(fd, buffer, sizeof(buffer));
    if (got < 0) {
      if (errno == EINTR) continue;
      throw std::invalid_argument(path + ": cannot read: " + std::strerror(errno));
    }
    if (got == 0) break;
    // A file that grows while read (or lies about its size) stops here.
    if (text.size() + static_cast<size_t>(got) > max_bytes) {
      throw too_large("more than " + std::to_string(max_bytes));
    }
    text.append(buffer, static_cast<size_t>(got));
  }
  return text;
}

}  // namespace poseinit

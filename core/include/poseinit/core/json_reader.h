// Copyright poseinit authors. Checked reading of JSON fields, for every
// reader of poseinit's JSON formats.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "poseinit/core/json_io.h"

namespace poseinit {

/// Parses a document with ParseJsonText (depth-limited) and reads its fields,
/// naming the source and the key path in every error, so that no nlohmann
/// type_error or out_of_range ever reaches the user. Paths are written as in
/// the document: "vertices[2].position[1]", "joints.left_knee.flexion".
/// Including this header needs nlohmann_json on the include path (pipeline,
/// visualhull and apps link it).
class JsonReader {
 public:
  using Json = nlohmann::json;

  explicit JsonReader(std::string source) : source_(std::move(source)) {}

  const std::string& source() const { return source_; }

  /// Throws std::invalid_argument("<source>: <problem>").
  [[noreturn]] void Fail(const std::string& problem) const {
    throw std::invalid_argument(source_ + ": " + problem);
  }

  /// Throws "<source>: <path>: <problem>" (no path: "<source>: <problem>").
  [[noreturn]] void Fail(const std::string& path,
                         const std::string& problem) const {
    Fail(path.empty() ? problem : path + ": " + problem);
  }

  /// Any JSON document (depth-limited); see ParseJsonText.
  Json ParseAny(const std::string& text) const {
    return ParseJsonText(text, source_);
  }

  /// The document, which must be a JSON object.
  Json Parse(const std::string& text) const {
    Json document = ParseAny(text);
    if (!document.is_object()) {
      Fail("the document is not a JSON object but " +
           std::string(document.type_name()));
    }
    return document;
  }

  /// Accepts a missing schema_version; a present one must be `expected`.
  void CheckSchemaVersion(const Json& document, int expected = 1) const {
    const auto it = document.find("schema_version");
    if (it == document.end()) return;
    if (!it->is_number_integer() || it->get<int64_t>() != expected) {
      Fail("schema_version " + Show(*it) + " is not supported (expected " +
           std::to_string(expected) + ")");
    }
  }

  /// The member `key` of `object` (whose name is `path`, empty for the
  /// document); throws when `object` is not an object or lacks `key`.
  const Json& Member(const Json& object, const std::string& key,
                     const std::string& path) const {
    if (!object.is_object()) {
      Fail((path.empty() ? "the document" : path) +
           " is not an object: " + Show(object));
    }
    const auto it = object.find(key);
    if (it == object.end()) {
      Fail(path.empty() ? "missing \"" + key + "\""
                        : path + " has no \"" + key + "\"");
    }
    return *it;
  }

  /// The member `key`, or nullptr when absent or null.
  static const Json* Optional(const Json& object, const std::string& key) {
    if (!object.is_object()) return nullptr;
    const auto it = object.find(key);
    return it == object.end() || it->is_null() ? nullptr : &*it;
  }

  const Json& Object(const Json& value, const std::string& path) const {
    if (!value.is_object()) Fail(path + " is not an object: " + Show(value));
    return value;
  }

  const Json& Array(const Json& value, const std::string& path) const {
    if (!value.is_array()) Fail(path + " is not an array: " + Show(value));
    return value;
  }

  /// An integer that fits an int.
  int Int(const Json& value, const std::string& path) const {
    if (!value.is_number_integer()) {
      Fail(path + " is not an integer: " + Show(value));
    }
    const bool fits =
        value.is_number_unsigned()
            ? value.get<uint64_t>() <=
                  static_cast<uint64_t>(std::numeric_limits<int>::max())
            : value.get<int64_t>() >= std::numeric_limits<int>::min() &&
                  value.get<int64_t>() <= std::numeric_limits<int>::max();
    if (!fits) Fail(path + " " + Show(value) + " is out of the range of int");
    return value.is_number_unsigned() ? static_cast<int>(value.get<uint64_t>())
                                      : static_cast<int>(value.get<int64_t>());
  }

  /// An integer in [min, max].
  int64_t Int64(const Json& value, const std::string& path,
                int64_t min = std::numeric_limits<int64_t>::min(),
                int64_t max = std::numeric_limits<int64_t>::max()) const {
    if (!value.is_number_integer()) {
      Fail(path + " is not an integer: " + Show(value));
    }
    const bool fits =
        value.is_number_unsigned()
            ? value.get<uint64_t>() <= static_cast<uint64_t>(max) && max >= 0
            : value.get<int64_t>() >= min && value.get<int64_t>() <= max;
    if (!fits) {
      Fail(path + " " + Show(value) + " is out of range [" +
           std::to_string(min) + ", " + std::to_string(max) + "]");
    }
    return value.is_number_unsigned()
               ? static_cast<int64_t>(value.get<uint64_t>())
               : value.get<int64_t>();
  }

  /// A finite number.
  double Number(const Json& value, const std::string& path) const {
    if (!value.is_number()) Fail(path + " is not a number: " + Show(value));
    const double number = value.get<double>();
    if (!std::isfinite(number)) Fail(path + " is not finite: " + Show(value));
    return number;
  }

  std::string String(const Json& value, const std::string& path) const {
    if (!value.is_string()) Fail(path + " is not a string: " + Show(value));
    return value.get<std::string>();
  }

  bool Bool(const Json& value, const std::string& path) const {
    if (!value.is_boolean()) Fail(path + " is not true or false: " + Show(value));
    return value.get<bool>();
  }

  /// "<array>[<i>]".
  static std::string Index(const std::string& array, size_t i) {
    return array + "[" + std::to_string(i) + "]";
  }

  /// "<object>.<key>" ("<key>" at the top).
  static std::string Key(const std::string& object, const std::string& key) {
    return object.empty() ? key : object + "." + key;
  }

  /// A value, short enough for a message (at most about 40 characters).
  static std::string Show(const Json& value) {
    std::string text =
        value.dump(-1, ' ', false, Json::error_handler_t::replace);
    constexpr size_t kMaxLength = 40;
    if (text.size() > kMaxLength) text = text.substr(0, kMaxLength) + "...";
    return text;
  }

  /// For code that reads fields with nlohmann directly: the message of a
  /// nlohmann error caught while reading `path`, as
  /// "<source>: <path>: <what>" without nlohmann's "[json.exception...]" tag.
  std::invalid_argument Error(const std::string& path,
                              const std::exception& error) const {
    std::string what = error.what();
    const size_t tag_end = what.find("] ");
    if (!what.empty() && what[0] == '[' && tag_end != std::string::npos) {
      what = what.substr(tag_end + 2);
    }
    return std::invalid_argument(source_ + ": " +
                                 (path.empty() ? "" : path + ": ") + what);
  }

 private:
  std::string source_;
};

}  // namespace poseinit

// Copyright poseinit authors.
#include "poseinit/visualhull/camera_io.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "camera_formats.h"
#include "poseinit/core/file_write.h"

namespace poseinit {
namespace camera_internal {

namespace fs = std::filesystem;

constexpr int kSchemaVersion = 1;
// A skew that moves no pixel of the image by more than this is dropped.
constexpr double kMaxSkewPixels = 0.01;

// ---------------------------------------------------------------------------
// Messages.

// "camera #3 (cam03)" or "camera #3".
std::string Printable(const std::string& text) {
  std::string out;
  for (const char c : text.substr(0, 80)) {
    out += static_cast<unsigned char>(c) < 0x20 || c == 0x7f ? '?' : c;
  }
  return text.size() > 80 ? out + "..." : out;
}

std::string CameraLabel(size_t index, const std::string& name) {
  std::string label = "camera #" + std::to_string(index);
  if (!name.empty()) label += " (" + Printable(name) + ")";
  return label;
}

[[noreturn]] void Fail(const std::string& path, const std::string& problem) {
  // One line, whatever a file's names or a parser's message hold.
  std::string line = problem;
  std::replace(line.begin(), line.end(), '\n', ' ');
  std::replace(line.begin(), line.end(), '\r', ' ');
  throw std::invalid_argument(path + ": " + line);
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Throws unless the file exists and is a regular file.
void RequireFile(const std::string& path) {
  std::error_code error;
  if (!fs::exists(path, error)) Fail(path, "file not found");
  if (!fs::is_regular_file(path, error)) Fail(path, "not a regular file");
}

// Camera files are small (about 1 KB a camera); larger files are refused
// before they are parsed.
constexpr std::uintmax_t kMaxCameraFileBytes = 16u << 20;
// Nesting deeper than this (sequences and maps, block or flow) is refused
// before OpenCV's recursive parser sees it: poseinit's format needs 5.
constexpr int kMaxNestingDepth = 64;

// The whole file as text: a regular file of at most kMaxCameraFileBytes,
// not empty, without NUL bytes (a binary file).
std::string ReadCameraText(const std::string& path) {
  std::error_code error;
  const std::uintmax_t size = fs::file_size(path, error);
  if (error) Fail(path, "cannot read the file's size");
  if (size > kMaxCameraFileBytes) {
    Fail(path, "the camera file is " + std::to_string(size) + " bytes, more than the " +
                   std::to_string(kMaxCameraFileBytes) + " a camera file may have");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot open the file");
  std::string text(static_cast<size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  text.resize(static_cast<size_t>(in.gcount()));
  if (in.bad()) Fail(path, "read error");
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);  // a UTF-8 byte order mark
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    Fail(path, "empty file (no cameras)");
  }
  const size_t nul = text.find('\0');
  if (nul != std::string::npos) {
    Fail(path, "not a text file (a NUL byte at offset " + std::to_string(nul) +
                   "): a camera file is YAML, XML or text");
  }
  return text;
}

// True for a plain YAML scalar that is an integer outside int's range, which
// OpenCV would silently truncate ("99999999999" becomes 1215752191).
bool IsLargeInteger(const std::string& token) {
  size_t at = (token[0] == '-' || token[0] == '+') ? 1 : 0;
  if (at == token.size() || token.size() - at < 10) return false;
  for (size_t i = at; i < token.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(token[i]))) return false;
  }
  errno = 0;
  const long long value = std::strtoll(token.c_str(), nullptr, 10);
  return errno == ERANGE || value > 2147483647LL || value < -2147483647LL;
}

// YAML's indentless block sequences, as PyYAML and other writers emit them
// ("cameras:" and its "- " items at the same column), indented by two
// columns for OpenCV, which refuses them ("Incorrect indentation"). Lines
// are only moved right, never joined or added, so line numbers stay the
// file's. A key with no value on its line whose next content line is a
// "- " item at the key's own column opens such a sequence; it ends at the
// first content line left of that column, or at it and not an item.
std::string IndentSequences(const std::string& text) {
  struct Open {
    size_t column;  // of the key (and of its items, as written)
  };
  std::vector<Open> open;
  std::vector<std::string> lines;
  for (size_t begin = 0; begin <= text.size();) {
    size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    lines.push_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
  const auto content = [](const std::string& line, size_t* column) {
    const size_t at = line.find_first_not_of(" ");
    if (at == std::string::npos || line[at] == '#' || line[at] == '%' ||
        line.compare(at, 3, "---") == 0 || line.compare(at, 3, "...") == 0) {
      return false;
    }
    *column = at;
    return true;
  };
  const auto is_item = [](const std::string& line, size_t column) {
    if (column >= line.size()) return false;
    return line.compare(column, 2, "- ") == 0 || (line.size() == column + 1 && line[column] == '-');
  };
  std::string out;
  out.reserve(text.size() + text.size() / 8);
  for (size_t l = 0; l < lines.size(); ++l) {
    const std::string& line = lines[l];
    size_t column = 0;
    if (content(line, &column)) {
      while (!open.empty() && (column < open.back().column ||
                               (column == open.back().column && !is_item(line, column)))) {
        open.pop_back();
      }
      out += std::string(2 * open.size(), ' ');
      // The key of this line: after any "- " items, ending in ':' with
      // nothing but a comment after it.
      size_t key = column;
      while (key != std::string::npos && is_item(line, key)) {
        key = line.find_first_not_of(" ", key + 1);
      }
      std::string rest = key == std::string::npos ? std::string() : line.substr(key);
      const size_t hash = rest.find(" #");
      if (hash != std::string::npos) rest = rest.substr(0, hash);
      while (!rest.empty() && (rest.back() == ' ' || rest.back() == '\r')) rest.pop_back();
      const bool opens = !rest.empty() && rest.back() == ':' && rest[0] != '"' &&
                         rest[0] != '\'' && rest[0] != '[' && rest[0] != '{';
      if (opens) {
        for (size_t next = l + 1; next < lines.size(); ++next) {
          size_t next_column = 0;
          if (!content(lines[next], &next_column)) continue;
          if (next_column == key && is_item(lines[next], next_column)) open.push_back({key});
          break;
        }
      }
    }
    out += line;
    if (l + 1 < lines.size()) out += '\n';
  }
  return out;
}

// Checks YAML text before OpenCV parses it, with a bounded scan of its own:
// the nesting depth of block (indentation, "- ") and flow ("[", "{")
// collections is at most kMaxNestingDepth. Returns the text to give OpenCV:
// with the "%YAML:1.0" directive prepended when it is missing, and integers
// too large for int written as reals (so that they are reported, not
// truncated). Line numbers in messages are the file's.
std::string PrepareYaml(const std::string& path, const std::string& text) {
  std::string out;
  out.reserve(text.size() + 16);
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (text.compare(first, 5, "%YAML") != 0) out += "%YAML:1.0\n";
  std::vector<size_t> indents;  // block collections open, by column
  int flow_depth = 0;
  std::string brackets;                // the flow brackets open, innermost last
  std::vector<int> bracket_lines;      // the line each was opened on
  bool seen_content = false;
  size_t root_column = 0;              // the first content line's indentation
  int root_line = 0;
  int line_number = 0;
  size_t begin = 0;
  while (begin < text.size()) {
    size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    ++line_number;
    const std::string line = text.substr(begin, end - begin);
    begin = end + 1;
    const auto too_deep = [&]() {
      Fail(path, "line " + std::to_string(line_number) + ": nested more than " +
                     std::to_string(kMaxNestingDepth) + " levels deep");
    };
    const size_t col = line.find_first_not_of(' ');
    // OpenCV's parser hangs on some malformed directives, tags and flow
    // brackets (found by fuzzing): only the %YAML:1.0 directive, before
    // any content; no tag but !!opencv-matrix; brackets that balance.
    if (col != std::string::npos && line[col] == '%') {
      std::string directive = line.substr(col);
      while (!directive.empty() && (directive.back() == '\r' || directive.back() == ' ')) {
        directive.pop_back();
      }
      // OpenCV's "%YAML:1.0", or a standard "%YAML 1.x" (x = 0, 1, 2).
      const bool known = directive == "%YAML:1.0" || directive == "%YAML 1.0" ||
                         directive == "%YAML 1.1" || directive == "%YAML 1.2";
      if (seen_content || flow_depth > 0 || !known) {
        Fail(path, "line " + std::to_string(line_number) + ": '" + directive.substr(0, 40) +
                       "' is not the %YAML:1.0 directive (or %YAML 1.1, 1.2) at the top of the file");
      }
    }
    const bool content = col != std::string::npos && line[col] != '#' && line[col] != '\r' &&
                         line[col] != '%' && line.compare(col, 3, "---") != 0 &&
                         line.compare(col, 3, "...") != 0;
    if (content && flow_depth == 0) {
      // A line left of the document's first one ends the document for a
      // YAML reader; OpenCV's loops on it.
      if (!seen_content) {
        root_column = col;
        root_line = line_number;
      } else if (col < root_column) {
        Fail(path, "line " + std::to_string(line_number) + ": indented less than line " +
                       std::to_string(root_line) + ", the document's first");
      }
    }
    if (content) seen_content = true;
    if (content && flow_depth == 0) {
      while (!indents.empty() && indents.back() > col) indents.pop_back();
      if (indents.empty() || indents.back() < col) indents.push_back(col);
      for (size_t at = col; at < line.size() && line[at] == '-' &&
                            (at + 1 == line.size() || line[at + 1] == ' ');) {
        at = line.find_first_not_of(' ', at + 1);
        if (at == std::string::npos) at = line.size();
        indents.push_back(at);
        if (static_cast<int>(indents.size()) > kMaxNestingDepth) too_deep();
      }
      if (static_cast<int>(indents.size()) > kMaxNestingDepth) too_deep();
    }
    // Flow brackets and plain scalars, outside quotes and comments; in
    // block context, every further "-" or "key:" on the line may open a
    // collection of its own ("a: - - - x").
    char quote = 0;
    size_t i = 0;
    int line_depth = 0;
    while (i < line.size()) {
      const char c = line[i];
      if (quote != 0) {
        if (c == quote) quote = 0;
        out += c;
        ++i;
        continue;
      }
      if (c == '#' && (i == 0 || line[i - 1] == ' ' || line[i - 1] == '\t')) {
        out.append(line, i, std::string::npos);
        break;
      }
      if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '[' || c == '{') {
        ++flow_depth;
        brackets += c;
        bracket_lines.push_back(line_number);
        if (static_cast<int>(indents.size()) + flow_depth > kMaxNestingDepth) too_deep();
      } else if (c == ']' || c == '}') {
        const char opener = c == ']' ? '[' : '{';
        if (brackets.empty() || brackets.back() != opener) {
          Fail(path, "line " + std::to_string(line_number) + ": a '" + std::string(1, c) +
                         "' that closes no '" + std::string(1, opener) + "'");
        }
        brackets.pop_back();
        bracket_lines.pop_back();
        flow_depth = static_cast<int>(brackets.size());
      } else if (c != ' ' && c != '\t' && c != ',' && c != '\r') {
        size_t stop = line.find_first_of(" \t,[]{}\r", i);
        if (stop == std::string::npos) stop = line.size();
        const std::string token = line.substr(i, stop - i);
        if (token.find('!') != std::string::npos && token != "!!opencv-matrix") {
          Fail(path, "line " + std::to_string(line_number) + ": the YAML tag '" +
                         token.substr(0, 40) +
                         "' is not one a camera file uses (matrices are !!opencv-matrix)");
        }
        if (flow_depth == 0 && (token == "-" || token.back() == ':') &&
            static_cast<int>(indents.size()) + ++line_depth > kMaxNestingDepth) {
          too_deep();
        }
        out += token;
        if (IsLargeInteger(token)) out += ".0";
        i = stop;
        continue;
      }
      out += c;
      ++i;
    }
    if (end < text.size()) out += '\n';
  }
  if (!brackets.empty()) {
    Fail(path, "line " + std::to_string(bracket_lines.back()) + ": a '" +
                   std::string(1, brackets.back()) + "' that is never closed");
  }
  return IndentSequences(out);
}

// Checks the element nesting of XML text (at most kMaxNestingDepth) before
// OpenCV parses it.
void CheckXmlDepth(const std::string& path, const std::string& text) {
  // Also well-formed, as far as a camera file needs (OpenCV's XML parser
  // read past the end of a file that stopped inside a tag, found by
  // fuzzing): declarations and comments closed, tags closed and matched,
  // attribute values quoted, one root element, entities known.
  std::vector<std::string> open;  // element names, innermost last
  int line_number = 1;
  bool had_root = false;
  const auto fail = [&](const std::string& problem) {
    Fail(path, "line " + std::to_string(line_number) + ": " + problem);
  };
  const auto is_name = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-' ||
           c == '.' || c == ':';
  };
  size_t i = 0;
  const auto skip_to = [&](const std::string& end, const std::string& what) {
    const size_t at = text.find(end, i);
    if (at == std::string::npos) fail(what + " that is never closed");
    line_number += static_cast<int>(std::count(text.begin() + static_cast<long>(i),
                                               text.begin() + static_cast<long>(at), '\n'));
    i = at + end.size();
  };
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') {
      ++line_number;
      ++i;
      continue;
    }
    if (c == '&') {
      static const char* const kEntities[] = {"&lt;", "&gt;", "&amp;", "&quot;", "&apos;"};
      bool known = false;
      for (const char* entity : kEntities) known = known || text.compare(i, std::strlen(entity), entity) == 0;
      if (!known) fail("an '&' that is not one of &lt; &gt; &amp; &quot; &apos;");
      ++i;
      continue;
    }
    if (c != '<') {
      if (open.empty() && c != ' ' && c != '\t' && c != '\r') fail("text outside the root element");
      ++i;
      continue;
    }
    if (text.compare(i, 4, "<!--") == 0) {
      i += 4;
      skip_to("-->", "a comment");
      continue;
    }
    if (text.compare(i, 2, "<?") == 0) {
      i += 2;
      skip_to("?>", "a declaration");
      continue;
    }
    ++i;
    const bool closing = i < text.size() && text[i] == '/';
    if (closing) ++i;
    const size_t name_start = i;
    while (i < text.size() && is_name(text[i])) ++i;
    const std::string name = text.substr(name_start, i - name_start);
    if (name.empty()) fail("a '<' that starts no element");
    bool empty_element = false;
    for (;;) {  // attributes, then '>' or '/>'
      while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i])) != 0) {
        line_number += text[i] == '\n';
        ++i;
      }
      if (i >= text.size()) fail("the tag <" + name.substr(0, 40) + " is never closed");
      if (text[i] == '>') {
        ++i;
        break;
      }
      if (!closing && text.compare(i, 2, "/>") == 0) {
        i += 2;
        empty_element = true;
        break;
      }
      if (closing) fail("</" + name.substr(0, 40) + " with more than a name");
      const size_t attribute = i;
      while (i < text.size() && is_name(text[i])) ++i;
      if (i == attribute || i >= text.size() || text[i] != '=' || i + 1 >= text.size() ||
          (text[i + 1] != '"' && text[i + 1] != '\'')) {
        fail("a malformed attribute in <" + name.substr(0, 40) + "> (name=\"value\")");
      }
      const char quote = text[i + 1];
      const size_t end = text.find(quote, i + 2);
      if (end == std::string::npos || text.find('<', i + 2) < end) {
        fail("an attribute value in <" + name.substr(0, 40) + "> that is never closed");
      }
      i = end + 1;
    }
    if (closing) {
      if (open.empty() || open.back() != name) {
        fail("</" + name.substr(0, 40) + "> closes " +
             (open.empty() ? std::string("no element") : "<" + open.back().substr(0, 40) + ">"));
      }
      open.pop_back();
      continue;
    }
    if (open.empty()) {
      if (had_root) fail("a second root element <" + name.substr(0, 40) + ">");
      had_root = true;
    }
    if (empty_element) continue;
    open.push_back(name);
    if (static_cast<int>(open.size()) > kMaxNestingDepth) {
      fail("nested more than " + std::to_string(kMaxNestingDepth) + " levels deep");
    }
  }
  if (!open.empty()) fail("<" + open.back().substr(0, 40) + "> is never closed");
  if (!had_root) fail("no root element");
}

// OpenCV's description of a parse error without its source location or
// internals: "(12): Missing ':'" -> "line 12: Missing ':'" (the line in
// `path`, `line_shift` lines before the text OpenCV read). OpenCV 4.6's
// parsers pass that description as the function name and the function's
// name as the message, so both are looked at.
std::string ParseProblem(const cv::Exception& e, int line_shift) {
  for (std::string problem : {e.func, e.err}) {
    while (!problem.empty() && (problem.back() == '\n' || problem.back() == ' ')) {
      problem.pop_back();
    }
    const size_t close = problem.find("): ");
    const size_t open = close == std::string::npos ? std::string::npos : problem.rfind('(', close);
    if (open == std::string::npos) continue;
    const std::string digits = problem.substr(open + 1, close - open - 1);
    if (digits.empty() || !std::all_of(digits.begin(), digits.end(), [](unsigned char c) {
          return std::isdigit(c) != 0;
        })) {
      continue;
    }
    const int line = std::max(1, std::atoi(digits.c_str()) - line_shift);
    return "malformed camera file: line " + std::to_string(line) + ": " +
           problem.substr(close + 3);
  }
  return "malformed camera file: it does not parse as YAML or XML";
}

std::string BaseDir(const std::string& path) {
  return fs::path(path).parent_path().string();
}

// Throws "<path>: <where>: <why>" unless the camera passes Check().
void CheckCamera(const Camera& camera, const std::string& path,
                 const std::string& where) {
  std::string why;
  if (!camera.Check(&why)) Fail(path, where + ": " + why);
}

// A matrix that fails Camera::Check's rotation test (1e-6) but is a rotation
// to within kSnapTolerance (as in files that print R with few digits, e.g.
// Middlebury's dino, 1.4e-6) is replaced by the nearest rotation; one that
// fails by more is left for Camera::Check to reject.
constexpr double kSnapTolerance = 1e-4;

void SnapRotation(Eigen::Matrix3d* r) {
  if (!r->allFinite()) return;
  const double error = (r->transpose() * *r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double det = r->determinant();
  if (error <= 1e-6 && std::abs(det - 1) <= 1e-6) return;
  if (error > kSnapTolerance || std::abs(det - 1) > 3 * kSnapTolerance) return;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(*r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  *r = svd.matrixU() * svd.matrixV().transpose();
}

// ---------------------------------------------------------------------------
// Text parsing (Middlebury and projection matrices).

// The lines of the file that hold something, split at white space; with
// `comments`, without the lines whose first non-blank character is '#'.
std::vector<TextLine> ReadTokenLines(const std::string& path, bool comments) {
  std::istringstream in(ReadCameraText(path));
  std::vector<TextLine> lines;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    std::istringstream words(line);
    TextLine text{number, {}};
    std::string word;
    while (words >> word) text.tokens.push_back(word);
    if (text.tokens.empty()) continue;
    if (comments && text.tokens[0][0] == '#') continue;
    lines.push_back(std::move(text));
  }
  return lines;
}

bool ParseDouble(const std::string& token, double* value) {
  if (token.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(token.c_str(), &end);
  if (end != token.c_str() + token.size() || errno == ERANGE || !std::isfinite(v)) {
    return false;
  }
  *value = v;
  return true;
}

bool ParseInt(const std::string& token, int* value) {
  if (token.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(token.c_str(), &end, 10);
  if (end != token.c_str() + token.size() || errno == ERANGE || v < -2147483647L ||
      v > 2147483647L) {
    return false;
  }
  *value = static_cast<int>(v);
  return true;
}

// The number at tokens[index]; `what` names it in the message.
double NumberAt(const TextLine& line, size_t index, const std::string& path,
                const std::string& where, const std::string& what) {
  double value = 0;
  if (!ParseDouble(line.tokens[index], &value)) {
    Fail(path, where + ", line " + std::to_string(line.number) + ": " + what +
                   " '" + line.tokens[index] + "' is not a finite number");
  }
  return value;
}

// Width and height of an image file: from the header of a PNG, otherwise by
// decoding it with OpenCV.
void ImageSize(const std::string& image_path, const std::string& path,
               const std::string& where, int* width, int* height) {
  std::error_code error;
  if (!fs::is_regular_file(image_path, error)) {
    Fail(path, where + ": image " + image_path + " not found");
  }
  std::ifstream in(image_path, std::ios::binary);
  unsigned char header[24] = {};
  in.read(reinterpret_cast<char*>(header), sizeof(header));
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (in.gcount() == static_cast<std::streamsize>(sizeof(header)) &&
      std::equal(kPng, kPng + 8, header) &&
      std::equal(header + 12, header + 16, reinterpret_cast<const unsigned char*>("IHDR"))) {
    const auto be32 = [&header](int at) {
      return (static_cast<uint32_t>(header[at]) << 24) |
             (static_cast<uint32_t>(header[at + 1]) << 16) |
             (static_cast<uint32_t>(header[at + 2]) << 8) |
             static_cast<uint32_t>(header[at + 3]);
    };
    const uint32_t w = be32(16), h = be32(20);
    if (w == 0 || h == 0 || w > 1000000 || h > 1000000) {
      Fail(path, where + ": image " + image_path + " has a bad PNG header (size " +
                     std::to_string(w) + "x" + std::to_string(h) + ")");
    }
    *width = static_cast<int>(w);
    *height = static_cast<int>(h);
    return;
  }
  cv::Mat image;
  try {
    image = cv::imread(image_path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    Fail(path, where + ": image " + image_path + " cannot be read: " + e.msg);
  }
  if (image.empty()) {
    Fail(path, where + ": image " + image_path + " cannot be read as an image");
  }
  *width = image.cols;
  *height = image.rows;
}

std::string FindImage(const std::string& base_dir, const std::string& name) {
  static const char* const kExtensions[] = {"",     ".png", ".jpg", ".jpeg", ".pgm", ".ppm",
                                            ".pbm", ".tif", ".tiff", ".bmp", ".PNG", ".JPG"};
  if (name.empty()) return "";
  std::error_code error;
  for (const char* extension : kExtensions) {
    const std::string candidate = name + extension;
    if (fs::is_regular_file(fs::path(base_dir) / candidate, error)) return candidate;
  }
  return "";
}

void ResolveImageSize(const std::string& base_dir, const std::string& name,
                      const std::string& path, const std::string& where,
                      const CameraReadOptions& options, int* width, int* height,
                      std::string* image) {
  *image = FindImage(base_dir, name);
  if (!image->empty()) {
    ImageSize((fs::path(base_dir) / *image).string(), path, where, width, height);
    return;
  }
  if (options.image_size) {
    *width = options.image_size->first;
    *height = options.image_size->second;
    return;
  }
  if (options.allow_unknown_size) {
    *width = *height = 0;
    return;
  }
  Fail(path, where + ": image " + (fs::path(base_dir) / name).string() +
                 " not found, and the format has no image size: give --image-size WxH "
                 "or the masks (--masks)");
}

void CheckCameraUnlessUnsized(const Camera& camera, const std::string& path,
                              const std::string& where) {
  if (camera.width == 0 && camera.height == 0) {
    // The checks of Camera::Check that need no image size.
    const Eigen::Matrix3d& r = camera.camera_from_world_rotation;
    std::string why;
    if (!(std::isfinite(camera.fx) && std::isfinite(camera.fy) && camera.fx > 0 &&
          camera.fy > 0)) {
      why = "focal lengths are not positive and finite";
    } else if (!(std::isfinite(camera.cx) && std::isfinite(camera.cy))) {
      why = "principal point is not finite";
    } else if (camera.distortion.size() > 8) {
      why = "more than 8 distortion coefficients";
    } else if (!std::all_of(camera.distortion.begin(), camera.distortion.end(),
                            [](double d) { return std::isfinite(d); })) {
      why = "distortion coefficients are not finite";
    } else if (!r.allFinite() || !camera.camera_from_world_translation.allFinite()) {
      why = "R or t is not finite";
    } else if ((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
               std::abs(r.determinant() - 1) > 1e-6) {
      why = "R is not a rotation";
    }
    if (!why.empty()) Fail(path, where + ": " + why);
    return;
  }
  CheckCamera(camera, path, where);
}

// ---------------------------------------------------------------------------
// Projection matrices.

// Throws when the skew of `k` (upper triangular, k(2,2) = 1) would move some
// pixel of a width x height image by more than kMaxSkewPixels if dropped.
void CheckSkew(const Eigen::Matrix3d& k, int height) {
  const double skew = k(0, 1);
  if (skew == 0) return;
  const double cy = k(1, 2), fy = k(1, 1);
  const double max_y = std::max(std::abs(-0.5 - cy), std::abs(height - 0.5 - cy)) / fy;
  const double shift = std::abs(skew) * std::max(max_y, 1e-3);
  if (!(shift <= kMaxSkewPixels)) {
    std::ostringstream message;
    message << "K has a skew of " << skew << " (it would move pixels by up to "
            << shift << " px; poseinit cameras have none and drop a skew only "
            << "below " << kMaxSkewPixels << " px)";
    throw std::invalid_argument(message.str());
  }
}

// Camera from an intrinsic matrix (upper triangular, any positive scale),
// rotation and translation; throws std::invalid_argument (no file name).
Camera CameraFromKRt(Eigen::Matrix3d k, const Eigen::Matrix3d& r,
                     const Eigen::Vector3d& t, int width, int height) {
  const double scale = std::max(k.cwiseAbs().maxCoeff(), 1e-300);
  if (std::abs(k(1, 0)) > 1e-12 * scale || std::abs(k(2, 0)) > 1e-12 * scale ||
      std::abs(k(2, 1)) > 1e-12 * scale) {
    throw std::invalid_argument("K is not upper triangular (k21 k31 k32 must be 0)");
  }
  if (!(k(2, 2) > 0)) throw std::invalid_argument("K has k33 <= 0");
  k /= k(2, 2);
  CheckSkew(k, height);
  Camera camera;
  camera.width = width;
  camera.height = height;
  camera.fx = k(0, 0);
  camera.fy = k(1, 1);
  camera.cx = k(0, 2);
  camera.cy = k(1, 2);
  camera.camera_from_world_rotation = r;
  SnapRotation(&camera.camera_from_world_rotation);
  camera.camera_from_world_translation = t;
  return camera;
}

// ---------------------------------------------------------------------------
// YAML (cv::FileStorage).

cv::FileNode Required(const cv::FileNode& map, const std::string& key) {
  cv::FileNode node = map[key];
  if (node.isNone()) throw NodeError(key + ": missing");
  return node;
}

double ReadReal(const cv::FileNode& node, const std::string& key) {
  if (!node.isInt() && !node.isReal()) throw NodeError(key + ": not a number");
  const double value = static_cast<double>(node);
  if (!std::isfinite(value)) throw NodeError(key + ": not finite");
  return value;
}

int ReadInt(const cv::FileNode& node, const std::string& key) {
  if (node.isReal()) {
    // Integers too large for int reach here as reals (PrepareYaml).
    const double value = static_cast<double>(node);
    if (std::isfinite(value) && value == std::floor(value)) {
      std::ostringstream text;
      text.precision(17);
      text << value;
      throw NodeError(key + ": " + text.str() + " is out of range (at most 2147483647)");
    }
  }
  if (!node.isInt()) throw NodeError(key + ": not an integer");
  return static_cast<int>(node);
}

std::string ReadString(const cv::FileNode& node, const std::string& key) {
  if (!node.isString()) throw NodeError(key + ": not a string");
  return static_cast<std::string>(node);
}

// A rows x cols matrix: an opencv-matrix of that shape, or a flat sequence of
// rows * cols numbers (row-major). A vector (cols == 1) may also be 1 x rows.
// An opencv-matrix map checked before cv::read, which allocates rows x cols
// as the file says (a lying "rows: [...]" or "<cols>*</cols>" asked for tens
// of gigabytes): integer rows and cols of at most kMaxMatrixSide, a
// one-channel dt, and a data sequence of exactly rows x cols numbers.
constexpr int kMaxMatrixSide = 16;
void CheckMatrixNode(const cv::FileNode& node, const std::string& key) {
  const cv::FileNode rows = node["rows"];
  const cv::FileNode cols = node["cols"];
  const cv::FileNode dt = node["dt"];
  const cv::FileNode data = node["data"];
  if (!rows.isInt() || !cols.isInt()) {
    throw NodeError(key + ": an opencv-matrix needs integer rows and cols");
  }
  const int r = static_cast<int>(rows);
  const int c = static_cast<int>(cols);
  if (r < 0 || c < 0 || r > kMaxMatrixSide || c > kMaxMatrixSide) {
    throw NodeError(key + ": a " + std::to_string(r) + "x" + std::to_string(c) +
                    " opencv-matrix; a camera's matrices are at most " +
                    std::to_string(kMaxMatrixSide) + " a side");
  }
  const std::string type = dt.isString() ? static_cast<std::string>(dt) : std::string();
  if (type.size() != 1 || std::string("ucwsifd").find(type[0]) == std::string::npos) {
    throw NodeError(key + ": an opencv-matrix needs a one-channel dt (u, c, w, s, i, f or d)");
  }
  if (!data.isSeq() || static_cast<int>(data.size()) != r * c) {
    throw NodeError(key + ": an opencv-matrix of " + std::to_string(r) + "x" +
                    std::to_string(c) + " needs a data sequence of " + std::to_string(r * c) +
                    " numbers");
  }
}

Eigen::MatrixXd ReadMatrix(const cv::FileNode& node, const std::string& key, int rows,
                           int cols) {
  const std::string shape = std::to_string(rows) + "x" + std::to_string(cols);
  Eigen::MatrixXd result(rows, cols);
  if (node.isSeq()) {
    if (static_cast<int>(node.size()) != rows * cols) {
      throw NodeError(key + ": a sequence of " + std::to_string(node.size()) +
                      " numbers, expected " + std::to_string(rows * cols) + " (" + shape +
                      ")");
    }
    for (int i = 0; i < rows * cols; ++i) {
      result(i / cols, i % cols) = ReadReal(node[i], key + "[" + std::to_string(i) + "]");
    }
    return result;
  }
  if (!node.isMap()) {
    throw NodeError(key + ": not a matrix (an opencv-matrix or a sequence of numbers)");
  }
  CheckMatrixNode(node, key);
  cv::Mat mat;
  cv::read(node, mat);
  if (mat.empty() && rows * cols > 0) {
    throw NodeError(key + ": not a matrix (an opencv-matrix or a sequence of numbers)");
  }
  const bool vector_ok = cols == 1 && mat.rows == 1 && mat.cols == rows;
  if (!((mat.rows == rows && mat.cols == cols) || vector_ok) || mat.channels() != 1) {
    throw NodeError(key + ": a " + std::to_string(mat.rows) + "x" +
                    std::to_string(mat.cols) + " matrix, expected " + shape);
  }
  cv::Mat doubles;
  mat.convertTo(doubles, CV_64F);
  for (int i = 0; i < rows * cols; ++i) {
    const double value = doubles.at<double>(i / doubles.cols, i % doubles.cols);
    if (!std::isfinite(value)) throw NodeError(key + ": not finite");
    result(i / cols, i % cols) = value;
  }
  return result;
}

// The distortion: absent, a sequence of numbers, or an opencv-matrix with one
// row or one column.
std::vector<double> ReadDistortion(const cv::FileNode& node, const std::string& key) {
  std::vector<double> distortion;
  // XML cannot tell an empty sequence from an empty string, nor one of one
  // number from a number.
  if (node.isNone() || (node.isString() && static_cast<std::string>(node).empty())) {
    return distortion;
  }
  if (node.isInt() || node.isReal()) {
    distortion.push_back(ReadReal(node, key));
    return distortion;
  }
  if (node.isSeq()) {
    for (size_t i = 0; i < node.size(); ++i) {
      distortion.push_back(ReadReal(node[static_cast<int>(i)],
                                    key + "[" + std::to_string(i) + "]"));
    }
    return distortion;
  }
  if (!node.isMap()) {
    throw NodeError(key + ": not a sequence of numbers or an opencv-matrix");
  }
  CheckMatrixNode(node, key);
  cv::Mat mat;
  cv::read(node, mat);
  if (mat.empty()) return distortion;
  if ((mat.rows != 1 && mat.cols != 1) || mat.channels() != 1) {
    throw NodeError(key + ": a " + std::to_string(mat.rows) + "x" +
                    std::to_string(mat.cols) + " matrix, expected one row");
  }
  cv::Mat doubles;
  mat.convertTo(doubles, CV_64F);
  for (size_t i = 0; i < doubles.total(); ++i) {
    distortion.push_back(doubles.at<double>(static_cast<int>(i)));
  }
  return distortion;
}

Camera ReadYamlCamera(const cv::FileNode& node) {
  if (!node.isMap()) throw NodeError("not a map of name, image, width, ...");
  Camera camera;
  const cv::FileNode name = node["name"];
  if (!name.isNone()) camera.name = ReadString(name, "name");
  const cv::FileNode image = node["image"];
  if (!image.isNone()) camera.image = ReadString(image, "image");
  camera.width = ReadInt(Required(node, "width"), "width");
  camera.height = ReadInt(Required(node, "height"), "height");
  const Eigen::MatrixXd k = ReadMatrix(Required(node, "K"), "K", 3, 3);
  if (k(0, 1) != 0 || k(1, 0) != 0 || k(2, 0) != 0 || k(2, 1) != 0 || k(2, 2) != 1) {
    throw NodeError("K: must be [fx 0 cx; 0 fy cy; 0 0 1]");
  }
  camera.fx = k(0, 0);
  camera.fy = k(1, 1);
  camera.cx = k(0, 2);
  camera.cy = k(1, 2);
  camera.distortion = ReadDistortion(node["distortion"], "distortion");
  camera.camera_from_world_rotation = ReadMatrix(Required(node, "R"), "R", 3, 3);
  SnapRotation(&camera.camera_from_world_rotation);
  camera.camera_from_world_translation = ReadMatrix(Required(node, "t"), "t", 3, 1);
  return camera;
}

// OpenCV's YAML and XML parsers hang or crash on some malformed text that
// the checks above let through (fuzzing keeps finding new ones), so the text
// is parsed once in a child process first, with a time limit: a child that
// does not finish or dies of a signal is this file's error, not the
// process's. A child that finishes (parsed, or threw) lets the parse run
// here, which gives the same result or message.
constexpr int kParseSeconds = 5;
void CheckOpenCvParses(const std::string& path, const std::string& text, int flags) {
  const pid_t child = ::fork();
  if (child < 0) return;  // no child to spare: parse here as before
  if (child == 0) {
    int status = 0;
    try {
      cv::FileStorage storage(text, flags);
    } catch (...) {
      status = 1;
    }
    ::_exit(status);
  }
  int status = 0;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::seconds(kParseSeconds);
  for (;;) {
    const pid_t done = ::waitpid(child, &status, WNOHANG);
    if (done == child) break;
    if (done < 0 && errno != EINTR) return;
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(child, SIGKILL);
      ::waitpid(child, &status, 0);
      Fail(path, "malformed camera file: OpenCV's parser did not finish in " +
                     std::to_string(kParseSeconds) + " s on it (check the file's syntax)");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (WIFSIGNALED(status)) {
    Fail(path, "malformed camera file: OpenCV's parser crashed on it (signal " +
                   std::to_string(WTERMSIG(status)) + "; check the file's syntax)");
  }
}

void OpenStorage(const std::string& path, cv::FileStorage* storage, int* line_shift) {
  const std::string text = ReadCameraText(path);
  const size_t first = text.find_first_not_of(" \t\r\n");
  const bool xml = text[first] == '<';
  std::string parsed;
  *line_shift = 0;
  if (xml) {
    CheckXmlDepth(path, text);
    parsed = text;
  } else {
    parsed = PrepareYaml(path, text);
    *line_shift = parsed.compare(0, 10, "%YAML:1.0\n") == 0 &&
                         text.compare(first, 5, "%YAML") != 0
                     ? 1
                     : 0;
  }
  const int flags = cv::FileStorage::READ | cv::FileStorage::MEMORY |
                    (xml ? cv::FileStorage::FORMAT_XML : cv::FileStorage::FORMAT_YAML);
  CheckOpenCvParses(path, parsed, flags);
  try {
    storage->open(parsed, flags);
  } catch (const cv::Exception& e) {
    Fail(path, ParseProblem(e, *line_shift));
  } catch (const std::exception& e) {
    // OpenCV 4.6's YAML parser throws std::length_error on an empty key in
    // an indented map ("cam00:\n   : 2"; found by the camera_opencv fuzz
    // target).
    Fail(path, std::string("malformed camera file: OpenCV's parser failed (") + e.what() +
                   "; an empty key?)");
  }
  if (!storage->isOpened()) Fail(path, "cannot parse the camera file");
}

// poseinit's cameras of an opened file; `format` kAuto also takes an OpenCV
// calibration file.
CameraSet ReadYamlStorage(const std::string& path, const cv::FileStorage& storage,
                          int line_shift, const CameraReadOptions& options) {
  CameraSet set;
  set.base_dir = BaseDir(path);
  try {
    const cv::FileNode root = storage.root();
    const cv::FileNode version = storage["schema_version"];
    if (options.format == CameraFormat::kAuto && (!root.isMap() || version.isNone()) &&
        LooksLikeOpenCv(storage)) {
      return ReadOpenCvStorage(path, storage, line_shift, options);
    }
    if (!root.isMap()) Fail(path, "malformed camera file: the top level is not a map");
    if (version.isNone()) {
      Fail(path, "schema_version: missing (expected " + std::to_string(kSchemaVersion) +
                     "; an OpenCV calibration file needs camera_matrix, K or M1; "
                     "--camera-format names the format)");
    }
    if (!version.isInt() || static_cast<int>(version) != kSchemaVersion) {
      Fail(path, "schema_version: unsupported (expected " + std::to_string(kSchemaVersion) +
                     ")");
    }
    const cv::FileNode up = storage["up"];
    if (!up.isNone()) {
      try {
        const Eigen::Vector3d u = ReadMatrix(up, "up", 3, 1);
        if (!(u.norm() > 0)) throw NodeError("up: the zero vector");
        set.up = u;
      } catch (const NodeError& e) {
        Fail(path, e.what());
      }
    }
    const cv::FileNode cameras = storage["cameras"];
    if (cameras.isNone()) Fail(path, "cameras: missing");
    if (!cameras.isSeq()) Fail(path, "cameras: not a sequence");
    if (cameras.size() == 0) Fail(path, "cameras: empty");
    for (size_t i = 0; i < cameras.size(); ++i) {
      const cv::FileNode node = cameras[static_cast<int>(i)];
      std::string name;
      if (node.isMap() && node["name"].isString()) name = static_cast<std::string>(node["name"]);
      const std::string where = CameraLabel(i, name);
      Camera camera;
      try {
        camera = ReadYamlCamera(node);
      } catch (const NodeError& e) {
        Fail(path, where + ": " + e.what());
      }
      CheckCamera(camera, path, where);
      set.cameras.push_back(std::move(camera));
    }
  } catch (const cv::Exception& e) {
    Fail(path, ParseProblem(e, line_shift));
  }
  return set;
}

CameraSet ReadYaml(const std::string& path, const CameraReadOptions& options) {
  cv::FileStorage storage;
  int line_shift = 0;
  OpenStorage(path, &storage, &line_shift);
  return ReadYamlStorage(path, storage, line_shift, options);
}

// ---------------------------------------------------------------------------
// Middlebury *_par.txt.

CameraSet ReadMiddlebury(const std::string& path, const CameraReadOptions& options) {
  const std::vector<TextLine> lines = ReadTokenLines(path, /*comments=*/false);
  if (lines.empty()) Fail(path, "empty file (expected the number of cameras)");
  int count = 0;
  if (lines[0].tokens.size() == 1 && IsLargeInteger(lines[0].tokens[0])) {
    Fail(path, "line " + std::to_string(lines[0].number) + ": declares " + lines[0].tokens[0] +
                   " cameras but has " + std::to_string(lines.size() - 1) + " camera lines");
  }
  if (lines[0].tokens.size() != 1 || !ParseInt(lines[0].tokens[0], &count) || count <= 0) {
    Fail(path, "line " + std::to_string(lines[0].number) +
                   ": expected the number of cameras (a positive integer)");
  }
  if (static_cast<int>(lines.size()) - 1 != count) {
    Fail(path, "declares " + std::to_string(count) + " cameras but has " +
                   std::to_string(lines.size() - 1) + " camera lines");
  }
  CameraSet set;
  set.base_dir = BaseDir(path);
  for (int i = 0; i < count; ++i) {
    const TextLine& line = lines[i + 1];
    const std::string name = line.tokens[0];
    const std::string where = CameraLabel(i, name);
    const std::string at = where + ", line " + std::to_string(line.number);
    if (line.tokens.size() != 22) {
      Fail(path, at + ": " + std::to_string(line.tokens.size()) +
                     " fields, expected 22 (name k11..k33 r11..r33 t1 t2 t3)");
    }
    double v[21];
    for (int j = 0; j < 21; ++j) {
      const std::string what = j < 9    ? "k" + std::to_string(j / 3 + 1) + std::to_string(j % 3 + 1)
                               : j < 18 ? "r" + std::to_string((j - 9) / 3 + 1) +
                                              std::to_string((j - 9) % 3 + 1)
                                        : "t" + std::to_string(j - 17);
      v[j] = NumberAt(line, static_cast<size_t>(j + 1), path, where, what);
    }
    Eigen::Matrix3d k, r;
    k << v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8];
    r << v[9], v[10], v[11], v[12], v[13], v[14], v[15], v[16], v[17];
    const Eigen::Vector3d t(v[18], v[19], v[20]);
    int width = 0, height = 0;
    std::string image;
    ResolveImageSize(set.base_dir, name, path, at, options, &width, &height, &image);
    Camera camera;
    try {
      camera = CameraFromKRt(k, r, t, width, height);
    } catch (const std::invalid_argument& e) {
      Fail(path, at + ": " + e.what());
    }
    camera.name = name;
    camera.image = image;
    CheckCameraUnlessUnsized(camera, path, at);
    set.cameras.push_back(std::move(camera));
  }
  return set;
}

// ---------------------------------------------------------------------------
// Projection matrix text.

CameraSet ReadMatrices(const std::string& path) {
  const std::vector<TextLine> lines = ReadTokenLines(path, /*comments=*/true);
  if (lines.empty()) Fail(path, "no cameras (expected blocks of 'name width height [image]' "
                                "and three rows of four numbers)");
  CameraSet set;
  set.base_dir = BaseDir(path);
  size_t at_line = 0;
  for (size_t index = 0; at_line < lines.size(); ++index) {
    const TextLine& header = lines[at_line];
    const std::string name = header.tokens[0];
    const std::string where = CameraLabel(index, name);
    const std::string header_at = where + ", line " + std::to_string(header.number);
    if (header.tokens.size() != 3 && header.tokens.size() != 4) {
      Fail(path, header_at + ": expected 'name width height [image]', found " +
                     std::to_string(header.tokens.size()) + " fields");
    }
    int width = 0, height = 0;
    for (int k = 1; k <= 2; ++k) {
      if (IsLargeInteger(header.tokens[k])) {
        Fail(path, header_at + ": " + (k == 1 ? "width " : "height ") + header.tokens[k] +
                       " is out of range (at most 100000 pixels a side)");
      }
    }
    if (!ParseInt(header.tokens[1], &width) || !ParseInt(header.tokens[2], &height)) {
      Fail(path, header_at + ": width and height must be integers ('" + header.tokens[1] +
                     "', '" + header.tokens[2] + "')");
    }
    if (width <= 0 || height <= 0) {
      Fail(path, header_at + ": image size " + std::to_string(width) + "x" +
                     std::to_string(height) + " is not positive");
    }
    Eigen::Matrix<double, 3, 4> projection;
    for (int row = 0; row < 3; ++row) {
      const size_t l = at_line + 1 + row;
      if (l >= lines.size()) {
        Fail(path, where + ": the file ends before row " + std::to_string(row + 1) +
                       " of its projection matrix");
      }
      const TextLine& line = lines[l];
      if (line.tokens.size() != 4) {
        Fail(path, where + ", line " + std::to_string(line.number) + ": row " +
                       std::to_string(row + 1) + " of the projection matrix has " +
                       std::to_string(line.tokens.size()) + " fields, expected 4");
      }
      for (int col = 0; col < 4; ++col) {
        projection(row, col) =
            NumberAt(line, static_cast<size_t>(col), path, where,
                     "p" + std::to_string(row + 1) + std::to_string(col + 1));
      }
    }
    Camera camera;
    try {
      camera = CameraFromProjectionMatrix(projection, width, height);
    } catch (const std::invalid_argument& e) {
      Fail(path, header_at + ": " + e.what());
    }
    camera.name = name;
    if (header.tokens.size() == 4) camera.image = header.tokens[3];
    CheckCamera(camera, path, header_at);
    set.cameras.push_back(std::move(camera));
    at_line += 4;
  }
  return set;
}

// True when the first line holding something is a single integer (the
// camera count that opens a Middlebury file).
bool LooksLikeMiddlebury(const std::string& path) {
  const std::vector<TextLine> lines = ReadTokenLines(path, /*comments=*/false);
  int count = 0;
  return !lines.empty() && lines[0].tokens.size() == 1 && ParseInt(lines[0].tokens[0], &count);
}

// Throws unless a token of the matrix format can hold `value`.
void CheckToken(const std::string& value, const std::string& what, const std::string& path,
                const std::string& where) {
  const bool bad = value.empty() || value[0] == '#' ||
                   std::any_of(value.begin(), value.end(),
                               [](unsigned char c) { return std::isspace(c) != 0; });
  if (bad) {
    Fail(path, where + ": " + what + " '" + value +
                   "' cannot be written in the matrix format (empty, white space or a "
                   "leading '#')");
  }
}

}  // namespace camera_internal

using namespace camera_internal;  // NOLINT: this file's own helpers

std::string FindCameraFile(const std::string& dir) {
  std::error_code error;
  if (!fs::is_directory(dir, error)) {
    throw std::invalid_argument(dir + ": not a folder");
  }
  if (fs::is_regular_file(fs::path(dir) / "cameras.yaml", error)) {
    return (fs::path(dir) / "cameras.yaml").string();
  }
  std::vector<std::string> yaml, par, toml, xml, lists;
  std::vector<std::string> texts;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, error)) {
    if (!entry.is_regular_file(error)) continue;
    const std::string name = entry.path().filename().string();
    const std::string ext = Lower(entry.path().extension().string());
    if (ext == ".yaml" || ext == ".yml") yaml.push_back(entry.path().string());
    if (name.size() > 8 && name.compare(name.size() - 8, 8, "_par.txt") == 0) {
      par.push_back(entry.path().string());
    } else if (ext == ".txt" && name != "cameras.txt" && name != "images.txt" &&
               name != "points3D.txt") {
      texts.push_back(entry.path().string());
    }
    if (ext == ".toml") toml.push_back(entry.path().string());
    if (ext == ".xml") xml.push_back(entry.path().string());
  }
  std::sort(texts.begin(), texts.end());
  for (const std::string& text : texts) {
    try {
      if (DetectCameraFormat(text) == CameraFormat::kProjectionList) lists.push_back(text);
    } catch (const std::invalid_argument&) {
      // not a camera file
    }
  }
  std::vector<std::string> colmap;
  const std::string model = FindColmapModel(dir);
  if (!model.empty()) colmap.push_back(model);
  std::sort(yaml.begin(), yaml.end());
  if (yaml.size() > 1 && yaml.size() <= 1000 && xml.empty()) {
    // One OpenCV calibration file per camera: the folder is the camera set.
    bool all_opencv = true;
    for (const std::string& file : yaml) {
      try {
        cv::FileStorage storage;
        int line_shift = 0;
        OpenStorage(file, &storage, &line_shift);
        all_opencv = LooksLikeOpenCv(storage);
      } catch (const std::exception&) {
        all_opencv = false;
      }
      if (!all_opencv) break;
    }
    if (all_opencv) return dir;
  }
  for (std::vector<std::string>* candidates : {&yaml, &par, &colmap, &toml, &xml, &lists}) {
    std::sort(candidates->begin(), candidates->end());
    if (candidates->size() == 1) return candidates->front();
    if (candidates->size() > 1) {
      std::string list;
      for (const std::string& c : *candidates) list += (list.empty() ? "" : ", ") + c;
      throw std::invalid_argument(dir + ": several camera files (" + list +
                                  "); name the one to use");
    }
  }
  throw std::invalid_argument(
      dir + ": no camera file (looked for cameras.yaml, then *.yaml / *.yml, *_par.txt, a "
            "COLMAP model (cameras + images .txt or .bin) here or in sparse/0 or sparse, "
            "*.toml, *.xml, a projection-matrix list *.txt); give the camera file itself "
            "(--camera-format forces its format) or convert it with 'poseinit cameras "
            "convert'");
}

std::string ToString(CameraFormat format) {
  switch (format) {
    case CameraFormat::kAuto: return "auto";
    case CameraFormat::kPoseinit: return "poseinit";
    case CameraFormat::kMiddlebury: return "middlebury";
    case CameraFormat::kMatrixBlocks: return "matrices";
    case CameraFormat::kProjectionList: return "projections";
    case CameraFormat::kColmap: return "colmap";
    case CameraFormat::kOpenCv: return "opencv";
    case CameraFormat::kToml: return "toml";
  }
  return "auto";
}

bool ParseCameraFormat(const std::string& name, CameraFormat* format) {
  for (const CameraFormat f :
       {CameraFormat::kAuto, CameraFormat::kPoseinit, CameraFormat::kMiddlebury,
        CameraFormat::kMatrixBlocks, CameraFormat::kProjectionList, CameraFormat::kColmap,
        CameraFormat::kOpenCv, CameraFormat::kToml}) {
    if (ToString(f) == name) {
      *format = f;
      return true;
    }
  }
  return false;
}

CameraSet ReadCameraSet(const std::string& path, const CameraReadOptions& options) {
  std::error_code error;
  const bool pattern = path.find_first_of("*?[") != std::string::npos &&
                       (options.format == CameraFormat::kAuto ||
                        options.format == CameraFormat::kOpenCv);
  if (!fs::exists(path, error) && !pattern) Fail(path, "file not found");
  if (options.image_size &&
      (options.image_size->first <= 0 || options.image_size->second <= 0 ||
       options.image_size->first > 100000 || options.image_size->second > 100000)) {
    Fail(path, "image size " + std::to_string(options.image_size->first) + "x" +
                   std::to_string(options.image_size->second) +
                   " is not between 1 and 100000 pixels a side");
  }
  CameraFormat format = options.format;
  if (format == CameraFormat::kAuto) format = DetectCameraFormat(path);
  const bool folder = fs::is_directory(path, error);
  if (folder && format != CameraFormat::kColmap && format != CameraFormat::kOpenCv) {
    Fail(path, "a folder; the " + ToString(format) +
                   " format is a file (a folder holds a COLMAP model or OpenCV calibration "
                   "files)");
  }
  switch (format) {
    case CameraFormat::kPoseinit: {
      RequireFile(path);
      return ReadYaml(path, options);
    }
    case CameraFormat::kMiddlebury:
      RequireFile(path);
      return ReadMiddlebury(path, options);
    case CameraFormat::kMatrixBlocks:
      RequireFile(path);
      return ReadMatrices(path);
    case CameraFormat::kProjectionList: return ReadProjectionList(path, options);
    case CameraFormat::kColmap: return ReadColmap(path, options);
    case CameraFormat::kOpenCv: return ReadOpenCvCalibration(path, options);
    case CameraFormat::kToml: return ReadToml(path, options);
    case CameraFormat::kAuto: break;
  }
  Fail(path, "unknown camera file type (poseinit YAML/XML, Middlebury *_par.txt, projection "
             "matrices .txt, a COLMAP model, OpenCV calibration YAML/XML or anipose/Pose2Sim "
             "TOML; --camera-format names one)");
}

CameraSet ReadCameraSet(const std::string& path) {
  return ReadCameraSet(path, CameraReadOptions());
}

namespace {

// A double that reads back exactly and that every YAML reader takes as a
// real: 17 significant digits, always with a '.' ("1.0e+20", not "1e+20",
// which YAML 1.1 readers take as a string).
std::string YamlReal(double value) {
  char number[40];
  std::snprintf(number, sizeof(number), "%.17g", value);
  std::string text = number;
  if (text.find_first_of(".na") != std::string::npos) return text;  // also nan, inf
  const size_t e = text.find('e');
  if (e == std::string::npos) return text + ".0";
  return text.substr(0, e) + ".0" + text.substr(e);
}

// A double-quoted YAML string (so that "yes", "001" or "null" stay strings).
std::string YamlString(const std::string& path, const std::string& where,
                       const std::string& value) {
  std::string out = "\"";
  for (const char c : value) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      Fail(path, where + ": a name or image with a control character cannot be written");
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string YamlSequence(const double* values, int count) {
  std::string out = "[";
  for (int i = 0; i < count; ++i) out += (i == 0 ? "" : ", ") + YamlReal(values[i]);
  return out + "]";
}

// poseinit's YAML, written here rather than by cv::FileStorage so that a
// standard YAML reader also reads it: a "%YAML 1.1" directive (OpenCV reads
// any "%YAML 1.x"; its own "%YAML:1.0" is no YAML), matrices as flat
// row-major sequences (no !!opencv-matrix tag), strings double-quoted.
std::string CameraSetYaml(const std::string& path, const CameraSet& cameras) {
  std::ostringstream out;
  out << "%YAML 1.1\n---\n"
         "# poseinit camera set (schema_version 1).\n"
         "# x_camera = R x_world + t; the camera looks along +z, image x right, y down;\n"
         "# pixel (0, 0) is the centre of the top-left pixel. K = [fx 0 cx; 0 fy cy; 0 0 1]\n"
         "# in pixels, K, R (3x3) and t (3x1) row-major; distortion: OpenCV's k1 k2 p1 p2\n"
         "# [k3 [k4 k5 k6]]; image: the silhouette, relative to this file's folder.\n";
  out << "schema_version: " << kSchemaVersion << "\n";
  if (cameras.up) out << "up: " << YamlSequence(cameras.up->data(), 3) << "\n";
  out << "cameras:\n";
  for (size_t i = 0; i < cameras.cameras.size(); ++i) {
    const Camera& camera = cameras.cameras[i];
    const std::string where = CameraLabel(i, camera.name);
    const Eigen::Matrix3d k = camera.K();
    double kk[9], r[9];
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        kk[3 * a + b] = k(a, b);
        r[3 * a + b] = camera.camera_from_world_rotation(a, b);
      }
    }
    out << "  - name: " << YamlString(path, where, camera.name) << "\n";
    out << "    image: " << YamlString(path, where, camera.image) << "\n";
    out << "    width: " << camera.width << "\n";
    out << "    height: " << camera.height << "\n";
    out << "    K: " << YamlSequence(kk, 9) << "\n";
    out << "    distortion: "
        << YamlSequence(camera.distortion.data(), static_cast<int>(camera.distortion.size()))
        << "\n";
    out << "    R: " << YamlSequence(r, 9) << "\n";
    out << "    t: " << YamlSequence(camera.camera_from_world_translation.data(), 3) << "\n";
  }
  return out.str();
}

}  // namespace

void WriteCameraSet(const std::string& path, const CameraSet& cameras) {
  const std::string name = Lower(fs::path(path).filename().string());
  if (!EndsWith(name, ".yaml") && !EndsWith(name, ".yml") && !EndsWith(name, ".xml")) {
    Fail(path, "a camera set is written as .yaml, .yml or .xml");
  }
  if (cameras.cameras.empty()) Fail(path, "no cameras to write");
  for (size_t i = 0; i < cameras.cameras.size(); ++i) {
    CheckCamera(cameras.cameras[i], path, CameraLabel(i, cameras.cameras[i].name));
  }
  if (cameras.up && !(cameras.up->allFinite() && cameras.up->norm() > 0)) {
    Fail(path, "up: not a finite non-zero vector");
  }
  if (!EndsWith(name, ".xml")) {
    WriteFileBytes(path, CameraSetYaml(path, cameras));
    return;
  }
  // Written in memory, then one checked write (OpenCV does not report a
  // failed write, and would log its own message for a path it cannot open).
  std::string text;
  try {
    cv::FileStorage storage(path, cv::FileStorage::WRITE | cv::FileStorage::MEMORY |
                                      (EndsWith(name, ".xml") ? cv::FileStorage::FORMAT_XML
                                                              : cv::FileStorage::FORMAT_YAML));
    if (!storage.isOpened()) Fail(path, "cannot write the file");
    storage.writeComment(
        "poseinit camera set (schema_version 1).\n"
        "x_camera = R x_world + t; the camera looks along +z, image x right, y down;\n"
        "pixel (0, 0) is the centre of the top-left pixel. K = [fx 0 cx; 0 fy cy; 0 0 1]\n"
        "in pixels; distortion: OpenCV's k1 k2 p1 p2 [k3 [k4 k5 k6]]; image: the\n"
        "silhouette, relative to this file's folder.");
    storage << "schema_version" << kSchemaVersion;
    if (cameras.up) {
      storage << "up" << "[:" << cameras.up->x() << cameras.up->y() << cameras.up->z()
              << "]";
    }
    storage << "cameras" << "[";
    for (const Camera& camera : cameras.cameras) {
      cv::Mat k(3, 3, CV_64F), r(3, 3, CV_64F), t(3, 1, CV_64F);
      const Eigen::Matrix3d kk = camera.K();
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          k.at<double>(i, j) = kk(i, j);
          r.at<double>(i, j) = camera.camera_from_world_rotation(i, j);
        }
        t.at<double>(i) = camera.camera_from_world_translation(i);
      }
      storage << "{";
      storage << "name" << camera.name;
      storage << "image" << camera.image;
      storage << "width" << camera.width << "height" << camera.height;
      storage << "K" << k;
      storage << "distortion" << "[:";
      for (const double d : camera.distortion) storage << d;
      storage << "]";
      storage << "R" << r << "t" << t;
      storage << "}";
    }
    storage << "]";
    text = storage.releaseAndGetString();
  } catch (const cv::Exception& e) {
    Fail(path, "cannot write the camera file: " + e.msg);
  }
  WriteFileBytes(path, text);
}

void WriteProjectionMatrices(const std::string& path, const CameraSet& cameras) {
  if (cameras.cameras.empty()) Fail(path, "no cameras to write");
  std::ostringstream out;
  out << "# poseinit projection matrices: per camera, a line 'name width height "
         "[image]'\n# then the three rows of P = K [R | t] (x_camera = R x_world + t; "
         "pixel (0, 0)\n# is the centre of the top-left pixel).\n";
  char number[32];
  for (size_t i = 0; i < cameras.cameras.size(); ++i) {
    const Camera& camera = cameras.cameras[i];
    const std::string where = CameraLabel(i, camera.name);
    CheckCamera(camera, path, where);
    for (const double d : camera.distortion) {
      if (d != 0) {
        Fail(path, where + ": has lens distortion, which the matrix format cannot hold");
      }
    }
    const std::string name = camera.name.empty() ? "camera" + std::to_string(i) : camera.name;
    CheckToken(name, "name", path, where);
    out << name << " " << camera.width << " " << camera.height;
    if (!camera.image.empty()) {
      CheckToken(camera.image, "image", path, where);
      out << " " << camera.image;
    }
    out << "\n";
    const Eigen::Matrix<double, 3, 4> p = camera.ProjectionMatrix();
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 4; ++col) {
        std::snprintf(number, sizeof(number), "%.17g", p(row, col));
        out << (col == 0 ? "" : " ") << number;
      }
      out << "\n";
    }
  }
  WriteFileBytes(path, out.str());
}

Camera camera_internal::DecomposeProjectionMatrix(const Eigen::Matrix<double, 3, 4>& projection,
                                                 int width, int height) {
  if (!projection.allFinite()) {
    throw std::invalid_argument("projection matrix: not finite");
  }
  Eigen::Matrix<double, 3, 4> p = projection;
  Eigen::Matrix3d m = p.leftCols<3>();
  const double scale = m.cwiseAbs().maxCoeff();
  const double det = m.determinant();
  if (!(scale > 0) || !(std::abs(det) > 1e-12 * scale * scale * scale)) {
    throw std::invalid_argument("projection matrix: its left 3x3 block is singular");
  }
  // P and -P project alike; the sign with det > 0 puts the scene in front.
  if (det < 0) {
    p = -p;
    m = -m;
  }
  // RQ decomposition m = U Q (U upper triangular with a positive diagonal,
  // Q orthonormal) by Gram-Schmidt on the rows from the last: row 3 of m is
  // u33 q3, row 2 is u22 q2 + u23 q3, row 1 is u11 q1 + u12 q2 + u13 q3.
  // Each row is orthogonalised twice, which keeps Q orthonormal to rounding.
  Eigen::Matrix3d upper = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Zero();
  for (int i = 2; i >= 0; --i) {
    Eigen::Vector3d row = m.row(i).transpose();
    for (int pass = 0; pass < 2; ++pass) {
      for (int j = i + 1; j < 3; ++j) {
        const double c = rotation.row(j).dot(row);
        upper(i, j) += c;
        row -= c * rotation.row(j).transpose();
      }
    }
    upper(i, i) = row.norm();
    rotation.row(i) = row.transpose() / upper(i, i);
  }
  const Eigen::Vector3d translation = upper.triangularView<Eigen::Upper>().solve(p.col(3));
  return CameraFromKRt(upper, rotation, translation, width, height);
}

Camera CameraFromProjectionMatrix(const Eigen::Matrix<double, 3, 4>& projection, int width,
                                  int height) {
  Camera camera = DecomposeProjectionMatrix(projection, width, height);
  std::string why;
  if (!camera.Check(&why)) throw std::invalid_argument(why);
  return camera;
}

}  // namespace poseinit

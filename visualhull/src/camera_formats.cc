// Copyright poseinit authors. Camera importers: projection-matrix lists,
// COLMAP sparse models, OpenCV calibration files, anipose / Pose2Sim TOML,
// and the choice of a format by content.
#include "camera_formats.h"

#include <fnmatch.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <toml++/toml.h>

namespace poseinit {
namespace camera_internal {
namespace {

namespace fs = std::filesystem;

std::string Stem(const std::string& path) { return fs::path(path).stem().string(); }

// A rotation from a Rodrigues vector (axis times angle in radians).
Eigen::Matrix3d RotationFromRodrigues(const Eigen::Vector3d& r) {
  const double angle = r.norm();
  if (!(angle > 0)) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, r / angle).toRotationMatrix();
}

// Distortion coefficients poseinit's model holds: up to 8; OpenCV's 12 and 14
// (thin prism s1..s4, tilt tauX tauY) only when the extra ones are zero.
std::vector<double> FitDistortion(std::vector<double> d, const std::string& key) {
  if (d.size() > 14) {
    throw NodeError(key + ": " + std::to_string(d.size()) +
                    " coefficients (OpenCV has at most 14)");
  }
  for (size_t i = 8; i < d.size(); ++i) {
    if (d[i] != 0) {
      throw NodeError(key + ": coefficient " + std::to_string(i + 1) +
                      " (thin prism or tilt) is not 0; poseinit's model has k1 k2 p1 p2 "
                      "k3 k4 k5 k6");
    }
  }
  if (d.size() > 8) d.resize(8);
  return d;
}

// Calibration formats write "no distortion" as zeros (distortions = [0, 0,
// 0, 0, 0]); poseinit's camera then has none (an empty list), as the same
// camera read from poseinit's YAML.
std::vector<double> NoneIfZero(std::vector<double> d) {
  if (std::all_of(d.begin(), d.end(), [](double v) { return v == 0; })) d.clear();
  return d;
}

// ---------------------------------------------------------------------------
// Detection.

// The first bytes of a file (at most `bytes`).
std::string FileHead(const std::string& path, size_t bytes) {
  std::ifstream in(path, std::ios::binary);
  std::string head(bytes, '\0');
  in.read(head.data(), static_cast<std::streamsize>(bytes));
  head.resize(static_cast<size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  if (head.compare(0, 3, "\xEF\xBB\xBF") == 0) head.erase(0, 3);
  return head;
}

// Lines of `text` that hold something other than a '#' comment, split at
// white space (at most `count`).
std::vector<std::vector<std::string>> SignificantLines(const std::string& text, size_t count) {
  std::vector<std::vector<std::string>> lines;
  std::istringstream in(text);
  std::string line;
  while (lines.size() < count && std::getline(in, line)) {
    std::istringstream words(line);
    std::vector<std::string> tokens;
    std::string word;
    while (words >> word) tokens.push_back(word);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    lines.push_back(std::move(tokens));
  }
  return lines;
}

bool IsColmapModelName(const std::string& token) {
  return !token.empty() && std::all_of(token.begin(), token.end(), [](unsigned char c) {
    return std::isupper(c) != 0 || std::isdigit(c) != 0 || c == '_';
  }) && std::isupper(static_cast<unsigned char>(token[0])) != 0;
}

bool IsTomlKeyLine(const std::string& line) {
  // `key = value` (a bare or quoted key, maybe dotted) or a `[table]` header.
  const size_t start = line.find_first_not_of(" \t");
  if (start == std::string::npos) return false;
  if (line[start] == '[') {
    const size_t close = line.find(']', start);
    if (close == std::string::npos || close == start + 1) return false;
    const std::string name = line.substr(start + 1, close - start - 1);
    if (name.find_first_of(",:") != std::string::npos && name.find('"') == std::string::npos) {
      return false;  // a YAML / JSON flow sequence
    }
    const size_t rest = line.find_first_not_of(" \t]\r", close);
    return rest == std::string::npos || line[rest] == '#';
  }
  const size_t equals = line.find('=');
  const size_t colon = line.find(':');
  return equals != std::string::npos && (colon == std::string::npos || colon > equals);
}

// The format a file's name suggests (for ties and for files whose content
// says nothing: empty, binary, comments only); kAuto when none.
CameraFormat FormatByName(const std::string& name) {
  if (EndsWith(name, ".yaml") || EndsWith(name, ".yml") || EndsWith(name, ".xml")) {
    return CameraFormat::kPoseinit;
  }
  if (EndsWith(name, "_par.txt")) return CameraFormat::kMiddlebury;
  if (name == "cameras.txt" || name == "images.txt" || EndsWith(name, ".bin")) {
    return CameraFormat::kColmap;
  }
  if (EndsWith(name, ".txt")) return CameraFormat::kMatrixBlocks;
  if (EndsWith(name, ".toml")) return CameraFormat::kToml;
  return CameraFormat::kAuto;
}

CameraFormat DetectFileFormat(const std::string& path) {
  const std::string name = Lower(fs::path(path).filename().string());
  const std::string head = FileHead(path, 1 << 16);
  if (head.find('\0') != std::string::npos) return FormatByName(name);
  const size_t first = head.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return FormatByName(name);
  if (head[first] == '<') return CameraFormat::kPoseinit;  // XML (poseinit or OpenCV)
  if (head.compare(first, 5, "%YAML") == 0 || head.compare(first, 3, "---") == 0) {
    return CameraFormat::kPoseinit;  // YAML (poseinit or OpenCV)
  }
  std::istringstream in(head);
  std::string line;
  while (std::getline(in, line)) {
    const size_t at = line.find_first_not_of(" \t\r");
    if (at == std::string::npos || line[at] == '#') continue;
    if (IsTomlKeyLine(line)) return CameraFormat::kToml;
    break;
  }
  const std::vector<std::vector<std::string>> lines = SignificantLines(head, 2);
  if (lines.empty()) return FormatByName(name);
  int count = 0;
  if (lines[0].size() == 1 && (ParseInt(lines[0][0], &count) || IsLargeInteger(lines[0][0]))) {
    // Middlebury (name + 21 numbers) or a projection-matrix list (name + 12).
    if (lines.size() > 1 && lines[1].size() == 13) return CameraFormat::kProjectionList;
    if (lines.size() > 1 && lines[1].size() == 22) return CameraFormat::kMiddlebury;
    if (EndsWith(name, "_par.txt")) return CameraFormat::kMiddlebury;
    return lines.size() > 1 && lines[1].size() > 17 ? CameraFormat::kMiddlebury
                                                    : CameraFormat::kProjectionList;
  }
  if (EndsWith(name, "_par.txt")) return CameraFormat::kMiddlebury;
  if (lines[0].size() >= 5 && ParseInt(lines[0][0], &count) && IsColmapModelName(lines[0][1])) {
    return CameraFormat::kColmap;  // cameras.txt: id MODEL width height params
  }
  if ((name == "images.txt" || name == "cameras.txt") && ParseInt(lines[0][0], &count)) {
    return CameraFormat::kColmap;
  }
  if ((lines[0].size() == 3 || lines[0].size() == 4) && ParseInt(lines[0][1], &count) &&
      ParseInt(lines[0][2], &count)) {
    return CameraFormat::kMatrixBlocks;
  }
  const CameraFormat by_name = FormatByName(name);
  if (by_name != CameraFormat::kAuto) return by_name;
  if (head.find(':') != std::string::npos) return CameraFormat::kPoseinit;  // YAML
  return CameraFormat::kAuto;
}

}  // namespace

CameraFormat DetectCameraFormat(const std::string& path) {
  std::error_code error;
  if (fs::is_directory(path, error)) {
    if (!FindColmapModel(path).empty()) return CameraFormat::kColmap;
    for (const fs::directory_entry& entry : fs::directory_iterator(path, error)) {
      const std::string ext = Lower(entry.path().extension().string());
      if (ext == ".yaml" || ext == ".yml" || ext == ".xml") return CameraFormat::kOpenCv;
    }
    if (FormatByName(Lower(fs::path(path).filename().string())) != CameraFormat::kAuto) {
      RequireFile(path);  // "sub.yaml" a folder: "not a regular file"
    }
    Fail(path, "a folder without a COLMAP model (cameras + images .txt or .bin, here or in "
               "sparse/0 or sparse) or OpenCV calibration files (*.yaml, *.yml, *.xml)");
  }
  if (!fs::exists(path, error) && path.find_first_of("*?[") != std::string::npos) {
    return CameraFormat::kOpenCv;  // a glob of OpenCV calibration files
  }
  RequireFile(path);
  return DetectFileFormat(path);
}

// ---------------------------------------------------------------------------
// Projection-matrix lists.

CameraSet ReadProjectionList(const std::string& path, const CameraReadOptions& options) {
  RequireFile(path);
  const std::vector<TextLine> lines = ReadTokenLines(path, /*comments=*/true);
  if (lines.empty()) Fail(path, "empty file (expected the number of cameras)");
  const TextLine& first = lines[0];
  int count = 0;
  if (first.tokens.size() != 1 || IsLargeInteger(first.tokens[0]) ||
      !ParseInt(first.tokens[0], &count) || count <= 0 ||
      static_cast<size_t>(count) > kMaxCameras) {
    Fail(path, "line " + std::to_string(first.number) +
                   ": expected the number of cameras (an integer from 1 to " +
                   std::to_string(kMaxCameras) + "), found '" +
                   (first.tokens.empty() ? std::string() : first.tokens[0].substr(0, 40)) +
                   (first.tokens.size() > 1 ? " ...'" : "'"));
  }
  if (lines.size() - 1 != static_cast<size_t>(count)) {
    Fail(path, "line " + std::to_string(first.number) + ": declares " +
                   std::to_string(count) + " cameras but has " +
                   std::to_string(lines.size() - 1) + " camera lines");
  }
  CameraSet set;
  set.base_dir = BaseDir(path);
  for (int i = 0; i < count; ++i) {
    const TextLine& line = lines[static_cast<size_t>(i) + 1];
    const std::string name = line.tokens[0];
    const std::string where = CameraLabel(static_cast<size_t>(i), name);
    const std::string at = where + ", line " + std::to_string(line.number);
    if (line.tokens.size() != 13) {
      Fail(path, at + ": " + std::to_string(line.tokens.size()) +
                     " fields, expected 13 (name p11 p12 p13 p14 p21 ... p34)");
    }
    Eigen::Matrix<double, 3, 4> projection;
    for (int j = 0; j < 12; ++j) {
      projection(j / 4, j % 4) =
          NumberAt(line, static_cast<size_t>(j + 1), path, where,
                   "p" + std::to_string(j / 4 + 1) + std::to_string(j % 4 + 1));
    }
    int width = 0, height = 0;
    std::string image;
    ResolveImageSize(set.base_dir, name, path, at, options, &width, &height, &image);
    Camera camera;
    try {
      camera = DecomposeProjectionMatrix(projection, width, height);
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
// COLMAP.

namespace {

struct ColmapIntrinsics {
  int model_id = -1;
  std::string model;
  uint64_t width = 0, height = 0;
  std::vector<double> params;
  std::string where;  // for messages: "camera id 3"
};

struct ColmapImage {
  int64_t id = 0;
  double q[4] = {1, 0, 0, 0};  // qw qx qy qz
  double t[3] = {0, 0, 0};
  int64_t camera_id = 0;
  std::string name;
  std::string where;  // "image id 5 (a.jpg), line 12"
};

struct ColmapModelInfo {
  const char* name;
  int id;
  int params;
};
constexpr ColmapModelInfo kColmapModels[] = {
    {"SIMPLE_PINHOLE", 0, 3}, {"PINHOLE", 1, 4},      {"SIMPLE_RADIAL", 2, 4},
    {"RADIAL", 3, 5},         {"OPENCV", 4, 8},       {"OPENCV_FISHEYE", 5, 8},
    {"FULL_OPENCV", 6, 12},   {"FOV", 7, 5},          {"SIMPLE_RADIAL_FISHEYE", 8, 4},
    {"RADIAL_FISHEYE", 9, 5}, {"THIN_PRISM_FISHEYE", 10, 12}, {"RAD_TAN_THIN_PRISM_FISHEYE", 11, 16},
};

const ColmapModelInfo* ColmapModelById(int id) {
  for (const ColmapModelInfo& m : kColmapModels) {
    if (m.id == id) return &m;
  }
  return nullptr;
}
const ColmapModelInfo* ColmapModelByName(const std::string& name) {
  for (const ColmapModelInfo& m : kColmapModels) {
    if (name == m.name) return &m;
  }
  return nullptr;
}

// Reads a little-endian binary file with every read checked against its size.
class BinaryReader {
 public:
  explicit BinaryReader(const std::string& path) : path_(path), in_(path, std::ios::binary) {
    std::error_code error;
    size_ = fs::file_size(path, error);
    if (error || !in_) Fail(path, "cannot open the file");
  }
  uint64_t Remaining() const { return size_ - at_; }
  void Need(uint64_t bytes, const std::string& what) {
    if (bytes > Remaining()) {
      Fail(path_, what + ": the file is truncated (needs " + std::to_string(bytes) +
                      " more bytes at byte " + std::to_string(at_) + " of " +
                      std::to_string(size_) + ")");
    }
  }
  template <typename T>
  T Read(const std::string& what) {
    Need(sizeof(T), what);
    unsigned char bytes[sizeof(T)];
    in_.read(reinterpret_cast<char*>(bytes), sizeof(T));
    if (!in_) Fail(path_, what + ": read error");
    at_ += sizeof(T);
    // Little endian to the host's order (poseinit runs on little-endian hosts;
    // assembled by bytes so that it is right on any).
    uint64_t bits = 0;
    for (size_t i = 0; i < sizeof(T); ++i) bits |= static_cast<uint64_t>(bytes[i]) << (8 * i);
    T value;
    if constexpr (sizeof(T) == 8) {
      const uint64_t v = bits;
      std::memcpy(&value, &v, 8);
    } else {
      const uint32_t v = static_cast<uint32_t>(bits);
      std::memcpy(&value, &v, 4);
    }
    return value;
  }
  // A NUL-terminated string of at most 4096 bytes.
  std::string ReadString(const std::string& what) {
    std::string text;
    for (;;) {
      Need(1, what);
      const int c = in_.get();
      if (c == EOF) Fail(path_, what + ": read error");
      ++at_;
      if (c == 0) return text;
      text += static_cast<char>(c);
      if (text.size() > 4096) Fail(path_, what + ": the name is longer than 4096 bytes");
    }
  }
  void Skip(uint64_t bytes, const std::string& what) {
    Need(bytes, what);
    in_.seekg(static_cast<std::streamoff>(bytes), std::ios::cur);
    at_ += bytes;
  }
  uint64_t size() const { return size_; }

 private:
  std::string path_;
  std::ifstream in_;
  uint64_t size_ = 0;
  uint64_t at_ = 0;
};

void CheckCount(const std::string& path, uint64_t count, uint64_t min_bytes, uint64_t remaining,
                const std::string& what) {
  if (count > kMaxCameras) {
    Fail(path, std::to_string(count) + " " + what + ", more than the " +
                   std::to_string(kMaxCameras) + " poseinit reads");
  }
  if (count * min_bytes > remaining) {
    Fail(path, std::to_string(count) + " " + what + " declared, more than the file's " +
                   std::to_string(remaining) + " remaining bytes can hold");
  }
}

std::map<int64_t, ColmapIntrinsics> ReadColmapCamerasBin(const std::string& path) {
  BinaryReader in(path);
  const uint64_t count = in.Read<uint64_t>("the number of cameras");
  CheckCount(path, count, 24 + 3 * 8, in.Remaining(), "cameras");
  std::map<int64_t, ColmapIntrinsics> cameras;
  for (uint64_t i = 0; i < count; ++i) {
    const std::string record = "camera record #" + std::to_string(i);
    ColmapIntrinsics c;
    const int32_t id = in.Read<int32_t>(record);
    c.where = "camera id " + std::to_string(id);
    c.model_id = in.Read<int32_t>(c.where);
    c.width = in.Read<uint64_t>(c.where);
    c.height = in.Read<uint64_t>(c.where);
    const ColmapModelInfo* model = ColmapModelById(c.model_id);
    if (model == nullptr) {
      Fail(path, c.where + ": unknown camera model id " + std::to_string(c.model_id));
    }
    c.model = model->name;
    c.params.resize(static_cast<size_t>(model->params));
    in.Need(8 * static_cast<uint64_t>(model->params), c.where);
    for (double& p : c.params) p = in.Read<double>(c.where);
    if (!cameras.emplace(id, c).second) Fail(path, c.where + ": a second camera with this id");
  }
  if (in.Remaining() != 0) {
    Fail(path, std::to_string(in.Remaining()) + " bytes after the last camera");
  }
  return cameras;
}

std::vector<ColmapImage> ReadColmapImagesBin(const std::string& path) {
  BinaryReader in(path);
  const uint64_t count = in.Read<uint64_t>("the number of images");
  CheckCount(path, count, 4 + 7 * 8 + 4 + 1 + 8, in.Remaining(), "images");
  std::vector<ColmapImage> images;
  images.reserve(static_cast<size_t>(count));
  for (uint64_t i = 0; i < count; ++i) {
    const std::string record = "image record #" + std::to_string(i);
    ColmapImage image;
    image.id = in.Read<int32_t>(record);
    image.where = "image id " + std::to_string(image.id);
    for (double& q : image.q) q = in.Read<double>(image.where);
    for (double& t : image.t) t = in.Read<double>(image.where);
    image.camera_id = in.Read<int32_t>(image.where);
    image.name = in.ReadString(image.where);
    image.where += " (" + Printable(image.name) + ")";
    const uint64_t points = in.Read<uint64_t>(image.where);
    if (points > in.Remaining() / 24) {
      Fail(path, image.where + ": " + std::to_string(points) +
                     " 2D points declared, more than the file's remaining bytes can hold");
    }
    in.Skip(points * 24, image.where);
    images.push_back(std::move(image));
  }
  if (in.Remaining() != 0) {
    Fail(path, std::to_string(in.Remaining()) + " bytes after the last image");
  }
  return images;
}

// The lines of a COLMAP text file with their numbers, '#' comment lines left
// out, blank lines kept (an image without 2D points has a blank second line).
std::vector<std::pair<int, std::string>> ColmapLines(const std::string& path) {
  std::istringstream in(ReadCameraText(path));
  std::vector<std::pair<int, std::string>> lines;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t at = line.find_first_not_of(" \t");
    if (at != std::string::npos && line[at] == '#') continue;
    lines.emplace_back(number, line);
    if (lines.size() > 2 * kMaxCameras + 2) {
      Fail(path, "more than " + std::to_string(kMaxCameras) + " records");
    }
  }
  return lines;
}

std::vector<std::string> Split(const std::string& line) {
  std::istringstream words(line);
  std::vector<std::string> tokens;
  std::string word;
  while (words >> word) tokens.push_back(word);
  return tokens;
}

double ColmapNumber(const std::string& path, const std::string& where, const std::string& token,
                    const std::string& what) {
  double value = 0;
  if (!ParseDouble(token, &value)) {
    Fail(path, where + ": " + what + " '" + token.substr(0, 40) + "' is not a finite number");
  }
  return value;
}

int64_t ColmapId(const std::string& path, const std::string& where, const std::string& token,
                 const std::string& what) {
  int value = 0;
  if (!ParseInt(token, &value)) {
    Fail(path, where + ": " + what + " '" + token.substr(0, 40) + "' is not an integer");
  }
  return value;
}

std::map<int64_t, ColmapIntrinsics> ReadColmapCamerasTxt(const std::string& path) {
  std::map<int64_t, ColmapIntrinsics> cameras;
  for (const auto& [number, line] : ColmapLines(path)) {
    const std::vector<std::string> tokens = Split(line);
    if (tokens.empty()) continue;
    const std::string at = "line " + std::to_string(number);
    if (tokens.size() < 4) {
      Fail(path, at + ": expected 'CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]', found " +
                     std::to_string(tokens.size()) + " fields");
    }
    const int64_t id = ColmapId(path, at, tokens[0], "camera id");
    ColmapIntrinsics c;
    c.where = "camera id " + std::to_string(id) + ", " + at;
    c.model = tokens[1];
    const ColmapModelInfo* model = ColmapModelByName(c.model);
    if (model == nullptr) {
      Fail(path, c.where + ": unknown camera model '" + c.model.substr(0, 40) + "'");
    }
    c.model_id = model->id;
    int width = 0, height = 0;
    if (!ParseInt(tokens[2], &width) || !ParseInt(tokens[3], &height) || width < 0 ||
        height < 0) {
      Fail(path, c.where + ": width and height must be non-negative integers ('" +
                     tokens[2].substr(0, 20) + "', '" + tokens[3].substr(0, 20) + "')");
    }
    c.width = static_cast<uint64_t>(width);
    c.height = static_cast<uint64_t>(height);
    if (tokens.size() != 4 + static_cast<size_t>(model->params)) {
      Fail(path, c.where + ": " + c.model + " has " + std::to_string(model->params) +
                     " parameters, found " + std::to_string(tokens.size() - 4));
    }
    for (size_t i = 4; i < tokens.size(); ++i) {
      c.params.push_back(
          ColmapNumber(path, c.where, tokens[i], "parameter " + std::to_string(i - 3)));
    }
    if (!cameras.emplace(id, c).second) Fail(path, c.where + ": a second camera with this id");
  }
  return cameras;
}

// images.txt is read as a stream: its 2D points lines make it large (tens
// of MB for a real model) and are skipped unread; an image line longer than
// 64 KB is refused.
std::vector<ColmapImage> ReadColmapImagesTxt(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot open the file");
  std::vector<ColmapImage> images;
  std::string line;
  int number = 0;
  for (;;) {
    line.clear();
    int c = 0;
    while ((c = in.get()) != EOF && c != '\n') {
      line += static_cast<char>(c);
      if (line.size() > 65536) {
        Fail(path, "line " + std::to_string(number + 1) + ": longer than 64 KB");
      }
    }
    if (c == EOF && line.empty()) break;
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::vector<std::string> tokens = Split(line);
    if (tokens.empty() || tokens[0][0] == '#') continue;  // comments, blank lines
    const std::string at = "line " + std::to_string(number);
    if (tokens.size() != 10) {
      Fail(path, at + ": expected 'IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME', found " +
                     std::to_string(tokens.size()) + " fields");
    }
    if (images.size() >= kMaxCameras) {
      Fail(path, at + ": more than " + std::to_string(kMaxCameras) + " images");
    }
    ColmapImage image;
    image.id = ColmapId(path, at, tokens[0], "image id");
    image.name = tokens[9];
    image.where = "image id " + std::to_string(image.id) + " (" + Printable(image.name) + "), " + at;
    static const char* const kNames[] = {"QW", "QX", "QY", "QZ", "TX", "TY", "TZ"};
    for (int k = 0; k < 4; ++k) image.q[k] = ColmapNumber(path, image.where, tokens[1 + k], kNames[k]);
    for (int k = 0; k < 3; ++k) {
      image.t[k] = ColmapNumber(path, image.where, tokens[5 + k], kNames[4 + k]);
    }
    image.camera_id = ColmapId(path, image.where, tokens[8], "camera id");
    images.push_back(std::move(image));
    // The image's 2D points line, not needed.
    in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
    ++number;
  }
  if (in.bad()) Fail(path, "read error");
  return images;
}

// A COLMAP camera as poseinit's: the principal point moved by -0.5 px
// (COLMAP puts the centre of the top-left pixel at (0.5, 0.5), poseinit at
// (0, 0)), the radial models' coefficients as OpenCV's k1, k2.
Camera ColmapCamera(const std::string& path, const std::string& where,
                    const ColmapIntrinsics& c) {
  Camera camera;
  if (c.width == 0 || c.height == 0 || c.width > 100000 || c.height > 100000) {
    Fail(path, where + ": image size " + std::to_string(c.width) + "x" +
                   std::to_string(c.height) + " is not between 1 and 100000 pixels a side");
  }
  camera.width = static_cast<int>(c.width);
  camera.height = static_cast<int>(c.height);
  const std::vector<double>& p = c.params;
  for (const double v : p) {
    if (!std::isfinite(v)) Fail(path, where + ": a parameter of " + c.model + " is not finite");
  }
  switch (c.model_id) {
    case 0:  // SIMPLE_PINHOLE: f cx cy
      camera.fx = camera.fy = p[0];
      camera.cx = p[1];
      camera.cy = p[2];
      break;
    case 1:  // PINHOLE: fx fy cx cy
      camera.fx = p[0];
      camera.fy = p[1];
      camera.cx = p[2];
      camera.cy = p[3];
      break;
    case 2:  // SIMPLE_RADIAL: f cx cy k
      camera.fx = camera.fy = p[0];
      camera.cx = p[1];
      camera.cy = p[2];
      camera.distortion = {p[3], 0, 0, 0};
      break;
    case 3:  // RADIAL: f cx cy k1 k2
      camera.fx = camera.fy = p[0];
      camera.cx = p[1];
      camera.cy = p[2];
      camera.distortion = {p[3], p[4], 0, 0};
      break;
    case 4:  // OPENCV: fx fy cx cy k1 k2 p1 p2
      camera.fx = p[0];
      camera.fy = p[1];
      camera.cx = p[2];
      camera.cy = p[3];
      camera.distortion = {p[4], p[5], p[6], p[7]};
      break;
    default:
      Fail(path, where + ": camera model " + c.model +
                     " is not one poseinit reads (SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, "
                     "RADIAL, OPENCV); undistort the images with COLMAP's image_undistorter, "
                     "which writes a PINHOLE model");
  }
  camera.cx -= 0.5;
  camera.cy -= 0.5;
  camera.distortion = NoneIfZero(camera.distortion);
  return camera;
}

// The folder COLMAP's image names are relative to: the model's folder or an
// ancestor (up to three levels), itself or its `images`, the first where the
// first image exists; "" (the model's folder) when none.
std::string ColmapImageFolder(const std::string& model_dir, const std::string& first_name) {
  std::error_code error;
  std::string up;
  for (int level = 0; level <= 3; ++level) {
    for (const char* sub : {"", "images"}) {
      fs::path relative = fs::path(up) / sub;
      if (fs::is_regular_file(fs::path(model_dir) / relative / first_name, error)) {
        return relative.lexically_normal().string();
      }
    }
    up += "../";
  }
  return "";
}

}  // namespace

std::string FindColmapModel(const std::string& dir) {
  std::error_code error;
  for (const fs::path& folder :
       {fs::path(dir), fs::path(dir) / "sparse" / "0", fs::path(dir) / "sparse"}) {
    for (const char* ext : {".txt", ".bin"}) {
      if (fs::is_regular_file(folder / (std::string("cameras") + ext), error) &&
          fs::is_regular_file(folder / (std::string("images") + ext), error)) {
        return (folder / (std::string("cameras") + ext)).string();
      }
    }
  }
  return "";
}

CameraSet ReadColmap(const std::string& path, const CameraReadOptions& /*options*/) {
  std::error_code error;
  std::string cameras_file;
  if (fs::is_directory(path, error)) {
    cameras_file = FindColmapModel(path);
    if (cameras_file.empty()) {
      Fail(path, "no COLMAP model (cameras.txt + images.txt or cameras.bin + images.bin) "
                 "here, in sparse/0 or in sparse");
    }
  } else {
    RequireFile(path);
    const std::string name = Lower(fs::path(path).filename().string());
    const fs::path folder = fs::path(path).parent_path();
    if (name == "cameras.txt" || name == "images.txt") {
      cameras_file = (folder / "cameras.txt").string();
    } else if (name == "cameras.bin" || name == "images.bin") {
      cameras_file = (folder / "cameras.bin").string();
    } else {
      Fail(path, "not a COLMAP model file (a COLMAP model is a folder, or its cameras.txt / "
                 "cameras.bin beside images.txt / images.bin)");
    }
  }
  const bool binary = EndsWith(cameras_file, ".bin");
  const std::string images_file =
      (fs::path(cameras_file).parent_path() / (binary ? "images.bin" : "images.txt")).string();
  RequireFile(cameras_file);
  RequireFile(images_file);
  const std::map<int64_t, ColmapIntrinsics> intrinsics =
      binary ? ReadColmapCamerasBin(cameras_file) : ReadColmapCamerasTxt(cameras_file);
  std::vector<ColmapImage> images =
      binary ? ReadColmapImagesBin(images_file) : ReadColmapImagesTxt(images_file);
  if (images.empty()) Fail(images_file, "no images (no registered camera poses)");
  std::sort(images.begin(), images.end(),
            [](const ColmapImage& a, const ColmapImage& b) { return a.id < b.id; });
  CameraSet set;
  set.base_dir = fs::path(cameras_file).parent_path().string();
  const std::string image_folder = ColmapImageFolder(set.base_dir, images.front().name);
  for (size_t i = 0; i < images.size(); ++i) {
    const ColmapImage& image = images[i];
    const std::string where = CameraLabel(i, image.name) + ", " + image.where;
    if (i > 0 && images[i - 1].id == image.id) Fail(images_file, where + ": a second image with this id");
    const auto found = intrinsics.find(image.camera_id);
    if (found == intrinsics.end()) {
      Fail(images_file, where + ": camera id " + std::to_string(image.camera_id) +
                            " is not in " + cameras_file);
    }
    Camera camera = ColmapCamera(cameras_file, CameraLabel(i, image.name) + ", " +
                                                   found->second.where,
                                 found->second);
    const Eigen::Quaterniond q(image.q[0], image.q[1], image.q[2], image.q[3]);
    const double norm = q.norm();
    if (!std::isfinite(norm) || std::abs(norm - 1) > 1e-3) {
      Fail(images_file, where + ": the quaternion QW QX QY QZ has norm " +
                            std::to_string(norm) + ", not 1");
    }
    for (const double v : image.t) {
      if (!std::isfinite(v)) Fail(images_file, where + ": TX TY TZ is not finite");
    }
    camera.camera_from_world_rotation = q.normalized().toRotationMatrix();
    camera.camera_from_world_translation = Eigen::Vector3d(image.t[0], image.t[1], image.t[2]);
    camera.name = image.name;
    camera.image = (fs::path(image_folder) / image.name).lexically_normal().string();
    CheckCamera(camera, images_file, where);
    set.cameras.push_back(std::move(camera));
  }
  return set;
}

// ---------------------------------------------------------------------------
// OpenCV calibration files.

namespace {

const char* const kMatrixKeys[] = {"camera_matrix", "cameraMatrix", "K", "M1", "M"};
const char* const kDistortionKeys[] = {"distortion_coefficients", "dist_coeffs", "distCoeffs",
                                       "D", "D1", "distortion"};

bool HasCameraMatrix(const cv::FileNode& node) {
  if (!node.isMap()) return false;
  for (const char* key : kMatrixKeys) {
    if (!node[key].isNone()) return true;
  }
  return false;
}

// The first of `keys` that `node` has, or an empty string.
std::string FirstKey(const cv::FileNode& node, const char* const* keys, size_t count) {
  for (size_t i = 0; i < count; ++i) {
    if (!node[keys[i]].isNone()) return keys[i];
  }
  return "";
}

// A 3-vector: a sequence or a 3x1 / 1x3 matrix.
Eigen::Vector3d ReadVector3(const cv::FileNode& node, const std::string& key) {
  return ReadMatrix(node, key, 3, 1);
}

Camera ReadOpenCvCamera(const cv::FileNode& node, const std::string& base_dir,
                        const std::string& path, const std::string& where,
                        const CameraReadOptions& options, std::string* name) {
  if (!node.isMap()) throw NodeError("not a map of camera_matrix, distortion_coefficients, ...");
  if (!node["name"].isNone()) *name = ReadString(node["name"], "name");
  std::string image;
  if (!node["image"].isNone()) image = ReadString(node["image"], "image");
  const std::string k_key = FirstKey(node, kMatrixKeys, std::size(kMatrixKeys));
  if (k_key.empty()) throw NodeError("camera_matrix (or K, M1): missing");
  const Eigen::Matrix3d k = ReadMatrix(node[k_key], k_key, 3, 3);
  std::vector<double> distortion;
  const std::string d_key = FirstKey(node, kDistortionKeys, std::size(kDistortionKeys));
  if (!d_key.empty()) distortion = FitDistortion(ReadDistortion(node[d_key], d_key), d_key);
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  if (!node["rvec"].isNone() || !node["tvec"].isNone()) {
    r = RotationFromRodrigues(ReadVector3(Required(node, "rvec"), "rvec"));
    t = ReadVector3(Required(node, "tvec"), "tvec");
  } else if (!node["R"].isNone() || !node["T"].isNone()) {
    const cv::FileNode rn = Required(node, "R");
    const bool vector = (rn.isSeq() && rn.size() == 3) ||
                        (rn.isMap() && rn["data"].isSeq() && rn["data"].size() == 3);
    r = vector ? RotationFromRodrigues(ReadVector3(rn, "R")) : Eigen::Matrix3d(ReadMatrix(rn, "R", 3, 3));
    t = ReadVector3(Required(node, "T"), "T");
  } else {
    throw NodeError(std::string("no rvec/tvec or R/T: the camera's pose is needed "
                                "(camera_from_world)") +
                    (node["extrinsic_parameters"].isNone()
                         ? ""
                         : " (extrinsic_parameters are the calibration board's poses, not the "
                           "camera's)"));
  }
  int width = 0, height = 0;
  bool sized = false;
  for (const auto& [wk, hk] : {std::pair<const char*, const char*>{"image_width", "image_height"},
                               {"width", "height"}}) {
    if (!node[wk].isNone() || !node[hk].isNone()) {
      width = ReadInt(Required(node, wk), wk);
      height = ReadInt(Required(node, hk), hk);
      if (width <= 0 || height <= 0 || width > 100000 || height > 100000) {
        throw NodeError(std::string(wk) + ", " + hk + ": " + std::to_string(width) + "x" +
                        std::to_string(height) + " is not 1 to 100000 pixels a side");
      }
      sized = true;
      break;
    }
  }
  for (const char* key : {"image_size", "imageSize", "size"}) {
    if (sized || node[key].isNone()) continue;
    const Eigen::MatrixXd size = ReadMatrix(node[key], key, 2, 1);
    if (size(0) != std::floor(size(0)) || size(1) != std::floor(size(1)) ||
        !(size(0) >= 1 && size(0) <= 1e5 && size(1) >= 1 && size(1) <= 1e5)) {
      throw NodeError(std::string(key) + ": not two whole numbers of pixels from 1 to 100000");
    }
    width = static_cast<int>(size(0));
    height = static_cast<int>(size(1));
    sized = true;
  }
  if (!sized) {
    ResolveImageSize(base_dir, image.empty() ? *name : image, path, where, options, &width,
                     &height, &image);
  } else if (image.empty()) {
    image = FindImage(base_dir, *name);
  }
  Camera camera;
  try {
    camera = CameraFromKRt(k, r, t, width, height);
  } catch (const std::invalid_argument& e) {
    throw NodeError(k_key + ": " + e.what());
  }
  camera.distortion = NoneIfZero(distortion);
  camera.name = *name;
  camera.image = image;
  return camera;
}

// One camera of an opened file: read, named in messages, checked.
void AddOpenCvCamera(const cv::FileNode& node, const std::string& default_name,
                     const std::string& path, const std::string& base_dir,
                     const CameraReadOptions& options, CameraSet* set) {
  const size_t index = set->cameras.size();
  std::string name = default_name;
  if (node.isMap() && node["name"].isString()) name = static_cast<std::string>(node["name"]);
  const std::string where = CameraLabel(index, name);
  Camera camera;
  try {
    camera = ReadOpenCvCamera(node, base_dir, path, where, options, &name);
  } catch (const NodeError& e) {
    Fail(path, where + ": " + e.what());
  }
  CheckCameraUnlessUnsized(camera, path, where);
  set->cameras.push_back(std::move(camera));
  if (set->cameras.size() > kMaxCameras) {
    Fail(path, "more than " + std::to_string(kMaxCameras) + " cameras");
  }
}

// stereoCalibrate's file (M1 D1 M2 D2 R T [R1 R2 P1 P2 Q E F]): camera 1 at
// the world's origin (identity pose), camera 2 at R, T (camera2_from_camera1,
// as stereoCalibrate returns them).
void AddStereoCameras(const cv::FileNode& root, const std::string& path,
                      const std::string& base_dir, const CameraReadOptions& options,
                      CameraSet* set) {
  for (int index = 1; index <= 2; ++index) {
    const std::string m = "M" + std::to_string(index), d = "D" + std::to_string(index);
    const std::string name = Stem(path) + "_" + std::to_string(index);
    const std::string where = CameraLabel(set->cameras.size(), name);
    Camera camera;
    try {
      std::string image;
      int width = 0, height = 0;
      bool sized = false;
      for (const char* key : {"image_size", "imageSize", "size"}) {
        if (sized || root[key].isNone()) continue;
        const Eigen::MatrixXd size = ReadMatrix(root[key], key, 2, 1);
        if (size(0) != std::floor(size(0)) || size(1) != std::floor(size(1)) ||
            !(size(0) >= 1 && size(0) <= 1e5 && size(1) >= 1 && size(1) <= 1e5)) {
          throw NodeError(std::string(key) + ": not two whole numbers of pixels");
        }
        width = static_cast<int>(size(0));
        height = static_cast<int>(size(1));
        sized = true;
      }
      if (!root["image_width"].isNone() || !root["image_height"].isNone()) {
        width = ReadInt(Required(root, "image_width"), "image_width");
        height = ReadInt(Required(root, "image_height"), "image_height");
        if (width <= 0 || height <= 0) {
          throw NodeError("image_width, image_height: " + std::to_string(width) + "x" +
                          std::to_string(height) + " is not positive");
        }
        sized = true;
      }
      if (!sized) {
        ResolveImageSize(base_dir, name, path, where, options, &width, &height, &image);
      } else {
        image = FindImage(base_dir, name);
      }
      const Eigen::Matrix3d k = ReadMatrix(Required(root, m), m, 3, 3);
      Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
      Eigen::Vector3d t = Eigen::Vector3d::Zero();
      if (index == 2) {
        const cv::FileNode rn = Required(root, "R");
        const bool vector = (rn.isSeq() && rn.size() == 3) ||
                            (rn.isMap() && rn["data"].isSeq() && rn["data"].size() == 3);
        r = vector ? RotationFromRodrigues(ReadVector3(rn, "R"))
                   : Eigen::Matrix3d(ReadMatrix(rn, "R", 3, 3));
        t = ReadVector3(Required(root, "T"), "T");
      }
      try {
        camera = CameraFromKRt(k, r, t, width, height);
      } catch (const std::invalid_argument& e) {
        throw NodeError(m + ": " + e.what());
      }
      if (!root[d].isNone()) {
        camera.distortion = NoneIfZero(FitDistortion(ReadDistortion(root[d], d), d));
      }
      camera.name = name;
      camera.image = image;
    } catch (const NodeError& e) {
      Fail(path, where + ": " + e.what());
    }
    CheckCameraUnlessUnsized(camera, path, where);
    set->cameras.push_back(std::move(camera));
  }
}

void ReadOpenCvInto(const std::string& path, const cv::FileStorage& storage, int line_shift,
                    const std::string& base_dir, const CameraReadOptions& options,
                    CameraSet* set) {
  try {
    const cv::FileNode root = storage.root();
    if (root.isMap() && !root["M1"].isNone() && !root["M2"].isNone()) {
      AddStereoCameras(root, path, base_dir, options, set);
      return;
    }
    if (HasCameraMatrix(root)) {
      AddOpenCvCamera(root, Stem(path), path, base_dir, options, set);
      return;
    }
    const cv::FileNode cameras = root.isMap() ? root["cameras"] : cv::FileNode();
    if (cameras.isSeq()) {
      if (cameras.size() == 0) Fail(path, "cameras: empty");
      for (size_t i = 0; i < cameras.size(); ++i) {
        AddOpenCvCamera(cameras[static_cast<int>(i)], "", path, base_dir, options, set);
      }
      return;
    }
    const size_t before = set->cameras.size();
    if (root.isMap()) {
      for (cv::FileNodeIterator it = root.begin(); it != root.end(); ++it) {
        const cv::FileNode child = *it;
        if (HasCameraMatrix(child)) AddOpenCvCamera(child, child.name(), path, base_dir, options, set);
      }
    }
    if (set->cameras.size() == before) {
      Fail(path, "no camera: an OpenCV calibration file has camera_matrix (or K, M1) at its "
                 "top, in maps, one per camera, or in a 'cameras' sequence");
    }
  } catch (const cv::Exception& e) {
    Fail(path, ParseProblem(e, line_shift));
  }
}

}  // namespace

bool LooksLikeOpenCv(const cv::FileStorage& storage) {
  const cv::FileNode root = storage.root();
  if (HasCameraMatrix(root)) return true;
  if (!root.isMap() || !root["schema_version"].isNone()) return false;
  const cv::FileNode cameras = root["cameras"];
  if (cameras.isSeq()) {
    // poseinit's own cameras (K, R and a lowercase t) without schema_version
    // are poseinit's, told so.
    return cameras.size() > 0 && HasCameraMatrix(cameras[0]) && cameras[0]["t"].isNone();
  }
  for (cv::FileNodeIterator it = root.begin(); it != root.end(); ++it) {
    if (HasCameraMatrix(*it)) return true;
  }
  return false;
}

CameraSet ReadOpenCvStorage(const std::string& path, const cv::FileStorage& storage,
                            int line_shift, const CameraReadOptions& options) {
  CameraSet set;
  set.base_dir = BaseDir(path);
  ReadOpenCvInto(path, storage, line_shift, set.base_dir, options, &set);
  return set;
}

CameraSet ReadOpenCvCalibration(const std::string& path, const CameraReadOptions& options) {
  std::error_code error;
  std::vector<std::string> files;
  std::string folder;
  if (fs::is_directory(path, error)) {
    folder = path;
    for (const fs::directory_entry& entry : fs::directory_iterator(path, error)) {
      const std::string ext = Lower(entry.path().extension().string());
      if (entry.is_regular_file(error) && (ext == ".yaml" || ext == ".yml" || ext == ".xml")) {
        files.push_back(entry.path().string());
      }
    }
    if (files.empty()) {
      Fail(path, "no OpenCV calibration files (*.yaml, *.yml, *.xml) in the folder, nor a "
                 "COLMAP model");
    }
  } else if (!fs::exists(path, error) && path.find_first_of("*?[") != std::string::npos) {
    folder = fs::path(path).parent_path().string();
    const std::string pattern = fs::path(path).filename().string();
    if (folder.find_first_of("*?[") != std::string::npos) {
      Fail(path, "a pattern may only name files (cam*.yml), not folders");
    }
    for (const fs::directory_entry& entry :
         fs::directory_iterator(folder.empty() ? "." : folder, error)) {
      if (entry.is_regular_file(error) &&
          fnmatch(pattern.c_str(), entry.path().filename().c_str(), 0) == 0) {
        files.push_back(entry.path().string());
      }
    }
    if (files.empty()) Fail(path, "no file matches the pattern");
  } else {
    RequireFile(path);
    files.push_back(path);
    folder = BaseDir(path);
  }
  std::sort(files.begin(), files.end());
  if (files.size() > kMaxCameras) {
    Fail(path, std::to_string(files.size()) + " files, more than " +
                   std::to_string(kMaxCameras) + " cameras");
  }
  CameraSet set;
  set.base_dir = folder;
  for (const std::string& file : files) {
    cv::FileStorage storage;
    int line_shift = 0;
    OpenStorage(file, &storage, &line_shift);
    ReadOpenCvInto(file, storage, line_shift, folder, options, &set);
  }
  return set;
}

// ---------------------------------------------------------------------------
// anipose / Pose2Sim TOML.

namespace {

// The numbers of a TOML array of `count` numbers (integers or floats).
std::vector<double> TomlNumbers(const toml::table& table, const std::string& key,
                                const std::string& path, const std::string& where,
                                size_t min_count, size_t max_count) {
  const toml::node* node = table.get(key);
  if (node == nullptr) Fail(path, where + ": " + key + ": missing");
  const toml::array* array = node->as_array();
  const std::string here = where + ", line " + std::to_string(node->source().begin.line);
  if (array == nullptr) Fail(path, here + ": " + key + ": not an array of numbers");
  if (array->size() < min_count || array->size() > max_count) {
    Fail(path, here + ": " + key + ": " + std::to_string(array->size()) + " numbers, expected " +
                   (min_count == max_count ? std::to_string(min_count)
                                           : std::to_string(min_count) + " to " +
                                                 std::to_string(max_count)));
  }
  std::vector<double> values;
  for (size_t i = 0; i < array->size(); ++i) {
    const toml::node& element = *array->get(i);
    std::optional<double> value;
    if (const auto* f = element.as_floating_point()) value = f->get();
    if (const auto* n = element.as_integer()) value = static_cast<double>(n->get());
    if (!value) {
      Fail(path, here + ": " + key + "[" + std::to_string(i) + "]: not a number");
    }
    if (!std::isfinite(*value)) {
      Fail(path, here + ": " + key + "[" + std::to_string(i) + "]: not finite");
    }
    values.push_back(*value);
  }
  return values;
}

}  // namespace

CameraSet ReadToml(const std::string& path, const CameraReadOptions& options) {
  RequireFile(path);
  const std::string text = ReadCameraText(path);
  toml::table root;
#if TOML_EXCEPTIONS
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    Fail(path, "line " + std::to_string(e.source().begin.line) +
                   ": malformed TOML: " + std::string(e.description()));
  }
#else
  toml::parse_result result = toml::parse(text, path);
  if (!result) {
    Fail(path, "line " + std::to_string(result.error().source().begin.line) +
                   ": malformed TOML: " + std::string(result.error().description()));
  }
  root = std::move(result).table();
#endif
  // The camera tables (any with `matrix`), in the file's order (toml++ keeps
  // keys sorted).
  std::vector<std::pair<std::string, const toml::table*>> tables;
  for (const auto& [key, node] : root) {
    const toml::table* table = node.as_table();
    if (table != nullptr && table->contains("matrix")) {
      tables.emplace_back(std::string(key.str()), table);
    }
  }
  std::stable_sort(tables.begin(), tables.end(), [](const auto& a, const auto& b) {
    const auto& sa = a.second->source().begin;
    const auto& sb = b.second->source().begin;
    return sa.line != sb.line ? sa.line < sb.line : sa.column < sb.column;
  });
  if (tables.empty()) {
    Fail(path, "no camera: an anipose / Pose2Sim calibration has tables [cam_N] with name, "
               "size, matrix, distortions, rotation and translation");
  }
  if (tables.size() > kMaxCameras) {
    Fail(path, std::to_string(tables.size()) + " cameras, more than " +
                   std::to_string(kMaxCameras));
  }
  CameraSet set;
  set.base_dir = BaseDir(path);
  for (size_t i = 0; i < tables.size(); ++i) {
    const toml::table& table = *tables[i].second;
    std::string name = tables[i].first;
    if (const toml::node* n = table.get("name")) {
      if (const auto* s = n->as_string()) {
        name = s->get();
      } else {
        Fail(path, CameraLabel(i, name) + ", line " + std::to_string(n->source().begin.line) +
                       ": name: not a string");
      }
    }
    const std::string where = CameraLabel(i, name) + " [" + Printable(tables[i].first) + "]";
    const std::string at = where + ", line " + std::to_string(table.source().begin.line);
    if (const toml::node* f = table.get("fisheye")) {
      const auto* b = f->as_boolean();
      if (b == nullptr) Fail(path, at + ": fisheye: not true or false");
      if (b->get()) {
        Fail(path, at + ": a fisheye camera (fisheye = true); poseinit's model is OpenCV's "
                        "pinhole with radial and tangential distortion");
      }
    }
    const toml::node* matrix = table.get("matrix");
    const std::string matrix_at =
        where + ", line " + std::to_string(matrix->source().begin.line);
    const toml::array* rows = matrix->as_array();
    if (rows == nullptr || rows->size() != 3) {
      Fail(path, matrix_at + ": matrix: not 3 rows of 3 numbers");
    }
    Eigen::Matrix3d k;
    for (size_t r = 0; r < 3; ++r) {
      const toml::array* row = rows->get(r)->as_array();
      if (row == nullptr || row->size() != 3) {
        Fail(path, matrix_at + ": matrix: row " + std::to_string(r + 1) +
                       " is not 3 numbers");
      }
      for (size_t c = 0; c < 3; ++c) {
        const toml::node& e = *row->get(c);
        std::optional<double> v;
        if (const auto* f = e.as_floating_point()) v = f->get();
        if (const auto* n = e.as_integer()) v = static_cast<double>(n->get());
        if (!v || !std::isfinite(*v)) {
          Fail(path, matrix_at + ": matrix[" + std::to_string(r) + "][" + std::to_string(c) +
                         "]: not a finite number");
        }
        k(static_cast<int>(r), static_cast<int>(c)) = *v;
      }
    }
    std::vector<double> distortion;
    if (table.contains("distortions")) {
      distortion = TomlNumbers(table, "distortions", path, where, 0, 8);
    }
    const std::vector<double> rotation = TomlNumbers(table, "rotation", path, where, 3, 3);
    const std::vector<double> translation = TomlNumbers(table, "translation", path, where, 3, 3);
    int width = 0, height = 0;
    std::string image = FindImage(set.base_dir, name);
    if (table.contains("size")) {
      const std::vector<double> size = TomlNumbers(table, "size", path, where, 2, 2);
      if (size[0] != std::floor(size[0]) || size[1] != std::floor(size[1]) || size[0] < 1 ||
          size[1] < 1 || size[0] > 1e5 || size[1] > 1e5) {
        Fail(path, at + ": size: not two whole numbers of pixels from 1 to 100000");
      }
      width = static_cast<int>(size[0]);
      height = static_cast<int>(size[1]);
    } else {
      ResolveImageSize(set.base_dir, name, path, at, options, &width, &height, &image);
    }
    Camera camera;
    try {
      camera = CameraFromKRt(k, RotationFromRodrigues(Eigen::Vector3d(rotation[0], rotation[1],
                                                                      rotation[2])),
                             Eigen::Vector3d(translation[0], translation[1], translation[2]),
                             width, height);
    } catch (const std::invalid_argument& e) {
      Fail(path, matrix_at + ": matrix: " + e.what());
    }
    camera.distortion = NoneIfZero(distortion);
    camera.name = name;
    camera.image = image;
    CheckCameraUnlessUnsized(camera, path, at);
    set.cameras.push_back(std::move(camera));
  }
  return set;
}

}  // namespace camera_internal
}  // namespace poseinit

// Copyright poseinit authors. Silhouette clean-up before carving.
#include "poseinit/visualhull/silhouette.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <vector>
#include <string>

namespace poseinit {
namespace {

uint32_t BigEndian32(const unsigned char* p) {
  return (static_cast<uint32_t>(p[0]) << 24) | (static_cast<uint32_t>(p[1]) << 16) |
         (static_cast<uint32_t>(p[2]) << 8) | static_cast<uint32_t>(p[3]);
}

uint32_t LittleEndian32(const unsigned char* p) {
  return (static_cast<uint32_t>(p[3]) << 24) | (static_cast<uint32_t>(p[2]) << 16) |
         (static_cast<uint32_t>(p[1]) << 8) | static_cast<uint32_t>(p[0]);
}

// The frame size of a JPEG from its first SOF marker; false when none is
// found within the file (a bounded walk over the segments).
bool JpegSize(std::ifstream& in, int64_t* width, int64_t* height) {
  in.clear();
  in.seekg(2);
  for (int segments = 0; segments < 100000; ++segments) {
    int c = in.get();
    if (c != 0xFF) return false;
    while (c == 0xFF) c = in.get();
    if (c == EOF) return false;
    const int marker = c;
    if (marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01) continue;
    unsigned char length_bytes[2];
    if (!in.read(reinterpret_cast<char*>(length_bytes), 2)) return false;
    const int length = (length_bytes[0] << 8) | length_bytes[1];
    if (length < 2) return false;
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 &&
                     marker != 0xCC;
    if (sof) {
      unsigned char frame[5];
      if (!in.read(reinterpret_cast<char*>(frame), 5)) return false;
      *height = (frame[1] << 8) | frame[2];
      *width = (frame[3] << 8) | frame[4];
      return true;
    }
    in.seekg(length - 2, std::ios::cur);
    if (!in) return false;
  }
  return false;
}

// The size in a PNM header ("P5\n# comment\n640 480\n255\n").
bool PnmSize(const std::string& head, int64_t* width, int64_t* height) {
  size_t at = 2;
  int64_t values[2] = {-1, -1};
  for (int64_t& value : values) {
    while (at < head.size()) {
      if (head[at] == '#') {
        while (at < head.size() && head[at] != '\n') ++at;
      } else if (std::isspace(static_cast<unsigned char>(head[at]))) {
        ++at;
      } else {
        break;
      }
    }
    if (at >= head.size() || !std::isdigit(static_cast<unsigned char>(head[at]))) return false;
    value = 0;
    while (at < head.size() && std::isdigit(static_cast<unsigned char>(head[at]))) {
      value = std::min<int64_t>(value * 10 + (head[at] - '0'), int64_t{1} << 40);
      ++at;
    }
  }
  *width = values[0];
  *height = values[1];
  return true;
}

}  // namespace

ImageHeader CheckImageFile(const std::string& path, int64_t max_pixels) {
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (!fs::exists(status)) throw std::invalid_argument(path + ": no such file");
  if (fs::is_directory(status)) {
    throw std::invalid_argument(path + ": a folder, not an image file");
  }
  if (!fs::is_regular_file(status)) {
    throw std::invalid_argument(path +
                                ": not a regular file (a FIFO, socket or device), not an "
                                "image file");
  }
  const std::uintmax_t bytes = fs::file_size(path, error);
  if (error || bytes == 0) throw std::invalid_argument(path + ": an empty file, not an image");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot open the file");
  std::string head(512, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  const auto* h = reinterpret_cast<const unsigned char*>(head.data());
  ImageHeader header;
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (head.size() >= 8 && std::equal(kPng, kPng + 8, h)) {
    if (head.size() < 24 || head.compare(12, 4, "IHDR") != 0) {
      throw std::invalid_argument(path + ": a PNG without its IHDR header (a damaged file)");
    }
    header = {"PNG", BigEndian32(h + 16), BigEndian32(h + 20)};
  } else if (head.size() >= 3 && h[0] == 0xFF && h[1] == 0xD8 && h[2] == 0xFF) {
    header.format = "JPEG";
    if (!JpegSize(in, &header.width, &header.height)) {
      throw std::invalid_argument(path + ": a JPEG without a frame header (a damaged file)");
    }
  } else if (head.size() >= 26 && h[0] == 'B' && h[1] == 'M') {
    header.format = "BMP";
    header.width = static_cast<int32_t>(LittleEndian32(h + 18));
    header.height = std::abs(static_cast<int64_t>(static_cast<int32_t>(LittleEndian32(h + 22))));
  } else if (head.size() >= 3 && h[0] == 'P' && h[1] >= '1' && h[1] <= '6' &&
             std::isspace(h[2])) {
    header.format = "PNM";
    if (!PnmSize(head, &header.width, &header.height)) {
      throw std::invalid_argument(path + ": a PNM image with a malformed header");
    }
  } else {
    in.close();
    bool readable = false;
    try {
      readable = cv::haveImageReader(path);
    } catch (const cv::Exception&) {
      readable = false;
    }
    if (!readable) {
      throw std::invalid_argument(path + ": not an image file (no image format OpenCV reads)");
    }
    return header;
  }
  if (header.width <= 0 || header.height <= 0) {
    throw std::invalid_argument(path + ": the " + header.format + " header declares a size of " +
                                std::to_string(header.width) + "x" +
                                std::to_string(header.height) + " pixels");
  }
  if (header.width * header.height > max_pixels) {
    throw std::invalid_argument(path + ": the " + header.format + " header declares " +
                                std::to_string(header.width) + "x" +
                                std::to_string(header.height) + " pixels, more than the " +
                                std::to_string(max_pixels) +
                                " an image may have (--max-image-pixels raises the limit)");
  }
  if (header.format == "PNG") {
    // The chunks, to the end (bounded by the file's size): a truncated PNG
    // is reported here, not by libpng on stderr.
    std::uintmax_t at = 8;
    bool idat = false, iend = false;
    while (!iend && at + 12 <= bytes) {
      unsigned char chunk[8];
      in.clear();
      in.seekg(static_cast<std::streamoff>(at));
      if (!in.read(reinterpret_cast<char*>(chunk), 8)) break;
      const std::uintmax_t length = BigEndian32(chunk);
      idat = idat || std::equal(chunk + 4, chunk + 8, "IDAT");
      iend = std::equal(chunk + 4, chunk + 8, "IEND");
      at += 12 + length;
    }
    if (!iend || !idat || at > bytes) {
      throw std::invalid_argument(path + ": a truncated or damaged PNG (its chunks end before " +
                                  std::string(idat ? "IEND" : "the image data") + ")");
    }
  }
  return header;
}

Mask FillSmallHoles(const Mask& mask, int max_area) {
  if (mask.pixels.size() != static_cast<size_t>(mask.width < 0 ? 0 : mask.width) *
                                static_cast<size_t>(mask.height < 0 ? 0 : mask.height)) {
    throw std::invalid_argument("FillSmallHoles: inconsistent mask: " +
                                std::to_string(mask.pixels.size()) + " pixels for " +
                                std::to_string(mask.width) + " x " +
                                std::to_string(mask.height));
  }
  if (max_area <= 0 || mask.pixels.empty()) return mask;
  // Only the foreground's bounding box, one pixel wider where the image
  // allows, can hold an enclosed hole: a background component touching the
  // crop's edge reaches the all-background margin or the image border.
  int x0 = mask.width, y0 = mask.height, x1 = -1, y1 = -1;
  for (int y = 0; y < mask.height; ++y) {
    const uint8_t* row = &mask.pixels[static_cast<size_t>(y) * mask.width];
    for (int x = 0; x < mask.width; ++x) {
      if (!row[x]) continue;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
  }
  if (x1 < 0) return mask;  // no foreground
  x0 = std::max(0, x0 - 1);
  y0 = std::max(0, y0 - 1);
  x1 = std::min(mask.width - 1, x1 + 1);
  y1 = std::min(mask.height - 1, y1 + 1);
  const int width = x1 - x0 + 1;
  const int height = y1 - y0 + 1;
  cv::Mat background(height, width, CV_8U);
  for (int y = 0; y < height; ++y) {
    const uint8_t* row = &mask.pixels[static_cast<size_t>(y + y0) * mask.width + x0];
    uint8_t* out = background.ptr<uint8_t>(y);
    for (int x = 0; x < width; ++x) out[x] = row[x] ? 0 : 255;
  }
  cv::Mat labels;
  cv::Mat stats;
  cv::Mat centroids;
  const int count = cv::connectedComponentsWithStats(background, labels, stats, centroids, 4,
                                                     CV_32S);
  std::vector<bool> fill(count, false);
  bool any = false;
  for (int c = 1; c < count; ++c) {
    const int left = stats.at<int>(c, cv::CC_STAT_LEFT);
    const int top = stats.at<int>(c, cv::CC_STAT_TOP);
    const bool touches_edge = left == 0 || top == 0 ||
                              left + stats.at<int>(c, cv::CC_STAT_WIDTH) == width ||
                              top + stats.at<int>(c, cv::CC_STAT_HEIGHT) == height;
    fill[c] = !touches_edge && stats.at<int>(c, cv::CC_STAT_AREA) <= max_area;
    any = any || fill[c];
  }
  Mask filled = mask;
  if (!any) return filled;
  for (int y = 0; y < height; ++y) {
    const int* label = labels.ptr<int>(y);
    uint8_t* row = &filled.pixels[static_cast<size_t>(y + y0) * mask.width + x0];
    for (int x = 0; x < width; ++x) {
      if (fill[label[x]]) row[x] = 255;
    }
  }
  return filled;
}

}  // namespace poseinit

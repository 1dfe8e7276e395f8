// Copyright poseinit authors. Silhouette clean-up before carving.
#include "poseinit/visualhull/silhouette.h"

#include "poseinit/visualhull/noise.h"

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

// The size in a TIFF's first image file directory (tags ImageWidth 256
// and ImageLength 257, SHORT or LONG); false when it is not found within
// the file. BigTIFF (version 43) is left to OpenCV (`*big`).
bool TiffSize(std::ifstream& in, std::uintmax_t bytes, const unsigned char* h,
              int64_t* width, int64_t* height, bool* big) {
  const bool little = h[0] == 'I';
  const auto u16 = [little](const unsigned char* p) -> uint32_t {
    return little ? (p[0] | (p[1] << 8)) : ((p[0] << 8) | p[1]);
  };
  const auto u32 = [little](const unsigned char* p) -> uint32_t {
    return little ? LittleEndian32(p) : BigEndian32(p);
  };
  *big = u16(h + 2) == 43;
  if (*big) return false;
  const std::uintmax_t ifd = u32(h + 4);
  if (ifd < 8 || ifd + 2 > bytes) return false;
  unsigned char count_bytes[2];
  in.clear();
  in.seekg(static_cast<std::streamoff>(ifd));
  if (!in.read(reinterpret_cast<char*>(count_bytes), 2)) return false;
  const uint32_t count = u16(count_bytes);
  *width = *height = -1;
  for (uint32_t e = 0; e < count && ifd + 2 + 12 * (e + 1) <= bytes; ++e) {
    unsigned char entry[12];
    if (!in.read(reinterpret_cast<char*>(entry), 12)) return false;
    const uint32_t tag = u16(entry);
    const uint32_t type = u16(entry + 2);
    if (tag != 256 && tag != 257) continue;
    if (type != 3 && type != 4) return false;
    const int64_t value = type == 3 ? u16(entry + 8) : u32(entry + 8);
    (tag == 256 ? *width : *height) = value;
  }
  return *width >= 0 && *height >= 0;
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
  } else if (head.size() >= 8 && ((h[0] == 'I' && h[1] == 'I' && h[2] == 42 && h[3] == 0) ||
                                    (h[0] == 'M' && h[1] == 'M' && h[2] == 0 &&
                                     (h[3] == 42 || h[3] == 43)) ||
                                    (h[0] == 'I' && h[1] == 'I' && h[2] == 43 && h[3] == 0))) {
    header.format = "TIFF";
    bool big = false;
    if (!TiffSize(in, bytes, h, &header.width, &header.height, &big)) {
      if (!big) {
        throw std::invalid_argument(path +
                                    ": a TIFF without its image size in its first directory "
                                    "(a damaged file)");
      }
      return ImageHeader();  // BigTIFF: the size is checked after decoding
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

bool MaskReadOptions::Check(std::string* why) const {
  if (threshold < 0 || threshold > 254) {
    if (why) *why = "threshold must be in 0..254, not " + std::to_string(threshold);
    return false;
  }
  return true;
}

Mask ReadMask(const std::string& path, const MaskReadOptions& options, MaskReadInfo* info) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(path + ": " + why);
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw std::invalid_argument(path + (std::filesystem::exists(path, error)
                                            ? ": not a regular file"
                                            : ": no such file"));
  }
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw std::invalid_argument(path + ": not a readable image (" + e.what() + ")");
  }
  if (image.empty()) {
    throw std::invalid_argument(path + ": missing, or not an image OpenCV can read");
  }
  if (image.depth() != CV_8U && image.depth() != CV_16U) {
    throw std::invalid_argument(path +
                                ": unsupported pixel depth (8 or 16 bits per channel are read)");
  }
  const bool deep = image.depth() == CV_16U;
  const int channels = image.channels();
  MaskReadInfo read;
  read.bits = deep ? 16 : 8;
  // The value: a varying alpha, else the largest colour channel.
  cv::Mat value;
  if (channels == 2 || channels == 4) {
    cv::Mat alpha;
    cv::extractChannel(image, alpha, channels - 1);
    double low = 0, high = 0;
    cv::minMaxLoc(alpha, &low, &high);
    if (low != high) {
      value = alpha;
      read.alpha = true;
    }
  }
  if (!read.alpha) {
    const int colour_channels = channels == 4 ? 3 : channels == 2 ? 1 : channels;
    cv::extractChannel(image, value, 0);
    for (int ch = 1; ch < colour_channels; ++ch) {
      cv::Mat channel;
      cv::extractChannel(image, channel, ch);
      value = cv::max(value, channel);
    }
  }
  if (!options.automatic_threshold) {
    read.threshold = options.threshold;
    read.source = "given";
  } else {
    // Binary: at most two values, 0 and one of 1, 255 (and 65535).
    std::vector<bool> seen(deep ? 65536 : 256, false);
    int distinct = 0;
    int other = 0;
    for (int y = 0; y < value.rows && distinct <= 2; ++y) {
      for (int x = 0; x < value.cols; ++x) {
        const int v = deep ? value.ptr<uint16_t>(y)[x] : value.ptr<uint8_t>(y)[x];
        if (seen[v]) continue;
        seen[v] = true;
        if (++distinct > 2) break;
        if (v != 0) other = v;
      }
    }
    const bool binary = distinct <= 2 && (distinct == 1 || seen[0]) &&
                        (other == 0 || other == 1 || other == 255 || (deep && other == 65535));
    if (binary) {
      read.threshold = 0;
      read.source = "binary";
    } else {
      cv::Mat value8;
      if (deep) {
        value.convertTo(value8, CV_8U, 1.0 / 257.0);
      } else {
        value8 = value;
      }
      cv::Mat unused;
      const double otsu =
          cv::threshold(value8, unused, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
      read.threshold = std::clamp(static_cast<int>(otsu), 0, 254);
      read.source = "otsu";
    }
  }
  Mask mask(image.cols, image.rows);
  cv::Mat out(image.rows, image.cols, CV_8U, mask.pixels.data());
  cv::compare(value, deep ? read.threshold * 257.0 : static_cast<double>(read.threshold), out,
              cv::CMP_GT);
  if (out.data != mask.pixels.data()) {
    throw std::logic_error("ReadMask: the comparison reallocated its output");
  }
  if (info) *info = read;
  return mask;
}

Mask DilateErodeMask(const Mask& mask, int dilate_pixels, int erode_pixels) {
  if (dilate_pixels < 0 || erode_pixels < 0) {
    throw std::invalid_argument("dilate and erode must be >= 0, not " +
                                std::to_string(dilate_pixels) + " and " +
                                std::to_string(erode_pixels));
  }
  Mask cleaned = mask;
  if (dilate_pixels > 0) {
    SilhouetteNoiseOptions grow;
    grow.dilate_pixels = dilate_pixels;
    cleaned = AddSilhouetteNoise(cleaned, grow);
  }
  if (erode_pixels > 0) {
    SilhouetteNoiseOptions shrink;
    shrink.erode_pixels = erode_pixels;
    cleaned = AddSilhouetteNoise(cleaned, shrink);
  }
  return cleaned;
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

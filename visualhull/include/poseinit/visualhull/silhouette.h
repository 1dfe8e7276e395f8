// Copyright poseinit authors. Binary silhouette images and their PNG files.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace poseinit {

/// A binary image: `pixels` is height rows of width values, row-major from
/// the top-left pixel, each 0 (background) or 255 (foreground). Pixel (x, y)
/// is the one whose centre is at image coordinates (x, y), as in Camera.
struct Mask {
  /// Size in pixels.
  int width = 0;
  int height = 0;
  /// width * height values, 0 or 255, row after row.
  std::vector<uint8_t> pixels;

  /// An empty (0 by 0) mask.
  Mask() = default;
  /// A width by height mask, all background.
  Mask(int width, int height)
      : width(width),
        height(height),
        pixels(static_cast<size_t>(width > 0 ? width : 0) *
                   static_cast<size_t>(height > 0 ? height : 0),
               0) {}

  /// True when (x, y) is inside the image.
  bool Contains(int x, int y) const {
    return x >= 0 && y >= 0 && x < width && y < height;
  }
  /// The value of pixel (x, y) (0 or 255); (x, y) must be inside.
  uint8_t At(int x, int y) const {
    return pixels[static_cast<size_t>(y) * width + x];
  }
  /// True when pixel (x, y) is foreground; false outside the image.
  bool IsForeground(int x, int y) const { return Contains(x, y) && At(x, y); }
  /// Sets pixel (x, y), which must be inside, to foreground or background.
  void Set(int x, int y, bool foreground) {
    pixels[static_cast<size_t>(y) * width + x] = foreground ? 255 : 0;
  }
  /// Number of foreground pixels.
  int64_t CountForeground() const;
};

/// How ReadMask turns an image into a mask. The image's value at a pixel
/// is its alpha when it has an alpha channel that is not constant (grey +
/// alpha, BGRA), else its largest colour channel (grey: its only one).
struct MaskReadOptions {
  /// A pixel is foreground when its value is greater than this (0..255; for
  /// 16-bit images compared against threshold * 257). The default 0 makes
  /// every non-zero pixel foreground.
  int threshold = 0;
  /// True: `threshold` is used only for binary images (values 0 and one of
  /// 1, 255 or 65535, or a single such value); any other image (soft
  /// masks: matting, JPEG residue, a photo) is thresholded at Otsu's
  /// threshold of its values (cv::THRESH_OTSU on the 8-bit value, 16-bit
  /// values divided by 257), and the binary ones at 0. The command lines'
  /// default unless --threshold is given.
  bool automatic_threshold = false;

  /// False, with the reason, unless 0 <= threshold <= 254.
  bool Check(std::string* why = nullptr) const;
};

/// How ReadMask read one image (for the printout and labels.json).
struct MaskReadInfo {
  /// The threshold applied (0..254, on the 8-bit scale).
  int threshold = 0;
  /// Where it came from: "given" (MaskReadOptions::threshold, not
  /// automatic), "binary" (automatic, a binary image: 0) or "otsu".
  std::string source = "given";
  /// True when the alpha channel was the mask.
  bool alpha = false;
  /// 8 or 16 bits per channel.
  int bits = 8;
};

/// Most pixels of a silhouette image by default (CheckImageFile): 50
/// megapixels, about 7000 x 7000.
constexpr int64_t kDefaultMaxImagePixels = 50000000;

/// The size of an image file as its header declares it.
struct ImageHeader {
  /// "PNG", "JPEG", "BMP", "PNM", "TIFF", or "" when the size was not found
  /// in the header (another format OpenCV reads; then width and height are
  /// 0).
  std::string format;
  int64_t width = 0;
  int64_t height = 0;
};

/// Checks an image file before it is decoded, without blocking and without
/// decoding it: it must be a regular file (not a folder, FIFO or device,
/// which are never opened), not empty, of a format OpenCV reads, and, where
/// the header declares the size (PNG, JPEG, BMP, PNM, TIFF), of at most
/// `max_pixels` pixels (> 0) with positive sides. Returns the header's size.
/// Throws std::invalid_argument("<path>: <problem>") otherwise; the limit's
/// message names --max-image-pixels.
ImageHeader CheckImageFile(const std::string& path,
                           int64_t max_pixels = kDefaultMaxImagePixels);

/// Reads a silhouette image: any format OpenCV reads (PNG, PGM / PNM,
/// JPEG, TIFF, BMP, ...), 8 or 16 bits per channel, grey or colour, with or
/// without alpha; its value (see MaskReadOptions) thresholded as `options`
/// say. `info`, when given, receives the threshold used. Throws
/// std::invalid_argument("<path>: <problem>") when the file is missing or
/// is not an image, and when the options fail Check().
Mask ReadMask(const std::string& path, const MaskReadOptions& options = {},
              MaskReadInfo* info = nullptr);

/// `mask` dilated by `dilate_pixels`, then eroded by `erode_pixels` (as
/// AddSilhouetteNoise does each; 0: not), the clean-up of `--dilate` and
/// `--erode`. Throws std::invalid_argument for a negative count or an
/// inconsistent mask.
Mask DilateErodeMask(const Mask& mask, int dilate_pixels, int erode_pixels);

/// `mask` with its small holes filled: every 4-connected component of
/// background pixels that does not touch the image border and has at most
/// `max_area` pixels becomes foreground. Segmentation drops such pixels
/// inside a subject (pepper noise, a specular spot); carved as they are,
/// each one cuts a tunnel through the hull. Holes a subject really has (the
/// gap between an arm and the body, between the legs) are larger and stay.
/// max_area <= 0 returns the mask as it is. Throws std::invalid_argument
/// for an inconsistent mask (pixels.size() != width * height).
Mask FillSmallHoles(const Mask& mask, int max_area);

/// Writes the mask as an 8-bit greyscale PNG (0 and 255). Throws
/// std::invalid_argument naming the path when the mask is empty or
/// inconsistent (pixels.size() != width * height) or the file cannot be
/// written.
void WriteMask(const std::string& path, const Mask& mask);

}  // namespace poseinit

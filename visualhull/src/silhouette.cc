// Copyright poseinit authors. Silhouette clean-up before carving.
#include "poseinit/visualhull/silhouette.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <vector>
#include <string>

namespace poseinit {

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

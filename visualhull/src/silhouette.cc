// Copyright poseinit authors. Silhouette clean-up before carving.
#include "poseinit/visualhull/silhouette.h"

#include <opencv2/imgproc.hpp>

#include <stdexcept>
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
  cv::Mat background(mask.height, mask.width, CV_8U);
  for (size_t i = 0; i < mask.pixels.size(); ++i) {
    background.data[i] = mask.pixels[i] ? 0 : 255;
  }
  cv::Mat labels;
  cv::Mat stats;
  cv::Mat centroids;
  const int count = cv::connectedComponentsWithStats(background, labels, stats, centroids, 4,
                                                     CV_32S);
  std::vector<bool> fill(count, false);
  for (int c = 1; c < count; ++c) {
    const int left = stats.at<int>(c, cv::CC_STAT_LEFT);
    const int top = stats.at<int>(c, cv::CC_STAT_TOP);
    const int width = stats.at<int>(c, cv::CC_STAT_WIDTH);
    const int height = stats.at<int>(c, cv::CC_STAT_HEIGHT);
    const bool touches_border =
        left == 0 || top == 0 || left + width == mask.width || top + height == mask.height;
    fill[c] = !touches_border && stats.at<int>(c, cv::CC_STAT_AREA) <= max_area;
  }
  Mask filled = mask;
  const int* label = labels.ptr<int>(0);
  for (size_t i = 0; i < filled.pixels.size(); ++i) {
    if (fill[label[i]]) filled.pixels[i] = 255;
  }
  return filled;
}

}  // namespace poseinit

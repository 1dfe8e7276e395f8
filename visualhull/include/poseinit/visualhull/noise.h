// Copyright poseinit authors. Seeded segmentation noise on silhouettes, so
// that the robustness of later stages can be measured.
#pragma once

#include <cstdint>
#include <string>

#include "poseinit/visualhull/silhouette.h"

namespace poseinit {

/// What AddSilhouetteNoise does, in this order: erosion or dilation, missed
/// limb tips, holes, salt-and-pepper. Distances are in pixels, between pixel
/// centres (Euclidean). Every default is "no noise".
struct SilhouetteNoiseOptions {
  /// Erosion: foreground pixels within this distance of a background pixel
  /// become background (a band this many pixels wide is peeled off the
  /// boundary; the image border does not count as background).
  int erode_pixels = 0;
  /// Dilation: background pixels within this distance of a foreground pixel
  /// become foreground. At most one of erode_pixels and dilate_pixels is
  /// non-zero.
  int dilate_pixels = 0;
  /// Missed limb tips: this many discs of radius tip_radius are erased,
  /// centred on the foreground pixel farthest from the silhouette's centroid
  /// (of the silhouette before any noise), then on the farthest one at more
  /// than 4 tip_radius from every tip erased before, and so on while such a
  /// pixel exists. The first tip of a person is usually a hand or a foot.
  int missed_tips = 0;
  /// Radius of each missed-tip disc, in pixels (> 0).
  double tip_radius = 12.0;
  /// Holes: this many discs of radius hole_radius are erased, centred on
  /// pixels drawn uniformly among those that are foreground after erosion or
  /// dilation and the missed tips.
  int num_holes = 0;
  /// Radius of each hole, in pixels (> 0).
  double hole_radius = 3.0;
  /// Salt-and-pepper: each pixel of the image flips (foreground to
  /// background and back) independently with this probability, in [0, 1).
  double salt_pepper = 0.0;
  /// Seed of the std::mt19937 (with the view index, see AddSilhouetteNoise).
  uint32_t seed = 0;

  /// True when these options change nothing.
  bool IsNoiseFree() const {
    return erode_pixels == 0 && dilate_pixels == 0 && missed_tips == 0 &&
           num_holes == 0 && salt_pepper == 0.0;
  }
  /// False, with the reason, unless every count and size is non-negative,
  /// radii positive and finite, salt_pepper in [0, 1), and not both
  /// erode_pixels and dilate_pixels are non-zero.
  bool Check(std::string* why = nullptr) const;
};

/// `mask` with the noise of `options`. The random draws come from a
/// std::mt19937 seeded with std::seed_seq{options.seed, view}, so one seed
/// gives every view of a set its own noise, and the same seed and view give
/// the same result (the draws use no standard distribution, so the result
/// is also the same on every platform). Throws std::invalid_argument when the
/// options fail Check() or the mask is inconsistent (pixels.size() !=
/// width * height).
Mask AddSilhouetteNoise(const Mask& mask, const SilhouetteNoiseOptions& options,
                        uint32_t view = 0);

}  // namespace poseinit

// Copyright poseinit authors.
#include "poseinit/visualhull/noise.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace poseinit {
namespace {

constexpr double kInfinity = 1e30;

// Squared Euclidean distance transform of one line (Felzenszwalb and
// Huttenlocher 2012): d[i] = min_j (f[j] + (i - j)^2). Exact for integer
// inputs.
void DistanceTransform1d(const double* f, int n, double* d, int* hull,
                         double* bounds) {
  int k = 0;
  hull[0] = 0;
  bounds[0] = -kInfinity;
  bounds[1] = kInfinity;
  for (int q = 1; q < n; ++q) {
    if (f[q] >= kInfinity) continue;
    if (f[hull[k]] >= kInfinity) {  // only infinite sites so far
      hull[k] = q;
      continue;
    }
    double s;
    while (true) {
      const int p = hull[k];
      s = ((f[q] + static_cast<double>(q) * q) -
           (f[p] + static_cast<double>(p) * p)) /
          (2.0 * (q - p));
      if (s <= bounds[k] && k > 0) {
        --k;
      } else {
        break;
      }
    }
    ++k;
    hull[k] = q;
    bounds[k] = s;
    bounds[k + 1] = kInfinity;
  }
  if (f[hull[0]] >= kInfinity) {
    std::fill(d, d + n, kInfinity);
    return;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (bounds[k + 1] < q) ++k;
    const double offset = q - hull[k];
    d[q] = offset * offset + f[hull[k]];
  }
}

// For every pixel, the squared distance (between pixel centres) to the
// nearest pixel whose value is `site` (0 or 255); kInfinity when none.
std::vector<double> SquaredDistanceTo(const Mask& mask, uint8_t site) {
  const int w = mask.width, h = mask.height;
  std::vector<double> grid(static_cast<size_t>(w) * h);
  for (size_t i = 0; i < grid.size(); ++i) {
    grid[i] = (mask.pixels[i] != 0) == (site != 0) ? 0.0 : kInfinity;
  }
  const int n = std::max(w, h);
  std::vector<double> f(n), d(n), bounds(n + 1);
  std::vector<int> hull(n);
  for (int x = 0; x < w; ++x) {
    for (int y = 0; y < h; ++y) f[y] = grid[static_cast<size_t>(y) * w + x];
    DistanceTransform1d(f.data(), h, d.data(), hull.data(), bounds.data());
    for (int y = 0; y < h; ++y) grid[static_cast<size_t>(y) * w + x] = d[y];
  }
  for (int y = 0; y < h; ++y) {
    double* row = grid.data() + static_cast<size_t>(y) * w;
    std::copy(row, row + w, f.begin());
    DistanceTransform1d(f.data(), w, d.data(), hull.data(), bounds.data());
    std::copy(d.begin(), d.begin() + w, row);
  }
  return grid;
}

void EraseDisc(double cx, double cy, double radius, Mask* mask) {
  const int x0 = std::max(0, static_cast<int>(std::floor(cx - radius)));
  const int x1 = std::min(mask->width - 1, static_cast<int>(std::ceil(cx + radius)));
  const int y0 = std::max(0, static_cast<int>(std::floor(cy - radius)));
  const int y1 = std::min(mask->height - 1, static_cast<int>(std::ceil(cy + radius)));
  const double r2 = radius * radius;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r2) mask->Set(x, y, false);
    }
  }
}

// An index in [0, n) from one 32-bit draw (multiply-shift; n < 2^32).
size_t DrawIndex(std::mt19937& rng, size_t n) {
  return static_cast<size_t>((static_cast<uint64_t>(rng()) * n) >> 32);
}

}  // namespace

bool SilhouetteNoiseOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  if (erode_pixels < 0) return fail("erode_pixels must be >= 0");
  if (dilate_pixels < 0) return fail("dilate_pixels must be >= 0");
  if (erode_pixels > 0 && dilate_pixels > 0) {
    return fail("erode_pixels and dilate_pixels cannot both be set");
  }
  if (missed_tips < 0) return fail("missed_tips must be >= 0");
  if (!(std::isfinite(tip_radius) && tip_radius > 0)) {
    return fail("tip_radius must be finite and positive");
  }
  if (num_holes < 0) return fail("num_holes must be >= 0");
  if (!(std::isfinite(hole_radius) && hole_radius > 0)) {
    return fail("hole_radius must be finite and positive");
  }
  if (!(salt_pepper >= 0.0 && salt_pepper < 1.0)) {
    std::ostringstream value;
    value << salt_pepper;
    return fail("salt_pepper must be in [0, 1), not " + value.str());
  }
  return true;
}

Mask AddSilhouetteNoise(const Mask& mask, const SilhouetteNoiseOptions& options,
                        uint32_t view) {
  std::string why;
  if (!options.Check(&why)) {
    throw std::invalid_argument("silhouette noise options: " + why);
  }
  if (mask.width < 0 || mask.height < 0 ||
      mask.pixels.size() !=
          static_cast<size_t>(mask.width) * static_cast<size_t>(mask.height)) {
    throw std::invalid_argument("silhouette noise: the mask's pixels (" +
                                std::to_string(mask.pixels.size()) +
                                ") do not match its size " +
                                std::to_string(mask.width) + "x" +
                                std::to_string(mask.height));
  }
  Mask out = mask;
  if (options.IsNoiseFree() || mask.pixels.empty()) return out;
  std::seed_seq seed{options.seed, view};
  std::mt19937 rng(seed);
  const int w = mask.width, h = mask.height;

  if (options.erode_pixels > 0) {
    const std::vector<double> d2 = SquaredDistanceTo(mask, 0);
    const double k2 = static_cast<double>(options.erode_pixels) * options.erode_pixels;
    for (size_t i = 0; i < out.pixels.size(); ++i) {
      if (out.pixels[i] && d2[i] <= k2) out.pixels[i] = 0;
    }
  } else if (options.dilate_pixels > 0) {
    const std::vector<double> d2 = SquaredDistanceTo(mask, 255);
    const double k2 = static_cast<double>(options.dilate_pixels) * options.dilate_pixels;
    for (size_t i = 0; i < out.pixels.size(); ++i) {
      if (!out.pixels[i] && d2[i] <= k2) out.pixels[i] = 255;
    }
  }

  if (options.missed_tips > 0) {
    double sum_x = 0, sum_y = 0;
    int64_t count = 0;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        if (mask.At(x, y)) {
          sum_x += x;
          sum_y += y;
          ++count;
        }
      }
    }
    if (count > 0) {
      const double cx = sum_x / count, cy = sum_y / count;
      std::vector<std::pair<int, int>> tips;
      const double exclusion2 = 16.0 * options.tip_radius * options.tip_radius;
      for (int t = 0; t < options.missed_tips; ++t) {
        double best = -1;
        int best_x = -1, best_y = -1;
        for (int y = 0; y < h; ++y) {
          for (int x = 0; x < w; ++x) {
            if (!out.At(x, y)) continue;
            const double r2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
            if (r2 <= best) continue;
            bool excluded = false;
            for (const auto& tip : tips) {
              const double dx = x - tip.first, dy = y - tip.second;
              excluded = excluded || dx * dx + dy * dy <= exclusion2;
            }
            if (excluded) continue;
            best = r2;
            best_x = x;
            best_y = y;
          }
        }
        if (best_x < 0) break;
        tips.emplace_back(best_x, best_y);
        EraseDisc(best_x, best_y, options.tip_radius, &out);
      }
    }
  }

  if (options.num_holes > 0) {
    std::vector<size_t> foreground;
    for (size_t i = 0; i < out.pixels.size(); ++i) {
      if (out.pixels[i]) foreground.push_back(i);
    }
    if (!foreground.empty()) {
      for (int hole = 0; hole < options.num_holes; ++hole) {
        const size_t centre = foreground[DrawIndex(rng, foreground.size())];
        EraseDisc(static_cast<double>(centre % w), static_cast<double>(centre / w),
                  options.hole_radius, &out);
      }
    }
  }

  if (options.salt_pepper > 0) {
    // rng() < p 2^32 has probability p (to 2^-32).
    const uint64_t threshold =
        static_cast<uint64_t>(std::ldexp(options.salt_pepper, 32));
    for (uint8_t& value : out.pixels) {
      if (rng() < threshold) value = value ? 0 : 255;
    }
  }
  return out;
}

}  // namespace poseinit

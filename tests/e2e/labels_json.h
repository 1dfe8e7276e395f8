// Copyright poseinit authors. Small helpers for reading labels.json and
// ground_truth.json in the end-to-end tests.
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>

namespace poseinit {
namespace testing_cli {

/// The distance between two [x, y, z] arrays.
inline double Distance(const nlohmann::json& a, const nlohmann::json& b) {
  double sum = 0;
  for (int i = 0; i < 3; ++i) {
    const double d = a[i].get<double>() - b[i].get<double>();
    sum += d * d;
  }
  return std::sqrt(sum);
}

}  // namespace testing_cli
}  // namespace poseinit

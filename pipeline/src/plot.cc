// Copyright poseinit authors.
#include "poseinit/pipeline/plot.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "poseinit/core/file_write.h"

namespace poseinit {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kDarkGrey(60, 60, 60);
const cv::Scalar kMajorGrid(222, 222, 222);
const cv::Scalar kMinorGrid(242, 242, 242);
const cv::Scalar kWhite(255, 255, 255);

cv::Scalar Bgr(const std::array<uint8_t, 3>& rgb) {
  return cv::Scalar(rgb[2], rgb[1], rgb[0]);
}

cv::Size TextSize(const std::string& text, double scale, int thickness,
                  int* baseline = nullptr) {
  int base = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, thickness, &base);
  if (baseline != nullptr) *baseline = base;
  return size;
}

// Draws `text` with its anchor at `anchor`: h_align -1 left, 0 centre, 1
// right; v_align -1 top, 0 middle, 1 baseline.
void DrawText(cv::Mat& image, const std::string& text, cv::Point anchor,
              double scale, const cv::Scalar& colour, int thickness,
              int h_align, int v_align) {
  const cv::Size size = TextSize(text, scale, thickness);
  int x = anchor.x;
  if (h_align == 0) x -= size.width / 2;
  if (h_align > 0) x -= size.width;
  int y = anchor.y;
  if (v_align < 0) y += size.height;
  if (v_align == 0) y += size.height / 2;
  cv::putText(image, text, cv::Point(x, y), kFont, scale, colour, thickness,
              cv::LINE_AA);
}

// Draws `text` turned 90 degrees counter-clockwise, centred on `centre`.
void DrawVerticalText(cv::Mat& image, const std::string& text, cv::Point centre,
                      double scale, const cv::Scalar& colour, int thickness) {
  int baseline = 0;
  const cv::Size size = TextSize(text, scale, thickness, &baseline);
  cv::Mat mask(size.height + baseline + 4, size.width + 4, CV_8UC1,
               cv::Scalar(0));
  cv::putText(mask, text, cv::Point(2, size.height + 2), kFont, scale,
              cv::Scalar(255), thickness, cv::LINE_AA);
  cv::Mat turned;
  cv::rotate(mask, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int x0 = centre.x - turned.cols / 2;
  const int y0 = centre.y - turned.rows / 2;
  for (int r = 0; r < turned.rows; ++r) {
    for (int c = 0; c < turned.cols; ++c) {
      const int y = y0 + r;
      const int x = x0 + c;
      if (y < 0 || x < 0 || y >= image.rows || x >= image.cols) continue;
      const double alpha = turned.at<uint8_t>(r, c) / 255.0;
      if (alpha <= 0) continue;
      cv::Vec3b& pixel = image.at<cv::Vec3b>(y, x);
      for (int k = 0; k < 3; ++k) {
        pixel[k] = cv::saturate_cast<uint8_t>((1 - alpha) * pixel[k] +
                                              alpha * colour[k]);
      }
    }
  }
}

// A "nice" tick step (1, 2 or 5 times a power of ten) giving at most
// `max_ticks` ticks over `span`.
double NiceStep(double span, int max_ticks, bool integer) {
  if (!(span > 0)) return 1.0;
  const double raw = span / std::max(1, max_ticks);
  double step = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double factor : {1.0, 2.0, 5.0, 10.0}) {
    if (step * factor >= raw) {
      step *= factor;
      break;
    }
  }
  if (integer) step = std::max(1.0, std::round(step));
  return step;
}

std::string FormatTick(double value, double step) {
  std::ostringstream out;
  int decimals = 0;
  if (step < 1) {
    decimals = static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  }
  out.setf(std::ios::fixed);
  out.precision(decimals);
  out << (std::abs(value) < step * 1e-9 ? 0.0 : value);
  return out.str();
}

struct Frame {
  cv::Rect area;  // the plotting area in pixels
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;  // y in log10 if log_y
  bool log_y = false;

  bool Drawable(double x, double y) const {
    return std::isfinite(x) && std::isfinite(y) && (!log_y || y > 0);
  }
  cv::Point2d ToPixel(double x, double y) const {
    const double v = log_y ? std::log10(y) : y;
    const double px = area.x + (x - x_min) / (x_max - x_min) * (area.width - 1);
    const double py = area.y + area.height - 1 -
                      (v - y_min) / (y_max - y_min) * (area.height - 1);
    return {px, py};
  }
};

// Fixed-point pixel coordinates (4 fractional bits) for smooth AA drawing.
constexpr int kShift = 4;
cv::Point Fixed(const cv::Point2d& p) {
  return cv::Point(static_cast<int>(std::lround(p.x * (1 << kShift))),
                   static_cast<int>(std::lround(p.y * (1 << kShift))));
}

void DrawMarker(cv::Mat& image, const cv::Point2d& at, const cv::Scalar& colour,
                bool open, int radius) {
  if (open) {
    cv::circle(image, Fixed(at), radius << kShift, kWhite, cv::FILLED,
               cv::LINE_AA, kShift);
    cv::circle(image, Fixed(at), radius << kShift, colour, 2, cv::LINE_AA,
               kShift);
  } else {
    cv::circle(image, Fixed(at), radius << kShift, colour, cv::FILLED,
               cv::LINE_AA, kShift);
  }
}

}  // namespace

std::array<uint8_t, 3> PaletteColor(int i) {
  static const std::array<std::array<uint8_t, 3>, 10> kPalette = {{
      {31, 119, 180},
      {255, 127, 14},
      {44, 160, 44},
      {214, 39, 40},
      {148, 103, 189},
      {140, 86, 75},
      {227, 119, 194},
      {127, 127, 127},
      {188, 189, 34},
      {23, 190, 207},
  }};
  return kPalette[((i % 10) + 10) % 10];
}

bool LinePlotOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (width < 200 || height < 150) {
    return fail("plot size " + std::to_string(width) + " x " +
                std::to_string(height) + " is below 200 x 150 pixels");
  }
  if (width > 10000 || height > 10000) {
    return fail("plot size " + std::to_string(width) + " x " +
                std::to_string(height) + " exceeds 10000 pixels");
  }
  return true;
}

void WriteLinePlotPng(const std::vector<PlotSeries>& series,
                      const LinePlotOptions& options,
                      const std::string& png_path) {
  std::string why;
  if (!options.Check(&why)) {
    throw std::invalid_argument(png_path + ": " + why);
  }
  for (size_t s = 0; s < series.size(); ++s) {
    if (series[s].x.size() != series[s].y.size()) {
      throw std::invalid_argument(
          png_path + ": series " + std::to_string(s) + " ('" + series[s].name +
          "') has " + std::to_string(series[s].x.size()) + " x but " +
          std::to_string(series[s].y.size()) + " y values");
    }
  }

  Frame frame;
  frame.log_y = options.log_y;
  double x_lo = std::numeric_limits<double>::infinity();
  double x_hi = -x_lo;
  double y_lo = x_lo;
  double y_hi = -x_lo;
  for (const PlotSeries& one : series) {
    for (size_t i = 0; i < one.x.size(); ++i) {
      if (!frame.Drawable(one.x[i], one.y[i])) continue;
      const double v = options.log_y ? std::log10(one.y[i]) : one.y[i];
      x_lo = std::min(x_lo, one.x[i]);
      x_hi = std::max(x_hi, one.x[i]);
      y_lo = std::min(y_lo, v);
      y_hi = std::max(y_hi, v);
    }
  }
  if (!std::isfinite(x_lo)) {  // nothing to draw: an empty frame
    x_lo = 0;
    x_hi = 1;
    y_lo = 0;
    y_hi = 1;
  }
  if (x_hi - x_lo < 1e-12) {
    x_lo -= 0.5;
    x_hi += 0.5;
  }
  if (y_hi - y_lo < 1e-12) {
    y_lo -= options.log_y ? 0.5 : std::max(0.5, std::abs(y_lo) * 0.1);
    y_hi += options.log_y ? 0.5 : std::max(0.5, std::abs(y_hi) * 0.1);
  }
  const double x_pad = 0.04 * (x_hi - x_lo);
  frame.x_min = x_lo - x_pad;
  frame.x_max = x_hi + x_pad;
  if (options.log_y) {
    // Whole decades, so that every labelled tick is a power of ten.
    frame.y_min = std::floor(y_lo + 1e-9);
    frame.y_max = std::ceil(y_hi - 1e-9);
    if (frame.y_max - frame.y_min < 1) frame.y_max = frame.y_min + 1;
  } else {
    const double y_pad = 0.06 * (y_hi - y_lo);
    frame.y_min = y_lo - y_pad;
    frame.y_max = y_hi + y_pad;
    if (std::isfinite(options.y_include_low)) {
      frame.y_min = std::min(frame.y_min, options.y_include_low);
    }
    if (std::isfinite(options.y_include_high)) {
      frame.y_max = std::max(frame.y_max, options.y_include_high);
    }
  }

  const int w = options.width;
  const int h = options.height;
  const double scale = std::min(w / 1000.0, h / 650.0);
  const double tick_font = 0.5 * std::max(0.6, scale);
  const double label_font = 0.6 * std::max(0.6, scale);
  const double title_font = 0.8 * std::max(0.6, scale);
  const int left = static_cast<int>(95 * std::max(0.6, scale));
  int right = static_cast<int>(30 * std::max(0.6, scale));
  const int top = static_cast<int>(60 * std::max(0.6, scale));
  const int bottom = static_cast<int>(70 * std::max(0.6, scale));
  // The legend's measures (drawn last).
  std::vector<size_t> named;
  for (size_t s = 0; s < series.size(); ++s) {
    if (!series[s].name.empty()) named.push_back(s);
  }
  const int pad = static_cast<int>(10 * std::max(0.6, scale));
  const int row = static_cast<int>(24 * std::max(0.6, scale));
  const int sample = static_cast<int>(34 * std::max(0.6, scale));
  const double note_font = tick_font * 0.9;
  std::vector<std::string> note_lines;
  if (!options.note.empty()) {
    std::istringstream in(options.note);
    for (std::string line; std::getline(in, line);) note_lines.push_back(line);
  }
  int text_width = 0;
  for (const size_t s : named) {
    text_width = std::max(text_width, TextSize(series[s].name, tick_font, 1).width);
  }
  int box_width = pad + sample + pad + text_width + pad;
  for (const std::string& line : note_lines) {
    box_width = std::max(box_width, pad + TextSize(line, note_font, 1).width + pad);
  }
  const int box_height = pad + static_cast<int>(named.size()) * row +
                         static_cast<int>(note_lines.size()) * row * 8 / 10 + pad / 2;
  const bool has_legend = !named.empty() || !note_lines.empty();
  // Beside the plot only if the plot keeps at least a third of the width.
  const bool beside =
      has_legend && options.legend_outside && w - left - (box_width + 2 * pad) >= w / 3;
  if (beside) right = box_width + 2 * pad;
  frame.area = cv::Rect(left, top, w - left - right, h - top - bottom);
  const cv::Rect& area = frame.area;

  cv::Mat image(h, w, CV_8UC3, kWhite);

  // Grid and ticks on y.
  std::vector<std::pair<int, std::string>> y_ticks;   // pixel row, label
  std::vector<std::pair<int, int>> y_exponent_ticks;  // pixel row, exponent
  std::vector<int> y_minor;
  if (options.log_y) {
    for (int e = static_cast<int>(frame.y_min); e <= frame.y_max; ++e) {
      const double value = std::pow(10.0, e);
      y_exponent_ticks.emplace_back(
          static_cast<int>(std::lround(frame.ToPixel(frame.x_min, value).y)),
          e);
      if (e == frame.y_max) break;
      for (int m = 2; m <= 9; ++m) {
        y_minor.push_back(static_cast<int>(
            std::lround(frame.ToPixel(frame.x_min, m * value).y)));
      }
    }
  } else {
    const double step = NiceStep(frame.y_max - frame.y_min, 8, false);
    for (double v = std::ceil(frame.y_min / step) * step;
         v <= frame.y_max + 1e-9 * step; v += step) {
      y_ticks.emplace_back(
          static_cast<int>(std::lround(frame.ToPixel(frame.x_min, v).y)),
          FormatTick(v, step));
    }
  }
  // Ticks on x.
  std::vector<std::pair<int, std::string>> x_ticks;
  {
    const double span = frame.x_max - frame.x_min;
    const int max_ticks = std::max(2, area.width / 40);
    const double step = NiceStep(span, max_ticks, options.integer_x);
    for (double v = std::ceil(frame.x_min / step) * step;
         v <= frame.x_max + 1e-9 * step; v += step) {
      x_ticks.emplace_back(
          static_cast<int>(std::lround(frame.ToPixel(v, 1.0).x)),
          FormatTick(v, step));
    }
  }

  for (const int y : y_minor) {
    cv::line(image, {area.x, y}, {area.x + area.width - 1, y}, kMinorGrid, 1);
  }
  for (const auto& [y, e] : y_exponent_ticks) {
    cv::line(image, {area.x, y}, {area.x + area.width - 1, y}, kMajorGrid, 1);
  }
  for (const auto& [y, label] : y_ticks) {
    cv::line(image, {area.x, y}, {area.x + area.width - 1, y}, kMajorGrid, 1);
  }
  for (const auto& [x, label] : x_ticks) {
    cv::line(image, {x, area.y}, {x, area.y + area.height - 1}, kMajorGrid, 1);
  }

  // Series, clipped to the plotting area.
  cv::Mat plot = image(area);
  const cv::Point2d origin(area.x, area.y);
  const int marker_radius = std::max(3, static_cast<int>(5 * scale));
  const int line_width = std::max(1, static_cast<int>(std::lround(2 * scale)));
  std::vector<cv::Scalar> colours;
  for (size_t s = 0; s < series.size(); ++s) {
    colours.push_back(Bgr(series[s].auto_color
                              ? PaletteColor(static_cast<int>(s))
                              : series[s].rgb));
  }
  for (size_t s = 0; s < series.size(); ++s) {
    const PlotSeries& one = series[s];
    if (!one.lines) continue;
    for (size_t i = 1; i < one.x.size(); ++i) {
      if (!frame.Drawable(one.x[i - 1], one.y[i - 1]) ||
          !frame.Drawable(one.x[i], one.y[i])) {
        continue;
      }
      cv::line(plot, Fixed(frame.ToPixel(one.x[i - 1], one.y[i - 1]) - origin),
               Fixed(frame.ToPixel(one.x[i], one.y[i]) - origin), colours[s],
               line_width, cv::LINE_AA, kShift);
    }
  }
  for (size_t s = 0; s < series.size(); ++s) {
    const PlotSeries& one = series[s];
    if (!one.markers) continue;
    for (size_t i = 0; i < one.x.size(); ++i) {
      if (!frame.Drawable(one.x[i], one.y[i])) continue;
      DrawMarker(plot, frame.ToPixel(one.x[i], one.y[i]) - origin, colours[s],
                 one.open_markers, marker_radius);
    }
  }

  // Frame, tick marks and labels.
  cv::rectangle(image, area, kBlack, 1);
  const int tick = std::max(4, static_cast<int>(6 * scale));
  for (const int y : y_minor) {
    cv::line(image, {area.x, y}, {area.x + tick / 2, y}, kBlack, 1);
  }
  int widest_y_label = 0;
  for (const auto& [y, e] : y_exponent_ticks) {
    cv::line(image, {area.x, y}, {area.x + tick, y}, kBlack, 1);
    // "10" with the exponent raised and smaller.
    const std::string exponent = std::to_string(e);
    const double small = tick_font * 0.75;
    const cv::Size base_size = TextSize("10", tick_font, 1);
    const cv::Size exp_size = TextSize(exponent, small, 1);
    const int x_right = area.x - 8;
    const int exp_x = x_right - exp_size.width;
    const int base_x = exp_x - base_size.width - 1;
    const int baseline = y + base_size.height / 2;
    cv::putText(image, "10", {base_x, baseline}, kFont, tick_font, kBlack, 1,
                cv::LINE_AA);
    cv::putText(image, exponent, {exp_x, baseline - base_size.height * 6 / 10},
                kFont, small, kBlack, 1, cv::LINE_AA);
    widest_y_label = std::max(widest_y_label, x_right - base_x);
  }
  for (const auto& [y, label] : y_ticks) {
    cv::line(image, {area.x, y}, {area.x + tick, y}, kBlack, 1);
    DrawText(image, label, {area.x - 8, y}, tick_font, kBlack, 1, 1, 0);
    widest_y_label =
        std::max(widest_y_label, TextSize(label, tick_font, 1).width + 8);
  }
  for (const auto& [x, label] : x_ticks) {
    cv::line(image, {x, area.y + area.height - 1},
             {x, area.y + area.height - 1 - tick}, kBlack, 1);
    DrawText(image, label, {x, area.y + area.height + 8}, tick_font, kBlack, 1,
             0, -1);
  }

  // Axis labels and title.
  if (!options.x_label.empty()) {
    DrawText(image, options.x_label,
             {area.x + area.width / 2, h - static_cast<int>(20 * scale)},
             label_font, kBlack, 1, 0, 1);
  }
  if (!options.y_label.empty()) {
    const int label_height = TextSize(options.y_label, label_font, 1).height;
    const int x =
        std::max(label_height, area.x - widest_y_label - 12 - label_height / 2);
    DrawVerticalText(image, options.y_label, {x, area.y + area.height / 2},
                     label_font, kBlack, 1);
  }
  if (!options.title.empty()) {
    DrawText(image, options.title, {area.x + area.width / 2, top / 2},
             title_font, kBlack,
             std::max(1, static_cast<int>(std::lround(scale))), 0, 0);
  }

  // Legend, in the upper right corner of the plotting area or beside it.
  if (has_legend) {
    const int box_x = beside ? area.x + area.width + pad : area.x + area.width - box_width - pad;
    const cv::Rect box(box_x, area.y + pad, box_width, box_height);
    cv::rectangle(image, box, kWhite, cv::FILLED);
    cv::rectangle(image, box, cv::Scalar(180, 180, 180), 1);
    int y = box.y + pad + row / 2;
    for (const size_t s : named) {
      const PlotSeries& one = series[s];
      const cv::Point2d a(box.x + pad, y);
      const cv::Point2d b(box.x + pad + sample, y);
      if (one.lines) {
        cv::line(image, Fixed(a), Fixed(b), colours[s], line_width, cv::LINE_AA,
                 kShift);
      }
      if (one.markers) {
        DrawMarker(image, (a + b) * 0.5, colours[s], one.open_markers,
                   marker_radius);
      }
      DrawText(image, one.name, {box.x + pad + sample + pad, y}, tick_font,
               kBlack, 1, -1, 0);
      y += row;
    }
    y -= row / 2;
    for (const std::string& line : note_lines) {
      y += row * 8 / 10;
      DrawText(image, line, {box.x + pad, y - row / 4}, note_font, kDarkGrey, 1,
               -1, 1);
    }
  }

  const std::filesystem::path path(png_path);
  if (path.has_parent_path()) {
    std::error_code error;
    std::filesystem::create_directories(path.parent_path(), error);
  }
  // Encoded in memory, then one checked write (cv::imwrite does not report
  // a full disk).
  std::vector<uchar> bytes;
  bool encoded = false;
  try {
    encoded = cv::imencode(".png", image, bytes);
  } catch (const cv::Exception&) {
    encoded = false;
  }
  if (!encoded) throw std::runtime_error(png_path + ": cannot encode the plot");
  WriteFileBytes(png_path, std::string(bytes.begin(), bytes.end()));
}

}  // namespace poseinit

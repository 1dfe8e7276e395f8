// Copyright poseinit authors. A small line plot written as a PNG (drawn with
// OpenCV inside plot.cc; no OpenCV type in this header).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace poseinit {

/// One series of a line plot.
struct PlotSeries {
  /// Legend text; a series with an empty name has no legend entry.
  std::string name;
  /// The points, x[i] with y[i] (same length). Points with a non-finite
  /// coordinate, or y <= 0 on a log axis, are skipped and break the line.
  std::vector<double> x;
  std::vector<double> y;
  /// With `auto_color`, series i takes colour i of a ten-colour palette
  /// (matplotlib's "tab10"); otherwise `rgb`, as {red, green, blue}.
  bool auto_color = true;
  std::array<uint8_t, 3> rgb = {0, 0, 0};
  /// Join consecutive points with a line.
  bool lines = true;
  /// Draw a marker at each point; open (hollow) markers when `open_markers`.
  bool markers = true;
  bool open_markers = false;
};

/// Colour i (modulo 10) of the palette, as {red, green, blue}.
std::array<uint8_t, 3> PaletteColor(int i);

/// Options of WriteLinePlotPng.
struct LinePlotOptions {
  /// Title above the plot and the axis labels.
  std::string title;
  std::string x_label;
  std::string y_label;
  /// Logarithmic y axis, with a labelled tick at each power of ten and
  /// unlabelled minor ticks at 2 .. 9 times it.
  bool log_y = false;
  /// Ticks on x at integers only (for counts such as tree sizes).
  bool integer_x = false;
  /// Image size in pixels.
  int width = 1000;
  int height = 650;
  /// A note drawn in small type under the legend (empty: none).
  std::string note;
  /// Linear y axis only: widen the range to include these values (e.g. 0
  /// and 150 for percentages, leaving the upper right free for the
  /// legend); NaN: from the data alone.
  double y_include_low = std::numeric_limits<double>::quiet_NaN();
  double y_include_high = std::numeric_limits<double>::quiet_NaN();
  /// The legend (and note) to the right of the plotting area, which
  /// narrows to make room, instead of inside its upper right corner (there
  /// all the same when the plot would keep less than a third of the width).
  bool legend_outside = false;

  bool Check(std::string* why = nullptr) const;
};

/// Draws the series (axes, ticks, light grid, legend in the upper right or,
/// with legend_outside, beside the plot)
/// and writes the image to `png_path`. Axis ranges cover all drawable points
/// with a margin. Throws std::invalid_argument when the options fail Check()
/// or a series has x and y of different lengths, and std::runtime_error
/// naming the path when the image cannot be written.
void WriteLinePlotPng(const std::vector<PlotSeries>& series,
                      const LinePlotOptions& options,
                      const std::string& png_path);

}  // namespace poseinit

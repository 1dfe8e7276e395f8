// Copyright poseinit authors.
#include "poseinit/pipeline/overlay.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "poseinit/core/file_write.h"

namespace poseinit {
namespace {

using Rgb = std::array<uint8_t, 3>;

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
// Drawing coordinates are fixed point with this many fractional bits, so
// that lines and discs sit at sub-pixel positions.
constexpr int kShift = 4;
constexpr double kFixedOne = 1 << kShift;
const Rgb kSheetGround = {70, 70, 70};

std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// The cv::Mat here hold R G B in this order (not OpenCV's usual B G R);
// colours are passed the same way, so drawing does not care.
cv::Scalar ToScalar(const Rgb& rgb) { return cv::Scalar(rgb[0], rgb[1], rgb[2]); }

cv::Mat ToMat(const RgbImage& image) {
  cv::Mat mat(image.height, image.width, CV_8UC3);
  std::memcpy(mat.data, image.pixels.data(), image.pixels.size());
  return mat;
}

RgbImage FromMat(const cv::Mat& mat) {
  RgbImage image;
  image.width = mat.cols;
  image.height = mat.rows;
  image.pixels.resize(static_cast<size_t>(mat.cols) * mat.rows * 3);
  const size_t row_bytes = static_cast<size_t>(mat.cols) * 3;
  for (int y = 0; y < mat.rows; ++y) {
    std::memcpy(image.pixels.data() + y * row_bytes, mat.ptr<uint8_t>(y), row_bytes);
  }
  return image;
}

cv::Point Fixed(const Eigen::Vector2d& p) {
  return cv::Point(static_cast<int>(std::lround(p.x() * kFixedOne)),
                   static_cast<int>(std::lround(p.y() * kFixedOne)));
}

int FixedLength(double length) {
  return std::max(1, static_cast<int>(std::lround(length * kFixedOne)));
}

// Clips the segment a-b to the rectangle [lo, hi] (Liang-Barsky). False when
// nothing of it is inside.
bool ClipSegment(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
                 Eigen::Vector2d* a, Eigen::Vector2d* b) {
  const Eigen::Vector2d d = *b - *a;
  double t0 = 0, t1 = 1;
  for (int axis = 0; axis < 2; ++axis) {
    const double p[2] = {-d[axis], d[axis]};
    const double q[2] = {(*a)[axis] - lo[axis], hi[axis] - (*a)[axis]};
    for (int k = 0; k < 2; ++k) {
      if (p[k] == 0) {
        if (q[k] < 0) return false;
        continue;
      }
      const double t = q[k] / p[k];
      if (p[k] < 0) {
        t0 = std::max(t0, t);
      } else {
        t1 = std::min(t1, t);
      }
      if (t0 > t1) return false;
    }
  }
  const Eigen::Vector2d start = *a;
  *a = start + t0 * d;
  *b = start + t1 * d;
  return true;
}

bool HasDistortion(const Camera& camera) {
  return std::any_of(camera.distortion.begin(), camera.distortion.end(),
                     [](double c) { return c != 0; });
}

bool Finite(const Eigen::Vector3d& p) { return p.allFinite(); }
bool Finite(const Eigen::Vector2d& p) { return p.allFinite(); }

// Pixel sizes of one overlay, from the style and the image size.
struct Sizes {
  double scale = 1;
  double line = 2;
  double line_halo = 1;
  double vertex = 2.5;
  double disc = 6.5;
  double outline = 1.5;
  double font_scale = 0.4;
  int text_thickness = 1;
  int text_halo = 2;
  double caption_font_scale = 0.5;
  int caption_thickness = 1;
  double margin = 6;
};

Sizes ComputeSizes(const OverlayStyle& style, int width, int height) {
  Sizes s;
  s.scale = style.scale > 0 ? style.scale
                            : std::max(1.0, std::min(width, height) / 480.0);
  s.line = style.line_width * s.scale;
  s.line_halo = style.line_halo * s.scale;
  s.vertex = style.vertex_radius * s.scale;
  s.disc = style.label_radius * s.scale;
  s.outline = style.label_outline * s.scale;
  const double text_px = style.text_height * s.scale;
  s.text_thickness = std::max(1, static_cast<int>(std::lround(text_px / 10.0)));
  s.text_halo = std::max(2, static_cast<int>(std::lround(text_px / 5.0)));
  s.font_scale = cv::getFontScaleFromHeight(kFont, static_cast<int>(std::lround(text_px)),
                                            s.text_thickness);
  const double caption_px = 1.25 * text_px;
  s.caption_thickness =
      std::max(1, static_cast<int>(std::lround(caption_px / 12.0)));
  s.caption_font_scale = cv::getFontScaleFromHeight(
      kFont, static_cast<int>(std::lround(caption_px)), s.caption_thickness);
  s.margin = 6 * s.scale;
  return s;
}

// An axis-aligned box, [x0, x1] x [y0, y1] in pixels.
struct Box {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  double Area() const { return std::max(0.0, x1 - x0) * std::max(0.0, y1 - y0); }
};

double OverlapArea(const Box& a, const Box& b) {
  const double w = std::min(a.x1, b.x1) - std::max(a.x0, b.x0);
  const double h = std::min(a.y1, b.y1) - std::max(a.y0, b.y0);
  return w > 0 && h > 0 ? w * h : 0;
}

// A line of text with a halo; `box` is where it goes, halo included.
struct TextItem {
  std::string text;
  double font_scale = 0;
  int thickness = 1;
  int halo = 2;
  double width = 0;    // of the glyphs
  double ascent = 0;   // above the baseline
  double descent = 0;  // below the baseline
  Box box;
};

TextItem MakeText(const std::string& text, double font_scale, int thickness,
                  int halo) {
  TextItem item;
  item.text = text;
  item.font_scale = font_scale;
  item.thickness = thickness;
  item.halo = halo;
  int baseline = 0;
  const cv::Size size =
      cv::getTextSize(text, kFont, font_scale, thickness + 2 * halo, &baseline);
  item.width = size.width;
  item.ascent = size.height;
  item.descent = baseline;
  return item;
}

double BoxWidth(const TextItem& item) { return item.width; }
double BoxHeight(const TextItem& item) { return item.ascent + item.descent; }

void PlaceAt(TextItem* item, double x0, double y0) {
  item->box = {x0, y0, x0 + BoxWidth(*item), y0 + BoxHeight(*item)};
}

void DrawTextItem(cv::Mat& image, const TextItem& item, const Rgb& colour,
                  const Rgb& halo) {
  // getTextSize measured with the halo's thickness, so the box holds the
  // halo; the strokes reach half that thickness left of the origin.
  const int outer = item.thickness + 2 * item.halo;
  const cv::Point origin(static_cast<int>(std::lround(item.box.x0 + outer / 2.0)),
                         static_cast<int>(std::lround(item.box.y0 + item.ascent)));
  cv::putText(image, item.text, origin, kFont, item.font_scale, ToScalar(halo),
              item.thickness + 2 * item.halo, cv::LINE_AA);
  cv::putText(image, item.text, origin, kFont, item.font_scale, ToScalar(colour),
              item.thickness, cv::LINE_AA);
}

// Splits "prefix: a, b, c" into lines no wider than max_width pixels.
std::vector<TextItem> WrapList(const std::string& prefix,
                               const std::vector<std::string>& names,
                               double max_width, const Sizes& s) {
  std::vector<TextItem> lines;
  std::string current = prefix + ":";
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string word = names[i] + (i + 1 < names.size() ? "," : "");
    const std::string longer = current + " " + word;
    if (current.size() > prefix.size() + 1 &&
        MakeText(longer, s.font_scale, s.text_thickness, s.text_halo).width >
            max_width) {
      lines.push_back(MakeText(current, s.font_scale, s.text_thickness, s.text_halo));
      current = "  " + word;
    } else {
      current = longer;
    }
  }
  lines.push_back(MakeText(current, s.font_scale, s.text_thickness, s.text_halo));
  return lines;
}

// Splits `text` at spaces into lines no wider than max_width pixels (a
// word wider than that gets a line of its own).
std::vector<TextItem> WrapWords(const std::string& text, double max_width, const Sizes& s) {
  std::vector<TextItem> lines;
  std::string current;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(' ', start);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(start, end - start);
    start = end + 1;
    if (word.empty()) continue;
    const std::string longer = current.empty() ? word : current + " " + word;
    if (!current.empty() &&
        MakeText(longer, s.font_scale, s.text_thickness, s.text_halo).width > max_width) {
      lines.push_back(MakeText(current, s.font_scale, s.text_thickness, s.text_halo));
      current = word;
    } else {
      current = longer;
    }
  }
  if (!current.empty()) {
    lines.push_back(MakeText(current, s.font_scale, s.text_thickness, s.text_halo));
  }
  return lines;
}

// A projected, clipped piece of skeleton line, in pixels.
struct Segment {
  Eigen::Vector2d a, b;
};

void ProjectPolylines(const Camera& camera, const SkeletonDrawing& drawing,
                      const Sizes& s, std::vector<Segment>* segments) {
  const double pad = s.line + 2 * s.line_halo + 2;
  const Eigen::Vector2d lo(-pad, -pad);
  const Eigen::Vector2d hi(camera.width - 1 + pad, camera.height - 1 + pad);
  const bool distorted = HasDistortion(camera);
  // Pieces of at most this many pixels follow the curved image of a
  // straight segment under distortion.
  const double piece_px = 4.0 * s.scale;
  for (const std::vector<Eigen::Vector3d>& polyline : drawing.polylines) {
    for (size_t i = 1; i < polyline.size(); ++i) {
      const Eigen::Vector3d& a = polyline[i - 1];
      const Eigen::Vector3d& b = polyline[i];
      if (!(camera.ToCamera(a).z() > 0 && camera.ToCamera(b).z() > 0)) continue;
      const Eigen::Vector2d pa = camera.Project(a);
      const Eigen::Vector2d pb = camera.Project(b);
      if (!Finite(pa) || !Finite(pb)) continue;
      int pieces = 1;
      if (distorted) {
        const double length = (pb - pa).norm();
        pieces = static_cast<int>(std::clamp(std::ceil(length / piece_px), 1.0, 256.0));
      }
      Eigen::Vector2d previous = pa;
      for (int k = 1; k <= pieces; ++k) {
        const Eigen::Vector2d next =
            k == pieces ? pb : camera.Project(a + (b - a) * (double(k) / pieces));
        Segment segment{previous, next};
        previous = next;
        if (!Finite(segment.a) || !Finite(segment.b)) continue;
        if (ClipSegment(lo, hi, &segment.a, &segment.b)) segments->push_back(segment);
      }
    }
  }
}

void CheckDrawingFinite(const SkeletonDrawing& drawing) {
  for (size_t i = 0; i < drawing.polylines.size(); ++i) {
    for (size_t j = 0; j < drawing.polylines[i].size(); ++j) {
      if (!Finite(drawing.polylines[i][j])) {
        throw std::invalid_argument("skeleton drawing: polyline " + std::to_string(i) +
                                    ", point " + std::to_string(j) +
                                    " is not finite");
      }
    }
  }
  for (size_t i = 0; i < drawing.tree_vertices.size(); ++i) {
    if (!Finite(drawing.tree_vertices[i])) {
      throw std::invalid_argument("skeleton drawing: tree vertex " + std::to_string(i) +
                                  " is not finite");
    }
  }
  for (const SkeletonDrawing::Label& label : drawing.labels) {
    if (label.found && !Finite(label.position)) {
      throw std::invalid_argument("skeleton drawing: label " + label.name +
                                  " is found but its position is not finite");
    }
  }
}

bool IsExtremity(const std::string& name) {
  return name == "head" || name == "left_hand" || name == "right_hand" ||
         name == "left_foot" || name == "right_foot";
}

bool InsideImage(const Eigen::Vector2d& p, int width, int height) {
  return Finite(p) && p.x() >= -0.5 && p.y() >= -0.5 && p.x() < width - 0.5 &&
         p.y() < height - 0.5;
}

}  // namespace

RgbImage::RgbImage(int width, int height, const std::array<uint8_t, 3>& fill)
    : width(width), height(height) {
  const size_t count = static_cast<size_t>(std::max(width, 0)) *
                       static_cast<size_t>(std::max(height, 0));
  pixels.resize(count * 3);
  for (size_t i = 0; i < count; ++i) {
    std::memcpy(pixels.data() + 3 * i, fill.data(), 3);
  }
}

std::array<uint8_t, 3> RgbImage::At(int x, int y) const {
  const size_t i = 3 * (static_cast<size_t>(y) * width + x);
  return {pixels[i], pixels[i + 1], pixels[i + 2]};
}

void RgbImage::Set(int x, int y, const std::array<uint8_t, 3>& rgb) {
  const size_t i = 3 * (static_cast<size_t>(y) * width + x);
  pixels[i] = rgb[0];
  pixels[i + 1] = rgb[1];
  pixels[i + 2] = rgb[2];
}

bool RgbImage::Check(std::string* why) const {
  std::string reason;
  if (width <= 0 || height <= 0) {
    reason = "image size " + SizeText(width, height) + " is not positive";
  } else if (pixels.size() != 3 * static_cast<size_t>(width) * height) {
    reason = "a " + SizeText(width, height) + " image has " +
             std::to_string(pixels.size()) + " bytes, not " +
             std::to_string(3 * static_cast<size_t>(width) * height);
  }
  if (reason.empty()) return true;
  if (why != nullptr) *why = reason;
  return false;
}

RgbImage ReadRgbImage(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw std::invalid_argument(path + (std::filesystem::exists(path, error)
                                            ? ": not a regular file"
                                            : ": no such file"));
  }
  cv::Mat bgr;
  try {
    bgr = cv::imread(path, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw std::invalid_argument(path + ": not a readable image (" + e.what() + ")");
  }
  if (bgr.empty()) {
    throw std::invalid_argument(path + ": not an image OpenCV can read");
  }
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return FromMat(rgb);
}

void WritePng(const std::string& path, const RgbImage& image) {
  std::string why;
  if (!image.Check(&why)) throw std::invalid_argument(path + ": cannot write " + why);
  cv::Mat bgr;
  cv::cvtColor(ToMat(image), bgr, cv::COLOR_RGB2BGR);
  std::vector<uchar> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(".png", bgr, bytes);
  } catch (const cv::Exception& e) {
    throw std::invalid_argument(path + ": cannot encode the PNG (" +
                                std::string(e.what()) + ")");
  }
  if (!ok) throw std::invalid_argument(path + ": cannot encode the PNG");
  WriteFileBytes(path, std::string(bytes.begin(), bytes.end()));
}

RgbImage MaskToRgb(const Mask& mask) {
  if (mask.width <= 0 || mask.height <= 0 ||
      mask.pixels.size() != static_cast<size_t>(mask.width) * mask.height) {
    throw std::invalid_argument("silhouette: a mask of " +
                                SizeText(mask.width, mask.height) + " with " +
                                std::to_string(mask.pixels.size()) +
                                " pixels cannot be shown");
  }
  constexpr Rgb kSubject = {210, 210, 210};
  constexpr Rgb kRim = {150, 150, 150};
  RgbImage image(mask.width, mask.height, {255, 255, 255});
  for (int y = 0; y < mask.height; ++y) {
    for (int x = 0; x < mask.width; ++x) {
      if (!mask.At(x, y)) continue;
      const bool rim = (mask.Contains(x - 1, y) && !mask.At(x - 1, y)) ||
                       (mask.Contains(x + 1, y) && !mask.At(x + 1, y)) ||
                       (mask.Contains(x, y - 1) && !mask.At(x, y - 1)) ||
                       (mask.Contains(x, y + 1) && !mask.At(x, y + 1));
      image.Set(x, y, rim ? kRim : kSubject);
    }
  }
  return image;
}

const std::vector<std::string>& LabelNames() {
  static const std::vector<std::string> kNames = {
      "head", "left_hand", "right_hand", "left_foot", "right_foot", "torso", "crotch"};
  return kNames;
}

std::array<uint8_t, 3> LabelColour(const std::string& name) {
  // Okabe and Ito, "Color Universal Design" (2002).
  if (name == "head") return {204, 121, 167};        // reddish purple
  if (name == "left_hand") return {0, 114, 178};     // blue
  if (name == "right_hand") return {213, 94, 0};     // vermillion
  if (name == "left_foot") return {86, 180, 233};    // sky blue
  if (name == "right_foot") return {230, 159, 0};    // orange
  if (name == "torso") return {0, 158, 115};         // bluish green
  if (name == "crotch") return {240, 228, 66};       // yellow
  return {128, 128, 128};
}

bool OverlayStyle::Check(std::string* why) const {
  std::ostringstream reason;
  const double values[] = {scale, line_width, line_halo, vertex_radius,
                           label_radius, label_outline, text_height};
  if (!std::all_of(std::begin(values), std::end(values),
                   [](double v) { return std::isfinite(v); })) {
    reason << "every size must be finite";
  } else if (scale < 0) {
    reason << "scale " << scale << " is negative";
  } else if (!(line_width > 0)) {
    reason << "line_width " << line_width << " is not positive";
  } else if (line_halo < 0) {
    reason << "line_halo " << line_halo << " is negative";
  } else if (vertex_radius < 0) {
    reason << "vertex_radius " << vertex_radius << " is negative";
  } else if (!(label_outline > 0 && label_radius > label_outline)) {
    reason << "label_radius " << label_radius << " must exceed label_outline "
           << label_outline << ", which must be positive";
  } else if (!(text_height > 0)) {
    reason << "text_height " << text_height << " is not positive";
  }
  const std::string text = reason.str();
  if (text.empty()) return true;
  if (why != nullptr) *why = text;
  return false;
}

RgbImage DrawOverlay(const Camera& camera, const RgbImage& background,
                     const SkeletonDrawing& drawing, const OverlayStyle& style) {
  const std::string camera_name = camera.name.empty() ? "(unnamed)" : camera.name;
  std::string why;
  if (!camera.Check(&why)) throw std::invalid_argument("camera " + camera_name + ": " + why);
  if (!style.Check(&why)) throw std::invalid_argument("overlay style: " + why);
  if (!background.Check(&why)) {
    throw std::invalid_argument("overlay for camera " + camera_name +
                                ": background: " + why);
  }
  if (background.width != camera.width || background.height != camera.height) {
    throw std::invalid_argument(
        "overlay for camera " + camera_name + ": background is " +
        SizeText(background.width, background.height) + " but the camera image is " +
        SizeText(camera.width, camera.height));
  }
  CheckDrawingFinite(drawing);

  const Sizes s = ComputeSizes(style, camera.width, camera.height);
  cv::Mat image = ToMat(background);
  const int width = camera.width;
  const int height = camera.height;

  // Skeleton lines: all halos first, so that no halo covers another line.
  std::vector<Segment> segments;
  ProjectPolylines(camera, drawing, s, &segments);
  std::vector<Eigen::Vector2d> dots;
  if (s.vertex > 0) {
    const double pad = s.vertex + s.line_halo + 1;
    for (const Eigen::Vector3d& vertex : drawing.tree_vertices) {
      if (!(camera.ToCamera(vertex).z() > 0)) continue;
      const Eigen::Vector2d p = camera.Project(vertex);
      if (Finite(p) && p.x() > -pad && p.y() > -pad && p.x() < width - 1 + pad &&
          p.y() < height - 1 + pad) {
        dots.push_back(p);
      }
    }
  }
  const cv::Scalar line_colour = ToScalar(style.line_colour);
  const cv::Scalar halo_colour = ToScalar(style.halo_colour);
  if (s.line_halo > 0) {
    const int halo_width =
        std::max(1, static_cast<int>(std::lround(s.line + 2 * s.line_halo)));
    for (const Segment& segment : segments) {
      cv::line(image, Fixed(segment.a), Fixed(segment.b), halo_colour, halo_width,
               cv::LINE_AA, kShift);
    }
    for (const Eigen::Vector2d& p : dots) {
      cv::circle(image, Fixed(p), FixedLength(s.vertex + s.line_halo), halo_colour,
                 cv::FILLED, cv::LINE_AA, kShift);
    }
  }
  const int line_width = std::max(1, static_cast<int>(std::lround(s.line)));
  for (const Segment& segment : segments) {
    cv::line(image, Fixed(segment.a), Fixed(segment.b), line_colour, line_width,
             cv::LINE_AA, kShift);
  }
  for (const Eigen::Vector2d& p : dots) {
    cv::circle(image, Fixed(p), FixedLength(s.vertex), line_colour, cv::FILLED,
               cv::LINE_AA, kShift);
  }

  // Labels: discs, then the names beside them.
  struct Placed {
    Eigen::Vector2d pixel;
    const SkeletonDrawing::Label* label;
  };
  std::vector<Placed> shown;
  std::vector<std::string> not_found;
  std::vector<std::string> outside;
  for (const SkeletonDrawing::Label& label : drawing.labels) {
    if (!label.found) {
      not_found.push_back(label.name);
      continue;
    }
    const Eigen::Vector2d p = camera.ToCamera(label.position).z() > 0
                                  ? camera.Project(label.position)
                                  : Eigen::Vector2d::Constant(
                                        std::numeric_limits<double>::quiet_NaN());
    if (!InsideImage(p, width, height)) {
      outside.push_back(label.name);
      continue;
    }
    shown.push_back({p, &label});
  }
  // Extremities first: their names take the best places, and their discs
  // are drawn last, over a torso or crotch at the same spot.
  std::stable_sort(shown.begin(), shown.end(), [](const Placed& a, const Placed& b) {
    return IsExtremity(a.label->name) && !IsExtremity(b.label->name);
  });
  const cv::Scalar outline_colour = ToScalar(style.text_colour);
  for (auto it = shown.rbegin(); it != shown.rend(); ++it) {
    const Placed& placed = *it;
    if (s.line_halo > 0) {
      cv::circle(image, Fixed(placed.pixel), FixedLength(s.disc + s.line_halo),
                 halo_colour, cv::FILLED, cv::LINE_AA, kShift);
    }
    cv::circle(image, Fixed(placed.pixel), FixedLength(s.disc), outline_colour,
               cv::FILLED, cv::LINE_AA, kShift);
    cv::circle(image, Fixed(placed.pixel), FixedLength(s.disc - s.outline),
               ToScalar(LabelColour(placed.label->name)), cv::FILLED, cv::LINE_AA,
               kShift);
  }

  // Corner texts are laid out first so that the names keep clear of them.
  std::vector<TextItem> corner;
  if (!drawing.caption.empty()) {
    TextItem caption = MakeText(drawing.caption, s.caption_font_scale,
                                s.caption_thickness, s.text_halo);
    PlaceAt(&caption, s.margin, s.margin);
    corner.push_back(caption);
  }
  {
    const double max_text = std::max(1.0, width - 2 * s.margin);
    std::vector<TextItem> notes;
    for (const std::string& note : drawing.notes) {
      for (TextItem& line : WrapWords(note, max_text, s)) notes.push_back(line);
    }
    if (!not_found.empty()) {
      for (TextItem& line : WrapList("not found", not_found, max_text, s)) {
        notes.push_back(line);
      }
    }
    if (!outside.empty()) {
      for (TextItem& line : WrapList("outside view", outside, max_text, s)) {
        notes.push_back(line);
      }
    }
    double y = height - s.margin;
    for (auto it = notes.rbegin(); it != notes.rend(); ++it) {
      y -= BoxHeight(*it);
      PlaceAt(&*it, s.margin, y);
    }
    corner.insert(corner.end(), notes.begin(), notes.end());
  }

  std::vector<Box> occupied;
  for (const TextItem& item : corner) occupied.push_back(item.box);
  for (const Placed& placed : shown) {
    occupied.push_back({placed.pixel.x() - s.disc, placed.pixel.y() - s.disc,
                        placed.pixel.x() + s.disc, placed.pixel.y() + s.disc});
  }
  const Box frame{0, 0, static_cast<double>(width), static_cast<double>(height)};
  std::vector<TextItem> names;
  for (const Placed& placed : shown) {
    if (placed.label->name.empty()) continue;
    TextItem item =
        MakeText(placed.label->name, s.font_scale, s.text_thickness, s.text_halo);
    const double w = BoxWidth(item);
    const double h = BoxHeight(item);
    const double cx = placed.pixel.x();
    const double cy = placed.pixel.y();
    const double gap = s.disc + 1.5 * s.scale;
    const double diagonal = 0.7 * s.disc;
    // Candidate top-left corners, in order of preference: right, left,
    // above and below (to the right, centred, to the left).
    const std::pair<double, double> candidates[] = {
        {cx + gap, cy - h / 2},
        {cx - gap - w, cy - h / 2},
        {cx + diagonal, cy - gap - h},
        {cx + diagonal, cy + gap},
        {cx - w / 2, cy - gap - h},
        {cx - w / 2, cy + gap},
        {cx - diagonal - w, cy - gap - h},
        {cx - diagonal - w, cy + gap},
    };
    double best_cost = std::numeric_limits<double>::infinity();
    Box best;
    for (const auto& [x0, y0] : candidates) {
      const Box box{x0, y0, x0 + w, y0 + h};
      // Leaving the image costs more than any overlap.
      double cost = 10.0 * (box.Area() - OverlapArea(box, frame));
      for (const Box& other : occupied) cost += OverlapArea(box, other);
      // Covering a skeleton line costs less than covering text or a disc.
      for (const Segment& segment : segments) {
        Eigen::Vector2d a = segment.a, b = segment.b;
        if (ClipSegment({box.x0, box.y0}, {box.x1, box.y1}, &a, &b)) {
          cost += 0.5 * s.line * (b - a).norm();
        }
      }
      if (cost < best_cost) {
        best_cost = cost;
        best = box;
      }
    }
    // Keep the text inside the image even when every side was cut.
    const double x0 = std::clamp(best.x0, 0.0, std::max(0.0, width - w));
    const double y0 = std::clamp(best.y0, 0.0, std::max(0.0, height - h));
    PlaceAt(&item, x0, y0);
    occupied.push_back(item.box);
    names.push_back(item);
  }
  for (const TextItem& item : names) {
    DrawTextItem(image, item, style.text_colour, style.halo_colour);
  }
  for (const TextItem& item : corner) {
    DrawTextItem(image, item, style.text_colour, style.halo_colour);
  }
  return FromMat(image);
}

RgbImage ContactSheet(const std::vector<RgbImage>& views, int max_width) {
  if (views.empty()) throw std::invalid_argument("contact sheet: no views");
  int cell_w = 0;
  int cell_h = 0;
  for (size_t i = 0; i < views.size(); ++i) {
    std::string why;
    if (!views[i].Check(&why)) {
      throw std::invalid_argument("contact sheet: view " + std::to_string(i) + ": " + why);
    }
    cell_w = std::max(cell_w, views[i].width);
    cell_h = std::max(cell_h, views[i].height);
  }
  const int n = static_cast<int>(views.size());
  const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)) - 1e-9));
  const int rows = (n + cols - 1) / cols;
  const int gap = kContactSheetGap;
  const int room = max_width - (cols + 1) * gap;
  if (room < cols) {
    throw std::invalid_argument("contact sheet: max_width " + std::to_string(max_width) +
                                " leaves no room for " + std::to_string(cols) +
                                " columns");
  }
  const double scale = std::min(1.0, static_cast<double>(room) / (double(cols) * cell_w));
  const int scaled_w = std::max(1, static_cast<int>(std::lround(scale * cell_w)));
  const int scaled_h = std::max(1, static_cast<int>(std::lround(scale * cell_h)));
  // Rounding must not push the sheet past max_width.
  const int sheet_cell_w = std::min(scaled_w, room / cols);
  const int sheet_w = cols * sheet_cell_w + (cols + 1) * gap;
  const int sheet_h = rows * scaled_h + (rows + 1) * gap;
  cv::Mat sheet(sheet_h, sheet_w, CV_8UC3, ToScalar(kSheetGround));
  for (int i = 0; i < n; ++i) {
    const RgbImage& view = views[i];
    const int w = std::clamp(static_cast<int>(std::lround(scale * view.width)), 1,
                             sheet_cell_w);
    const int h = std::clamp(static_cast<int>(std::lround(scale * view.height)), 1,
                             scaled_h);
    cv::Mat source = ToMat(view);
    cv::Mat scaled;
    if (w == view.width && h == view.height) {
      scaled = source;
    } else {
      cv::resize(source, scaled, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    }
    const int x0 = gap + (i % cols) * (sheet_cell_w + gap);
    const int y0 = gap + (i / cols) * (scaled_h + gap);
    scaled.copyTo(sheet(cv::Rect(x0, y0, w, h)));
  }
  return FromMat(sheet);
}

}  // namespace poseinit

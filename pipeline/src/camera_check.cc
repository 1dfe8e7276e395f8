// Copyright poseinit authors.
#include "poseinit/pipeline/camera_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "poseinit/visualhull/camera_check.h"

namespace poseinit {
namespace {

std::string ShortName(const std::string& name) {
  return name.size() <= 16 ? name : name.substr(0, 15) + "~";
}

std::string Percent(double fraction) {
  // Rounded down: 0% is none, 100% all.
  const double percent = std::floor(100.0 * fraction + 1e-9);
  return std::to_string(static_cast<int>(std::max(0.0, std::min(100.0, percent)))) + "%";
}

std::string VolumeText(const ViewConeCheck& check) {
  if (check.others.empty()) return "no other view to test against";
  if (!check.others_bounded) return "the others' cones do not bound a volume (give a --bbox)";
  if (check.others_cells == 0 || check.in_front < 0) {
    return "the others' common volume was not carved";
  }
  return "of their common volume " + Percent(check.in_front) + " is in front of it, " +
         Percent(check.in_image) + " in its image, " + Percent(check.in_foreground) +
         " in its silhouette";
}

std::string Status(const ViewConeCheck& check) {
  if (!check.usable) return "NOT CHECKED";
  return check.meets_others ? "meets the others'" : "MISSES the others'";
}

// "1, 3-7, 9" (ascending values).
std::string Ranges(const std::vector<int>& values) {
  std::string text;
  for (size_t i = 0; i < values.size();) {
    size_t j = i;
    while (j + 1 < values.size() && values[j + 1] == values[j] + 1) ++j;
    if (!text.empty()) text += ", ";
    text += std::to_string(values[i]);
    if (j > i) text += (j == i + 1 ? ", " : "-") + std::to_string(values[j]);
    i = j + 1;
  }
  return text;
}

std::string LowText(double median) {
  return "(low: the views' median is " + Percent(median) +
         "; a mask missing part of the subject (--threshold?), a flipped, mirrored or wrong "
         "image, or a wrong camera?)";
}

}  // namespace

double MedianInForeground(const std::vector<ViewConeCheck>& checks) {
  std::vector<double> values;
  for (const ViewConeCheck& check : checks) {
    if (!check.meets_others) return -1;
    if (check.in_foreground >= 0) values.push_back(check.in_foreground);
  }
  if (values.empty()) return -1;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

bool LowInForeground(const ViewConeCheck& check, double median) {
  return check.meets_others && median >= 0 && check.in_foreground >= 0 &&
         check.in_foreground < median - 0.15;
}

std::string ViewCheckFileName(int index) {
  char name[32];
  std::snprintf(name, sizeof(name), "check_%02d.png", index);
  return name;
}

std::string ViewCheckLine(int index, const std::string& name, const ViewConeCheck& check,
                          double median) {
  std::string line = "view " + std::to_string(index);
  if (!name.empty()) line += " (" + name + ")";
  line += ": " + Status(check);
  if (!check.usable) return line + ": " + check.problem;
  if (!check.others.empty()) {
    line += " (" + std::to_string(check.others.size()) +
            (check.others.size() == 1 ? " view)" : " views)");
  }
  line += ": " + VolumeText(check);
  if (!check.meets_others) line += ": " + check.problem;
  if (LowInForeground(check, median)) line += " " + LowText(median);
  return line;
}

RgbImage DrawViewCheck(const CameraSet& cameras, size_t view, const Mask& mask,
                       const ViewConeCheck& check, const std::vector<int>& indices,
                       double median) {
  if (view >= cameras.cameras.size()) {
    throw std::invalid_argument("camera check: view " + std::to_string(view) + " of " +
                                std::to_string(cameras.cameras.size()));
  }
  const Camera& camera = cameras.cameras[view];
  auto index_of = [&](size_t v) {
    return v < indices.size() ? indices[v] : static_cast<int>(v);
  };
  auto title = [&](size_t v) {
    const std::string name = ShortName(cameras.cameras[v].name);
    return std::to_string(index_of(v)) + (name.empty() ? "" : " " + name);
  };
  const bool has_mask = mask.width == camera.width && mask.height == camera.height &&
                        mask.width > 0 &&
                        mask.pixels.size() == static_cast<size_t>(mask.width) * mask.height;
  const RgbImage background =
      has_mask ? MaskToRgb(mask) : RgbImage(std::max(1, camera.width), std::max(1, camera.height));

  SkeletonDrawing drawing;
  for (const Segment3d& edge : BoxEdgesInFront(camera, check.others_box)) {
    drawing.polylines.push_back({edge[0], edge[1]});
  }
  // The other cameras' centres in the image are drawn; the others are
  // counted in a note (a long "outside view" list would hide the mask).
  std::vector<int> hidden;
  for (size_t v = 0; v < cameras.cameras.size(); ++v) {
    if (v == view) continue;
    const Eigen::Vector3d centre = cameras.cameras[v].Center();
    const Eigen::Vector2d pixel = camera.ToCamera(centre).z() > 0
                                      ? camera.Project(centre)
                                      : Eigen::Vector2d::Constant(std::nan(""));
    if (!(pixel.allFinite() && pixel.x() >= -0.5 && pixel.y() >= -0.5 &&
          pixel.x() < camera.width - 0.5 && pixel.y() < camera.height - 0.5)) {
      hidden.push_back(index_of(v));
      continue;
    }
    SkeletonDrawing::Label label;
    label.name = title(v);
    label.found = true;
    label.position = centre;
    drawing.labels.push_back(label);
  }
  drawing.caption = title(view) + ": " + Status(check);
  if (check.usable && check.meets_others && check.in_foreground >= 0) {
    drawing.notes.push_back("of the others' volume (the box) " + Percent(check.in_foreground) +
                            " is in the silhouette");
  } else if (check.usable && !check.meets_others && check.in_front >= 0) {
    drawing.notes.push_back("of the others' volume (the box) " + Percent(check.in_front) +
                            " is in front of the camera, " + Percent(check.in_image) +
                            " in the image, " + Percent(check.in_foreground) +
                            " in the silhouette");
  }
  if (!check.meets_others) drawing.notes.push_back(check.problem);
  if (LowInForeground(check, median)) drawing.notes.push_back(LowText(median));
  if (!hidden.empty()) {
    const bool all = hidden.size() + 1 == cameras.cameras.size();
    drawing.notes.push_back(
        (all ? std::string("every other camera is")
             : (hidden.size() == 1 ? "camera " : "cameras ") + Ranges(hidden) +
                   (hidden.size() == 1 ? " is" : " are")) +
        " behind this camera or outside its image");
  }
  OverlayStyle style;
  style.line_colour = check.meets_others ? kCheckAgreeColour : kCheckMissColour;
  style.vertex_radius = 0;
  return DrawOverlay(camera, background, drawing, style);
}

}  // namespace poseinit

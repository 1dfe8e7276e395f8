// Copyright poseinit authors. poseinit cameras check: every view's mask with
// the other cameras' centres and the other views' working volume drawn on
// it, and one line per view saying whether its silhouette's cone meets the
// others' (CheckViewCones). Drawn with overlay.h; no OpenCV type here.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "poseinit/pipeline/overlay.h"
#include "poseinit/visualhull/camera.h"
#include "poseinit/visualhull/hull.h"
#include "poseinit/visualhull/silhouette.h"

namespace poseinit {

/// Colours of DrawViewCheck's working volume: bluish green where the view
/// meets the others', vermillion where it does not (Okabe-Ito).
constexpr std::array<uint8_t, 3> kCheckAgreeColour = {0, 158, 115};
constexpr std::array<uint8_t, 3> kCheckMissColour = {213, 94, 0};

/// View `view` of `cameras` as poseinit cameras check draws it
/// (DrawOverlay over MaskToRgb(mask): white background, light grey
/// silhouette; a white image when the mask is empty or not the camera's
/// size):
/// - the working volume of the other views, check.others_box (the box of
///   their cones' intersection), as its 12 edges cut to their parts in
///   front of the camera (BoxEdgesInFront): bluish green when the view meets
///   the others', vermillion when not; where the view is right, the box
///   frames its silhouette;
/// - every other camera's centre as a grey disc with "INDEX NAME" beside
///   it (INDEX from `indices`, the cameras' numbers in their file, when
///   given, else their position; NAME cut to 16 characters); the centres
///   behind this camera or outside its image are listed as "outside view";
/// - the caption "INDEX NAME: meets the others'" or "... MISSES the
///   others'" (or "NOT CHECKED"), and in the bottom-left corner the problem
///   and where the others' volume lies in this view.
/// Throws std::invalid_argument when `view` is out of range, or as
/// DrawOverlay (a camera that fails Camera::Check()).
/// With `median` (MedianInForeground), a view LowInForeground says so in
/// its notes.
RgbImage DrawViewCheck(const CameraSet& cameras, size_t view, const Mask& mask,
                       const ViewConeCheck& check, const std::vector<int>& indices = {},
                       double median = -1);

/// The median of in_foreground over the views that have it; -1 when none
/// has, or when a view does not meet the others' (the views are then
/// tested against fewer others, whose common volume is larger, and their
/// fractions are lower for that alone: with a ring of 8, the view opposite
/// a bad one loses the only other view of its own profile).
double MedianInForeground(const std::vector<ViewConeCheck>& checks);

/// True when a view meets the others' but its in_foreground is more than
/// 15 points under `median` (MedianInForeground): most of the others'
/// volume is in its silhouette, but less than in the other views' (a mask
/// that lost part of the subject to its threshold, an image flipped about
/// the subject's own middle, a camera moved to where the subject looks
/// alike: see its picture).
bool LowInForeground(const ViewConeCheck& check, double median);

/// The line poseinit cameras check prints for a view (no newline), INDEX
/// and NAME as in DrawViewCheck:
/// "view 0 (cam00): meets the others' (7 views): of their common volume 100%
/// is in front of it, 100% in its image, 99% in its silhouette";
/// "view 3 (cam03): MISSES the others' (7 views): of their common volume
/// ... 0% in its silhouette: PROBLEM"; "view 4 (cam04): NOT CHECKED:
/// PROBLEM" for a view that cannot be tested. Percentages are rounded
/// down, so that 0% means none and 100% all. When LowInForeground(check,
/// median), "(low: the views' median is 97%; a mask missing part of the
/// subject (--threshold?), a flipped, mirrored or wrong image, or a wrong
/// camera?)" follows.
std::string ViewCheckLine(int index, const std::string& name, const ViewConeCheck& check,
                          double median = -1);

/// The file name of view INDEX's picture: "check_03.png" (two digits at
/// least).
std::string ViewCheckFileName(int index);

}  // namespace poseinit

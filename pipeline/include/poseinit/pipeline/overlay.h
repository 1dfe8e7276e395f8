// Copyright poseinit authors. Pictures to inspect a result: the labelled
// skeleton projected into each view (overlay_NN.png) and all views on one
// contact sheet. Drawn with OpenCV inside overlay.cc; no OpenCV type here.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "poseinit/visualhull/camera.h"
#include "poseinit/visualhull/silhouette.h"

namespace poseinit {

/// An 8-bit colour image: `pixels` is height rows of width pixels, row-major
/// from the top-left pixel, each three bytes red, green, blue. Pixel (x, y)
/// is the one whose centre is at image coordinates (x, y), as in Camera.
struct RgbImage {
  /// Size in pixels.
  int width = 0;
  int height = 0;
  /// 3 * width * height bytes, R G B per pixel, row after row.
  std::vector<uint8_t> pixels;

  /// An empty (0 by 0) image.
  RgbImage() = default;
  /// A width by height image filled with `fill` ({red, green, blue}).
  RgbImage(int width, int height,
           const std::array<uint8_t, 3>& fill = {255, 255, 255});

  /// True when (x, y) is inside the image.
  bool Contains(int x, int y) const {
    return x >= 0 && y >= 0 && x < width && y < height;
  }
  /// The colour {red, green, blue} of pixel (x, y), which must be inside.
  std::array<uint8_t, 3> At(int x, int y) const;
  /// Sets pixel (x, y), which must be inside, to `rgb`.
  void Set(int x, int y, const std::array<uint8_t, 3>& rgb);
  /// True when the size is positive and pixels.size() == 3 * width * height;
  /// otherwise false with the reason in `*why` (if not null).
  bool Check(std::string* why = nullptr) const;
};

/// Reads an image (any format and depth OpenCV reads; grey images become
/// grey RGB, 16-bit images are scaled to 8 bits, alpha is dropped). Throws
/// std::invalid_argument("<path>: <problem>") when the file is missing or is
/// not an image.
RgbImage ReadRgbImage(const std::string& path);

/// Writes the image as an 8-bit RGB PNG (whatever the extension of `path`).
/// Throws std::invalid_argument naming the path when the image fails
/// Check() or the file cannot be written.
void WritePng(const std::string& path, const RgbImage& image);

/// A silhouette as a quiet background for DrawOverlay: white background,
/// light grey subject (RGB 210) with a mid-grey (RGB 150) one-pixel rim
/// along its boundary, so that coloured marks and dark lines stand out.
/// Throws std::invalid_argument when the mask is empty or inconsistent.
RgbImage MaskToRgb(const Mask& mask);

/// The label names, in the order of the output files: head, left_hand,
/// right_hand, left_foot, right_foot, torso, crotch.
const std::vector<std::string>& LabelNames();

/// The colour {red, green, blue} of a label, from the Okabe-Ito palette
/// (distinguishable with the common colour-vision deficiencies): head
/// reddish purple, left_hand blue, right_hand vermillion, left_foot sky
/// blue, right_foot orange, torso bluish green, crotch yellow; the
/// subject's left is blue, the right red-orange. Any other name: grey
/// (128, 128, 128).
std::array<uint8_t, 3> LabelColour(const std::string& name);

/// What DrawOverlay draws, in world coordinates (the cameras' world).
struct SkeletonDrawing {
  /// Data-tree edges as polylines along the skeleton; each polyline joins
  /// consecutive points with straight 3D segments.
  std::vector<std::vector<Eigen::Vector3d>> polylines;
  /// The data tree's vertices (junctions and ends), drawn as small dots.
  std::vector<Eigen::Vector3d> tree_vertices;
  /// One labelled point.
  struct Label {
    /// A label name (LabelNames(); other names are drawn in grey).
    std::string name;
    /// False when the alignment did not find this label; then `position`
    /// is ignored and the name is listed as not found.
    bool found = false;
    /// World position of the label (when found).
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
  };
  /// The labels, found or not.
  std::vector<Label> labels;
  /// Text for the top-left corner ("view 03"); empty: none.
  std::string caption;
  /// Lines of text for the bottom-left corner, above the "not found" and
  /// "outside view" lists, each wrapped at spaces to the image's width
  /// (poseinit cameras check says there how the view fails); empty: none.
  std::vector<std::string> notes;
};

/// Sizes and colours of DrawOverlay. Lengths are in pixels of a 640 by 480
/// image and multiplied by `scale`.
struct OverlayStyle {
  /// Multiplies every length below; 0: automatic, min(width, height) / 480
  /// of the image, but at least 1 (a 1600x1200 view is drawn 2.5 times as
  /// thick as a 640x480 one, so both read the same when shown at the same
  /// size).
  double scale = 0;
  /// Width of the skeleton lines.
  double line_width = 2.0;
  /// Width of the light halo on each side of the skeleton lines and around
  /// dots and label discs (0: none); it keeps them visible on dark
  /// photographs.
  double line_halo = 1.0;
  /// Radius of the tree-vertex dots (0: no dots).
  double vertex_radius = 3.0;
  /// Radius of the label discs, outline included.
  double label_radius = 6.5;
  /// Width of the dark outline of the label discs.
  double label_outline = 1.5;
  /// Height of capital letters of the text.
  double text_height = 11.0;
  /// Colour {red, green, blue} of skeleton lines and tree-vertex dots.
  std::array<uint8_t, 3> line_colour = {45, 45, 55};
  /// Colour of the text, the disc outlines' colour too.
  std::array<uint8_t, 3> text_colour = {20, 20, 20};
  /// Colour of the halos around text and lines.
  std::array<uint8_t, 3> halo_colour = {255, 255, 255};

  /// True when scale >= 0, label_radius > label_outline > 0, line_width >
  /// 0, text_height > 0, line_halo >= 0 and vertex_radius >= 0 (all
  /// finite); otherwise false with the reason in `*why` (if not null).
  bool Check(std::string* why = nullptr) const;
};

/// Draws `drawing` as seen by `camera` over a copy of `background`:
/// - polylines projected with distortion (Camera::Project; each 3D segment
///   subdivided so that the curved image of a straight segment is followed
///   to a pixel or so), anti-aliased, clipped to the image; a segment with
///   an end on or behind the camera plane (camera z <= 0) is not drawn;
/// - tree vertices as small dots;
/// - each found label as a filled disc in LabelColour with a dark outline
///   (the extremities' discs over the torso's and crotch's), its name
///   written beside it (dark text with a light halo), on the side where the
///   text stays inside the image, clear of the other labels and covering
///   the least skeleton line;
/// - in the bottom-left corner "not found: ..." for labels not found, and
///   "outside view: ..." for found labels behind the camera or outside the
///   image; above them the drawing's notes; the caption in the top-left
///   corner.
/// The result has the background's size. Throws std::invalid_argument when
/// the camera fails Camera::Check() ("camera NAME: ..."), the style fails
/// Check(), the background fails RgbImage::Check() or is not camera.width
/// by camera.height (the message gives both sizes), or a point of the
/// drawing (polyline point, tree vertex, found label) is not finite.
RgbImage DrawOverlay(const Camera& camera, const RgbImage& background,
                     const SkeletonDrawing& drawing,
                     const OverlayStyle& style = {});

/// Gap, in pixels, between the views of ContactSheet and around them.
constexpr int kContactSheetGap = 4;

/// All views on one image, in reading order on a grid of
/// cols = ceil(sqrt(n)) columns and rows = ceil(n / cols) rows, on a dark
/// grey (RGB 70) ground with kContactSheetGap pixels between the views and
/// around them. Every cell is W by H, the largest width and height among
/// the views, scaled by s = min(1, (max_width - (cols + 1) * gap) /
/// (cols * W)) and rounded to whole pixels (at least 1); each view is
/// scaled by the same factor (area averaging), keeps its aspect ratio and
/// sits at the top-left of its cell. The sheet is cols * cell_w + (cols + 1)
/// * gap wide and rows * cell_h + (rows + 1) * gap high, so at most
/// max_width wide. Throws std::invalid_argument when `views` is empty, a
/// view fails RgbImage::Check() (naming its index), or max_width leaves
/// less than one pixel per column.
RgbImage ContactSheet(const std::vector<RgbImage>& views, int max_width = 2400);

}  // namespace poseinit

// Copyright poseinit authors. Tests of the overlay pictures: truth by
// construction (a camera looking at known points), plus a picture of a
// generated subject written for a person to look at.
#include "poseinit/pipeline/overlay.h"
#include "poseinit/pipeline/plot.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Core>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "poseinit/visualhull/render.h"
#include "poseinit/visualhull/rig.h"
#include "poseinit/visualhull/synthetic_human.h"
#include "../visualhull/test_util.h"

namespace poseinit {
namespace {

using Rgb = std::array<uint8_t, 3>;

const Rgb kGround = {10, 200, 30};

std::filesystem::path TestDir(const std::string& name) {
  return testing_util::TestDir("overlay_test_", name);
}

using testing_util::ErrorOf;

// At the world origin looking along +Z, +X right, +Y down; the world point
// (x, y, z) projects to (cx + f x / z, cy + f y / z).
Camera FrontCamera(int width = 640, int height = 480) {
  Camera camera;
  camera.name = "front";
  camera.width = width;
  camera.height = height;
  camera.fx = camera.fy = 500.0 * width / 640.0;
  camera.cx = width / 2.0;
  camera.cy = height / 2.0;
  return camera;
}

RgbImage Ground(const Camera& camera) {
  return RgbImage(camera.width, camera.height, kGround);
}

SkeletonDrawing::Label Found(const std::string& name, const Eigen::Vector3d& p) {
  SkeletonDrawing::Label label;
  label.name = name;
  label.found = true;
  label.position = p;
  return label;
}

SkeletonDrawing::Label Missing(const std::string& name) {
  SkeletonDrawing::Label label;
  label.name = name;
  return label;
}

Eigen::Vector2i Pixel(const Camera& camera, const Eigen::Vector3d& world) {
  const Eigen::Vector2d p = camera.Project(world);
  return Eigen::Vector2i(static_cast<int>(std::lround(p.x())),
                         static_cast<int>(std::lround(p.y())));
}

int MaxChannelDifference(const Rgb& a, const Rgb& b) {
  int d = 0;
  for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(a[k]) - int(b[k])));
  return d;
}

// Pixels of `image` in [x0, x1) x [y0, y1) that differ from `colour`.
int CountChanged(const RgbImage& image, const Rgb& colour, int x0, int y0, int x1,
                 int y1) {
  int count = 0;
  for (int y = std::max(0, y0); y < std::min(image.height, y1); ++y) {
    for (int x = std::max(0, x0); x < std::min(image.width, x1); ++x) {
      if (image.At(x, y) != colour) ++count;
    }
  }
  return count;
}

// Pixels in the rectangle within `tolerance` of `colour` in every channel.
int CountNear(const RgbImage& image, const Rgb& colour, int tolerance, int x0, int y0,
              int x1, int y1) {
  int count = 0;
  for (int y = std::max(0, y0); y < std::min(image.height, y1); ++y) {
    for (int x = std::max(0, x0); x < std::min(image.width, x1); ++x) {
      if (MaxChannelDifference(image.At(x, y), colour) <= tolerance) ++count;
    }
  }
  return count;
}

TEST(LinePlot, LegendBesideThePlotOrInsideWhenTooWide) {
  PlotSeries series;
  series.name = "noise none: success";
  series.x = {4, 6, 8, 12};
  series.y = {40, 80, 95, 100};
  LinePlotOptions options;
  options.legend_outside = true;
  options.width = 1250;
  options.y_include_low = 0;
  options.y_include_high = 100;
  options.note = "60 frames per point\nfilled: success";
  const std::string beside = (TestDir("plot") / "beside.png").string();
  WriteLinePlotPng({series}, options, beside);
  const cv::Mat image = cv::imread(beside);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 1250);
  EXPECT_EQ(image.rows, 650);
  // The plot's frame (its right edge, the rightmost column dark over most
  // of the height) ends well before the image does, the legend beside it.
  const auto frame_right = [](const cv::Mat& bgr) {
    cv::Mat grey;
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
    for (int x = grey.cols - 1; x >= 0; --x) {
      if (cv::countNonZero(grey.col(x) < 60) > grey.rows / 2) return x;
    }
    return -1;
  };
  EXPECT_GT(frame_right(image), 0);
  EXPECT_LT(frame_right(image), image.cols * 85 / 100);
  // A legend wider than the image goes back inside: no empty plot, no throw.
  series.name = std::string(400, 'x');
  const std::string inside = (TestDir("plot") / "inside.png").string();
  EXPECT_NO_THROW(WriteLinePlotPng({series}, options, inside));
  const cv::Mat fallback = cv::imread(inside);
  ASSERT_FALSE(fallback.empty());
  EXPECT_GT(frame_right(fallback), fallback.cols * 95 / 100);
}

TEST(Overlay, LabelNamesAndColours) {
  const std::vector<std::string> expected = {"head",       "left_hand", "right_hand",
                                             "left_foot",  "right_foot", "torso",
                                             "crotch"};
  EXPECT_EQ(LabelNames(), expected);
  std::set<Rgb> colours;
  for (const std::string& name : LabelNames()) {
    const Rgb colour = LabelColour(name);
    EXPECT_NE(colour, (Rgb{128, 128, 128})) << name;
    colours.insert(colour);
  }
  EXPECT_EQ(colours.size(), LabelNames().size());
  // Left and right far apart (blue against red-orange).
  EXPECT_GT(MaxChannelDifference(LabelColour("left_hand"), LabelColour("right_hand")), 150);
  EXPECT_GT(MaxChannelDifference(LabelColour("left_foot"), LabelColour("right_foot")), 140);
  EXPECT_EQ(LabelColour("elbow"), (Rgb{128, 128, 128}));
  EXPECT_EQ(LabelColour(""), (Rgb{128, 128, 128}));
}

TEST(Overlay, FoundLabelHasItsColourAtItsProjection) {
  const Camera camera = FrontCamera();
  SkeletonDrawing drawing;
  drawing.labels = {Found("head", {0, -0.5, 5}), Found("left_hand", {1, 0, 5}),
                    Found("right_foot", {-1, 1, 5})};
  const RgbImage image = DrawOverlay(camera, Ground(camera), drawing);
  ASSERT_EQ(image.width, 640);
  ASSERT_EQ(image.height, 480);
  for (const SkeletonDrawing::Label& label : drawing.labels) {
    const Eigen::Vector2i p = Pixel(camera, label.position);
    EXPECT_EQ(image.At(p.x(), p.y()), LabelColour(label.name)) << label.name;
    // The disc has a radius of several pixels.
    EXPECT_EQ(image.At(p.x() + 3, p.y()), LabelColour(label.name)) << label.name;
  }
  EXPECT_EQ(Pixel(camera, {0, -0.5, 5}), Eigen::Vector2i(320, 190));
  // Far from everything: untouched.
  EXPECT_EQ(image.At(620, 20), kGround);
  EXPECT_EQ(image.At(320, 400), kGround);
  EXPECT_EQ(CountChanged(image, kGround, 500, 0, 640, 150), 0);
}

TEST(Overlay, NameIsWrittenBesideTheDiscAndInsideTheImage) {
  const Camera camera = FrontCamera();
  const OverlayStyle style;
  const Rgb dark = style.text_colour;
  // In the middle: the name goes to the right of the disc.
  {
    SkeletonDrawing drawing;
    drawing.labels = {Found("head", {0, 0, 5})};
    const RgbImage image = DrawOverlay(camera, Ground(camera), drawing);
    EXPECT_GT(CountNear(image, dark, 40, 330, 225, 400, 255), 10);
    EXPECT_EQ(CountNear(image, dark, 40, 240, 225, 310, 255), 0);
  }
  // At the right edge: to the left, all of it inside the image.
  {
    SkeletonDrawing drawing;
    const double x = (634 - 320) * 5 / 500.0;
    drawing.labels = {Found("right_hand", {x, 0, 5})};
    ASSERT_EQ(Pixel(camera, drawing.labels[0].position), Eigen::Vector2i(634, 240));
    const RgbImage image = DrawOverlay(camera, Ground(camera), drawing);
    EXPECT_GT(CountNear(image, dark, 40, 520, 225, 624, 255), 10);
    EXPECT_EQ(image.At(634, 240), LabelColour("right_hand"));
  }
  // At the bottom-right corner: above-left, still inside.
  {
    SkeletonDrawing drawing;
    drawing.labels = {Found("left_foot", {(636 - 320) * 5 / 500.0, (476 - 240) * 5 / 500.0, 5})};
    const RgbImage image = DrawOverlay(camera, Ground(camera), drawing);
    EXPECT_GT(CountNear(image, dark, 40, 500, 420, 636, 476), 10);
  }
}

TEST(Overlay, PolylineColoursItsProjectedMidpoint) {
  const Camera camera = FrontCamera();
  const OverlayStyle style;
  SkeletonDrawing drawing;
  const Eigen::Vector3d a(-1, 0.2, 5), b(1, 0.2, 5), c(1, 1, 5);
  drawing.polylines = {{a, b, c}};
  const RgbImage image = DrawOverlay(camera, Ground(camera), drawing);
  for (const Eigen::Vector3d& mid : {Eigen::Vector3d((a + b) / 2), Eigen::Vector3d((b + c) / 2)}) {
    const Eigen::Vector2i p = Pixel(camera, mid);
    EXPECT_LE(MaxChannelDifference(image.At(p.x(), p.y()), style.line_colour), 30)
        << p.transpose();
  }
  EXPECT_EQ(Pixel(camera, (a + b) / 2), Eigen::Vector2i(320, 260));
  // Not along the line: untouched.
  EXPECT_EQ(image.At(320, 240), kGround);
  EXPECT_EQ(image.At(320, 280), kGround);
  EXPECT_EQ(image.At(200, 260), kGround);
}

TEST(Overlay, PolylineFollowsTheDistortedImageOfASegment) {
  Camera camera = FrontCamera();
  camera.distortion = {0.2, 0, 0, 0};
  const OverlayStyle style;
  SkeletonDrawing drawing;
  const Eigen::Vector3d a(-2, 1.5, 5), b(2, 1.5, 5);
  drawing.polylines = {{a, b}};
  const RgbImage image = DrawOverlay(camera, Ground(camera), drawing);
  // The straight chord between the projected ends passes about 4.8 pixels
  // below the projected midpoint; the drawn curve goes through it.
  const Eigen::Vector2d chord_mid = (camera.Project(a) + camera.Project(b)) / 2;
  const Eigen::Vector2d mid = camera.Project((a + b) / 2);
  ASSERT_GT(std::abs(chord_mid.y() - mid.y()), 4.0);
  const Eigen::Vector2i p = Pixel(camera, (a + b) / 2);
  EXPECT_LE(MaxChannelDifference(image.At(p.x(), p.y()), style.line_colour), 30);
  EXPECT_EQ(image.At(static_cast<int>(std::lround(chord_mid.x())),
                     static_cast<int>(std::lround(chord_mid.y())) + 1),
            kGround);
}

TEST(Overlay, PointsBehindTheCameraDrawNothing) {
  const Camera camera = FrontCamera();
  const RgbImage ground = Ground(camera);
  SkeletonDrawing drawing;
  drawing.polylines = {{Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(0.1, 0, -5)},
                       {Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(1, 1, -2)},
                       {Eigen::Vector3d(0.2, 0.2, 0), Eigen::Vector3d(0.2, 0.2, 3)}};
  drawing.tree_vertices = {Eigen::Vector3d(0, 0, -5), Eigen::Vector3d(0, 0, 0)};
  const RgbImage image = DrawOverlay(camera, ground, drawing);
  EXPECT_EQ(image.pixels, ground.pixels);

  // A found label behind the camera: no disc; listed in the bottom-left
  // corner instead, nothing else drawn.
  drawing.labels = {Found("head", {0, 0, -3})};
  const RgbImage listed = DrawOverlay(camera, ground, drawing);
  EXPECT_EQ(CountChanged(listed, kGround, 0, 0, 640, 400), 0);
  EXPECT_GT(CountChanged(listed, kGround, 0, 400, 320, 480), 20);
}

TEST(Overlay, NotFoundLabelsAndCaptionAreWrittenInCorners) {
  const Camera camera = FrontCamera();
  const RgbImage ground = Ground(camera);
  SkeletonDrawing drawing;
  drawing.labels = {Found("head", {0, 0, 5})};
  const RgbImage plain = DrawOverlay(camera, ground, drawing);
  EXPECT_EQ(CountChanged(plain, kGround, 0, 0, 200, 60), 0);
  EXPECT_EQ(CountChanged(plain, kGround, 0, 420, 320, 480), 0);

  drawing.labels.push_back(Missing("left_foot"));
  drawing.caption = "view 03";
  const RgbImage noted = DrawOverlay(camera, ground, drawing);
  EXPECT_GT(CountChanged(noted, kGround, 0, 0, 200, 60), 20);
  EXPECT_GT(CountChanged(noted, kGround, 0, 420, 320, 480), 20);
  // The rest of the picture is the same.
  EXPECT_EQ(CountChanged(noted, kGround, 200, 60, 640, 420),
            CountChanged(plain, kGround, 200, 60, 640, 420));

  // Every label missing: the list wraps, and stays inside the image.
  SkeletonDrawing all_missing;
  for (const std::string& name : LabelNames()) all_missing.labels.push_back(Missing(name));
  const Camera small = FrontCamera(320, 240);
  const RgbImage wrapped = DrawOverlay(small, Ground(small), all_missing);
  EXPECT_GT(CountChanged(wrapped, kGround, 0, 120, 320, 240), 100);
  EXPECT_EQ(CountChanged(wrapped, kGround, 0, 0, 320, 100), 0);
}

TEST(Overlay, SizesScaleWithTheImage) {
  const Camera small = FrontCamera(640, 480);
  const Camera large = FrontCamera(1600, 1200);
  SkeletonDrawing drawing;
  drawing.labels = {Found("torso", {0, 0, 5})};
  const RgbImage a = DrawOverlay(small, Ground(small), drawing);
  const RgbImage b = DrawOverlay(large, Ground(large), drawing);
  const Rgb torso = LabelColour("torso");
  const int disc_small = CountNear(a, torso, 0, 0, 0, a.width, a.height);
  const int disc_large = CountNear(b, torso, 0, 0, 0, b.width, b.height);
  // Area grows with the square of the scale (2.5).
  EXPECT_GT(disc_large, 4.5 * disc_small);
  EXPECT_LT(disc_large, 8.0 * disc_small);
  // An explicit scale overrides the automatic one.
  OverlayStyle style;
  style.scale = 1;
  const RgbImage c = DrawOverlay(large, Ground(large), drawing, style);
  EXPECT_EQ(CountNear(c, torso, 0, 0, 0, c.width, c.height), disc_small);
}

TEST(Overlay, BadInputIsRejected) {
  const Camera camera = FrontCamera();
  SkeletonDrawing drawing;
  const std::string size = ErrorOf(
      [&] { DrawOverlay(camera, RgbImage(320, 240), drawing); });
  EXPECT_NE(size.find("320x240"), std::string::npos) << size;
  EXPECT_NE(size.find("640x480"), std::string::npos) << size;
  EXPECT_NE(size.find("front"), std::string::npos) << size;

  RgbImage broken = Ground(camera);
  broken.pixels.pop_back();
  EXPECT_NE(ErrorOf([&] { DrawOverlay(camera, broken, drawing); }).find("bytes"),
            std::string::npos);

  Camera bad = camera;
  bad.fx = -1;
  EXPECT_NE(ErrorOf([&] { DrawOverlay(bad, Ground(camera), drawing); })
                .find("camera front"),
            std::string::npos);

  OverlayStyle style;
  style.label_radius = 1;
  EXPECT_NE(ErrorOf([&] { DrawOverlay(camera, Ground(camera), drawing, style); })
                .find("label_radius"),
            std::string::npos);

  SkeletonDrawing nan = drawing;
  nan.polylines = {{Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(0, NAN, 5)}};
  EXPECT_NE(ErrorOf([&] { DrawOverlay(camera, Ground(camera), nan); })
                .find("polyline 0, point 1"),
            std::string::npos);
  SkeletonDrawing nan_label = drawing;
  nan_label.labels = {Found("head", Eigen::Vector3d(INFINITY, 0, 5))};
  EXPECT_NE(ErrorOf([&] { DrawOverlay(camera, Ground(camera), nan_label); }).find("head"),
            std::string::npos);
  // A label not found may carry any position.
  SkeletonDrawing ignored = drawing;
  ignored.labels = {Missing("head")};
  ignored.labels[0].position = Eigen::Vector3d::Constant(NAN);
  EXPECT_NO_THROW(DrawOverlay(camera, Ground(camera), ignored));
}

TEST(Overlay, ContactSheetGrid) {
  const int g = kContactSheetGap;
  auto views = [](int n, int w, int h) {
    std::vector<RgbImage> out;
    for (int i = 0; i < n; ++i) {
      out.emplace_back(w, h, Rgb{static_cast<uint8_t>(20 * i + 10), 100, 200});
    }
    return out;
  };
  const RgbImage one = ContactSheet(views(1, 640, 480));
  EXPECT_EQ(one.width, 640 + 2 * g);
  EXPECT_EQ(one.height, 480 + 2 * g);
  EXPECT_EQ(one.At(g, g), (Rgb{10, 100, 200}));
  EXPECT_EQ(one.At(g + 639, g + 479), (Rgb{10, 100, 200}));

  const RgbImage three = ContactSheet(views(3, 640, 480));  // 2 x 2, one empty
  EXPECT_EQ(three.width, 2 * 640 + 3 * g);
  EXPECT_EQ(three.height, 2 * 480 + 3 * g);
  EXPECT_EQ(three.At(2 * g + 640 + 5, g + 5), (Rgb{30, 100, 200}));
  EXPECT_EQ(three.At(g + 5, 2 * g + 480 + 5), (Rgb{50, 100, 200}));
  EXPECT_EQ(three.At(2 * g + 640 + 5, 2 * g + 480 + 5), (Rgb{70, 70, 70}));

  const RgbImage eight = ContactSheet(views(8, 640, 480));  // 3 x 3, fits
  EXPECT_EQ(eight.width, 3 * 640 + 4 * g);
  EXPECT_EQ(eight.height, 3 * 480 + 4 * g);
  EXPECT_EQ(eight.At(3 * g + 2 * 640 + 5, 2 * g + 480 + 5), (Rgb{110, 100, 200}));

  // Large views are scaled down to max_width.
  const RgbImage big = ContactSheet(views(8, 1600, 1200), 2400);
  EXPECT_LE(big.width, 2400);
  EXPECT_GE(big.width, 2390);
  const double cell_h = (big.height - 4.0 * g) / 3.0;
  EXPECT_NEAR(cell_h, 1200 * (2400 - 4.0 * g) / (3 * 1600), 1.0);
  const RgbImage narrow = ContactSheet(views(3, 640, 480), 500);
  EXPECT_LE(narrow.width, 500);
  EXPECT_NEAR((narrow.height - 3.0 * g) / 2.0, 480.0 * (500 - 3 * g) / (2 * 640), 1.0);

  EXPECT_NE(ErrorOf([] { ContactSheet({}); }).find("no views"), std::string::npos);
  std::vector<RgbImage> bad = views(2, 10, 10);
  bad[1].pixels.clear();
  EXPECT_NE(ErrorOf([&] { ContactSheet(bad); }).find("view 1"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ContactSheet(views(4, 10, 10), 5); }).find("max_width"),
            std::string::npos);
}

TEST(Overlay, PngRoundTrip) {
  std::mt19937 random(3);
  RgbImage image(37, 23);
  for (uint8_t& byte : image.pixels) byte = static_cast<uint8_t>(random() & 255);
  const std::string path = (TestDir("png") / "round_trip.png").string();
  WritePng(path, image);
  const RgbImage back = ReadRgbImage(path);
  EXPECT_EQ(back.width, image.width);
  EXPECT_EQ(back.height, image.height);
  EXPECT_EQ(back.pixels, image.pixels);
  // PNG whatever the extension.
  const std::string odd = (TestDir("png") / "picture.dat").string();
  WritePng(odd, image);
  std::ifstream in(odd, std::ios::binary);
  char magic[4] = {};
  in.read(magic, 4);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  EXPECT_EQ(ReadRgbImage(odd).pixels, image.pixels);

  const std::string missing_dir = (TestDir("png") / "no_such_dir" / "x.png").string();
  EXPECT_NE(ErrorOf([&] { WritePng(missing_dir, image); }).find(missing_dir),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { WritePng(path, RgbImage()); }).find(path), std::string::npos);
}

TEST(Overlay, ReadRgbImageReadsGreyAndRejectsNonImages) {
  Mask mask(5, 4);
  mask.Set(1, 2, true);
  const std::string grey = (TestDir("read") / "grey.png").string();
  WriteMask(grey, mask);
  const RgbImage image = ReadRgbImage(grey);
  ASSERT_EQ(image.width, 5);
  ASSERT_EQ(image.height, 4);
  EXPECT_EQ(image.At(1, 2), (Rgb{255, 255, 255}));
  EXPECT_EQ(image.At(0, 0), (Rgb{0, 0, 0}));

  const std::string missing = (TestDir("read") / "missing.png").string();
  const std::string message = ErrorOf([&] { ReadRgbImage(missing); });
  EXPECT_NE(message.find(missing), std::string::npos) << message;
  EXPECT_NE(message.find("no such file"), std::string::npos) << message;

  const std::string text = (TestDir("read") / "text.png").string();
  std::ofstream(text) << "not an image\n";
  EXPECT_NE(ErrorOf([&] { ReadRgbImage(text); }).find(text), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadRgbImage(TestDir("read").string()); })
                .find("not a regular file"),
            std::string::npos);
}

TEST(Overlay, MaskToRgbShowsSubjectRimAndBackground) {
  Mask mask(6, 6);
  for (int y = 1; y <= 4; ++y) {
    for (int x = 1; x <= 4; ++x) mask.Set(x, y, true);
  }
  const RgbImage image = MaskToRgb(mask);
  EXPECT_EQ(image.At(0, 0), (Rgb{255, 255, 255}));
  EXPECT_EQ(image.At(1, 1), (Rgb{150, 150, 150}));
  EXPECT_EQ(image.At(4, 2), (Rgb{150, 150, 150}));
  EXPECT_EQ(image.At(2, 2), (Rgb{210, 210, 210}));
  EXPECT_EQ(image.At(3, 3), (Rgb{210, 210, 210}));
  EXPECT_NE(ErrorOf([] { MaskToRgb(Mask()); }).find("0x0"), std::string::npos);
}

// The drawing of a generated subject's ground truth: polylines along the
// limbs through the joints, tree vertices at the junctions and tips, labels
// at the tips (torso at the base of the neck, crotch at the pelvis).
SkeletonDrawing SubjectDrawing(const SyntheticHuman& subject) {
  auto joint = [&](const std::string& name) { return subject.FindJoint(name); };
  auto tip = [&](const std::string& name) { return subject.FindExtremity(name).tip; };
  SkeletonDrawing drawing;
  drawing.polylines.push_back({joint("neck"), joint("head"), tip("head")});
  drawing.polylines.push_back({joint("neck"), joint("spine"), joint("pelvis")});
  for (const std::string side : {"left", "right"}) {
    drawing.polylines.push_back({joint("neck"), joint(side + "_shoulder"),
                                 joint(side + "_elbow"), joint(side + "_wrist"),
                                 tip(side + "_hand")});
    drawing.polylines.push_back({joint("pelvis"), joint(side + "_hip"),
                                 joint(side + "_knee"), joint(side + "_ankle"),
                                 tip(side + "_foot")});
  }
  drawing.tree_vertices = {joint("neck"), joint("pelvis")};
  for (const Extremity& extremity : subject.extremities) {
    drawing.tree_vertices.push_back(extremity.tip);
    drawing.labels.push_back(Found(extremity.name, extremity.tip));
  }
  drawing.labels.push_back(Found("torso", joint("neck")));
  drawing.labels.push_back(Found("crotch", joint("pelvis")));
  return drawing;
}

// Writes overlays of a walking subject seen by a ring of 8 cameras and one
// above, and their contact sheet, to $POSEINIT_OVERLAY_DEMO (or a temporary
// folder), for a person to look at; checks what can be checked by
// construction.
TEST(Overlay, SyntheticSubjectPictures) {
  const char* env = std::getenv("POSEINIT_OVERLAY_DEMO");
  const std::filesystem::path dir = env != nullptr ? std::filesystem::path(env)
                                                   : TestDir("demo");
  std::filesystem::create_directories(dir);
  SyntheticHumanOptions options;
  options.grid_spacing = 0.012;
  const SyntheticHuman subject =
      MakeSyntheticHuman(NamedPose("walking"), BodyShape(), options);
  RigOptions rig;
  rig.top = true;
  const CameraSet cameras = MakeRing(rig);
  const std::vector<Mask> masks = RenderSilhouettes(subject.mesh, cameras);
  SkeletonDrawing drawing = SubjectDrawing(subject);

  std::vector<RgbImage> overlays;
  for (size_t i = 0; i < cameras.cameras.size(); ++i) {
    char caption[48];
    std::snprintf(caption, sizeof caption, "view %02zu", i);
    drawing.caption = caption;
    const RgbImage background = MaskToRgb(masks[i]);
    const RgbImage overlay = DrawOverlay(cameras.cameras[i], background, drawing);
    char name[48];
    std::snprintf(name, sizeof name, "overlay_%02zu.png", i);
    WritePng((dir / name).string(), overlay);
    overlays.push_back(overlay);
    // The crotch disc is drawn last among the labels but the pelvis is
    // inside the body: in the front view its pixel has the crotch colour.
    if (i == 0) {
      const Eigen::Vector2i p = Pixel(cameras.cameras[i], subject.FindJoint("pelvis"));
      EXPECT_EQ(overlay.At(p.x(), p.y()), LabelColour("crotch"));
      EXPECT_EQ(overlay.At(5, 470), background.At(5, 470));
    }
  }
  const RgbImage sheet = ContactSheet(overlays);
  WritePng((dir / "contact_sheet.png").string(), sheet);
  EXPECT_LE(sheet.width, 2400);
  EXPECT_EQ(ReadRgbImage((dir / "contact_sheet.png").string()).pixels, sheet.pixels);

  // A large view with two labels missing.
  RigOptions large = rig;
  large.width = 1600;
  large.height_px = 1200;
  large.cameras = 3;
  large.top = false;
  const CameraSet large_cameras = MakeRing(large);
  const Camera& camera = large_cameras.cameras[1];
  const Mask mask = RenderSilhouette(subject.mesh, camera);
  SkeletonDrawing partial = SubjectDrawing(subject);
  partial.labels[3].found = false;  // left_foot
  partial.labels[2].found = false;  // right_hand
  partial.caption = "view 01 (1600x1200)";
  WritePng((dir / "overlay_large.png").string(),
           DrawOverlay(camera, MaskToRgb(mask), partial));

  // Over a dark, busy "photograph": a brown subject on a noisy blue-grey
  // ground with stripes, so that the halos have something to do.
  const Camera& front = cameras.cameras[0];
  RgbImage photo(front.width, front.height);
  std::mt19937 random(11);
  for (int y = 0; y < photo.height; ++y) {
    for (int x = 0; x < photo.width; ++x) {
      const int noise = static_cast<int>(random() % 40);
      const int stripe = ((x + y) / 24) % 2 ? 30 : 0;
      Rgb colour = {static_cast<uint8_t>(40 + noise + stripe),
                    static_cast<uint8_t>(50 + noise + stripe),
                    static_cast<uint8_t>(70 + noise + stripe)};
      if (masks[0].At(x, y)) {
        colour = {static_cast<uint8_t>(120 + noise), static_cast<uint8_t>(80 + noise / 2),
                  static_cast<uint8_t>(50 + noise / 2)};
      }
      photo.Set(x, y, colour);
    }
  }
  drawing.caption = "view 00 over a photograph";
  WritePng((dir / "overlay_photo.png").string(), DrawOverlay(front, photo, drawing));
}

}  // namespace
}  // namespace poseinit

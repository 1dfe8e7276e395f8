// Copyright poseinit authors. The camera importers of issue 19: each format
// written here by hand from known K, R, t (and distortion), read back by
// ReadCameraSet, and projected against cv::projectPoints; detection, forcing,
// malformed files; the Middlebury dino through every format.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "poseinit/visualhull/camera.h"
#include "poseinit/visualhull/camera_io.h"
#include "test_util.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;
using testing_util::ThrowsNaming;
using testing_util::WriteText;

const std::string kDinoPar =
    std::string(POSEINIT_SHARED_DATA) + "/middlebury_dino_sparse_ring/dinoSR_par.txt";

std::string Folder(const std::string& name) {
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  return testing_util::TestDir("poseinit_camfmt_test_", name + "_" + test, /*fresh=*/true)
      .string();
}

std::string Num(double v) {
  char b[40];
  std::snprintf(b, sizeof(b), "%.17g", v);
  return b;
}

// A camera as the truth knows it: OpenCV's K, distortion, rvec, tvec.
struct TruthCamera {
  std::string name;
  int width = 640, height = 480;
  cv::Matx33d k;
  std::vector<double> distortion;  // OpenCV order
  cv::Vec3d rvec, tvec;            // camera_from_world
  cv::Matx33d R() const {
    cv::Matx33d r;
    cv::Rodrigues(rvec, r);
    return r;
  }
};

// Four cameras on a ring 3 m from the origin, looking at it, each with its
// own intrinsics; distortion of `distortion_terms` coefficients (0: none).
std::vector<TruthCamera> Ring(int distortion_terms) {
  std::vector<TruthCamera> cameras;
  for (int i = 0; i < 4; ++i) {
    TruthCamera c;
    c.name = "cam" + std::to_string(i);
    const double fx = 800 + 13.25 * i, fy = 790 + 7.5 * i;
    c.k = cv::Matx33d(fx, 0, 321.3 - 2.1 * i, 0, fy, 239.7 + 1.3 * i, 0, 0, 1);
    const double all[8] = {-0.11 + 0.01 * i, 0.023, 0.0012, -0.0007, 0.004, 0.0, 0.0, 0.0};
    c.distortion.assign(all, all + distortion_terms);
    // Look at the origin from angle a: camera z toward the origin, y down.
    const double a = 0.5 * M_PI * i + 0.3;
    const cv::Vec3d centre(3 * std::cos(a), 3 * std::sin(a), 0.4 + 0.1 * i);
    const cv::Vec3d z = cv::normalize(-centre);
    const cv::Vec3d x = cv::normalize(z.cross(cv::Vec3d(0, 0, -1)));
    const cv::Vec3d y = z.cross(x);
    const cv::Matx33d r(x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]);
    cv::Rodrigues(r, c.rvec);
    cv::Matx33d rr;
    cv::Rodrigues(c.rvec, rr);
    c.tvec = -(rr * centre);
    cameras.push_back(c);
  }
  return cameras;
}

// 27 points about the origin, `scale` metres apart.
std::vector<cv::Point3d> Points(double scale = 1, double z = 0) {
  std::vector<cv::Point3d> points;
  for (int i = 0; i < 27; ++i) {
    points.emplace_back(scale * (0.4 * (i % 3 - 1) + 0.013 * i),
                        scale * (0.4 * (i / 3 % 3 - 1) - 0.007 * i),
                        z + scale * (0.5 * (i / 9 - 1) + 0.01 * i));
  }
  return points;
}

// Requires every imported camera to project the fixed points as
// cv::projectPoints does with the truth, within `tolerance` px, with the
// truth's image size (unless `size` is false).
void ExpectProjectsAsTruth(const CameraSet& set, const std::vector<TruthCamera>& truth,
                           double tolerance = 1e-6, bool size = true, double scale = 1,
                           double z = 0) {
  ASSERT_EQ(set.cameras.size(), truth.size());
  const std::vector<cv::Point3d> points = Points(scale, z);
  for (size_t c = 0; c < truth.size(); ++c) {
    const TruthCamera& t = truth[c];
    std::vector<cv::Point2d> pixels;
    cv::projectPoints(points, t.rvec, t.tvec, cv::Mat(t.k), t.distortion, pixels);
    const Camera& camera = set.cameras[c];
    if (size) {
      EXPECT_EQ(camera.width, t.width) << c;
      EXPECT_EQ(camera.height, t.height) << c;
    }
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2d p = camera.Project({points[i].x, points[i].y, points[i].z});
      EXPECT_NEAR(p.x(), pixels[i].x, tolerance) << "camera " << c << " point " << i;
      EXPECT_NEAR(p.y(), pixels[i].y, tolerance) << "camera " << c << " point " << i;
    }
  }
}

CameraReadOptions Format(CameraFormat format) {
  CameraReadOptions options;
  options.format = format;
  return options;
}

// ---------------------------------------------------------------------------
// The test's own writers, one per format.

cv::Matx34d Projection(const TruthCamera& c) {
  const cv::Matx33d r = c.R();
  cv::Matx34d rt;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) rt(i, j) = r(i, j);
    rt(i, 3) = c.tvec[i];
  }
  return c.k * rt;
}

std::string ProjectionList(const std::vector<TruthCamera>& cameras, double scale = 1) {
  std::string text = std::to_string(cameras.size()) + "\n";
  for (const TruthCamera& c : cameras) {
    const cv::Matx34d p = Projection(c) * scale;
    text += c.name;
    for (int i = 0; i < 12; ++i) text += " " + Num(p(i / 4, i % 4));
    text += "\n";
  }
  return text;
}

std::string Middlebury(const std::vector<TruthCamera>& cameras) {
  std::string text = std::to_string(cameras.size()) + "\n";
  for (const TruthCamera& c : cameras) {
    const cv::Matx33d r = c.R();
    text += c.name;
    for (int i = 0; i < 9; ++i) text += " " + Num(c.k(i / 3, i % 3));
    for (int i = 0; i < 9; ++i) text += " " + Num(r(i / 3, i % 3));
    for (int i = 0; i < 3; ++i) text += " " + Num(c.tvec[i]);
    text += "\n";
  }
  return text;
}

// qw qx qy qz of a rotation matrix (Shepperd's method).
cv::Vec4d Quaternion(const cv::Matx33d& m) {
  const double trace = m(0, 0) + m(1, 1) + m(2, 2);
  cv::Vec4d q;
  if (trace > 0) {
    const double s = 2 * std::sqrt(1 + trace);
    q = {0.25 * s, (m(2, 1) - m(1, 2)) / s, (m(0, 2) - m(2, 0)) / s, (m(1, 0) - m(0, 1)) / s};
  } else if (m(0, 0) > m(1, 1) && m(0, 0) > m(2, 2)) {
    const double s = 2 * std::sqrt(1 + m(0, 0) - m(1, 1) - m(2, 2));
    q = {(m(2, 1) - m(1, 2)) / s, 0.25 * s, (m(0, 1) + m(1, 0)) / s, (m(0, 2) + m(2, 0)) / s};
  } else if (m(1, 1) > m(2, 2)) {
    const double s = 2 * std::sqrt(1 + m(1, 1) - m(0, 0) - m(2, 2));
    q = {(m(0, 2) - m(2, 0)) / s, (m(0, 1) + m(1, 0)) / s, 0.25 * s, (m(1, 2) + m(2, 1)) / s};
  } else {
    const double s = 2 * std::sqrt(1 + m(2, 2) - m(0, 0) - m(1, 1));
    q = {(m(1, 0) - m(0, 1)) / s, (m(0, 2) + m(2, 0)) / s, (m(1, 2) + m(2, 1)) / s, 0.25 * s};
  }
  return q;
}

// COLMAP's model name and parameters for a truth camera (COLMAP's principal
// point is poseinit's + 0.5); the model is chosen from the distortion.
struct ColmapParams {
  std::string model;
  int model_id = 0;
  std::vector<double> params;
};
ColmapParams ColmapOf(const TruthCamera& c, const std::string& model) {
  const double fx = c.k(0, 0), fy = c.k(1, 1), cx = c.k(0, 2) + 0.5, cy = c.k(1, 2) + 0.5;
  const auto d = [&](size_t i) { return i < c.distortion.size() ? c.distortion[i] : 0.0; };
  if (model == "SIMPLE_PINHOLE") return {model, 0, {fx, cx, cy}};
  if (model == "PINHOLE") return {model, 1, {fx, fy, cx, cy}};
  if (model == "SIMPLE_RADIAL") return {model, 2, {fx, cx, cy, d(0)}};
  if (model == "RADIAL") return {model, 3, {fx, cx, cy, d(0), d(1)}};
  return {"OPENCV", 4, {fx, fy, cx, cy, d(0), d(1), d(2), d(3)}};
}

// cameras.txt + images.txt in `dir`; image ids in reverse order of the
// cameras (the reader sorts by id), 2D points on the second line of some.
void WriteColmapText(const std::string& dir, const std::vector<TruthCamera>& cameras,
                     const std::vector<std::string>& models) {
  std::string cams = "# Camera list with one line of data per camera:\n"
                     "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
                     "# Number of cameras: " + std::to_string(cameras.size()) + "\n";
  std::string images = "# Image list with two lines of data per image:\n"
                       "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
                       "#   POINTS2D[] as (X, Y, POINT3D_ID)\n";
  for (size_t i = 0; i < cameras.size(); ++i) {
    const TruthCamera& c = cameras[i];
    const ColmapParams p = ColmapOf(c, models[i]);
    cams += std::to_string(i + 1) + " " + p.model + " " + std::to_string(c.width) + " " +
            std::to_string(c.height);
    for (const double v : p.params) cams += " " + Num(v);
    cams += "\n";
  }
  for (size_t i = cameras.size(); i-- > 0;) {
    const TruthCamera& c = cameras[i];
    const cv::Vec4d q = Quaternion(c.R());
    images += std::to_string(10 + i);
    for (int k = 0; k < 4; ++k) images += " " + Num(q[k]);
    for (int k = 0; k < 3; ++k) images += " " + Num(c.tvec[k]);
    images += " " + std::to_string(i + 1) + " " + c.name + ".png\n";
    images += i % 2 == 0 ? "\n" : "12.5 40.25 -1 100.5 200.75 7\n";
  }
  WriteText(dir + "/cameras.txt", cams);
  WriteText(dir + "/images.txt", images);
}

template <typename T>
void Put(std::string* out, T value) {
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));  // the test host is little endian
  out->append(reinterpret_cast<const char*>(bytes), sizeof(T));
}

void WriteColmapBinary(const std::string& dir, const std::vector<TruthCamera>& cameras,
                       const std::vector<std::string>& models) {
  std::string cams, images;
  Put<uint64_t>(&cams, cameras.size());
  Put<uint64_t>(&images, cameras.size());
  for (size_t i = 0; i < cameras.size(); ++i) {
    const TruthCamera& c = cameras[i];
    const ColmapParams p = ColmapOf(c, models[i]);
    Put<int32_t>(&cams, static_cast<int32_t>(i + 1));
    Put<int32_t>(&cams, p.model_id);
    Put<uint64_t>(&cams, static_cast<uint64_t>(c.width));
    Put<uint64_t>(&cams, static_cast<uint64_t>(c.height));
    for (const double v : p.params) Put<double>(&cams, v);
  }
  for (size_t i = cameras.size(); i-- > 0;) {
    const TruthCamera& c = cameras[i];
    const cv::Vec4d q = Quaternion(c.R());
    Put<int32_t>(&images, static_cast<int32_t>(10 + i));
    for (int k = 0; k < 4; ++k) Put<double>(&images, q[k]);
    for (int k = 0; k < 3; ++k) Put<double>(&images, c.tvec[k]);
    Put<int32_t>(&images, static_cast<int32_t>(i + 1));
    images += c.name + ".png";
    images += '\0';
    Put<uint64_t>(&images, i % 2);  // some points
    for (size_t k = 0; k < i % 2; ++k) {
      Put<double>(&images, 1.5);
      Put<double>(&images, 2.5);
      Put<int64_t>(&images, -1);
    }
  }
  WriteText(dir + "/cameras.bin", cams);
  WriteText(dir + "/images.bin", images);
}

std::string TomlList(const std::vector<double>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : " ") + Num(v[i]);
  return s + " ]";
}

// anipose's layout: [cam_N] tables, then [metadata].
std::string Toml(const std::vector<TruthCamera>& cameras) {
  std::string text;
  for (size_t i = 0; i < cameras.size(); ++i) {
    const TruthCamera& c = cameras[i];
    text += "[cam_" + std::to_string(i) + "]\n";
    text += "name = \"" + c.name + "\"\n";
    text += "size = [ " + std::to_string(c.width) + ", " + std::to_string(c.height) + ",]\n";
    text += "matrix = [";
    for (int r = 0; r < 3; ++r) {
      text += TomlList({c.k(r, 0), c.k(r, 1), c.k(r, 2)}) + (r < 2 ? ", " : "");
    }
    text += "]\n";
    text += "distortions = " + TomlList(c.distortion) + "\n";
    text += "rotation = " + TomlList({c.rvec[0], c.rvec[1], c.rvec[2]}) + "\n";
    text += "translation = " + TomlList({c.tvec[0], c.tvec[1], c.tvec[2]}) + "\n";
    text += "fisheye = false\n\n";
  }
  text += "[metadata]\nadjusted = false\nerror = 0.0\n";
  return text;
}

// One camera of an OpenCV calibration file, as cv::FileStorage writes it
// (calibration.cpp's keys, with the pose as rvec/tvec or R/T).
void WriteOpenCvCamera(cv::FileStorage& fs, const TruthCamera& c, bool rvec) {
  fs << "image_width" << c.width << "image_height" << c.height;
  fs << "camera_matrix" << cv::Mat(c.k);
  if (!c.distortion.empty()) {
    fs << "distortion_coefficients" << cv::Mat(c.distortion).reshape(1, 1);
  }
  if (rvec) {
    fs << "rvec" << cv::Mat(c.rvec) << "tvec" << cv::Mat(c.tvec);
  } else {
    fs << "R" << cv::Mat(c.R()) << "T" << cv::Mat(c.tvec);
  }
}

// ---------------------------------------------------------------------------
// Each format against cv::projectPoints.

TEST(CameraFormats, ProjectionListMatchesProjectPoints) {
  const std::string dir = Folder("plist");
  const std::vector<TruthCamera> truth = Ring(0);
  // Scaled by -2.5: P is defined up to scale and sign.
  WriteText(dir + "/cameras.txt", ProjectionList(truth, -2.5));
  // No images beside it: the size comes from the options.
  CameraReadOptions options;
  options.image_size = std::make_pair(640, 480);
  ExpectProjectsAsTruth(ReadCameraSet(dir + "/cameras.txt", options), truth);
  // Or from the camera's image (cam0.png, found from the name "cam0").
  for (const TruthCamera& c : truth) {
    cv::imwrite(dir + "/" + c.name + ".png", cv::Mat(c.height, c.width, CV_8U, cv::Scalar(0)));
  }
  const CameraSet from_images = ReadCameraSet(dir + "/cameras.txt");
  ExpectProjectsAsTruth(from_images, truth);
  EXPECT_EQ(from_images.cameras[0].image, "cam0.png");
  EXPECT_EQ(from_images.cameras[0].name, "cam0");
}

TEST(CameraFormats, ProjectionListWithoutSize) {
  const std::string dir = Folder("plist_nosize");
  const std::vector<TruthCamera> truth = Ring(0);
  const std::string path = dir + "/list.txt";
  WriteText(path, ProjectionList(truth));
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(path); }, path,
                     {"camera #0 (cam0)", "line 2", "--image-size WxH"}));
  CameraReadOptions options;
  options.allow_unknown_size = true;
  const CameraSet set = ReadCameraSet(path, options);
  ASSERT_EQ(set.cameras.size(), 4u);
  EXPECT_EQ(set.cameras[2].width, 0);
  EXPECT_EQ(set.cameras[2].height, 0);
  ExpectProjectsAsTruth(set, truth, 1e-6, /*size=*/false);
}

TEST(CameraFormats, MiddleburyWithImageSizeOption) {
  const std::string dir = Folder("middlebury");
  const std::vector<TruthCamera> truth = Ring(0);
  WriteText(dir + "/ring_par.txt", Middlebury(truth));
  CameraReadOptions options;
  options.image_size = std::make_pair(640, 480);
  ExpectProjectsAsTruth(ReadCameraSet(dir + "/ring_par.txt", options), truth);
  // Named other than *_par.txt: told from a projection list by its 22 fields.
  WriteText(dir + "/ring.txt", Middlebury(truth));
  ExpectProjectsAsTruth(ReadCameraSet(dir + "/ring.txt", options), truth);
}

TEST(CameraFormats, ColmapTextEveryModel) {
  const std::vector<TruthCamera> truth_with = Ring(4);
  const std::vector<std::string> models = {"SIMPLE_PINHOLE", "PINHOLE", "SIMPLE_RADIAL",
                                           "RADIAL", "OPENCV"};
  // The truth of each model: the distortion it can hold, f shared where it has one.
  std::vector<TruthCamera> truth;
  for (size_t m = 0; m < models.size(); ++m) {
    TruthCamera c = truth_with[m % 4];
    c.name = "img" + std::to_string(m);
    if (models[m] == "SIMPLE_PINHOLE" || models[m] == "SIMPLE_RADIAL" || models[m] == "RADIAL") {
      c.k(1, 1) = c.k(0, 0);
    }
    if (models[m] == "SIMPLE_PINHOLE" || models[m] == "PINHOLE") c.distortion.clear();
    if (models[m] == "SIMPLE_RADIAL") c.distortion = {c.distortion[0], 0, 0, 0};
    if (models[m] == "RADIAL") c.distortion = {c.distortion[0], c.distortion[1], 0, 0};
    truth.push_back(c);
  }
  for (const bool binary : {false, true}) {
    SCOPED_TRACE(binary ? "binary" : "text");
    const std::string dir = Folder(binary ? "colmap_bin" : "colmap_txt");
    fs::create_directories(dir + "/sparse/0");
    fs::create_directories(dir + "/images");
    cv::imwrite(dir + "/images/img0.png", cv::Mat(4, 4, CV_8U, cv::Scalar(0)));
    if (binary) {
      WriteColmapBinary(dir + "/sparse/0", truth, models);
    } else {
      WriteColmapText(dir + "/sparse/0", truth, models);
    }
    // The project folder, the model folder, its cameras and images files.
    const std::string model_file = dir + "/sparse/0/cameras" + (binary ? ".bin" : ".txt");
    for (const std::string& path :
         {dir, dir + "/sparse/0", model_file,
          dir + "/sparse/0/images" + std::string(binary ? ".bin" : ".txt")}) {
      SCOPED_TRACE(path);
      const CameraSet set = ReadCameraSet(path);
      ExpectProjectsAsTruth(set, truth);
      ASSERT_EQ(set.cameras.size(), truth.size());
      EXPECT_EQ(set.cameras[3].name, "img3.png");  // sorted by image id
      // The image names are relative to the project's images folder.
      EXPECT_EQ(set.ImagePath(set.cameras[0]),
                (fs::path(dir) / "sparse/0" / "../../images/img0.png").string());
    }
    // COLMAP's principal point is 0.5 px right of and below poseinit's.
    const CameraSet set = ReadCameraSet(dir);
    EXPECT_DOUBLE_EQ(set.cameras[0].cx, truth[0].k(0, 2));
    EXPECT_DOUBLE_EQ(set.cameras[1].cy, truth[1].k(1, 2));
    EXPECT_EQ(FindCameraFile(dir), model_file);
  }
}

TEST(CameraFormats, ColmapPixelCentreShift) {
  // A point on the optical axis lands on COLMAP's (cx, cy) = (320.5, 240.5)
  // for a 641x481 image whose centre pixel is (320, 240): poseinit's.
  const std::string dir = Folder("colmap_shift");
  WriteText(dir + "/cameras.txt", "1 PINHOLE 641 481 500 500 320.5 240.5\n");
  WriteText(dir + "/images.txt", "1 1 0 0 0 0 0 0 1 a.png\n\n");
  const CameraSet set = ReadCameraSet(dir);
  const Eigen::Vector2d p = set.cameras[0].Project({0, 0, 2});
  EXPECT_DOUBLE_EQ(p.x(), 320.0);
  EXPECT_DOUBLE_EQ(p.y(), 240.0);
}

TEST(CameraFormats, ColmapLargeImagesTxtIsStreamed) {
  // A real model's images.txt holds every 2D point: larger than the 16 MB a
  // camera file may have; its points lines are skipped unread.
  const std::string dir = Folder("colmap_large");
  WriteText(dir + "/cameras.txt", "1 PINHOLE 641 481 500 500 320.5 240.5\n");
  std::string points;
  for (int i = 0; i < 700000; ++i) points += "123.25 456.5 " + std::to_string(i) + " ";
  std::string images;
  for (int i = 1; i <= 2; ++i) {
    images += std::to_string(i) + " 1 0 0 0 0 0 " + std::to_string(i) + " 1 im" +
              std::to_string(i) + ".png\n" + points + "\n";
  }
  ASSERT_GT(images.size(), 16u << 20);
  WriteText(dir + "/images.txt", images);
  const CameraSet set = ReadCameraSet(dir);
  ASSERT_EQ(set.cameras.size(), 2u);
  EXPECT_EQ(set.cameras[1].camera_from_world_translation.z(), 2.0);
  // An image line longer than 64 KB is refused, naming the line.
  WriteText(dir + "/images.txt", "1 1 0 0 0 0 0 1 1 " + std::string(70000, 'a') + "\n\n");
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(dir); }, dir + "/images.txt",
                     {"line 1", "longer than 64 KB"}));
}

TEST(CameraFormats, TomlMatchesProjectPoints) {
  const std::string dir = Folder("toml");
  const std::vector<TruthCamera> truth = Ring(5);
  WriteText(dir + "/calibration.toml", Toml(truth));
  const CameraSet set = ReadCameraSet(dir + "/calibration.toml");
  ExpectProjectsAsTruth(set, truth);
  EXPECT_EQ(set.cameras[1].name, "cam1");
  // Pose2Sim's four coefficients, sizes as reals, tables named freely and
  // out of alphabetical order: the file's order.
  std::vector<TruthCamera> four = Ring(4);
  std::string text = Toml(four);
  const std::pair<std::string, std::string> renames[] = {
      {"[cam_0]", "[zeta]"}, {"[cam_1]", "[alpha]"}, {"[cam_2]", "[mid]"}, {"[cam_3]", "[beta]"}};
  for (const auto& [from, to] : renames) text.replace(text.find(from), from.size(), to);
  text.replace(text.find("size = [ 640, 480,]"), 19, "size = [ 640.0, 480.0]");
  WriteText(dir + "/pose2sim.toml", text);
  ExpectProjectsAsTruth(ReadCameraSet(dir + "/pose2sim.toml"), four);
}

TEST(CameraFormats, OpenCvCalibrationLayouts) {
  const std::vector<TruthCamera> truth = Ring(5);
  const std::string dir = Folder("opencv");
  // One file per camera in a folder (rvec/tvec), the names from the files.
  fs::create_directories(dir + "/per_camera");
  for (const TruthCamera& c : truth) {
    cv::FileStorage fs(dir + "/per_camera/" + c.name + ".yml", cv::FileStorage::WRITE);
    fs << "calibration_time" << "Tue Dec 22 2026";
    WriteOpenCvCamera(fs, c, /*rvec=*/true);
  }
  const CameraSet folder = ReadCameraSet(dir + "/per_camera");
  ExpectProjectsAsTruth(folder, truth);
  EXPECT_EQ(folder.cameras[2].name, "cam2");
  ExpectProjectsAsTruth(ReadCameraSet(dir + "/per_camera/cam*.yml"), truth);
  // One file, a map per camera (R/T), YAML and XML.
  for (const std::string ext : {".yaml", ".xml"}) {
    const std::string path = dir + "/all" + ext;
    {
      cv::FileStorage fs(path, cv::FileStorage::WRITE);
      for (const TruthCamera& c : truth) {
        fs << c.name << "{";
        WriteOpenCvCamera(fs, c, /*rvec=*/false);
        fs << "}";
      }
    }
    const CameraSet set = ReadCameraSet(path);
    ExpectProjectsAsTruth(set, truth);
    EXPECT_EQ(set.cameras[3].name, "cam3");
  }
  // A 'cameras' sequence, written without the %YAML:1.0 line (by hand).
  std::string text = "cameras:\n";
  for (const TruthCamera& c : truth) {
    const cv::Matx33d r = c.R();
    text += "  - name: " + c.name + "\n    image_width: 640\n    image_height: 480\n";
    text += "    K: [";
    for (int i = 0; i < 9; ++i) text += (i ? ", " : "") + Num(c.k(i / 3, i % 3));
    text += "]\n    D: [";
    for (size_t i = 0; i < c.distortion.size(); ++i) text += (i ? ", " : "") + Num(c.distortion[i]);
    text += "]\n    R: [";
    for (int i = 0; i < 9; ++i) text += (i ? ", " : "") + Num(r(i / 3, i % 3));
    text += "]\n    T: [" + Num(c.tvec[0]) + ", " + Num(c.tvec[1]) + ", " + Num(c.tvec[2]) + "]\n";
  }
  WriteText(dir + "/seq.yaml", text);
  ExpectProjectsAsTruth(ReadCameraSet(dir + "/seq.yaml"), truth);
}

TEST(CameraFormats, OpenCvStereoCalibrateFile) {
  // stereoCalibrate's M1 D1 M2 D2 R T: camera 1 at the origin, camera 2 at
  // R, T (camera2_from_camera1).
  std::vector<TruthCamera> truth = Ring(5);
  truth.resize(2);
  truth[0].rvec = cv::Vec3d(0, 0, 0);
  truth[0].tvec = cv::Vec3d(0, 0, 0);
  truth[1].rvec = cv::Vec3d(0.01, 0.2, -0.02);
  truth[1].tvec = cv::Vec3d(-0.3, 0.01, 0.05);
  const std::string dir = Folder("stereo");
  const std::string path = dir + "/stereo.yml";
  {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    fs << "image_size" << std::vector<int>{640, 480};
    fs << "M1" << cv::Mat(truth[0].k) << "D1" << cv::Mat(truth[0].distortion).reshape(1, 1);
    fs << "M2" << cv::Mat(truth[1].k) << "D2" << cv::Mat(truth[1].distortion).reshape(1, 1);
    fs << "R" << cv::Mat(truth[1].R()) << "T" << cv::Mat(truth[1].tvec);
    fs << "E" << cv::Mat::eye(3, 3, CV_64F) << "F" << cv::Mat::eye(3, 3, CV_64F);
  }
  const CameraSet set = ReadCameraSet(path);
  ExpectProjectsAsTruth(set, truth, 1e-6, true, 1, 3.0);
  EXPECT_EQ(set.cameras[1].name, "stereo_2");
}

TEST(CameraFormats, PoseinitYamlDirectives) {
  const std::vector<TruthCamera> truth = Ring(5);
  std::string body = "schema_version: 1\ncameras:\n";
  for (const TruthCamera& c : truth) {
    const cv::Matx33d r = c.R();
    body += "  - name: " + c.name + "\n    width: 640\n    height: 480\n    K: [";
    for (int i = 0; i < 9; ++i) body += (i ? ", " : "") + Num(c.k(i / 3, i % 3));
    body += "]\n    distortion: [";
    for (size_t i = 0; i < c.distortion.size(); ++i) body += (i ? ", " : "") + Num(c.distortion[i]);
    body += "]\n    R: [";
    for (int i = 0; i < 9; ++i) body += (i ? ", " : "") + Num(r(i / 3, i % 3));
    body += "]\n    t: [" + Num(c.tvec[0]) + ", " + Num(c.tvec[1]) + ", " + Num(c.tvec[2]) + "]\n";
  }
  const std::string dir = Folder("yaml");
  int n = 0;
  for (const std::string head : {"", "%YAML:1.0\n---\n", "%YAML 1.2\n---\n", "%YAML 1.1\n---\n",
                                 "---\n", "# a comment\n"}) {
    const std::string path = dir + "/c" + std::to_string(n++) + ".yaml";
    WriteText(path, head + body);
    SCOPED_TRACE(head);
    ExpectProjectsAsTruth(ReadCameraSet(path), truth);
  }
  // Line numbers in messages are the file's own, with or without a directive.
  std::string bad = body;
  bad.replace(bad.find("height: 480"), 11, "height 480");
  WriteText(dir + "/bad_plain.yaml", bad);
  WriteText(dir + "/bad_directive.yaml", "%YAML 1.2\n---\n" + bad);
  std::string plain_error, directive_error;
  try {
    ReadCameraSet(dir + "/bad_plain.yaml");
  } catch (const std::invalid_argument& e) {
    plain_error = e.what();
  }
  try {
    ReadCameraSet(dir + "/bad_directive.yaml");
  } catch (const std::invalid_argument& e) {
    directive_error = e.what();
  }
  EXPECT_NE(plain_error.find("line 5: Missing"), std::string::npos) << plain_error;
  EXPECT_NE(directive_error.find("line 7: Missing"), std::string::npos) << directive_error;
  EXPECT_EQ(plain_error.find("persistence.cpp"), std::string::npos) << plain_error;
}

// ---------------------------------------------------------------------------
// WriteCameraSet: OpenCV and a standard YAML reader.

TEST(CameraFormats, WrittenYamlReadsInOpenCvAndPyYaml) {
  const std::string dir = Folder("write");
  const std::vector<TruthCamera> truth = Ring(5);
  WriteText(dir + "/in.toml", Toml(truth));
  CameraSet set = ReadCameraSet(dir + "/in.toml");
  set.cameras[0].name = "yes";   // a YAML 1.1 boolean unless quoted
  set.cameras[1].name = "007";   // an integer unless quoted
  set.cameras[2].image = "a \"quoted\" \\ name.png";
  set.up = Eigen::Vector3d(0, 0, 1e-20 + 1);
  const std::string path = dir + "/out.yaml";
  WriteCameraSet(path, set);
  // OpenCV's own FileStorage, straight from the file.
  cv::FileStorage fs(path, cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  EXPECT_EQ(static_cast<int>(fs["schema_version"]), 1);
  EXPECT_EQ(static_cast<std::string>(fs["cameras"][0]["name"]), "yes");
  EXPECT_EQ(static_cast<std::string>(fs["cameras"][2]["image"]), "a \"quoted\" \\ name.png");
  EXPECT_EQ(static_cast<double>(fs["cameras"][1]["K"][0]), set.cameras[1].fx);
  // poseinit reads back the same cameras, bit for bit.
  const CameraSet back = ReadCameraSet(path);
  ASSERT_EQ(back.cameras.size(), set.cameras.size());
  for (size_t i = 0; i < set.cameras.size(); ++i) {
    EXPECT_EQ(back.cameras[i].name, set.cameras[i].name);
    EXPECT_EQ(back.cameras[i].fx, set.cameras[i].fx);
    EXPECT_EQ(back.cameras[i].cy, set.cameras[i].cy);
    EXPECT_EQ(back.cameras[i].distortion, set.cameras[i].distortion);
    EXPECT_EQ(back.cameras[i].camera_from_world_rotation,
              set.cameras[i].camera_from_world_rotation);
    EXPECT_EQ(back.cameras[i].camera_from_world_translation,
              set.cameras[i].camera_from_world_translation);
  }
  // A standard YAML reader (PyYAML's safe_load), where installed.
  if (std::system("python3 -c 'import yaml' 2>/dev/null") != 0) {
    GTEST_SKIP() << "python3 with PyYAML is not installed";
  }
  const std::string out = dir + "/pyyaml.txt";
  const std::string command =
      "python3 -c 'import yaml,sys; d=yaml.safe_load(open(sys.argv[1])); "
      "c=d[\"cameras\"]; print(d[\"schema_version\"], repr(c[0][\"name\"]), "
      "repr(c[1][\"name\"]), repr(c[2][\"image\"]), repr(c[1][\"K\"][0]), "
      "repr(c[3][\"t\"][2]), repr(c[3][\"distortion\"][4]), len(c))' " + path + " > " + out;
  ASSERT_EQ(std::system(command.c_str()), 0);
  std::ifstream in(out);
  std::string line;
  std::getline(in, line);
  std::ostringstream expected;
  const auto py = [](double v) {
    char b[40];
    std::snprintf(b, sizeof(b), "%.17g", v);
    return std::stod(b);
  };
  std::istringstream words(line);
  int version = 0;
  std::string n0, n1;
  words >> version >> n0 >> n1;
  EXPECT_EQ(version, 1);
  EXPECT_EQ(n0, "'yes'");
  EXPECT_EQ(n1, "'007'");
  EXPECT_NE(line.find("'a \"quoted\" \\\\ name.png'"), std::string::npos) << line;
  std::string rest;
  std::getline(words, rest);
  std::istringstream numbers(rest.substr(rest.find(".png'") + 5));
  double fx = 0, tz = 0, k3 = 0;
  int count = 0;
  numbers >> fx >> tz >> k3 >> count;
  EXPECT_EQ(fx, py(set.cameras[1].fx));
  EXPECT_EQ(tz, py(set.cameras[3].camera_from_world_translation.z()));
  EXPECT_EQ(k3, py(set.cameras[3].distortion[4]));
  EXPECT_EQ(count, 4);
}

TEST(CameraFormats, OldOpenCvMatrixFilesStillRead) {
  const std::string dir = Folder("old");
  const std::vector<TruthCamera> truth = Ring(5);
  const std::string path = dir + "/old.yaml";
  {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    fs << "schema_version" << 1 << "cameras" << "[";
    for (const TruthCamera& c : truth) {
      fs << "{" << "name" << c.name << "width" << 640 << "height" << 480;
      fs << "K" << cv::Mat(c.k) << "distortion" << c.distortion;
      fs << "R" << cv::Mat(c.R()) << "t" << cv::Mat(c.tvec) << "}";
    }
    fs << "]";
  }
  ExpectProjectsAsTruth(ReadCameraSet(path), truth);
}

// ---------------------------------------------------------------------------
// Detection and forcing.

TEST(CameraFormats, ForcedFormatIsHonoured) {
  const std::string dir = Folder("force");
  const std::vector<TruthCamera> truth = Ring(0);
  // A projection list with an odd name: read as one whatever it is called.
  WriteText(dir + "/cams.dat", ProjectionList(truth));
  CameraReadOptions options = Format(CameraFormat::kProjectionList);
  options.image_size = std::make_pair(640, 480);
  ExpectProjectsAsTruth(ReadCameraSet(dir + "/cams.dat", options), truth);
  // Auto-detection by content also reads it (count line, 13 fields).
  options.format = CameraFormat::kAuto;
  ExpectProjectsAsTruth(ReadCameraSet(dir + "/cams.dat", options), truth);
  // A TOML file named .txt.
  WriteText(dir + "/calib.txt", Toml(Ring(5)));
  ExpectProjectsAsTruth(ReadCameraSet(dir + "/calib.txt"), Ring(5));
  // Forcing the wrong format fails with that format's message.
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(dir + "/calib.txt", Format(CameraFormat::kMiddlebury)); },
                     dir + "/calib.txt", {"number of cameras"}));
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(dir + "/cams.dat", Format(CameraFormat::kToml)); },
                     dir + "/cams.dat", {"line 1", "malformed TOML"}));
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(dir + "/cams.dat", Format(CameraFormat::kColmap)); },
                     dir + "/cams.dat", {"not a COLMAP model file"}));
  // Format names.
  CameraFormat format = CameraFormat::kAuto;
  for (const CameraFormat f :
       {CameraFormat::kPoseinit, CameraFormat::kMiddlebury, CameraFormat::kMatrixBlocks,
        CameraFormat::kProjectionList, CameraFormat::kColmap, CameraFormat::kOpenCv,
        CameraFormat::kToml}) {
    ASSERT_TRUE(ParseCameraFormat(ToString(f), &format));
    EXPECT_EQ(format, f);
  }
  EXPECT_FALSE(ParseCameraFormat("yml", &format));
}

TEST(CameraFormats, FindCameraFileFindsEachFormat) {
  const std::string root = Folder("find");
  const std::vector<TruthCamera> truth = Ring(5);
  const auto folder = [&](const std::string& name) {
    fs::create_directories(root + "/" + name);
    return root + "/" + name;
  };
  WriteText(folder("toml") + "/calibration.toml", Toml(truth));
  EXPECT_EQ(FindCameraFile(root + "/toml"), root + "/toml/calibration.toml");
  WriteText(folder("list") + "/readme.txt", "some notes\n");
  WriteText(root + "/list/cameras_p.txt", ProjectionList(truth));
  EXPECT_EQ(FindCameraFile(root + "/list"), root + "/list/cameras_p.txt");
  WriteColmapText(folder("colmap"), truth, {"OPENCV", "OPENCV", "OPENCV", "OPENCV"});
  EXPECT_EQ(FindCameraFile(root + "/colmap"), root + "/colmap/cameras.txt");
  // Several of one kind: all named.
  WriteText(folder("two") + "/a.toml", Toml(truth));
  WriteText(root + "/two/b.toml", Toml(truth));
  EXPECT_TRUE(ThrowsNaming([&] { FindCameraFile(root + "/two"); }, root + "/two",
                     {"a.toml", "b.toml", "several"}));
  // One OpenCV calibration file per camera: the folder itself.
  for (const TruthCamera& c : truth) {
    cv::FileStorage fs(folder("opencv") + "/" + c.name + ".yml", cv::FileStorage::WRITE);
    WriteOpenCvCamera(fs, c, /*rvec=*/true);
  }
  EXPECT_EQ(FindCameraFile(root + "/opencv"), root + "/opencv");
  ExpectProjectsAsTruth(ReadCameraSet(FindCameraFile(root + "/opencv")), truth);
  folder("none");
  EXPECT_TRUE(ThrowsNaming([&] { FindCameraFile(root + "/none"); }, root + "/none",
                     {"no camera file", "COLMAP", "--camera-format", "poseinit cameras convert"}));
}

// ---------------------------------------------------------------------------
// Malformed files: one line naming the file, the camera and the problem.

struct Bad {
  std::string name;
  std::string text;
  std::vector<std::string> parts;
};

void ExpectAllFail(const std::string& dir, const std::vector<Bad>& cases,
                   const CameraReadOptions& options = CameraReadOptions()) {
  for (const Bad& c : cases) {
    const std::string path = dir + "/" + c.name;
    WriteText(path, c.text);
    EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(path, options); }, path, c.parts)) << c.name;
  }
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(CameraFormats, MalformedProjectionLists) {
  const std::string dir = Folder("bad_plist");
  const std::vector<TruthCamera> truth = Ring(0);
  const std::string good = ProjectionList(truth);
  const std::string line2 = good.substr(good.find('\n') + 1);
  CameraReadOptions options;
  options.image_size = std::make_pair(640, 480);
  std::string nan = good;
  nan.replace(nan.find(' ', nan.find("cam1")) + 1, 1, "nan");
  ExpectAllFail(dir,
                {{"count.txt", "5\n" + line2, {"declares 5 cameras but has 4"}},
                 {"huge.txt", "99999999999\n" + line2, {"number of cameras"}},
                 {"many.txt", "20000\n" + line2, {"number of cameras", "10000"}},
                 {"fields.txt", Replace(good, "cam2 ", "cam2 1 "),
                  {"camera #2 (cam2), line 4", "14 fields, expected 13"}},
                 {"word.txt", Replace(good, "cam3 ", "cam3 x"),
                  {"camera #3 (cam3), line 5", "p11", "not a finite number"}},
                 {"nan.txt", nan, {"camera #1 (cam1), line 3", "not a finite number"}},
                 {"singular.txt", "1\ncam0 1 0 0 0 1 0 0 0 0 0 0 1\n",
                  {"camera #0 (cam0), line 2", "singular"}}},
                options);
}

TEST(CameraFormats, MalformedColmap) {
  const std::string root = Folder("bad_colmap");
  const std::vector<TruthCamera> truth = Ring(4);
  const std::vector<std::string> models(4, "OPENCV");
  int n = 0;
  // Text: each case a model folder with one file changed.
  const auto text_case = [&](const std::string& file, const std::string& from,
                             const std::string& to, const std::vector<std::string>& parts) {
    const std::string dir = root + "/t" + std::to_string(n++);
    fs::create_directories(dir);
    WriteColmapText(dir, truth, models);
    std::ifstream in(dir + "/" + file);
    std::stringstream text;
    text << in.rdbuf();
    WriteText(dir + "/" + file, Replace(text.str(), from, to));
    EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(dir); }, dir + "/" + file, parts)) << from << " " << to;
  };
  text_case("cameras.txt", "2 OPENCV", "2 FISHEYE_X", {"camera id 2", "line 5", "unknown camera model 'FISHEYE_X'"});
  text_case("cameras.txt", "3 OPENCV", "3 OPENCV_FISHEYE",
            {"camera #2 (cam2.png)", "camera id 3", "OPENCV_FISHEYE", "not one poseinit reads"});
  text_case("cameras.txt", "1 OPENCV 640 480 ", "1 OPENCV 640 480 7 ", {"camera id 1", "8 parameters, found 9"});
  text_case("cameras.txt", "4 OPENCV 640 480 839.75 ", "4 OPENCV 640 480 nan ",
            {"camera id 4", "parameter 1 'nan' is not a finite number"});
  text_case("images.txt", " 4 cam3.png", " 9 cam3.png", {"camera #3 (cam3.png)", "camera id 9 is not in"});
  text_case("images.txt", "cam2.png", "cam2.png extra", {"line", "found 11 fields"});
  text_case("images.txt", "12 ", "12 2 ", {"found 11 fields"});
  // Binary: truncated, lying counts, unknown model id.
  const auto bin_case = [&](const std::string& file, const std::function<void(std::string*)>& edit,
                            const std::vector<std::string>& parts) {
    const std::string dir = root + "/b" + std::to_string(n++);
    fs::create_directories(dir);
    WriteColmapBinary(dir, truth, models);
    std::ifstream in(dir + "/" + file, std::ios::binary);
    std::stringstream bytes;
    bytes << in.rdbuf();
    std::string data = bytes.str();
    edit(&data);
    WriteText(dir + "/" + file, data);
    EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(dir); }, dir + "/" + file, parts)) << file;
  };
  bin_case("cameras.bin", [](std::string* d) { d->resize(d->size() - 5); },
           {"camera id 4", "truncated"});
  bin_case("images.bin", [](std::string* d) { d->resize(d->size() - 30); }, {"truncated"});
  bin_case("cameras.bin", [](std::string* d) { const uint64_t huge = 1ull << 40; std::memcpy(d->data(), &huge, 8); },
           {"1099511627776 cameras", "10000"});
  bin_case("images.bin", [](std::string* d) { const uint64_t lie = 5000; std::memcpy(d->data(), &lie, 8); },
           {"5000 images declared", "remaining bytes"});
  bin_case("cameras.bin", [](std::string* d) { const int32_t model = 99; std::memcpy(d->data() + 12, &model, 4); },
           {"camera id 1", "unknown camera model id 99"});
  bin_case("images.bin", [](std::string* d) {
             // The first image's point count (image id 13, cam3.png, one point).
             const size_t at = d->find("cam3.png") + 9;
             const uint64_t lie = 1ull << 60;
             std::memcpy(d->data() + at, &lie, 8);
           },
           {"image id 13 (cam3.png)", "2D points declared"});
  // A name with a newline (and a camera id that is not there): still one line.
  bin_case("images.bin", [](std::string* d) {
             const size_t at = d->find("cam3.png");
             (*d)[at + 1] = '\n';
             const int32_t camera = 77;
             std::memcpy(d->data() + at - 4, &camera, 4);
           },
           {"camera #3 (c?m3.png), image id 13 (c?m3.png)", "camera id 77 is not in"});
}

TEST(CameraFormats, MalformedToml) {
  const std::string dir = Folder("bad_toml");
  const std::string good = Toml(Ring(5));
  ExpectAllFail(
      dir,
      {{"syntax.toml", Replace(good, "fisheye = false\n\n[cam_2]", "fisheye = false\n\n[cam_2"),
        {"line", "malformed TOML"}},
       {"no_rotation.toml", Replace(good, "rotation = ", "rotations = "),
        {"camera #0 (cam0) [cam_0]", "rotation: missing"}},
       {"count.toml", Replace(good, "translation = [ ", "translation = [ 1, "),
        {"camera #0 (cam0) [cam_0], line 7", "translation: 4 numbers, expected 3"}},
       {"word.toml", Replace(good, "distortions = [ ", "distortions = [ \"x\", "),
        {"camera #0 (cam0) [cam_0], line 5", "distortions[0]: not a number"}},
       {"nan.toml", Replace(good, "rotation = [ ", "rotation = [ nan, "),
        {"camera #0 (cam0) [cam_0]", "rotation: 4 numbers"}},
       {"nan2.toml", Replace(good, "rotation = [ ", "rotation = [ nan, 0, 0] #"),
        {"camera #0 (cam0) [cam_0]", "rotation[0]: not finite"}},
       {"fisheye.toml", Replace(good, "fisheye = false", "fisheye = true"),
        {"camera #0 (cam0) [cam_0]", "fisheye"}},
       {"matrix.toml", Replace(good, "matrix = [[", "matrix = [[ 1, "),
        {"camera #0 (cam0) [cam_0], line 4", "matrix: row 1 is not 3 numbers"}},
       {"none.toml", "[metadata]\nadjusted = false\n", {"no camera"}}});
}

TEST(CameraFormats, YamlAsStandardWritersIndentIt) {
  // PyYAML's yaml.safe_dump (and other writers) put a sequence's "- " items
  // at their key's column, and wrap long flow lists; OpenCV alone refuses
  // the first ("Incorrect indentation"). Written here by hand as PyYAML
  // writes it, block lists and a wrapped flow list, keys sorted.
  const std::string dir = Folder("pyyaml");
  const std::string text =
      "cameras:\n"
      "- K:\n"
      "  - 500.0\n  - 0.0\n  - 320.0\n  - 0.0\n  - 510.0\n  - 240.0\n  - 0.0\n  - 0.0\n"
      "  - 1.0\n"
      "  R: [1.0, 0.0, 0.0, 0.0, -0.9950371902099892, 0.09950371902099889, 0.0,\n"
      "    -0.09950371902099889, -0.9950371902099892]\n"
      "  distortion: []\n"
      "  height: 480\n"
      "  image: cam00.png\n"
      "  name: cam00\n"
      "  t:\n"
      "  - 0.0\n  - 0.9\n  - 3.1\n"
      "  width: 640\n"
      "- K: [400.0, 0.0, 320.0, 0.0, 400.0, 240.0, 0.0, 0.0, 1.0]\n"
      "  R: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]\n"
      "  height: 480\n"
      "  name: cam01\n"
      "  t: [0.0, 0.0, 3.0]\n"
      "  width: 640\n"
      "schema_version: 1\n"
      "up:\n"
      "- 0.0\n- 1.0\n- 0.0\n";
  WriteText(dir + "/cameras.yaml", text);
  const CameraSet set = ReadCameraSet(dir + "/cameras.yaml");
  ASSERT_EQ(set.cameras.size(), 2u);
  EXPECT_EQ(set.cameras[0].name, "cam00");
  EXPECT_EQ(set.cameras[0].image, "cam00.png");
  EXPECT_DOUBLE_EQ(set.cameras[0].fy, 510.0);
  EXPECT_DOUBLE_EQ(set.cameras[0].camera_from_world_rotation(2, 1), -0.09950371902099889);
  EXPECT_DOUBLE_EQ(set.cameras[0].camera_from_world_translation.z(), 3.1);
  EXPECT_DOUBLE_EQ(set.cameras[1].fx, 400.0);
  ASSERT_TRUE(set.up.has_value());
  EXPECT_DOUBLE_EQ(set.up->y(), 1.0);
  // A problem further down is still named at the file's own line.
  std::string bad = text;
  bad.replace(bad.find("  height: 480\n  name: cam01"), 14, "  height: abc\n");
  WriteText(dir + "/bad.yaml", bad);
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(dir + "/bad.yaml"); }, dir + "/bad.yaml",
                     {"camera #1 (cam01)", "height"}));
}

TEST(CameraFormats, MalformedOpenCv) {
  const std::string dir = Folder("bad_opencv");
  const TruthCamera c = Ring(5)[1];
  const auto file = [&](const std::string& name, const std::function<void(cv::FileStorage&)>& f) {
    cv::FileStorage fs(dir + "/" + name, cv::FileStorage::WRITE);
    f(fs);
  };
  // calibration.cpp's output: the board's extrinsics, no camera pose.
  file("board.yml", [&](cv::FileStorage& fs) {
    fs << "image_width" << 640 << "image_height" << 480 << "camera_matrix" << cv::Mat(c.k)
       << "distortion_coefficients" << cv::Mat(c.distortion)
       << "extrinsic_parameters" << cv::Mat::zeros(3, 6, CV_64F);
  });
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(dir + "/board.yml"); }, dir + "/board.yml",
                     {"camera #0 (board)", "no rvec/tvec or R/T", "the camera's pose is needed",
                      "board"}));
  file("no_tvec.yml", [&](cv::FileStorage& fs) {
    fs << "image_width" << 640 << "image_height" << 480 << "camera_matrix" << cv::Mat(c.k)
       << "rvec" << cv::Mat(c.rvec);
  });
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(dir + "/no_tvec.yml"); }, dir + "/no_tvec.yml",
                     {"camera #0 (no_tvec)", "tvec: missing"}));
  file("shape.yml", [&](cv::FileStorage& fs) {
    fs << "cam_a" << "{" << "image_width" << 640 << "image_height" << 480 << "camera_matrix"
       << cv::Mat::eye(2, 3, CV_64F) << "rvec" << cv::Mat(c.rvec) << "tvec" << cv::Mat(c.tvec)
       << "}";
  });
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(dir + "/shape.yml"); }, dir + "/shape.yml",
                     {"camera #0 (cam_a)", "camera_matrix", "expected 3x3"}));
  file("prism.yml", [&](cv::FileStorage& fs) {
    std::vector<double> d(12, 0.0);
    d[9] = 0.01;
    fs << "image_width" << 640 << "image_height" << 480 << "camera_matrix" << cv::Mat(c.k)
       << "distortion_coefficients" << d << "rvec" << cv::Mat(c.rvec) << "tvec" << cv::Mat(c.tvec);
  });
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(dir + "/prism.yml"); }, dir + "/prism.yml",
                     {"camera #0 (prism)", "coefficient 10", "not 0"}));
  WriteText(dir + "/nosize.yaml",
            "camera_matrix: [800, 0, 320, 0, 800, 240, 0, 0, 1]\nrvec: [0, 0, 0]\ntvec: [0, 0, 1]\n");
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(dir + "/nosize.yaml"); }, dir + "/nosize.yaml",
                     {"camera #0 (nosize)", "--image-size"}));
  CameraReadOptions sized;
  sized.image_size = std::make_pair(640, 480);
  EXPECT_EQ(ReadCameraSet(dir + "/nosize.yaml", sized).cameras[0].width, 640);
  WriteText(dir + "/nan.yaml",
            "camera_matrix: [800, 0, .nan, 0, 800, 240, 0, 0, 1]\nrvec: [0, 0, 0]\n"
            "tvec: [0, 0, 1]\nimage_width: 640\nimage_height: 480\n");
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(dir + "/nan.yaml"); }, dir + "/nan.yaml",
                     {"camera #0 (nan)", "camera_matrix[2]: not finite"}));
  fs::create_directories(dir + "/empty");
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(dir + "/empty", Format(CameraFormat::kOpenCv)); },
                     dir + "/empty", {"no OpenCV calibration files"}));
  // An empty key in an indented map: OpenCV 4.6's parser throws
  // std::length_error, not cv::Exception (found by the camera_opencv fuzz
  // target); the file is still named, in one line.
  WriteText(dir + "/empty_key.yml", "cam00:\n   a: 1\n   : 2\n");
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(dir + "/empty_key.yml"); }, dir + "/empty_key.yml",
                     {"malformed camera file", "OpenCV's parser failed"}));
}

// ---------------------------------------------------------------------------
// testdata/cameras: one camera set in every format.

TEST(CameraFormats, TestdataFilesAreTheSameCameras) {
  const fs::path dir = fs::path(__FILE__).parent_path() / ".." / ".." / "testdata" / "cameras";
  if (!fs::exists(dir / "poseinit.yaml")) GTEST_SKIP() << dir << " is absent";
  const CameraSet reference = ReadCameraSet((dir / "poseinit.yaml").string());
  ASSERT_EQ(reference.cameras.size(), 3u);
  CameraReadOptions sized;
  sized.image_size = std::make_pair(640, 480);
  for (const char* name :
       {"poseinit_no_directive.yaml", "middlebury_par.txt", "projections.txt", "colmap_text",
        "colmap_binary", "anipose.toml", "opencv_calibration.yml"}) {
    SCOPED_TRACE(name);
    const CameraSet set = ReadCameraSet((dir / name).string(), sized);
    ASSERT_EQ(set.cameras.size(), reference.cameras.size());
    for (size_t i = 0; i < set.cameras.size(); ++i) {
      const Camera& a = set.cameras[i];
      const Camera& b = reference.cameras[i];
      EXPECT_EQ(fs::path(a.name).stem().string(), b.name);
      EXPECT_EQ(a.width, b.width);
      EXPECT_EQ(a.height, b.height);
      EXPECT_NEAR(a.fx, b.fx, 1e-9);
      EXPECT_NEAR(a.fy, b.fy, 1e-9);
      EXPECT_NEAR(a.cx, b.cx, 1e-9);
      EXPECT_NEAR(a.cy, b.cy, 1e-9);
      EXPECT_TRUE(a.distortion.empty());
      EXPECT_LT((a.camera_from_world_rotation - b.camera_from_world_rotation).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((a.camera_from_world_translation - b.camera_from_world_translation).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

// ---------------------------------------------------------------------------
// A real file: the Middlebury dino through every format.

TEST(CameraFormats, MiddleburyDinoThroughEveryFormat) {
  if (!fs::exists(kDinoPar)) {
    GTEST_SKIP() << "the shared data folder (" << POSEINIT_SHARED_DATA << ") is absent";
  }
  const CameraSet dino = ReadCameraSet(kDinoPar);
  ASSERT_EQ(dino.cameras.size(), 16u);
  std::vector<TruthCamera> truth;
  for (const Camera& camera : dino.cameras) {
    TruthCamera t;
    t.name = fs::path(camera.name).stem().string();
    t.width = camera.width;
    t.height = camera.height;
    t.k = cv::Matx33d(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
    cv::Matx33d r;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) r(i, j) = camera.camera_from_world_rotation(i, j);
      t.tvec[i] = camera.camera_from_world_translation(i);
    }
    cv::Rodrigues(r, t.rvec);
    truth.push_back(t);
  }
  const std::string dir = Folder("dino");
  CameraReadOptions sized;
  sized.image_size = std::make_pair(truth[0].width, truth[0].height);
  WriteText(dir + "/dino.txt", ProjectionList(truth));
  fs::create_directories(dir + "/colmap");
  WriteColmapText(dir + "/colmap", truth, std::vector<std::string>(16, "PINHOLE"));
  fs::create_directories(dir + "/colmap_bin");
  WriteColmapBinary(dir + "/colmap_bin", truth, std::vector<std::string>(16, "PINHOLE"));
  WriteText(dir + "/dino.toml", Toml(truth));
  {
    cv::FileStorage fs(dir + "/dino_opencv.yml", cv::FileStorage::WRITE);
    for (const TruthCamera& t : truth) {
      fs << t.name << "{";
      WriteOpenCvCamera(fs, t, true);
      fs << "}";
    }
  }
  for (const std::string& path : {dir + "/dino.txt", dir + "/colmap", dir + "/colmap_bin",
                                  dir + "/dino.toml", dir + "/dino_opencv.yml"}) {
    SCOPED_TRACE(path);
    const CameraSet set = ReadCameraSet(path, sized);
    ASSERT_EQ(set.cameras.size(), dino.cameras.size());
    for (size_t i = 0; i < set.cameras.size(); ++i) {
      const Camera& a = set.cameras[i];
      const Camera& b = dino.cameras[i];
      EXPECT_EQ(a.width, b.width);
      EXPECT_EQ(a.height, b.height);
      EXPECT_NEAR(a.fx, b.fx, 1e-9 * b.fx);
      EXPECT_NEAR(a.fy, b.fy, 1e-9 * b.fy);
      EXPECT_NEAR(a.cx, b.cx, 1e-9 * b.fx);
      EXPECT_NEAR(a.cy, b.cy, 1e-9 * b.fx);
      EXPECT_LT((a.camera_from_world_rotation - b.camera_from_world_rotation).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((a.camera_from_world_translation - b.camera_from_world_translation).cwiseAbs().maxCoeff(), 1e-12);
    }
    // The dino is about 0.1 m across.
    ExpectProjectsAsTruth(set, truth, 1e-6, true, 0.1);
  }
}

}  // namespace
}  // namespace poseinit

// Copyright poseinit authors. Cameras: projection, the camera-set formats
// and their errors.
#include "poseinit/visualhull/camera.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "poseinit/visualhull/camera_io.h"
#include "test_util.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;
using testing_util::ThrowsNaming;
using testing_util::WriteText;

const std::string kDinoDir = std::string(POSEINIT_SHARED_DATA) + "/middlebury_dino_sparse_ring";

// A fresh, empty folder under the test temp dir, unique to this process and
// test: ctest runs the tests of one fixture in parallel processes.
std::string TempFolder(const std::string& name) {
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  return testing_util::TestDir("poseinit_camera_test_", name + "_" + test, /*fresh=*/true)
      .string();
}

// A random camera looking at the origin from 2..6 units away.
Camera RandomCamera(std::mt19937& rng, std::vector<double> distortion = {}) {
  std::uniform_real_distribution<double> unit(-1, 1);
  Camera camera;
  camera.name = "random";
  camera.width = 800;
  camera.height = 600;
  camera.fx = 700 + 100 * unit(rng);
  camera.fy = camera.fx * (1 + 0.05 * unit(rng));
  camera.cx = 399.5 + 20 * unit(rng);
  camera.cy = 299.5 + 20 * unit(rng);
  camera.distortion = std::move(distortion);
  const Eigen::Quaterniond q =
      Eigen::Quaterniond(unit(rng), unit(rng), unit(rng), unit(rng)).normalized();
  camera.camera_from_world_rotation = q.toRotationMatrix();
  // The origin on the optical axis, slightly off-centre.
  camera.camera_from_world_translation =
      Eigen::Vector3d(0.2 * unit(rng), 0.2 * unit(rng), 4 + 2 * unit(rng));
  return camera;
}

// A world point that projects into the image of `camera` (ignoring
// distortion) at a depth of 1..8.
Eigen::Vector3d PointInView(const Camera& camera, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, camera.width - 1), v(0, camera.height - 1),
      depth(1, 8);
  const double z = depth(rng);
  const Eigen::Vector3d x((u(rng) - camera.cx) / camera.fx * z,
                          (v(rng) - camera.cy) / camera.fy * z, z);
  return camera.camera_from_world_rotation.transpose() *
         (x - camera.camera_from_world_translation);
}

const std::vector<std::vector<double>>& DistortionModels() {
  static const std::vector<std::vector<double>> models = {
      {},
      {-0.25, 0.08, 0.001, -0.0005},
      {-0.28, 0.09, -0.0008, 0.0012, -0.015},
      {0.12, -0.05, 0.0005, 0.0003, 0.01, 0.2, -0.04, 0.02},
      {0.1},  // trailing coefficients missing: zero
  };
  return models;
}

TEST(CameraTest, ProjectThenBackProjectAtDepthReturnsThePoint) {
  std::mt19937 rng(1);
  for (const std::vector<double>& model : DistortionModels()) {
    for (int c = 0; c < 20; ++c) {
      const Camera camera = RandomCamera(rng, model);
      ASSERT_TRUE(camera.Check());
      for (int i = 0; i < 50; ++i) {
        const Eigen::Vector3d world = PointInView(camera, rng);
        const double depth = camera.ToCamera(world).z();
        const Eigen::Vector2d pixel = camera.Project(world);
        ASSERT_TRUE(pixel.allFinite());
        const Eigen::Vector3d back = camera.BackProject(pixel, depth);
        EXPECT_LT((back - world).norm(), 1e-9 * depth)
            << "distortion coefficients: " << model.size();
        EXPECT_LT((camera.Project(back) - pixel).norm(), 1e-8);
      }
    }
  }
}

TEST(CameraTest, ProjectAgreesWithOpenCv) {
  std::mt19937 rng(2);
  for (const std::vector<double>& model : DistortionModels()) {
    const Camera camera = RandomCamera(rng, model);
    std::vector<cv::Point3d> points;
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector3d p = PointInView(camera, rng);
      points.emplace_back(p.x(), p.y(), p.z());
    }
    cv::Mat k(3, 3, CV_64F), r(3, 3, CV_64F), t(3, 1, CV_64F), rvec;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        k.at<double>(i, j) = camera.K()(i, j);
        r.at<double>(i, j) = camera.camera_from_world_rotation(i, j);
      }
      t.at<double>(i) = camera.camera_from_world_translation(i);
    }
    cv::Rodrigues(r, rvec);
    // OpenCV takes 4, 5 or 8 coefficients; pad as the camera does.
    std::vector<double> dist = model;
    if (!dist.empty() && dist.size() < 4) dist.resize(4, 0.0);
    std::vector<cv::Point2d> expected;
    cv::projectPoints(points, rvec, t, k, dist, expected);
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2d pixel =
          camera.Project(Eigen::Vector3d(points[i].x, points[i].y, points[i].z));
      EXPECT_NEAR(pixel.x(), expected[i].x, 1e-6);
      EXPECT_NEAR(pixel.y(), expected[i].y, 1e-6);
    }
  }
}

TEST(CameraTest, ConventionsOfTheFrame) {
  Camera camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = camera.fy = 500;
  camera.cx = 319.5;
  camera.cy = 239.5;
  camera.camera_from_world_translation = Eigen::Vector3d(0, 0, 5);
  // The world origin is on the axis: the centre of the image.
  EXPECT_TRUE(camera.Project(Eigen::Vector3d::Zero()).isApprox(Eigen::Vector2d(319.5, 239.5)));
  // +X right, +Y down.
  EXPECT_GT(camera.Project(Eigen::Vector3d(0.1, 0, 0)).x(), 319.5);
  EXPECT_GT(camera.Project(Eigen::Vector3d(0, 0.1, 0)).y(), 239.5);
  EXPECT_TRUE(camera.Center().isApprox(Eigen::Vector3d(0, 0, -5)));
  // Behind the camera: NaN.
  EXPECT_TRUE(camera.Project(Eigen::Vector3d(0, 0, -6)).array().isNaN().all());
  EXPECT_TRUE(camera.Project(Eigen::Vector3d(0, 0, -5)).array().isNaN().all());
  // P X agrees with Project.
  const Eigen::Vector4d x(0.3, -0.2, 1.0, 1.0);
  const Eigen::Vector3d px = camera.ProjectionMatrix() * x;
  EXPECT_TRUE((px.head<2>() / px.z()).isApprox(camera.Project(x.head<3>())));
}

TEST(CameraTest, CheckNamesTheProblem) {
  std::mt19937 rng(3);
  const Camera good = RandomCamera(rng, {0.1, 0.01, 0, 0});
  std::string why;
  EXPECT_TRUE(good.Check(&why)) << why;
  const auto rejected = [](Camera camera, const std::string& part) {
    std::string reason;
    const bool ok = camera.Check(&reason);
    EXPECT_FALSE(ok) << part;
    EXPECT_NE(reason.find(part), std::string::npos) << reason;
  };
  Camera c = good;
  c.width = 0;
  rejected(c, "image size");
  c = good;
  c.fy = -1;
  rejected(c, "focal");
  c = good;
  c.cx = std::nan("");
  rejected(c, "principal point");
  c = good;
  c.distortion.assign(9, 0.0);
  rejected(c, "distortion");
  c = good;
  c.camera_from_world_rotation *= 1.01;
  rejected(c, "not a rotation");
  c = good;
  c.camera_from_world_rotation.row(0) *= -1;  // a reflection
  rejected(c, "not a rotation");
  c = good;
  c.camera_from_world_translation.x() = INFINITY;
  rejected(c, "not finite");
}

TEST(CameraTest, ImagePathResolvesAgainstTheFolder) {
  CameraSet set;
  Camera camera;
  camera.image = "cam00.png";
  EXPECT_EQ(set.ImagePath(camera), "cam00.png");
  set.base_dir = "views";
  EXPECT_EQ(fs::path(set.ImagePath(camera)), fs::path("views") / "cam00.png");
  camera.image = "/abs/cam00.png";
  EXPECT_EQ(set.ImagePath(camera), "/abs/cam00.png");
  camera.image.clear();
  EXPECT_EQ(set.ImagePath(camera), "");
}

TEST(CameraIoTest, ProjectionMatrixRoundTrip) {
  std::mt19937 rng(4);
  for (int c = 0; c < 200; ++c) {
    const Camera camera = RandomCamera(rng);
    const Eigen::Matrix<double, 3, 4> p = camera.ProjectionMatrix();
    for (const double scale : {1.0, -1.0, 2.5e-3, -7.0e4}) {
      const Camera back = CameraFromProjectionMatrix(scale * p, camera.width, camera.height);
      EXPECT_TRUE(back.Check());
      EXPECT_EQ(back.width, camera.width);
      EXPECT_EQ(back.height, camera.height);
      EXPECT_NEAR(back.fx, camera.fx, 1e-9 * camera.fx);
      EXPECT_NEAR(back.fy, camera.fy, 1e-9 * camera.fy);
      EXPECT_NEAR(back.cx, camera.cx, 1e-9 * camera.fx);
      EXPECT_NEAR(back.cy, camera.cy, 1e-9 * camera.fx);
      EXPECT_LT((back.camera_from_world_rotation - camera.camera_from_world_rotation)
                    .cwiseAbs()
                    .maxCoeff(),
                1e-12);
      EXPECT_LT((back.camera_from_world_translation - camera.camera_from_world_translation)
                    .norm(),
                1e-10);
      EXPECT_LT((back.ProjectionMatrix() - p).cwiseAbs().maxCoeff(),
                1e-10 * p.cwiseAbs().maxCoeff());
    }
  }
}

TEST(CameraIoTest, ProjectionMatrixErrors) {
  std::mt19937 rng(5);
  const Camera camera = RandomCamera(rng);
  Eigen::Matrix<double, 3, 4> p = camera.ProjectionMatrix();
  // A real skew cannot be kept.
  Eigen::Matrix<double, 3, 4> skewed;
  Eigen::Matrix3d k = camera.K();
  k(0, 1) = 50;
  skewed.leftCols<3>() = k * camera.camera_from_world_rotation;
  skewed.col(3) = k * camera.camera_from_world_translation;
  EXPECT_THROW(CameraFromProjectionMatrix(skewed, 800, 600), std::invalid_argument);
  // A negligible one is dropped.
  k(0, 1) = 1e-6;
  skewed.leftCols<3>() = k * camera.camera_from_world_rotation;
  skewed.col(3) = k * camera.camera_from_world_translation;
  EXPECT_NO_THROW(CameraFromProjectionMatrix(skewed, 800, 600));
  Eigen::Matrix<double, 3, 4> singular = p;
  singular.row(2) = singular.row(0);
  EXPECT_THROW(CameraFromProjectionMatrix(singular, 800, 600), std::invalid_argument);
  EXPECT_THROW(CameraFromProjectionMatrix(Eigen::Matrix<double, 3, 4>::Zero(), 800, 600),
               std::invalid_argument);
  EXPECT_THROW(CameraFromProjectionMatrix(p, 0, 600), std::invalid_argument);
  p(1, 1) = NAN;
  EXPECT_THROW(CameraFromProjectionMatrix(p, 800, 600), std::invalid_argument);
}

// A set with everything the format holds.
CameraSet FullSet() {
  std::mt19937 rng(6);
  CameraSet set;
  set.up = Eigen::Vector3d(0.1, 0.98, -1.0 / 3.0);
  int i = 0;
  for (const std::vector<double>& model : DistortionModels()) {
    Camera camera = RandomCamera(rng, model);
    camera.name = "cam " + std::to_string(i) + ": \"odd\" name";
    camera.image = "views/cam" + std::to_string(i) + ".png";
    set.cameras.push_back(camera);
    ++i;
  }
  set.cameras[1].name = "01";
  set.cameras[2].name.clear();
  set.cameras[2].image.clear();
  set.cameras[3].width = 1;
  set.cameras[3].height = 100000;
  set.cameras[4].fx = 2000.0 / 3.0;  // not a short decimal
  return set;
}

void ExpectSameCameras(const CameraSet& a, const CameraSet& b) {
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  EXPECT_EQ(a.up.has_value(), b.up.has_value());
  if (a.up && b.up) {
    EXPECT_EQ(*a.up, *b.up);
  }
  for (size_t i = 0; i < a.cameras.size(); ++i) {
    const Camera& x = a.cameras[i];
    const Camera& y = b.cameras[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.image, y.image);
    EXPECT_EQ(x.width, y.width);
    EXPECT_EQ(x.height, y.height);
    EXPECT_EQ(x.fx, y.fx);
    EXPECT_EQ(x.fy, y.fy);
    EXPECT_EQ(x.cx, y.cx);
    EXPECT_EQ(x.cy, y.cy);
    EXPECT_EQ(x.distortion, y.distortion);
    EXPECT_EQ(x.camera_from_world_rotation, y.camera_from_world_rotation);
    EXPECT_EQ(x.camera_from_world_translation, y.camera_from_world_translation);
  }
}

TEST(CameraIoTest, YamlRoundTripIsExact) {
  const std::string folder = TempFolder("yaml_round_trip");
  const CameraSet set = FullSet();
  for (const std::string name : {"cams.yaml", "cams.yml", "cams.xml"}) {
    const std::string path = folder + "/" + name;
    WriteCameraSet(path, set);
    const CameraSet back = ReadCameraSet(path);
    ExpectSameCameras(set, back);
    EXPECT_EQ(back.base_dir, folder);
    EXPECT_EQ(fs::path(back.ImagePath(back.cameras[0])),
              fs::path(folder) / "views" / "cam0.png");
  }
  // Without an up vector.
  CameraSet no_up = set;
  no_up.up.reset();
  WriteCameraSet(folder + "/no_up.yaml", no_up);
  EXPECT_FALSE(ReadCameraSet(folder + "/no_up.yaml").up.has_value());
}

TEST(CameraIoTest, YamlByHandWithFlatSequences) {
  const std::string folder = TempFolder("yaml_by_hand");
  const std::string path = folder + "/hand.yaml";
  WriteText(path,
            "%YAML:1.0\n"
            "---\n"
            "schema_version: 1\n"
            "cameras:\n"
            "  - width: 640\n"
            "    height: 480\n"
            "    K: [500, 0, 319.5, 0, 500, 239.5, 0, 0, 1]\n"
            "    R: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
            "    t: [0, 0, 5]\n");
  const CameraSet set = ReadCameraSet(path);
  ASSERT_EQ(set.cameras.size(), 1u);
  const Camera& camera = set.cameras[0];
  EXPECT_EQ(camera.fx, 500);
  EXPECT_EQ(camera.cy, 239.5);
  EXPECT_TRUE(camera.distortion.empty());
  EXPECT_TRUE(camera.image.empty());
  EXPECT_FALSE(set.up.has_value());
  EXPECT_TRUE(camera.Project(Eigen::Vector3d::Zero()).isApprox(Eigen::Vector2d(319.5, 239.5)));
}

// The Middlebury dino: 16 cameras, 640 x 480.
TEST(CameraIoTest, MiddleburyDinoCameras) {
  if (!fs::is_directory(kDinoDir)) GTEST_SKIP() << kDinoDir << " is absent";
  const CameraSet set = ReadCameraSet(kDinoDir + "/dinoSR_par.txt");
  ASSERT_EQ(set.cameras.size(), 16u);
  const Camera& first = set.cameras[0];
  EXPECT_EQ(first.name, "dinoSR0001.png");
  EXPECT_EQ(first.image, "dinoSR0001.png");
  EXPECT_TRUE(fs::is_regular_file(set.ImagePath(first)));
  EXPECT_EQ(first.width, 640);
  EXPECT_EQ(first.height, 480);
  EXPECT_EQ(first.fx, 3310.4);
  EXPECT_EQ(first.fy, 3325.5);
  EXPECT_EQ(first.cx, 316.73);
  EXPECT_EQ(first.cy, 200.55);
  EXPECT_EQ(first.camera_from_world_translation.z(), 0.673097816109);
  // R is orthonormal only to 1.4e-6 in the file: replaced by the nearest
  // rotation.
  EXPECT_NEAR(first.camera_from_world_rotation(0, 1), 0.96965263281337499000, 2e-6);
  EXPECT_LT((first.camera_from_world_rotation.transpose() * first.camera_from_world_rotation -
             Eigen::Matrix3d::Identity())
                .cwiseAbs()
                .maxCoeff(),
            1e-14);
  // The README's tight bounding box of the dino is in front of every camera
  // and its centre inside every image. The box overhangs some images (the
  // README: the dino is partly outside some views), but the dino does not
  // overhang the box: every foreground pixel (the README's threshold, 0.19)
  // lies in the rectangle spanned by the projected corners. This checks
  // the reader's conventions against the real images.
  const Eigen::Vector3d lo(-0.061897, -0.018874, -0.057845);
  const Eigen::Vector3d hi(0.010897, 0.068227, 0.015495);
  for (const Camera& camera : set.cameras) {
    SCOPED_TRACE(camera.name);
    EXPECT_TRUE(camera.Check());
    const Eigen::Vector2d centre = camera.Project(0.5 * (lo + hi));
    EXPECT_GT(centre.x(), -0.5);
    EXPECT_LT(centre.x(), camera.width - 0.5);
    EXPECT_GT(centre.y(), -0.5);
    EXPECT_LT(centre.y(), camera.height - 0.5);
    Eigen::Vector2d box_min = Eigen::Vector2d::Constant(INFINITY);
    Eigen::Vector2d box_max = -box_min;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d p((corner & 1) ? hi.x() : lo.x(), (corner & 2) ? hi.y() : lo.y(),
                              (corner & 4) ? hi.z() : lo.z());
      EXPECT_GT(camera.ToCamera(p).z(), 0.3);
      box_min = box_min.cwiseMin(camera.Project(p));
      box_max = box_max.cwiseMax(camera.Project(p));
    }
    // The box's projection is about the size of the dino's in the image.
    EXPECT_LT((box_max - box_min).x(), 1.5 * camera.width);
    const cv::Mat image = cv::imread(set.ImagePath(camera), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(image.empty());
    const cv::Rect foreground = cv::boundingRect(image > 0.19 * 255);
    ASSERT_GT(foreground.area(), 10000);
    EXPECT_GE(foreground.x, box_min.x() - 1);
    EXPECT_GE(foreground.y, box_min.y() - 1);
    EXPECT_LE(foreground.x + foreground.width - 1, box_max.x() + 1);
    EXPECT_LE(foreground.y + foreground.height - 1, box_max.y() + 1);
  }
}

// The same cameras through the three formats.
void ExpectFormatsAgree(const CameraSet& middlebury, const std::string& folder) {
  WriteCameraSet(folder + "/cams.yaml", middlebury);
  WriteProjectionMatrices(folder + "/cams.txt", middlebury);
  const CameraSet yaml = ReadCameraSet(folder + "/cams.yaml");
  const CameraSet matrices = ReadCameraSet(folder + "/cams.txt");
  ExpectSameCameras(middlebury, yaml);
  ASSERT_EQ(matrices.cameras.size(), middlebury.cameras.size());
  std::mt19937 rng(7);
  for (size_t i = 0; i < middlebury.cameras.size(); ++i) {
    const Camera& a = yaml.cameras[i];
    const Camera& b = matrices.cameras[i];
    SCOPED_TRACE(a.name);
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.image, b.image);
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    EXPECT_LT((a.K() - b.K()).cwiseAbs().maxCoeff(), 1e-9 * a.fx);
    EXPECT_LT((a.camera_from_world_rotation - b.camera_from_world_rotation)
                  .cwiseAbs()
                  .maxCoeff(),
              1e-12);
    EXPECT_LT((a.camera_from_world_translation - b.camera_from_world_translation).norm(),
              1e-12 * std::max(1.0, a.camera_from_world_translation.norm()));
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector3d p = PointInView(a, rng) * 0.05;  // near the dino
      if (a.ToCamera(p).z() <= 0) continue;
      EXPECT_LT((a.Project(p) - b.Project(p)).norm(), 1e-7);
    }
  }
}

TEST(CameraIoTest, MiddleburyMatrixAndYamlAgree) {
  if (!fs::is_directory(kDinoDir)) GTEST_SKIP() << kDinoDir << " is absent";
  const CameraSet middlebury = ReadCameraSet(kDinoDir + "/dinoSR_par.txt");
  ExpectFormatsAgree(middlebury, TempFolder("dino_formats"));
}

// Without the shared data: a Middlebury file of our own, beside a PNG.
TEST(CameraIoTest, MiddleburyOfOurOwn) {
  const std::string folder = TempFolder("own_middlebury");
  cv::imwrite(folder + "/view1.png", cv::Mat(120, 160, CV_8UC1, cv::Scalar(0)));
  cv::imwrite(folder + "/view2.jpg", cv::Mat(90, 70, CV_8UC3, cv::Scalar(0, 0, 0)));
  WriteText(folder + "/own_par.txt",
            "2\n"
            "view1.png 200 0 79.5 0 210 59.5 0 0 1  1 0 0 0 1 0 0 0 1  0.1 -0.2 3\n"
            "view2.jpg 400 0 34.5 0 400 44.5 0 0 2  0 1 0 -1 0 0 0 0 1  0 0 4\n");
  const CameraSet set = ReadCameraSet(folder + "/own_par.txt");
  ASSERT_EQ(set.cameras.size(), 2u);
  EXPECT_EQ(set.cameras[0].width, 160);
  EXPECT_EQ(set.cameras[0].height, 120);
  EXPECT_EQ(set.cameras[1].width, 70);
  EXPECT_EQ(set.cameras[1].height, 90);
  // k33 = 2 scales K by 1/2.
  EXPECT_EQ(set.cameras[1].fx, 200);
  EXPECT_EQ(set.cameras[1].cx, 17.25);
  // A Middlebury file named otherwise is recognised by its count line.
  fs::copy_file(folder + "/own_par.txt", folder + "/own.txt");
  ExpectSameCameras(set, ReadCameraSet(folder + "/own.txt"));
  ExpectFormatsAgree(set, TempFolder("own_formats"));
}

TEST(CameraIoTest, MatrixFormatByHand) {
  const std::string folder = TempFolder("matrix_by_hand");
  const std::string path = folder + "/p.txt";
  // P = -3 K [R | t] with K = [500 0 320; 0 500 240; 0 0 1], R = I, t = (0 0 5).
  WriteText(path,
            "# two cameras\n"
            "\n"
            "front 640 480 front.png\n"
            "  -1500 0 -960 -4800\n"
            "  0 -1500 -720 -3600\n"
            "  0 0 -3 -15\n"
            "# the second has no image\n"
            "side 640 480\n"
            "500 0 320 1600\n0 500 240 1200\n0 0 1 5\n");
  const CameraSet set = ReadCameraSet(path);
  ASSERT_EQ(set.cameras.size(), 2u);
  const Camera& front = set.cameras[0];
  EXPECT_EQ(front.name, "front");
  EXPECT_EQ(front.image, "front.png");
  EXPECT_NEAR(front.fx, 500, 1e-9);
  EXPECT_NEAR(front.cx, 320, 1e-9);
  EXPECT_NEAR(front.cy, 240, 1e-9);
  EXPECT_LT((front.camera_from_world_rotation - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT((front.camera_from_world_translation - Eigen::Vector3d(0, 0, 5)).norm(), 1e-12);
  EXPECT_TRUE(set.cameras[1].image.empty());
  EXPECT_LT((set.cameras[1].camera_from_world_translation - Eigen::Vector3d(0, 0, 5)).norm(),
            1e-12);
}

// ---------------------------------------------------------------------------
// Bad input: every error is std::invalid_argument naming the file.

class CameraBadInputTest : public ::testing::Test {
 protected:
  void SetUp() override { folder_ = TempFolder("bad_input"); }

  // Writes `text` to folder/name and returns the path.
  std::string File(const std::string& name, const std::string& text) {
    const std::string path = folder_ + "/" + name;
    WriteText(path, text);
    return path;
  }

  // A valid YAML camera entry, with `replace` substituted for the line that
  // starts with the same key (or removed when `replace` is "key:" alone).
  std::string YamlWith(const std::string& key, const std::string& replace) {
    const std::vector<std::string> lines = {
        "    name: cam00",
        "    image: cam00.png",
        "    width: 640",
        "    height: 480",
        "    K: [500, 0, 319.5, 0, 500, 239.5, 0, 0, 1]",
        "    distortion: []",
        "    R: [1, 0, 0, 0, 1, 0, 0, 0, 1]",
        "    t: [0, 0, 5]",
    };
    std::string text = "%YAML:1.0\n---\nschema_version: 1\ncameras:\n";
    bool first = true;
    for (const std::string& line : lines) {
      std::string out = line;
      if (line.find("    " + key + ":") == 0) out = replace.empty() ? "" : "    " + replace;
      if (out.empty()) continue;
      if (first) out[2] = '-';
      first = false;
      text += out + "\n";
    }
    return text;
  }

  std::string folder_;
};

TEST_F(CameraBadInputTest, MissingFile) {
  const std::string path = folder_ + "/no_such_cams.yaml";
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(path); }, path, {"not found"}));
  const std::string txt = folder_ + "/no_such_par.txt";
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(txt); }, txt, {"not found"}));
}

TEST_F(CameraBadInputTest, UnknownExtension) {
  const std::string path = File("cams.json", "{}");
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(path); }, path, {"unknown camera file type"}));
}

TEST_F(CameraBadInputTest, MalformedYaml) {
  const std::string path =
      File("malformed.yaml", "%YAML:1.0\n---\nschema_version: 1\ncameras: [ {width: 3,\n");
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(path); }, path, {"malformed"}));
  const std::string garbage = File("garbage.yaml", "\x01\x02 not yaml at all: [}\n");
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(garbage); }, garbage, {}));
  const std::string empty = File("empty.yaml", "");
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(empty); }, empty, {}));
}

TEST_F(CameraBadInputTest, GoodYamlOfTheFixtureReads) {
  const std::string path = File("good.yaml", YamlWith("none", ""));
  const CameraSet set = ReadCameraSet(path);
  ASSERT_EQ(set.cameras.size(), 1u);
  EXPECT_EQ(set.cameras[0].name, "cam00");
}

TEST_F(CameraBadInputTest, MissingKey) {
  for (const std::string key : {"width", "height", "K", "R", "t"}) {
    const std::string path = File("missing_" + key + ".yaml", YamlWith(key, ""));
    EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(path); }, path,
                             {"camera #0 (cam00)", key + ": missing"}));
  }
  const std::string no_version =
      File("no_version.yaml", "%YAML:1.0\n---\ncameras:\n  - width: 640\n");
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(no_version); }, no_version,
                           {"schema_version: missing"}));
  const std::string future = File("future.yaml", "%YAML:1.0\n---\nschema_version: 2\n");
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(future); }, future, {"schema_version"}));
  const std::string no_cameras = File("no_cameras.yaml", "%YAML:1.0\n---\nschema_version: 1\n");
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(no_cameras); }, no_cameras,
                           {"cameras: missing"}));
  const std::string empty_cameras =
      File("empty_cameras.yaml", "%YAML:1.0\n---\nschema_version: 1\ncameras: []\n");
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(empty_cameras); }, empty_cameras,
                           {"cameras: empty"}));
}

TEST_F(CameraBadInputTest, WrongValues) {
  const struct {
    std::string key, line, message;
  } cases[] = {
      {"width", "width: 0", "image size 0x480"},
      {"height", "height: 0", "image size 640x0"},
      {"width", "width: 640.5", "width: not an integer"},
      {"name", "name: [1, 2]", "name: not a string"},
      {"K", "K: [500, 0, 319.5, 0, 500, 239.5, 0, 0]", "K: a sequence of 8 numbers"},
      {"K", "K: [500, 1, 319.5, 0, 500, 239.5, 0, 0, 1]", "K: must be"},
      {"K", "K: [-500, 0, 319.5, 0, 500, 239.5, 0, 0, 1]", "focal lengths"},
      {"K", "K: [500, 0, 319.5, 0, abc, 239.5, 0, 0, 1]", "K[4]: not a number"},
      {"R", "R: [1, 0, 0, 0, 1, 0, 0, 0, 2]", "R is not a rotation"},
      {"R", "R: [1, 0, 0, 0, 1, 0, 0, 0, -1]", "R is not a rotation"},
      {"R", "R: 7", "R: not a matrix"},
      {"t", "t: [0, 0]", "t: a sequence of 2 numbers"},
      {"distortion", "distortion: [1, 2, 3, 4, 5, 6, 7, 8, 9]", "distortion coefficients"},
      {"distortion", "distortion: x", "distortion: not a sequence"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const std::string path = File("wrong_" + std::to_string(i++) + ".yaml", YamlWith(c.key, c.line));
    EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(path); }, path, {"camera #0", c.message}))
        << c.line;
  }
  // An opencv-matrix of the wrong shape.
  const std::string shape = File(
      "shape.yaml", YamlWith("R", "R: !!opencv-matrix\n      rows: 2\n      cols: 2\n"
                                  "      dt: d\n      data: [1, 0, 0, 1]"));
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(shape); }, shape, {"R: a 2x2 matrix"}));
  // The second camera is named by index when the first is fine.
  std::string two = YamlWith("none", "");
  two += "  - width: 0\n    height: 3\n    K: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
         "    R: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n    t: [0, 0, 0]\n";
  const std::string second = File("second.yaml", two);
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(second); }, second, {"camera #1:", "image size"}));
}

TEST_F(CameraBadInputTest, NearlyRotationsAreSnappedOthersRejected) {
  // Off by 3e-5: the nearest rotation.
  const std::string near = File("near.yaml", YamlWith("R", "R: [1.00003, 0, 0, 0, 1, 0, 0, 0, 1]"));
  const CameraSet set = ReadCameraSet(near);
  EXPECT_LT((set.cameras[0].camera_from_world_rotation - Eigen::Matrix3d::Identity()).norm(),
            1e-15);
  // Off by 1e-3: an error.
  const std::string far = File("far.yaml", YamlWith("R", "R: [1.001, 0, 0, 0, 1, 0, 0, 0, 1]"));
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(far); }, far, {"R is not a rotation"}));
}

TEST_F(CameraBadInputTest, MiddleburyImageMissing) {
  cv::imwrite(folder_ + "/a.png", cv::Mat(10, 20, CV_8UC1, cv::Scalar(0)));
  const std::string path =
      File("missing_par.txt",
           "2\n"
           "a.png 200 0 9.5 0 200 4.5 0 0 1 1 0 0 0 1 0 0 0 1 0 0 3\n"
           "b.png 200 0 9.5 0 200 4.5 0 0 1 1 0 0 0 1 0 0 0 1 0 0 3\n");
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(path); }, path,
                           {"camera #1 (b.png)", "line 3", "b.png not found"}));
}

TEST_F(CameraBadInputTest, MalformedMiddlebury) {
  cv::imwrite(folder_ + "/a.png", cv::Mat(10, 20, CV_8UC1, cv::Scalar(0)));
  const std::string line = "a.png 200 0 9.5 0 200 4.5 0 0 1 1 0 0 0 1 0 0 0 1 0 0 3\n";
  const struct {
    std::string text, message;
  } cases[] = {
      {"", "empty file"},
      {"x\n" + line, "number of cameras"},
      {"2\n" + line, "declares 2 cameras but has 1"},
      {"1\na.png 200 0 9.5 0 200 4.5 0 0 1 1 0 0 0 1 0 0 0 1 0 0\n", "21 fields"},
      {"1\na.png 200 0 9.5 0 200 4.5 0 0 1 1 0 0 0 1 0 0 0 1 0 0 z\n", "t3 'z'"},
      {"1\na.png 200 0 9.5 0 200 4.5 0 0 1 1 0 0 0 1 0 0 0 2 0 0 3\n", "R is not a rotation"},
      {"1\na.png 200 0 9.5 0 200 4.5 1 0 1 1 0 0 0 1 0 0 0 1 0 0 3\n", "upper triangular"},
      {"1\na.png 200 30 9.5 0 200 4.5 0 0 1 1 0 0 0 1 0 0 0 1 0 0 3\n", "skew"},
      {"1\na.png 0 0 9.5 0 200 4.5 0 0 1 1 0 0 0 1 0 0 0 1 0 0 3\n", "focal lengths"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const std::string path = File("bad" + std::to_string(i++) + "_par.txt", c.text);
    EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(path); }, path, {c.message})) << c.text;
  }
  // An image that is no image.
  WriteText(folder_ + "/fake.png", "this is not a PNG");
  const std::string fake =
      File("fake_par.txt", "1\nfake.png 200 0 9.5 0 200 4.5 0 0 1 1 0 0 0 1 0 0 0 1 0 0 3\n");
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(fake); }, fake, {"fake.png", "cannot be read"}));
}

TEST_F(CameraBadInputTest, MalformedMatrixFile) {
  const std::string rows = "500 0 320 1600\n0 500 240 1200\n0 0 1 5\n";
  const struct {
    std::string text, message;
  } cases[] = {
      {"# nothing\n", "no cameras"},
      {"cam 640\n" + rows, "expected 'name width height [image]'"},
      {"cam 640 480 a.png extra\n" + rows, "expected 'name width height [image]'"},
      {"cam 640 4x0\n" + rows, "must be integers"},
      {"cam 0 480\n" + rows, "image size 0x480"},
      {"cam 640 480\n500 0 320 1600\n0 500 240 1200\n", "ends before row 3"},
      {"cam 640 480\n500 0 320\n0 500 240 1200\n0 0 1 5\n", "row 1 of the projection matrix has 3"},
      {"cam 640 480\n500 0 320 1600\n0 500 240 1200\n0 0 1 nan\n", "p34 'nan'"},
      {"cam 640 480\n500 0 320 1600\n500 0 320 1600\n0 0 1 5\n", "singular"},
      {"cam 640 480\n500 50 320 1600\n0 500 240 1200\n0 0 1 5\n", "skew"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const std::string path = File("bad_matrix" + std::to_string(i++) + ".txt", c.text);
    EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(path); }, path, {c.message})) << c.text;
  }
  const std::string second = File("second_matrix.txt", "a 640 480\n" + rows + "b 640 480\n" +
                                                           "1 2 3\n" + rows);
  EXPECT_TRUE(ThrowsNaming([&] { ReadCameraSet(second); }, second, {"camera #1 (b)", "line 6"}));
}

TEST_F(CameraBadInputTest, WritingBadSets) {
  std::mt19937 rng(8);
  CameraSet set;
  set.cameras.push_back(RandomCamera(rng));
  const std::string no_folder = folder_ + "/no/such/folder/cams.yaml";
  EXPECT_TRUE(ThrowsNaming([&] { WriteCameraSet(no_folder, set); }, no_folder, {"write"}));
  const std::string txt = folder_ + "/cams.txt";
  EXPECT_TRUE(ThrowsNaming([&] { WriteCameraSet(txt, set); }, txt, {".yaml"}));
  const std::string yaml = folder_ + "/cams.yaml";
  EXPECT_TRUE(ThrowsNaming([&] { WriteCameraSet(yaml, CameraSet()); }, yaml, {"no cameras"}));
  CameraSet bad = set;
  bad.cameras[0].height = 0;
  EXPECT_TRUE(ThrowsNaming([&] { WriteCameraSet(yaml, bad); }, yaml, {"image size"}));
  CameraSet distorted = set;
  distorted.cameras[0].distortion = {0.1, 0, 0, 0};
  EXPECT_TRUE(ThrowsNaming([&] { WriteProjectionMatrices(txt, distorted); }, txt,
                           {"distortion"}));
  CameraSet spaced = set;
  spaced.cameras[0].name = "a b";
  EXPECT_TRUE(ThrowsNaming([&] { WriteProjectionMatrices(txt, spaced); }, txt,
                           {"name 'a b'"}));
}

}  // namespace
}  // namespace poseinit

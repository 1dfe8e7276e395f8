// Copyright poseinit authors. poseinit cameras check, run as a user would:
// a rendered set checks clean and draws a picture per view; the same set
// with one camera's extrinsic inverted in cameras.yaml names that view and
// exits 1, and label's error for it names the command; a missing mask is
// reported on its line; the Middlebury dino checks clean. The pictures are
// checked against the other cameras' centres projected with
// cv::projectPoints from the camera file's own numbers.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;
using testing_cli::CliFixture;
using testing_cli::Quoted;
using testing_cli::RunResult;
using testing_cli::Slurp;

// The numbers of one camera in a poseinit cameras.yaml ("K: [...]" etc.).
struct YamlCamera {
  std::vector<double> k, r, t;
  // Where in the text its R and t lists are.
  size_t r_at = 0, r_end = 0, t_at = 0, t_end = 0;
};

std::vector<double> Numbers(const std::string& list) {
  std::vector<double> values;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) values.push_back(std::stod(item));
  return values;
}

YamlCamera FindCamera(const std::string& yaml, const std::string& name) {
  YamlCamera camera;
  const size_t at = yaml.find("name: \"" + name + "\"");
  EXPECT_NE(at, std::string::npos) << name;
  auto list = [&](const std::string& key, size_t* begin, size_t* end) {
    *begin = yaml.find(key + ": [", at) + key.size() + 3;
    *end = yaml.find(']', *begin);
    return Numbers(yaml.substr(*begin, *end - *begin));
  };
  size_t begin = 0, end = 0;
  camera.k = list("K", &begin, &end);
  camera.r = list("R", &camera.r_at, &camera.r_end);
  camera.t = list("t", &camera.t_at, &camera.t_end);
  EXPECT_EQ(camera.k.size(), 9u);
  EXPECT_EQ(camera.r.size(), 9u);
  EXPECT_EQ(camera.t.size(), 3u);
  return camera;
}

std::string ListText(const std::vector<double>& values) {
  std::ostringstream out;
  out.precision(17);
  for (size_t i = 0; i < values.size(); ++i) out << (i > 0 ? ", " : "") << values[i];
  return out.str();
}

// The world position of a camera's centre, -R^T t.
cv::Point3d Centre(const YamlCamera& c) {
  const cv::Matx33d r(c.r[0], c.r[1], c.r[2], c.r[3], c.r[4], c.r[5], c.r[6], c.r[7], c.r[8]);
  const cv::Vec3d centre = -(r.t() * cv::Vec3d(c.t[0], c.t[1], c.t[2]));
  return {centre[0], centre[1], centre[2]};
}

// `point` in camera c: its pixel (cv::projectPoints) and its depth.
cv::Point2d Project(const YamlCamera& c, const cv::Point3d& point, double* depth) {
  const cv::Matx33d r(c.r[0], c.r[1], c.r[2], c.r[3], c.r[4], c.r[5], c.r[6], c.r[7], c.r[8]);
  const cv::Vec3d camera = r * cv::Vec3d(point.x, point.y, point.z) + cv::Vec3d(c.t[0], c.t[1], c.t[2]);
  *depth = camera[2];
  cv::Mat rvec;
  cv::Rodrigues(cv::Mat(r), rvec);
  const cv::Mat k = (cv::Mat_<double>(3, 3) << c.k[0], c.k[1], c.k[2], c.k[3], c.k[4], c.k[5],
                     c.k[6], c.k[7], c.k[8]);
  std::vector<cv::Point2d> pixels;
  cv::projectPoints(std::vector<cv::Point3d>{point}, rvec, cv::Mat(cv::Vec3d(c.t[0], c.t[1], c.t[2])),
                    k, cv::Mat(), pixels);
  return pixels[0];
}

// Lines of a text.
std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

std::string CameraName(int i) { return (i < 10 ? "cam0" : "cam") + std::to_string(i); }

class CamerasCheckCliTest : public CliFixture {};

TEST_F(CamerasCheckCliTest, ARenderedSetChecksCleanAndDrawsEveryView) {
  const fs::path base = MakeViews("standing", "clean");
  const fs::path out = dir_ / "check";
  const RunResult run = Run("cameras check " + Quoted(base / "views") + " --out " + Quoted(out));
  ASSERT_EQ(run.exit_code, 0) << run.err << run.out;
  EXPECT_TRUE(run.err.empty()) << run.err;
  const std::vector<std::string> lines = Lines(run.out);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.back(), "all 8 views meet the others'");
  // One line per view, in order, each saying it meets the 7 others with
  // all of their volume in front of it and in its image.
  int views = 0;
  for (const std::string& line : lines) {
    if (line.rfind("view ", 0) != 0) continue;
    const std::string head = "view " + std::to_string(views) + " (" + CameraName(views) +
                             "): meets the others' (7 views): of their common volume 100% is "
                             "in front of it, 100% in its image, ";
    EXPECT_EQ(line.substr(0, head.size()), head) << line;
    ++views;
  }
  EXPECT_EQ(views, 8);

  // A picture per view and the contact sheet.
  const std::string yaml = Slurp(base / "views" / "cameras.yaml");
  std::vector<YamlCamera> cameras;
  for (int i = 0; i < 8; ++i) cameras.push_back(FindCamera(yaml, CameraName(i)));
  for (int i = 0; i < 8; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "check_%02d.png", i);
    const cv::Mat picture = cv::imread((out / name).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(picture.empty()) << name;
    EXPECT_EQ(picture.cols, 640);
    EXPECT_EQ(picture.rows, 480);
    // Every other camera whose centre projects well inside this image (and
    // in front of it) is a grey disc there.
    int discs = 0;
    for (int j = 0; j < 8; ++j) {
      if (j == i) continue;
      double depth = 0;
      const cv::Point2d p = Project(cameras[i], Centre(cameras[j]), &depth);
      if (!(depth > 0) || p.x < 10 || p.y < 30 || p.x > 630 || p.y > 380) continue;
      const cv::Vec3b colour = picture.at<cv::Vec3b>(static_cast<int>(std::lround(p.y)),
                                                     static_cast<int>(std::lround(p.x)));
      EXPECT_NEAR(colour[0], 128, 12) << name << " camera " << j;
      EXPECT_NEAR(colour[1], 128, 12) << name << " camera " << j;
      EXPECT_NEAR(colour[2], 128, 12) << name << " camera " << j;
      ++discs;
    }
    EXPECT_GE(discs, 1) << name;  // the ring's opposite cameras are in view
    // The working volume is drawn in bluish green (0, 158, 115), in B G R.
    int green = 0;
    for (int y = 0; y < picture.rows; ++y) {
      for (int x = 0; x < picture.cols; ++x) {
        const cv::Vec3b c = picture.at<cv::Vec3b>(y, x);
        green += c[0] < 140 && c[1] > 130 && c[2] < 60;
      }
    }
    EXPECT_GT(green, 500) << name;
  }
  const cv::Mat sheet = cv::imread((out / "contact_sheet.png").string());
  ASSERT_FALSE(sheet.empty());
  EXPECT_GT(sheet.cols, 640);

  // Same input, same bytes.
  const fs::path again = dir_ / "again";
  const RunResult second =
      Run("cameras check " + Quoted(base / "views") + " --out " + Quoted(again));
  ASSERT_EQ(second.exit_code, 0);
  for (const char* name : {"check_00.png", "check_05.png", "contact_sheet.png"}) {
    EXPECT_EQ(Slurp(out / name), Slurp(again / name)) << name;
  }
  std::string first_out = run.out, second_out = second.out;
  first_out.replace(first_out.find(out.string()), out.string().size(), "DIR");
  second_out.replace(second_out.find(again.string()), again.string().size(), "DIR");
  EXPECT_EQ(first_out, second_out);

  // Without --out: the same lines, no picture.
  const RunResult print = Run("cameras check " + Quoted(base / "views"));
  EXPECT_EQ(print.exit_code, 0);
  EXPECT_EQ(print.out.find("wrote"), std::string::npos);
  EXPECT_EQ(Lines(print.out).back(), "all 8 views meet the others'");
}

TEST_F(CamerasCheckCliTest, AnInvertedExtrinsicIsNamedAndLabelPointsToTheCheck) {
  const fs::path base = MakeViews("standing", "inverted");
  const fs::path yaml_path = base / "views" / "cameras.yaml";
  std::string yaml = Slurp(yaml_path);
  // Camera 3 given as world_from_camera: R^T and the centre.
  const YamlCamera camera = FindCamera(yaml, "cam03");
  const cv::Point3d centre = Centre(camera);
  std::vector<double> transposed(9);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) transposed[3 * r + c] = camera.r[3 * c + r];
  }
  // t comes after R in the file: replace it first.
  yaml.replace(camera.t_at, camera.t_end - camera.t_at,
               ListText({centre.x, centre.y, centre.z}));
  yaml.replace(camera.r_at, camera.r_end - camera.r_at, ListText(transposed));
  std::ofstream(yaml_path, std::ios::binary) << yaml;

  const fs::path out = dir_ / "check";
  const RunResult run = Run("cameras check " + Quoted(base / "views") + " --out " + Quoted(out));
  EXPECT_EQ(run.exit_code, 1) << run.err << run.out;
  EXPECT_TRUE(run.err.empty()) << run.err;
  const std::vector<std::string> lines = Lines(run.out);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.back(), "1 of 8 views do not meet the others': 3 (cam03)");
  int misses = 0;
  for (const std::string& line : lines) {
    if (line.rfind("view 3 (cam03): MISSES the others'", 0) == 0) {
      ++misses;
      EXPECT_NE(line.find("inverted extrinsic"), std::string::npos) << line;
    } else if (line.rfind("view ", 0) == 0) {
      EXPECT_NE(line.find(": meets the others'"), std::string::npos) << line;
    }
  }
  EXPECT_EQ(misses, 1) << run.out;
  // Its picture is drawn too, the volume in vermillion where it shows.
  EXPECT_FALSE(cv::imread((out / "check_03.png").string()).empty());

  // label stops before carving (the same check), naming the view and the command.
  const RunResult label = Run("label " + Quoted(base / "views") + " --out " + Quoted(dir_ / "l"));
  ExpectOneLineError(label, "camera #3 (cam03)", "poseinit cameras check");
}

TEST_F(CamerasCheckCliTest, OpenGlConventionAndAMissingMaskAreReported) {
  const fs::path base = MakeViews("tpose", "gl");
  const fs::path yaml_path = base / "views" / "cameras.yaml";
  std::string yaml = Slurp(yaml_path);
  // Camera 6 in OpenGL's convention (y up, looking along -z): its R and t
  // with their y and z rows negated.
  YamlCamera camera = FindCamera(yaml, "cam06");
  for (int c = 0; c < 3; ++c) {
    camera.r[3 + c] = -camera.r[3 + c];
    camera.r[6 + c] = -camera.r[6 + c];
  }
  camera.t[1] = -camera.t[1];
  camera.t[2] = -camera.t[2];
  yaml.replace(camera.t_at, camera.t_end - camera.t_at, ListText(camera.t));
  yaml.replace(camera.r_at, camera.r_end - camera.r_at, ListText(camera.r));
  std::ofstream(yaml_path, std::ios::binary) << yaml;
  // And camera 1's mask is missing.
  fs::remove(base / "views" / "cam01.png");

  const RunResult run = Run("cameras check " + Quoted(base / "views") + " --out " +
                            Quoted(dir_ / "check"));
  EXPECT_EQ(run.exit_code, 1) << run.err << run.out;
  const std::vector<std::string> lines = Lines(run.out);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.back(), "2 of 8 views do not meet the others': 1 (cam01), 6 (cam06)");
  EXPECT_NE(run.out.find("view 1 (cam01): NOT CHECKED: "), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("view 6 (cam06): MISSES the others' (6 views)"), std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("behind this camera"), std::string::npos) << run.out;
  // The 7 views read are drawn, the missing one is not.
  EXPECT_TRUE(fs::exists(dir_ / "check" / "check_06.png"));
  EXPECT_FALSE(fs::exists(dir_ / "check" / "check_01.png"));
}

TEST_F(CamerasCheckCliTest, AnImageFlippedAboutTheSubjectsMiddleIsFlaggedLow) {
  // A standing subject fills the middle rows: flipped upside down, its
  // silhouette still meets the others' volume (exit 0) but holds less of it
  // than the other views' do.
  const fs::path base = MakeViews("standing", "flipped");
  const fs::path mask = base / "views" / "cam05.png";
  cv::Mat image = cv::imread(mask.string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(image.empty());
  cv::Mat flipped;
  cv::flip(image, flipped, 0);
  ASSERT_TRUE(cv::imwrite(mask.string(), flipped));
  const RunResult run = Run("cameras check " + Quoted(base / "views"));
  EXPECT_EQ(run.exit_code, 0) << run.err << run.out;
  const std::vector<std::string> lines = Lines(run.out);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.back(), "all 8 views meet the others'; low in the silhouette: 5 (cam05) (see its line)");
  for (const std::string& line : lines) {
    if (line.rfind("view ", 0) != 0) continue;
    const bool five = line.rfind("view 5 (cam05): meets the others'", 0) == 0;
    EXPECT_EQ(line.find("(low: the views' median is") != std::string::npos, five) << line;
  }
}

TEST_F(CamerasCheckCliTest, BadOptionsAreOneLineErrors) {
  const fs::path base = MakeViews("standing", "options");
  ExpectOneLineError(Run("cameras check " + Quoted(base / "views") + " --threshold 300"),
                     "--threshold", "300");
  ExpectOneLineError(Run("cameras check " + Quoted(dir_ / "nowhere")), "nowhere", "");
}

TEST_F(CamerasCheckCliTest, TheMiddleburyDinoChecksClean) {
  const fs::path dino = fs::path(POSEINIT_SHARED_DATA) / "middlebury_dino_sparse_ring";
  if (!fs::exists(dino / "dinoSR_par.txt")) GTEST_SKIP() << "no " << dino;
  const RunResult run = Run("cameras check " + Quoted(dino) + " --threshold 48 --out " +
                            Quoted(dir_ / "dino"));
  ASSERT_EQ(run.exit_code, 0) << run.err << run.out;
  const std::vector<std::string> lines = Lines(run.out);
  EXPECT_EQ(lines.back(), "all 16 views meet the others'");
  int meets = 0;
  for (const std::string& line : lines) meets += line.find(": meets the others' (15 views)") != std::string::npos;
  EXPECT_EQ(meets, 16);
  EXPECT_TRUE(fs::exists(dir_ / "dino" / "check_15.png"));
  EXPECT_TRUE(fs::exists(dir_ / "dino" / "contact_sheet.png"));
}

}  // namespace
}  // namespace poseinit

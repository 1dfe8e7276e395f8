// Copyright poseinit authors. Silhouette sets as users have them, through
// 'poseinit label' and 'hull': masks apart from the cameras under other
// names, soft masks (blurred, background 8/255, JPEG), a view missing, and
// hull's mask and volume options in label.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_fixture.h"
#include "labels_json.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;

using testing_cli::Distance;
using testing_cli::Quoted;
using testing_cli::RunResult;
using testing_cli::Slurp;

constexpr const char* kExtremities[] = {"head", "left_hand", "right_hand", "left_foot",
                                        "right_foot"};

class RealInputsCliTest : public testing_cli::CliFixture {
 protected:
  // One rendered subject (8 views) and its labels from the rendered,
  // binary masks: the reference every variant is compared with.
  void SetUp() override {
    CliFixture::SetUp();
    base_ = MakeViews("walking", "walking");
    const RunResult run = Label(base_ / "views", "reference");
    ASSERT_EQ(run.exit_code, 0) << run.err;
    reference_ = Labels("reference");
  }

  RunResult Label(const fs::path& views, const std::string& out, const std::string& extra = "") {
    return Run("label " + Quoted(views) + " --no-overlays --out " + Quoted(dir_ / out) + " " +
               extra);
  }

  nlohmann::json Labels(const std::string& out) {
    return nlohmann::json::parse(Slurp(dir_ / out / "labels.json"));
  }

  // The cameras alone, in dir_/NAME (no images beside them).
  fs::path CamerasOnly(const std::string& name) {
    const fs::path dir = dir_ / name;
    fs::create_directories(dir);
    fs::copy_file(base_ / "views" / "cameras.yaml", dir / "cameras.yaml");
    return dir;
  }

  // Every extremity found, on the same side, within `tolerance` of the
  // subject's height from the reference's.
  void ExpectSameLabels(const nlohmann::json& labels, double tolerance, const std::string& what) {
    const double height = reference_["subject"]["height"].get<double>();
    for (const char* name : kExtremities) {
      const nlohmann::json& label = labels["labels"][name];
      ASSERT_TRUE(label["found"].get<bool>()) << name << " (" << what << ")";
      EXPECT_LT(Distance(label["position"], reference_["labels"][name]["position"]),
                tolerance * height)
          << name << " (" << what << ")";
    }
  }

  fs::path base_;
  nlohmann::json reference_;
};

TEST_F(RealInputsCliTest, MasksInAnotherFolderUnderOtherNamesPairByOrder) {
  const fs::path cameras = CamerasOnly("cameras");
  fs::create_directories(dir_ / "silhouettes");
  for (int v = 0; v < 8; ++v) {
    fs::copy_file(base_ / "views" / ("cam0" + std::to_string(v) + ".png"),
                  dir_ / "silhouettes" / ("sil_0" + std::to_string(v) + ".png"));
  }
  // Without --masks: the missing image, and the option that helps.
  ExpectOneLineError(Label(cameras, "none"), "cam00.png", "--masks");

  const RunResult run =
      Label(cameras, "by_order", "--masks " + Quoted(dir_ / "silhouettes"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("8 views, masks by order from"), std::string::npos) << run.out;
  const nlohmann::json labels = Labels("by_order");
  EXPECT_EQ(labels["labels"], reference_["labels"]);
  const nlohmann::json& source = labels["source"]["silhouettes"];
  EXPECT_EQ(source["pairing"], "by order");
  EXPECT_EQ(source["cameras"], 8);
  EXPECT_EQ(source["views_used"], 8);
  EXPECT_EQ(fs::path(source["views"][7]["image"].get<std::string>()).filename(), "sil_07.png");
  EXPECT_EQ(labels["skipped_views"], nlohmann::json::array());
  EXPECT_EQ(labels["options"]["silhouettes"]["masks"], (dir_ / "silhouettes").string());

  // A glob, and the same stems as the cameras' images (PGM this time): by stem.
  fs::create_directories(dir_ / "pgm");
  for (int v = 7; v >= 0; --v) {
    const std::string name = "cam0" + std::to_string(v);
    cv::imwrite((dir_ / "pgm" / (name + ".pgm")).string(),
                cv::imread((base_ / "views" / (name + ".png")).string(), cv::IMREAD_UNCHANGED));
  }
  cv::imwrite((dir_ / "pgm" / "cam_extra.pgm").string(), cv::Mat(480, 640, CV_8U, 255));
  const RunResult stem = Label(cameras, "by_stem", "--masks " + Quoted(dir_ / "pgm" / "cam*.pgm"));
  ASSERT_EQ(stem.exit_code, 0) << stem.err;
  EXPECT_NE(stem.out.find("masks by name stem"), std::string::npos) << stem.out;
  EXPECT_EQ(Labels("by_stem")["labels"], reference_["labels"]);

  // Seven masks for eight cameras, names unrelated: one error with both counts.
  fs::remove(dir_ / "silhouettes" / "sil_05.png");
  ExpectOneLineError(Label(cameras, "unpaired", "--masks " + Quoted(dir_ / "silhouettes")),
                     "7 masks for 8 cameras", "no camera's image or name has the stem of a mask");
}

TEST_F(RealInputsCliTest, ASequenceFindsEachFramesMasksInItsOwnFolder) {
  // frames/frame_N/{cameras.yaml, sil/camNN.png}: a relative --masks is
  // inside each frame's folder; frame_2 misses one mask (7 masks for 8
  // cameras, paired by stem) and leaves its camera out.
  for (int f = 1; f <= 2; ++f) {
    const fs::path frame = dir_ / "frames" / ("frame_" + std::to_string(f));
    fs::create_directories(frame / "sil");
    fs::copy_file(base_ / "views" / "cameras.yaml", frame / "cameras.yaml");
    for (int v = 0; v < 8; ++v) {
      if (f == 2 && v == 5) continue;
      const std::string name = "cam0" + std::to_string(v) + ".png";
      fs::copy_file(base_ / "views" / name, frame / "sil" / name);
    }
  }
  const RunResult run = Run("label " + Quoted(dir_ / "frames") + " --frames 'frame_*' --masks sil " +
                            "--skip-bad-views --no-overlays --out " + Quoted(dir_ / "seq"));
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_NE(run.out.find("2 frames: 2 labelled, 0 failed"), std::string::npos) << run.out;
  const nlohmann::json one = Labels("seq/frame_1");
  const nlohmann::json two = Labels("seq/frame_2");
  EXPECT_EQ(one["labels"], reference_["labels"]);
  EXPECT_EQ(one["source"]["silhouettes"]["pairing"], "by name stem");
  EXPECT_EQ(one["skipped_views"], nlohmann::json::array());
  ASSERT_EQ(two["skipped_views"].size(), 1u);
  EXPECT_EQ(two["skipped_views"][0]["index"], 5);
  EXPECT_NE(two["skipped_views"][0]["reason"].get<std::string>().find("no mask of its name"),
            std::string::npos);
}

TEST_F(RealInputsCliTest, AProjectionListWithMasksApartLabelsAsTheRig) {
  // The ETH/Oxford layout: a count, then "name p11 ... p34" per camera (no
  // image sizes, names unlike the masks'), and the masks in silhouettes/.
  // P = K [R | t] from the rig's own cameras.yaml, computed here.
  // cameras.yaml has K, R and t as flow sequences of numbers, row-major.
  const std::string yaml = Slurp(base_ / "views" / "cameras.yaml");
  const auto numbers_after = [&](size_t from, const std::string& key, size_t count,
                                 size_t* end) {
    const size_t at = yaml.find(key + ": [", from);
    EXPECT_NE(at, std::string::npos) << key;
    std::vector<double> values;
    size_t p = at + key.size() + 3;
    while (values.size() < count) {
      size_t used = 0;
      values.push_back(std::stod(yaml.substr(p), &used));
      p += used;
      while (p < yaml.size() && (yaml[p] == ',' || yaml[p] == ' ')) ++p;
    }
    *end = p;
    return values;
  };
  std::string list = "8\n";
  size_t at = 0;
  for (int v = 0; v < 8; ++v) {
    size_t end = 0;
    const std::vector<double> k = numbers_after(at, "K", 9, &end);
    const std::vector<double> r = numbers_after(end, "R", 9, &end);
    const std::vector<double> t = numbers_after(end, "t", 3, &end);
    at = end;
    list += "david_0" + std::to_string(v);
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 4; ++col) {
        double p = 0;
        for (int i = 0; i < 3; ++i) p += k[3 * row + i] * (col < 3 ? r[3 * i + col] : t[i]);
        char text[40];
        std::snprintf(text, sizeof(text), " %.17g", p);
        list += text;
      }
    }
    list += "\n";
  }
  fs::create_directories(dir_ / "eth" / "silhouettes");
  Write("eth/david.txt", list);
  for (int v = 0; v < 8; ++v) {
    fs::copy_file(base_ / "views" / ("cam0" + std::to_string(v) + ".png"),
                  dir_ / "eth" / "silhouettes" / ("sil_0" + std::to_string(v) + ".png"));
  }
  const RunResult run = Label(dir_ / "eth" / "david.txt", "eth",
                              "--masks " + Quoted(dir_ / "eth" / "silhouettes"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("masks by order"), std::string::npos) << run.out;
  // The decomposed cameras agree with the rig's to rounding.
  ExpectSameLabels(Labels("eth"), 1e-6, "projection list");
}

TEST_F(RealInputsCliTest, SoftMasksGiveTheLabelsOfTheBinaryOnes) {
  // Each silhouette blurred and offset by 8 grey levels (background 8/255),
  // saved as JPEG (even views) or PNG (odd ones) beside the cameras.
  const fs::path soft = CamerasOnly("soft");
  std::string yaml = Slurp(soft / "cameras.yaml");
  for (int v = 0; v < 8; ++v) {
    const std::string name = "cam0" + std::to_string(v);
    const cv::Mat binary =
        cv::imread((base_ / "views" / (name + ".png")).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(binary.empty());
    cv::Mat blurred;
    cv::GaussianBlur(binary, blurred, cv::Size(0, 0), 1.5);
    cv::Mat level;
    blurred.convertTo(level, CV_8U, 247.0 / 255.0, 8.0);
    const std::string file = name + (v % 2 == 0 ? ".jpg" : ".png");
    ASSERT_TRUE(cv::imwrite((soft / file).string(), level));
    if (v % 2 == 0) {
      const size_t at = yaml.find(name + ".png");
      ASSERT_NE(at, std::string::npos);
      yaml.replace(at, name.size() + 4, file);
    }
  }
  Write("soft/cameras.yaml", yaml);

  const RunResult automatic = Label(soft, "automatic");
  ASSERT_EQ(automatic.exit_code, 0) << automatic.err;
  EXPECT_NE(automatic.out.find("threshold: Otsu, "), std::string::npos) << automatic.out;
  EXPECT_NE(automatic.out.find(" over 8 views"), std::string::npos) << automatic.out;
  const nlohmann::json labels = Labels("automatic");
  ExpectSameLabels(labels, 0.03, "automatic threshold");
  const nlohmann::json& views = labels["source"]["silhouettes"]["views"];
  ASSERT_EQ(views.size(), 8u);
  for (const nlohmann::json& view : views) {
    EXPECT_EQ(view["threshold_source"], "otsu");
    EXPECT_GT(view["threshold"].get<int>(), 8 + 20);
    EXPECT_LT(view["threshold"].get<int>(), 255 - 20);
  }
  EXPECT_EQ(labels["options"]["silhouettes"]["threshold"], "automatic");
  // The hull is about the binary masks' (not the whole working volume).
  const double volume_ratio = labels["source"]["hull_vertices"].get<double>() /
                              reference_["source"]["hull_vertices"].get<double>();
  EXPECT_LT(std::abs(volume_ratio - 1.0), 0.25) << volume_ratio;

  const RunResult given = Label(soft, "given", "--threshold 127");
  ASSERT_EQ(given.exit_code, 0) << given.err;
  EXPECT_NE(given.out.find("threshold 127 (given)"), std::string::npos) << given.out;
  ExpectSameLabels(Labels("given"), 0.03, "--threshold 127");
  EXPECT_EQ(Labels("given")["options"]["silhouettes"]["threshold"], 127);
}

TEST_F(RealInputsCliTest, AMissingViewIsLeftOutWithSkipBadViews) {
  const fs::path views = dir_ / "missing";
  fs::copy(base_ / "views", views);
  fs::remove(views / "cam03.png");

  const RunResult strict = Label(views, "strict");
  ExpectOneLineError(strict, "camera #3 (cam03)", "--skip-bad-views");
  EXPECT_EQ(strict.exit_code, 1);
  EXPECT_NE(strict.err.find("no such file"), std::string::npos) << strict.err;
  EXPECT_FALSE(fs::exists(dir_ / "strict" / "labels.json"));

  const RunResult skip = Label(views, "skip", "--skip-bad-views");
  ASSERT_EQ(skip.exit_code, 0) << skip.err;
  EXPECT_EQ(std::count(skip.err.begin(), skip.err.end(), '\n'), 1) << skip.err;
  EXPECT_EQ(skip.err.rfind("warning: ", 0), 0u) << skip.err;
  EXPECT_NE(skip.err.find("camera #3 (cam03): image "), std::string::npos) << skip.err;
  EXPECT_NE(skip.err.find("view left out"), std::string::npos) << skip.err;
  EXPECT_NE(skip.out.find("7 views (1 left out)"), std::string::npos) << skip.out;
  const nlohmann::json labels = Labels("skip");
  ASSERT_EQ(labels["skipped_views"].size(), 1u);
  const nlohmann::json& skipped = labels["skipped_views"][0];
  EXPECT_EQ(skipped["index"], 3);
  EXPECT_EQ(skipped["name"], "cam03");
  EXPECT_EQ(fs::path(skipped["image"].get<std::string>()).filename(), "cam03.png");
  EXPECT_NE(skipped["reason"].get<std::string>().find("no such file"), std::string::npos);
  EXPECT_EQ(labels["source"]["silhouettes"]["views_used"], 7);
  EXPECT_EQ(labels["options"]["silhouettes"]["skip_bad_views"], true);
  // Seven of eight views still label the subject.
  ExpectSameLabels(labels, 0.1, "7 views");

  // hull takes the flag too.
  const RunResult hull =
      Run("hull " + Quoted(views) + " --skip-bad-views --out " + Quoted(dir_ / "h.ply"));
  EXPECT_EQ(hull.exit_code, 0) << hull.err;
  EXPECT_NE(hull.err.find("camera #3 (cam03)"), std::string::npos) << hull.err;

  // Below 3 views left: one error line (and the warnings before it).
  for (int v : {0, 1, 2, 4, 5}) fs::remove(views / ("cam0" + std::to_string(v) + ".png"));
  const RunResult few = Label(views, "few", "--skip-bad-views");
  EXPECT_EQ(few.exit_code, 1);
  EXPECT_NE(few.err.find("only 2 of 8 views left after leaving 6 out"), std::string::npos)
      << few.err;
  EXPECT_EQ(std::count(few.err.begin(), few.err.end(), '\n'), 1) << few.err;
}

TEST_F(RealInputsCliTest, LabelTakesTheMaskAndVolumeOptionsOfHull) {
  const std::string options =
      "--threshold 127 --dilate 2 --erode 2 --fill-holes 32 --outside occupied --min-views 3 "
      "--bbox -1.5,-0.2,-1.5,1.5,2.2,1.5";
  const RunResult run = Label(base_ / "views", "options", options);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json labels = Labels("options");
  const nlohmann::json& read = labels["options"]["silhouettes"];
  EXPECT_EQ(read["threshold"], 127);
  EXPECT_EQ(read["dilate"], 2);
  EXPECT_EQ(read["erode"], 2);
  const nlohmann::json& hull = labels["options"]["hull"];
  EXPECT_EQ(hull["fill_holes_area"], 32);
  EXPECT_EQ(hull["outside"], "occupied");
  EXPECT_EQ(hull["min_views"], 3);
  EXPECT_EQ(hull["bbox"], nlohmann::json::parse("[[-1.5, -0.2, -1.5], [1.5, 2.2, 1.5]]"));
  ExpectSameLabels(labels, 0.1, "hull's options");
  // The defaults are recorded as such.
  EXPECT_EQ(reference_["options"]["silhouettes"]["threshold"], "automatic");
  EXPECT_EQ(reference_["options"]["silhouettes"]["dilate"], 0);
  EXPECT_EQ(reference_["options"]["hull"]["outside"], "empty");
  EXPECT_EQ(reference_["options"]["hull"]["min_views"], 2);
  EXPECT_EQ(reference_["options"]["hull"]["bbox"], nullptr);
  // hull takes the same options, with the same names.
  EXPECT_EQ(Run("hull " + Quoted(base_ / "views") + " " + options + " --out " +
                Quoted(dir_ / "h.ply"))
                .exit_code,
            0);
  // And refuses bad values in one line.
  ExpectOneLineError(Label(base_ / "views", "bad", "--outside sometimes"), "--outside",
                     "sometimes");
  ExpectOneLineError(Label(base_ / "views", "bad", "--bbox 1,1,1,0,0,0"), "--bbox", "xmin < xmax");
  ExpectOneLineError(Label(base_ / "views", "bad", "--threshold 300"), "--threshold", "254");
}

}  // namespace
}  // namespace poseinit

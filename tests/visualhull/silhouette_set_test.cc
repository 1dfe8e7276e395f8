// Copyright poseinit authors. Silhouette sets: masks apart from the cameras
// (by order, by name stem), mask formats, Otsu's threshold, bad views.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "poseinit/visualhull/camera.h"
#include "poseinit/visualhull/camera_io.h"
#include "poseinit/visualhull/hull.h"
#include "poseinit/visualhull/noise.h"
#include "poseinit/visualhull/render.h"
#include "poseinit/visualhull/rig.h"
#include "poseinit/visualhull/silhouette.h"
#include "poseinit/visualhull/silhouette_set.h"
#include "test_meshes.h"
#include "test_util.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;
using testing_meshes::MakeIcosphere;
using testing_util::ErrorOf;

fs::path Dir(const std::string& name) {
  return testing_util::TestDir("poseinit_silhouette_set_test_", name, /*fresh=*/true);
}

void ExpectHas(const std::string& text, const std::vector<std::string>& parts) {
  for (const std::string& part : parts) {
    EXPECT_NE(text.find(part), std::string::npos) << "'" << part << "' not in: " << text;
  }
}

// A ring of `n` small cameras (160 x 120, images camNN.png) and the exact
// silhouettes of a sphere in front of them (RenderSilhouettes).
struct SphereViews {
  CameraSet cameras;
  std::vector<Mask> masks;
};

SphereViews MakeSphereViews(int n) {
  RigOptions rig;
  rig.cameras = n;
  rig.width = 160;
  rig.height_px = 120;
  SphereViews views;
  views.cameras = MakeRing(rig);
  views.masks = RenderSilhouettes(MakeIcosphere(3, 0.4, Eigen::Vector3d(0, 0.9, 0)),
                                  views.cameras);
  return views;
}

// cameras.yaml in `dir`, and with `images`, every camera's mask beside it.
std::string WriteSet(const fs::path& dir, const SphereViews& views, bool images) {
  if (images) {
    for (size_t v = 0; v < views.masks.size(); ++v) {
      WriteMask((dir / views.cameras.cameras[v].image).string(), views.masks[v]);
    }
  }
  const std::string yaml = (dir / "cameras.yaml").string();
  WriteCameraSet(yaml, views.cameras);
  return yaml;
}

cv::Mat ToMat(const Mask& mask) {
  return cv::Mat(mask.height, mask.width, CV_8U, const_cast<uint8_t*>(mask.pixels.data()))
      .clone();
}

// ------------------------------------------------------------- pairing

TEST(SilhouetteSetMasks, PairedByOrderWhenTheNamesDiffer) {
  const fs::path dir = Dir("order");
  const SphereViews views = MakeSphereViews(4);
  const std::string yaml = WriteSet(dir, views, /*images=*/false);
  // The cameras' own images are absent: the error says so and names --masks.
  ExpectHas(ErrorOf([&] { ReadSilhouetteSet(dir.string()); }),
            {yaml + ": camera #0 (cam00): image ", "cam00.png: no such file", "--masks",
             "--skip-bad-views"});
  // sil_1, sil_2, sil_3, sil_10: sorted by name with numbers by value.
  fs::create_directories(dir / "silhouettes");
  const std::vector<std::string> names = {"sil_1.png", "sil_2.png", "sil_3.png", "sil_10.png"};
  for (size_t v = 0; v < names.size(); ++v) {
    WriteMask((dir / "silhouettes" / names[v]).string(), views.masks[v]);
  }
  SilhouetteSetReadOptions options;
  options.masks = (dir / "silhouettes").string();
  const SilhouetteSet set = ReadSilhouetteSet(dir.string(), options);
  EXPECT_EQ(set.pairing, "by order");
  ASSERT_EQ(set.masks.size(), 4u);
  for (size_t v = 0; v < 4; ++v) {
    EXPECT_EQ(set.masks[v].pixels, views.masks[v].pixels) << v;
    EXPECT_EQ(fs::path(set.images[v]).filename().string(), names[v]);
    EXPECT_EQ(set.view_indices[v], static_cast<int>(v));
  }
  // A glob selects the same files; one that matches nothing is an error.
  options.masks = (dir / "silhouettes" / "sil_*.png").string();
  EXPECT_EQ(ReadSilhouetteSet(dir.string(), options).masks[3].pixels, views.masks[3].pixels);
  options.masks = (dir / "silhouettes" / "*.jpg").string();
  ExpectHas(ErrorOf([&] { ReadSilhouetteSet(dir.string(), options); }),
            {"*.jpg", "no file matches"});
  options.masks = (dir / "nowhere").string();
  ExpectHas(ErrorOf([&] { ReadSilhouetteSet(dir.string(), options); }),
            {"nowhere", "no such folder"});
}

TEST(SilhouetteSetMasks, PairedByStemWhateverTheOrderAndTheExtras) {
  const fs::path dir = Dir("stem");
  const SphereViews views = MakeSphereViews(4);
  WriteSet(dir, views, /*images=*/false);
  fs::create_directories(dir / "masks");
  // Five masks for four cameras, as PGM: only the stems can pair them; the
  // extra one (sorted first) is not used.
  for (size_t v = 0; v < 4; ++v) {
    cv::imwrite((dir / "masks" / (views.cameras.cameras[v].name + ".pgm")).string(),
                ToMat(views.masks[v]));
  }
  cv::imwrite((dir / "masks" / "background.pgm").string(), cv::Mat(120, 160, CV_8U, 255));
  SilhouetteSetReadOptions options;
  options.masks = (dir / "masks").string();
  const SilhouetteSet set = ReadSilhouetteSet((dir / "cameras.yaml").string(), options);
  EXPECT_EQ(set.pairing, "by name stem");
  ASSERT_EQ(set.masks.size(), 4u);
  for (size_t v = 0; v < 4; ++v) {
    EXPECT_EQ(set.masks[v].pixels, views.masks[v].pixels) << v;
    EXPECT_EQ(fs::path(set.images[v]).stem().string(), views.cameras.cameras[v].name);
  }
  // Equal counts with matching stems in another order: still by stem.
  fs::remove(dir / "masks" / "background.pgm");
  fs::rename(dir / "masks" / "cam00.pgm", dir / "masks" / "cam00.pgm.tmp");
  fs::rename(dir / "masks" / "cam03.pgm", dir / "masks" / "cam00.pgm");
  fs::rename(dir / "masks" / "cam00.pgm.tmp", dir / "masks" / "cam03.pgm");
  const SilhouetteSet swapped = ReadSilhouetteSet(dir.string(), options);
  EXPECT_EQ(swapped.pairing, "by name stem");
  EXPECT_EQ(swapped.masks[0].pixels, views.masks[3].pixels);
  EXPECT_EQ(swapped.masks[3].pixels, views.masks[0].pixels);
  // One mask missing: an error, or with skip_bad_views that camera left out.
  fs::remove(dir / "masks" / "cam02.pgm");
  ExpectHas(ErrorOf([&] { ReadSilhouetteSet(dir.string(), options); }),
            {"3 masks for 4 cameras", "1 of the cameras match no mask by name (camera #2 (cam02))"});
  // An extra mask makes the counts equal; the order would shift cam03's.
  fs::copy_file(dir / "masks" / "cam01.pgm", dir / "masks" / "cam04.pgm");  // no such camera
  ExpectHas(ErrorOf([&] { ReadSilhouetteSet(dir.string(), options); }),
            {"4 masks for 4 cameras", "in order camera #3 (cam03) would take cam04.pgm though cam03.pgm has its name"});
  options.skip_bad_views = true;
  const SilhouetteSet three = ReadSilhouetteSet(dir.string(), options);
  EXPECT_EQ(three.pairing, "by name stem");
  EXPECT_EQ(three.view_indices, (std::vector<int>{0, 1, 3}));
  ASSERT_EQ(three.skipped.size(), 1u);
  ExpectHas(three.skipped[0].reason, {"no mask of its name in " + options.masks});
}

TEST(SilhouetteSetMasks, NeitherStemsNorCountsMatchIsOneError) {
  const fs::path dir = Dir("ambiguous");
  const SphereViews views = MakeSphereViews(4);
  WriteSet(dir, views, /*images=*/false);
  fs::create_directories(dir / "masks");
  WriteMask((dir / "masks" / "cam00.png").string(), views.masks[0]);
  WriteMask((dir / "masks" / "a.png").string(), views.masks[1]);
  WriteMask((dir / "masks" / "b.png").string(), views.masks[2]);
  SilhouetteSetReadOptions options;
  options.masks = (dir / "masks").string();
  const std::string error = ErrorOf([&] { ReadSilhouetteSet(dir.string(), options); });
  ExpectHas(error, {options.masks + ": --masks: 3 masks for 4 cameras",
                    "3 of the cameras match no mask by name", "camera #1 (cam01)",
                    "camera #3 (cam03)", "by name stem", "in order"});
  EXPECT_EQ(error.find("camera #0 (cam00)"), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos);
  // Two masks with one stem (cam00.png and cam00.pgm) do not pair by stem;
  // with as many masks as cameras they pair by order.
  WriteMask((dir / "masks" / "cam00.pgm").string(), views.masks[0]);
  std::string pairing;
  const std::vector<size_t> pairs =
      PairMasks(views.cameras, ListMasks(options.masks), options.masks, &pairing);
  EXPECT_EQ(pairing, "by order");
  EXPECT_EQ(pairs, (std::vector<size_t>{0, 1, 2, 3}));
}

TEST(SilhouetteSetMasks, CamerasWithoutSizesTakeTheirMasks) {
  // A projection-matrix list (count, then name and P row-major): no sizes.
  const fs::path dir = Dir("sizes");
  const SphereViews views = MakeSphereViews(4);
  std::string list = "4\n";
  for (const Camera& camera : views.cameras.cameras) {
    const Eigen::Matrix<double, 3, 4> p = camera.ProjectionMatrix();
    list += "view_" + camera.name;
    char number[40];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        std::snprintf(number, sizeof(number), " %.17g", p(r, c));
        list += number;
      }
    }
    list += "\n";
  }
  const std::string cameras = (dir / "cameras.txt").string();
  testing_meshes::WriteFile(cameras, list);
  fs::create_directories(dir / "sil");
  for (size_t v = 0; v < 4; ++v) {
    WriteMask((dir / "sil" / ("mask" + std::to_string(v) + ".png")).string(), views.masks[v]);
  }
  SilhouetteSetReadOptions options;
  options.masks = (dir / "sil").string();
  const SilhouetteSet set = ReadSilhouetteSet(cameras, options);
  EXPECT_EQ(set.pairing, "by order");
  ASSERT_EQ(set.cameras.cameras.size(), 4u);
  for (size_t v = 0; v < 4; ++v) {
    const Camera& camera = set.cameras.cameras[v];
    EXPECT_EQ(camera.width, 160);
    EXPECT_EQ(camera.height, 120);
    // The decomposed camera projects as the rig's.
    const Eigen::Vector3d point(0.1, 1.0, -0.2);
    EXPECT_LT((camera.Project(point) - views.cameras.cameras[v].Project(point)).norm(), 1e-6);
    EXPECT_EQ(set.masks[v].pixels, views.masks[v].pixels);
  }
  // A mask whose size does not fit the camera (principal point far outside
  // a 2 x 2 image) is the camera's error, naming the mask's size.
  WriteMask((dir / "sil" / "mask2.png").string(), Mask(2, 2));
  ExpectHas(ErrorOf([&] { ReadSilhouetteSet(cameras, options); }),
            {cameras + ": camera #2 (view_cam02): with the size of its mask ", "(2x2)"});
  // --image-size gives the size instead; then the mask must have it.
  options.cameras.image_size = std::make_pair(160, 120);
  ExpectHas(ErrorOf([&] { ReadSilhouetteSet(cameras, options); }),
            {"camera #2 (view_cam02): image ", "mask2.png is 2x2 pixels but the camera's is 160x120"});
}

TEST(SilhouetteSetMasks, MasksBesideAListThatNamesPhotosArePairedByStem) {
  // A projection list naming the photos ("photo_00.jpg", not shipped), with
  // PGM masks "photo_00.pgm" beside it: read without --masks, by stem.
  const fs::path dir = Dir("beside");
  const SphereViews views = MakeSphereViews(4);
  std::string list = "4\n";
  for (size_t v = 0; v < 4; ++v) {
    const Eigen::Matrix<double, 3, 4> p = views.cameras.cameras[v].ProjectionMatrix();
    list += "photo_0" + std::to_string(v) + ".jpg";
    char number[40];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        std::snprintf(number, sizeof(number), " %.17g", p(r, c));
        list += number;
      }
    }
    list += "\n";
    // Written in reverse order, so that only the stems pair them.
    const size_t m = 3 - v;
    cv::imwrite((dir / ("photo_0" + std::to_string(m) + ".pgm")).string(),
                ToMat(views.masks[m]));
  }
  const std::string cameras = (dir / "list.txt").string();
  testing_meshes::WriteFile(cameras, list);
  const SilhouetteSet set = ReadSilhouetteSet(cameras, SilhouetteSetReadOptions());
  EXPECT_EQ(set.pairing, "by name stem beside the camera file");
  ASSERT_EQ(set.masks.size(), 4u);
  for (size_t v = 0; v < 4; ++v) {
    EXPECT_EQ(set.masks[v].pixels, views.masks[v].pixels) << v;
    EXPECT_EQ(fs::path(set.images[v]).filename(), "photo_0" + std::to_string(v) + ".pgm");
  }
  // A named image that is missing is replaced only by one of its own stem
  // in its own folder (cam01.png -> cam01.pgm), never by another name.
  {
    const fs::path named = Dir("beside_named");
    const std::string yaml = WriteSet(named, views, /*images=*/true);
    cv::imwrite((named / "cam01.pgm").string(), ToMat(views.masks[1]));
    fs::remove(named / "cam01.png");
    const SilhouetteSet set = ReadSilhouetteSet(yaml, SilhouetteSetReadOptions());
    EXPECT_EQ(set.pairing, "by name stem beside the camera file");
    EXPECT_EQ(fs::path(set.images[1]).filename(), "cam01.pgm");
    CameraSet renamed = views.cameras;
    renamed.cameras[2].image = "other.png";
    WriteCameraSet(yaml, renamed);
    ExpectHas(ErrorOf([&] { ReadSilhouetteSet(yaml, SilhouetteSetReadOptions()); }),
              {"camera #2 (cam02): image ", "other.png: no such file"});
  }
  // Two images of one stem beside it: not guessed, the camera's own error.
  cv::imwrite((dir / "photo_02.png").string(), ToMat(views.masks[2]));
  ExpectHas(ErrorOf([&] { ReadSilhouetteSet(cameras, SilhouetteSetReadOptions()); }),
            {cameras + ": camera #2 (photo_02.jpg): no image", "--masks"});
}

// ------------------------------------------------------------- formats

TEST(SilhouetteSetMasks, EveryFormatReadsToTheSameMask) {
  const fs::path dir = Dir("formats");
  const SphereViews views = MakeSphereViews(1);
  const Mask& truth = views.masks[0];
  ASSERT_GT(truth.CountForeground(), 1000);
  const cv::Mat binary = ToMat(truth);  // 0 / 255
  MaskReadOptions automatic;
  automatic.automatic_threshold = true;

  struct Case {
    std::string name;
    cv::Mat image;
    bool exact;
    bool alpha;
  };
  std::vector<Case> cases;
  cases.push_back({"grey8.png", binary, true, false});
  cv::Mat ones;
  binary.convertTo(ones, CV_8U, 1.0 / 255.0);  // 0 / 1
  cases.push_back({"ones.png", ones, true, false});
  cv::Mat deep;
  binary.convertTo(deep, CV_16U, 257.0);  // 0 / 65535
  cases.push_back({"grey16.png", deep, true, false});
  cases.push_back({"grey16.tif", deep, true, false});
  cases.push_back({"grey8.tif", binary, true, false});
  cases.push_back({"grey8.pgm", binary, true, false});
  cases.push_back({"grey8.bmp", binary, true, false});
  cv::Mat colour(binary.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  colour.setTo(cv::Scalar(0, 0, 255), binary);  // red on black
  cases.push_back({"colour.png", colour, true, false});
  cases.push_back({"colour.jpg", colour, false, false});
  cases.push_back({"grey8.jpg", binary, false, false});
  // BGRA: a grey photo everywhere, the subject in the alpha channel.
  cv::Mat bgra(binary.size(), CV_8UC4, cv::Scalar(90, 120, 200, 0));
  std::vector<cv::Mat> planes;
  cv::split(bgra, planes);
  planes[3] = binary.clone();
  cv::merge(planes, bgra);
  cases.push_back({"alpha.png", bgra, true, true});
  cv::Mat bgra16;
  bgra.convertTo(bgra16, CV_16U, 257.0);
  cases.push_back({"alpha16.png", bgra16, true, true});
  // An opaque alpha (constant) is no mask: the colour channels are.
  cv::Mat opaque;
  cv::cvtColor(colour, opaque, cv::COLOR_BGR2BGRA);
  cases.push_back({"opaque.png", opaque, true, false});

  for (const Case& c : cases) {
    const std::string path = (dir / c.name).string();
    ASSERT_TRUE(cv::imwrite(path, c.image)) << c.name;
    const ImageHeader header = CheckImageFile(path);
    EXPECT_EQ(header.width, truth.width) << c.name;
    EXPECT_EQ(header.height, truth.height) << c.name;
    MaskReadInfo info;
    const Mask mask = ReadMask(path, automatic, &info);
    ASSERT_EQ(mask.width, truth.width) << c.name;
    ASSERT_EQ(mask.height, truth.height) << c.name;
    EXPECT_EQ(info.alpha, c.alpha) << c.name;
    EXPECT_EQ(info.bits, c.image.depth() == CV_16U ? 16 : 8) << c.name;
    if (c.exact) {
      EXPECT_EQ(mask.pixels, truth.pixels) << c.name;
      EXPECT_EQ(info.source, "binary") << c.name;
      EXPECT_EQ(info.threshold, 0) << c.name;
    } else {
      // JPEG residue: not binary, so Otsu's threshold, which keeps all but
      // a few edge pixels.
      EXPECT_EQ(info.source, "otsu") << c.name;
      int64_t differ = 0;
      for (size_t i = 0; i < truth.pixels.size(); ++i) differ += mask.pixels[i] != truth.pixels[i];
      EXPECT_LT(differ, truth.CountForeground() / 100) << c.name;
    }
  }
  EXPECT_EQ(CheckImageFile((dir / "grey8.tif").string()).format, "TIFF");
  EXPECT_EQ(CheckImageFile((dir / "grey16.tif").string()).format, "TIFF");
  // A TIFF header lying about its directory is refused before decoding.
  testing_meshes::WriteFile((dir / "cut.tif").string(), std::string("II*\0\xff\xff\0\0", 8));
  ExpectHas(ErrorOf([&] { CheckImageFile((dir / "cut.tif").string()); }),
            {"cut.tif: a TIFF without its image size"});
}

TEST(SilhouetteSetMasks, OtsuSeparatesTheTwoLevelsOfASoftMask) {
  const fs::path dir = Dir("otsu");
  const SphereViews views = MakeSphereViews(1);
  const Mask& truth = views.masks[0];
  // Matting-like: background 8, subject 200, edges blurred.
  cv::Mat soft;
  ToMat(truth).convertTo(soft, CV_8U, 192.0 / 255.0, 8.0);
  cv::GaussianBlur(soft, soft, cv::Size(0, 0), 1.5);
  const std::string path = (dir / "soft.png").string();
  ASSERT_TRUE(cv::imwrite(path, soft));
  MaskReadOptions automatic;
  automatic.automatic_threshold = true;
  MaskReadInfo info;
  const Mask mask = ReadMask(path, automatic, &info);
  EXPECT_EQ(info.source, "otsu");
  EXPECT_GT(info.threshold, 8 + 20);
  EXPECT_LT(info.threshold, 200 - 20);
  int64_t differ = 0;
  for (size_t i = 0; i < truth.pixels.size(); ++i) differ += mask.pixels[i] != truth.pixels[i];
  EXPECT_LT(differ, truth.CountForeground() / 50);
  // The fixed default (0) takes the whole background: what --threshold was
  // needed for before.
  EXPECT_EQ(ReadMask(path).CountForeground(), static_cast<int64_t>(truth.pixels.size()));
  // 16 bits alike (the same levels, times 257).
  cv::Mat soft16;
  soft.convertTo(soft16, CV_16U, 257.0);
  const std::string deep = (dir / "soft16.png").string();
  ASSERT_TRUE(cv::imwrite(deep, soft16));
  MaskReadInfo deep_info;
  EXPECT_EQ(ReadMask(deep, automatic, &deep_info).pixels, mask.pixels);
  EXPECT_EQ(deep_info.threshold, info.threshold);
  EXPECT_EQ(deep_info.bits, 16);
  // A given threshold is used as it is, soft or not.
  MaskReadOptions given;
  given.threshold = 127;
  MaskReadInfo given_info;
  ReadMask(path, given, &given_info);
  EXPECT_EQ(given_info.source, "given");
  EXPECT_EQ(given_info.threshold, 127);

  // In a set: the summary names Otsu and the range.
  SphereViews three = MakeSphereViews(3);
  const fs::path set_dir = Dir("otsu_set");
  WriteSet(set_dir, three, /*images=*/false);
  for (size_t v = 0; v < 3; ++v) {
    cv::Mat level;
    ToMat(three.masks[v]).convertTo(level, CV_8U, (180.0 + 10 * v) / 255.0, 8.0);
    cv::imwrite((set_dir / three.cameras.cameras[v].image).string(), level);
  }
  SilhouetteSetReadOptions read;
  read.mask.automatic_threshold = true;
  const SilhouetteSet set = ReadSilhouetteSet(set_dir.string(), read);
  ASSERT_EQ(set.thresholds.size(), 3u);
  for (size_t v = 0; v < 3; ++v) {
    EXPECT_EQ(set.masks[v].pixels, three.masks[v].pixels) << v;
    EXPECT_EQ(set.thresholds[v].source, "otsu");
  }
  ExpectHas(ThresholdSummary(set), {"threshold: Otsu, ", " over 3 views"});
  read.mask.automatic_threshold = false;
  read.mask.threshold = 100;
  EXPECT_EQ(ThresholdSummary(ReadSilhouetteSet(set_dir.string(), read)),
            "threshold 100 (given)");
}

// ------------------------------------------------------------- bad views

TEST(SilhouetteSetBadViews, LeftOutAndRecordedWithSkipBadViews) {
  const fs::path dir = Dir("skip");
  const SphereViews views = MakeSphereViews(7);
  const std::string yaml = WriteSet(dir, views, /*images=*/true);
  const auto image = [&](int v) { return (dir / views.cameras.cameras[v].image).string(); };
  fs::remove(image(1));                                    // missing
  testing_meshes::WriteFile(image(2), "not a png at all");  // broken
  WriteMask(image(3), Mask(160, 120));                     // empty
  WriteMask(image(4), Mask(80, 60));                       // wrong size

  // Without the policy: the first bad view is the error, and names the flag.
  const std::string error = ErrorOf([&] { ReadSilhouetteSet(dir.string()); });
  ExpectHas(error, {yaml + ": camera #1 (cam01): image ", "no such file", "--skip-bad-views"});

  SilhouetteSetReadOptions skip;
  skip.skip_bad_views = true;
  const SilhouetteSet set = ReadSilhouetteSet(dir.string(), skip);
  EXPECT_EQ(set.num_cameras, 7);
  EXPECT_EQ(set.view_indices, (std::vector<int>{0, 5, 6}));
  ASSERT_EQ(set.masks.size(), 3u);
  ASSERT_EQ(set.cameras.cameras.size(), 3u);
  EXPECT_EQ(set.cameras.cameras[1].name, "cam05");
  EXPECT_EQ(set.masks[1].pixels, views.masks[5].pixels);
  ASSERT_EQ(set.skipped.size(), 4u);
  const std::vector<std::string> reasons = {"no such file", "not an image",
                                            "the silhouette is empty", "80x60"};
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(set.skipped[k].index, static_cast<int>(k + 1));
    EXPECT_EQ(set.skipped[k].name, views.cameras.cameras[k + 1].name);
    EXPECT_EQ(set.skipped[k].image, image(static_cast<int>(k + 1)));
    ExpectHas(set.skipped[k].reason, {reasons[k]});
  }
  const std::string warnings = SkippedViewWarnings(set.camera_file, set.skipped);
  ExpectHas(warnings, {"warning: " + yaml + ": camera #3 (cam03): image ",
                       "empty", "; view left out\n"});
  EXPECT_EQ(std::count(warnings.begin(), warnings.end(), '\n'), 4);

  // Erosion that leaves a view empty makes it a bad view too.
  skip.erode_pixels = 200;
  ExpectHas(ErrorOf([&] { ReadSilhouetteSet(dir.string(), skip); }),
            {yaml + ": only 0 of 7 views left after leaving 7 out", "--erode 200",
             "at least 3 are needed"});
  skip.erode_pixels = 0;

  // Below 3 views left: one error naming each view left out.
  fs::remove(image(6));
  const std::string few = ErrorOf([&] { ReadSilhouetteSet(dir.string(), skip); });
  ExpectHas(few, {yaml + ": only 2 of 7 views left after leaving 5 out", "#1 (cam01)",
                  "#6 (cam06)", "at least 3 are needed"});
  EXPECT_EQ(few.find('\n'), std::string::npos);
}

TEST(SilhouetteSetBadViews, AViewWhoseConeMissesTheOthersIsLeftOut) {
  const fs::path dir = Dir("cones");
  SphereViews views = MakeSphereViews(6);
  // View 2's silhouette 55 pixels to the right of where the sphere is
  // (about 1.2 sphere diameters at its distance): a wrong camera.
  Mask shifted(160, 120);
  for (int y = 0; y < 120; ++y) {
    for (int x = 0; x + 55 < 160; ++x) shifted.Set(x + 55, y, views.masks[2].IsForeground(x, y));
  }
  ASSERT_EQ(shifted.CountForeground(), views.masks[2].CountForeground());
  views.masks[2] = shifted;
  const std::string yaml = WriteSet(dir, views, /*images=*/true);
  SilhouetteSet set = ReadSilhouetteSet(dir.string());
  SilhouetteSet strict = set;
  ExpectHas(ErrorOf([&] { LeaveOutViewsOutsideTheOthersCones(&strict, HullOptions(), false); }),
            {yaml + ": camera #2 (cam02): its silhouette's cone", "poseinit cameras check",
             "--skip-bad-views"});
  LeaveOutViewsOutsideTheOthersCones(&set, HullOptions(), true);
  EXPECT_EQ(set.view_indices, (std::vector<int>{0, 1, 3, 4, 5}));
  ASSERT_EQ(set.skipped.size(), 1u);
  EXPECT_EQ(set.skipped[0].index, 2);
  ExpectHas(set.skipped[0].reason, {"cone"});
  EXPECT_GT(CarveVisualHull(set.cameras, set.masks).num_occupied, 0);
  // A set whose cones all agree is left as it is.
  SilhouetteSet good = ReadSilhouetteSet(WriteSet(Dir("cones_good"), MakeSphereViews(6), true));
  LeaveOutViewsOutsideTheOthersCones(&good, HullOptions(), true);
  EXPECT_TRUE(good.skipped.empty());
  EXPECT_EQ(good.masks.size(), 6u);
}

TEST(SilhouetteSetBadViews, DilateThenErodeAsTheCommandsDo) {
  const fs::path dir = Dir("clean");
  const SphereViews views = MakeSphereViews(3);
  WriteSet(dir, views, /*images=*/true);
  SilhouetteSetReadOptions read;
  read.dilate_pixels = 3;
  read.erode_pixels = 2;
  const SilhouetteSet set = ReadSilhouetteSet(dir.string(), read);
  for (size_t v = 0; v < 3; ++v) {
    SilhouetteNoiseOptions grow, shrink;
    grow.dilate_pixels = 3;
    shrink.erode_pixels = 2;
    const Mask expected = AddSilhouetteNoise(AddSilhouetteNoise(views.masks[v], grow), shrink);
    EXPECT_EQ(set.masks[v].pixels, expected.pixels) << v;
    EXPECT_GT(set.masks[v].CountForeground(), views.masks[v].CountForeground()) << v;
  }
  read.dilate_pixels = 1001;
  ExpectHas(ErrorOf([&] { ReadSilhouetteSet(dir.string(), read); }), {"dilate_pixels"});
}

}  // namespace
}  // namespace poseinit

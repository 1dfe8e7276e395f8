// Copyright poseinit authors. Hostile and extreme inputs to the camera, image
// and mesh readers, crafted by hand in each test: every one is refused with a
// message that names the file, the element and the problem, and none makes a
// reader do more work than the file's size warrants (checked by limits and
// counts, not by time).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "poseinit/visualhull/camera.h"
#include "poseinit/visualhull/camera_io.h"
#include "poseinit/visualhull/hull.h"
#include "poseinit/visualhull/mesh_io.h"
#include "poseinit/visualhull/silhouette.h"
#include "poseinit/visualhull/silhouette_set.h"
#include "test_util.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;
using testing_util::ErrorOf;

fs::path Dir(const std::string& name) {
  return testing_util::TestDir("poseinit_limits_", name, /*fresh=*/true);
}

std::string Write(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
  return path.string();
}

void ExpectHas(const std::string& message, const std::vector<std::string>& parts) {
  for (const std::string& part : parts) {
    EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
  }
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_EQ(message.find("OpenCV("), std::string::npos) << message;
  EXPECT_EQ(message.find("persistence"), std::string::npos) << message;
}

// One camera, 640x480, looking at the origin from z = -5 (as text, so that a
// test can break one field of it).
std::string CameraYaml(const std::string& width = "640", const std::string& k = "500, 0, 319.5, 0, 500, 239.5, 0, 0, 1",
                       const std::string& r = "1, 0, 0, 0, 1, 0, 0, 0, 1",
                       const std::string& image = "cam0.png") {
  return "schema_version: 1\ncameras:\n  - name: cam0\n    image: \"" + image +
         "\"\n    width: " + width + "\n    height: 480\n    K: [" + k + "]\n    R: [" + r +
         "]\n    t: [0, 0, 5]\n";
}

// ---------------------------------------------------------------------------
// Camera files.

TEST(CameraFileLimits, DeeplyNestedYamlIsRefusedBeforeOpenCvParsesIt) {
  const fs::path dir = Dir("deep_yaml");
  // 200000 nested flow sequences: OpenCV's recursive parser overflowed the
  // stack on these.
  const std::string flow =
      Write(dir / "flow.yaml", "%YAML:1.0\ncameras: " + std::string(200000, '[') +
                                   std::string(200000, ']') + "\n");
  ExpectHas(ErrorOf([&] { ReadCameraSet(flow); }), {flow + ": line 2: ", "nested more than 64"});
  std::string dashes = "%YAML:1.0\ncameras: ";
  for (int i = 0; i < 100000; ++i) dashes += "- ";
  const std::string seq = Write(dir / "dashes.yaml", dashes + "\n");
  ExpectHas(ErrorOf([&] { ReadCameraSet(seq); }), {seq + ": line 2: ", "nested more than 64"});
  std::string block = "%YAML:1.0\ncameras:\n";
  for (int i = 1; i <= 100; ++i) block += std::string(i, ' ') + "-\n";
  const std::string indented = Write(dir / "block.yaml", block);
  ExpectHas(ErrorOf([&] { ReadCameraSet(indented); }), {indented + ": line ", "nested more than 64"});
  std::string xml = "<?xml version=\"1.0\"?>\n<opencv_storage>\n";
  for (int i = 0; i < 100000; ++i) xml += "<a>";
  const std::string deep_xml = Write(dir / "deep.xml", xml + "\n");
  ExpectHas(ErrorOf([&] { ReadCameraSet(deep_xml); }), {deep_xml + ": line 3: ", "nested more than 64"});
}

TEST(CameraFileLimits, EmptyBinaryAndMalformedFilesSayWhatIsWrong) {
  const fs::path dir = Dir("bad_yaml");
  const std::string empty = Write(dir / "empty.yaml", "");
  ExpectHas(ErrorOf([&] { ReadCameraSet(empty); }), {empty + ": ", "empty file"});
  std::string binary = "%YAML:1.0\n";
  for (int i = 0; i < 256; ++i) binary += static_cast<char>(i);
  const std::string bin = Write(dir / "bin.yaml", binary);
  ExpectHas(ErrorOf([&] { ReadCameraSet(bin); }), {bin + ": ", "not a text file"});
  const std::string broken =
      Write(dir / "broken.yaml", "%YAML:1.0\nschema_version: 1\ncameras: [1 2]\n");
  ExpectHas(ErrorOf([&] { ReadCameraSet(broken); }),
            {broken + ": malformed camera file: line 3: Missing , between the elements"});
  // Inputs on which OpenCV's YAML parser never returned or allocated tens
  // of gigabytes (found by tests/fuzz, minimised), refused before it sees
  // them.
  const std::string unclosed =
      Write(dir / "unclosed.yaml", "%YAML:1.0\nschema_version: 1\ncameras:\n  - width: [\n");
  ExpectHas(ErrorOf([&] { ReadCameraSet(unclosed); }),
            {unclosed + ": line 4: a '[' that is never closed"});
  const std::string closes_nothing =
      Write(dir / "closes.yaml", "%YAML:1.0\ncameras:\n  data: [ -4.99 ]\n0 ]\n");
  ExpectHas(ErrorOf([&] { ReadCameraSet(closes_nothing); }), {"line 4: a ']' that closes no '['"});
  const std::string directive =
      Write(dir / "directive.yaml", "%Y!!opecols: 3\n \n        data: [ -4.9e+00 ]\n0 ]\n");
  ExpectHas(ErrorOf([&] { ReadCameraSet(directive); }),
            {"line 1: '%Y!!opecols: 3' is not the %YAML:1.0 directive"});
  const std::string binary_tag = Write(
      dir / "binary.yaml", "%YAML:1.0\ncameras:\n  - distortion: [0.01, 40, 0, !!binary  R: [0]]\n");
  ExpectHas(ErrorOf([&] { ReadCameraSet(binary_tag); }),
            {"line 3: the YAML tag '!!binary' is not one a camera file uses"});
  const std::string dedent = Write(
      dir / "dedent.yaml", "%YAML:1.0\n---\n# x\n      image: \"cam01.png\"\n      width: 640\n   -\n");
  ExpectHas(ErrorOf([&] { ReadCameraSet(dedent); }),
            {"line 6: indented less than line 4, the document's first"});
  const std::string huge_matrix = Write(
      dir / "huge.yaml",
      "%YAML:1.0\nschema_version: 1\ncameras:\n  - name: c\n    width: 640\n    height: 480\n"
      "    K: !!opencv-matrix\n      rows: [ 100000, 1 ]\n      cols: 100000\n      dt: d\n"
      "      data: [ 1 ]\n");
  ExpectHas(ErrorOf([&] { ReadCameraSet(huge_matrix); }),
            {"K: an opencv-matrix needs integer rows and cols"});
  const std::string mid_token_tag = Write(
      dir / "midtag.yaml", "%YAML:1.0\ncameras:\n  - image: ight:!!binary K: [500, 0]\n");
  ExpectHas(ErrorOf([&] { ReadCameraSet(mid_token_tag); }),
            {"line 3: the YAML tag 'ight:!!binary' is not one a camera file uses"});
  // XML that stops inside a tag (OpenCV's parser read past the end).
  const std::string cut_xml = Write(
      dir / "cut.xml", "<?xml version=\"1.0\"?>\n<opencv_storage>\n<cameras>\n  <_>\n    <R type_id=");
  ExpectHas(ErrorOf([&] { ReadCameraSet(cut_xml); }),
            {cut_xml + ": line 5: a malformed attribute in <R>"});
  const std::string unclosed_xml = Write(
      dir / "open.xml", "<?xml version=\"1.0\"?>\n<opencv_storage>\n<cameras>\n</opencv_storage>\n");
  ExpectHas(ErrorOf([&] { ReadCameraSet(unclosed_xml); }),
            {"line 4: </opencv_storage> closes <cameras>"});
  // A text that passes the checks above but on which OpenCV's YAML parser
  // never returns (found by fuzzing): parsed first in a child process that
  // is given 5 s.
  const std::string hang = Write(dir / "hang.yaml", std::string("\x25\x59\x41\x4d\x4c\x3a\x31\x2e\x30\x0a\x2d\x2d\x2d\x25\x59\x41\x4d\x4c\x3a\x31\x2e\x30\x0a\x2d\x2d\x2d\x0a\x23\x20\x70\x6f\x73\x65\x69\x6e\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x23\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\x80\xff\xff\xff\xff\xff\xff\xff\xff\x80\x80\x80\x80\x80\x80\x69\x74\x20\x63\x61\x25\x59\x41\x4d\x4c\x3a\x30\x2e\x30\x0a\x2d\xf0\x2d\x2d\x0a\x23\x20\x23\x20\x70\x69\x78\x65\x0a\x23\x20\x70\x6f\x73\x65\x69\x6e\x69\x0a\x2d\x2d\x2d\x0a\x23\x20\x23\x20\x70\x69\x78\x65\x6c\x20\x2a\x30\x2c\x20\x30\x29\x20\x69\x73\x20\x74\x68\x65\x20\x20\x61\x6c\x6f\x6e\x67\x20\x2b\x7a\x2c\x20\x69\x6d\x61\x3d\x20\x5b\x67\x65\x20\x66\x78\x20\x34\x78", 201));
  ExpectHas(ErrorOf([&] { ReadCameraSet(hang); }),
            {hang + ": malformed camera file: OpenCV's parser did not finish in 5 s"});
  const std::string big_matrix = Write(
      dir / "big.yaml",
      "%YAML:1.0\nschema_version: 1\ncameras:\n  - name: c\n    width: 640\n    height: 480\n"
      "    K: !!opencv-matrix\n      rows: 100000\n      cols: 100000\n      dt: d\n"
      "      data: [ 1 ]\n");
  ExpectHas(ErrorOf([&] { ReadCameraSet(big_matrix); }),
            {"K: a 100000x100000 opencv-matrix; a camera's matrices are at most 16 a side"});
  const std::string folder = (dir / "sub.yaml").string();
  fs::create_directories(folder);
  ExpectHas(ErrorOf([&] { ReadCameraSet(folder); }), {folder + ": ", "not a regular file"});
}

TEST(CameraFileLimits, TheYamlDirectiveMayBeMissing) {
  const fs::path dir = Dir("no_directive");
  const std::string path = Write(dir / "cams.yaml", CameraYaml());
  const CameraSet set = ReadCameraSet(path);
  ASSERT_EQ(set.cameras.size(), 1u);
  EXPECT_EQ(set.cameras[0].fx, 500);
  EXPECT_EQ(set.cameras[0].width, 640);
  // With a UTF-8 byte order mark, with and without the directive.
  const std::string bom = Write(dir / "bom.yaml", "\xEF\xBB\xBF" + CameraYaml());
  EXPECT_EQ(ReadCameraSet(bom).cameras.size(), 1u);
  const std::string both = Write(dir / "both.yaml", "\xEF\xBB\xBF%YAML:1.0\n" + CameraYaml());
  EXPECT_EQ(ReadCameraSet(both).cameras.size(), 1u);
}

TEST(CameraFileLimits, HugeIntegersAreReportedNotTruncated) {
  const fs::path dir = Dir("huge_int");
  const std::string path = Write(dir / "cams.yaml", CameraYaml("99999999999"));
  const std::string message = ErrorOf([&] { ReadCameraSet(path); });
  ExpectHas(message, {path + ": camera #0 (cam0): width: 99999999999 is out of range"});
  EXPECT_EQ(message.find("1215752191"), std::string::npos) << message;
  const std::string text = Write(dir / "cams.txt", "cam0 99999999999 480\n500 0 320 0\n0 500 240 0\n0 0 1 5\n");
  ExpectHas(ErrorOf([&] { ReadCameraSet(text); }),
            {text + ": camera #0 (cam0), line 1: width 99999999999 is out of range"});
}

TEST(CameraFileLimits, AbsurdCamerasNameTheCameraAndTheProblem) {
  const fs::path dir = Dir("absurd");
  struct Case {
    std::string name, yaml, problem;
  };
  const std::vector<Case> cases = {
      {"huge_k", CameraYaml("640", "1e12, 0, 319.5, 0, 1e12, 239.5, 0, 0, 1"), "focal lengths"},
      {"tiny_k", CameraYaml("640", "1e-9, 0, 319.5, 0, 1e-9, 239.5, 0, 0, 1"), "focal lengths"},
      {"far_pp", CameraYaml("640", "500, 0, 1e7, 0, 500, 239.5, 0, 0, 1"), "principal point"},
      {"zero_w", CameraYaml("0"), "image size 0x480 is not positive"},
      {"neg_w", CameraYaml("-5"), "image size -5x480 is not positive"},
      {"big_w", CameraYaml("200000"), "too large"},
      {"nan_k", CameraYaml("640", "500, 0, .nan, 0, 500, 239.5, 0, 0, 1"), "K"},
      {"not_rotation", CameraYaml("640", "500, 0, 319.5, 0, 500, 239.5, 0, 0, 1", "2, 0, 0, 0, 1, 0, 0, 0, 1"),
       "R is not a rotation"},
  };
  for (const Case& c : cases) {
    const std::string path = Write(dir / (c.name + ".yaml"), c.yaml);
    ExpectHas(ErrorOf([&] { ReadCameraSet(path); }), {path + ": camera #0 (cam0): ", c.problem});
  }
}

TEST(CameraFileLimits, MiddleburyLiesAndGapsAreClear) {
  const fs::path dir = Dir("middlebury");
  const std::string line = "cam0.png 500 0 320 0 500 240 0 0 1 1 0 0 0 1 0 0 0 1 0 0 5\n";
  const std::string count = Write(dir / "count_par.txt", "1000000000000\n" + line);
  ExpectHas(ErrorOf([&] { ReadCameraSet(count); }),
            {count + ": line 1: declares 1000000000000 cameras but has 1"});
  const std::string nan = Write(dir / "nan_par.txt",
                                "1\ncam0.png 500 0 320 0 nan 240 0 0 1 1 0 0 0 1 0 0 0 1 0 0 5\n");
  ExpectHas(ErrorOf([&] { ReadCameraSet(nan); }),
            {nan + ": camera #0 (cam0.png), line 2: k22 'nan' is not a finite number"});
  const std::string missing =
      Write(dir / "missing_par.txt", "1\ncam0.png 500 0 320 0 500 240 0 0 1 1 0 0 0 1 0 0 0 1 0 0\n");
  ExpectHas(ErrorOf([&] { ReadCameraSet(missing); }), {missing + ": camera #0 (cam0.png), line 2: 21 fields"});
}

// ---------------------------------------------------------------------------
// Images.

// A PNG of the given declared size with one chunk of (too little) data.
std::string PngHeader(uint32_t width, uint32_t height, bool complete = true) {
  std::string png = "\x89PNG\r\n\x1a\n";
  const auto be = [&png](uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) png += static_cast<char>((v >> s) & 0xFF);
  };
  be(13);
  png += "IHDR";
  be(width);
  be(height);
  png += std::string("\x08\x00\x00\x00\x00", 5);
  be(0);  // CRC, not checked here
  if (!complete) return png;
  be(0);
  png += "IDAT";
  be(0);
  be(0);
  png += "IEND";
  be(0);
  return png;
}

TEST(ImageLimits, CheckImageFileRefusesWhatIsNotARegularImage) {
  const fs::path dir = Dir("images");
  const std::string folder = (dir / "folder.png").string();
  fs::create_directories(folder);
  ExpectHas(ErrorOf([&] { CheckImageFile(folder); }), {folder + ": a folder"});
  const std::string fifo = (dir / "fifo.png").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // Would block forever if it were opened.
  ExpectHas(ErrorOf([&] { CheckImageFile(fifo); }), {fifo + ": not a regular file"});
  ExpectHas(ErrorOf([&] { CheckImageFile("/dev/zero"); }), {"/dev/zero: not a regular file"});
  const std::string missing = (dir / "missing.png").string();
  ExpectHas(ErrorOf([&] { CheckImageFile(missing); }), {missing + ": no such file"});
  const std::string text = Write(dir / "notes.png", "hello, not an image\n");
  ExpectHas(ErrorOf([&] { CheckImageFile(text); }), {text + ": not an image file"});
  const std::string empty = Write(dir / "empty.png", "");
  ExpectHas(ErrorOf([&] { CheckImageFile(empty); }), {empty + ": an empty file"});
}

TEST(ImageLimits, HugeHeadersAreRefusedBeforeDecoding) {
  const fs::path dir = Dir("huge_images");
  const std::string png = Write(dir / "huge.png", PngHeader(100000, 100000));
  ExpectHas(ErrorOf([&] { CheckImageFile(png); }),
            {png + ": the PNG header declares 100000x100000 pixels", "--max-image-pixels"});
  // Within a raised limit the header passes.
  EXPECT_EQ(CheckImageFile(png, int64_t{20000000000}).width, 100000);
  const std::string zero = Write(dir / "zero.png", PngHeader(0, 480));
  ExpectHas(ErrorOf([&] { CheckImageFile(zero); }), {zero + ": the PNG header declares a size of 0x480"});
  const std::string cut = Write(dir / "cut.png", PngHeader(640, 480, /*complete=*/false));
  ExpectHas(ErrorOf([&] { CheckImageFile(cut); }), {cut + ": a truncated or damaged PNG"});
  const std::string pgm = Write(dir / "big.pgm", "P5\n# comment\n90000 90000\n255\n");
  ExpectHas(ErrorOf([&] { CheckImageFile(pgm); }), {pgm + ": the PNM header declares 90000x90000"});
  std::string bmp = "BM" + std::string(24, '\0');
  bmp[18] = '\x40', bmp[19] = '\x42', bmp[20] = '\x0f';  // width 1000000
  bmp[22] = '\x40', bmp[23] = '\x42', bmp[24] = '\x0f';
  const std::string bmp_path = Write(dir / "big.bmp", bmp);
  ExpectHas(ErrorOf([&] { CheckImageFile(bmp_path); }), {bmp_path + ": the BMP header declares 1000000x1000000"});
}

// A silhouette set of one camera whose image is `image` (written by the test).
std::string OneCameraSet(const fs::path& dir, const std::string& image) {
  return Write(dir / "cameras.yaml", CameraYaml("640", "500, 0, 319.5, 0, 500, 239.5, 0, 0, 1",
                                                "1, 0, 0, 0, 1, 0, 0, 0, 1", image));
}

TEST(ImageLimits, SilhouetteSetErrorsNameTheCameraAndTheImage) {
  const fs::path dir = Dir("set_images");
  const std::string yaml = OneCameraSet(dir, "cam0.png");
  Write(dir / "cam0.png", PngHeader(320, 240));
  ExpectHas(ErrorOf([&] { ReadSilhouetteSet(yaml); }),
            {yaml + ": camera #0 (cam0): image ", "cam0.png is 320x240 pixels but the camera's is 640x480"});
  Write(dir / "cam0.png", PngHeader(100000, 100000));
  ExpectHas(ErrorOf([&] { ReadSilhouetteSet(yaml); }),
            {yaml + ": camera #0 (cam0): image ", "100000x100000", "--max-image-pixels"});
  fs::remove(dir / "cam0.png");
  ASSERT_EQ(::mkfifo((dir / "cam0.png").c_str(), 0600), 0);
  ExpectHas(ErrorOf([&] { ReadSilhouetteSet(yaml); }),
            {yaml + ": camera #0 (cam0): image ", "not a regular file"});
  const std::string zero = OneCameraSet(dir, "/dev/zero");
  ExpectHas(ErrorOf([&] { ReadSilhouetteSet(zero); }), {"camera #0 (cam0): image /dev/zero: not a regular file"});
}

TEST(ImageLimits, ConfineRefusesImagesOutsideTheCameraFilesFolder) {
  const fs::path dir = Dir("confine");
  fs::create_directories(dir / "set" / "views");
  Write(dir / "outside.png", PngHeader(640, 480));
  fs::create_symlink(dir / "outside.png", dir / "set" / "link.png");
  SilhouetteSetReadOptions confined;
  confined.confine_to_folder = true;
  for (const std::string image :
       {"../../../../../../../../etc/passwd", "/etc/shadow", "../outside.png", "link.png"}) {
    const std::string yaml = OneCameraSet(dir / "set", image);
    ExpectHas(ErrorOf([&] { ReadSilhouetteSet(yaml, confined); }),
              {yaml + ": camera #0 (cam0): image " + image, "outside the camera file's folder",
               "--confine"});
    ExpectHas(ErrorOf([&] { SilhouetteSetImages((dir / "set").string(), confined); }),
              {"outside the camera file's folder"});
  }
  // Inside the folder (a sub-folder, "." and "..' that come back) is fine.
  const std::string yaml = OneCameraSet(dir / "set", "views/../views/cam0.png");
  const std::vector<std::string> paths = SilhouetteSetImages(yaml, confined);
  ASSERT_EQ(paths.size(), 1u);
  // Without confine_to_folder the outside path is read (and fails only as an image).
  const std::string outside = OneCameraSet(dir / "set", "../outside.png");
  SilhouetteSetReadOptions open;
  EXPECT_EQ(SilhouetteSetImages(outside, open).size(), 1u);
}

// ---------------------------------------------------------------------------
// The hull's grid.

TEST(HullLimits, MaxVoxelsIsCheckedAndRefusesAGridBeforeAllocatingIt) {
  HullOptions options;
  EXPECT_TRUE(options.Check());
  options.max_voxels = 10;
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("max_voxels"), std::string::npos) << why;

  // A sphere seen by four cameras, carved with a voxel far finer than the
  // limit allows: refused, naming the option.
  CameraSet cameras;
  std::vector<Mask> masks;
  for (int v = 0; v < 4; ++v) {
    Camera camera;
    camera.name = "cam" + std::to_string(v);
    camera.width = 200;
    camera.height = 200;
    camera.fx = camera.fy = 200;
    camera.cx = camera.cy = 99.5;
    const double angle = v * 3.14159265358979 / 4;
    Eigen::Matrix3d r;
    r << std::cos(angle), 0, -std::sin(angle), 0, 1, 0, std::sin(angle), 0, std::cos(angle);
    camera.camera_from_world_rotation = r;
    camera.camera_from_world_translation = Eigen::Vector3d(0, 0, 5);
    cameras.cameras.push_back(camera);
    Mask mask(200, 200);
    for (int y = 0; y < 200; ++y) {
      for (int x = 0; x < 200; ++x) {
        if ((x - 99.5) * (x - 99.5) + (y - 99.5) * (y - 99.5) < 40 * 40) mask.Set(x, y, true);
      }
    }
    masks.push_back(mask);
  }
  HullOptions fine;
  fine.voxel_size = 0.001;  // a cube of about 2 m: 8e9 voxels
  fine.max_voxels = 1000000;
  ExpectHas(ErrorOf([&] { CarveVisualHull(cameras, masks, fine); }),
            {"is too large", "more than 1000000", "--max-voxels"});
  HullOptions coarse;
  coarse.resolution = 32;
  coarse.extract_surface = false;
  EXPECT_GT(CarveVisualHull(cameras, masks, coarse).num_occupied, 0);
}

// ---------------------------------------------------------------------------
// Meshes.

TEST(MeshLimits, LyingHeadersFailAtOnceNamingTheCounts) {
  const fs::path dir = Dir("lying_meshes");
  const std::string tri = "0 0 0\n1 0 0\n0 1 0\n";
  const std::string off = Write(dir / "lie.off", "OFF\n1000000 1 0\n" + tri + "3 0 1 2\n");
  ExpectHas(ErrorOf([&] { ReadMesh(off); }),
            {off + ": line 2: declares 1000000 vertices and 1 faces", "but the file has"});
  const std::string off_huge = Write(dir / "huge.off", "OFF\n1000000000 1 0\n" + tri + "3 0 1 2\n");
  ExpectHas(ErrorOf([&] { ReadMesh(off_huge); }), {off_huge + ": line 2: declares 1000000000 vertices", "--max-mesh-vertices"});
  const std::string ply_header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                 "property float y\nproperty float z\nelement face 1\n"
                                 "property list uchar int vertex_indices\n";
  const std::string no_end = Write(dir / "no_end.ply", ply_header + tri + "3 0 1 2\n");
  ExpectHas(ErrorOf([&] { ReadMesh(no_end); }), {no_end + ": header line 9: not a PLY header line ('0 0 0')"});
  // A list count past int64's range (its message once converted it to an
  // integer: undefined behaviour, found by fuzzing).
  const std::string huge_list = Write(
      dir / "huge_list.ply",
      ply_header + "end_header\n" + tri + "38888888888888888888888888888 2 7 6\n");
  ExpectHas(ErrorOf([&] { ReadMesh(huge_list); }),
            {huge_list + ": ", "a list of 3.88889e+28 entries, more than the file holds"});
  const std::string no_end_at_all = Write(dir / "cut.ply", ply_header);
  ExpectHas(ErrorOf([&] { ReadMesh(no_end_at_all); }), {no_end_at_all + ": the header has no end_header"});
  const std::string garbage = Write(dir / "garbage.ply", "ply\nformat ascii 1.0\n\x01\x02 junk\nend_header\n");
  ExpectHas(ErrorOf([&] { ReadMesh(garbage); }), {garbage + ": header line 3: not a PLY header line ('?? junk')"});
  const std::string binary = Write(
      dir / "lie_binary.ply",
      "ply\nformat binary_little_endian 1.0\nelement vertex 3000000\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\nproperty list uchar int "
      "vertex_indices\nend_header\n" + std::string(40, '\0'));
  ExpectHas(ErrorOf([&] { ReadMesh(binary); }),
            {binary + ": the header declares 3000000 vertex, 1 face, which need at least 36000001 bytes"});
  const std::string huge = Write(dir / "huge.ply",
                                 "ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\n"
                                 "property float x\nproperty float y\nproperty float z\nend_header\n");
  ExpectHas(ErrorOf([&] { ReadMesh(huge); }), {huge + ": the header declares 2000000000 vertices", "--max-mesh-vertices"});
  std::string stl(80, 's');
  stl += std::string("\x00\x28\x6b\xee", 4);  // 4000000000 triangles
  stl += std::string(50, '\0');
  const std::string stl_path = Write(dir / "lie.stl", stl);
  ExpectHas(ErrorOf([&] { ReadMesh(stl_path); }),
            {stl_path + ": the binary STL header declares 4000000000 triangles", "the file has 134"});
}

TEST(MeshLimits, NonFiniteCoordinatesAndBadFacesNameTheLine) {
  const fs::path dir = Dir("bad_meshes");
  const std::string obj = Write(dir / "nan.obj", "v 0 0 0\nv nan nan nan\nv 0 1 0\nf 1 2 3\n");
  ExpectHas(ErrorOf([&] { ReadMesh(obj); }), {obj + ": line 2: vertex coordinate 'nan' is not a finite number"});
  const std::string inf = Write(dir / "inf.off", "OFF\n3 1 0\n0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n");
  ExpectHas(ErrorOf([&] { ReadMesh(inf); }), {inf + ": line 4: vertex coordinate 'inf' is not a finite number"});
  const std::string range = Write(dir / "range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 2000000000\n");
  ExpectHas(ErrorOf([&] { ReadMesh(range); }), {range + ": line 4: face 0 refers to vertex 1999999999 of 3"});
  const std::string off_range = Write(dir / "range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  ExpectHas(ErrorOf([&] { ReadMesh(off_range); }), {off_range + ": line 6: face 0 refers to vertex 7 of 3"});
  const std::string short_off = Write(dir / "short.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  ExpectHas(ErrorOf([&] { ReadMesh(short_off); }), {short_off + ": the file ends after 1 of the 2 faces"});
}

TEST(MeshLimits, TheLimitsAreOptions) {
  const fs::path dir = Dir("mesh_options");
  const std::string obj = Write(dir / "quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  MeshReadOptions options;
  options.max_vertices = 3;
  ExpectHas(ErrorOf([&] { ReadMesh(obj, options); }), {obj + ": line 4: more than 3 vertices", "--max-mesh-vertices"});
  options = MeshReadOptions();
  options.max_faces = 1;
  ExpectHas(ErrorOf([&] { ReadMesh(obj, options); }), {obj + ": line 5: more than 1 triangles", "--max-mesh-faces"});
  EXPECT_EQ(ReadMesh(obj).NumFaces(), 2);
}

TEST(MeshLimits, BinaryAndAsciiFormatsStillRead) {
  const fs::path dir = Dir("good_meshes");
  // A tetrahedron in each format, written by hand.
  const std::string v = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
  const std::string f = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  const std::string off = Write(dir / "t.off", "OFF\n# four\n4 4 6\n" + v + f);
  EXPECT_EQ(ReadMesh(off).NumFaces(), 4);
  const std::string ply = Write(dir / "t.ply",
                                "ply\nformat ascii 1.0\ncomment x\nelement vertex 4\nproperty float x\n"
                                "property float y\nproperty float z\nproperty uchar red\nelement face 4\n"
                                "property list uchar int vertex_indices\nend_header\n"
                                "0 0 0 1\n1 0 0 2\n0 1 0 3\n0 0 1 4\n" + f);
  const TriangleMesh from_ply = ReadMesh(ply);
  EXPECT_EQ(from_ply.NumVertices(), 4);
  EXPECT_EQ(from_ply.faces.row(3), Eigen::RowVector3i(1, 2, 3));
  // Binary big-endian PLY: vertex 1 is (1, 0, 0) as big-endian floats.
  std::string body;
  const auto be_float = [&body](float value) {
    uint32_t bits;
    std::memcpy(&bits, &value, 4);
    for (int s = 24; s >= 0; s -= 8) body += static_cast<char>((bits >> s) & 0xFF);
  };
  const float points[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (const auto& p : points) {
    for (const float c : p) be_float(c);
  }
  const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (const auto& face : faces) {
    body += '\x03';
    for (const int i : face) {
      for (int s = 24; s >= 0; s -= 8) body += static_cast<char>((i >> s) & 0xFF);
    }
  }
  const std::string big = Write(dir / "big_endian.ply",
                                "ply\nformat binary_big_endian 1.0\nelement vertex 4\nproperty float x\n"
                                "property float y\nproperty float z\nelement face 4\n"
                                "property list uchar int vertex_indices\nend_header\n" + body);
  const TriangleMesh from_big = ReadMesh(big);
  ASSERT_EQ(from_big.NumVertices(), 4);
  EXPECT_EQ(from_big.vertices.row(1), Eigen::RowVector3d(1, 0, 0));
  EXPECT_EQ(from_big.faces.row(0), Eigen::RowVector3i(0, 2, 1));
  // ASCII STL: the shared corners become 4 vertices.
  std::string stl = "solid t\n";
  for (const auto& face : faces) {
    stl += "facet normal 0 0 0\nouter loop\n";
    for (const int i : face) {
      stl += "vertex " + std::to_string(points[i][0]) + " " + std::to_string(points[i][1]) + " " +
             std::to_string(points[i][2]) + "\n";
    }
    stl += "endloop\nendfacet\n";
  }
  const std::string stl_path = Write(dir / "t.stl", stl + "endsolid t\n");
  const TriangleMesh from_stl = ReadMesh(stl_path);
  EXPECT_EQ(from_stl.NumVertices(), 4);
  EXPECT_EQ(from_stl.NumFaces(), 4);
}

}  // namespace
}  // namespace poseinit

// Copyright poseinit authors. One subject rendered through one rig, its
// cameras written in every format poseinit reads (by this test's own
// writers), labelled by `poseinit label` from each: the same labels and the
// same hull. `cameras convert` round trips; a malformed file is one line.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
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

std::string Num(double v) {
  char b[40];
  std::snprintf(b, sizeof(b), "%.17g", v);
  return b;
}

struct RigCamera {
  std::string name;  // cam00
  int width = 0, height = 0;
  double k[9] = {};
  double r[9] = {};
  double t[3] = {};
};

// The rig's cameras, read with OpenCV's FileStorage (not poseinit's reader).
std::vector<RigCamera> ReadRig(const fs::path& path) {
  cv::FileStorage fs(path.string(), cv::FileStorage::READ);
  std::vector<RigCamera> cameras;
  const cv::FileNode list = fs["cameras"];
  for (size_t i = 0; i < list.size(); ++i) {
    const cv::FileNode c = list[static_cast<int>(i)];
    RigCamera camera;
    camera.name = static_cast<std::string>(c["name"]);
    camera.width = static_cast<int>(c["width"]);
    camera.height = static_cast<int>(c["height"]);
    for (int j = 0; j < 9; ++j) {
      camera.k[j] = static_cast<double>(c["K"][j]);
      camera.r[j] = static_cast<double>(c["R"][j]);
    }
    for (int j = 0; j < 3; ++j) camera.t[j] = static_cast<double>(c["t"][j]);
    EXPECT_EQ(c["distortion"].size(), 0u) << "the rig has no distortion";
    cameras.push_back(camera);
  }
  return cameras;
}

void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

// Copies the masks cam00.png ... into `dir`.
void CopyMasks(const fs::path& views, const std::vector<RigCamera>& cameras, const fs::path& dir) {
  fs::create_directories(dir);
  for (const RigCamera& c : cameras) {
    fs::copy_file(views / (c.name + ".png"), dir / (c.name + ".png"),
                  fs::copy_options::overwrite_existing);
  }
}

// qw qx qy qz of a rotation matrix, as COLMAP stores it.
cv::Vec4d Quaternion(const double* m) {
  const auto at = [m](int i, int j) { return m[3 * i + j]; };
  const double trace = at(0, 0) + at(1, 1) + at(2, 2);
  if (trace > 0) {
    const double s = 2 * std::sqrt(1 + trace);
    return {0.25 * s, (at(2, 1) - at(1, 2)) / s, (at(0, 2) - at(2, 0)) / s,
            (at(1, 0) - at(0, 1)) / s};
  }
  if (at(0, 0) > at(1, 1) && at(0, 0) > at(2, 2)) {
    const double s = 2 * std::sqrt(1 + at(0, 0) - at(1, 1) - at(2, 2));
    return {(at(2, 1) - at(1, 2)) / s, 0.25 * s, (at(0, 1) + at(1, 0)) / s,
            (at(0, 2) + at(2, 0)) / s};
  }
  if (at(1, 1) > at(2, 2)) {
    const double s = 2 * std::sqrt(1 + at(1, 1) - at(0, 0) - at(2, 2));
    return {(at(0, 2) - at(2, 0)) / s, (at(0, 1) + at(1, 0)) / s, 0.25 * s,
            (at(1, 2) + at(2, 1)) / s};
  }
  const double s = 2 * std::sqrt(1 + at(2, 2) - at(0, 0) - at(1, 1));
  return {(at(1, 0) - at(0, 1)) / s, (at(0, 2) + at(2, 0)) / s, (at(1, 2) + at(2, 1)) / s,
          0.25 * s};
}

cv::Vec3d Rodrigues(const double* r) {
  cv::Vec3d v;
  cv::Rodrigues(cv::Matx33d(r), v);
  return v;
}

template <typename T>
void Put(std::string* out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out->append(bytes, sizeof(T));
}

class CameraFormatsCliTest : public CliFixture {
 protected:
  // label DIR; the labels' positions and the hull's vertex and face counts.
  struct Labelled {
    nlohmann::json positions;
    std::string hull_header;
  };
  Labelled Label(const std::string& input, const std::string& name,
                 const std::string& extra = "") {
    const fs::path out = dir_ / "out" / name;
    const RunResult run = Run("label " + input + " --out " + Quoted(out) +
                              " --no-overlays --resolution 64 --bbox -0.93,-0.07,-0.61,0.97,1.93,0.73 " + extra);
    EXPECT_EQ(run.exit_code, 0) << name << ": " << run.err;
    Labelled result;
    const std::string labels = Slurp(out / "labels.json");
    if (labels.empty()) return result;
    const nlohmann::json json = nlohmann::json::parse(labels);
    for (const auto& [part, label] : json["labels"].items()) {
      result.positions[part] = label.value("position", nlohmann::json());
    }
    const std::string hull = Slurp(out / "hull.ply");
    result.hull_header = hull.substr(0, hull.find("end_header"));
    return result;
  }

  void ExpectSame(const Labelled& a, const Labelled& b, const std::string& name) {
    ASSERT_FALSE(a.positions.empty()) << name;
    ASSERT_EQ(a.positions.size(), b.positions.size()) << name;
    for (const auto& [part, position] : a.positions.items()) {
      ASSERT_TRUE(b.positions.contains(part)) << name << " " << part;
      const nlohmann::json& other = b.positions[part];
      ASSERT_EQ(position.is_array(), other.is_array()) << name << " " << part;
      if (!position.is_array()) continue;
      for (size_t i = 0; i < position.size(); ++i) {
        EXPECT_NEAR(position[i].get<double>(), other[i].get<double>(), 1e-9)
            << name << " " << part << "[" << i << "]";
      }
    }
    EXPECT_EQ(a.hull_header, b.hull_header) << name;
  }
};

TEST_F(CameraFormatsCliTest, EveryFormatLabelsIdentically) {
  // A rig off the subject's symmetry planes, and a working volume given
  // (--bbox in Label): the one found from the silhouettes puts voxel centres
  // exactly on the silhouette cones' borders, where a rotation read back
  // 1e-16 off (from a quaternion, a Rodrigues vector or a decomposed P)
  // flips voxels and the labels move by centimetres.
  const fs::path base = dir_ / "subject";
  ASSERT_EQ(Run("synth --pose standing --out " + Quoted(base / "subject")).exit_code, 0);
  ASSERT_EQ(Run("rig --cameras 8 --target 0.0137,0.9,-0.0093 --front 0.21,0,1 --out " +
                Quoted(base / "rig.yaml"))
                .exit_code,
            0);
  const fs::path views = base / "views";
  const RunResult render = Run("render " + Quoted(base / "subject" / "subject.ply") +
                               " --cameras " + Quoted(base / "rig.yaml") + " --out " +
                               Quoted(views));
  ASSERT_EQ(render.exit_code, 0) << render.err;
  const std::vector<RigCamera> rig = ReadRig(views / "cameras.yaml");
  ASSERT_EQ(rig.size(), 8u);
  const Labelled reference = Label(Quoted(views), "reference");

  // poseinit YAML without the directive, K R t as flat sequences.
  {
    std::string text = "schema_version: 1\ncameras:\n";
    for (const RigCamera& c : rig) {
      text += "  - name: " + c.name + "\n    image: " + c.name + ".png\n    width: " +
              std::to_string(c.width) + "\n    height: " + std::to_string(c.height) + "\n";
      text += "    K: [";
      for (int j = 0; j < 9; ++j) text += (j ? ", " : "") + Num(c.k[j]);
      text += "]\n    R: [";
      for (int j = 0; j < 9; ++j) text += (j ? ", " : "") + Num(c.r[j]);
      text += "]\n    t: [" + Num(c.t[0]) + ", " + Num(c.t[1]) + ", " + Num(c.t[2]) + "]\n";
    }
    WriteText(dir_ / "yaml" / "cameras.yaml", text);
    CopyMasks(views, rig, dir_ / "yaml");
  }
  // Middlebury: names are the images.
  {
    std::string text = std::to_string(rig.size()) + "\n";
    for (const RigCamera& c : rig) {
      text += c.name + ".png";
      for (const double v : c.k) text += " " + Num(v);
      for (const double v : c.r) text += " " + Num(v);
      for (const double v : c.t) text += " " + Num(v);
      text += "\n";
    }
    WriteText(dir_ / "middlebury" / "subject_par.txt", text);
    CopyMasks(views, rig, dir_ / "middlebury");
  }
  // Projection-matrix list: names without extension, images cam00.png found.
  {
    std::string text = std::to_string(rig.size()) + "\n";
    for (const RigCamera& c : rig) {
      const cv::Matx33d k(c.k), r(c.r);
      cv::Matx34d rt;
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) rt(i, j) = r(i, j);
        rt(i, 3) = c.t[i];
      }
      const cv::Matx34d p = k * rt;
      text += c.name;
      for (int i = 0; i < 12; ++i) text += " " + Num(p(i / 4, i % 4));
      text += "\n";
    }
    WriteText(dir_ / "projections" / "cameras_list.txt", text);
    CopyMasks(views, rig, dir_ / "projections");
  }
  // COLMAP text and binary: a project with images/ and sparse/0 (PINHOLE,
  // principal point + 0.5).
  for (const bool binary : {false, true}) {
    const fs::path project = dir_ / (binary ? "colmap_bin" : "colmap_txt");
    CopyMasks(views, rig, project / "images");
    std::string cams = "# Camera list\n", images = "# Image list\n", cams_bin, images_bin;
    Put<uint64_t>(&cams_bin, rig.size());
    Put<uint64_t>(&images_bin, rig.size());
    for (size_t i = 0; i < rig.size(); ++i) {
      const RigCamera& c = rig[i];
      const double params[4] = {c.k[0], c.k[4], c.k[2] + 0.5, c.k[5] + 0.5};
      cams += std::to_string(i + 1) + " PINHOLE " + std::to_string(c.width) + " " +
              std::to_string(c.height);
      for (const double v : params) cams += " " + Num(v);
      cams += "\n";
      Put<int32_t>(&cams_bin, static_cast<int32_t>(i + 1));
      Put<int32_t>(&cams_bin, 1);
      Put<uint64_t>(&cams_bin, static_cast<uint64_t>(c.width));
      Put<uint64_t>(&cams_bin, static_cast<uint64_t>(c.height));
      for (const double v : params) Put<double>(&cams_bin, v);
      const cv::Vec4d q = Quaternion(c.r);
      images += std::to_string(i + 1);
      for (int j = 0; j < 4; ++j) images += " " + Num(q[j]);
      for (const double v : c.t) images += " " + Num(v);
      images += " " + std::to_string(i + 1) + " " + c.name + ".png\n\n";
      Put<int32_t>(&images_bin, static_cast<int32_t>(i + 1));
      for (int j = 0; j < 4; ++j) Put<double>(&images_bin, q[j]);
      for (const double v : c.t) Put<double>(&images_bin, v);
      Put<int32_t>(&images_bin, static_cast<int32_t>(i + 1));
      images_bin += c.name + ".png";
      images_bin += '\0';
      Put<uint64_t>(&images_bin, 0);
    }
    if (binary) {
      WriteText(project / "sparse" / "0" / "cameras.bin", cams_bin);
      WriteText(project / "sparse" / "0" / "images.bin", images_bin);
    } else {
      WriteText(project / "sparse" / "0" / "cameras.txt", cams);
      WriteText(project / "sparse" / "0" / "images.txt", images);
    }
  }
  // anipose TOML.
  {
    std::string text;
    for (size_t i = 0; i < rig.size(); ++i) {
      const RigCamera& c = rig[i];
      const cv::Vec3d rvec = Rodrigues(c.r);
      text += "[cam_" + std::to_string(i) + "]\nname = \"" + c.name + "\"\nsize = [ " +
              std::to_string(c.width) + ", " + std::to_string(c.height) + ",]\n";
      text += "matrix = [ [ " + Num(c.k[0]) + ", 0.0, " + Num(c.k[2]) + ",], [ 0.0, " +
              Num(c.k[4]) + ", " + Num(c.k[5]) + ",], [ 0.0, 0.0, 1.0,],]\n";
      text += "distortions = [ 0.0, 0.0, 0.0, 0.0, 0.0,]\n";
      text += "rotation = [ " + Num(rvec[0]) + ", " + Num(rvec[1]) + ", " + Num(rvec[2]) + ",]\n";
      text += "translation = [ " + Num(c.t[0]) + ", " + Num(c.t[1]) + ", " + Num(c.t[2]) +
              ",]\nfisheye = false\n\n";
    }
    text += "[metadata]\nadjusted = false\nerror = 0.0\n";
    WriteText(dir_ / "toml" / "calibration.toml", text);
    CopyMasks(views, rig, dir_ / "toml");
  }
  // OpenCV calibration: one file per camera (R as rvec, T), and one file
  // with a map per camera.
  {
    CopyMasks(views, rig, dir_ / "opencv_files");
    CopyMasks(views, rig, dir_ / "opencv_one");
    cv::FileStorage one((dir_ / "opencv_one" / "calibration.yml").string(),
                        cv::FileStorage::WRITE);
    for (const RigCamera& c : rig) {
      cv::FileStorage fs((dir_ / "opencv_files" / (c.name + ".yml")).string(),
                         cv::FileStorage::WRITE);
      for (cv::FileStorage* out : {&fs, &one}) {
        if (out == &one) *out << c.name << "{";
        *out << "image_width" << c.width << "image_height" << c.height;
        *out << "camera_matrix" << cv::Mat(cv::Matx33d(c.k));
        *out << "distortion_coefficients" << cv::Mat::zeros(1, 5, CV_64F);
        *out << "rvec" << cv::Mat(Rodrigues(c.r)) << "tvec" << cv::Mat(cv::Vec3d(c.t));
        if (out == &one) *out << "}";
      }
    }
  }

  const struct {
    std::string name;
    std::string input;
  } inputs[] = {
      {"yaml", Quoted(dir_ / "yaml")},
      {"middlebury", Quoted(dir_ / "middlebury")},
      {"projections", Quoted(dir_ / "projections")},
      {"colmap_txt", Quoted(dir_ / "colmap_txt")},
      {"colmap_bin", Quoted(dir_ / "colmap_bin")},
      {"toml", Quoted(dir_ / "toml")},
      {"opencv_one", Quoted(dir_ / "opencv_one")},
      {"opencv_files", Quoted(dir_ / "opencv_files" / "cam*.yml")},
      {"opencv_folder", Quoted(dir_ / "opencv_files")},
  };
  for (const auto& input : inputs) {
    SCOPED_TRACE(input.name);
    ExpectSame(reference, Label(input.input, input.name), input.name);
  }
  // Forced: the projection list named as a camera file, --camera-format.
  ExpectSame(reference,
             Label(Quoted(dir_ / "projections" / "cameras_list.txt"), "forced",
                   "--camera-format projections"),
             "forced");

  // cameras convert of each, then label from the converted file (image
  // paths rebased on the output's folder).
  fs::create_directories(dir_ / "converted");
  for (const auto& input : inputs) {
    SCOPED_TRACE("convert " + input.name);
    const fs::path out = dir_ / "converted" / (input.name + ".yaml");
    const RunResult convert = Run("cameras convert " + input.input + " --out " + Quoted(out));
    ASSERT_EQ(convert.exit_code, 0) << convert.err;
    EXPECT_NE(convert.out.find("7 cam07"), std::string::npos) << convert.out;
    EXPECT_NE(convert.out.find("640x480"), std::string::npos) << convert.out;
    ExpectSame(reference, Label(Quoted(out), "converted_" + input.name), input.name);
    // Converting the converted file again changes nothing.
    const fs::path again = dir_ / "converted" / (input.name + "_again.yaml");
    ASSERT_EQ(Run("cameras convert " + Quoted(out) + " --out " + Quoted(again)).exit_code, 0);
    EXPECT_EQ(Slurp(out), Slurp(again));
  }
}

TEST_F(CameraFormatsCliTest, ConvertErrorsAreOneLine) {
  const fs::path toml = Write("bad.toml", "[cam_0]\nname = \"a\"\nmatrix = [[1, 0, 0], [0, 1]\n");
  ExpectOneLineError(Run("cameras convert " + Quoted(toml) + " --out " +
                         Quoted(dir_ / "out.yaml")),
                     toml.string(), "malformed TOML");
  EXPECT_FALSE(fs::exists(dir_ / "out.yaml"));
  fs::create_directories(dir_ / "model");
  Write("model/cameras.txt", "1 FOV 640 480 500 320 240 0.1 0.2\n");
  Write("model/images.txt", "1 1 0 0 0 0 0 1 1 a.png\n\n");
  ExpectOneLineError(Run("cameras convert " + Quoted(dir_ / "model") + " --out " +
                         Quoted(dir_ / "out.yaml")),
                     (dir_ / "model" / "cameras.txt").string(),
                     "camera #0 (a.png), camera id 1, line 1: camera model FOV");
  const fs::path list = Write("list.txt", "1\ncam0 1 0 0 0 0 1 0 0 0 0 1 1\n");
  ExpectOneLineError(Run("cameras convert " + Quoted(list) + " --out " +
                         Quoted(dir_ / "out.yaml")),
                     list.string(), "camera #0 (cam0), line 2: image");
  ExpectOneLineError(Run("cameras convert " + Quoted(list) + " --out " +
                         Quoted(dir_ / "out.yaml") + " --camera-format nope"),
                     "--camera-format", "nope");
  const RunResult sized = Run("cameras convert " + Quoted(list) + " --out " +
                              Quoted(dir_ / "out.yaml") + " --image-size 640x480");
  EXPECT_EQ(sized.exit_code, 0) << sized.err;
  EXPECT_NE(sized.out.find("0 cam0: 640x480, f 1 x 1 px"), std::string::npos) << sized.out;
}

}  // namespace
}  // namespace poseinit

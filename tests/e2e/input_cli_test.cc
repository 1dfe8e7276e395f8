// Copyright poseinit authors. Hostile camera files, images and meshes given
// to the poseinit executable, generated in each test: every one ends with
// exit code 1 and exactly one line on stderr naming the file and the problem
// (never a crash, never a library's internals), fast (the whole suite is
// bounded by ctest's timeout, not by a timing assertion).
#include <sys/stat.h>

#include <string>

#include "cli_fixture.h"

namespace poseinit {
namespace {

using testing_cli::CliFixture;
using testing_cli::RunResult;

class InputCli : public CliFixture {
 protected:
  // A camera file of one 640x480 camera whose image is `image`; `width` and
  // `k` replace the defaults.
  std::string Cameras(const std::string& name, const std::string& image,
                      const std::string& width = "640",
                      const std::string& k = "500, 0, 319.5, 0, 500, 239.5, 0, 0, 1") {
    return Write(name, "schema_version: 1\ncameras:\n  - name: cam0\n    image: \"" + image +
                           "\"\n    width: " + width + "\n    height: 480\n    K: [" + k +
                           "]\n    R: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n    t: [0, 0, 5]\n")
        .string();
  }

  void ExpectFails(const RunResult& result, const std::string& file, const std::string& problem) {
    EXPECT_EQ(result.exit_code, 1) << result.err;
    ExpectOneLineError(result, file, problem);
    EXPECT_EQ(result.err.find("OpenCV("), std::string::npos) << result.err;
    EXPECT_EQ(result.err.find("libpng"), std::string::npos) << result.err;
  }
};

TEST_F(InputCli, HostileCameraFiles) {
  const std::string deep =
      Write("deep.yaml", "%YAML:1.0\ncameras: " + std::string(200000, '[') +
                             std::string(200000, ']') + "\n")
          .string();
  ExpectFails(Run("hull " + deep + " --out " + (dir_ / "h.ply").string()), deep,
              "nested more than 64 levels deep");
  const std::string empty = Write("empty.yaml", "").string();
  ExpectFails(Run("hull " + empty + " --out " + (dir_ / "h.ply").string()), empty, "empty file");
  const std::string binary = Write("binary.yaml", std::string("\x00\x01\x02\xff", 4)).string();
  ExpectFails(Run("hull " + binary + " --out " + (dir_ / "h.ply").string()), binary,
              "not a text file");
  const std::string wide = Cameras("wide.yaml", "cam0.png", "99999999999");
  ExpectFails(Run("hull " + wide + " --out " + (dir_ / "h.ply").string()), wide,
              "width: 99999999999 is out of range");
  const std::string huge_k =
      Cameras("huge_k.yaml", "cam0.png", "640", "1e12, 0, 319.5, 0, 1e12, 239.5, 0, 0, 1");
  ExpectFails(Run("label " + huge_k + " --no-overlays --out " + (dir_ / "out").string()), huge_k,
              "camera #0 (cam0): focal lengths");
  const std::string count = Write("count_par.txt", "1000000000000\ncam0.png 1 2 3\n").string();
  ExpectFails(Run("hull " + count + " --out " + (dir_ / "h.ply").string()), count,
              "declares 1000000000000 cameras");
}

TEST_F(InputCli, HostileImages) {
  std::filesystem::create_directories(dir_ / "folder.png");
  const std::string folder = Cameras("folder.yaml", "folder.png");
  ExpectFails(Run("hull " + folder + " --out " + (dir_ / "h.ply").string()), "folder.png",
              "a folder, not an image file");
  ASSERT_EQ(::mkfifo((dir_ / "fifo.png").c_str(), 0600), 0);
  const std::string fifo = Cameras("fifo.yaml", "fifo.png");
  ExpectFails(Run("hull " + fifo + " --out " + (dir_ / "h.ply").string()), "fifo.png",
              "not a regular file");
  const std::string zero = Cameras("zero.yaml", "/dev/zero");
  ExpectFails(Run("label " + zero + " --no-overlays --out " + (dir_ / "out").string()),
              "/dev/zero", "not a regular file");
  // A PNG whose header declares 100000 x 100000 pixels.
  std::string png = "\x89PNG\r\n\x1a\n";
  png += std::string("\x00\x00\x00\x0dIHDR\x00\x01\x86\xa0\x00\x01\x86\xa0\x08\x00\x00\x00\x00", 25);
  Write("huge.png", png + std::string(4, '\0'));
  const std::string huge = Cameras("huge.yaml", "huge.png");
  ExpectFails(Run("hull " + huge + " --out " + (dir_ / "h.ply").string()), "huge.png",
              "--max-image-pixels");
  const std::string passwd = Cameras("passwd.yaml", "../../../../../../../../etc/passwd");
  ExpectFails(Run("hull " + passwd + " --confine --out " + (dir_ / "h.ply").string()),
              "passwd.yaml", "outside the camera file's folder");
  ExpectFails(Run("label " + passwd + " --confine --no-overlays --out " + (dir_ / "out").string()),
              "passwd.yaml", "outside the camera file's folder");
}

TEST_F(InputCli, HostileMeshes) {
  const std::string off =
      Write("lie.off", "OFF\n1000000000 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").string();
  ExpectFails(Run("skeleton " + off + " --out " + (dir_ / "t.json").string()), off,
              "declares 1000000000 vertices");
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\n";
  const std::string no_end = Write("no_end.ply", header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").string();
  ExpectFails(Run("skeleton " + no_end + " --out " + (dir_ / "t.json").string()), no_end,
              "not a PLY header line");
  const std::string huge =
      Write("huge.ply",
            "ply\nformat binary_little_endian 1.0\nelement vertex 4000000\nproperty float x\n"
            "property float y\nproperty float z\nelement face 1\nproperty list uchar int "
            "vertex_indices\nend_header\n" + std::string(64, '\0'))
          .string();
  ExpectFails(Run("label-mesh " + huge + " --repair --no-overlays --out " + (dir_ / "out").string()),
              huge, "which need at least");
  const std::string stl = Write("lie.stl", std::string(80, ' ') + std::string("\xff\xff\xff\x0f", 4) +
                                               std::string(50, '\0'))
                              .string();
  ExpectFails(Run("render " + stl + " --cameras x.yaml --out " + (dir_ / "r").string()), stl,
              "binary STL header declares");
  const std::string nan = Write("nan.obj", "v nan nan nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").string();
  ExpectFails(Run("skeleton " + nan + " --out " + (dir_ / "t.json").string()), nan,
              "line 1: vertex coordinate 'nan' is not a finite number");
}

}  // namespace
}  // namespace poseinit

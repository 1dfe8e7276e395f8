// Copyright poseinit authors. glTF input of ReadMesh: files written here
// (JSON by nlohmann, the binary layouts by hand) with known geometry and
// node transforms, the malformed ones, and the shared data's .glb files.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "poseinit/visualhull/mesh_io.h"
#include "test_util.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using testing_util::ErrorOf;

constexpr int kFloat = 5126, kU8 = 5121, kU16 = 5123, kU32 = 5125;

fs::path TempDir(const std::string& name = "") {
  return testing_util::TestDir("poseinit_gltf_test_", name);
}

std::string Base64(const std::vector<uint8_t>& bytes) {
  static const char* kDigits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t v = bytes[i] << 16;
    if (i + 1 < bytes.size()) v |= bytes[i + 1] << 8;
    if (i + 2 < bytes.size()) v |= bytes[i + 2];
    out += kDigits[(v >> 18) & 63];
    out += kDigits[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kDigits[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kDigits[v & 63] : '=';
  }
  return out;
}

void PutLe32(std::vector<uint8_t>* out, uint32_t v) {
  for (int b = 0; b < 4; ++b) out->push_back(static_cast<uint8_t>(v >> (8 * b)));
}

void WriteBytes(const fs::path& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << path;
}

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

// A glTF document with one buffer built up here.
struct Gltf {
  json doc = {{"asset", {{"version", "2.0"}}}};
  std::vector<uint8_t> bin;

  // A bufferView over `bytes` appended to the buffer (4-byte aligned).
  int View(const std::vector<uint8_t>& bytes, int stride = 0) {
    while (bin.size() % 4 != 0) bin.push_back(0);
    json view = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes.size()}};
    if (stride > 0) view["byteStride"] = stride;
    bin.insert(bin.end(), bytes.begin(), bytes.end());
    doc["bufferViews"].push_back(view);
    return static_cast<int>(doc["bufferViews"].size()) - 1;
  }
  int Accessor(int view, int component_type, size_t count, const std::string& type,
               size_t byte_offset = 0) {
    json accessor = {
        {"bufferView", view}, {"componentType", component_type}, {"count", count}, {"type", type}};
    if (byte_offset > 0) accessor["byteOffset"] = byte_offset;
    doc["accessors"].push_back(accessor);
    return static_cast<int>(doc["accessors"].size()) - 1;
  }
  int Positions(const std::vector<Eigen::Vector3f>& points) {
    std::vector<uint8_t> bytes(points.size() * 12);
    for (size_t i = 0; i < points.size(); ++i) std::memcpy(&bytes[12 * i], points[i].data(), 12);
    return Accessor(View(bytes), kFloat, points.size(), "VEC3");
  }
  int Indices(const std::vector<uint32_t>& indices, int component_type) {
    const int size = component_type == kU8 ? 1 : component_type == kU16 ? 2 : 4;
    std::vector<uint8_t> bytes;
    for (const uint32_t i : indices) {
      for (int b = 0; b < size; ++b) bytes.push_back(static_cast<uint8_t>(i >> (8 * b)));
    }
    return Accessor(View(bytes), component_type, indices.size(), "SCALAR");
  }
  // A mesh of one primitive; returns its index.
  int Mesh(int positions, int indices, int mode = -1, const std::string& name = "") {
    json primitive = {{"attributes", {{"POSITION", positions}}}};
    if (indices >= 0) primitive["indices"] = indices;
    if (mode >= 0) primitive["mode"] = mode;
    json mesh = {{"primitives", json::array({primitive})}};
    if (!name.empty()) mesh["name"] = name;
    doc["meshes"].push_back(mesh);
    return static_cast<int>(doc["meshes"].size()) - 1;
  }
  int Node(const json& node) {
    doc["nodes"].push_back(node);
    return static_cast<int>(doc["nodes"].size()) - 1;
  }
  void Scene(const std::vector<int>& roots) {
    doc["scenes"] = json::array({{{"nodes", roots}}});
    doc["scene"] = 0;
  }

  // As .gltf with the buffer as a base64 data URI.
  std::string WriteEmbedded(const std::string& name) {
    json d = doc;
    d["buffers"] = json::array({{{"byteLength", bin.size()},
                                 {"uri", "data:application/octet-stream;base64," + Base64(bin)}}});
    const fs::path path = TempDir() / name;
    WriteText(path, d.dump());
    return path.string();
  }
  // As .gltf beside a .bin file (the buffer's uri `uri`, the file `bin_name`
  // in the same folder).
  std::string WriteExternal(const std::string& name, const std::string& uri,
                            const std::string& bin_name, const std::string& folder = "") {
    json d = doc;
    d["buffers"] = json::array({{{"byteLength", bin.size()}, {"uri", uri}}});
    const fs::path dir = TempDir(folder);
    WriteBytes(dir / bin_name, bin);
    WriteText(dir / name, d.dump());
    return (dir / name).string();
  }
  // The GLB container: header, JSON chunk (space padded), BIN chunk.
  std::vector<uint8_t> Glb() const {
    json d = doc;
    std::vector<uint8_t> payload = bin;
    while (payload.size() % 4 != 0) payload.push_back(0);
    d["buffers"] = json::array({{{"byteLength", bin.size()}}});
    std::string text = d.dump();
    while (text.size() % 4 != 0) text += ' ';
    std::vector<uint8_t> out = {'g', 'l', 'T', 'F'};
    PutLe32(&out, 2);
    PutLe32(&out, static_cast<uint32_t>(12 + 8 + text.size() + 8 + payload.size()));
    PutLe32(&out, static_cast<uint32_t>(text.size()));
    PutLe32(&out, 0x4E4F534A);
    out.insert(out.end(), text.begin(), text.end());
    PutLe32(&out, static_cast<uint32_t>(payload.size()));
    PutLe32(&out, 0x004E4942);
    out.insert(out.end(), payload.begin(), payload.end());
    return out;
  }
  std::string WriteGlb(const std::string& name) {
    const fs::path path = TempDir() / name;
    WriteBytes(path, Glb());
    return path.string();
  }
};

// A unit box [0,1]^3, 8 corners and 12 outward (counter-clockwise) triangles.
std::vector<Eigen::Vector3f> BoxCorners() {
  std::vector<Eigen::Vector3f> corners;
  for (int i = 0; i < 8; ++i) corners.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  return corners;
}
std::vector<uint32_t> BoxTriangles() {
  return {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
          2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
}

double SignedVolume(const TriangleMesh& mesh) {
  double volume = 0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0));
    const Eigen::Vector3d b = mesh.vertices.row(mesh.faces(f, 1));
    const Eigen::Vector3d c = mesh.vertices.row(mesh.faces(f, 2));
    volume += a.dot(b.cross(c)) / 6;
  }
  return volume;
}

// Every point of `expected` has a vertex of `mesh` within `tolerance`, and
// the counts agree.
void ExpectVertices(const TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& expected,
                    double tolerance = 1e-5) {
  ASSERT_EQ(mesh.NumVertices(), static_cast<int>(expected.size()));
  for (const Eigen::Vector3d& p : expected) {
    double nearest = 1e300;
    for (int v = 0; v < mesh.NumVertices(); ++v) {
      nearest = std::min(nearest, (Eigen::Vector3d(mesh.vertices.row(v)) - p).norm());
    }
    EXPECT_LT(nearest, tolerance) << "no vertex at " << p.transpose();
  }
}

// A malformed file's error: one line, starting with the path, containing
// `problem`.
void ExpectOneLineErrorAt(const std::string& path, const std::string& problem) {
  const std::string error = ErrorOf([&] { ReadMesh(path); });
  EXPECT_EQ(error.rfind(path + ": ", 0), 0u) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  EXPECT_NE(error.find(problem), std::string::npos) << "expected '" << problem << "' in: " << error;
}

// The box under a three-level hierarchy (translation + rotation + scale,
// a matrix, a translation) and a second, mirrored instance.
Gltf HierarchyModel(std::vector<Eigen::Vector3d>* expected) {
  Gltf g;
  const int positions = g.Positions(BoxCorners());
  const int mesh = g.Mesh(positions, g.Indices(BoxTriangles(), kU16), -1, "Box");
  const Eigen::Quaterniond q =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  Eigen::Matrix4d matrix = Eigen::Matrix4d::Identity();
  matrix.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(-1.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  matrix.topRightCorner<3, 1>() = Eigen::Vector3d(0.5, -2, 1);
  std::vector<double> column_major;
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) column_major.push_back(matrix(r, c));
  }
  const int leaf = g.Node({{"name", "leaf"}, {"mesh", mesh}, {"translation", {0, 0, 3}}});
  const int middle = g.Node({{"name", "middle"}, {"matrix", column_major}, {"children", {leaf}}});
  const int root = g.Node({{"name", "root"},
                           {"translation", {1, 2, 3}},
                           {"rotation", {q.x(), q.y(), q.z(), q.w()}},
                           {"scale", {2, 0.5, 1.5}},
                           {"children", {middle}}});
  const int mirror = g.Node(
      {{"name", "mirror"}, {"mesh", mesh}, {"scale", {-1, 1, 1}}, {"translation", {-10, 0, 0}}});
  g.Node({{"name", "not in the scene"}, {"mesh", mesh}, {"translation", {100, 0, 0}}});
  g.Scene({root, mirror});
  // Truth: Eigen's affine products, T * R * S per node, parent first.
  const Eigen::Affine3d root_from_local =
      Eigen::Translation3d(1, 2, 3) * q * Eigen::Scaling(Eigen::Vector3d(2, 0.5, 1.5));
  const Eigen::Affine3d chain =
      root_from_local * Eigen::Affine3d(matrix) * Eigen::Translation3d(0, 0, 3);
  const Eigen::Affine3d mirrored =
      Eigen::Translation3d(-10, 0, 0) * Eigen::Scaling(Eigen::Vector3d(-1, 1, 1));
  for (const Eigen::Vector3f& c : BoxCorners()) expected->push_back(chain * c.cast<double>());
  for (const Eigen::Vector3f& c : BoxCorners()) expected->push_back(mirrored * c.cast<double>());
  return g;
}

TEST(Gltf, NodeTransformsComposeDownTheHierarchy) {
  std::vector<Eigen::Vector3d> expected;
  Gltf g = HierarchyModel(&expected);
  for (const std::string& path :
       {g.WriteEmbedded("hierarchy.gltf"), g.WriteGlb("hierarchy.glb"),
        g.WriteExternal("hierarchy_bin.gltf", "hierarchy%20data.bin", "hierarchy data.bin")}) {
    SCOPED_TRACE(path);
    const TriangleMesh mesh = ReadMesh(path);
    ExpectVertices(mesh, expected);
    EXPECT_EQ(mesh.NumFaces(), 24);
    // Both instances outward: the mirrored one's winding is reversed back.
    const double scale_volume = 2 * 0.5 * 1.5;
    EXPECT_NEAR(SignedVolume(mesh), scale_volume + 1, 1e-5);
  }
}

TEST(Gltf, ExternalBufferInASubfolder) {
  Gltf g;
  const int positions = g.Positions(BoxCorners());
  g.Mesh(positions, g.Indices(BoxTriangles(), kU32));
  g.Node({{"mesh", 0}});
  g.Scene({0});
  fs::create_directories(TempDir("sub") / "data");
  const std::string path = g.WriteExternal("box.gltf", "data/box.bin", "data/box.bin", "sub");
  const TriangleMesh mesh = ReadMesh(path);
  EXPECT_EQ(mesh.NumVertices(), 8);
  EXPECT_EQ(mesh.NumFaces(), 12);
  EXPECT_NEAR(SignedVolume(mesh), 1.0, 1e-9);
}

// The box with a vertex per corner of each triangle (as exporters split at
// seams), indexed with each index type and without indices: all give the
// welded box.
TEST(Gltf, IndexTypesAndNoIndicesGiveTheSameWeldedBox) {
  std::vector<Eigen::Vector3f> split;
  for (const uint32_t i : BoxTriangles()) split.push_back(BoxCorners()[i]);
  std::vector<uint32_t> identity(split.size());
  for (size_t i = 0; i < identity.size(); ++i) identity[i] = static_cast<uint32_t>(i);
  std::vector<Eigen::Vector3d> expected;
  for (const Eigen::Vector3f& c : BoxCorners()) expected.push_back(c.cast<double>());
  for (const int type : {kU8, kU16, kU32, 0}) {
    SCOPED_TRACE(type);
    Gltf g;
    const int positions = g.Positions(split);
    g.Mesh(positions, type == 0 ? -1 : g.Indices(identity, type));
    g.Node({{"mesh", 0}});
    g.Scene({0});
    const TriangleMesh mesh = ReadMesh(g.WriteGlb("split_" + std::to_string(type) + ".glb"));
    ExpectVertices(mesh, expected, 1e-12);
    EXPECT_EQ(mesh.NumFaces(), 12);
    EXPECT_NEAR(SignedVolume(mesh), 1.0, 1e-9);
  }
}

TEST(Gltf, StripsFansAndSkippedPrimitives) {
  // A unit square in z = 0 as a strip (0,1,2,3 -> 012, 213) and as a fan.
  const std::vector<Eigen::Vector3f> strip = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  const std::vector<Eigen::Vector3f> fan = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  for (const int mode : {5, 6}) {
    Gltf g;
    g.Mesh(g.Positions(mode == 5 ? strip : fan), -1, mode);
    // A points and a lines primitive in the same mesh are left out.
    const int extra = g.Positions({{5, 5, 5}, {6, 6, 6}});
    g.doc["meshes"][0]["primitives"].push_back(
        {{"attributes", {{"POSITION", extra}}}, {"mode", 0}});
    g.doc["meshes"][0]["primitives"].push_back(
        {{"attributes", {{"POSITION", extra}}}, {"mode", 1}});
    g.Node({{"mesh", 0}});
    g.Scene({0});
    const TriangleMesh mesh = ReadMesh(g.WriteEmbedded("square_" + std::to_string(mode) + ".gltf"));
    ASSERT_EQ(mesh.NumFaces(), 2) << mode;
    for (int f = 0; f < 2; ++f) {
      const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0));
      const Eigen::Vector3d b = mesh.vertices.row(mesh.faces(f, 1));
      const Eigen::Vector3d c = mesh.vertices.row(mesh.faces(f, 2));
      EXPECT_NEAR((b - a).cross(c - a).z(), 1.0, 1e-9) << "mode " << mode << " triangle " << f;
    }
    for (int v = 0; v < mesh.NumVertices(); ++v)
      EXPECT_LT(mesh.vertices(v, 0), 2) << "a point was read";
  }
}

TEST(Gltf, NoScenesReadsEveryRootNode) {
  Gltf g;
  const int positions = g.Positions(BoxCorners());
  const int mesh = g.Mesh(positions, g.Indices(BoxTriangles(), kU8));
  const int child = g.Node({{"mesh", mesh}, {"translation", {0, 5, 0}}});
  g.Node({{"children", {child}}, {"translation", {1, 0, 0}}});
  g.Node({{"mesh", mesh}, {"translation", {-5, 0, 0}}});
  const TriangleMesh mesh_read = ReadMesh(g.WriteEmbedded("no_scene.gltf"));
  std::vector<Eigen::Vector3d> expected;
  for (const Eigen::Vector3f& c : BoxCorners())
    expected.push_back(c.cast<double>() + Eigen::Vector3d(1, 5, 0));
  for (const Eigen::Vector3f& c : BoxCorners())
    expected.push_back(c.cast<double>() + Eigen::Vector3d(-5, 0, 0));
  ExpectVertices(mesh_read, expected);
}

// A skinned box: the bottom corners follow joint 0, the top ones joint 1,
// corner 7 half and half; joint 1 was bound at (0, 0, 1) and now stands
// rotated and moved. The mesh node's own transform is ignored (glTF 2.0).
TEST(Gltf, SkinnedMeshesArePosedByTheirJoints) {
  Gltf g;
  const int positions = g.Positions(BoxCorners());
  const int indices = g.Indices(BoxTriangles(), kU16);
  std::vector<uint8_t> joints, weights;
  for (int i = 0; i < 8; ++i) {
    const bool top = (i >> 2) & 1;
    const std::array<float, 4> w = {i == 7 ? 0.5f
                                    : top  ? 0.0f
                                           : 1.0f,
                                    i == 7 ? 0.5f
                                    : top  ? 1.0f
                                           : 0.0f,
                                    0, 0};
    for (const uint8_t j : {0, 1, 0, 0}) joints.push_back(j);
    for (const float v : w) {
      uint8_t b[4];
      std::memcpy(b, &v, 4);
      weights.insert(weights.end(), b, b + 4);
    }
  }
  const int joint_accessor = g.Accessor(g.View(joints), kU8, 8, "VEC4");
  const int weight_accessor = g.Accessor(g.View(weights), kFloat, 8, "VEC4");
  const Eigen::Affine3d bind1(Eigen::Translation3d(0, 0, 1));
  std::vector<uint8_t> inverse_binds;
  for (const Eigen::Matrix4d& m :
       {Eigen::Matrix4d(Eigen::Matrix4d::Identity()), Eigen::Matrix4d(bind1.inverse().matrix())}) {
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) {
        const float v = static_cast<float>(m(r, c));
        uint8_t b[4];
        std::memcpy(b, &v, 4);
        inverse_binds.insert(inverse_binds.end(), b, b + 4);
      }
    }
  }
  const int ibm = g.Accessor(g.View(inverse_binds), kFloat, 2, "MAT4");
  g.Mesh(positions, indices);
  g.doc["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"] = joint_accessor;
  g.doc["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = weight_accessor;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()));
  const int joint1 = g.Node({{"name", "joint1"},
                             {"translation", {0, 0.2, 1.5}},
                             {"rotation", {q.x(), q.y(), q.z(), q.w()}}});
  const int joint0 =
      g.Node({{"name", "joint0"}, {"children", {joint1}}, {"translation", {0, 0, 0}}});
  const int body =
      g.Node({{"name", "body"}, {"mesh", 0}, {"skin", 0}, {"translation", {100, 0, 0}}});
  g.doc["skins"] = json::array({{{"joints", {joint0, joint1}}, {"inverseBindMatrices", ibm}}});
  g.Scene({joint0, body});
  const Eigen::Affine3d m1 = Eigen::Translation3d(0, 0.2, 1.5) * q * bind1.inverse();
  std::vector<Eigen::Vector3d> expected;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d c = BoxCorners()[i].cast<double>();
    const bool top = (i >> 2) & 1;
    expected.push_back(i == 7 ? Eigen::Vector3d(0.5 * c + 0.5 * (m1 * c))
                       : top  ? Eigen::Vector3d(m1 * c)
                              : c);
  }
  ExpectVertices(ReadMesh(g.WriteGlb("skinned.glb")), expected);
  // A joint index past the skin's joints: one line.
  joints[4 * 3] = 9;
  Gltf bad = g;
  std::copy(joints.begin(), joints.end(),
            bad.bin.begin() + bad.doc["bufferViews"][2]["byteOffset"].get<size_t>());
  ExpectOneLineErrorAt(bad.WriteGlb("bad_joint.glb"), "vertex 3: joint 9 of a skin of 2");
}

// Normalized unsigned short positions (KHR_mesh_quantization style) with a
// scale on the node.
TEST(Gltf, NormalizedIntegerPositions) {
  Gltf g;
  std::vector<uint8_t> bytes;
  for (const Eigen::Vector3f& c : BoxCorners()) {
    for (int k = 0; k < 3; ++k) {
      const uint16_t v = c[k] > 0 ? 65535 : 0;
      bytes.push_back(v & 255);
      bytes.push_back(v >> 8);
    }
    bytes.push_back(0);  // padding to the 8-byte stride
    bytes.push_back(0);
  }
  const int positions = g.Accessor(g.View(bytes, 8), kU16, 8, "VEC3");
  g.doc["accessors"][positions]["normalized"] = true;
  g.Mesh(positions, g.Indices(BoxTriangles(), kU16));
  g.Node({{"mesh", 0}, {"scale", {3, 3, 3}}});
  g.Scene({0});
  const TriangleMesh mesh = ReadMesh(g.WriteGlb("quantized.glb"));
  std::vector<Eigen::Vector3d> expected;
  for (const Eigen::Vector3f& c : BoxCorners()) expected.push_back(3 * c.cast<double>());
  ExpectVertices(mesh, expected, 1e-6);
  EXPECT_NEAR(SignedVolume(mesh), 27.0, 1e-5);
}

TEST(Gltf, LimitsApply) {
  Gltf g;
  const int positions = g.Positions(BoxCorners());
  g.Mesh(positions, g.Indices(BoxTriangles(), kU16));
  g.Node({{"mesh", 0}});
  g.Scene({0});
  const std::string path = g.WriteGlb("limits.glb");
  MeshReadOptions options;
  options.max_vertices = 7;
  EXPECT_NE(ErrorOf([&] { ReadMesh(path, options); }).find("--max-mesh-vertices"),
            std::string::npos);
  options = {};
  options.max_faces = 11;
  EXPECT_NE(ErrorOf([&] { ReadMesh(path, options); }).find("--max-mesh-faces"), std::string::npos);
  options = {};
  options.max_file_bytes = static_cast<int64_t>(fs::file_size(path)) - 1;
  const std::string error = ErrorOf([&] { ReadMesh(path, options); });
  EXPECT_EQ(error.rfind(path + ": ", 0), 0u) << error;
  EXPECT_NE(error.find("max_file_bytes"), std::string::npos) << error;
  // Primitives placed by the nodes are bounded even when empty: 10 empty
  // ones and the box, placed twice, are 22 > 20.
  {
    Gltf many;
    const int box_positions = many.Positions(BoxCorners());
    const int box_indices = many.Indices(BoxTriangles(), kU16);
    const int empty = many.Accessor(0, kFloat, 0, "VEC3");
    json primitives = json::array();
    for (int i = 0; i < 10; ++i) primitives.push_back({{"attributes", {{"POSITION", empty}}}});
    primitives.push_back({{"attributes", {{"POSITION", box_positions}}}, {"indices", box_indices}});
    many.doc["meshes"] = json::array({{{"primitives", primitives}}});
    many.Node({{"mesh", 0}});
    many.Node({{"mesh", 0}, {"translation", {5, 0, 0}}});
    many.Scene({0, 1});
    const std::string instanced = many.WriteGlb("instanced.glb");
    EXPECT_EQ(ReadMesh(instanced).NumFaces(), 24);
    MeshReadOptions few;
    few.max_faces = 20;
    const std::string message = ErrorOf([&] { ReadMesh(instanced, few); });
    EXPECT_NE(message.find("primitives placed"), std::string::npos) << message;
  }
  // External buffers count against the same budget.
  const std::string external = g.WriteExternal("limits.gltf", "limits.bin", "limits.bin");
  options.max_file_bytes = static_cast<int64_t>(fs::file_size(external)) + 10;
  EXPECT_NE(ErrorOf([&] { ReadMesh(external, options); }).find("max_file_bytes"),
            std::string::npos);
}

void ExpectOneLineError(const std::string& path, const std::string& problem) {
  ExpectOneLineErrorAt(path, problem);
}

Gltf Box() {
  Gltf g;
  const int positions = g.Positions(BoxCorners());  // accessor 0, bytes 0-95
  const int indices = g.Indices(BoxTriangles(), kU16);
  g.Mesh(positions, indices, -1, "Body");
  g.Node({{"mesh", 0}});
  g.Scene({0});
  return g;
}

TEST(Gltf, MalformedContainers) {
  const std::vector<uint8_t> glb = Box().Glb();
  const fs::path dir = TempDir();
  // Truncated: the last 16 bytes cut, then only the header.
  WriteBytes(dir / "truncated.glb", std::vector<uint8_t>(glb.begin(), glb.end() - 16));
  ExpectOneLineError((dir / "truncated.glb").string(), "truncated");
  WriteBytes(dir / "header_only.glb", std::vector<uint8_t>(glb.begin(), glb.begin() + 12));
  ExpectOneLineError((dir / "header_only.glb").string(), "truncated");
  // The BIN chunk's length 8 bytes longer than the file holds (TinyGLTF 2.7
  // alone would read past the end).
  std::vector<uint8_t> long_bin = glb;
  const uint32_t json_length = long_bin[12] | long_bin[13] << 8;
  const size_t bin_header = 20 + json_length;
  long_bin[bin_header] += 8;
  WriteBytes(dir / "long_bin.glb", long_bin);
  ExpectOneLineError((dir / "long_bin.glb").string(), "BIN chunk");
  std::vector<uint8_t> magic = glb;
  magic[0] = 'x';
  WriteBytes(dir / "magic.glb", magic);
  ExpectOneLineError((dir / "magic.glb").string(), "not a binary glTF");
  WriteText(dir / "not_json.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [");
  ExpectOneLineError((dir / "not_json.gltf").string(), "JSON");
  WriteText(dir / "deep.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"extras\": " +
                                   std::string(10000, '[') + std::string(10000, ']') + "}");
  ExpectOneLineError((dir / "deep.gltf").string(), "nests deeper");
  WriteText(dir / "no_version.gltf", "{\"meshes\": []}");
  ExpectOneLineError((dir / "no_version.gltf").string(), "TinyGLTF");
}

TEST(Gltf, MalformedContents) {
  {
    Gltf g = Box();
    g.doc["accessors"][0]["count"] = 9;  // 9 positions from a view of 8
    ExpectOneLineError(g.WriteGlb("past_buffer.glb"),
                       "mesh 0 (Body), primitive 0: POSITION accessor 0 reads past its buffer");
  }
  {
    Gltf g = Box();
    g.doc["bufferViews"][0]["byteLength"] = 1000;  // past the buffer
    ExpectOneLineError(g.WriteGlb("view_past_buffer.glb"), "reads past its buffer 0");
  }
  {
    Gltf g = Box();
    g.doc["accessors"][0]["byteOffset"] = uint64_t{1} << 62;
    ExpectOneLineError(g.WriteEmbedded("huge_offset.gltf"), "reads past its buffer");
  }
  {
    Gltf g = Box();
    g.doc["bufferViews"][0]["byteStride"] = 4;  // less than a VEC3 of floats
    ExpectOneLineError(g.WriteGlb("stride.glb"), "byteStride 4 is less than");
  }
  {
    Gltf g;
    std::vector<uint32_t> triangles = BoxTriangles();
    triangles[7] = 8;
    const int positions = g.Positions(BoxCorners());
    g.Mesh(positions, g.Indices(triangles, kU16), -1, "Body");
    g.Node({{"mesh", 0}});
    g.Scene({0});
    ExpectOneLineError(g.WriteGlb("index.glb"), "index 7 is 8, past the 8 vertices");
  }
  {
    Gltf g = Box();
    g.doc["meshes"][0]["primitives"][0]["attributes"].erase("POSITION");
    g.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 0;
    ExpectOneLineError(g.WriteGlb("no_position.glb"), "mesh 0 (Body), primitive 0: no POSITION");
  }
  {
    Gltf g = Box();
    g.doc["nodes"][0]["children"] = {0};
    ExpectOneLineError(g.WriteGlb("cycle.glb"), "node 0 is reached twice");
  }
  {
    Gltf g = Box();
    g.Node({{"children", {0}}});
    g.Node({{"children", {0}}});
    g.Scene({1, 2});
    ExpectOneLineError(g.WriteGlb("two_parents.glb"), "node 0 is reached twice");
  }
  {
    Gltf g = Box();
    g.doc["nodes"][0]["children"] = {5};
    ExpectOneLineError(g.WriteGlb("child.glb"), "child node 5 does not exist");
  }
  {
    Gltf g = Box();
    g.doc["scene"] = 3;
    ExpectOneLineError(g.WriteGlb("scene.glb"), "scene 3 does not exist");
  }
  {
    Gltf g = Box();
    g.doc["accessors"][0]["componentType"] = kU32;
    ExpectOneLineError(g.WriteGlb("int_positions.glb"), "UNSIGNED_INT");
  }
  {
    Gltf g = Box();
    g.doc["nodes"][0]["rotation"] = {0, 0, 1};
    ExpectOneLineError(g.WriteGlb("rotation.glb"), "a rotation of 3 numbers");
  }
  {
    Gltf g = Box();
    g.doc["meshes"][0]["primitives"][0]["mode"] = 1;
    ExpectOneLineError(g.WriteGlb("lines.glb"), "points or lines");
  }
  {
    Gltf g = Box();
    g.doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
    g.doc["extensionsUsed"] = {"KHR_draco_mesh_compression"};
    ExpectOneLineError(g.WriteGlb("draco.glb"), "KHR_draco_mesh_compression");
  }
  {
    Gltf g = Box();
    std::vector<uint8_t> nan(12);
    const float v = std::nanf("");
    for (int k = 0; k < 3; ++k) std::memcpy(&nan[4 * k], &v, 4);
    std::copy(nan.begin(), nan.end(), g.bin.begin() + 12);  // vertex 1
    ExpectOneLineError(g.WriteGlb("nan.glb"), "vertex 1: a coordinate is not finite");
  }
}

TEST(Gltf, ExternalUrisStayInTheFolder) {
  Gltf g = Box();
  const fs::path dir = TempDir("jail");
  WriteBytes(TempDir() / "outside.bin", g.bin);
  for (const std::string& uri :
       {std::string("../outside.bin"), std::string("sub/../../outside.bin"),
        (TempDir() / "outside.bin").string(), "file://" + (TempDir() / "outside.bin").string(),
        std::string("http://example.com/box.bin"), std::string("%2E%2E/outside.bin")}) {
    SCOPED_TRACE(uri);
    json d = g.doc;
    d["buffers"] = json::array({{{"byteLength", g.bin.size()}, {"uri", uri}}});
    const fs::path path = dir / "escape.gltf";
    WriteText(path, d.dump());
    ExpectOneLineError(path.string(), "buffer 0: uri");
  }
  // A link in the folder that leads out of it.
  std::error_code error;
  fs::remove(dir / "link.bin", error);
  fs::create_symlink(TempDir() / "outside.bin", dir / "link.bin", error);
  if (!error) {
    json d = g.doc;
    d["buffers"] = json::array({{{"byteLength", g.bin.size()}, {"uri", "link.bin"}}});
    WriteText(dir / "link.gltf", d.dump());
    ExpectOneLineError((dir / "link.gltf").string(), "leads out of the glTF's folder");
  }
  // A missing file beside it.
  json d = g.doc;
  d["buffers"] = json::array({{{"byteLength", g.bin.size()}, {"uri", "missing.bin"}}});
  WriteText(dir / "missing.gltf", d.dump());
  ExpectOneLineError((dir / "missing.gltf").string(), "missing.bin");
}

// ---------------------------------------------------------------------------
// The shared data's .glb files against the .obj of the same subject.

struct SharedGlb {
  std::string glb;
  std::string obj;  // the same subject in the pose the .glb's nodes give
  bool same_frame;  // the .obj is in the .glb's frame (else turned, below)
};

// Each shared .glb, skinned at its nodes' transforms, against the .obj that
// the data's curators skinned at the same transforms with their own tools
// (welded at 1e-5): the same vertex and face counts, and every vertex of
// the .glb within 1e-5 of one of the .obj's.
TEST(Gltf, SharedGlbFilesMatchTheirObj) {
  const fs::path data = POSEINIT_SHARED_DATA;
  if (!fs::is_directory(data)) GTEST_SKIP() << "shared data folder " << data << " is absent";
  // male_base_mesh.obj was turned to face +Z and raised (its LICENSE.md:
  // -90 degrees about Y, then +0.99693 m); the .glb is in the source's frame.
  const std::vector<SharedGlb> subjects = {
      {"cesium_man/CesiumMan.glb", "cesium_man/cesium_man.obj", true},
      {"rigged_figure/RiggedFigure.glb", "rigged_figure/rigged_figure.obj", true},
      {"greenman/greenman.glb", "greenman/greenman.obj", true},
      {"male_base_mesh/male_base_mesh.glb", "male_base_mesh/male_base_mesh.obj", false},
      {"mannequiny/mannequiny-0.3.0.glb", "mannequiny/mannequiny.obj", true}};
  int found = 0;
  for (const SharedGlb& s : subjects) {
    if (!fs::exists(data / s.glb) || !fs::exists(data / s.obj)) continue;
    ++found;
    SCOPED_TRACE(s.glb);
    const TriangleMesh glb = ReadMesh((data / s.glb).string());
    const TriangleMesh obj = ReadMesh((data / s.obj).string());
    EXPECT_EQ(glb.NumVertices(), obj.NumVertices());
    EXPECT_EQ(glb.NumFaces(), obj.NumFaces());
    std::vector<Eigen::Vector3d> expected;
    for (int v = 0; v < obj.NumVertices(); ++v) {
      const Eigen::Vector3d p = obj.vertices.row(v);
      // Back from the .obj's frame: x = z', y = y' - 0.99693, z = -x'.
      expected.push_back(s.same_frame ? p : Eigen::Vector3d(p.z(), p.y() - 0.99693, -p.x()));
    }
    ExpectVertices(glb, expected, s.same_frame ? 1e-5 : 1e-4);
  }
  if (found == 0) GTEST_SKIP() << "no .glb with its .obj under " << data;
}

}  // namespace
}  // namespace poseinit

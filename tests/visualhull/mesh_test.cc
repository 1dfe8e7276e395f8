// Copyright poseinit authors. Mesh input and output, topology and volume.
#include <gtest/gtest.h>
#include <unistd.h>

// OpenMesh's property vectors trip a false -Wmaybe-uninitialized in GCC 12.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#pragma GCC diagnostic pop
#include <nlohmann/json.hpp>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "poseinit/visualhull/mesh.h"
#include "poseinit/visualhull/mesh_check.h"
#include "poseinit/visualhull/mesh_io.h"
#include "test_meshes.h"
#include "test_util.h"

namespace poseinit {
namespace {

namespace fs = std::filesystem;
using testing_meshes::Concatenate;
using testing_meshes::MakeBox;
using testing_meshes::MakeIcosphere;
using testing_util::ErrorOf;
using testing_meshes::WriteFile;

fs::path TempDir() { return testing_util::TestDir("poseinit_mesh_test_"); }


TriangleMesh FromArrays(const std::vector<Eigen::Vector3d>& vertices,
                        const std::vector<std::array<int, 3>>& faces) {
  TriangleMesh mesh;
  mesh.vertices.resize(static_cast<int>(vertices.size()), 3);
  for (size_t i = 0; i < vertices.size(); ++i) mesh.vertices.row(i) = vertices[i];
  mesh.faces.resize(static_cast<int>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i) {
    mesh.faces.row(i) << faces[i][0], faces[i][1], faces[i][2];
  }
  return mesh;
}

// ---------------------------------------------------------------- reading

class MeshRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(MeshRoundTrip, KeepsVerticesAndFaces) {
  const std::string ext = GetParam();
  const TriangleMesh mesh = MakeIcosphere(2, 0.9, Eigen::Vector3d(0.1, 1.2, -0.3));
  const std::string path = (TempDir() / ("sphere" + ext)).string();
  WriteMesh(path, mesh);
  const TriangleMesh read = ReadMesh(path);
  ASSERT_EQ(read.NumFaces(), mesh.NumFaces());
  ASSERT_EQ(read.NumVertices(), mesh.NumVertices());
  if (ext == ".stl") {
    // STL stores triangles by position; the reader welds equal positions,
    // numbering vertices in order of first use. Compare face by face.
    for (int f = 0; f < mesh.NumFaces(); ++f) {
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d expected = mesh.vertices.row(mesh.faces(f, k));
        const Eigen::Vector3d actual = read.vertices.row(read.faces(f, k));
        ASSERT_LT((expected - actual).norm(), 1e-6) << "face " << f;
      }
    }
  } else {
    // Same vertices in the same order (to float precision), same faces.
    EXPECT_LT((read.vertices - mesh.vertices).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_EQ(read.faces, mesh.faces);
  }
  EXPECT_NEAR(MeshVolume(read), MeshVolume(mesh), 1e-5);
}

INSTANTIATE_TEST_SUITE_P(AllFormats, MeshRoundTrip,
                         ::testing::Values(".obj", ".off", ".ply", ".stl"),
                         [](const auto& info) { return info.param.substr(1); });

TEST(MeshIo, PlyIsBinary) {
  const std::string path = (TempDir() / "box.ply").string();
  WriteMesh(path, MakeBox(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()));
  std::ifstream in(path, std::ios::binary);
  std::string header((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(header.find("format binary_little_endian"), std::string::npos);
}

TEST(MeshIo, UpperCaseExtension) {
  const std::string path = (TempDir() / "box.OBJ").string();
  WriteMesh(path, MakeBox(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()));
  EXPECT_EQ(ReadMesh(path).NumFaces(), 12);
}

TEST(MeshIo, ObjPolygonsAreTriangulatedInFileOrder) {
  const std::string path = (TempDir() / "quad.obj").string();
  WriteFile(path,
            "# a quad and a pentagon, with texture coordinates and normals\n"
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 3 0 0\nv 3 1 0\n"
            "vt 0 0\nvn 0 0 1\n"
            "f 1/1/1 2/1/1 3/1/1 4/1/1\n"
            "f 2 5 6 7 3\n");
  const TriangleMesh mesh = ReadMesh(path);
  ASSERT_EQ(mesh.NumVertices(), 7);
  EXPECT_EQ(mesh.vertices.row(4), Eigen::RowVector3d(2, 0, 0));
  ASSERT_EQ(mesh.NumFaces(), 2 + 3);
  EXPECT_EQ(mesh.faces.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(mesh.faces.row(1), Eigen::RowVector3i(0, 2, 3));
  EXPECT_EQ(mesh.faces.row(2), Eigen::RowVector3i(1, 4, 5));
  EXPECT_EQ(mesh.faces.row(4), Eigen::RowVector3i(1, 6, 2));
}

TEST(MeshIo, ObjNegativeIndices) {
  const std::string path = (TempDir() / "negative.obj").string();
  WriteFile(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n");
  const TriangleMesh mesh = ReadMesh(path);
  ASSERT_EQ(mesh.NumFaces(), 1);
  EXPECT_EQ(mesh.faces.row(0), Eigen::RowVector3i(0, 1, 2));
}

TEST(MeshIo, NonManifoldFacesAreKeptAsInTheFile) {
  // Three triangles on the edge (0, 1): OpenMesh's halfedge mesh refuses the
  // third ("complex edge"); ReadMesh keeps all three, with no extra vertex.
  const std::string path = (TempDir() / "fin.obj").string();
  WriteFile(path,
            "v 0 0 0\nv 1 0 0\nv 0.5 1 0\nv 0.5 -1 0\nv 0.5 0 1\n"
            "f 1 2 3\nf 2 1 4\nf 1 2 5\n");
  const TriangleMesh mesh = ReadMesh(path);
  EXPECT_EQ(mesh.NumVertices(), 5);
  ASSERT_EQ(mesh.NumFaces(), 3);
  EXPECT_EQ(mesh.faces.row(2), Eigen::RowVector3i(0, 1, 4));
  EXPECT_EQ(AnalyzeMesh(mesh).num_nonmanifold_edges, 1);
}

TEST(MeshIo, SharedMeshesKeepObjVertexOrder) {
  const fs::path data(POSEINIT_SHARED_DATA);
  if (!fs::is_directory(data)) {
    GTEST_SKIP() << "shared data folder " << data << " is absent";
  }
  int checked = 0, checked_labels = 0;
  for (const auto& entry : fs::recursive_directory_iterator(data)) {
    if (entry.path().extension() != ".obj") continue;
    // The positions of the file's "v" lines, parsed here by hand.
    std::ifstream in(entry.path());
    std::vector<Eigen::Vector3d> expected;
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("v ", 0) != 0) continue;
      std::istringstream fields(line.substr(2));
      Eigen::Vector3d p;
      fields >> p.x() >> p.y() >> p.z();
      expected.push_back(p);
    }
    const TriangleMesh mesh = ReadMesh(entry.path().string());
    ASSERT_EQ(mesh.NumVertices(), static_cast<int>(expected.size())) << entry.path();
    for (size_t i = 0; i < expected.size(); ++i) {
      ASSERT_LT((Eigen::Vector3d(mesh.vertices.row(i)) - expected[i]).norm(),
                1e-5 * (1.0 + expected[i].norm()))
          << entry.path() << " vertex " << i;
    }
    // The per-vertex labels and the truth JSON index the same vertices: the
    // centroid of each label's vertices and the extremity vertex's position
    // must match the JSON.
    const std::string stem = entry.path().stem().string();
    const fs::path labels = entry.path().parent_path() / (stem + "_vertex_labels.txt");
    fs::path truth = entry.path().parent_path() / (stem + "_joints.json");
    if (!fs::exists(truth)) {  // makehuman_body.obj: makehuman_joints.json
      truth = entry.path().parent_path() /
              (entry.path().parent_path().filename().string() + "_joints.json");
    }
    if (fs::exists(labels) && fs::exists(truth)) {
      std::ifstream label_in(labels);
      std::vector<int> label_of;
      while (std::getline(label_in, line)) {
        if (line.empty() || line[0] == '#') continue;
        label_of.push_back(std::stoi(line));
      }
      ASSERT_EQ(static_cast<int>(label_of.size()), mesh.NumVertices()) << labels;
      const nlohmann::json json = nlohmann::json::parse(std::ifstream(truth));
      const char* names[] = {"", "head", "left_hand", "right_hand", "left_foot",
                             "right_foot"};
      for (int label = 1; label <= 5; ++label) {
        if (!json["labels"].contains(names[label])) continue;
        const nlohmann::json& part = json["labels"][names[label]];
        if (!part.contains("extremity_vertex") || part["extremity_vertex"].is_null()) {
          continue;
        }
        const int tip = part["extremity_vertex"].get<int>();
        const Eigen::Vector3d tip_position(part["extremity_position"][0].get<double>(),
                                           part["extremity_position"][1].get<double>(),
                                           part["extremity_position"][2].get<double>());
        EXPECT_LT((Eigen::Vector3d(mesh.vertices.row(tip)) - tip_position).norm(), 1e-4)
            << truth << " " << names[label];
        EXPECT_EQ(label_of[tip], label) << truth << " " << names[label];
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        int count = 0;
        for (int v = 0; v < mesh.NumVertices(); ++v) {
          if (label_of[v] != label) continue;
          sum += mesh.vertices.row(v);
          ++count;
        }
        EXPECT_EQ(count, part["vertex_count"].get<int>()) << truth << " " << names[label];
        const Eigen::Vector3d centroid(part["centroid"][0].get<double>(),
                                       part["centroid"][1].get<double>(),
                                       part["centroid"][2].get<double>());
        EXPECT_LT((sum / std::max(count, 1) - centroid).norm(), 1e-4)
            << truth << " " << names[label];
      }
      ++checked_labels;
    }
    const MeshTopology topology = AnalyzeMesh(mesh);
    if (entry.path().parent_path().filename() == "mannequiny") {
      // The GDQuest mannequin is 59 separate parts with open seams, as the
      // data's README says (label-mesh repairs it).
      EXPECT_GT(topology.num_components, 1) << entry.path();
    } else {
      EXPECT_TRUE(topology.IsClosedManifold()) << entry.path() << ": " << topology.Describe();
      EXPECT_EQ(topology.num_components, 1) << entry.path();
      EXPECT_GT(MeshVolume(mesh), 0) << entry.path();
    }
    ++checked;
  }
  EXPECT_GE(checked, 4);
  EXPECT_GE(checked_labels, 4);
}

// ------------------------------------------------------------ bad files

TEST(MeshIo, ThreadsReadingAndWritingAtOnceAgree) {
  // OpenMesh's streams and readers are process-wide: evaluate --meshes,
  // reading on two workers, crashed about once in ten runs before the IO
  // was held to one thread at a time.
  const TriangleMesh sphere = MakeIcosphere(2);
  std::vector<std::string> paths;
  for (const char* ext : {".obj", ".ply", ".off", ".stl"}) {
    paths.push_back((TempDir() / (std::string("shared") + ext)).string());
    WriteMesh(paths.back(), sphere);
  }
  std::vector<TriangleMesh> expected;
  for (const std::string& path : paths) expected.push_back(ReadMesh(path));
  std::atomic<int> mismatches{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t]() {
      for (int round = 0; round < 25; ++round) {
        const size_t k = static_cast<size_t>(t + round) % paths.size();
        try {  // unlocked, reads came out empty or garbled
          const TriangleMesh read = ReadMesh(paths[k]);
          if (read.vertices != expected[k].vertices || read.faces != expected[k].faces) {
            ++mismatches;
          }
          WriteMesh((TempDir() / ("thread" + std::to_string(t) + ".obj")).string(), read);
        } catch (...) {
          ++mismatches;
        }
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(mismatches.load(), 0);
}

TEST(MeshIo, MissingFileNamesThePath) {
  const std::string path = (TempDir() / "nope.obj").string();
  const std::string message = ErrorOf([&] { ReadMesh(path); });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("no such file"), std::string::npos) << message;
}

TEST(MeshIo, GarbageThrowsNamingThePath) {
  std::string garbage;
  for (int i = 0; i < 4000; ++i) garbage += static_cast<char>((i * 7919) % 251);
  for (const std::string ext : {".obj", ".off", ".ply", ".stl"}) {
    const std::string path = (TempDir() / ("garbage" + ext)).string();
    WriteFile(path, garbage);
    const std::string message = ErrorOf([&] { ReadMesh(path); });
    EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
  }
}

TEST(MeshIo, EmptyFilesThrow) {
  for (const std::string ext : {".obj", ".off", ".ply", ".stl"}) {
    const std::string path = (TempDir() / ("empty" + ext)).string();
    WriteFile(path, "");
    const std::string message = ErrorOf([&] { ReadMesh(path); });
    EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
  }
}

TEST(MeshIo, NoFacesThrows) {
  const std::string path = (TempDir() / "points.obj").string();
  WriteFile(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  const std::string message = ErrorOf([&] { ReadMesh(path); });
  EXPECT_NE(message.find(path + ": no faces"), std::string::npos) << message;

  const std::string off = (TempDir() / "points.off").string();
  WriteFile(off, "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n");
  EXPECT_NE(ErrorOf([&] { ReadMesh(off); }).find(off + ": no faces"),
            std::string::npos);
}

TEST(MeshIo, FaceIndexOutOfRangeThrows) {
  const std::string path = (TempDir() / "bad_index.obj").string();
  WriteFile(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  const std::string message = ErrorOf([&] { ReadMesh(path); });
  EXPECT_NE(message.find(path + ": "), std::string::npos) << message;
  EXPECT_NE(message.find("face 0"), std::string::npos) << message;
}

TEST(MeshIo, UnknownExtensionThrows) {
  const std::string path = (TempDir() / "mesh.xyz").string();
  WriteFile(path, "v 0 0 0\n");
  EXPECT_NE(ErrorOf([&] { ReadMesh(path); }).find("unknown mesh format"),
            std::string::npos);
  // The list of formats names glTF's two extensions.
  EXPECT_NE(ErrorOf([&] { ReadMesh(path); }).find(".gltf, .glb"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { WriteMesh(path, MakeIcosphere(0)); }).find(path),
            std::string::npos);
  // glTF is read, not written.
  const std::string glb = (TempDir() / "out.glb").string();
  EXPECT_NE(ErrorOf([&] { WriteMesh(glb, MakeIcosphere(0)); }).find("unknown mesh format"),
            std::string::npos);
}

TEST(MeshIo, GltfByteLimitIsChecked) {
  MeshReadOptions options;
  EXPECT_TRUE(options.Check());
  options.max_file_bytes = 0;
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("max_file_bytes"), std::string::npos) << why;
  const std::string path = (TempDir() / "limit.gltf").string();
  WriteFile(path, "{\"asset\": {\"version\": \"2.0\"}}");
  EXPECT_NE(ErrorOf([&] { ReadMesh(path, options); }).find("mesh read options"), std::string::npos);
}

TEST(MeshIo, UnwritablePathThrows) {
  const std::string path = (TempDir() / "no" / "such" / "dir" / "m.ply").string();
  const std::string message = ErrorOf([&] { WriteMesh(path, MakeIcosphere(0)); });
  EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
}

TEST(MeshIo, WriteRejectsBadFaceIndex) {
  TriangleMesh mesh = MakeIcosphere(0);
  mesh.faces(3, 1) = 99;
  const std::string path = (TempDir() / "bad.obj").string();
  EXPECT_NE(ErrorOf([&] { WriteMesh(path, mesh); }).find("face 3"), std::string::npos);
}

// -------------------------------------------------------------- topology

// The same counts from OpenMesh's halfedge mesh, for meshes it accepts.
void ExpectAgreesWithOpenMesh(const TriangleMesh& mesh, const MeshTopology& topology) {
  using OmMesh = OpenMesh::TriMesh_ArrayKernelT<>;
  OmMesh om;
  std::vector<OmMesh::VertexHandle> handles;
  for (int v = 0; v < mesh.NumVertices(); ++v) {
    handles.push_back(om.add_vertex(OmMesh::Point(
        mesh.vertices(v, 0), mesh.vertices(v, 1), mesh.vertices(v, 2))));
  }
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    ASSERT_TRUE(om.add_face(handles[mesh.faces(f, 0)], handles[mesh.faces(f, 1)],
                            handles[mesh.faces(f, 2)])
                    .is_valid());
  }
  int boundary = 0, nonmanifold = 0, used = 0;
  for (const auto edge : om.edges()) boundary += om.is_boundary(edge);
  for (const auto vertex : om.vertices()) {
    if (om.is_isolated(vertex)) continue;
    ++used;
    nonmanifold += !om.is_manifold(vertex);
  }
  EXPECT_EQ(topology.num_boundary_edges, boundary);
  EXPECT_EQ(topology.num_nonmanifold_vertices, nonmanifold);
  EXPECT_EQ(topology.euler_characteristic,
            used - static_cast<int>(om.n_edges()) + static_cast<int>(om.n_faces()));
}

TEST(MeshCheck, ClosedIcosphere) {
  const TriangleMesh mesh = MakeIcosphere(3);
  const MeshTopology topology = AnalyzeMesh(mesh);
  EXPECT_EQ(topology.num_vertices, 642);
  EXPECT_EQ(topology.num_faces, 1280);
  EXPECT_EQ(topology.num_components, 1);
  EXPECT_TRUE(topology.IsClosedManifold());
  EXPECT_EQ(topology.num_degenerate_faces, 0);
  EXPECT_EQ(topology.euler_characteristic, 2);
  EXPECT_EQ(topology.Describe().rfind("closed 2-manifold, 1 component, genus 0", 0), 0u)
      << topology.Describe();
  ExpectAgreesWithOpenMesh(mesh, topology);
}

TEST(MeshCheck, OpenMeshHasBoundary) {
  TriangleMesh mesh = MakeIcosphere(2);
  // Drop two adjacent faces (sharing an edge): a hole bounded by 4 edges.
  int other = -1;
  for (int f = 1; f < mesh.NumFaces() && other < 0; ++f) {
    int shared = 0;
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) shared += mesh.faces(0, a) == mesh.faces(f, b);
    }
    if (shared == 2) other = f;
  }
  ASSERT_GT(other, 0);
  TriangleMesh open;
  open.vertices = mesh.vertices;
  open.faces.resize(mesh.NumFaces() - 2, 3);
  for (int f = 0, g = 0; f < mesh.NumFaces(); ++f) {
    if (f != 0 && f != other) open.faces.row(g++) = mesh.faces.row(f);
  }
  const MeshTopology topology = AnalyzeMesh(open);
  EXPECT_EQ(topology.num_boundary_edges, 4);
  EXPECT_EQ(topology.num_nonmanifold_edges, 0);
  EXPECT_EQ(topology.num_nonmanifold_vertices, 0);
  EXPECT_FALSE(topology.IsClosedManifold());
  EXPECT_EQ(topology.euler_characteristic, 1);  // a disc
  EXPECT_NE(topology.Describe().find("4 boundary edges"), std::string::npos)
      << topology.Describe();
  ExpectAgreesWithOpenMesh(open, topology);
}

TEST(MeshCheck, TwoParts) {
  const TriangleMesh mesh =
      Concatenate(MakeIcosphere(1), MakeBox(Eigen::Vector3d(3, 0, 0), Eigen::Vector3d(4, 1, 1)));
  const MeshTopology topology = AnalyzeMesh(mesh);
  EXPECT_EQ(topology.num_components, 2);
  EXPECT_TRUE(topology.IsClosedManifold());
  EXPECT_EQ(topology.euler_characteristic, 4);
  EXPECT_NE(topology.Describe().find("2 components"), std::string::npos);
  ExpectAgreesWithOpenMesh(mesh, topology);
}

TEST(MeshCheck, UnreferencedVerticesAreNotComponents) {
  TriangleMesh mesh = MakeIcosphere(1);
  mesh.vertices.conservativeResize(mesh.NumVertices() + 2, 3);
  mesh.vertices.bottomRows(2).setZero();
  const MeshTopology topology = AnalyzeMesh(mesh);
  EXPECT_EQ(topology.num_components, 1);
  EXPECT_EQ(topology.euler_characteristic, 2);
}

TEST(MeshCheck, ThreeFacesOnOneEdge) {
  const TriangleMesh mesh = FromArrays(
      {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}},
      {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}});
  const MeshTopology topology = AnalyzeMesh(mesh);
  EXPECT_EQ(topology.num_nonmanifold_edges, 1);
  EXPECT_EQ(topology.num_boundary_edges, 6);
  EXPECT_EQ(topology.num_components, 1);
  EXPECT_FALSE(topology.IsClosedManifold());
  EXPECT_NE(topology.Describe().find("1 non-manifold edge"), std::string::npos)
      << topology.Describe();
}

TEST(MeshCheck, BowTieVertex) {
  // Two triangles that share only vertex 0.
  const TriangleMesh mesh = FromArrays(
      {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}},
      {{0, 1, 2}, {0, 3, 4}});
  const MeshTopology topology = AnalyzeMesh(mesh);
  EXPECT_EQ(topology.num_nonmanifold_vertices, 1);
  EXPECT_EQ(topology.num_nonmanifold_edges, 0);
  EXPECT_EQ(topology.num_components, 1);
  ExpectAgreesWithOpenMesh(mesh, topology);
}

TEST(MeshCheck, TwoSpheresTouchingAtAVertex) {
  // Closed, but not a manifold: the shared vertex has two fans.
  TriangleMesh a = MakeIcosphere(1);
  TriangleMesh b = MakeIcosphere(1, 1.0, Eigen::Vector3d(2, 0, 0));
  TriangleMesh mesh = Concatenate(a, b);
  // Vertex of b nearest to a, glued onto a's vertex (1, 0, 0)-most.
  int va = 0, vb = a.NumVertices();
  for (int v = 0; v < a.NumVertices(); ++v) {
    if (a.vertices(v, 0) > a.vertices(va, 0)) va = v;
  }
  for (int v = a.NumVertices(); v < mesh.NumVertices(); ++v) {
    if (mesh.vertices(v, 0) < mesh.vertices(vb, 0)) vb = v;
  }
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      if (mesh.faces(f, k) == vb) mesh.faces(f, k) = va;
    }
  }
  const MeshTopology topology = AnalyzeMesh(mesh);
  EXPECT_EQ(topology.num_boundary_edges, 0);
  EXPECT_EQ(topology.num_nonmanifold_edges, 0);
  EXPECT_EQ(topology.num_nonmanifold_vertices, 1);
  EXPECT_EQ(topology.num_components, 1);
  EXPECT_FALSE(topology.IsClosedManifold());
}

TEST(MeshCheck, Torus) {
  // A 12 x 8 grid wrapped both ways: genus 1.
  const int n = 12, m = 8;
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> faces;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) {
      const double u = 2 * M_PI * i / n, v = 2 * M_PI * j / m;
      vertices.emplace_back((2 + 0.5 * std::cos(v)) * std::cos(u),
                            (2 + 0.5 * std::cos(v)) * std::sin(u), 0.5 * std::sin(v));
      const int a = i * m + j, b = ((i + 1) % n) * m + j,
                c = ((i + 1) % n) * m + (j + 1) % m, d = i * m + (j + 1) % m;
      faces.push_back({a, b, c});
      faces.push_back({a, c, d});
    }
  }
  const TriangleMesh mesh = FromArrays(vertices, faces);
  const MeshTopology topology = AnalyzeMesh(mesh);
  EXPECT_TRUE(topology.IsClosedManifold());
  EXPECT_EQ(topology.euler_characteristic, 0);
  EXPECT_NE(topology.Describe().find("genus 1"), std::string::npos) << topology.Describe();
  EXPECT_NEAR(MeshVolume(mesh), 2 * M_PI * M_PI * 2 * 0.25, 0.2 * 2 * M_PI * M_PI * 2 * 0.25);
}

TEST(MeshCheck, DegenerateFaces) {
  const TriangleMesh mesh = FromArrays(
      {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}},
      {{0, 1, 2}, {0, 0, 1}, {0, 1, 3}, {0, 1, 7}});
  const MeshTopology topology = AnalyzeMesh(mesh);
  // A repeated vertex, three collinear vertices, an index out of range.
  EXPECT_EQ(topology.num_degenerate_faces, 3);
  EXPECT_NE(topology.Describe().find("3 degenerate faces"), std::string::npos);
}

TEST(MeshCheck, EmptyMesh) {
  const MeshTopology topology = AnalyzeMesh(TriangleMesh());
  EXPECT_EQ(topology.num_components, 0);
  EXPECT_EQ(topology.euler_characteristic, 0);
  EXPECT_FALSE(topology.Describe().empty());
}

// ---------------------------------------------------------------- volume

TEST(MeshVolume, UnitCube) {
  EXPECT_NEAR(MeshVolume(MakeBox(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones())), 1.0,
              1e-12);
  const TriangleMesh far_box =
      MakeBox(Eigen::Vector3d(1e3, -2e3, 5e2), Eigen::Vector3d(1e3 + 1, -2e3 + 2, 5e2 + 3));
  EXPECT_NEAR(MeshVolume(far_box), 6.0, 1e-9);
}

TEST(MeshVolume, InwardFacesGiveNegativeVolume) {
  TriangleMesh box = MakeBox(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  box.faces.col(1).swap(box.faces.col(2));
  EXPECT_NEAR(MeshVolume(box), -1.0, 1e-12);
}

TEST(MeshVolume, Icosphere) {
  const double r = 0.7;
  const double volume = MeshVolume(MakeIcosphere(5, r));
  const double ball = 4.0 / 3.0 * M_PI * r * r * r;
  EXPECT_LT(volume, ball);  // inscribed
  EXPECT_NEAR(volume / ball, 1.0, 1e-3);
}

}  // namespace
}  // namespace poseinit

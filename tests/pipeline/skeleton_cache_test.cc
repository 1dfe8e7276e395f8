// Copyright poseinit authors. The skeleton cache: exact round trip, file
// names from the mesh and the options, bad files, and labelling that reads
// back the same skeleton.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "poseinit/pipeline/label.h"
#include "poseinit/pipeline/skeleton_io.h"
#include "poseinit/visualhull/synthetic_human.h"
#include "../visualhull/test_util.h"

namespace poseinit {
namespace {

std::filesystem::path TestDir(const std::string& name) {
  return testing_util::TestDir("skeleton_cache_test_", name, /*fresh=*/true);
}

CurveSkeleton Sample() {
  CurveSkeleton skeleton;
  skeleton.positions = {{0.1, 0.2, 0.3}, {1.0 / 3.0, -2.5e-7, 4}, {5, 6, 7}};
  skeleton.radius = {0.01, 0.02, 1.0 / 7.0};
  skeleton.edges = {{0, 1}, {1, 2}};
  skeleton.mesh_vertices = {{0, 4}, {}, {1, 2, 3}};
  return skeleton;
}

TEST(SkeletonCacheTest, RoundTripIsExact) {
  const std::string path = (TestDir("round_trip") / "a.skel").string();
  const CurveSkeleton written = Sample();
  WriteCachedSkeleton(path, written);
  CurveSkeleton read;
  ASSERT_TRUE(ReadCachedSkeleton(path, &read));
  ASSERT_EQ(read.positions.size(), written.positions.size());
  for (size_t i = 0; i < written.positions.size(); ++i) {
    EXPECT_EQ(read.positions[i], written.positions[i]);
    EXPECT_EQ(read.radius[i], written.radius[i]);
    EXPECT_EQ(read.mesh_vertices[i], written.mesh_vertices[i]);
  }
  EXPECT_EQ(read.edges, written.edges);
  // No temporary file is left beside it.
  int files = 0;
  for ([[maybe_unused]] const auto& entry :
       std::filesystem::directory_iterator(std::filesystem::path(path).parent_path())) {
    ++files;
  }
  EXPECT_EQ(files, 1);
}

TEST(SkeletonCacheTest, MissingFileIsNotAnError) {
  CurveSkeleton read = Sample();
  EXPECT_FALSE(ReadCachedSkeleton((TestDir("missing") / "none.skel").string(), &read));
  EXPECT_EQ(read.positions.size(), 3u);  // untouched
}

TEST(SkeletonCacheTest, BadFilesAreRefusedNamingThem) {
  const std::filesystem::path dir = TestDir("bad");
  const std::string good = (dir / "good.skel").string();
  WriteCachedSkeleton(good, Sample());
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto write = [&](const std::string& name, const std::string& content) {
    const std::string path = (dir / name).string();
    std::ofstream(path, std::ios::binary) << content;
    return path;
  };
  const std::string truncated = write("truncated.skel", bytes.substr(0, bytes.size() - 3));
  const std::string longer = write("longer.skel", bytes + "x");
  const std::string text = write("text.skel", "{\"not\": \"a skeleton\"}\n");
  // A vertex count far beyond the file's 3 vertices: refused before
  // anything is allocated.
  std::string huge = bytes;
  const size_t counts_at = std::string("poseinit skeleton cache 1\n").size();
  huge[counts_at + 7] = 0x10;  // the top byte of the vertex count
  const std::string too_many = write("huge.skel", huge);
  std::string nan_radius = bytes;
  for (size_t k = 0; k < 8; ++k) nan_radius[counts_at + 16 + 24 + k] = '\xff';
  const std::string not_finite = write("nan.skel", nan_radius);
  std::string bad_edge = bytes;
  bad_edge[bad_edge.size() - 4] = 9;  // the last edge's second end: vertex 9 of 3
  const std::string out_of_range = write("edge.skel", bad_edge);
  for (const std::string& path :
       {truncated, longer, text, out_of_range, too_many, not_finite}) {
    CurveSkeleton read;
    const std::string message =
        testing_util::ErrorOf([&]() { ReadCachedSkeleton(path, &read); });
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find("not a skeleton cache file"), std::string::npos) << message;
  }
  EXPECT_NE(testing_util::ErrorOf([&]() {
              WriteCachedSkeleton((dir / "no_such_folder" / "a.skel").string(), Sample());
            }).find("cannot write"),
            std::string::npos);
}

TEST(SkeletonCacheTest, NameDependsOnTheMeshAndTheOptions) {
  SkeletonMeshVertices vertices(4, 3);
  vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  SkeletonMeshFaces faces(4, 3);
  faces << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  const SkeletonOptions options;
  const std::string name = SkeletonCacheName(vertices, faces, options);
  EXPECT_EQ(name.size(), 16u + 5u);
  EXPECT_EQ(name.substr(16), ".skel");
  EXPECT_EQ(SkeletonCacheName(vertices, faces, options), name);
  SkeletonMeshVertices moved = vertices;
  moved(3, 2) = 1.0 + 1e-12;
  EXPECT_NE(SkeletonCacheName(moved, faces, options), name);
  SkeletonMeshFaces flipped = faces;
  std::swap(flipped(0, 1), flipped(0, 2));
  EXPECT_NE(SkeletonCacheName(vertices, flipped, options), name);
  SkeletonOptions other = options;
  other.max_iterations = 499;
  EXPECT_NE(SkeletonCacheName(vertices, faces, other), name);
  other = options;
  other.is_medially_centered = false;
  EXPECT_NE(SkeletonCacheName(vertices, faces, other), name);
}

TEST(SkeletonCacheTest, LabellingReadsBackTheSameSkeleton) {
  const SyntheticHuman human = MakeSyntheticHuman(NamedPose("walking"), BodyShape());
  LabelOptions options;
  options.skeleton_cache = TestDir("label").string();
  const LabelResult first = LabelMesh(human.mesh, "walking", options);
  // The cache holds the skeleton of the mesh that flowed: the prepared
  // mesh in its shape's frame; the result has it turned back.
  ASSERT_TRUE(first.preparation.has_value());
  const PreparedMesh& prepared = *first.preparation;
  const auto turned_out = [&prepared](CurveSkeleton skeleton) {
    FromShapeFrame(prepared.frame, &skeleton.positions);
    return skeleton.positions;
  };
  const std::string file =
      (std::filesystem::path(options.skeleton_cache) /
       SkeletonCacheName(prepared.canonical_mesh.vertices, prepared.canonical_mesh.faces,
                         options.skeleton))
          .string();
  CurveSkeleton kept;
  ASSERT_TRUE(ReadCachedSkeleton(file, &kept));
  ASSERT_EQ(kept.positions.size(), first.skeleton.positions.size());
  const std::vector<Eigen::Vector3d> kept_out = turned_out(kept);
  for (size_t i = 0; i < kept.positions.size(); ++i) {
    EXPECT_EQ(kept_out[i], first.skeleton.positions[i]);
  }
  // Plant a marked skeleton (moved 1 mm along x): the next run must use
  // it, not compute its own.
  CurveSkeleton planted = kept;
  for (Eigen::Vector3d& p : planted.positions) p.x() += 0.001;
  WriteCachedSkeleton(file, planted);
  const LabelResult second = LabelMesh(human.mesh, "walking", options);
  ASSERT_EQ(second.skeleton.positions.size(), planted.positions.size());
  const std::vector<Eigen::Vector3d> planted_out = turned_out(planted);
  for (size_t i = 0; i < planted.positions.size(); ++i) {
    EXPECT_EQ(second.skeleton.positions[i], planted_out[i]);
  }
  const LabelResult third = LabelMesh(human.mesh, "walking", options);
  ASSERT_EQ(third.labels.size(), second.labels.size());
  for (size_t i = 0; i < second.labels.size(); ++i) {
    EXPECT_EQ(third.labels[i].found, second.labels[i].found);
    EXPECT_EQ(third.labels[i].position, second.labels[i].position) << second.labels[i].name;
  }
  EXPECT_EQ(third.subject.facing, second.subject.facing);
  // A damaged file is computed again and replaced.
  std::ofstream(file, std::ios::binary) << "damaged";
  const LabelResult fourth = LabelMesh(human.mesh, "walking", options);
  EXPECT_GT(fourth.skeleton.positions.size(), 0u);
  CurveSkeleton replaced;
  ASSERT_TRUE(ReadCachedSkeleton(file, &replaced));
  EXPECT_EQ(replaced.positions.size(), fourth.skeleton.positions.size());
}

}  // namespace
}  // namespace poseinit

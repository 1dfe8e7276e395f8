// Copyright poseinit authors. The outputs of 'poseinit skeleton'.
#include "poseinit/pipeline/skeleton_io.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "poseinit/core/file_write.h"
#include "poseinit/core/json_io.h"

namespace poseinit {
namespace {

nlohmann::json Point(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

// 64-bit FNV-1a over raw bytes.
class Fnv1a {
 public:
  void Add(const void* data, size_t size) {
    const unsigned char* bytes = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < size; ++i) {
      hash_ = (hash_ ^ bytes[i]) * 1099511628211ull;
    }
  }
  template <typename T>
  void Add(const T& value) {
    Add(&value, sizeof(value));
  }
  uint64_t hash() const { return hash_; }

 private:
  uint64_t hash_ = 14695981039346656037ull;
};

constexpr char kCacheMagic[] = "poseinit skeleton cache 1\n";

template <typename T>
void Put(std::ostream& out, const T& value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof(value));
}

template <typename T>
bool Get(std::istream& in, T* value) {
  return static_cast<bool>(in.read(reinterpret_cast<char*>(value), sizeof(*value)));
}

}  // namespace

std::string SkeletonOptionsJson(const SkeletonOptions& s, const SkeletonTreeOptions& t) {
  const nlohmann::ordered_json json = {
      {"skeleton",
       {{"max_triangle_angle", s.max_triangle_angle},
        {"min_edge_length", s.min_edge_length},
        {"quality_speed_tradeoff", s.quality_speed_tradeoff},
        {"medially_centered_speed_tradeoff", s.medially_centered_speed_tradeoff},
        {"area_variation_factor", s.area_variation_factor},
        {"max_iterations", s.max_iterations},
        {"is_medially_centered", s.is_medially_centered},
        {"max_vertices", s.max_vertices}}},
      {"tree",
       {{"spur_radius_factor", t.spur_radius_factor},
        {"merge_radius_factor", t.merge_radius_factor},
        {"max_candidates", t.max_candidates}}}};
  return json.dump();
}

std::string SkeletonCacheName(const SkeletonMeshVertices& vertices,
                              const SkeletonMeshFaces& faces, const SkeletonOptions& options) {
  Fnv1a hash;
  // The file format's version (in the magic line) too: a new format, or a
  // new skeleton algorithm with a new version, gets new names.
  hash.Add(kCacheMagic, sizeof(kCacheMagic) - 1);
  hash.Add(static_cast<int64_t>(vertices.rows()));
  hash.Add(vertices.data(), sizeof(double) * vertices.size());
  hash.Add(static_cast<int64_t>(faces.rows()));
  hash.Add(faces.data(), sizeof(int) * faces.size());
  hash.Add(options.max_triangle_angle);
  hash.Add(options.min_edge_length);
  hash.Add(options.quality_speed_tradeoff);
  hash.Add(options.medially_centered_speed_tradeoff);
  hash.Add(options.area_variation_factor);
  hash.Add(options.max_iterations);
  hash.Add(options.is_medially_centered);
  hash.Add(options.max_vertices);
  char name[32];
  std::snprintf(name, sizeof(name), "%016llx.skel",
                static_cast<unsigned long long>(hash.hash()));
  return name;
}

bool ReadCachedSkeleton(const std::string& path, CurveSkeleton* skeleton) {
  std::error_code error;
  if (!std::filesystem::exists(path, error)) return false;
  const auto bad = [&path](const std::string& why) {
    return std::invalid_argument(path + ": not a skeleton cache file (" + why + ")");
  };
  // The size from the open stream, so that it is this file's even when a
  // writer renames another into place meanwhile.
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) {
    throw std::invalid_argument(path + ": cannot read the skeleton cache file (" +
                                std::string(std::strerror(errno)) + ")");
  }
  const std::streamoff end = in.tellg();
  in.seekg(0);
  if (end < 0 || !in) throw bad("size");
  const uintmax_t size = static_cast<uintmax_t>(end);
  std::string magic(sizeof(kCacheMagic) - 1, '\0');
  if (!in.read(magic.data(), magic.size()) || magic != kCacheMagic) throw bad("header");
  // Sizes in bytes: a vertex is 3 + 1 doubles and a count, then its mesh
  // vertices; an edge two ints. Counts are checked against what the file
  // holds before anything is allocated.
  constexpr uintmax_t kVertexBytes = 4 * sizeof(double) + sizeof(int64_t);
  constexpr uintmax_t kEdgeBytes = 2 * sizeof(int);
  int64_t num_vertices = 0;
  int64_t num_edges = 0;
  uintmax_t left = size - magic.size() - 2 * sizeof(int64_t);
  if (size < magic.size() + 2 * sizeof(int64_t) || !Get(in, &num_vertices) ||
      !Get(in, &num_edges) || num_vertices < 0 || num_edges < 0 ||
      static_cast<uintmax_t>(num_vertices) > left / kVertexBytes ||
      static_cast<uintmax_t>(num_edges) > left / kEdgeBytes ||
      static_cast<uintmax_t>(num_vertices) * kVertexBytes +
              static_cast<uintmax_t>(num_edges) * kEdgeBytes > left) {
    throw bad("counts");
  }
  left -= static_cast<uintmax_t>(num_vertices) * kVertexBytes +
          static_cast<uintmax_t>(num_edges) * kEdgeBytes;
  CurveSkeleton read;
  read.positions.resize(num_vertices);
  read.radius.resize(num_vertices);
  read.mesh_vertices.resize(num_vertices);
  read.edges.resize(num_edges);
  for (int64_t i = 0; i < num_vertices; ++i) {
    Eigen::Vector3d& p = read.positions[i];
    int64_t count = 0;
    if (!Get(in, &p.x()) || !Get(in, &p.y()) || !Get(in, &p.z()) || !Get(in, &read.radius[i]) ||
        !Get(in, &count) || count < 0 || static_cast<uintmax_t>(count) > left / sizeof(int) ||
        !p.allFinite() || !(read.radius[i] >= 0 && std::isfinite(read.radius[i]))) {
      throw bad("vertex " + std::to_string(i));
    }
    left -= static_cast<uintmax_t>(count) * sizeof(int);
    read.mesh_vertices[i].resize(count);
    for (int& v : read.mesh_vertices[i]) {
      if (!Get(in, &v) || v < 0) throw bad("vertex " + std::to_string(i));
    }
  }
  for (std::array<int, 2>& e : read.edges) {
    if (!Get(in, &e[0]) || !Get(in, &e[1]) || e[0] < 0 || e[1] < 0 || e[0] >= num_vertices ||
        e[1] >= num_vertices) {
      throw bad("edges");
    }
  }
  char extra = 0;
  if (in.read(&extra, 1)) throw bad("trailing bytes");
  *skeleton = std::move(read);
  return true;
}

void WriteCachedSkeleton(const std::string& path, const CurveSkeleton& skeleton) {
  // A temporary name of this process and call, renamed into place: a
  // reader sees the old file or the new one, never half of one.
  static std::atomic<uint64_t> counter{0};
  const std::string temporary = path + ".tmp" + std::to_string(::getpid()) + "_" +
                                std::to_string(counter.fetch_add(1));
  const auto fail = [&path, &temporary](const std::string& why) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    return std::invalid_argument(path + ": cannot write the skeleton cache file (" + why + ")");
  };
  {
    std::ofstream out(temporary, std::ios::binary);
    if (!out) throw fail(std::strerror(errno));
    out.write(kCacheMagic, sizeof(kCacheMagic) - 1);
    Put(out, static_cast<int64_t>(skeleton.positions.size()));
    Put(out, static_cast<int64_t>(skeleton.edges.size()));
    for (size_t i = 0; i < skeleton.positions.size(); ++i) {
      const Eigen::Vector3d& p = skeleton.positions[i];
      Put(out, p.x());
      Put(out, p.y());
      Put(out, p.z());
      Put(out, i < skeleton.radius.size() ? skeleton.radius[i] : 0.0);
      const std::vector<int> none;
      const std::vector<int>& collapsed =
          i < skeleton.mesh_vertices.size() ? skeleton.mesh_vertices[i] : none;
      Put(out, static_cast<int64_t>(collapsed.size()));
      for (const int v : collapsed) Put(out, v);
    }
    for (const std::array<int, 2>& e : skeleton.edges) {
      Put(out, e[0]);
      Put(out, e[1]);
    }
    out.close();
    if (!out) throw fail(std::strerror(errno));
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) throw fail(error.message());
}

int NearestSkeletonVertex(const CurveSkeleton& skeleton, const Eigen::Vector3d& p) {
  int best = -1;
  double best_distance = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < skeleton.positions.size(); ++i) {
    const double d = (skeleton.positions[i] - p).squaredNorm();
    if (d < best_distance) {
      best_distance = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

std::string DataTreeJson(const SkeletonTree& tree, const CurveSkeleton& skeleton,
                         const SkeletonRunInfo& info, int indent) {
  nlohmann::json json = nlohmann::json::parse(TreeToJson(tree.tree, -1));
  nlohmann::json& vertices = json["vertices"];
  for (size_t i = 0; i < vertices.size() && i < tree.radius.size(); ++i) {
    vertices[i]["radius"] = tree.radius[i];
  }
  nlohmann::json& edges = json["edges"];
  for (size_t e = 0; e < edges.size() && e < tree.polylines.size(); ++e) {
    nlohmann::json polyline = nlohmann::json::array();
    for (const Eigen::Vector3d& p : tree.polylines[e]) polyline.push_back(Point(p));
    edges[e]["polyline"] = polyline;
  }
  json["source"] = {{"mesh", info.mesh_path},
                    {"vertices", info.num_mesh_vertices},
                    {"faces", info.num_mesh_faces},
                    {"skeleton_vertices", skeleton.positions.size()},
                    {"skeleton_edges", skeleton.edges.size()}};
  json["preparation"] = {{"repaired", info.repaired},
                         {"reduced", info.reduced},
                         {"refined", info.refined},
                         {"input_problem", info.input_problem},
                         {"vertices_before", info.num_mesh_vertices},
                         {"faces_before", info.num_mesh_faces},
                         {"vertices_after", info.prepared_vertices},
                         {"faces_after", info.prepared_faces},
                         {"remesh_spacing", info.remesh_spacing},
                         {"parts_dropped", info.parts_dropped},
                         {"target_vertices", info.target_vertices}};
  json["options"] =
      nlohmann::json::parse(SkeletonOptionsJson(info.skeleton_options, info.tree_options));
  nlohmann::json cuts = nlohmann::json::array();
  for (const Eigen::Vector3d& p : tree.cuts) cuts.push_back(Point(p));
  json["candidates"] = {{"count", info.num_candidates},
                        {"index", info.candidate_index},
                        {"loops_broken", tree.num_loops_broken},
                        {"cuts", cuts},
                        {"costs", info.candidate_costs},
                        {"pattern", info.choice_pattern},
                        {"mode", info.choice_mode},
                        {"cost", info.choice_cost}};
  json["timings"] = {{"read_s", info.read_seconds},
                     {"prepare_s", info.prepare_seconds},
                     {"skeleton_s", info.skeleton_seconds},
                     {"tree_s", info.tree_seconds},
                     {"choose_s", info.choose_seconds}};
  return json.dump(indent);
}

void WriteSkeletonPly(const std::string& path, const CurveSkeleton& skeleton,
                      const SkeletonTree& tree) {
  // 0: chain point, 1: leaf, 2: junction (or isolated vertex).
  std::vector<int> kind(skeleton.positions.size(), 0);
  for (const TreeVertex& vertex : tree.tree.Vertices()) {
    if (!vertex.position) continue;
    const Eigen::Vector3d p((*vertex.position)[0], (*vertex.position)[1],
                            (*vertex.position)[2]);
    const int nearest = NearestSkeletonVertex(skeleton, p);
    if (nearest >= 0) kind[nearest] = vertex.label == "leaf" ? 1 : 2;
  }
  static const int kColours[3][3] = {{160, 160, 160}, {230, 30, 30}, {30, 60, 230}};
  std::ostringstream out;
  out << "ply\nformat ascii 1.0\ncomment poseinit curve skeleton: red leaves, blue "
         "junctions, grey chain points\n"
      << "element vertex " << skeleton.positions.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "element edge " << skeleton.edges.size() << "\n"
      << "property int vertex1\nproperty int vertex2\nend_header\n";
  out.precision(9);
  for (size_t i = 0; i < skeleton.positions.size(); ++i) {
    const Eigen::Vector3d& p = skeleton.positions[i];
    const int* c = kColours[kind[i]];
    out << p.x() << " " << p.y() << " " << p.z() << " " << c[0] << " " << c[1] << " "
        << c[2] << "\n";
  }
  for (const std::array<int, 2>& edge : skeleton.edges) {
    out << edge[0] << " " << edge[1] << "\n";
  }
  WriteFileBytes(path, out.str());
}

}  // namespace poseinit

// Copyright poseinit authors.
//
// glTF 2.0 input (.gltf with embedded or external buffers, .glb) for
// ReadMesh, through Debian's TinyGLTF (libtinygltf, 2.7; the header is used
// as a declaration only, the code is the shared library's). TinyGLTF parses
// the JSON and fills the buffers; it checks little else, so everything this
// file reads is checked here first: the GLB header and chunks (TinyGLTF 2.7
// lets a BIN chunk run 8 bytes past the file), the JSON's nesting (TinyGLTF
// copies `extras` recursively), every buffer's URI (only files in the
// glTF's own folder, through file-system callbacks of ours, never its
// defaults, which expand paths with wordexp), then every index, accessor
// and bufferView against the buffer it reads, and the node tree (a node
// reached twice is an error). Images are never decoded (an image loader
// that ignores them) and external images are never read.
//
// What is read: the default scene (`scene`, else scene 0; all root nodes
// when there are no scenes), each node's mesh with the node's transform
// (matrix, or translation * rotation * scale) composed down the hierarchy;
// triangle primitives (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN), their
// POSITION and indices; a skinned mesh is skinned (linear blend, JOINTS_n
// and WEIGHTS_n) at the nodes' own transforms, the pose a viewer shows
// when no animation plays. Points and lines, morph targets, normals,
// texture coordinates, materials, cameras and animations are ignored: the
// mesh comes out as the node transforms pose it, in the file's units and
// axes (glTF: metres, +Y up, front +Z), without any conversion.
#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include <Eigen/Geometry>

#include "poseinit/core/json_io.h"
#include "poseinit/visualhull/mesh_io.h"

namespace poseinit {
namespace internal {

TriangleMesh ReadGltfMesh(const std::string& path, uintmax_t file_size,
                          const MeshReadOptions& options);

namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const std::string& path, const std::string& problem) {
  throw std::invalid_argument(path + ": " + problem);
}

// A name from the file, shown in an error: printable, at most 60 characters.
std::string Shown(const std::string& text) {
  std::string shown = text.substr(0, 60);
  for (char& c : shown) {
    if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
  }
  if (text.size() > 60) shown += "...";
  return shown;
}

// TinyGLTF's messages, several lines each, as one line.
std::string OneLine(const std::string& text) {
  std::string line;
  bool gap = false;
  for (const char c : text) {
    if (c == '\n' || c == '\r') {
      gap = !line.empty();
      continue;
    }
    if (gap) line += "; ";
    gap = false;
    line += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  }
  if (line.size() > 300) line = line.substr(0, 300) + "...";
  return line;
}

uint32_t Le32(const unsigned char* p) {
  return static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 |
         static_cast<uint32_t>(p[2]) << 16 | static_cast<uint32_t>(p[3]) << 24;
}

// A URI decoded exactly as TinyGLTF 2.7 decodes a buffer's URI before it
// looks for the file (its dlib::urldecode: '+' is a space, '%' and the two
// characters after it one byte, a character that is not a hex digit
// counting 0), so that the files allowed below are the ones it asks for.
unsigned char FromHex(unsigned char c) {
  if (c >= '0' && c <= '9') return static_cast<unsigned char>(c - '0');
  if (c >= 'a' && c <= 'f') return static_cast<unsigned char>(c - 'a' + 10);
  if (c >= 'A' && c <= 'F') return static_cast<unsigned char>(c - 'A' + 10);
  return 0;
}

std::string UrlDecode(const std::string& uri) {
  std::string out;
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '+') {
      out += ' ';
    } else if (uri[i] == '%' && uri.size() > i + 2) {
      out += static_cast<char>(FromHex(static_cast<unsigned char>(uri[i + 1])) << 4 |
                               FromHex(static_cast<unsigned char>(uri[i + 2])));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

// Why a buffer's (decoded) URI may not be read, or "" when it names a file
// in the glTF's folder or below it.
std::string UriProblem(const std::string& uri) {
  if (uri.empty()) return "an empty uri";
  if (uri.find(':') != std::string::npos) {
    return "a uri with a scheme or a drive (only files beside the glTF are read)";
  }
  if (uri.front() == '/' || uri.find('\\') != std::string::npos ||
      uri.find('\0') != std::string::npos) {
    return "an absolute path (only files beside the glTF are read)";
  }
  size_t at = 0;
  while (at <= uri.size()) {
    size_t end = uri.find('/', at);
    if (end == std::string::npos) end = uri.size();
    if (uri.compare(at, end - at, "..") == 0 && end - at == 2) {
      return "a path that leaves the glTF's folder ('..')";
    }
    at = end + 1;
  }
  return "";
}

// The files TinyGLTF may read: the buffers' own, in the glTF's folder,
// within the bytes left of the budget. Anything else (an external image, a
// path found through TinyGLTF's "." fallback) does not exist for it.
struct FileJail {
  std::string folder;             // the glTF's folder, as TinyGLTF joins it
  fs::path canonical_folder;      // the same, resolved
  std::set<std::string> allowed;  // folder + "/" + decoded uri
  int64_t budget = 0;             // bytes that may still be read
  std::string refused;            // why the last read was refused
};

bool JailFileExists(const std::string& file, void* user) {
  FileJail& jail = *static_cast<FileJail*>(user);
  if (jail.allowed.count(file) == 0) return false;
  std::error_code error;
  const fs::path resolved = fs::weakly_canonical(file, error);
  if (error) return false;
  const fs::path relative = resolved.lexically_relative(jail.canonical_folder);
  if (relative.empty() || *relative.begin() == "..") {
    jail.refused = "'" + Shown(file) + "' leads out of the glTF's folder (a link)";
    return false;
  }
  return fs::is_regular_file(resolved, error);
}

std::string JailExpandFilePath(const std::string& file, void*) { return file; }

bool JailReadWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& file,
                       void* user) {
  FileJail& jail = *static_cast<FileJail*>(user);
  if (!JailFileExists(file, user)) {
    if (err) *err = "not readable";
    return false;
  }
  std::error_code error;
  const uintmax_t size = fs::file_size(file, error);
  if (error) {
    if (err) *err = "cannot read its size";
    return false;
  }
  if (size > static_cast<uintmax_t>(jail.budget)) {
    jail.refused = "'" + Shown(fs::path(file).filename().string()) + "' has " +
                   std::to_string(size) + " bytes, more than the " + std::to_string(jail.budget) +
                   " left of the glTF's byte limit (MeshReadOptions::max_file_bytes)";
    if (err) *err = "too large";
    return false;
  }
  std::ifstream in(file, std::ios::binary);
  out->resize(static_cast<size_t>(size));
  if (!in || !in.read(reinterpret_cast<char*>(out->data()), static_cast<std::streamsize>(size))) {
    if (err) *err = "read error";
    return false;
  }
  jail.budget -= static_cast<int64_t>(size);
  return true;
}

bool JailWriteWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&,
                        void*) {
  if (err) *err = "poseinit does not write through the glTF reader";
  return false;
}

// Images are not decoded: the reader needs positions only.
bool IgnoreImage(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                 const unsigned char*, int, void*) {
  return true;
}

int ComponentSize(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

std::string ComponentName(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return "BYTE";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return "UNSIGNED_BYTE";
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return "SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_INT:
      return "INT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return "UNSIGNED_INT";
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return "FLOAT";
    default:
      return "component type " + std::to_string(component_type);
  }
}

// One component at p (little endian), as a double.
double Component(const unsigned char* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const double v = static_cast<int8_t>(p[0]);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      const double v = static_cast<int16_t>(static_cast<uint16_t>(p[0] | p[1] << 8));
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      const double v = static_cast<uint16_t>(p[0] | p[1] << 8);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return Le32(p);
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      const uint32_t bits = Le32(p);
      float f;
      std::memcpy(&f, &bits, 4);
      return f;
    }
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
}

// An accessor checked against its bufferView and buffer: the bytes of
// element i are at data + i * stride.
struct CheckedAccessor {
  const unsigned char* data = nullptr;
  size_t stride = 0;
  size_t count = 0;
  int component_type = 0;
  bool normalized = false;
};

class GltfReader {
 public:
  GltfReader(const std::string& path, const tinygltf::Model& model, const MeshReadOptions& options)
      : path_(path), model_(model), options_(options) {}

  TriangleMesh Read() {
    NodeWorlds();
    const std::vector<int> roots = Roots();
    // Depth first with an explicit stack (no recursion on the file's depth).
    std::vector<bool> reached(model_.nodes.size(), false);
    struct Visit {
      int node;
      Eigen::Matrix4d parent;
    };
    std::vector<Visit> stack;
    for (auto it = roots.rbegin(); it != roots.rend(); ++it) {
      stack.push_back({*it, Eigen::Matrix4d::Identity()});
    }
    while (!stack.empty()) {
      const Visit visit = stack.back();
      stack.pop_back();
      const tinygltf::Node& node = model_.nodes[visit.node];
      if (reached[visit.node]) {
        Fail(path_, NodeName(visit.node) +
                        " is reached twice from the scene (a cycle, or a node with two "
                        "parents)");
      }
      reached[visit.node] = true;
      const Eigen::Matrix4d world = visit.parent * LocalTransform(visit.node);
      if (node.mesh >= 0) {
        if (static_cast<size_t>(node.mesh) >= model_.meshes.size()) {
          Fail(path_, NodeName(visit.node) + ": mesh " + std::to_string(node.mesh) +
                          " does not exist (" + std::to_string(model_.meshes.size()) + " meshes)");
        }
        AddMesh(node.mesh, node.skin, world);
      } else if (node.mesh < -1) {
        Fail(path_,
             NodeName(visit.node) + ": mesh " + std::to_string(node.mesh) + " does not exist");
      }
      for (auto it = node.children.rbegin(); it != node.children.rend(); ++it) {
        if (*it < 0 || static_cast<size_t>(*it) >= model_.nodes.size()) {
          Fail(path_, NodeName(visit.node) + ": child node " + std::to_string(*it) +
                          " does not exist (" + std::to_string(model_.nodes.size()) + " nodes)");
        }
        stack.push_back({*it, world});
      }
    }
    return Finish();
  }

 private:
  std::string NodeName(int n) const {
    const std::string& name = model_.nodes[n].name;
    return "node " + std::to_string(n) + (name.empty() ? "" : " (" + Shown(name) + ")");
  }
  std::string PrimitiveName(int m, size_t p) const {
    const std::string& name = model_.meshes[m].name;
    return "mesh " + std::to_string(m) + (name.empty() ? "" : " (" + Shown(name) + ")") +
           ", primitive " + std::to_string(p);
  }

  // Every node's world transform (its parents' down from its root), for
  // the joints of skins; a node with two parents or in a cycle is an error.
  void NodeWorlds() {
    const int num_nodes = static_cast<int>(model_.nodes.size());
    std::vector<int> parent(model_.nodes.size(), -1);
    for (int n = 0; n < num_nodes; ++n) {
      for (const int c : model_.nodes[n].children) {
        if (c < 0 || c >= num_nodes) {
          Fail(path_, NodeName(n) + ": child node " + std::to_string(c) + " does not exist (" +
                          std::to_string(num_nodes) + " nodes)");
        }
        if (parent[c] >= 0 || c == n) {
          Fail(path_, NodeName(c) + " is reached twice (a child of " +
                          (c == n ? "itself" : NodeName(parent[c]) + " and " + NodeName(n)) + ")");
        }
        parent[c] = n;
      }
    }
    world_.assign(model_.nodes.size(), Eigen::Matrix4d::Identity());
    std::vector<bool> done(model_.nodes.size(), false);
    std::vector<int> stack;
    for (int n = 0; n < num_nodes; ++n) {
      if (parent[n] >= 0) continue;
      stack.push_back(n);
      while (!stack.empty()) {
        const int m = stack.back();
        stack.pop_back();
        world_[m] =
            (parent[m] >= 0 ? world_[parent[m]] : Eigen::Matrix4d::Identity()) * LocalTransform(m);
        done[m] = true;
        for (const int c : model_.nodes[m].children) stack.push_back(c);
      }
    }
    for (int n = 0; n < num_nodes; ++n) {
      if (!done[n]) Fail(path_, NodeName(n) + " is in a cycle of nodes (reached twice)");
    }
  }

  // The default scene's root nodes.
  std::vector<int> Roots() const {
    const int num_nodes = static_cast<int>(model_.nodes.size());
    if (model_.scenes.empty()) {
      // No scene: every node that is nobody's child.
      std::vector<bool> child(model_.nodes.size(), false);
      for (int n = 0; n < num_nodes; ++n) {
        for (const int c : model_.nodes[n].children) {
          if (c >= 0 && c < num_nodes) child[c] = true;
        }
      }
      std::vector<int> roots;
      for (int n = 0; n < num_nodes; ++n) {
        if (!child[n]) roots.push_back(n);
      }
      if (roots.empty() && num_nodes > 0) {
        Fail(path_, "no scene, and every node is another's child (a cycle)");
      }
      return roots;
    }
    const int scene = model_.defaultScene >= 0 ? model_.defaultScene : 0;
    if (static_cast<size_t>(scene) >= model_.scenes.size()) {
      Fail(path_, "the default scene " + std::to_string(scene) + " does not exist (" +
                      std::to_string(model_.scenes.size()) + " scenes)");
    }
    for (const int n : model_.scenes[scene].nodes) {
      if (n < 0 || n >= num_nodes) {
        Fail(path_, "scene " + std::to_string(scene) + ": node " + std::to_string(n) +
                        " does not exist (" + std::to_string(num_nodes) + " nodes)");
      }
    }
    return model_.scenes[scene].nodes;
  }

  Eigen::Matrix4d LocalTransform(int n) const {
    const tinygltf::Node& node = model_.nodes[n];
    const auto finite = [&](const std::vector<double>& values, const char* what) {
      for (const double v : values) {
        if (!std::isfinite(v)) Fail(path_, NodeName(n) + ": " + what + " is not finite");
      }
    };
    Eigen::Matrix4d local = Eigen::Matrix4d::Identity();
    if (!node.matrix.empty()) {
      if (node.matrix.size() != 16) {
        Fail(path_, NodeName(n) + ": a matrix of " + std::to_string(node.matrix.size()) +
                        " numbers (16 are needed)");
      }
      finite(node.matrix, "the matrix");
      for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r) local(r, c) = node.matrix[4 * c + r];  // column major
      }
      return local;
    }
    if (!node.translation.empty() && node.translation.size() != 3) {
      Fail(path_, NodeName(n) + ": a translation of " + std::to_string(node.translation.size()) +
                      " numbers (3 are needed)");
    }
    if (!node.rotation.empty() && node.rotation.size() != 4) {
      Fail(path_, NodeName(n) + ": a rotation of " + std::to_string(node.rotation.size()) +
                      " numbers (a quaternion x, y, z, w is needed)");
    }
    if (!node.scale.empty() && node.scale.size() != 3) {
      Fail(path_, NodeName(n) + ": a scale of " + std::to_string(node.scale.size()) +
                      " numbers (3 are needed)");
    }
    finite(node.translation, "the translation");
    finite(node.rotation, "the rotation");
    finite(node.scale, "the scale");
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    if (!node.rotation.empty()) {
      Eigen::Quaterniond q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
      if (!(q.norm() > 1e-12)) Fail(path_, NodeName(n) + ": the rotation quaternion is zero");
      rotation = q.normalized().toRotationMatrix();
    }
    Eigen::Vector3d scale(1, 1, 1);
    if (!node.scale.empty()) scale = Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]);
    local.topLeftCorner<3, 3>() = rotation * scale.asDiagonal();
    if (!node.translation.empty()) {
      local.topRightCorner<3, 1>() =
          Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]);
    }
    return local;
  }

  // Accessor `a` (what it is for: "POSITION", "indices") checked for
  // `components` components of the given types, at most `max_count`
  // elements (`limit` names the option that raises it).
  CheckedAccessor Check(const std::string& where, const std::string& what, int a, int components,
                        const std::vector<int>& types, size_t max_count,
                        const std::string& limit) const {
    const std::string name = where + ": " + what + " accessor " + std::to_string(a);
    if (a < 0 || static_cast<size_t>(a) >= model_.accessors.size()) {
      Fail(path_,
           name + " does not exist (" + std::to_string(model_.accessors.size()) + " accessors)");
    }
    const tinygltf::Accessor& accessor = model_.accessors[a];
    const int expected_type = components == 1   ? TINYGLTF_TYPE_SCALAR
                              : components == 3 ? TINYGLTF_TYPE_VEC3
                              : components == 4 ? TINYGLTF_TYPE_VEC4
                                                : TINYGLTF_TYPE_MAT4;
    if (accessor.type != expected_type) {
      Fail(path_, name + " is not a " +
                      (components == 1   ? "SCALAR"
                       : components == 3 ? "VEC3"
                       : components == 4 ? "VEC4"
                                         : "MAT4"));
    }
    if (std::find(types.begin(), types.end(), accessor.componentType) == types.end()) {
      Fail(path_, name + " has components of " + ComponentName(accessor.componentType) +
                      ", which are not read for " + what);
    }
    if (accessor.sparse.isSparse) Fail(path_, name + " is sparse (not read)");
    if (accessor.bufferView < 0) {
      Fail(path_, name + " has no bufferView (compressed data, e.g. Draco, is not read)");
    }
    if (accessor.count > max_count) {
      Fail(path_, name + " has " + std::to_string(accessor.count) + " elements, more than " +
                      std::to_string(max_count) + " (" +
                      (limit.rfind("--", 0) == 0 ? limit + " raises the limit" : limit) + ")");
    }
    if (static_cast<size_t>(accessor.bufferView) >= model_.bufferViews.size()) {
      Fail(path_, name + ": bufferView " + std::to_string(accessor.bufferView) +
                      " does not exist (" + std::to_string(model_.bufferViews.size()) +
                      " bufferViews)");
    }
    const tinygltf::BufferView& view = model_.bufferViews[accessor.bufferView];
    const std::string view_name = name + ": bufferView " + std::to_string(accessor.bufferView);
    if (view.buffer < 0 || static_cast<size_t>(view.buffer) >= model_.buffers.size()) {
      Fail(path_, view_name + ": buffer " + std::to_string(view.buffer) + " does not exist (" +
                      std::to_string(model_.buffers.size()) + " buffers)");
    }
    const std::vector<unsigned char>& data = model_.buffers[view.buffer].data;
    if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset) {
      Fail(path_, view_name + " (bytes " + std::to_string(view.byteOffset) + " + " +
                      std::to_string(view.byteLength) + ") reads past its buffer " +
                      std::to_string(view.buffer) + " of " + std::to_string(data.size()) +
                      " bytes");
    }
    const size_t element = static_cast<size_t>(components) * ComponentSize(accessor.componentType);
    const size_t stride = view.byteStride > 0 ? view.byteStride : element;
    if (stride < element) {
      Fail(path_, view_name + ": byteStride " + std::to_string(stride) +
                      " is less than the element's " + std::to_string(element) + " bytes");
    }
    if (accessor.count > 0) {
      const bool fits = accessor.byteOffset <= view.byteLength &&
                        accessor.count - 1 <= (view.byteLength - accessor.byteOffset) / stride;
      // (no overflow: stride * (count - 1) is at most the view's length)
      const size_t span = fits ? stride * (accessor.count - 1) + element : 0;
      if (!fits || span > view.byteLength - accessor.byteOffset) {
        Fail(path_, name + " reads past its buffer (" + std::to_string(accessor.count) +
                        " elements of " + std::to_string(element) + " bytes, stride " +
                        std::to_string(stride) + ", from byte " +
                        std::to_string(accessor.byteOffset) + " of bufferView " +
                        std::to_string(accessor.bufferView) + "'s " +
                        std::to_string(view.byteLength) + ")");
      }
    }
    CheckedAccessor checked;
    checked.data = data.data() + view.byteOffset + accessor.byteOffset;
    checked.stride = stride;
    checked.count = accessor.count;
    checked.component_type = accessor.componentType;
    checked.normalized = accessor.normalized;
    return checked;
  }

  // The joint matrices of skin `k` at the nodes' own transforms: joint
  // world transform times inverse bind matrix.
  std::vector<Eigen::Matrix4d> JointMatrices(int k, const std::string& where) const {
    if (k < 0 || static_cast<size_t>(k) >= model_.skins.size()) {
      Fail(path_, where + ": skin " + std::to_string(k) + " does not exist (" +
                      std::to_string(model_.skins.size()) + " skins)");
    }
    const tinygltf::Skin& skin = model_.skins[k];
    const std::string name = where + ": skin " + std::to_string(k);
    std::vector<Eigen::Matrix4d> joints(skin.joints.size(), Eigen::Matrix4d::Identity());
    CheckedAccessor inverse_binds;
    if (skin.inverseBindMatrices >= 0) {
      inverse_binds =
          Check(name, "inverseBindMatrices", skin.inverseBindMatrices, 16,
                {TINYGLTF_COMPONENT_TYPE_FLOAT}, skin.joints.size(), "one per joint of the skin");
      if (inverse_binds.count != skin.joints.size()) {
        Fail(path_, name + ": " + std::to_string(inverse_binds.count) +
                        " inverse bind matrices for " + std::to_string(skin.joints.size()) +
                        " joints");
      }
    }
    for (size_t j = 0; j < skin.joints.size(); ++j) {
      const int node = skin.joints[j];
      if (node < 0 || static_cast<size_t>(node) >= model_.nodes.size()) {
        Fail(path_, name + ": joint " + std::to_string(j) + " is node " + std::to_string(node) +
                        ", which does not exist");
      }
      Eigen::Matrix4d inverse_bind = Eigen::Matrix4d::Identity();
      if (skin.inverseBindMatrices >= 0) {
        const unsigned char* at = inverse_binds.data + j * inverse_binds.stride;
        for (int c = 0; c < 4; ++c) {
          for (int r = 0; r < 4; ++r) {
            inverse_bind(r, c) =
                Component(at + 4 * (4 * c + r), TINYGLTF_COMPONENT_TYPE_FLOAT, false);
          }
        }
        if (!inverse_bind.allFinite()) {
          Fail(path_, name + ": inverse bind matrix " + std::to_string(j) + " is not finite");
        }
      }
      joints[j] = world_[node] * inverse_bind;
    }
    return joints;
  }

  // The JOINTS_n / WEIGHTS_n pairs of a skinned primitive (n = 0, 1, ...),
  // checked for `count` vertices.
  struct SkinSet {
    CheckedAccessor ids, weights;
    std::string name;
  };
  std::vector<SkinSet> SkinSets(const tinygltf::Primitive& primitive, const std::string& where,
                                size_t count) const {
    std::vector<SkinSet> sets;
    for (int set = 0;; ++set) {
      const std::string joint_name = "JOINTS_" + std::to_string(set);
      const std::string weight_name = "WEIGHTS_" + std::to_string(set);
      const auto joint_attribute = primitive.attributes.find(joint_name);
      const auto weight_attribute = primitive.attributes.find(weight_name);
      if (joint_attribute == primitive.attributes.end() &&
          weight_attribute == primitive.attributes.end()) {
        if (set == 0) Fail(path_, where + ": a skinned mesh without JOINTS_0 and WEIGHTS_0");
        return sets;
      }
      if (joint_attribute == primitive.attributes.end() ||
          weight_attribute == primitive.attributes.end()) {
        Fail(path_, where + ": " + joint_name + " and " + weight_name + " do not come in a pair");
      }
      SkinSet entry;
      entry.name = weight_name;
      entry.ids =
          Check(where, joint_name, joint_attribute->second, 4,
                {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                count, "one per POSITION");
      entry.weights = Check(where, weight_name, weight_attribute->second, 4,
                            {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                             TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                            count, "one per POSITION");
      if (entry.ids.count != count || entry.weights.count != count) {
        Fail(path_, where + ": " + joint_name + " or " + weight_name +
                        " has another count than POSITION's " + std::to_string(count));
      }
      // Integer weights are normalized (glTF 2.0, 3.7.3.3).
      entry.weights.normalized = entry.weights.component_type != TINYGLTF_COMPONENT_TYPE_FLOAT;
      sets.push_back(entry);
    }
  }

  // Vertex i's skinning matrix: its joints' matrices weighted (the weights
  // divided by their sum), or `fallback` when it has no weight.
  Eigen::Matrix4d SkinMatrix(const std::vector<SkinSet>& sets, size_t i,
                             const std::vector<Eigen::Matrix4d>& joints,
                             const Eigen::Matrix4d& fallback, const std::string& where) const {
    Eigen::Matrix4d sum = Eigen::Matrix4d::Zero();
    double total = 0;
    for (const SkinSet& set : sets) {
      const int id_size = ComponentSize(set.ids.component_type);
      const int weight_size = ComponentSize(set.weights.component_type);
      for (int k = 0; k < 4; ++k) {
        const double w = Component(set.weights.data + i * set.weights.stride + k * weight_size,
                                   set.weights.component_type, set.weights.normalized);
        if (!std::isfinite(w) || w < 0) {
          Fail(path_, where + ": " + set.name + ", vertex " + std::to_string(i) +
                          ": a weight that is negative or not finite");
        }
        if (w == 0) continue;
        const size_t joint = static_cast<size_t>(Component(
            set.ids.data + i * set.ids.stride + k * id_size, set.ids.component_type, false));
        if (joint >= joints.size()) {
          Fail(path_, where + ": vertex " + std::to_string(i) + ": joint " + std::to_string(joint) +
                          " of a skin of " + std::to_string(joints.size()));
        }
        sum += w * joints[joint];
        total += w;
      }
    }
    return total > 0 ? Eigen::Matrix4d(sum / total) : fallback;
  }

  void AddMesh(int m, int skin, const Eigen::Matrix4d& world) {
    const tinygltf::Mesh& mesh = model_.meshes[m];
    const Eigen::Matrix3d linear = world.topLeftCorner<3, 3>();
    const Eigen::Vector3d offset = world.topRightCorner<3, 1>();
    // A transform that mirrors reverses the winding (glTF 2.0, 3.7.2.1).
    const bool mirrored = skin < 0 && linear.determinant() < 0;
    // A skin's joint matrices once per skin, however many meshes use it.
    static const std::vector<Eigen::Matrix4d> kNoJoints;
    if (skin >= 0 && joint_cache_.count(skin) == 0) {
      joint_cache_.emplace(skin, JointMatrices(skin, "mesh " + std::to_string(m)));
    }
    const std::vector<Eigen::Matrix4d>& joints = skin >= 0 ? joint_cache_.at(skin) : kNoJoints;
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      // Each placed primitive is work even when empty: at most max_faces of
      // them (one with a triangle adds a face), so that a few nodes that
      // instance a mesh of many primitives stay bounded.
      if (++num_placed_primitives_ > options_.max_faces) {
        Fail(path_, "more than " + std::to_string(options_.max_faces) +
                        " primitives placed by the scene's nodes (--max-mesh-faces raises the "
                        "limit)");
      }
      const tinygltf::Primitive& primitive = mesh.primitives[p];
      const std::string where = PrimitiveName(m, p);
      const int mode = primitive.mode;
      if (mode >= TINYGLTF_MODE_POINTS && mode <= TINYGLTF_MODE_LINE_STRIP) {
        ++num_skipped_primitives_;
        continue;
      }
      if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
          mode != TINYGLTF_MODE_TRIANGLE_FAN) {
        Fail(path_, where + ": mode " + std::to_string(mode) + " is not a glTF primitive mode");
      }
      const auto position = primitive.attributes.find("POSITION");
      if (position == primitive.attributes.end()) {
        Fail(path_, where + ": no POSITION attribute");
      }
      const size_t vertex_room =
          static_cast<size_t>(options_.max_vertices) -
          std::min(points_.size(), static_cast<size_t>(options_.max_vertices));
      const CheckedAccessor positions =
          Check(where, "POSITION", position->second, 3,
                {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                 TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT,
                 TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                vertex_room, "--max-mesh-vertices");
      const int64_t first = static_cast<int64_t>(points_.size());
      const int size = ComponentSize(positions.component_type);
      // A skinned mesh is placed by its joints (the mesh node's own
      // transform is ignored, glTF 2.0, 3.7.3.3), at the nodes' transforms.
      std::vector<SkinSet> skin_sets;
      if (skin >= 0) skin_sets = SkinSets(primitive, where, positions.count);
      for (size_t i = 0; i < positions.count; ++i) {
        const unsigned char* at = positions.data + i * positions.stride;
        Eigen::Vector3d local;
        for (int k = 0; k < 3; ++k) {
          local[k] = Component(at + k * size, positions.component_type, positions.normalized);
        }
        if (!local.allFinite()) {
          Fail(path_, where + ": POSITION accessor " + std::to_string(position->second) +
                          ", vertex " + std::to_string(i) + ": a coordinate is not finite");
        }
        Eigen::Vector3d v = linear * local + offset;
        if (skin >= 0) {
          const Eigen::Matrix4d m = SkinMatrix(skin_sets, i, joints, world, where);
          v = m.topLeftCorner<3, 3>() * local + m.topRightCorner<3, 1>();
        }
        std::array<float, 3> rounded;
        for (int k = 0; k < 3; ++k) {
          if (!(std::abs(v[k]) <= std::numeric_limits<float>::max())) {
            Fail(path_, where + ": vertex " + std::to_string(i) +
                            " is not finite after the node transforms");
          }
          rounded[k] = static_cast<float>(v[k]);
        }
        points_.push_back(rounded);
      }
      // The corners: the indices, or 0 .. count - 1.
      std::vector<uint32_t> corners;
      if (primitive.indices >= 0) {
        const CheckedAccessor indices =
            Check(where, "indices", primitive.indices, 1,
                  {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                   TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT},
                  CornerLimit(), "--max-mesh-faces");
        CountCorners(indices.count, where);
        corners.resize(indices.count);
        for (size_t i = 0; i < indices.count; ++i) {
          const unsigned char* at = indices.data + i * indices.stride;
          const uint32_t index = indices.component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE
                                     ? at[0]
                                 : indices.component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT
                                     ? static_cast<uint32_t>(at[0] | at[1] << 8)
                                     : Le32(at);
          if (index >= positions.count) {
            Fail(path_, where + ": indices accessor " + std::to_string(primitive.indices) +
                            ", index " + std::to_string(i) + " is " + std::to_string(index) +
                            ", past the " + std::to_string(positions.count) + " vertices");
          }
          corners[i] = index;
        }
      } else {
        if (positions.count > CornerLimit()) {
          Fail(path_, where + ": more than " + std::to_string(options_.max_faces) +
                          " triangles (--max-mesh-faces raises the limit)");
        }
        CountCorners(positions.count, where);
        corners.resize(positions.count);
        for (size_t i = 0; i < positions.count; ++i) corners[i] = static_cast<uint32_t>(i);
      }
      if (mode == TINYGLTF_MODE_TRIANGLES && corners.size() % 3 != 0) {
        Fail(path_, where + ": " + std::to_string(corners.size()) +
                        " corners, not a multiple of 3 (TRIANGLES)");
      }
      const auto add = [&](uint32_t a, uint32_t b, uint32_t c, bool drop_degenerate) {
        if (drop_degenerate && (a == b || b == c || a == c)) return;
        if (static_cast<int64_t>(triangles_.size()) >= options_.max_faces) {
          Fail(path_, where + ": more than " + std::to_string(options_.max_faces) +
                          " triangles (--max-mesh-faces raises the limit)");
        }
        if (mirrored) std::swap(b, c);
        triangles_.push_back({first + a, first + b, first + c});
      };
      if (mode == TINYGLTF_MODE_TRIANGLES) {
        for (size_t i = 0; i + 2 < corners.size(); i += 3) {
          add(corners[i], corners[i + 1], corners[i + 2], false);
        }
      } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        // Every other triangle reversed, so that all keep the first's
        // winding; degenerate ones (strip joins) dropped.
        for (size_t i = 0; i + 2 < corners.size(); ++i) {
          if (i % 2 == 0) {
            add(corners[i], corners[i + 1], corners[i + 2], true);
          } else {
            add(corners[i + 1], corners[i], corners[i + 2], true);
          }
        }
      } else {
        for (size_t i = 1; i + 1 < corners.size(); ++i) {
          add(corners[0], corners[i], corners[i + 1], true);
        }
      }
    }
  }

  // Identical positions become one vertex (as for STL: glTF repeats a
  // position for every normal and texture coordinate it has); a triangle
  // whose corners merge is dropped.
  TriangleMesh Finish() const {
    std::map<std::array<float, 3>, int> index_of;
    std::vector<int> merged(points_.size());
    std::vector<const std::array<float, 3>*> kept;
    for (size_t i = 0; i < points_.size(); ++i) {
      const auto found = index_of.emplace(points_[i], static_cast<int>(kept.size()));
      if (found.second) kept.push_back(&points_[i]);
      merged[i] = found.first->second;
    }
    std::vector<std::array<int, 3>> faces;
    faces.reserve(triangles_.size());
    for (const std::array<int64_t, 3>& t : triangles_) {
      const std::array<int, 3> f = {merged[t[0]], merged[t[1]], merged[t[2]]};
      if (f[0] != f[1] && f[1] != f[2] && f[0] != f[2]) faces.push_back(f);
    }
    if (faces.empty()) {
      std::string why =
          triangles_.empty() ? "no triangles" : "no triangles with 3 distinct corners";
      if (num_skipped_primitives_ > 0) {
        why += " (" + std::to_string(num_skipped_primitives_) +
               " primitives of points or lines are not read)";
      } else if (points_.empty()) {
        why += " in the default scene";
      }
      Fail(path_, why + "; a triangle mesh is needed");
    }
    TriangleMesh mesh;
    mesh.vertices.resize(static_cast<Eigen::Index>(kept.size()), 3);
    for (size_t i = 0; i < kept.size(); ++i) {
      for (int k = 0; k < 3; ++k) mesh.vertices(static_cast<Eigen::Index>(i), k) = (*kept[i])[k];
    }
    mesh.faces.resize(static_cast<Eigen::Index>(faces.size()), 3);
    for (size_t f = 0; f < faces.size(); ++f) {
      for (int k = 0; k < 3; ++k) mesh.faces(static_cast<Eigen::Index>(f), k) = faces[f][k];
    }
    return mesh;
  }

  // Adds `count` corners to those read so far: at most CornerLimit() in
  // all (degenerate triangles of strips are dropped, not counted as faces,
  // so the faces alone would not bound the work).
  void CountCorners(size_t count, const std::string& where) {
    if (count > CornerLimit() - num_corners_) {
      Fail(path_, where + ": more than " + std::to_string(CornerLimit()) +
                      " triangle corners in all (--max-mesh-faces raises the limit)");
    }
    num_corners_ += count;
  }

  // The most corners max_faces triangles can have (a strip's).
  size_t CornerLimit() const {
    const uint64_t faces = static_cast<uint64_t>(options_.max_faces);
    return faces > (std::numeric_limits<uint32_t>::max() - 2) / 3
               ? std::numeric_limits<uint32_t>::max()
               : static_cast<size_t>(3 * faces + 2);
  }

  const std::string& path_;
  const tinygltf::Model& model_;
  const MeshReadOptions& options_;
  std::vector<Eigen::Matrix4d> world_;  // every node's world transform
  std::vector<std::array<float, 3>> points_;
  std::vector<std::array<int64_t, 3>> triangles_;
  int num_skipped_primitives_ = 0;
  int64_t num_placed_primitives_ = 0;
  size_t num_corners_ = 0;
  std::map<int, std::vector<Eigen::Matrix4d>> joint_cache_;
};

// Checks the GLB container (12-byte header, the JSON chunk, an optional BIN
// chunk) and returns the JSON chunk's offset and length.
std::pair<size_t, size_t> CheckGlb(const std::string& path,
                                   const std::vector<unsigned char>& bytes) {
  if (bytes.size() < 20) {
    Fail(path, "a binary glTF of " + std::to_string(bytes.size()) +
                   " bytes (the header and the JSON chunk's need 20): truncated");
  }
  const uint32_t version = Le32(&bytes[4]);
  const uint32_t length = Le32(&bytes[8]);
  if (version != 2) {
    Fail(path, "binary glTF version " + std::to_string(version) + " (only 2 is read)");
  }
  if (length > bytes.size()) {
    Fail(path, "truncated: the binary glTF header says " + std::to_string(length) +
                   " bytes, the file has " + std::to_string(bytes.size()));
  }
  const uint64_t json_length = Le32(&bytes[12]);
  if (Le32(&bytes[16]) != 0x4E4F534Au) Fail(path, "the first chunk is not JSON");
  if (json_length == 0 || 20 + json_length > length) {
    Fail(path, "the JSON chunk (" + std::to_string(json_length) + " bytes) does not fit in the " +
                   std::to_string(length) + " bytes of the file: truncated");
  }
  const uint64_t bin_at = 20 + json_length;
  if (bin_at < length) {
    if (bin_at + 8 > length)
      Fail(path, "a chunk header is cut off at byte " + std::to_string(bin_at));
    const uint64_t bin_length = Le32(&bytes[bin_at]);
    if (bin_at + 8 + bin_length > length) {
      Fail(path, "the BIN chunk (" + std::to_string(bin_length) + " bytes at byte " +
                     std::to_string(bin_at + 8) + ") runs past the " + std::to_string(length) +
                     " bytes of the file: truncated");
    }
    if (Le32(&bytes[bin_at + 4]) != 0x004E4942u) Fail(path, "the second chunk is not BIN");
  }
  return {20, static_cast<size_t>(json_length)};
}

}  // namespace

TriangleMesh ReadGltfMesh(const std::string& path, uintmax_t file_size,
                          const MeshReadOptions& options) {
  if (file_size > static_cast<uintmax_t>(options.max_file_bytes)) {
    Fail(path, std::to_string(file_size) + " bytes, more than " +
                   std::to_string(options.max_file_bytes) +
                   " (the glTF byte limit, MeshReadOptions::max_file_bytes)");
  }
  std::vector<unsigned char> bytes(static_cast<size_t>(file_size));
  {
    std::ifstream in(path, std::ios::binary);
    if (!in || !in.read(reinterpret_cast<char*>(bytes.data()),
                        static_cast<std::streamsize>(bytes.size()))) {
      Fail(path, "cannot read the file");
    }
  }
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".glb" && !binary) {
    Fail(path, "not a binary glTF (the file does not start with 'glTF')");
  }
  size_t json_at = 0, json_length = bytes.size();
  if (binary) std::tie(json_at, json_length) = CheckGlb(path, bytes);
  const char* json = reinterpret_cast<const char*>(bytes.data()) + json_at;
  // TinyGLTF's copy of `extras` recurses once per level.
  if (JsonTooDeepAt(std::string_view(json, json_length), kMaxJsonDepth) !=
      std::string_view::npos) {
    Fail(path, "the JSON nests deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  }
  // The buffers' URIs, before TinyGLTF reads any file.
  FileJail jail;
  std::error_code error;
  const fs::path folder = fs::absolute(path, error).parent_path();
  jail.folder = folder.string();
  jail.canonical_folder = fs::weakly_canonical(folder, error);
  jail.budget = options.max_file_bytes - static_cast<int64_t>(file_size);
  {
    const nlohmann::json document = nlohmann::json::parse(json, json + json_length, nullptr, false);
    if (document.is_discarded() || !document.is_object()) {
      Fail(path,
           binary ? "the JSON chunk is not a JSON object" : "not a glTF file (not a JSON object)");
    }
    const auto buffers = document.find("buffers");
    if (buffers != document.end() && buffers->is_array()) {
      for (size_t b = 0; b < buffers->size(); ++b) {
        const nlohmann::json& buffer = (*buffers)[b];
        if (!buffer.is_object()) continue;
        const auto uri = buffer.find("uri");
        if (uri == buffer.end() || !uri->is_string()) continue;
        const std::string text = uri->get<std::string>();
        if (tinygltf::IsDataURI(text)) continue;
        if (text.rfind("data:", 0) == 0) {
          Fail(path, "buffer " + std::to_string(b) +
                         ": a data uri that is not base64 "
                         "application/octet-stream or application/gltf-buffer");
        }
        const std::string decoded = UrlDecode(text);
        const std::string problem = UriProblem(decoded);
        if (!problem.empty()) {
          Fail(path, "buffer " + std::to_string(b) + ": uri '" + Shown(text) + "' is " + problem);
        }
        jail.allowed.insert(jail.folder + "/" + decoded);
      }
    }
  }
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&IgnoreImage, nullptr);
  loader.SetFsCallbacks(
      {&JailFileExists, &JailExpandFilePath, &JailReadWholeFile, &JailWriteWholeFile, &jail});
  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  try {
    if (binary) {
      ok = loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(),
                                       static_cast<unsigned int>(bytes.size()), jail.folder);
    } else {
      ok = loader.LoadASCIIFromString(&model, &err, &warn, json,
                                      static_cast<unsigned int>(json_length), jail.folder);
    }
  } catch (const std::exception& e) {
    err = e.what();
    ok = false;
  }
  if (!ok) {
    if (!jail.refused.empty()) Fail(path, jail.refused);
    std::string message = OneLine(err);
    if (message.empty()) message = OneLine(warn);
    Fail(path, "not read by TinyGLTF: " + (message.empty() ? "no reason given" : message));
  }
  // Extensions that change where the geometry is (materials and the like
  // do not matter here).
  for (const std::string& required : model.extensionsRequired) {
    if (required == "KHR_draco_mesh_compression" || required == "EXT_meshopt_compression") {
      Fail(path, "its geometry is compressed (" + required + "), which is not read");
    }
  }
  return GltfReader(path, model, options).Read();
}

}  // namespace internal
}  // namespace poseinit

// Copyright poseinit authors. labels.json, the labelled skeleton PLY, the
// overlays and the inspect summary.
#include "poseinit/pipeline/labels_io.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include "poseinit/core/file_write.h"
#include "poseinit/core/json_io.h"
#include "poseinit/pipeline/overlay.h"
#include "poseinit/pipeline/skeleton_io.h"
#include "poseinit/visualhull/mesh_io.h"

namespace poseinit {
namespace {

using Json = nlohmann::ordered_json;

Json Point(const Eigen::Vector3d& p) { return Json::array({p.x(), p.y(), p.z()}); }

// A finite number, or null (JSON has no infinity).
Json Number(double value) { return std::isfinite(value) ? Json(value) : Json(nullptr); }

Json OptionsJson(const LabelOptions& o) {
  Json json;
  json["pattern"] = o.pattern ? "tree" : "body";
  json["height"] = o.height ? Json(*o.height) : Json(nullptr);
  json["up"] = o.up ? Point(*o.up) : Json(nullptr);
  json["facing"] = o.facing ? Point(*o.facing) : Json(nullptr);
  json["mode"] = ToString(o.mode);
  json["cost"] = ToString(o.cost);
  json["up_prior"] = o.up_prior;
  json["hull"] = {{"resolution", o.hull.resolution},
                  {"fill_holes_area", o.hull.fill_holes_area},
                  {"bbox", o.hull.bbox ? Json::array({Point(o.hull.bbox->min()),
                                                      Point(o.hull.bbox->max())})
                                       : Json(nullptr)},
                  {"voxel_size", o.hull.voxel_size},
                  {"outside", ToString(o.hull.outside)},
                  {"min_views", o.hull.min_views},
                  {"max_misses", o.hull.max_misses},
                  {"surface_offset", o.hull.surface_offset},
                  {"noisy_surface_offset", o.hull.noisy_surface_offset},
                  {"noisy_uncovered", o.hull.noisy_uncovered},
                  {"max_vertices", o.hull.max_vertices},
                  {"blur_sigma", o.hull.blur_sigma}};
  json["mesh_prep"] = {{"repair", o.mesh_prep.repair},
                       {"target_vertices", o.mesh_prep.target_vertices}};
  json["skeleton"] = {{"max_triangle_angle", o.skeleton.max_triangle_angle},
                      {"min_edge_length", o.skeleton.min_edge_length},
                      {"quality_speed_tradeoff", o.skeleton.quality_speed_tradeoff},
                      {"medially_centered_speed_tradeoff",
                       o.skeleton.medially_centered_speed_tradeoff},
                      {"area_variation_factor", o.skeleton.area_variation_factor},
                      {"max_iterations", o.skeleton.max_iterations}};
  json["tree"] = {{"spur_radius_factor", o.tree.spur_radius_factor},
                  {"merge_radius_factor", o.tree.merge_radius_factor},
                  {"max_candidates", o.tree.max_candidates}};
  return json;
}

}  // namespace

std::string TemporaryPathFor(const std::string& path);

namespace {

// The files of one result, written under temporary names in their folder
// (TemporaryPathFor) and renamed into place together by Commit; the
// temporaries of a writer that did not commit are removed.
class StagedFiles {
 public:
  explicit StagedFiles(std::string dir) : dir_(std::move(dir)) {}
  ~StagedFiles() {
    if (committed_) return;
    for (const auto& [name, temporary] : files_) ::unlink(temporary.c_str());
  }
  StagedFiles(const StagedFiles&) = delete;
  StagedFiles& operator=(const StagedFiles&) = delete;

  /// Writes NAME by `write(temporary path)`; an error names DIR/NAME, not
  /// the temporary.
  template <typename Write>
  void Add(const std::string& name, Write write) {
    const std::string temporary = TemporaryPath(dir_, name);
    files_.emplace_back(name, temporary);
    try {
      write(temporary);
    } catch (const std::invalid_argument& error) {
      std::string message = error.what();
      const std::string final_path = dir_ + "/" + name;
      for (size_t at = message.find(temporary); at != std::string::npos;
           at = message.find(temporary, at + final_path.size())) {
        message.replace(at, temporary.size(), final_path);
      }
      throw std::invalid_argument(message);
    }
  }

  /// The files added so far (name, temporary path).
  const std::vector<std::pair<std::string, std::string>>& files() const { return files_; }

  /// Puts the result in place: the old `last` (labels.json) is renamed
  /// aside first, the other files are renamed into place, the files of an
  /// earlier result that this one does not write (IsResultFile) are renamed
  /// aside, and `last` is renamed into place at the very end; what was put
  /// aside is removed after. A folder holding `last` thus always holds the
  /// complete result `last` describes.
  void Commit(const std::string& last) {
    std::set<std::string> names;
    for (const auto& [name, temporary] : files_) names.insert(name);
    std::vector<std::string> stale;
    std::error_code error;
    for (const std::filesystem::directory_entry& entry :
         std::filesystem::directory_iterator(dir_, error)) {
      const std::string name = entry.path().filename().string();
      if (IsResultFile(name) && !names.count(name) && name != last) stale.push_back(name);
    }
    // From here to the rename of `last` the folder holds no result: only
    // renames (files to discard are renamed aside, and removed after), so
    // that the window is as short as it can be.
    std::vector<std::string> discarded;
    const auto discard = [&](const std::string& name) {
      const std::string path = dir_ + "/" + name;
      const std::string aside = TemporaryPathFor(path + ".old");
      if (std::rename(path.c_str(), aside.c_str()) == 0) {
        discarded.push_back(aside);
      } else if (errno != ENOENT) {
        throw std::invalid_argument(path + ": cannot replace: " + std::strerror(errno));
      }
    };
    discard(last);
    const std::string* last_temporary = nullptr;
    for (const auto& [name, temporary] : files_) {
      if (name == last) {
        last_temporary = &temporary;
        continue;
      }
      Rename(temporary, dir_ + "/" + name);
    }
    for (const std::string& name : stale) discard(name);
    if (last_temporary != nullptr) Rename(*last_temporary, dir_ + "/" + last);
    committed_ = true;
    for (const std::string& aside : discarded) ::unlink(aside.c_str());
  }

  /// TemporaryPathFor(DIR/NAME).
  static std::string TemporaryPath(const std::string& dir, const std::string& name) {
    return TemporaryPathFor(dir + "/" + name);
  }

  /// Removes the temporaries in `dir` left by writers that died before
  /// their commit (their process is gone).
  static void RemoveAbandoned(const std::string& dir) {
    std::error_code error;
    for (const std::filesystem::directory_entry& entry :
         std::filesystem::directory_iterator(dir, error)) {
      const std::string name = entry.path().filename().string();
      const size_t at = name.rfind(".tmp-");
      if (name.empty() || name[0] != '.' || at == std::string::npos) continue;
      const size_t end = name.find('.', at + 5);
      const std::string digits =
          name.substr(at + 5, end == std::string::npos ? std::string::npos : end - at - 5);
      if (digits.empty() || digits.size() > 9 ||
          digits.find_first_not_of("0123456789") != std::string::npos) {
        continue;
      }
      const pid_t pid = static_cast<pid_t>(std::stol(digits));
      if (pid == ::getpid() || (::kill(pid, 0) != 0 && errno == ESRCH)) {
        std::filesystem::remove(entry.path(), error);
      }
    }
  }

  /// The names of the files WriteLabelOutputs writes: labels.json,
  /// skeleton.ply, hull.ply, contact_sheet.png, overlay_NN.png.
  static bool IsResultFile(const std::string& name) {
    if (name == "labels.json" || name == "skeleton.ply" || name == "hull.ply" ||
        name == "contact_sheet.png") {
      return true;
    }
    const std::string prefix = "overlay_", suffix = ".png";
    if (name.size() <= prefix.size() + suffix.size() || name.rfind(prefix, 0) != 0 ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) {
      return false;
    }
    const std::string digits =
        name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    return digits.find_first_not_of("0123456789") == std::string::npos;
  }

 private:
  static void Rename(const std::string& from, const std::string& to) {
    if (std::rename(from.c_str(), to.c_str()) != 0) {
      throw std::invalid_argument(to + ": cannot put in place: " + std::strerror(errno));
    }
  }

  std::string dir_;
  std::vector<std::pair<std::string, std::string>> files_;
  bool committed_ = false;
};

// 64-bit FNV-1a of a file's bytes, as 16 hex digits, and its size.
std::pair<std::string, uint64_t> HashFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  uint64_t hash = 14695981039346656037ull;
  uint64_t size = 0;
  char buffer[1 << 16];
  while (in) {
    in.read(buffer, sizeof(buffer));
    const std::streamsize n = in.gcount();
    for (std::streamsize i = 0; i < n; ++i) {
      hash = (hash ^ static_cast<unsigned char>(buffer[i])) * 1099511628211ull;
    }
    size += static_cast<uint64_t>(n);
  }
  if (in.bad()) throw std::invalid_argument(path + ": cannot read back");
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(hash));
  return {hex, size};
}

// The overlay of every view and the contact sheet, with their file names.
std::vector<std::pair<std::string, RgbImage>> OverlayImages(
    const LabelResult& result, const std::vector<OverlayView>& views) {
  SkeletonDrawing drawing;
  drawing.polylines = result.tree.polylines;
  for (const TreeVertex& vertex : result.tree.tree.Vertices()) {
    if (vertex.position) {
      drawing.tree_vertices.push_back(
          {(*vertex.position)[0], (*vertex.position)[1], (*vertex.position)[2]});
    }
  }
  for (const PartLabel& label : result.labels) {
    drawing.labels.push_back({label.name, label.found, label.position});
  }
  std::vector<std::pair<std::string, RgbImage>> images;
  std::vector<RgbImage> sheet;
  for (size_t i = 0; i < views.size(); ++i) {
    const OverlayView& view = views[i];
    RgbImage background;
    if (!view.image_path.empty()) {
      background = ReadRgbImage(view.image_path);
    } else {
      background = MaskToRgb(view.silhouette);
    }
    const int index = view.index >= 0 ? view.index : static_cast<int>(i);
    char name[32];
    std::snprintf(name, sizeof(name), "overlay_%02d.png", index);
    drawing.caption = "view " + std::to_string(index) +
                      (view.camera.name.empty() ? "" : " (" + view.camera.name + ")");
    images.emplace_back(name, DrawOverlay(view.camera, background, drawing));
    sheet.push_back(images.back().second);
  }
  if (!sheet.empty()) images.emplace_back("contact_sheet.png", ContactSheet(sheet));
  return images;
}

Json LabelsJsonObject(const LabelResult& result);

}  // namespace

std::string LabelsJson(const LabelResult& result, int indent) {
  return LabelsJsonObject(result).dump(indent);
}

namespace {

Json LabelsJsonObject(const LabelResult& result) {
  Json json;
  json["schema_version"] = 1;
  Json labels = Json::object();
  for (const PartLabel& label : result.labels) {
    labels[label.name] = {{"found", label.found},
                          {"position", label.found ? Point(label.position) : Json(nullptr)},
                          {"data_vertex", label.found ? Json(label.data_vertex) : Json(nullptr)}};
  }
  json["labels"] = labels;
  const LabelConfidence& c = result.confidence;
  Json runner_up = Json::object();
  for (const auto& [name, vertex] : c.runner_up_vertices) runner_up[name] = vertex;
  json["confidence"] = {
      {"cost", c.cost},
      {"pattern_weight", c.pattern_weight},
      {"relative_cost", c.relative_cost},
      {"poor_fit", c.poor_fit},
      {"margin", Number(c.margin)},
      {"relative_margin", Number(c.relative_margin)},
      {"runner_up", {{"changed", c.runner_up_part}, {"data_vertices", runner_up}}},
      {"sides",
       {{"rule",
         "left = up x facing; of two hands (feet), the one whose limb leaves the body "
         "further along left is the left one; margin = that separation along left / "
         "height"},
        {"hands_margin", c.hands_side_margin >= 0 ? Json(c.hands_side_margin) : Json(nullptr)},
        {"feet_margin", c.feet_side_margin >= 0 ? Json(c.feet_side_margin) : Json(nullptr)},
        {"facing_agreement", c.facing_agreement}}}};
  json["alignment"] = Json::parse(AlignmentToJson(result.alignment, -1));
  SkeletonRunInfo info;
  info.mesh_path = result.source;
  info.num_mesh_vertices = result.skeleton_mesh.NumVertices();
  info.num_mesh_faces = result.skeleton_mesh.NumFaces();
  info.skeleton_options = result.options.skeleton;
  info.tree_options = result.options.tree;
  info.num_candidates = static_cast<int>(result.candidate_costs.size());
  info.candidate_index = result.candidate_index;
  Json tree = Json::parse(DataTreeJson(result.tree, result.skeleton, info, -1));
  tree.erase("timings");
  json["data_tree"] = tree;
  const SubjectInfo& s = result.subject;
  json["subject"] = {{"height", s.height},
                     {"height_estimated", s.height_estimated},
                     {"up", Point(s.up)},
                     {"up_source", s.up_source},
                     {"facing", Point(s.facing)},
                     {"facing_source", s.facing_source},
                     {"left", Point(s.left)}};
  Json fits = Json::array();
  for (const ModelFit& fit : result.height_fits) {
    fits.push_back(
        {{"height", fit.height}, {"leg", fit.leg}, {"relative_cost", fit.relative_cost}});
  }
  json["subject"]["height_fits"] = fits;
  if (s.up_source == "estimated") {
    const bool other = std::isfinite(s.up_runner_up_relative_cost);
    json["subject"]["up_runner_up"] = {
        {"up", other ? Json(Point(s.up_runner_up)) : Json(nullptr)},
        {"relative_cost", other ? Json(s.up_runner_up_relative_cost) : Json(nullptr)},
        {"ambiguous", s.up_ambiguous}};
    Json tried = Json::array();
    for (const SubjectInfo::UpFit& fit : s.up_fits) {
      tried.push_back({{"up", Point(fit.up)},
                       {"relative_cost", fit.relative_cost},
                       {"poor_fit", fit.poor_fit},
                       {"ground_contacts", fit.ground_contacts}});
    }
    json["subject"]["up_fits"] = tried;
  }
  Json timings = Json::object();
  double total = 0;
  for (const auto& [stage, ms] : result.timings_ms) {
    timings[stage] = ms;
    total += ms;
  }
  timings["total"] = total;
  json["timings_ms"] = timings;

  Json source = {{"input", result.source},
                 {"kind", result.input_kind},
                 {"skeleton_mesh_vertices", result.skeleton_mesh.NumVertices()},
                 {"skeleton_vertices", result.skeleton.positions.size()}};
  if (result.hull) source["hull_vertices"] = result.hull->NumVertices();
  if (result.hull_surface_offset) source["hull_surface_offset"] = *result.hull_surface_offset;
  if (result.hull_uncovered_fraction) {
    source["hull_uncovered_fraction"] = *result.hull_uncovered_fraction;
  }
  if (result.preparation) {
    const PreparedMesh& prep = *result.preparation;
    source["mesh_preparation"] = {{"repaired", prep.repaired},
                                  {"reduced", prep.reduced},
                                  {"refined", prep.refined},
                                  {"method", prep.method},
                                  {"fallback", prep.fallback},
                                  {"input_precondition", prep.input_problem},
                                  {"input_vertices", prep.input_vertices},
                                  {"input_faces", prep.input_faces},
                                  {"output_vertices", prep.output_vertices},
                                  {"output_faces", prep.output_faces},
                                  {"input_genus", prep.input_genus},
                                  {"input_parts", prep.input_parts},
                                  {"output_genus", prep.output_genus},
                                  {"output_parts", prep.output_parts},
                                  {"unreferenced_vertices_removed", prep.num_unreferenced_removed}};
    {
      // The frame the mesh was resized in (its surface's centroid and
      // principal axes): where a turned mesh gets the same preparation.
      const ShapeFrame& frame = prep.frame;
      Json axes = Json::array();
      for (int c = 0; c < 3; ++c) {
        axes.push_back({frame.rotation(0, c), frame.rotation(1, c), frame.rotation(2, c)});
      }
      source["mesh_preparation"]["shape_frame"] = {
          {"centre", {frame.centre.x(), frame.centre.y(), frame.centre.z()}},
          {"axes", axes},
          {"spread", {frame.spread.x(), frame.spread.y(), frame.spread.z()}},
          {"sign_rules", frame.sign_rule},
          {"tie_broken", frame.tie_broken}};
    }
    if (prep.repaired && !prep.repair_summary.empty()) {
      source["mesh_preparation"]["repair"] = {{"summary", prep.repair_summary},
                                              {"steps", prep.repair_steps},
                                              {"lost_area_fraction", prep.lost_area_fraction},
                                              {"parts_dropped", prep.num_parts_dropped}};
    }
  }
  Json skipped = Json::array();
  if (result.silhouettes) {
    const SilhouetteSetRecord& set = *result.silhouettes;
    Json views = Json::array();
    for (size_t v = 0; v < set.view_indices.size(); ++v) {
      Json view = {{"index", set.view_indices[v]},
                   {"image", v < set.images.size() ? set.images[v] : std::string()}};
      if (v < set.thresholds.size()) {
        view["threshold"] = set.thresholds[v].threshold;
        view["threshold_source"] = set.thresholds[v].source;
        view["alpha"] = set.thresholds[v].alpha;
        view["bits"] = set.thresholds[v].bits;
      }
      views.push_back(view);
    }
    source["silhouettes"] = {{"camera_file", set.camera_file},
                             {"cameras", set.num_cameras},
                             {"views_used", set.view_indices.size()},
                             {"masks", set.options.masks.empty() ? Json(nullptr)
                                                                 : Json(set.options.masks)},
                             {"pairing", set.pairing},
                             {"threshold", set.threshold_summary},
                             {"views", views}};
    for (const SkippedView& view : set.skipped) {
      skipped.push_back({{"index", view.index},
                         {"name", view.name},
                         {"image", view.image},
                         {"reason", view.reason}});
    }
  }
  json["source"] = source;
  json["skipped_views"] = skipped;
  Json added = Json::array();
  const std::set<int> contacts(result.contact_leaves.begin(), result.contact_leaves.end());
  for (const int id : result.tree.added_leaves) {
    const int index = result.tree.tree.IndexOf(id);
    if (index >= 0 && result.tree.tree.Vertex(index).position) {
      added.push_back({{"id", id},
                       {"position", *result.tree.tree.Vertex(index).position},
                       {"at", contacts.count(id) ? "ground contact" : "peak"}});
    }
  }
  json["candidates"] = {{"count", result.candidate_costs.size()},
                        {"index", result.candidate_index},
                        {"costs", result.candidate_costs},
                        {"loops_broken", result.tree.num_loops_broken},
                        {"added_leaves", added}};
  json["pattern"] = Json::parse(TreeToJson(result.pattern, -1));
  json["options"] = OptionsJson(result.options);
  if (result.silhouettes) {
    const SilhouetteSetReadOptions& read = result.silhouettes->options;
    const auto& size = read.cameras.image_size;
    json["options"]["silhouettes"] = {
        {"masks", read.masks.empty() ? Json(nullptr) : Json(read.masks)},
        {"camera_format", ToString(read.cameras.format)},
        {"image_size", size ? Json::array({size->first, size->second}) : Json(nullptr)},
        {"threshold", read.mask.automatic_threshold ? Json("automatic")
                                                    : Json(read.mask.threshold)},
        {"dilate", read.dilate_pixels},
        {"erode", read.erode_pixels},
        {"skip_bad_views", read.skip_bad_views},
        {"max_image_pixels", read.max_image_pixels},
        {"confine", read.confine_to_folder}};
  }
  return json;
}

}  // namespace

void WriteLabelledSkeletonPly(const std::string& path, const LabelResult& result) {
  const CurveSkeleton& skeleton = result.skeleton;
  std::vector<std::array<uint8_t, 3>> colours(skeleton.positions.size(), {160, 160, 160});
  for (const TreeVertex& vertex : result.tree.tree.Vertices()) {
    if (!vertex.position) continue;
    const int i = NearestSkeletonVertex(
        skeleton, {(*vertex.position)[0], (*vertex.position)[1], (*vertex.position)[2]});
    if (i >= 0) colours[i] = {30, 60, 160};
  }
  for (const PartLabel& label : result.labels) {
    if (!label.found) continue;
    const int i = NearestSkeletonVertex(skeleton, label.position);
    if (i >= 0) colours[i] = LabelColour(label.name);
  }
  std::ostringstream out;
  out << "ply\nformat ascii 1.0\ncomment poseinit labelled curve skeleton\n"
      << "element vertex " << skeleton.positions.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "element edge " << skeleton.edges.size() << "\n"
      << "property int vertex1\nproperty int vertex2\nend_header\n";
  out << std::setprecision(9);
  for (size_t i = 0; i < skeleton.positions.size(); ++i) {
    const Eigen::Vector3d& p = skeleton.positions[i];
    out << p.x() << ' ' << p.y() << ' ' << p.z() << ' ' << int(colours[i][0]) << ' '
        << int(colours[i][1]) << ' ' << int(colours[i][2]) << '\n';
  }
  for (const auto& e : skeleton.edges) out << e[0] << ' ' << e[1] << '\n';
  WriteFileBytes(path, out.str());
}

std::vector<std::string> WriteOverlays(const std::string& dir, const LabelResult& result,
                                       const std::vector<OverlayView>& views) {
  std::vector<std::string> written;
  for (const auto& [name, image] : OverlayImages(result, views)) {
    const std::string path = dir + "/" + name;
    WritePng(path, image);
    written.push_back(path);
  }
  return written;
}

std::vector<std::string> WriteLabelOutputs(const std::string& dir, LabelResult* result,
                                           const std::vector<OverlayView>& views,
                                           bool overlays) {
  const auto start = std::chrono::steady_clock::now();
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) throw std::invalid_argument(dir + ": cannot create the folder: " + error.message());
  StagedFiles::RemoveAbandoned(dir);
  StagedFiles staged(dir);
  staged.Add("skeleton.ply", [&](const std::string& path) {
    WriteLabelledSkeletonPly(path, *result);
  });
  if (result->hull) {
    staged.Add("hull.ply", [&](const std::string& path) { WriteMesh(path, *result->hull); });
  }
  if (overlays) {
    for (const auto& [name, image] : OverlayImages(*result, views)) {
      staged.Add(name, [&](const std::string& path) { WritePng(path, image); });
    }
  }
  Json outputs = Json::array();
  for (const auto& [name, temporary] : staged.files()) {
    const auto [hash, bytes] = HashFile(temporary);
    outputs.push_back({{"file", name}, {"bytes", bytes}, {"fnv1a64", hash}});
  }
  result->timings_ms.push_back(
      {"write", std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() -
                                                          start)
                    .count()});
  Json json = LabelsJsonObject(*result);
  json["outputs"] = outputs;
  const std::string text = json.dump(2) + "\n";
  staged.Add("labels.json", [&](const std::string& path) { WriteFileBytes(path, text); });
  staged.Commit("labels.json");
  std::vector<std::string> written;
  written.push_back(dir + "/labels.json");
  for (const auto& [name, temporary] : staged.files()) {
    if (name != "labels.json") written.push_back(dir + "/" + name);
  }
  return written;
}

void RemoveAbandonedTemporaries(const std::string& dir) { StagedFiles::RemoveAbandoned(dir); }

std::string TemporaryPathFor(const std::string& path) {
  const std::filesystem::path target(path);
  return (target.parent_path() / ("." + target.stem().string() + ".tmp-" +
                                  std::to_string(::getpid()) + target.extension().string()))
      .string();
}

OutputFolderLock::OutputFolderLock(const std::string& dir) : dir_(dir) {
  std::error_code error;
  created_ = std::filesystem::create_directories(dir, error);
  if (error) throw std::invalid_argument(dir + ": cannot create the folder: " + error.message());
  path_ = dir + "/" + kOutputLockName;
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) {
      throw std::invalid_argument(dir + ": cannot lock the folder (" + kOutputLockName +
                                  "): " + std::strerror(errno));
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int why = errno;
      std::string pid;
      // The holder writes its pid right after it locks.
      for (int wait = 0; wait < 50 && pid.empty(); ++wait) {
        char buffer[32] = {};
        const ssize_t n = ::pread(fd, buffer, sizeof(buffer) - 1, 0);
        if (n > 0) pid.assign(buffer, static_cast<size_t>(n));
        while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
        if (pid.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      ::close(fd);
      if (why == EWOULDBLOCK) {
        throw std::invalid_argument(dir + ": another poseinit is writing here (pid " +
                                    (pid.empty() ? std::string("unknown") : pid) + ")");
      }
      throw std::invalid_argument(dir + ": cannot lock the folder (" + kOutputLockName +
                                  "): " + std::strerror(why));
    }
    // The previous holder removes the file as it lets go: a lock on a file
    // no longer at the path locks nothing; open the new one.
    struct stat held {}, named {};
    if (::fstat(fd, &held) != 0 || ::stat(path_.c_str(), &named) != 0 ||
        held.st_ino != named.st_ino || held.st_dev != named.st_dev) {
      ::close(fd);
      continue;
    }
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd, 0) != 0 ||
        ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
      const int why = errno;
      ::unlink(path_.c_str());
      ::close(fd);
      throw std::invalid_argument(path_ + ": cannot write: " + std::strerror(why));
    }
    fd_ = fd;
    return;
  }
  throw std::invalid_argument(dir + ": cannot lock the folder (" + kOutputLockName +
                              " keeps being replaced)");
}

OutputFolderLock::~OutputFolderLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());
  ::close(fd_);
  if (created_) ::rmdir(dir_.c_str());  // only when empty
}

LabelResult LabelSilhouetteFolder(const std::string& path, const std::string& out_dir,
                                  const LabelOptions& options, bool overlays,
                                  const SilhouetteSetReadOptions& read,
                                  const std::function<void(const SilhouetteSet&)>& on_read) {
  const auto start = std::chrono::steady_clock::now();
  SilhouetteSet set = ReadSilhouetteSet(path, read);
  // Always checked (milliseconds): a view whose cone misses the others'
  // would carve a wrong hull; named here, left out with --skip-bad-views.
  LeaveOutViewsOutsideTheOthersCones(&set, options.hull, read.skip_bad_views);
  if (on_read) on_read(set);
  const double read_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
          .count();
  LabelResult result = LabelSilhouettes(set, path, options);
  result.silhouettes = RecordOf(set, read);
  result.timings_ms.insert(result.timings_ms.begin(), {"read", read_ms});
  WriteLabelOutputs(out_dir, &result, ViewsOf(set), overlays);
  return result;
}

std::vector<OverlayView> ViewsOf(const SilhouetteSet& set) {
  std::vector<OverlayView> views;
  for (size_t i = 0; i < set.cameras.cameras.size() && i < set.masks.size(); ++i) {
    OverlayView view;
    view.camera = set.cameras.cameras[i];
    view.silhouette = set.masks[i];
    if (i < set.view_indices.size()) view.index = set.view_indices[i];
    views.push_back(std::move(view));
  }
  return views;
}

namespace {

// Typed reads of a labels.json for inspect: a missing key or a wrong type
// is one error naming the file and the key path ("confidence.cost: not a
// number (a string)"), never the JSON library's.
class LabelsReader {
 public:
  explicit LabelsReader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void Fail(const std::string& path, const std::string& problem) const {
    throw std::invalid_argument(source_ + ": " + (path.empty() ? "" : path + ": ") + problem);
  }
  static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string TypeOf(const Json& v) {
    if (v.is_null()) return "null";
    if (v.is_boolean()) return "a boolean";
    if (v.is_number()) return "a number";
    if (v.is_string()) return "a string";
    if (v.is_array()) return "an array";
    return "an object";
  }
  const Json& Object(const Json& v, const std::string& path) const {
    if (!v.is_object()) Fail(path, "not an object (" + TypeOf(v) + ")");
    return v;
  }
  // The member `key` of the object `v` at `path`; nullptr when absent.
  const Json* Find(const Json& v, const std::string& key, const std::string& path) const {
    Object(v, path);
    const auto it = v.find(key);
    return it == v.end() ? nullptr : &*it;
  }
  const Json& Member(const Json& v, const std::string& key, const std::string& path) const {
    const Json* member = Find(v, key, path);
    if (member == nullptr) Fail(Join(path, key), "missing");
    return *member;
  }
  double Number(const Json& v, const std::string& path) const {
    if (!v.is_number()) Fail(path, "not a number (" + TypeOf(v) + ")");
    return v.get<double>();
  }
  int Integer(const Json& v, const std::string& path) const {
    if (!v.is_number_integer() || v.get<int64_t>() < std::numeric_limits<int>::min() ||
        v.get<int64_t>() > std::numeric_limits<int>::max()) {
      Fail(path, "not an integer (" + TypeOf(v) + ")");
    }
    return v.get<int>();
  }
  std::string String(const Json& v, const std::string& path) const {
    if (!v.is_string()) Fail(path, "not a string (" + TypeOf(v) + ")");
    return v.get<std::string>();
  }
  bool Bool(const Json& v, const std::string& path) const {
    if (!v.is_boolean()) Fail(path, "not true or false (" + TypeOf(v) + ")");
    return v.get<bool>();
  }
  // Optional members with a default (absent: the default; present: typed).
  std::string OptString(const Json& v, const std::string& key, const std::string& fallback,
                        const std::string& path) const {
    const Json* member = Find(v, key, path);
    return member == nullptr ? fallback : String(*member, Join(path, key));
  }
  bool OptBool(const Json& v, const std::string& key, bool fallback,
               const std::string& path) const {
    const Json* member = Find(v, key, path);
    return member == nullptr ? fallback : Bool(*member, Join(path, key));
  }
  int OptInteger(const Json& v, const std::string& key, int fallback,
                 const std::string& path) const {
    const Json* member = Find(v, key, path);
    return member == nullptr ? fallback : Integer(*member, Join(path, key));
  }
  // "(x, y, z)" to 3 decimals; "-" when `v` is not an array of three.
  std::string Vector(const Json& v, const std::string& path) const {
    if (!v.is_array() || v.size() != 3) return "-";
    std::ostringstream s;
    s << std::fixed << std::setprecision(3) << "("
      << Number(v[0], path + "[0]") << ", " << Number(v[1], path + "[1]") << ", "
      << Number(v[2], path + "[2]") << ")";
    return s.str();
  }

 private:
  std::string source_;
};

}  // namespace

std::string InspectLabelsJson(const std::string& text, const std::string& source) {
  // Depth-limited and with plain messages first; then again in order (the
  // labels and stages print in the file's order).
  ParseJsonText(text, source);
  Json json;
  try {
    json = Json::parse(text);
  } catch (const nlohmann::json::exception&) {
    throw std::invalid_argument(source + ": not JSON");
  }
  const LabelsReader reader(source);
  const auto require = [&](const char* key) -> const Json& {
    if (!json.is_object() || !json.contains(key)) {
      throw std::invalid_argument(source + ": not a labels.json: no \"" + std::string(key) +
                                  "\"");
    }
    return json[key];
  };
  if (require("schema_version") != 1) {
    throw std::invalid_argument(source + ": schema_version " +
                                require("schema_version").dump() + ", expected 1");
  }
  std::ostringstream out;
  out << std::fixed;
  const Json& subject = reader.Object(require("subject"), "subject");
  const Json none = Json::object();
  const Json& src = json.contains("source") ? reader.Object(json["source"], "source") : none;
  out << source << ": " << reader.OptString(src, "kind", "?", "source") << " "
      << reader.OptString(src, "input", "?", "source") << "\n";
  if (const Json* views = reader.Find(src, "silhouettes", "source")) {
    const std::string path = "source.silhouettes";
    reader.Object(*views, path);
    out << "views: " << reader.Integer(reader.Member(*views, "views_used", path), path + ".views_used")
        << " of " << reader.Integer(reader.Member(*views, "cameras", path), path + ".cameras")
        << ", ";
    const std::string pairing = reader.OptString(*views, "pairing", "?", path);
    out << (pairing == "camera images" ? std::string("the cameras' images")
                                       : "masks " + pairing);
    const std::string threshold = reader.OptString(*views, "threshold", "", path);
    if (!threshold.empty()) out << ", " << threshold;
    out << "\n";
  }
  if (const Json* skipped = reader.Find(json, "skipped_views", "")) {
    if (!skipped->is_array()) {
      reader.Fail("skipped_views", "not an array (" + LabelsReader::TypeOf(*skipped) + ")");
    }
    for (size_t i = 0; i < skipped->size(); ++i) {
      const std::string path = "skipped_views[" + std::to_string(i) + "]";
      const Json& view = (*skipped)[i];
      const std::string name = reader.OptString(view, "name", "", path);
      out << "  left out: view " << reader.Integer(reader.Member(view, "index", path), path + ".index")
          << (name.empty() ? "" : " (" + name + ")") << ": "
          << reader.OptString(view, "reason", "", path) << "\n";
    }
  }
  out << std::setprecision(3) << "subject: height "
      << reader.Number(reader.Member(subject, "height", "subject"), "subject.height")
      << (reader.OptBool(subject, "height_estimated", false, "subject") ? " (estimated)"
                                                                          : " (given)")
      << ", up " << reader.Vector(reader.Member(subject, "up", "subject"), "subject.up")
      << " (" << reader.OptString(subject, "up_source", "", "subject") << ")"
      << ", facing "
      << reader.Vector(reader.Member(subject, "facing", "subject"), "subject.facing") << " ("
      << reader.OptString(subject, "facing_source", "", "subject") << ")\n";
  // Leaves the peaks added (`label`), and the candidate trees.
  std::map<int, std::string> added;  // id -> where: "peak" or "ground contact"
  const Json& candidates =
      json.contains("candidates") ? reader.Object(json["candidates"], "candidates") : none;
  if (const Json* leaves = reader.Find(candidates, "added_leaves", "candidates")) {
    if (!leaves->is_array()) {
      reader.Fail("candidates.added_leaves", "not an array (" + LabelsReader::TypeOf(*leaves) + ")");
    }
    for (size_t i = 0; i < leaves->size(); ++i) {
      const std::string path = "candidates.added_leaves[" + std::to_string(i) + "]";
      const Json& leaf = (*leaves)[i];
      added[reader.Integer(reader.Member(leaf, "id", path), path + ".id")] =
          reader.OptString(leaf, "at", "peak", path);
    }
  }
  int num_contacts = 0;
  for (const auto& [id, at] : added) num_contacts += at == "ground contact";
  out << "labels:\n";
  for (const auto& [name, label] : reader.Object(require("labels"), "labels").items()) {
    const std::string path = "labels." + name;
    out << "  " << std::left << std::setw(11) << name << std::right;
    if (reader.OptBool(label, "found", false, path)) {
      const int vertex =
          reader.Integer(reader.Member(label, "data_vertex", path), path + ".data_vertex");
      const auto leaf = added.find(vertex);
      out << " " << reader.Vector(reader.Member(label, "position", path), path + ".position")
          << "  data vertex " << vertex
          << (leaf == added.end() ? "" : " (a " + leaf->second + "'s leaf)") << "\n";
    } else {
      out << " not found\n";
    }
  }
  if (const Json* count = reader.Find(candidates, "count", "candidates")) {
    out << "trees: " << reader.Integer(*count, "candidates.count") << " candidate(s) ("
        << reader.OptInteger(candidates, "loops_broken", 0, "candidates")
        << " loop(s) broken), chose " << reader.OptInteger(candidates, "index", 0, "candidates")
        << "; " << added.size() - num_contacts << " leaf(s) added at the shape's peaks";
    if (num_contacts > 0) out << ", " << num_contacts << " at its ground contacts (the feet)";
    out << "\n";
  }
  const Json& c = reader.Object(require("confidence"), "confidence");
  const auto number = [&](const Json& object, const char* key, const std::string& path) {
    return reader.Number(reader.Member(object, key, path), path + "." + key);
  };
  out << "confidence: cost " << std::setprecision(4) << number(c, "cost", "confidence")
      << " (" << std::setprecision(1) << 100 * number(c, "relative_cost", "confidence")
      << "% of the model's weight)";
  if (reader.Member(c, "margin", "confidence").is_null()) {
    out << ", no other labelling\n";
  } else {
    const Json* runner_up = reader.Find(c, "runner_up", "confidence");
    out << ", margin " << std::setprecision(4) << number(c, "margin", "confidence") << " ("
        << std::setprecision(1) << 100 * number(c, "relative_margin", "confidence")
        << "%) to the best labelling that moves the "
        << (runner_up == nullptr
                ? std::string("?")
                : reader.OptString(*runner_up, "changed", "?", "confidence.runner_up"))
        << "\n";
  }
  if (reader.OptBool(c, "poor_fit", false, "confidence")) {
    out << "poor fit: the body model's cost is above " << std::setprecision(0)
        << 100 * kPoorFitRelativeCost << "% of its weight; the labels are unreliable\n";
  }
  const Json& sides = reader.Object(reader.Member(c, "sides", "confidence"), "confidence.sides");
  const auto margin = [&](const char* key) {
    const Json& v = reader.Member(sides, key, "confidence.sides");
    return v.is_null() ? std::string("-")
                       : std::to_string(reader.Number(v, std::string("confidence.sides.") + key));
  };
  out << std::setprecision(3) << "sides: hands " << margin("hands_margin") << ", feet "
      << margin("feet_margin") << " of the height apart across the body; facing agreement "
      << number(sides, "facing_agreement", "confidence.sides") << "\n";
  out << "timings (ms):";
  for (const auto& [stage, ms] : reader.Object(require("timings_ms"), "timings_ms").items()) {
    out << " " << stage << " " << std::setprecision(1) << reader.Number(ms, "timings_ms." + stage);
  }
  out << "\n";
  return out.str();
}

}  // namespace poseinit

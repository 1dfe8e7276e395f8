// Copyright poseinit authors. labels.json, the labelled skeleton PLY, the
// overlays and the inspect summary.
#include "poseinit/pipeline/labels_io.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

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

std::ofstream OpenForWriting(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::invalid_argument(path + ": cannot be written");
  return out;
}

}  // namespace

std::string LabelsJson(const LabelResult& result, int indent) {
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
    source["mesh_preparation"] = {{"repaired", result.preparation->repaired},
                                  {"reduced", result.preparation->reduced},
                                  {"input_precondition", result.preparation->input_problem}};
  }
  json["source"] = source;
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
  return json.dump(indent);
}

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
  std::ofstream out = OpenForWriting(path);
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
  if (!out) throw std::invalid_argument(path + ": write failed");
}

std::vector<std::string> WriteOverlays(const std::string& dir, const LabelResult& result,
                                       const std::vector<OverlayView>& views) {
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
  std::vector<std::string> written;
  std::vector<RgbImage> images;
  for (size_t i = 0; i < views.size(); ++i) {
    const OverlayView& view = views[i];
    RgbImage background;
    if (!view.image_path.empty()) {
      background = ReadRgbImage(view.image_path);
    } else {
      background = MaskToRgb(view.silhouette);
    }
    char name[32];
    std::snprintf(name, sizeof(name), "overlay_%02d.png", static_cast<int>(i));
    drawing.caption = "view " + std::to_string(i) +
                      (view.camera.name.empty() ? "" : " (" + view.camera.name + ")");
    images.push_back(DrawOverlay(view.camera, background, drawing));
    const std::string path = dir + "/" + name;
    WritePng(path, images.back());
    written.push_back(path);
  }
  if (!images.empty()) {
    const std::string path = dir + "/contact_sheet.png";
    WritePng(path, ContactSheet(images));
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
  std::vector<std::string> written;
  const std::string ply = dir + "/skeleton.ply";
  WriteLabelledSkeletonPly(ply, *result);
  written.push_back(ply);
  if (result->hull) {
    const std::string hull = dir + "/hull.ply";
    WriteMesh(hull, *result->hull);
    written.push_back(hull);
  }
  if (overlays) {
    for (const std::string& path : WriteOverlays(dir, *result, views)) written.push_back(path);
  }
  result->timings_ms.push_back(
      {"write", std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() -
                                                          start)
                    .count()});
  const std::string labels = dir + "/labels.json";
  {
    std::ofstream out = OpenForWriting(labels);
    out << LabelsJson(*result) << "\n";
    if (!out) throw std::invalid_argument(labels + ": write failed");
  }
  written.insert(written.begin(), labels);
  return written;
}

LabelResult LabelSilhouetteFolder(const std::string& path, const std::string& out_dir,
                                  const LabelOptions& options, bool overlays) {
  const auto start = std::chrono::steady_clock::now();
  const SilhouetteSet set = ReadSilhouetteSet(path);
  const double read_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
          .count();
  LabelResult result = LabelSilhouettes(set, path, options);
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
    views.push_back(std::move(view));
  }
  return views;
}

std::string InspectLabelsJson(const std::string& text, const std::string& source) {
  Json json;
  try {
    json = Json::parse(text);
  } catch (const nlohmann::json::exception& error) {
    throw std::invalid_argument(source + ": not JSON: " + error.what());
  }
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
  const auto vec = [](const Json& v) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(3);
    if (!v.is_array() || v.size() != 3) return std::string("-");
    s << "(" << v[0].get<double>() << ", " << v[1].get<double>() << ", " << v[2].get<double>()
      << ")";
    return s.str();
  };
  try {
    const Json& subject = require("subject");
    const Json& src = json.contains("source") ? json["source"] : Json::object();
    out << source << ": " << src.value("kind", std::string("?")) << " "
        << src.value("input", std::string("?")) << "\n";
    out << std::setprecision(3) << "subject: height " << subject["height"].get<double>()
        << (subject.value("height_estimated", false) ? " (estimated)" : " (given)") << ", up "
        << vec(subject["up"]) << " (" << subject.value("up_source", std::string()) << ")"
        << ", facing " << vec(subject["facing"]) << " ("
        << subject.value("facing_source", std::string()) << ")\n";
    // Leaves the peaks added (`label`), and the candidate trees.
    std::map<int, std::string> added;  // id -> where: "peak" or "ground contact"
    const Json candidates = json.contains("candidates") ? json["candidates"] : Json::object();
    if (candidates.contains("added_leaves")) {
      for (const Json& leaf : candidates["added_leaves"]) {
        added[leaf["id"].get<int>()] = leaf.value("at", std::string("peak"));
      }
    }
    int num_contacts = 0;
    for (const auto& [id, at] : added) num_contacts += at == "ground contact";
    out << "labels:\n";
    for (const auto& [name, label] : require("labels").items()) {
      out << "  " << std::left << std::setw(11) << name << std::right;
      if (label.value("found", false)) {
        const int vertex = label["data_vertex"].get<int>();
        const auto leaf = added.find(vertex);
        out << " " << vec(label["position"]) << "  data vertex " << vertex
            << (leaf == added.end() ? "" : " (a " + leaf->second + "'s leaf)") << "\n";
      } else {
        out << " not found\n";
      }
    }
    if (candidates.contains("count")) {
      out << "trees: " << candidates["count"].get<int>() << " candidate(s) ("
          << candidates.value("loops_broken", 0) << " loop(s) broken), chose "
          << candidates.value("index", 0) << "; " << added.size() - num_contacts
          << " leaf(s) added at the shape's peaks";
      if (num_contacts > 0) out << ", " << num_contacts << " at its ground contacts (the feet)";
      out << "\n";
    }
    const Json& c = require("confidence");
    out << "confidence: cost " << std::setprecision(4) << c["cost"].get<double>() << " ("
        << std::setprecision(1) << 100 * c["relative_cost"].get<double>()
        << "% of the model's weight)";
    if (c["margin"].is_null()) {
      out << ", no other labelling\n";
    } else {
      out << ", margin " << std::setprecision(4) << c["margin"].get<double>() << " ("
          << std::setprecision(1) << 100 * c["relative_margin"].get<double>()
          << "%) to the best labelling that moves the "
          << c["runner_up"].value("changed", std::string("?")) << "\n";
    }
    if (c.value("poor_fit", false)) {
      out << "poor fit: the body model's cost is above " << std::setprecision(0)
          << 100 * kPoorFitRelativeCost << "% of its weight; the labels are unreliable\n";
    }
    const Json& sides = c["sides"];
    out << std::setprecision(3) << "sides: hands "
        << (sides["hands_margin"].is_null() ? std::string("-")
                                            : std::to_string(sides["hands_margin"].get<double>()))
        << ", feet "
        << (sides["feet_margin"].is_null() ? std::string("-")
                                           : std::to_string(sides["feet_margin"].get<double>()))
        << " of the height apart across the body; facing agreement "
        << sides["facing_agreement"].get<double>() << "\n";
    out << "timings (ms):";
    for (const auto& [stage, ms] : require("timings_ms").items()) {
      out << " " << stage << " " << std::setprecision(1) << ms.get<double>();
    }
    out << "\n";
  } catch (const nlohmann::json::exception& error) {
    throw std::invalid_argument(source + ": not a labels.json: " + error.what());
  }
  return out.str();
}

}  // namespace poseinit

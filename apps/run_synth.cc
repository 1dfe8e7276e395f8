// Copyright poseinit authors. poseinit synth: a synthetic human mesh in a
// pose, with its ground truth.
#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "app_util.h"
#include "commands.h"
#include "poseinit/visualhull/mesh_check.h"
#include "poseinit/visualhull/mesh_io.h"
#include "poseinit/visualhull/synthetic_human.h"

namespace poseinit {
namespace {

using OrderedJson = nlohmann::ordered_json;


OrderedJson Point(const Eigen::Vector3d& p) { return OrderedJson::array({p.x(), p.y(), p.z()}); }

}  // namespace

int RunSynth(int argc, char** argv) {
  CLI::App app(
      "Generates a synthetic human (one closed, 2-manifold triangle mesh) in a "
      "named, random or described pose, and writes OUT/subject.ply (or .obj) "
      "and OUT/ground_truth.json: height, up and facing directions, the tip, "
      "centre and base joint of the head, hands and feet (left = the "
      "subject's own left), every joint, and the pose used. Frame: +Y up "
      "(or --up), +Z the facing direction, soles on the floor, hips above "
      "the origin; metres.",
      argv[0]);
  std::string pose_name = "standing";
  uint32_t seed = 1;
  std::string pose_file;
  std::string out_dir;
  std::string up_text = "0,1,0";
  std::string format = "ply";
  SyntheticHumanOptions options;
  std::string names = "tpose, apose, standing, walking, arms_up, hands_on_hips, crouch";
  CLI::Option* pose_option =
      app.add_option("--pose", pose_name, names + ", or random (with --seed)")
          ->capture_default_str();
  CLI::Option* seed_option =
      app.add_option("--seed", seed, "seed of --pose random")->capture_default_str();
  std::string shape_name = "default";
  uint32_t shape_seed = 1;
  std::string shape_kind;
  CLI::Option* shape_option =
      app.add_option("--shape", shape_name,
                     "body proportions: default (Drillis-Contini adult) or random (with "
                     "--shape-seed; the kinds and their numbers are in the README)")
          ->capture_default_str()
          ->check(CLI::IsMember({"default", "random"}));
  CLI::Option* shape_seed_option =
      app.add_option("--shape-seed", shape_seed, "seed of --shape random")
          ->capture_default_str();
  std::string kinds;
  for (const std::string& kind : BodyKindNames()) kinds += (kinds.empty() ? "" : ", ") + kind;
  CLI::Option* shape_kind_option =
      app.add_option("--shape-kind", shape_kind,
                     "with --shape random, always this kind (" + kinds +
                         "); default: the mix (half adults, a tenth each other kind)")
          ->check(CLI::IsMember(BodyKindNames()));
  app.add_option("--pose-file", pose_file,
                 "a pose file (JSON of joint angles and proportions, see the README) "
                 "instead of --pose")
      ->excludes(pose_option)
      ->excludes(seed_option)
      ->excludes(shape_option)
      ->excludes(shape_seed_option)
      ->excludes(shape_kind_option);
  CLI::Option* height_option =
      app.add_option("--height", options.height,
                     "standing height in metres (default 1.75, the pose file's, or with --shape "
                     "random the kind's suggested height)");
  app.add_option("--up", up_text, "the subject's up direction, x,y,z")->capture_default_str();
  app.add_option("--format", format, "mesh format")
      ->capture_default_str()
      ->check(CLI::IsMember({"ply", "obj"}));
  app.add_option("--grid-spacing", options.grid_spacing,
                 "grid spacing as a fraction of the height (smaller: finer mesh, more "
                 "vertices)")
      ->capture_default_str();
  app.add_option("--out", out_dir, "output folder (created if missing)")->required();
  POSEINIT_PARSE(app, argc, argv);

  options.up = ParseVector3("--up", up_text);
  SubjectSpec spec;
  OrderedJson source;
  std::string shape_label;
  if (shape_name == "random") {
    RandomShapeOptions shape_options;
    shape_options.kind = shape_kind;
    const RandomShape drawn = RandomBodyShape(shape_seed, shape_options);
    spec.shape = drawn.shape;
    // A kind's suggested height unless --height is given.
    if (height_option->count() == 0) options.height = drawn.suggested_height;
    shape_label = ", " + drawn.kind + " shape seed " + std::to_string(shape_seed);
    source["shape"] = "random";
    source["shape_seed"] = shape_seed;
    if (!shape_kind.empty()) source["shape_kind_requested"] = shape_kind;
    source["shape_kind"] = drawn.kind;
    source["suggested_height"] = drawn.suggested_height;
  } else if (shape_seed_option->count() > 0 || shape_kind_option->count() > 0) {
    throw std::invalid_argument("--shape-seed, --shape-kind: only apply to --shape random");
  }
  if (!pose_file.empty()) {
    spec = ReadPoseFile(pose_file);
    source["pose_file"] = pose_file;
    if (height_option->count() == 0 && spec.height > 0) options.height = spec.height;
  } else if (pose_name == "random") {
    spec.pose = RandomPose(seed, spec.shape);
    spec.name = "random seed " + std::to_string(seed) + shape_label;
    source["pose"] = "random";
    source["seed"] = seed;
  } else {
    if (seed_option->count() > 0) {
      throw std::invalid_argument("--seed: only applies to --pose random");
    }
    try {
      spec.pose = NamedPose(pose_name, spec.shape);
    } catch (const std::invalid_argument& error) {
      throw std::invalid_argument(std::string("--pose: ") + error.what());
    }
    spec.name = pose_name + shape_label;
    source["pose"] = pose_name;
  }
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);

  const SyntheticHuman human = MakeSyntheticHuman(spec.pose, spec.shape, options);
  const MeshTopology topology = AnalyzeMesh(human.mesh);

  const std::filesystem::path out(out_dir);
  std::error_code error;
  std::filesystem::create_directories(out, error);
  if (error) {
    throw std::invalid_argument(out_dir + ": cannot create the folder: " + error.message());
  }
  const std::string mesh_name = "subject." + format;
  const std::string mesh_path = (out / mesh_name).string();
  WriteMesh(mesh_path, human.mesh);

  SubjectSpec used = human.spec;
  used.name = spec.name;
  OrderedJson truth;
  truth["schema_version"] = 1;
  truth["mesh"] = mesh_name;
  truth["units"] = "metres";
  truth["height"] = human.height;
  truth["extent_along_up"] = human.extent_along_up;
  truth["up"] = Point(human.up);
  truth["facing"] = Point(human.facing);
  truth["left"] = Point(human.left);
  OrderedJson extremities = OrderedJson::object();
  for (const Extremity& extremity : human.extremities) {
    extremities[extremity.name] = {{"tip", Point(extremity.tip)},
                                   {"centre", Point(extremity.centre)},
                                   {"base", Point(extremity.base)},
                                   {"base_joint", extremity.base_joint}};
  }
  truth["extremities"] = extremities;
  OrderedJson joints = OrderedJson::object();
  for (const auto& [name, position] : human.joints) joints[name] = Point(position);
  truth["joints"] = joints;
  truth["topology"] = {{"vertices", topology.num_vertices},
                       {"faces", topology.num_faces},
                       {"components", topology.num_components},
                       {"euler_characteristic", topology.euler_characteristic},
                       {"closed_manifold", topology.IsClosedManifold()}};
  truth["source"] = source;
  truth["pose"] = OrderedJson::parse(PoseToJson(used));
  truth["options"] = {{"height", options.height},
                      {"up", Point(options.up)},
                      {"grid_spacing", options.grid_spacing},
                      {"grid_spacing_m", human.grid_spacing},
                      {"collapse_edges", options.collapse_edges},
                      {"blend", options.blend},
                      {"smoothing_iterations", options.smoothing_iterations},
                      {"format", format}};
  const std::string truth_path = (out / "ground_truth.json").string();
  WriteText(truth_path, truth.dump(2) + "\n");
  std::cout << "synth: " << (spec.name.empty() ? pose_file : spec.name) << ", "
            << human.height << " m: wrote " << mesh_path << " (" << topology.Describe()
            << ") and " << truth_path << "\n";
  return 0;
}

}  // namespace poseinit

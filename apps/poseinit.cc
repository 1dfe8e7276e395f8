// Copyright poseinit authors. The poseinit command: a table of subcommands
// in the manner of COLMAP's exe/colmap.cc.
#include <cstring>
#include <exception>
#include <iostream>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include "commands.h"
#include "poseinit/core/file_write.h"

namespace {

struct Command {
  std::string name;
  int (*run)(int, char**);
  std::string summary;
};

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"label", &poseinit::RunLabel,
       "label head, hands and feet from a silhouette set (or a sequence of them)"},
      {"label-mesh", &poseinit::RunLabelMesh,
       "label head, hands and feet of a mesh"},
      {"inspect", &poseinit::RunInspect, "print a readable summary of a labels.json"},
      {"evaluate", &poseinit::RunEvaluate,
       "success rate and speed on generated subjects (or meshes with ground truth)"},
      {"truth", &poseinit::RunTruth,
       "convert a joints file of ../shared/data into ground_truth.json"},
      {"align", &poseinit::RunAlign,
       "align a pattern tree (or the body model) into a data tree; prints the "
       "certificate JSON"},
      {"body", &poseinit::RunBody,
       "write the 7-vertex body model as tree JSON"},
      {"synth", &poseinit::RunSynth,
       "generate a synthetic human mesh in a pose, with ground truth"},
      {"cameras", &poseinit::RunCameras,
       "camera files: convert any format poseinit reads to its YAML; check a set"},
      {"rig", &poseinit::RunRig, "write a ring of cameras (camera set YAML)"},
      {"render", &poseinit::RunRender,
       "render a mesh's silhouettes through a camera set"},
      {"hull", &poseinit::RunHull,
       "carve the visual hull of a silhouette set into a closed mesh"},
      {"skeleton", &poseinit::RunSkeleton,
       "curve skeleton of a closed mesh and its data tree"},
      {"bench", &poseinit::RunBench,
       "benchmarks: align (the paper's Fig. 3), render, synth, hull, skeleton, pipeline"},
  };
  return commands;
}

void PrintHelp(std::ostream& out) {
  out << "poseinit: initial pose for markerless motion capture by homeomorphic "
         "alignment with cuts\n\nUsage: poseinit COMMAND [OPTIONS]\n\n"
         "Commands:\n";
  for (const Command& command : Commands()) {
    out << "  " << command.name
        << std::string(10 - std::min<size_t>(9, command.name.size()), ' ')
        << command.summary << "\n";
  }
  out << "  help      this list\n\n'poseinit COMMAND --help' describes one "
         "command.\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "help") == 0 ||
      std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    PrintHelp(std::cout);
    return argc < 2 ? 2 : 0;
  }
  const std::string name = argv[1];
  for (const Command& command : Commands()) {
    if (command.name != name) continue;
    std::string program = "poseinit " + name;
    // Errors of "poseinit cameras check ..." are named so.
    std::string who = program;
    if (name == "cameras" && argc > 2 &&
        (std::strcmp(argv[2], "check") == 0 || std::strcmp(argv[2], "convert") == 0)) {
      who += std::string(" ") + argv[2];
    }
    std::vector<char*> args;
    args.push_back(program.data());
    for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
    try {
      const int code = command.run(static_cast<int>(args.size()), args.data());
      // What was printed must have reached stdout (a full disk, a closed
      // pipe): one error line and exit 1 otherwise.
      poseinit::FlushStdout();
      return code;
    } catch (const std::bad_alloc&) {
      std::cerr << who << ": error: out of memory\n";
      return 1;
    } catch (const std::exception& error) {
      std::cerr << who << ": error: " << error.what() << "\n";
      return 1;
    }
  }
  std::cerr << "poseinit: error: unknown command '" << name
            << "' (poseinit help lists them)\n";
  return 2;
}

// Copyright poseinit authors. poseinit cameras convert|check: camera files
// as users have them (see RunCamerasConvert and RunCamerasCheck).
#include <cstring>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.h"

namespace poseinit {

int RunCameras(int argc, char** argv) {
  struct Sub {
    const char* name;
    int (*run)(int, char**);
    const char* summary;
  };
  static const Sub subs[] = {
      {"convert", &RunCamerasConvert,
       "read a camera file of any format poseinit reads, write it as poseinit YAML"},
      {"check", &RunCamerasCheck,
       "draw the other cameras and the working volume onto every mask; say which "
       "view's cone misses the others'"},
  };
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
      std::strcmp(argv[1], "help") == 0) {
    std::ostream& out = argc < 2 ? std::cerr : std::cout;
    out << "Usage: poseinit cameras SUBCOMMAND [OPTIONS]\n\nSubcommands:\n";
    for (const Sub& sub : subs) out << "  " << sub.name << "  " << sub.summary << "\n";
    out << "\n'poseinit cameras SUBCOMMAND --help' describes one.\n";
    return argc < 2 ? 2 : 0;
  }
  for (const Sub& sub : subs) {
    if (std::strcmp(argv[1], sub.name) != 0) continue;
    std::string program = std::string(argv[0]) + " " + sub.name;
    std::vector<char*> args;
    args.push_back(program.data());
    for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
    return sub.run(static_cast<int>(args.size()), args.data());
  }
  throw std::invalid_argument(std::string("unknown subcommand '") + argv[1] +
                              "' (convert or check)");
}

}  // namespace poseinit

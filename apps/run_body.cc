// Copyright poseinit authors. poseinit body [--height H].
#include <CLI/CLI.hpp>
#include <string>

#include "app_util.h"
#include "commands.h"
#include "poseinit/core/body_model.h"
#include "poseinit/core/json_io.h"

namespace poseinit {

int RunBody(int argc, char** argv) {
  CLI::App app(
      "Writes the 7-vertex body model (head, torso, crotch, hands, feet; "
      "rooted at the torso) as tree JSON. Edge weights are skeleton lengths "
      "from Drillis-Contini proportions of the height.",
      argv[0]);
  double height = 1.75;
  std::string out_path = "-";
  app.add_option("--height", height, "subject height (metres, or your unit)")
      ->capture_default_str();
  app.add_option("--out", out_path, "output file ('-': stdout)")
      ->capture_default_str();
  POSEINIT_PARSE(app, argc, argv);
  WriteText(out_path, TreeToJson(BodyModel(height)) + "\n");
  return 0;
}

}  // namespace poseinit

// Copyright poseinit authors.
#include "app_util.h"

#include <fstream>
#include <iostream>
#include <stdexcept>

#include "poseinit/core/body_model.h"
#include "poseinit/core/json_io.h"

namespace poseinit {

WeightedTree LoadPattern(const std::string& spec, double height) {
  if (spec == "body") return BodyModel(height);
  return ReadTreeJson(spec);
}

void WriteText(const std::string& path, const std::string& text) {
  if (path == "-") {
    std::cout << text;
    std::cout.flush();
    return;
  }
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::invalid_argument(path + ": cannot write the file");
}

}  // namespace poseinit

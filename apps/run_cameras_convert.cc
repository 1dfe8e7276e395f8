// Copyright poseinit authors. poseinit cameras convert (placeholder until implemented).
#include <stdexcept>

#include "commands.h"

namespace poseinit {

int RunCamerasConvert(int, char**) {
  throw std::invalid_argument("cameras convert: not implemented yet");
}

}  // namespace poseinit

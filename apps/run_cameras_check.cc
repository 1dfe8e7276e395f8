// Copyright poseinit authors. poseinit cameras check (placeholder until implemented).
#include <stdexcept>

#include "commands.h"

namespace poseinit {

int RunCamerasCheck(int, char**) {
  throw std::invalid_argument("cameras check: not implemented yet");
}

}  // namespace poseinit

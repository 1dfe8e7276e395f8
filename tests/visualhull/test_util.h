// Copyright poseinit authors. Small helpers shared by the visualhull tests.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>

namespace poseinit {
namespace testing_util {

/// A folder under the system's temporary directory, unique to this process:
/// <tmp>/<prefix><pid>[/<name>], created if missing. With `fresh`, emptied
/// first.
inline std::filesystem::path TestDir(const std::string& prefix,
                                     const std::string& name = "",
                                     bool fresh = false) {
  std::filesystem::path dir =
      std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()));
  if (!name.empty()) dir /= name;
  if (fresh) std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// The message of the std::invalid_argument thrown by `f`, or "" (and a
/// test failure) when it throws nothing.
template <typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  ADD_FAILURE() << "no std::invalid_argument thrown";
  return "";
}

}  // namespace testing_util
}  // namespace poseinit

// Copyright poseinit authors. Small helpers shared by the visualhull tests.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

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

/// Succeeds when `call` throws std::invalid_argument whose message starts
/// with "<path>: ", is one line and contains every one of `parts`.
inline ::testing::AssertionResult ThrowsNaming(const std::function<void()>& call,
                                               const std::string& path,
                                               const std::vector<std::string>& parts) {
  try {
    call();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    if (what.rfind(path + ": ", 0) != 0) {
      return ::testing::AssertionFailure()
             << "message \"" << what << "\" does not start with \"" << path << ": \"";
    }
    if (what.find('\n') != std::string::npos) {
      return ::testing::AssertionFailure() << "message \"" << what << "\" is not one line";
    }
    for (const std::string& part : parts) {
      if (what.find(part) == std::string::npos) {
        return ::testing::AssertionFailure()
               << "message \"" << what << "\" lacks \"" << part << "\"";
      }
    }
    return ::testing::AssertionSuccess() << what;
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw another exception: " << e.what();
  }
  return ::testing::AssertionFailure() << "threw nothing";
}

/// Writes `text` to `path` as it is.
inline void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

}  // namespace testing_util
}  // namespace poseinit

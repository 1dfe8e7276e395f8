// Copyright poseinit authors. What the fuzz targets share: a scratch folder
// of the process's own, the write of one input to a file in it, and the
// check of a reader's error.
#pragma once

#include <stdlib.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <typeinfo>

namespace poseinit_fuzz {

/// A folder made on first use under $TMPDIR (or /tmp), removed at a normal
/// exit. scripts/fuzz points TMPDIR into its scratch folder, so that the
/// folders of runs that end in a crash are not left in /tmp.
inline const std::string& ScratchDir() {
  // Never destroyed: the exit handler below runs after static destructors.
  static const std::string& dir = *new std::string([] {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") +
                          "/poseinit-fuzz-XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) {
      std::perror("poseinit fuzz: mkdtemp");
      std::abort();
    }
    std::atexit([] {
      std::error_code error;
      std::filesystem::remove_all(ScratchDir(), error);
    });
    return pattern;
  }());
  return dir;
}

/// Writes `size` bytes to ScratchDir()/name (replacing it) and returns the path.
inline std::string WriteFile(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = ScratchDir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    std::fprintf(stderr, "poseinit fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

/// True when POSEINIT_FUZZ_STRICT is set (to anything but 0): then a reader's
/// error must also be a std::invalid_argument whose message is one line and
/// names the file, as docs/style.md asks; anything else aborts (a finding).
/// Without it, any std::exception is the expected outcome of a bad input.
inline bool Strict() {
  static const bool strict = [] {
    const char* value = std::getenv("POSEINIT_FUZZ_STRICT");
    return value != nullptr && *value != '\0' && std::strcmp(value, "0") != 0;
  }();
  return strict;
}

/// True when POSEINIT_FUZZ_VERBOSE is set: every input's outcome is printed
/// (to check that the seeds of a corpus are read: run the target on them).
inline bool Verbose() {
  static const bool verbose = std::getenv("POSEINIT_FUZZ_VERBOSE") != nullptr;
  return verbose;
}

/// Reports, when Verbose(), that an input was read.
inline void Read() {
  if (Verbose()) std::fprintf(stderr, "poseinit fuzz: read\n");
}

/// Judges the exception a reader threw for the input named `source`.
inline void CheckError(const std::exception& error, const std::string& source) {
  if (Verbose()) std::fprintf(stderr, "poseinit fuzz: error: %s\n", error.what());
  if (!Strict()) return;
  const std::string what = error.what();
  const char* problem = nullptr;
  if (dynamic_cast<const std::invalid_argument*>(&error) == nullptr) {
    problem = "not a std::invalid_argument";
  } else if (what.find('\n') != std::string::npos) {
    problem = "more than one line";
  } else if (what.find(source) == std::string::npos) {
    problem = "does not name the file";
  }
  if (problem != nullptr) {
    std::fprintf(stderr, "poseinit fuzz: error %s (%s): %s\n", problem, typeid(error).name(),
                 what.c_str());
    std::abort();
  }
}

}  // namespace poseinit_fuzz

// Copyright poseinit authors. Checked writes: every output file and stdout
// is written, flushed and closed with its result checked, so that a full
// disk or a closed stdout is one error naming the path, never a silent
// loss. Header-only (POSIX), used by every module that writes files.
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <stdexcept>
#include <string>

namespace poseinit {

/// The error of a failed write: "PATH: cannot write: <the system's reason>"
/// (e.g. "No space left on device").
inline std::invalid_argument WriteError(const std::string& path, int error_number) {
  return std::invalid_argument(path + ": cannot write: " +
                               (error_number != 0 ? std::strerror(error_number)
                                                  : "write error"));
}

/// Writes `bytes` to `path` ("-": stdout), created or truncated; a
/// symbolic link or a device is written through. Every write and the close
/// are checked: throws WriteError(path) when one fails (a full disk, a
/// folder that does not exist, no permission).
inline void WriteFileBytes(const std::string& path, const std::string& bytes) {
  if (path == "-") {
    std::cout.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    std::cout.flush();
    const int cout_error = errno;
    if (!std::cout) throw WriteError("stdout", cout_error);
    if (std::fflush(stdout) != 0 || std::ferror(stdout)) throw WriteError("stdout", errno);
    return;
  }
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw WriteError(path, errno);
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : ENOSPC;
      ::close(fd);
      throw WriteError(path, error);
    }
    done += static_cast<size_t>(n);
  }
  if (::close(fd) != 0 && errno != EINTR) throw WriteError(path, errno);
}

/// Flushes std::cout and stdout; throws WriteError("stdout") when anything
/// written to them was lost (stdout redirected to a full disk, a closed
/// pipe).
inline void FlushStdout() {
  errno = 0;
  std::cout.flush();
  const int cout_error = errno;
  if (!std::cout) throw WriteError("stdout", cout_error);
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) throw WriteError("stdout", errno);
}

}  // namespace poseinit

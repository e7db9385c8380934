#include "platform/linux/atomic_file.hpp"

#include <fcntl.h>
#include <sys/random.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "engine/io/input_error.hpp"

namespace kata {
namespace {

// "<path>.tmp-<16 hex digits>": a name nobody can plant a link at beforehand.
std::string temporary_name(const std::string& path) {
  std::uint64_t random = 0;
  if (::getrandom(&random, sizeof random, 0) != static_cast<ssize_t>(sizeof random)) {
    random ^= static_cast<std::uint64_t>(::getpid()) << 32 ^ static_cast<std::uint64_t>(std::rand());
  }
  char suffix[32];
  std::snprintf(suffix, sizeof suffix, ".tmp-%016llx", static_cast<unsigned long long>(random));
  return path + suffix;
}

}  // namespace

// POSIX calls rather than iostreams: only they can fsync before the rename, which is
// what makes "never half a file" hold across a power cut and not just a crash. The
// temporary is created O_EXCL | O_NOFOLLOW under an unpredictable name, so a link
// planted in the folder can never redirect the write, and it is removed on every way out.
void write_file_atomically(const std::string& path, std::string_view contents) {
  std::string temporary;
  int fd = -1;
  for (int attempt = 0; attempt < 8 && fd < 0; ++attempt) {
    temporary = temporary_name(path);
    fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) throw InputError(path, std::string("cannot create: ") + std::strerror(errno));
  const auto fail = [&](const char* what, int error) {
    if (fd >= 0) ::close(fd);
    ::unlink(temporary.c_str());
    throw InputError(path, std::string(what) + std::strerror(error));
  };
  std::size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("write failed: ", n < 0 ? errno : ENOSPC);
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) fail("cannot flush: ", errno);
  const int closed = ::close(fd);
  fd = -1;
  if (closed != 0) fail("cannot flush: ", errno);
  if (std::rename(temporary.c_str(), path.c_str()) != 0) fail("cannot rename into place: ", errno);
  // The rename itself reaches the disk with the folder's entry.
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  const int dir = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    (void)::fsync(dir);
    ::close(dir);
  }
}

}  // namespace kata

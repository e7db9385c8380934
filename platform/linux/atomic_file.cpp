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

bool is_temporary_of(const std::string& name, const std::string& target_name) {
  const std::string prefix = target_name + ".tmp-";
  if (name.size() != prefix.size() + 16 || name.compare(0, prefix.size(), prefix) != 0) return false;
  return name.find_first_not_of("0123456789abcdef", prefix.size()) == std::string::npos;
}

}  // namespace

void remove_stale_temporaries(const std::string& path, std::chrono::seconds older_than) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  const std::string target_name = target.filename().string();
  const auto now = fs::file_time_type::clock::now();
  std::error_code error;
  for (fs::directory_iterator it(folder, error), end; !error && it != end; it.increment(error)) {
    const std::string name = it->path().filename().string();
    if (!is_temporary_of(name, target_name)) continue;
    // A regular file only (never follow or remove a link someone planted), and only
    // one no writer can still be writing: older than any write takes.
    std::error_code e;
    if (!fs::is_regular_file(fs::symlink_status(it->path(), e))) continue;
    const auto written = fs::last_write_time(it->path(), e);
    if (e || now - written < older_than) continue;
    ::unlink(it->path().c_str());
  }
}

// POSIX calls rather than iostreams: only they can fsync before the rename, which is
// what makes "never half a file" hold across a power cut and not just a crash. The
// temporary is created O_EXCL | O_NOFOLLOW under an unpredictable name, so a link
// planted in the folder can never redirect the write, and it is removed on every way out.
void write_file_atomically(const std::string& path, std::string_view contents) {
  // What a writer killed between creating its temporary and the rename left behind.
  remove_stale_temporaries(path);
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

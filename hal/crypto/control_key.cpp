#include "hal/crypto/control_key.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <openssl/crypto.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace kata {
namespace {

// Room for the longest key (128 digits) with generous trailing whitespace; a larger
// file is no key file.
constexpr std::size_t kMaxFileBytes = 1024;

[[noreturn]] void refuse(const std::string& path, const std::string& why) {
  throw std::runtime_error("control key " + path + ": " + why);
}

int hex_value(unsigned char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool is_space(unsigned char c) noexcept { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

// Closes the descriptor and wipes the buffer on every way out.
struct OpenKeyFile {
  int fd = -1;
  std::array<unsigned char, kMaxFileBytes + 1> text{};
  ~OpenKeyFile() {
    if (fd >= 0) ::close(fd);
    OPENSSL_cleanse(text.data(), text.size());
  }
};

}  // namespace

ControlKey::~ControlKey() { OPENSSL_cleanse(bytes_.data(), bytes_.size()); }

ControlKey load_control_key(const std::string& path) {
  OpenKeyFile file;
  file.fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
  if (file.fd < 0) refuse(path, std::string("cannot open: ") + std::strerror(errno));
  struct stat status {};
  if (::fstat(file.fd, &status) != 0) refuse(path, std::string("cannot stat: ") + std::strerror(errno));
  if (!S_ISREG(status.st_mode)) refuse(path, "not a regular file");
  const unsigned mode = status.st_mode & 07777;
  if ((mode & 077) != 0) {
    char text[160];
    std::snprintf(text, sizeof text,
                  "mode %04o lets group or others at it (anyone who reads the key can forge commands): "
                  "chmod 600 the file",
                  mode);
    refuse(path, text);
  }
  if (status.st_uid != ::geteuid() && status.st_uid != 0) {
    refuse(path, "owned by uid " + std::to_string(status.st_uid) + ", neither the user kata runs as (uid " +
                     std::to_string(::geteuid()) + ") nor root: chown it to the service user");
  }
  std::size_t length = 0;
  for (;;) {
    const ssize_t got = ::read(file.fd, file.text.data() + length, file.text.size() - length);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) refuse(path, std::string("cannot read: ") + std::strerror(errno));
    if (got == 0) break;
    length += static_cast<std::size_t>(got);
    if (length > kMaxFileBytes) refuse(path, "larger than " + std::to_string(kMaxFileBytes) + " bytes: not a key file");
  }
  while (length > 0 && is_space(file.text[length - 1])) --length;
  for (std::size_t i = 0; i < length; ++i) {
    if (hex_value(file.text[i]) < 0) {
      // The offending byte is not echoed: it may be part of a secret in the wrong format.
      refuse(path, "byte " + std::to_string(i) +
                       " is not a hex digit (the file holds the key as hex digits, then optionally a newline)");
    }
  }
  const std::string how = " (make one with: openssl rand -hex 32)";
  if (length % 2 != 0) refuse(path, "odd number of hex digits (" + std::to_string(length) + ")" + how);
  const std::size_t key_bytes = length / 2;
  if (key_bytes < kControlKeyMinBytes) {
    refuse(path, std::to_string(key_bytes) + " bytes of key, fewer than the " + std::to_string(kControlKeyMinBytes) +
                     " needed" + how);
  }
  if (key_bytes > kControlKeyMaxBytes) {
    refuse(path, std::to_string(key_bytes) + " bytes of key, more than the " + std::to_string(kControlKeyMaxBytes) +
                     " allowed");
  }
  ControlKey key;
  for (std::size_t i = 0; i < key_bytes; ++i) {
    key.bytes_[i] = static_cast<std::uint8_t>(hex_value(file.text[2 * i]) << 4 | hex_value(file.text[2 * i + 1]));
  }
  key.size_ = key_bytes;
  return key;
}

}  // namespace kata

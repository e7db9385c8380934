#include "hal/serial/serial_line.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <stdexcept>

namespace kata::serial {
namespace {

struct BaudRate {
  int rate;
  speed_t speed;
};

constexpr BaudRate kBaudRates[] = {
    {9600, B9600},       {19200, B19200},     {38400, B38400},     {57600, B57600},     {115200, B115200},
    {230400, B230400},   {460800, B460800},   {500000, B500000},   {576000, B576000},   {921600, B921600},
    {1000000, B1000000}, {1500000, B1500000}, {2000000, B2000000}, {3000000, B3000000}, {4000000, B4000000},
};

speed_t speed_of(int baud) noexcept {
  for (const BaudRate& b : kBaudRates) {
    if (b.rate == baud) return b.speed;
  }
  return B0;
}

}  // namespace

bool is_supported_baud(int baud) noexcept { return speed_of(baud) != B0; }

std::string supported_bauds_text() {
  std::string text;
  for (const BaudRate& b : kBaudRates) text += (text.empty() ? "" : ", ") + std::to_string(b.rate);
  return text;
}

SerialSpec parse_serial_spec(std::string_view spec) {
  SerialSpec result;
  const std::size_t at = spec.rfind('@');
  result.device = std::string(spec.substr(0, at));
  if (result.device.empty()) throw std::invalid_argument("'" + std::string(spec) + "': expected DEVICE[@BAUD]");
  if (at != std::string_view::npos) {
    const std::string_view text = spec.substr(at + 1);
    int baud = 0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), baud);
    if (text.empty() || error != std::errc{} || end != text.data() + text.size()) {
      throw std::invalid_argument("'" + std::string(spec) + "': baud rate '" + std::string(text) + "' is not a number");
    }
    result.baud = baud;
  }
  if (!is_supported_baud(result.baud)) {
    throw std::invalid_argument("'" + std::string(spec) + "': baud rate " + std::to_string(result.baud) +
                                " is not supported; use one of " + supported_bauds_text());
  }
  return result;
}

OpenedLine open_raw_serial_line(const char* device, int baud, int access) noexcept {
  OpenedLine line;
  // O_NONBLOCK: neither the open (which may wait for carrier) nor a read or write may block.
  const int fd = ::open(device, access | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    line.error = errno;
    line.failed_step = "cannot open";
    return line;
  }
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    line.error = errno;
    line.failed_step = "not a terminal (tcgetattr)";
    ::close(fd);
    return line;
  }
  // One writer per line: an advisory lock that a second kata (or anything that locks
  // the device the same way) sees before it touches the line's settings, and TIOCEXCL,
  // which refuses further opens of the terminal to everyone but root.
  if ((access & O_ACCMODE) != O_RDONLY) {
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      line.error = errno;
      line.failed_step = "in use by another process (locked)";
      ::close(fd);
      return line;
    }
    (void)::ioctl(fd, TIOCEXCL);
  }
  // Raw: no translation of 0x0D/0x0A, no signals on 0x03, no XON/XOFF on 0x11/0x13; the
  // COBS frames pass byte for byte. CLOCAL: a display without modem lines is fine.
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  const speed_t speed = speed_of(baud);
  if (speed == B0) {
    line.error = EINVAL;
    line.failed_step = "unsupported baud rate";
    ::close(fd);
    return line;
  }
  if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0 || ::tcsetattr(fd, TCSANOW, &tio) != 0) {
    line.error = errno;
    line.failed_step = "termios refused raw mode or the baud rate (tcsetattr)";
    ::close(fd);
    return line;
  }
  line.fd = fd;
  return line;
}

}  // namespace kata::serial

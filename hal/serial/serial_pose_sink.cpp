#include "hal/serial/serial_pose_sink.hpp"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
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

void bump(std::atomic<std::uint64_t>& counter) noexcept {
  counter.store(counter.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
}

const char* error_text(int error) noexcept {
  const char* text = strerrordesc_np(error);
  return text != nullptr ? text : "unknown error";
}

bool is_vanished(int error) noexcept {
  return error == EIO || error == ENXIO || error == ENODEV || error == EBADF || error == EPIPE;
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

SerialPoseSink::SerialPoseSink(SerialSinkOptions options, Clock& clock, LinkLogFn log)
    : options_(std::move(options)), clock_(clock), log_(log) {
  speed_ = speed_of(options_.baud);
  if (speed_ == B0) {
    throw std::invalid_argument("serial sink " + options_.device + ": baud rate " + std::to_string(options_.baud) +
                                " is not supported; use one of " + supported_bauds_text());
  }
  if (options_.reopen_interval_ns <= 0) {
    throw std::invalid_argument("serial sink " + options_.device + ": the reopen interval must be positive");
  }
  fd_ = open_device();
  if (fd_ < 0) {
    throw std::runtime_error("serial sink " + options_.device + ": " + failed_step_ + ": " + error_text(error_));
  }
  connected_.store(true, std::memory_order_relaxed);
}

SerialPoseSink::~SerialPoseSink() {
  if (fd_ >= 0) ::close(fd_);
}

int SerialPoseSink::open_device() noexcept {
  // O_NONBLOCK: neither the open (which may wait for carrier) nor a write may block.
  const int fd = ::open(options_.device.c_str(), O_WRONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    error_ = errno;
    failed_step_ = "cannot open";
    return -1;
  }
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    error_ = errno;
    failed_step_ = "not a terminal (tcgetattr)";
    ::close(fd);
    return -1;
  }
  // Raw: no translation of 0x0D/0x0A, no signals on 0x03, no XON/XOFF on 0x11/0x13; the
  // COBS frames pass byte for byte. CLOCAL: a display without modem lines is fine.
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, speed_) != 0 || ::cfsetospeed(&tio, speed_) != 0 || ::tcsetattr(fd, TCSANOW, &tio) != 0) {
    error_ = errno;
    failed_step_ = "termios refused raw mode or the baud rate (tcsetattr)";
    ::close(fd);
    return -1;
  }
  return fd;
}

bool SerialPoseSink::send(std::span<const std::uint8_t> packet) noexcept {
  if (packet.size() > kMaxPacketBytes) {
    bump(failures_);
    bump(other_);
    note(Fault::kTooLarge, EMSGSIZE);
    return false;
  }
  if (fd_ < 0) {
    const std::int64_t now = clock_.now_ns();
    if (now < next_reopen_ns_) {
      bump(failures_);
      return false;
    }
    fd_ = open_device();
    if (fd_ < 0) {
      next_reopen_ns_ = now + options_.reopen_interval_ns;
      bump(reopen_failures_);
      bump(failures_);
      note(Fault::kReopenFailed, error_);
      return false;
    }
    bump(reopens_);
    connected_.store(true, std::memory_order_relaxed);
    note(Fault::kReopened, 0);
  }

  std::size_t size = 0;
  if (resync_needed_) frame_[size++] = kCobsDelimiter;
  size += cobs_encode(packet, std::span(frame_).subspan(size));
  frame_[size++] = kCobsDelimiter;

  ssize_t written = -1;
  do {
    written = ::write(fd_, frame_.data(), size);
  } while (written < 0 && errno == EINTR);

  if (written == static_cast<ssize_t>(size)) {
    resync_needed_ = false;
    bump(packets_);
    return true;
  }
  bump(failures_);
  if (written >= 0) {
    // Part of the frame is on the line: the receiver must discard it, which the
    // delimiter at the start of the next frame makes sure of.
    resync_needed_ = true;
    bump(torn_);
    note(Fault::kTorn, 0);
    return false;
  }
  const int error = errno;
  if (error == EAGAIN || error == EWOULDBLOCK) {
    bump(busy_);
    note(Fault::kBusy, error);
  } else if (is_vanished(error)) {
    lose_device(error);
  } else {
    bump(other_);
    note(Fault::kOther, error);
  }
  return false;
}

void SerialPoseSink::lose_device(int error) noexcept {
  ::close(fd_);
  fd_ = -1;
  connected_.store(false, std::memory_order_relaxed);
  // Whatever the old device had half-received, the new one starts clean; a leading
  // delimiter costs one byte and guarantees it.
  resync_needed_ = true;
  next_reopen_ns_ = clock_.now_ns() + options_.reopen_interval_ns;
  bump(vanished_);
  note(Fault::kVanished, error);
}

void SerialPoseSink::note(Fault fault, int error) noexcept {
  const auto kind = static_cast<std::size_t>(fault);
  if (log_ == nullptr || logged_[kind]) return;
  logged_[kind] = true;
  const char* device = options_.device.c_str();
  const long long interval_ms = options_.reopen_interval_ns / 1'000'000;
  char line[512];
  switch (fault) {
    case Fault::kBusy:
      std::snprintf(line, sizeof line, "serial sink %s: output buffer full, packet dropped (further drops counted)",
                    device);
      break;
    case Fault::kTorn:
      std::snprintf(line, sizeof line, "serial sink %s: partial write, packet lost; resynchronising (further ones counted)",
                    device);
      break;
    case Fault::kVanished:
      std::snprintf(line, sizeof line, "serial sink %s: device vanished (%s); reopening at most every %lld ms", device,
                    error_text(error), interval_ms);
      break;
    case Fault::kReopenFailed:
      std::snprintf(line, sizeof line, "serial sink %s: reopen failed: %s: %s (retrying every %lld ms, not logged)",
                    device, failed_step_, error_text(error), interval_ms);
      break;
    case Fault::kReopened:
      std::snprintf(line, sizeof line, "serial sink %s: reopened (further reopens counted)", device);
      break;
    case Fault::kOther:
      std::snprintf(line, sizeof line, "serial sink %s: write failed: %s (further failures counted)", device,
                    error_text(error));
      break;
    case Fault::kTooLarge:
      std::snprintf(line, sizeof line, "serial sink %s: packet larger than %zu bytes refused", device, kMaxPacketBytes);
      break;
  }
  log_(line);
}

SinkCounters SerialPoseSink::counters() const noexcept {
  SinkCounters c;
  c.packets = packets_.load(std::memory_order_relaxed);
  c.failures = failures_.load(std::memory_order_relaxed);
  c.reopens = reopens_.load(std::memory_order_relaxed);
  return c;
}

SerialSinkFaults SerialPoseSink::faults() const noexcept {
  SerialSinkFaults f;
  f.busy = busy_.load(std::memory_order_relaxed);
  f.torn = torn_.load(std::memory_order_relaxed);
  f.vanished = vanished_.load(std::memory_order_relaxed);
  f.reopen_failures = reopen_failures_.load(std::memory_order_relaxed);
  f.other = other_.load(std::memory_order_relaxed);
  return f;
}

}  // namespace kata::serial

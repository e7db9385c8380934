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

const char* error_text(int error) noexcept {
  const char* text = strerrordesc_np(error);
  return text != nullptr ? text : "unknown error";
}

bool is_vanished(int error) noexcept {
  return error == EIO || error == ENXIO || error == ENODEV || error == EBADF || error == EPIPE;
}

// A device that is not there (as opposed to one that is there and refuses).
bool is_absent(int error) noexcept { return error == ENOENT || error == ENXIO || error == ENODEV; }

}  // namespace

SerialPoseSink::SerialPoseSink(SerialSinkOptions options, Clock& clock, LinkLogFn log)
    : options_(std::move(options)), clock_(clock), log_(log) {
  if (!is_supported_baud(options_.baud)) {
    throw std::invalid_argument("serial sink " + options_.device + ": baud rate " + std::to_string(options_.baud) +
                                " is not supported; use one of " + supported_bauds_text());
  }
  if (options_.reopen_interval_ns <= 0) {
    throw std::invalid_argument("serial sink " + options_.device + ": the reopen interval must be positive");
  }
  fd_ = open_device();
  if (fd_ < 0 && is_absent(error_)) {
    // Not there yet (a display switched on after the kiosk, an adapter still being
    // enumerated): waited for, as after an unplug: send() opens it on its schedule.
    next_reopen_ns_ = clock_.now_ns();
    if (log_ != nullptr) {
      char line[320];
      std::snprintf(line, sizeof line, "serial sink %s: waiting for the device (%s); opened when it appears",
                    options_.device.c_str(), error_text(error_));
      log_(line);
    }
    return;
  }
  if (fd_ < 0) {
    throw std::runtime_error("serial sink " + options_.device + ": " + failed_step_ + ": " + error_text(error_));
  }
  connected_.store(true, std::memory_order_relaxed);
}

SerialPoseSink::~SerialPoseSink() {
  if (fd_ >= 0) ::close(fd_);
}

int SerialPoseSink::open_device() noexcept {
  const OpenedLine line = open_raw_serial_line(options_.device.c_str(), options_.baud, O_WRONLY);
  error_ = line.error;
  failed_step_ = line.failed_step;
  return line.fd;
}

bool SerialPoseSink::send(std::span<const std::uint8_t> packet) noexcept {
  if (packet.size() > kMaxPacketBytes) {
    counts_.bump(&SinkCounters::failures);
    faults_.bump(&SerialSinkFaults::other);
    note(Fault::kTooLarge, EMSGSIZE);
    return false;
  }
  if (fd_ < 0) {
    const std::int64_t now = clock_.now_ns();
    if (now < next_reopen_ns_) {
      counts_.bump(&SinkCounters::failures);
      return false;
    }
    fd_ = open_device();
    if (fd_ < 0) {
      next_reopen_ns_ = now + options_.reopen_interval_ns;
      faults_.bump(&SerialSinkFaults::reopen_failures);
      counts_.bump(&SinkCounters::failures);
      note(Fault::kReopenFailed, error_);
      return false;
    }
    counts_.bump(&SinkCounters::reopens);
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
    counts_.bump(&SinkCounters::packets);
    return true;
  }
  counts_.bump(&SinkCounters::failures);
  if (written >= 0) {
    // Part of the frame is on the line: the receiver must discard it, which the
    // delimiter at the start of the next frame makes sure of.
    resync_needed_ = true;
    faults_.bump(&SerialSinkFaults::torn);
    note(Fault::kTorn, 0);
    return false;
  }
  const int error = errno;
  if (error == EAGAIN || error == EWOULDBLOCK) {
    faults_.bump(&SerialSinkFaults::busy);
    note(Fault::kBusy, error);
  } else if (is_vanished(error)) {
    lose_device(error);
  } else {
    faults_.bump(&SerialSinkFaults::other);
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
  faults_.bump(&SerialSinkFaults::vanished);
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
      std::snprintf(line, sizeof line,
                    "serial sink %s: partial write, packet lost; resynchronising (further ones counted)", device);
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

SinkCounters SerialPoseSink::counters() const noexcept { return counts_.snapshot(); }

SerialSinkFaults SerialPoseSink::faults() const noexcept { return faults_.snapshot(); }

}  // namespace kata::serial

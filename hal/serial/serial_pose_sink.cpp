#include "hal/serial/serial_pose_sink.hpp"

#include <fcntl.h>
#include <pthread.h>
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

// open(), termios and close() need little; the auxiliary threads of kThreadTable
// (platform/linux/realtime.hpp) have as much, above aarch64's PTHREAD_STACK_MIN of 128 KiB.
constexpr std::size_t kReopenerStackBytes = 256 * 1024;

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
  // The first open is made here, at start, where waiting is allowed.
  const OpenedLine line = open_device();
  fd_ = line.fd;
  error_ = line.error;
  failed_step_ = line.failed_step;
  if (fd_ < 0 && !is_absent(error_)) {
    throw std::runtime_error("serial sink " + options_.device + ": " + failed_step_ + ": " + error_text(error_));
  }
  if (fd_ < 0) {
    // Not there yet (a display switched on after the kiosk, an adapter still being
    // enumerated): waited for, as after an unplug: send() has it opened on its schedule.
    next_reopen_ns_ = clock_.now_ns();
    if (log_ != nullptr) {
      char text[320];
      std::snprintf(text, sizeof text, "serial sink %s: waiting for the device (%s); opened when it appears",
                    options_.device.c_str(), error_text(error_));
      log_(text);
    }
  } else {
    connected_.store(true, std::memory_order_relaxed);
  }
  pthread_attr_t attributes;
  pthread_attr_init(&attributes);
  pthread_attr_setstacksize(&attributes, kReopenerStackBytes);
  const int started = pthread_create(
      &reopener_, &attributes,
      [](void* sink) -> void* {
        static_cast<SerialPoseSink*>(sink)->run_reopener();
        return nullptr;
      },
      this);
  pthread_attr_destroy(&attributes);
  if (started != 0) {
    if (fd_ >= 0) ::close(fd_);
    throw std::runtime_error("serial sink " + options_.device +
                             ": cannot start its reopener thread: " + error_text(started));
  }
}

SerialPoseSink::~SerialPoseSink() {
  slot_.store(kStop, std::memory_order_release);
  slot_.notify_one();
  pthread_join(reopener_, nullptr);
  // Whatever the reopener left: a descriptor it was to close, one it opened that send()
  // never picked up.
  if (close_fd_ >= 0) ::close(close_fd_);
  if (opened_.fd >= 0) ::close(opened_.fd);
  if (fd_ >= 0) ::close(fd_);
}

OpenedLine SerialPoseSink::open_device() const noexcept {
  return open_raw_serial_line(options_.device.c_str(), options_.baud, O_WRONLY);
}

void SerialPoseSink::run_reopener() noexcept {
  (void)pthread_setname_np(pthread_self(), "kata-reopen");  // as ps -L shows it
  for (;;) {
    std::uint32_t slot = slot_.load(std::memory_order_acquire);
    while (slot == kIdle || slot == kDone) {
      slot_.wait(slot, std::memory_order_acquire);
      slot = slot_.load(std::memory_order_acquire);
    }
    if (slot == kStop) return;
    if (close_fd_ >= 0) {
      ::close(close_fd_);
      close_fd_ = -1;
    }
    if (open_wanted_) opened_ = open_device();
    std::uint32_t requested = kRequested;
    if (!slot_.compare_exchange_strong(requested, kDone, std::memory_order_acq_rel)) return;  // kStop meanwhile
  }
}

void SerialPoseSink::reopen_when_due() noexcept {
  const std::uint32_t slot = slot_.load(std::memory_order_acquire);
  if (slot == kRequested) return;  // the reopener is at it
  if (slot == kDone) {
    const bool attempted = open_wanted_;
    const OpenedLine line = opened_;
    open_wanted_ = false;
    opened_ = OpenedLine{};
    slot_.store(kIdle, std::memory_order_relaxed);
    if (attempted && line.fd >= 0) {
      fd_ = line.fd;
      counts_.bump(&SinkCounters::reopens);
      connected_.store(true, std::memory_order_relaxed);
      note(Fault::kReopened, 0);
      return;
    }
    if (attempted) {
      error_ = line.error;
      failed_step_ = line.failed_step;
      faults_.bump(&SerialSinkFaults::reopen_failures);
      note(Fault::kReopenFailed, error_);
    }
  }
  const std::int64_t now = clock_.now_ns();
  if (now < next_reopen_ns_) return;
  next_reopen_ns_ = now + options_.reopen_interval_ns;
  open_wanted_ = true;
  slot_.store(kRequested, std::memory_order_release);
  slot_.notify_one();
}

bool SerialPoseSink::send(std::span<const std::uint8_t> packet) noexcept {
  if (packet.size() > kMaxPacketBytes) {
    counts_.bump(&SinkCounters::failures);
    faults_.bump(&SerialSinkFaults::other);
    note(Fault::kTooLarge, EMSGSIZE);
    return false;
  }
  if (fd_ < 0) {
    reopen_when_due();
    if (fd_ < 0) {
      counts_.bump(&SinkCounters::failures);
      return false;
    }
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
  // The reopener closes it (a tty's close may wait for its output to drain). The slot
  // is idle: a device in use means the last attempt was picked up.
  close_fd_ = fd_;
  open_wanted_ = false;
  slot_.store(kRequested, std::memory_order_release);
  slot_.notify_one();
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

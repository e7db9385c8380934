#pragma once
// The ReActor's USB transport over libusb: finds the device by vendor:product id,
// claims its interface, keeps several preallocated asynchronous bulk-IN transfers in
// flight and hands every received byte to a sink. It knows nothing of the packet
// format (that is reactor_codec). When the device goes away (a transfer ends with
// LIBUSB_TRANSFER_NO_DEVICE, or errors persist) it closes the handle and looks for the
// device again, so a replug resumes streaming in the same process: at once on libusb's
// hotplug notice of its arrival (udev, where libusb has hotplug support: Linux), and
// every reconnect interval besides (every hotplug interval when notices come, in case
// one is missed).
//
// Threads: one. Construct, poll() and destroy on the acquisition thread; the sink is
// called from inside poll() on that thread. poll() does not allocate while streaming
// (transfers and buffers are allocated in the constructor); looking for a lost
// device does (libusb's device list), which happens only while there is no stream.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

namespace kata::reactor {

struct UsbDeviceId {
  std::uint16_t vendor = 0;
  std::uint16_t product = 0;
};

// The real ReActor's ids are not known to this project: the default is the pid.codes
// test pair 1209:0001 ("for private testing only"), so nothing real is claimed by
// accident. `kata run --source reactor:VID:PID` selects the real ids.
inline constexpr UsbDeviceId kDefaultReactorUsbId{0x1209, 0x0001};

// "VID:PID" in hexadecimal ("1209:0001", "0x04b4:0x1005"); throws std::invalid_argument
// saying what is wrong with `text`.
UsbDeviceId parse_usb_device_id(const std::string& text);
std::string to_string(UsbDeviceId id);

struct UsbTransportConfig {
  UsbDeviceId id = kDefaultReactorUsbId;
  int interface_number = 0;
  std::size_t transfers_in_flight = 4;
  std::size_t transfer_bytes = 16384;               // per transfer; used in whole endpoint packets
  std::int64_t reconnect_interval_ns = 50'000'000;  // how often a lost device is looked for
  // ... when libusb announces arrivals (hotplug): the look is then a fallback.
  std::int64_t hotplug_interval_ns = 1'000'000'000;
  int max_consecutive_errors = 8;  // transfer errors before the device counts as lost
};

// Monotonic counters for the stats line.
struct UsbTransportCounters {
  std::uint64_t transfers_completed = 0;
  std::uint64_t bytes_received = 0;
  std::uint64_t transfer_errors = 0;   // error, stall, overflow or failed resubmission
  std::uint64_t disconnects = 0;       // times the device was lost
  std::uint64_t connects = 0;          // successful opens (the first one included)
  std::uint64_t open_attempts = 0;     // looks for the device (successful or not)
  std::uint64_t hotplug_arrivals = 0;  // libusb's notices that a device of this id arrived
};

// Receives the bytes of each completed transfer, in order, from inside
// UsbTransport::poll(). Must not call back into the transport.
class UsbByteSink {
 public:
  virtual ~UsbByteSink() = default;
  virtual void on_bytes(const std::uint8_t* data, std::size_t size) noexcept = 0;
};

class UsbError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class UsbTransport {
 public:
  // Initialises libusb and allocates the transfers. Throws UsbError when libusb cannot
  // start, std::invalid_argument for an impossible configuration. Does not open the
  // device: see open_now() and poll().
  explicit UsbTransport(const UsbTransportConfig& config);
  ~UsbTransport();
  UsbTransport(const UsbTransport&) = delete;
  UsbTransport& operator=(const UsbTransport&) = delete;

  // Looks for the device once and starts streaming if it is there. False with the
  // reason in *why (device absent, cannot open, no bulk-IN endpoint, ...).
  bool open_now(std::string* why);

  // Waits at most timeout_ns for USB events and delivers received bytes to `sink`.
  // While the device is lost it looks for it (at most every reconnect interval) and
  // otherwise waits out the timeout. Never throws.
  void poll(std::int64_t timeout_ns, UsbByteSink& sink) noexcept;

  bool streaming() const noexcept;
  // Whether libusb announces arrivals here (then a replug is taken on its notice).
  bool hotplug() const noexcept;
  const UsbTransportCounters& counters() const noexcept;
  // The last reason the device could not be opened or was lost ("" when streaming).
  const std::string& last_problem() const noexcept;
  // Why the device was last lost ("" before the first loss).
  const std::string& last_disconnect_reason() const noexcept;

  struct State;  // libusb objects; public only so libusb's C callback can reach it

 private:
  std::unique_ptr<State> state_;
};

}  // namespace kata::reactor

#include "hal/reactor/usb_transport.hpp"

#include <libusb.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

namespace kata::reactor {

namespace {

using SteadyClock = std::chrono::steady_clock;

timeval to_timeval(std::int64_t ns) {
  if (ns < 0) ns = 0;
  timeval tv{};
  tv.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  tv.tv_usec = static_cast<suseconds_t>((ns % 1'000'000'000) / 1000);
  return tv;
}

std::uint16_t parse_hex16(const std::string& part, const std::string& whole) {
  std::string digits = part;
  if (digits.size() > 2 && digits[0] == '0' && (digits[1] == 'x' || digits[1] == 'X')) digits = digits.substr(2);
  if (digits.empty() || digits.size() > 4 || !std::all_of(digits.begin(), digits.end(), [](char c) {
        return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
      })) {
    throw std::invalid_argument("USB id '" + whole + "': '" + part +
                                "' is not a hexadecimal number of 1 to 4 digits (expected VID:PID, e.g. 1209:0001)");
  }
  return static_cast<std::uint16_t>(std::stoul(digits, nullptr, 16));
}

}  // namespace

UsbDeviceId parse_usb_device_id(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos || text.find(':', colon + 1) != std::string::npos) {
    throw std::invalid_argument("USB id '" + text + "': expected VID:PID in hexadecimal, e.g. 1209:0001");
  }
  return UsbDeviceId{parse_hex16(text.substr(0, colon), text), parse_hex16(text.substr(colon + 1), text)};
}

std::string to_string(UsbDeviceId id) {
  char text[16];
  std::snprintf(text, sizeof text, "%04x:%04x", id.vendor, id.product);
  return text;
}

struct UsbTransport::State {
  UsbTransportConfig config;
  libusb_context* context = nullptr;
  libusb_device_handle* handle = nullptr;
  std::vector<libusb_transfer*> transfers;
  std::vector<std::uint8_t> active;   // per transfer: submitted and not yet called back
  std::vector<std::uint8_t> buffers;  // transfers_in_flight x transfer_bytes
  std::size_t in_flight = 0;
  bool streaming = false;
  bool lost = false;
  const char* loss_reason = "";
  int consecutive_errors = 0;
  UsbByteSink* sink = nullptr;  // only while poll() runs
  UsbTransportCounters counters;
  std::string last_problem;
  std::string last_disconnect_reason;
  SteadyClock::time_point next_attempt{};
  bool hotplug = false;  // libusb announces arrivals of config.id
  bool arrived = false;  // an arrival announced since the last look
  libusb_hotplug_callback_handle hotplug_handle = 0;

  // From inside libusb's event handling (this thread): only noted; the look happens
  // after libusb returns, outside its callback.
  static int LIBUSB_CALL on_arrival(libusb_context*, libusb_device*, libusb_hotplug_event, void* self) {
    State& s = *static_cast<State*>(self);
    ++s.counters.hotplug_arrivals;
    s.arrived = true;
    return 0;  // stay registered
  }

  std::int64_t look_interval_ns() const { return hotplug ? config.hotplug_interval_ns : config.reconnect_interval_ns; }

  std::size_t index_of(const libusb_transfer* t) const {
    return static_cast<std::size_t>(std::find(transfers.begin(), transfers.end(), t) - transfers.begin());
  }

  void mark_lost(const char* reason) {
    if (!lost) loss_reason = reason;
    lost = true;
  }

  bool submit(libusb_transfer* t) {
    const int r = libusb_submit_transfer(t);
    if (r != 0) {
      ++counters.transfer_errors;
      mark_lost(r == LIBUSB_ERROR_NO_DEVICE ? "the device is gone (submitting a transfer: LIBUSB_ERROR_NO_DEVICE)"
                                            : "submitting a bulk-IN transfer failed");
      return false;
    }
    active[index_of(t)] = 1;
    ++in_flight;
    return true;
  }

  static void LIBUSB_CALL on_transfer(libusb_transfer* t) {
    State& s = *static_cast<State*>(t->user_data);
    s.active[s.index_of(t)] = 0;
    --s.in_flight;
    bool resubmit = true;
    switch (t->status) {
      case LIBUSB_TRANSFER_COMPLETED:
      case LIBUSB_TRANSFER_TIMED_OUT:  // may carry a partial buffer
        ++s.counters.transfers_completed;
        s.counters.bytes_received += static_cast<std::uint64_t>(t->actual_length);
        s.consecutive_errors = 0;
        if (t->actual_length > 0 && s.sink != nullptr) {
          s.sink->on_bytes(t->buffer, static_cast<std::size_t>(t->actual_length));
        }
        break;
      case LIBUSB_TRANSFER_CANCELLED: resubmit = false; break;
      case LIBUSB_TRANSFER_NO_DEVICE:
        s.mark_lost("the device was unplugged (transfer ended with LIBUSB_TRANSFER_NO_DEVICE)");
        resubmit = false;
        break;
      default:  // LIBUSB_TRANSFER_ERROR, _STALL, _OVERFLOW
        ++s.counters.transfer_errors;
        if (++s.consecutive_errors > s.config.max_consecutive_errors) {
          s.mark_lost("bulk-IN transfers keep failing (error, stall or overflow)");
          resubmit = false;
        }
        break;
    }
    if (resubmit && s.streaming && !s.lost) s.submit(t);
  }

  // Cancels what is in flight, waits (bounded) for the callbacks, closes the handle.
  void close_device() {
    if (handle == nullptr) return;
    for (std::size_t i = 0; i < transfers.size(); ++i) {
      if (active[i]) libusb_cancel_transfer(transfers[i]);
    }
    for (int round = 0; round < 200 && in_flight > 0; ++round) {
      timeval tv = to_timeval(10'000'000);
      libusb_handle_events_timeout_completed(context, &tv, nullptr);
    }
    libusb_release_interface(handle, config.interface_number);
    libusb_close(handle);
    handle = nullptr;
    streaming = false;
  }

  bool open_device(std::string* why) {
    ++counters.open_attempts;
    arrived = false;
    next_attempt = SteadyClock::now() + std::chrono::nanoseconds(look_interval_ns());
    const std::string id = to_string(config.id);
    auto fail = [&](const std::string& reason) {
      last_problem = reason;
      if (why != nullptr) *why = reason;
      return false;
    };
    if (in_flight > 0) {
      // Transfers of the lost connection never came back: they still belong to
      // libusb and cannot be filled again.
      return fail("cannot reopen " + id + ": " + std::to_string(in_flight) +
                  " transfers of the lost connection were never returned by libusb");
    }

    libusb_device** list = nullptr;
    const ssize_t count = libusb_get_device_list(context, &list);
    if (count < 0) return fail(std::string("cannot list USB devices: ") + libusb_strerror(static_cast<int>(count)));
    libusb_device* device = nullptr;
    for (ssize_t i = 0; i < count; ++i) {
      libusb_device_descriptor descriptor{};
      if (libusb_get_device_descriptor(list[i], &descriptor) == 0 && descriptor.idVendor == config.id.vendor &&
          descriptor.idProduct == config.id.product) {
        device = list[i];
        break;
      }
    }
    if (device == nullptr) {
      libusb_free_device_list(list, 1);
      return fail("no USB device " + id + " is connected");
    }
    const std::string where = id + " (bus " + std::to_string(libusb_get_bus_number(device)) + ", address " +
                              std::to_string(libusb_get_device_address(device)) + ")";
    libusb_device_handle* opened = nullptr;
    const int open_result = libusb_open(device, &opened);
    libusb_free_device_list(list, 1);  // an open handle keeps its device referenced
    if (open_result != 0) return fail("cannot open USB device " + where + ": " + libusb_strerror(open_result));

    // A kernel driver bound to the interface would refuse the claim; not every
    // platform supports detaching, which is fine when none is bound.
    libusb_set_auto_detach_kernel_driver(opened, 1);
    const int claim = libusb_claim_interface(opened, config.interface_number);
    if (claim != 0) {
      libusb_close(opened);
      return fail("cannot claim interface " + std::to_string(config.interface_number) + " of " + where + ": " +
                  libusb_strerror(claim));
    }

    unsigned char endpoint = 0;
    std::size_t packet_size = 0;
    libusb_config_descriptor* configuration = nullptr;
    if (libusb_get_active_config_descriptor(libusb_get_device(opened), &configuration) == 0) {
      for (int i = 0; i < configuration->bNumInterfaces && endpoint == 0; ++i) {
        const libusb_interface& interface = configuration->interface[i];
        if (interface.num_altsetting < 1 || interface.altsetting[0].bInterfaceNumber != config.interface_number)
          continue;
        const libusb_interface_descriptor& setting = interface.altsetting[0];
        for (int e = 0; e < setting.bNumEndpoints; ++e) {
          const libusb_endpoint_descriptor& ep = setting.endpoint[e];
          if ((ep.bmAttributes & 0x03) == LIBUSB_TRANSFER_TYPE_BULK &&
              (ep.bEndpointAddress & LIBUSB_ENDPOINT_DIR_MASK) == LIBUSB_ENDPOINT_IN) {
            endpoint = ep.bEndpointAddress;
            packet_size = ep.wMaxPacketSize & 0x7ff;
            break;
          }
        }
      }
      libusb_free_config_descriptor(configuration);
    }
    if (endpoint == 0 || packet_size == 0) {
      libusb_release_interface(opened, config.interface_number);
      libusb_close(opened);
      return fail("interface " + std::to_string(config.interface_number) + " of " + where + " has no bulk-IN endpoint");
    }
    if (packet_size > config.transfer_bytes) {
      libusb_release_interface(opened, config.interface_number);
      libusb_close(opened);
      return fail("the bulk-IN packet size of " + where + " (" + std::to_string(packet_size) +
                  " bytes) exceeds the transfer size (" + std::to_string(config.transfer_bytes) + ")");
    }
    // Whole packets only: a transfer that ends mid-packet would overflow.
    const std::size_t length = config.transfer_bytes / packet_size * packet_size;

    handle = opened;
    lost = false;
    loss_reason = "";
    consecutive_errors = 0;
    streaming = true;
    for (std::size_t i = 0; i < transfers.size(); ++i) {
      libusb_fill_bulk_transfer(transfers[i], handle, endpoint, buffers.data() + i * config.transfer_bytes,
                                static_cast<int>(length), &State::on_transfer, this, 0);
      if (!submit(transfers[i])) {
        const std::string reason = std::string("cannot start streaming from ") + where + ": " + loss_reason;
        close_device();
        lost = false;
        return fail(reason);
      }
    }
    ++counters.connects;
    last_problem.clear();
    return true;
  }
};

UsbTransport::UsbTransport(const UsbTransportConfig& config) : state_(std::make_unique<State>()) {
  if (config.transfers_in_flight < 1 || config.transfers_in_flight > 64) {
    throw std::invalid_argument("USB transport: transfers in flight must be 1 to 64, not " +
                                std::to_string(config.transfers_in_flight));
  }
  if (config.transfer_bytes < 64 || config.transfer_bytes > (std::size_t{1} << 20)) {
    throw std::invalid_argument("USB transport: transfer size must be 64 bytes to 1 MiB, not " +
                                std::to_string(config.transfer_bytes));
  }
  if (config.reconnect_interval_ns <= 0 || config.hotplug_interval_ns <= 0) {
    throw std::invalid_argument("USB transport: reconnect and hotplug intervals must be > 0");
  }
  State& s = *state_;
  s.config = config;
  const int r = libusb_init(&s.context);
  if (r != 0) throw UsbError(std::string("cannot initialise libusb: ") + libusb_strerror(r));
  s.buffers.assign(config.transfers_in_flight * config.transfer_bytes, 0);
  s.active.assign(config.transfers_in_flight, 0);
  for (std::size_t i = 0; i < config.transfers_in_flight; ++i) {
    libusb_transfer* t = libusb_alloc_transfer(0);
    if (t == nullptr) {
      for (libusb_transfer* done : s.transfers) libusb_free_transfer(done);
      libusb_exit(s.context);
      throw UsbError("cannot allocate libusb transfers");
    }
    s.transfers.push_back(t);
  }
  // Arrivals of this id announced by libusb (udev on Linux). Without it, or when the
  // registration fails, the transport looks every reconnect interval instead.
  if (libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG) != 0) {
    s.hotplug = libusb_hotplug_register_callback(s.context, LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED, 0, config.id.vendor,
                                                 config.id.product, LIBUSB_HOTPLUG_MATCH_ANY, &State::on_arrival, &s,
                                                 &s.hotplug_handle) == LIBUSB_SUCCESS;
  }
}

UsbTransport::~UsbTransport() {
  State& s = *state_;
  s.close_device();
  // A transfer still in flight here (its callback never came) belongs to libusb;
  // freeing it would be a use after free, so it is leaked on purpose.
  for (std::size_t i = 0; i < s.transfers.size(); ++i) {
    if (!s.active[i]) libusb_free_transfer(s.transfers[i]);
  }
  if (s.hotplug) libusb_hotplug_deregister_callback(s.context, s.hotplug_handle);
  libusb_exit(s.context);
}

bool UsbTransport::open_now(std::string* why) {
  State& s = *state_;
  if (s.handle != nullptr) return true;
  return s.open_device(why);
}

void UsbTransport::poll(std::int64_t timeout_ns, UsbByteSink& sink) noexcept {
  State& s = *state_;
  s.sink = &sink;
  if (s.handle != nullptr) {
    timeval tv = to_timeval(timeout_ns);
    libusb_handle_events_timeout_completed(s.context, &tv, nullptr);
    if (s.lost) {
      ++s.counters.disconnects;
      try {
        s.last_problem = s.loss_reason;
        s.last_disconnect_reason = s.loss_reason;
      } catch (...) {
        // Out of memory for a message: the counter above still says what happened.
      }
      s.close_device();
      s.lost = false;
      // Look again right away: an unplug seen late may already be a replug.
      s.next_attempt = SteadyClock::now();
    }
  } else {
    const auto look = [&s] {
      try {
        s.open_device(nullptr);
      } catch (...) {
        // Only std::bad_alloc can come out of building a message; stay disconnected.
      }
    };
    if (s.arrived || SteadyClock::now() >= s.next_attempt) look();
    if (s.handle == nullptr) {
      // Wait out the rest of the timeout, or until the next look, inside libusb's
      // event handling, which delivers the hotplug notice of an arrival; then look at
      // once.
      const auto wait_until = std::min(SteadyClock::now() + std::chrono::nanoseconds(timeout_ns), s.next_attempt);
      const auto wait_ns =
          std::chrono::duration_cast<std::chrono::nanoseconds>(wait_until - SteadyClock::now()).count();
      if (wait_ns > 0) {
        timeval tv = to_timeval(wait_ns);
        libusb_handle_events_timeout_completed(s.context, &tv, nullptr);
      }
      if (s.arrived) look();
    }
  }
  s.sink = nullptr;
}

bool UsbTransport::streaming() const noexcept { return state_->streaming; }
bool UsbTransport::hotplug() const noexcept { return state_->hotplug; }

const UsbTransportCounters& UsbTransport::counters() const noexcept { return state_->counters; }

const std::string& UsbTransport::last_problem() const noexcept { return state_->last_problem; }

const std::string& UsbTransport::last_disconnect_reason() const noexcept { return state_->last_disconnect_reason; }

}  // namespace kata::reactor

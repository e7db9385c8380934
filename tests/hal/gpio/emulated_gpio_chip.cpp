#include "emulated_gpio_chip.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <string_view>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <linux/gpio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <umockdev.h>

#include "emulated_gpio_handles.hpp"

namespace kata::test {

namespace {
constexpr unsigned kHandleSlots = kGpioHandleSlots;
constexpr const char* kHandlePrefix = kGpioHandleNodePrefix;
}  // namespace

struct EmulatedGpioChip::State {
  struct Line {
    bool requested = false;
    bool output = false;
    bool active_low = false;
    bool physical_high = false;  // the pin's level, whoever drives it
    std::string consumer;
    std::uint64_t writes = 0;
    std::uint64_t reads = 0;
  };
  struct Handle {
    bool given_out = false;
    int fd = -1;                  // the program-side descriptor handed back by the request
    int own_fd = -1;              // this process's descriptor of the node (closed at the end)
    bool in_child = false;        // fd is a child process's (announced by child_line_handles)
    std::vector<unsigned> lines;  // offsets, in request order
    bool v2 = false;              // granted by GPIO_V2_GET_LINE_IOCTL: values are bit masks
    ino_t inode = 0;              // what fd refers to while the program holds it
    dev_t device = 0;
  };

  std::string name;
  std::string label;
  UMockdevTestbed* testbed = nullptr;
  UMockdevIoctlBase* handler = nullptr;
  GMainContext* context = nullptr;
  GMainLoop* loop = nullptr;
  std::thread worker;
  bool ready = false;

  mutable std::mutex mutex;
  std::array<Line, kLines> lines{};
  std::array<Handle, kHandleSlots> handles{};
  bool fail_values = false;
  std::atomic<std::uint64_t> unknown{0};

  // The handler: ioctls on the chip node and on the line-handle nodes.
  static gboolean on_ioctl(UMockdevIoctlBase*, UMockdevIoctlClient* client, gpointer self) {
    return static_cast<State*>(self)->handle(client) ? TRUE : FALSE;
  }

  template <typename T>
  bool read_arg(UMockdevIoctlClient* client, UMockdevIoctlData*& data, T& value) {
    GError* error = nullptr;
    data = umockdev_ioctl_data_resolve(umockdev_ioctl_client_get_arg(client), 0, sizeof(T), &error);
    if (data == nullptr) {
      if (error != nullptr) g_error_free(error);
      umockdev_ioctl_client_complete(client, -1, EFAULT);
      return false;
    }
    std::memcpy(&value, data->data, sizeof(T));
    return true;
  }
  template <typename T>
  static void write_back(UMockdevIoctlData* data, const T& value) {
    umockdev_ioctl_data_update(data, 0, reinterpret_cast<guint8*>(const_cast<T*>(&value)), sizeof(T));
    g_object_unref(data);
  }
  // Completes an ioctl whose argument read_arg read into `value`: with `error`, or with
  // `value` written back to the caller.
  template <typename T>
  static bool answer(UMockdevIoctlClient* client, UMockdevIoctlData* data, int error, const T& value) {
    if (error != 0) {
      g_object_unref(data);
      umockdev_ioctl_client_complete(client, -1, error);
      return true;
    }
    write_back(data, value);
    umockdev_ioctl_client_complete(client, 0, 0);
    return true;
  }

  // A closed line-handle descriptor releases its lines, as closing it does in the
  // kernel. umockdev 0.17 does not tell the handler when the program closes a
  // descriptor (its client "connected" notification never fires), so the emulation
  // looks: a handle whose descriptor no longer refers to the node it was opened on
  // (closed, or its number reused for another file) has been closed. Caller holds mutex.
  void reap_closed_handles() {
    for (Handle& handle : handles) {
      // A child's descriptor cannot be looked at from here: its lines stay requested.
      if (!handle.given_out || handle.lines.empty() || handle.in_child) continue;
      struct stat now {};
      if (::fstat(handle.fd, &now) == 0 && now.st_ino == handle.inode && now.st_dev == handle.device) continue;
      for (unsigned offset : handle.lines) {
        lines[offset].requested = false;
        lines[offset].consumer.clear();
      }
      handle.lines.clear();
    }
  }

  bool handle(UMockdevIoctlClient* client) {
    const std::string_view node = umockdev_ioctl_client_get_devnode(client);
    const gulong request = umockdev_ioctl_client_get_request(client);
    if (node.rfind(kHandlePrefix, 0) == 0) {
      // No exception may cross the C frames of the GLib callback: from_chars, and an
      // unknown slot number is answered EBADF below.
      const std::string_view digits = node.substr(std::strlen(kHandlePrefix));
      unsigned slot = kHandleSlots;
      std::from_chars(digits.data(), digits.data() + digits.size(), slot);
      return handle_line_values(client, slot, request);
    }
    UMockdevIoctlData* data = nullptr;
    switch (request) {
      case GPIO_GET_CHIPINFO_IOCTL: {
        gpiochip_info info{};
        if (!read_arg(client, data, info)) return true;
        std::strncpy(info.name, name.c_str(), sizeof(info.name) - 1);
        std::strncpy(info.label, label.c_str(), sizeof(info.label) - 1);
        info.lines = kLines;
        write_back(data, info);
        umockdev_ioctl_client_complete(client, 0, 0);
        return true;
      }
      case GPIO_GET_LINEINFO_IOCTL: {
        gpioline_info info{};
        if (!read_arg(client, data, info)) return true;
        if (info.line_offset >= kLines) {
          g_object_unref(data);
          umockdev_ioctl_client_complete(client, -1, EINVAL);
          return true;
        }
        {
          std::lock_guard lock(mutex);
          reap_closed_handles();
          const Line& line = lines[info.line_offset];
          info.flags = 0;
          if (line.requested) info.flags |= GPIOLINE_FLAG_KERNEL;
          if (line.output) info.flags |= GPIOLINE_FLAG_IS_OUT;
          if (line.active_low) info.flags |= GPIOLINE_FLAG_ACTIVE_LOW;
          std::snprintf(info.name, sizeof(info.name), "line%u", info.line_offset);
          std::memset(info.consumer, 0, sizeof(info.consumer));
          std::strncpy(info.consumer, line.consumer.c_str(), sizeof(info.consumer) - 1);
        }
        write_back(data, info);
        umockdev_ioctl_client_complete(client, 0, 0);
        return true;
      }
      case GPIO_GET_LINEHANDLE_IOCTL: {
        gpiohandle_request handle_request{};
        if (!read_arg(client, data, handle_request)) return true;
        return answer(client, data, grant(handle_request), handle_request);
      }
      case GPIO_V2_GET_LINE_IOCTL: {
        gpio_v2_line_request line_request{};
        if (!read_arg(client, data, line_request)) return true;
        return answer(client, data, grant_v2(line_request), line_request);
      }
      default:
        unknown.fetch_add(1);
        umockdev_ioctl_client_complete(client, -1, ENOTTY);
        return true;
    }
  }

  // The next free pre-opened descriptor, or nullptr. Caller holds mutex.
  Handle* free_handle() {
    for (Handle& handle : handles) {
      if (!handle.given_out) return &handle;
    }
    return nullptr;
  }

  // A line-handle request as the kernel checks it: lines exist and are free, input or
  // output; the handle gets the next pre-opened descriptor.
  int grant(gpiohandle_request& request) {
    std::lock_guard lock(mutex);
    reap_closed_handles();
    if (request.lines == 0 || request.lines > GPIOHANDLES_MAX) return EINVAL;
    const bool output = (request.flags & GPIOHANDLE_REQUEST_OUTPUT) != 0;
    const bool input = (request.flags & GPIOHANDLE_REQUEST_INPUT) != 0;
    if (output == input) return EINVAL;
    for (unsigned i = 0; i < request.lines; ++i) {
      if (request.lineoffsets[i] >= kLines) return EINVAL;
      if (lines[request.lineoffsets[i]].requested) return EBUSY;
    }
    Handle* handle = free_handle();
    if (handle == nullptr) return ENOMEM;
    handle->given_out = true;
    handle->v2 = false;
    handle->lines.assign(request.lineoffsets, request.lineoffsets + request.lines);
    for (unsigned i = 0; i < request.lines; ++i) {
      Line& line = lines[request.lineoffsets[i]];
      line.requested = true;
      line.output = output;
      line.active_low = (request.flags & GPIOHANDLE_REQUEST_ACTIVE_LOW) != 0;
      line.consumer =
          std::string(request.consumer_label, strnlen(request.consumer_label, sizeof(request.consumer_label)));
      if (output) line.physical_high = (request.default_values[i] != 0) != line.active_low;
    }
    request.fd = handle->fd;
    return 0;
  }

  // A v2 line request (libgpiod 2.x) as the kernel checks it: lines exist and are
  // free; each line's flags are the request's, or those of the last flags attribute
  // whose mask names it; input or output, not both; output values from the
  // output-values attribute. The handle gets the next pre-opened descriptor.
  int grant_v2(gpio_v2_line_request& request) {
    std::lock_guard lock(mutex);
    reap_closed_handles();
    if (request.num_lines == 0 || request.num_lines > GPIO_V2_LINES_MAX) return EINVAL;
    if (request.config.num_attrs > GPIO_V2_LINE_NUM_ATTRS_MAX) return EINVAL;
    for (unsigned i = 0; i < request.num_lines; ++i) {
      if (request.offsets[i] >= kLines) return EINVAL;
      if (lines[request.offsets[i]].requested) return EBUSY;
    }
    const auto flags_of = [&](unsigned i) {
      std::uint64_t flags = request.config.flags;
      for (unsigned a = 0; a < request.config.num_attrs; ++a) {
        const gpio_v2_line_config_attribute& attribute = request.config.attrs[a];
        if (attribute.attr.id == GPIO_V2_LINE_ATTR_ID_FLAGS && (attribute.mask >> i & 1u) != 0) {
          flags = attribute.attr.flags;
        }
      }
      return flags;
    };
    const auto output_value_of = [&](unsigned i) {
      bool value = false;
      for (unsigned a = 0; a < request.config.num_attrs; ++a) {
        const gpio_v2_line_config_attribute& attribute = request.config.attrs[a];
        if (attribute.attr.id == GPIO_V2_LINE_ATTR_ID_OUTPUT_VALUES && (attribute.mask >> i & 1u) != 0) {
          value = (attribute.attr.values >> i & 1u) != 0;
        }
      }
      return value;
    };
    for (unsigned i = 0; i < request.num_lines; ++i) {
      const std::uint64_t flags = flags_of(i);
      if (((flags & GPIO_V2_LINE_FLAG_INPUT) != 0) == ((flags & GPIO_V2_LINE_FLAG_OUTPUT) != 0)) return EINVAL;
    }
    Handle* handle = free_handle();
    if (handle == nullptr) return ENOMEM;
    handle->given_out = true;
    handle->v2 = true;
    handle->lines.assign(request.offsets, request.offsets + request.num_lines);
    for (unsigned i = 0; i < request.num_lines; ++i) {
      const std::uint64_t flags = flags_of(i);
      Line& line = lines[request.offsets[i]];
      line.requested = true;
      line.output = (flags & GPIO_V2_LINE_FLAG_OUTPUT) != 0;
      line.active_low = (flags & GPIO_V2_LINE_FLAG_ACTIVE_LOW) != 0;
      line.consumer = std::string(request.consumer, strnlen(request.consumer, sizeof(request.consumer)));
      if (line.output) line.physical_high = output_value_of(i) != line.active_low;
    }
    request.fd = handle->fd;
    return 0;
  }

  bool handle_line_values(UMockdevIoctlClient* client, unsigned slot, gulong request) {
    UMockdevIoctlData* data = nullptr;
    if (request == kGpioAnnounceHandleFd) {
      int child_fd = -1;
      if (!read_arg(client, data, child_fd)) return true;
      g_object_unref(data);
      std::lock_guard lock(mutex);
      if (slot >= kHandleSlots || handles[slot].given_out || child_fd < 0) {
        umockdev_ioctl_client_complete(client, -1, EINVAL);
        return true;
      }
      handles[slot].fd = child_fd;
      handles[slot].in_child = true;
      umockdev_ioctl_client_complete(client, 0, 0);
      return true;
    }
    if (request == GPIO_V2_LINE_GET_VALUES_IOCTL || request == GPIO_V2_LINE_SET_VALUES_IOCTL) {
      return handle_line_values_v2(client, slot, request);
    }
    if (request != GPIOHANDLE_GET_LINE_VALUES_IOCTL && request != GPIOHANDLE_SET_LINE_VALUES_IOCTL) {
      unknown.fetch_add(1);
      umockdev_ioctl_client_complete(client, -1, ENOTTY);
      return true;
    }
    gpiohandle_data values{};
    if (!read_arg(client, data, values)) return true;
    int error = 0;
    {
      std::lock_guard lock(mutex);
      if (slot >= kHandleSlots || !handles[slot].given_out) {
        error = EBADF;
      } else if (fail_values) {
        error = EIO;
      } else {
        const Handle& handle = handles[slot];
        for (std::size_t i = 0; i < handle.lines.size(); ++i) {
          Line& line = lines[handle.lines[i]];
          if (request == GPIOHANDLE_GET_LINE_VALUES_IOCTL) {
            values.values[i] = line.physical_high != line.active_low ? 1 : 0;
            ++line.reads;
          } else if (!line.output) {
            error = EPERM;  // the kernel refuses to set an input
          } else {
            line.physical_high = (values.values[i] != 0) != line.active_low;
            ++line.writes;
          }
        }
      }
    }
    return answer(client, data, error, values);
  }
  // The v2 values ioctls: bit i of mask names the handle's i-th line; logical levels
  // (active-low applied), as the kernel does.
  bool handle_line_values_v2(UMockdevIoctlClient* client, unsigned slot, gulong request) {
    UMockdevIoctlData* data = nullptr;
    gpio_v2_line_values values{};
    if (!read_arg(client, data, values)) return true;
    int error = 0;
    {
      std::lock_guard lock(mutex);
      if (slot >= kHandleSlots || !handles[slot].given_out || !handles[slot].v2) {
        error = EBADF;
      } else if (fail_values) {
        error = EIO;
      } else {
        const Handle& handle = handles[slot];
        if (request == GPIO_V2_LINE_GET_VALUES_IOCTL) values.bits = 0;
        for (std::size_t i = 0; i < handle.lines.size(); ++i) {
          if ((values.mask >> i & 1u) == 0) continue;
          Line& line = lines[handle.lines[i]];
          if (request == GPIO_V2_LINE_GET_VALUES_IOCTL) {
            if (line.physical_high != line.active_low) values.bits |= std::uint64_t{1} << i;
            ++line.reads;
          } else if (!line.output) {
            error = EPERM;  // the kernel refuses to set an input
          } else {
            line.physical_high = (values.bits >> i & 1u) != line.active_low;
            ++line.writes;
          }
        }
      }
    }
    return answer(client, data, error, values);
  }
};

EmulatedGpioChip::EmulatedGpioChip(std::string name, std::string label) : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.name = std::move(name);
  s.label = std::move(label);
  s.testbed = umockdev_testbed_new();
  if (!umockdev_in_mock_environment()) {
    ADD_FAILURE() << "the GPIO emulation needs the umockdev preload: run this binary under umockdev-wrapper";
    return;
  }
  // get_root_dir hands over a copy the caller frees (transfer full).
  gchar* root_dir = umockdev_testbed_get_root_dir(s.testbed);
  const std::string root = root_dir;
  g_free(root_dir);

  // The chip: a device of subsystem gpio whose `dev` attribute ends in a newline, as the
  // kernel's does (libgpiod compares it with the node's major:minor after dropping the
  // last character), a /sys/bus/gpio/devices entry, and the character device node.
  const std::string description = "P: /devices/platform/" + s.name + "\nN: " + s.name +
                                  "\nE: SUBSYSTEM=gpio\nE: DEVNAME=/dev/" + s.name + "\nA: dev=254:0\\n\n";
  GError* error = nullptr;
  if (!umockdev_testbed_add_from_string(s.testbed, description.c_str(), &error)) {
    ADD_FAILURE() << "umockdev: " << (error != nullptr ? error->message : "add_from_string failed");
    if (error != nullptr) g_error_free(error);
    return;
  }
  // umockdev links /sys/bus/<subsystem>/devices itself in some versions; add it if not.
  const std::filesystem::path bus_entry = root + "/sys/bus/gpio/devices/" + s.name;
  if (!std::filesystem::exists(std::filesystem::symlink_status(bus_entry))) {
    std::filesystem::create_directories(bus_entry.parent_path());
    std::filesystem::create_directory_symlink("../../../devices/platform/" + s.name, bus_entry);
  }

  // The handler runs on a main context of its own, iterated by a worker thread, so the
  // test thread's blocking ioctls are answered while it waits.
  s.context = g_main_context_new();
  s.loop = g_main_loop_new(s.context, FALSE);
  s.handler = umockdev_ioctl_base_new();
  g_signal_connect(s.handler, "handle-ioctl", G_CALLBACK(State::on_ioctl), &s);
  g_main_context_push_thread_default(s.context);
  bool attached = umockdev_testbed_attach_ioctl(s.testbed, ("/dev/" + s.name).c_str(), s.handler, &error);
  for (unsigned slot = 0; attached && slot < kHandleSlots; ++slot) {
    const std::string node = std::string(kHandlePrefix) + std::to_string(slot);
    const std::string handle_description = "P: /devices/virtual/kata-gpio-handle" + std::to_string(slot) +
                                           "\nN: " + node.substr(5) + "\nE: SUBSYSTEM=kata-gpio-handle\n\n";
    attached = umockdev_testbed_add_from_string(s.testbed, handle_description.c_str(), &error) &&
               umockdev_testbed_attach_ioctl(s.testbed, node.c_str(), s.handler, &error);
  }
  g_main_context_pop_thread_default(s.context);
  if (!attached) {
    ADD_FAILURE() << "umockdev attach_ioctl: " << (error != nullptr ? error->message : "failed");
    if (error != nullptr) g_error_free(error);
    return;
  }
  s.worker = std::thread([&s] {
    g_main_context_push_thread_default(s.context);
    g_main_loop_run(s.loop);
    g_main_context_pop_thread_default(s.context);
  });
  // The descriptors line requests hand out: opened here, through the preload, so that
  // their ioctls reach the handler.
  for (unsigned slot = 0; slot < kHandleSlots; ++slot) {
    const std::string node = std::string(kHandlePrefix) + std::to_string(slot);
    const int fd = ::open(node.c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) {
      ADD_FAILURE() << "cannot open the emulated line-handle node " << node << ": " << std::strerror(errno);
      return;
    }
    struct stat identity {};
    if (::fstat(fd, &identity) != 0) {
      ADD_FAILURE() << "cannot stat the emulated line-handle node " << node << ": " << std::strerror(errno);
      return;
    }
    s.handles[slot].fd = fd;
    s.handles[slot].own_fd = fd;
    s.handles[slot].inode = identity.st_ino;
    s.handles[slot].device = identity.st_dev;
  }
  s.ready = true;
}

EmulatedGpioChip::~EmulatedGpioChip() {
  State& s = *state_;
  {
    std::lock_guard lock(s.mutex);
    for (State::Handle& handle : s.handles) {
      // Ours to close unless given out to this process's program, which closed it.
      if ((!handle.given_out || handle.in_child) && handle.own_fd >= 0) ::close(handle.own_fd);
    }
  }
  if (s.worker.joinable()) {
    // Quit from inside the loop: an idle source runs only once g_main_loop_run does,
    // whereas a g_main_loop_quit that comes before the worker has started the loop
    // (a short test on a loaded machine) is lost and the join would wait forever.
    GSource* quit = g_idle_source_new();
    g_source_set_callback(
        quit,
        [](gpointer loop) -> gboolean {
          g_main_loop_quit(static_cast<GMainLoop*>(loop));
          return G_SOURCE_REMOVE;
        },
        s.loop, nullptr);
    g_source_attach(quit, s.context);
    g_source_unref(quit);
    s.worker.join();
  }
  if (s.testbed != nullptr) g_object_unref(s.testbed);
  if (s.handler != nullptr) g_object_unref(s.handler);
  if (s.loop != nullptr) g_main_loop_unref(s.loop);
  if (s.context != nullptr) g_main_context_unref(s.context);
}

bool EmulatedGpioChip::available() const { return state_->ready; }
std::string EmulatedGpioChip::device_path() const { return "/dev/" + state_->name; }

void EmulatedGpioChip::drive_input(unsigned line, bool physical_high) {
  std::lock_guard lock(state_->mutex);
  state_->lines.at(line).physical_high = physical_high;
}
bool EmulatedGpioChip::output_level(unsigned line) const {
  std::lock_guard lock(state_->mutex);
  return state_->lines.at(line).physical_high;
}
std::uint64_t EmulatedGpioChip::writes(unsigned line) const {
  std::lock_guard lock(state_->mutex);
  return state_->lines.at(line).writes;
}
std::uint64_t EmulatedGpioChip::reads(unsigned line) const {
  std::lock_guard lock(state_->mutex);
  return state_->lines.at(line).reads;
}
bool EmulatedGpioChip::requested(unsigned line) const {
  std::lock_guard lock(state_->mutex);
  state_->reap_closed_handles();
  return state_->lines.at(line).requested;
}
bool EmulatedGpioChip::requested_as_output(unsigned line) const {
  std::lock_guard lock(state_->mutex);
  state_->reap_closed_handles();
  return state_->lines.at(line).requested && state_->lines.at(line).output;
}
bool EmulatedGpioChip::active_low(unsigned line) const {
  std::lock_guard lock(state_->mutex);
  return state_->lines.at(line).active_low;
}
std::string EmulatedGpioChip::consumer(unsigned line) const {
  std::lock_guard lock(state_->mutex);
  return state_->lines.at(line).consumer;
}
void EmulatedGpioChip::fail_values(bool fail) {
  std::lock_guard lock(state_->mutex);
  state_->fail_values = fail;
}
std::uint64_t EmulatedGpioChip::unknown_requests() const { return state_->unknown.load(); }

}  // namespace kata::test

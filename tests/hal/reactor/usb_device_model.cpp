#include "tests/hal/reactor/usb_device_model.hpp"

#include <glib/gstdio.h>
#include <linux/usbdevice_fs.h>
#include <sys/ioctl.h>
#include <umockdev.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace kata::test {

namespace {

// Device descriptor, one configuration with one vendor-specific interface holding one
// bulk-IN endpoint (0x81, 512-byte packets: high speed), as the usbfs "descriptors"
// sysfs attribute presents them.
std::vector<std::uint8_t> descriptors(std::uint16_t vendor, std::uint16_t product, bool bulk_in) {
  return {18,
          1,
          0x00,
          0x02,
          0xff,
          0,
          0,
          64,  // device: USB 2.0, vendor class, ep0 64
          static_cast<std::uint8_t>(vendor),
          static_cast<std::uint8_t>(vendor >> 8),
          static_cast<std::uint8_t>(product),
          static_cast<std::uint8_t>(product >> 8),
          0x00,
          0x01,
          0,
          0,
          0,
          1,  // bcdDevice 1.00, no strings, 1 config
          9,
          2,
          25,
          0,
          1,
          1,
          0,
          0x80,
          50,  // configuration 1, 1 interface, 100 mA
          9,
          4,
          0,
          0,
          1,
          0xff,
          0,
          0,
          0,  // interface 0, 1 endpoint, vendor class
          7,
          5,
          static_cast<std::uint8_t>(bulk_in ? 0x81 : 0x02),
          0x02,
          0x00,
          0x02,
          0};  // bulk, 512 bytes
}

std::string hex4(std::uint16_t v) {
  char text[8];
  std::snprintf(text, sizeof text, "%04x", v);
  return text;
}

}  // namespace

UsbDeviceModel::UsbDeviceModel(std::uint16_t vendor, std::uint16_t product) : vendor_(vendor), product_(product) {
  testbed_ = umockdev_testbed_new();
  handler_ = UMOCKDEV_IOCTL_BASE(g_object_new(UMOCKDEV_TYPE_IOCTL_BASE, nullptr));
  g_signal_connect(handler_, "handle-ioctl", G_CALLBACK(&UsbDeviceModel::on_ioctl), this);
}

UsbDeviceModel::~UsbDeviceModel() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    connected_ = false;
    for (UMockdevIoctlData* urb : pending_urbs_) g_object_unref(urb);
    for (UMockdevIoctlData* urb : discarded_urbs_) g_object_unref(urb);
    pending_urbs_.clear();
    discarded_urbs_.clear();
  }
  if (!dev_node_.empty()) umockdev_testbed_detach_ioctl(testbed_, dev_node_.c_str(), nullptr);
  g_object_unref(testbed_);
  g_object_unref(handler_);
}

bool UsbDeviceModel::in_mock_environment() { return umockdev_in_mock_environment(); }

std::string UsbDeviceModel::add_sysfs_device(std::uint16_t vendor, std::uint16_t product, int address,
                                             const std::string& name, bool bulk_in) {
  char node[64];
  std::snprintf(node, sizeof node, "/dev/bus/usb/001/%03d", address);
  const std::string devnum = std::to_string(address);
  const std::string dev = "189:" + std::to_string(address - 1);
  const std::string vid = hex4(vendor);
  const std::string pid = hex4(product);
  // libusb reads these attributes with a trailing newline, as the kernel writes them.
  gchar* path = umockdev_testbed_add_device(
      testbed_, "usb", name.c_str(), nullptr, "idVendor", (vid + "\n").c_str(), "idProduct", (pid + "\n").c_str(),
      "busnum", "1\n", "devnum", (devnum + "\n").c_str(), "speed", "480\n", "bConfigurationValue", "1\n", "dev",
      (dev + "\n").c_str(), nullptr, "BUSNUM", "001", "DEVNUM",
      (devnum.size() < 3 ? std::string(3 - devnum.size(), '0') + devnum : devnum).c_str(), "DEVNAME", node, "DEVTYPE",
      "usb_device", "PRODUCT", (vid + "/" + pid + "/100").c_str(), nullptr);
  if (path == nullptr) throw std::runtime_error("umockdev could not add USB device " + name);
  const std::string sysfs = path;
  g_free(path);
  std::vector<std::uint8_t> bytes = descriptors(vendor, product, bulk_in);
  umockdev_testbed_set_attribute_binary(testbed_, sysfs.c_str(), "descriptors", bytes.data(),
                                        static_cast<int>(bytes.size()));
  // The node libusb opens; its ioctls go to the handler once attached.
  gchar* root = umockdev_testbed_get_root_dir(testbed_);
  const std::string file = std::string(root) + node;
  g_free(root);
  g_mkdir_with_parents(file.substr(0, file.rfind('/')).c_str(), 0755);
  g_file_set_contents(file.c_str(), "", 0, nullptr);
  return sysfs + "\n" + node;
}

void UsbDeviceModel::add_bystander(std::uint16_t vendor, std::uint16_t product, int address) {
  add_sysfs_device(vendor, product, address, "1-2");
}

void UsbDeviceModel::plug(int address, bool bulk_in) {
  const std::string both = add_sysfs_device(vendor_, product_, address, "1-1", bulk_in);
  sysfs_path_ = both.substr(0, both.find('\n'));
  dev_node_ = both.substr(both.find('\n') + 1);
  GError* error = nullptr;
  if (!umockdev_testbed_attach_ioctl(testbed_, dev_node_.c_str(), handler_, &error)) {
    const std::string message = error != nullptr ? error->message : "unknown error";
    g_clear_error(&error);
    throw std::runtime_error("umockdev could not attach the ioctl handler to " + dev_node_ + ": " + message);
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    connected_ = true;
  }
  umockdev_testbed_uevent(testbed_, sysfs_path_.c_str(), "add");
}

void UsbDeviceModel::unplug() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    connected_ = false;
    outgoing_.clear();  // what the device had not sent yet is gone with it
  }
  data_arrived_.notify_all();
  umockdev_testbed_uevent(testbed_, sysfs_path_.c_str(), "remove");
  umockdev_testbed_remove_device(testbed_, sysfs_path_.c_str());
  umockdev_testbed_detach_ioctl(testbed_, dev_node_.c_str(), nullptr);
  gchar* root = umockdev_testbed_get_root_dir(testbed_);
  g_remove((std::string(root) + dev_node_).c_str());
  g_free(root);
  dev_node_.clear();
}

void UsbDeviceModel::send(const std::uint8_t* data, std::size_t size) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    outgoing_.insert(outgoing_.end(), data, data + size);
    counters_.bytes_sent += size;
  }
  data_arrived_.notify_all();
}

std::size_t UsbDeviceModel::queued_bytes() {
  std::lock_guard<std::mutex> lock(mutex_);
  return outgoing_.size();
}

UsbModelCounters UsbDeviceModel::counters() {
  std::lock_guard<std::mutex> lock(mutex_);
  return counters_;
}

int UsbDeviceModel::on_ioctl(UMockdevIoctlBase*, UMockdevIoctlClient* client, void* self) {
  return static_cast<UsbDeviceModel*>(self)->handle(client) ? TRUE : FALSE;
}

bool UsbDeviceModel::handle(UMockdevIoctlClient* client) {
  const gulong request = umockdev_ioctl_client_get_request(client);
  UMockdevIoctlData* arg = umockdev_ioctl_client_get_arg(client);
  const gsize size = _IOC_SIZE(request);
  UMockdevIoctlData* data = nullptr;
  if (size > 0) {
    data = umockdev_ioctl_data_resolve(arg, 0, size, nullptr);
    if (data == nullptr) {
      umockdev_ioctl_client_complete(client, -1, EFAULT);
      return true;
    }
  }
  std::unique_lock<std::mutex> lock(mutex_);
  auto done = [&](long result, int error) {
    umockdev_ioctl_client_complete(client, result, error);
    return true;
  };

  switch (request) {
    case USBDEVFS_GET_CAPABILITIES:
      *reinterpret_cast<guint32*>(data->data) =
          USBDEVFS_CAP_BULK_CONTINUATION | USBDEVFS_CAP_NO_PACKET_SIZE_LIM | USBDEVFS_CAP_REAP_AFTER_DISCONNECT;
      return done(0, 0);
    case USBDEVFS_GETDRIVER: return done(-1, connected_ ? ENODATA : ENODEV);  // no kernel driver is bound
    case USBDEVFS_CLAIMINTERFACE:
    case USBDEVFS_DISCONNECT_CLAIM:
      if (!connected_) return done(-1, ENODEV);
      ++counters_.claims;
      return done(0, 0);
    case USBDEVFS_RELEASEINTERFACE:
    case USBDEVFS_SETCONFIGURATION:
    case USBDEVFS_CLEAR_HALT:
    case USBDEVFS_RESET:
    case USBDEVFS_RESETEP: return connected_ ? done(0, 0) : done(-1, ENODEV);

    case USBDEVFS_SUBMITURB: {
      if (!connected_) return done(-1, ENODEV);
      auto* urb = reinterpret_cast<usbdevfs_urb*>(data->data);
      if (urb->type != USBDEVFS_URB_TYPE_BULK || urb->endpoint != 0x81 || urb->buffer_length <= 0) {
        return done(-1, EINVAL);
      }
      // Bring the host's buffer over, so that filling it here is written back on reap.
      if (umockdev_ioctl_data_resolve(data, offsetof(usbdevfs_urb, buffer), urb->buffer_length, nullptr) == nullptr) {
        return done(-1, EFAULT);
      }
      g_object_ref(data);
      pending_urbs_.push_back(data);
      ++counters_.urbs_submitted;
      counters_.max_urbs_pending = std::max(counters_.max_urbs_pending, pending_urbs_.size());
      return done(0, 0);
    }

    case USBDEVFS_DISCARDURB: {
      const gulong address = *reinterpret_cast<const gulong*>(arg->data);
      for (auto it = pending_urbs_.begin(); it != pending_urbs_.end(); ++it) {
        if ((*it)->client_addr == address) {
          discarded_urbs_.push_back(*it);
          pending_urbs_.erase(it);
          return done(0, 0);
        }
      }
      return done(-1, EINVAL);
    }

    case USBDEVFS_REAPURB:
    case USBDEVFS_REAPURBNDELAY: {
      UMockdevIoctlData* urb_data = nullptr;
      if (!discarded_urbs_.empty()) {
        urb_data = discarded_urbs_.front();
        discarded_urbs_.pop_front();
        auto* urb = reinterpret_cast<usbdevfs_urb*>(urb_data->data);
        urb->status = -ENOENT;
        urb->actual_length = 0;
      } else if (!pending_urbs_.empty() && !connected_) {
        urb_data = pending_urbs_.front();
        pending_urbs_.pop_front();
        auto* urb = reinterpret_cast<usbdevfs_urb*>(urb_data->data);
        urb->status = -ESHUTDOWN;  // what the kernel gives URBs killed by a disconnect
        urb->actual_length = 0;
      } else if (!pending_urbs_.empty()) {
        // poll() on the emulated node is always ready, so libusb asks again at once:
        // holding the answer for up to a millisecond keeps its loop from spinning.
        data_arrived_.wait_for(lock, std::chrono::milliseconds(1), [&] { return !outgoing_.empty() || !connected_; });
        if (outgoing_.empty() || !connected_ || pending_urbs_.empty()) return done(-1, EAGAIN);
        urb_data = pending_urbs_.front();
        pending_urbs_.pop_front();
        auto* urb = reinterpret_cast<usbdevfs_urb*>(urb_data->data);
        const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(urb->buffer_length), outgoing_.size());
        auto* buffer = static_cast<std::uint8_t*>(urb->buffer);
        std::copy_n(outgoing_.begin(), n, buffer);
        outgoing_.erase(outgoing_.begin(), outgoing_.begin() + static_cast<std::ptrdiff_t>(n));
        urb->actual_length = static_cast<int>(n);
        urb->status = 0;
      } else {
        return done(-1, connected_ ? EAGAIN : ENODEV);
      }
      ++counters_.urbs_completed;
      umockdev_ioctl_data_set_ptr(data, 0, urb_data);
      done(0, 0);
      g_object_unref(urb_data);
      return true;
    }

    default: return done(-1, ENOTTY);
  }
}

}  // namespace kata::test

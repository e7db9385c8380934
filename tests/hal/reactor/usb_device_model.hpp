#pragma once
// A USB device written against umockdev's C API, for testing the real libusb in the
// same process: a testbed holds its sysfs entry (vendor:product id, descriptors with
// one bulk-IN endpoint 0x81) and /dev/bus/usb node, and an ioctl handler answers the
// usbfs requests libusb makes (capabilities, claim, submit, reap, discard).
//
// The device streams whatever bytes the test queues with send(): each reaped bulk-IN
// URB carries up to its buffer length of them, like a device that sends short
// packets when it has less. unplug() behaves like the kernel on a disconnect: URBs in
// flight complete with -ESHUTDOWN, every later request fails with ENODEV, a "remove"
// uevent goes out and the sysfs entry disappears; plug() again is a replug (a new
// device address and an "add" uevent).
//
// Threads: umockdev runs the handler on its own worker thread; send(), plug() and
// unplug() are called from the test's thread, so the queue is guarded by a mutex
// (test code, not the frame path).
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

typedef struct _UMockdevTestbed UMockdevTestbed;
typedef struct _UMockdevIoctlBase UMockdevIoctlBase;
typedef struct _UMockdevIoctlClient UMockdevIoctlClient;
typedef struct _UMockdevIoctlData UMockdevIoctlData;

namespace kata::test {

struct UsbModelCounters {
  std::size_t urbs_submitted = 0;
  std::size_t urbs_completed = 0;    // reaped with data or status
  std::size_t max_urbs_pending = 0;  // most URBs the host had in flight at once
  std::size_t claims = 0;
  std::size_t bytes_sent = 0;
};

class UsbDeviceModel {
 public:
  // Creates the testbed (sets $UMOCKDEV_DIR for the preload library).
  UsbDeviceModel(std::uint16_t vendor, std::uint16_t product);
  ~UsbDeviceModel();
  UsbDeviceModel(const UsbDeviceModel&) = delete;
  UsbDeviceModel& operator=(const UsbDeviceModel&) = delete;

  // True when the process runs under umockdev-wrapper (the testbed is live).
  static bool in_mock_environment();

  // Connects the device at bus 1, address `address` (a fresh address per plug).
  // Without `bulk_in` its one endpoint is bulk-OUT 0x02: a device the driver must refuse.
  void plug(int address, bool bulk_in = true);
  void unplug();
  // Another device on the bus that nobody should open (enumeration must filter it).
  void add_bystander(std::uint16_t vendor, std::uint16_t product, int address);

  void send(const std::uint8_t* data, std::size_t size);
  void send(const std::vector<std::uint8_t>& bytes) { send(bytes.data(), bytes.size()); }
  std::size_t queued_bytes();
  UsbModelCounters counters();

 private:
  static int on_ioctl(UMockdevIoctlBase* handler, UMockdevIoctlClient* client, void* self);
  bool handle(UMockdevIoctlClient* client);
  std::string add_sysfs_device(std::uint16_t vendor, std::uint16_t product, int address, const std::string& name,
                               bool bulk_in = true);

  std::uint16_t vendor_;
  std::uint16_t product_;
  UMockdevTestbed* testbed_ = nullptr;
  UMockdevIoctlBase* handler_ = nullptr;
  std::string sysfs_path_;
  std::string dev_node_;

  std::mutex mutex_;
  std::condition_variable data_arrived_;
  std::deque<std::uint8_t> outgoing_;
  std::deque<UMockdevIoctlData*> pending_urbs_;    // submitted, not yet reaped
  std::deque<UMockdevIoctlData*> discarded_urbs_;  // cancelled, reaped with -ENOENT
  bool connected_ = false;
  UsbModelCounters counters_;
};

}  // namespace kata::test

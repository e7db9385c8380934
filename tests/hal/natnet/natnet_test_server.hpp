#pragma once
// A NatNet server made of the real Motive 2.1 packets of ../shared/data/natnet: it
// answers NAT_CONNECT with the real NAT_SERVERINFO (data port 1511, multicast group
// 239.255.42.99, as Motive announced them), NAT_REQUEST_MODELDEF with the real model
// definitions, echo requests with the real echo response (the request's stamp and this
// server's clock patched in), and streams the real frame of data at 120 Hz, its frame
// number, timestamps and clock ticks advanced per frame (the markers stay where the
// capture put them). Multicast over the loopback interface, or unicast to the client
// that connected (the server info's multicast flag cleared). For tests and `kata record`
// / `kata run` tests; a thread of the calling process.
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <netinet/in.h>

namespace kata::test {

struct NatNetTestServerOptions {
  std::string packets_dir;  // ../shared/data/natnet
  bool unicast = false;
  double rate_hz = 120.0;
  std::string interface_address = "127.0.0.1";
};

class NatNetTestServer {
 public:
  // Throws std::runtime_error when a packet file is missing or a socket fails.
  explicit NatNetTestServer(NatNetTestServerOptions options);
  ~NatNetTestServer();
  NatNetTestServer(const NatNetTestServer&) = delete;
  NatNetTestServer& operator=(const NatNetTestServer&) = delete;

  std::uint16_t command_port() const { return command_port_; }
  // Silent while paused: no frame, no answer (a server that stopped).
  void set_paused(bool paused) { paused_.store(paused); }
  // The next frame says "tracked models changed".
  void flag_models_changed() { models_changed_.store(true); }
  // Datagrams sent between frames: a frame cut short, and bytes of no message.
  void send_damaged_packets() { damaged_.store(true); }

  std::uint64_t frames_sent() const { return frames_sent_.load(); }
  std::uint64_t connects() const { return connects_.load(); }
  std::uint64_t model_requests() const { return model_requests_.load(); }
  std::uint64_t keepalives() const { return keepalives_.load(); }
  std::uint64_t echoes() const { return echoes_.load(); }
  std::int32_t first_frame_number() const { return first_frame_number_; }

 private:
  void serve();
  void answer(const std::uint8_t* bytes, std::size_t size, const sockaddr_in& from);
  void send_frame(std::uint64_t index);

  NatNetTestServerOptions options_;
  std::vector<std::uint8_t> server_info_, model_definitions_, frame_, echo_response_;
  std::int32_t first_frame_number_ = 0;
  double first_timestamp_s_ = 0.0;
  std::uint64_t clock_frequency_hz_ = 0;
  std::uint64_t first_ticks_[3] = {};
  int command_fd_ = -1;
  std::uint16_t command_port_ = 0;
  sockaddr_in multicast_{};
  std::mutex client_mutex_;
  bool have_client_ = false;
  sockaddr_in client_{};
  std::atomic<bool> stop_{false}, paused_{false}, models_changed_{false}, damaged_{false};
  std::atomic<std::uint64_t> frames_sent_{0}, connects_{0}, model_requests_{0}, keepalives_{0}, echoes_{0};
  std::thread thread_;
};

}  // namespace kata::test

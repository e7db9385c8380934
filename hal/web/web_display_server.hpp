#pragma once
// PoseSink as a WebSocket server, and the HTTP server of the reference web display
// (docs/display.md), on one port with civetweb (Debian libcivetweb-dev):
//   GET /            and the other assets: the page, from memory (given at construction)
//   GET /actor.json  what the page draws from (given at construction)
//   /pose            WebSocket: every packet sent, as one binary message, the same bytes
//                    as the UDP sink's datagrams (docs/protocol.md)
// civetweb runs the HTTP side on its own threads, on the normal scheduler. send() writes
// to every connected browser over TCP and may block (a stalled browser, up to the write
// timeout): never_blocks() is false, so kata runs it behind a QueuedSink, on its own
// thread (engine/loop/sink_fanout.hpp). A browser that goes away is dropped from the
// list; one that connects gets the next packet.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/loop/counters.hpp"
#include "engine/ports/pose_sink.hpp"
#include "engine/protocol/link_log.hpp"

struct mg_context;
struct mg_connection;

namespace kata::web {

// A file the server serves from memory.
struct Asset {
  std::string path;          // "/" or "/kata-display.js"
  std::string content_type;  // "text/html; charset=utf-8"
  std::string_view body;     // must outlive the server (the embedded assets are static)
};

struct WebDisplayOptions {
  std::string bind = "127.0.0.1";  // numeric address to listen on ("::1", "0.0.0.0")
  std::uint16_t port = 0;          // 0: any free port (port() says which)
  std::vector<Asset> assets;
  std::string actor_json;  // served as /actor.json
  // A write to a browser that does not take it within this long fails, and the
  // browser's connection is closed (civetweb's websocket_timeout_ms; it also pings an
  // idle browser at this interval, so a vanished one is noticed).
  int write_timeout_ms = 2000;
};

class WebDisplayServer final : public PoseSink {
 public:
  // Starts listening; throws std::runtime_error saying what failed (the address, a port
  // in use).
  explicit WebDisplayServer(WebDisplayOptions options, LinkLogFn log = log_link_to_stderr);
  ~WebDisplayServer() override;
  WebDisplayServer(const WebDisplayServer&) = delete;
  WebDisplayServer& operator=(const WebDisplayServer&) = delete;

  // Writes the packet to every connected browser. True when every one took it whole
  // (and when none is connected: nobody to lose it); a browser whose write fails is
  // closed and counted as a failure. May block up to write_timeout_ms; never throws.
  bool send(std::span<const std::uint8_t> packet) noexcept override;
  SinkCounters counters() const noexcept override;

  std::uint16_t port() const noexcept { return port_; }
  std::size_t browsers() const noexcept { return browsers_.load(std::memory_order_relaxed); }
  const WebDisplayOptions& options() const noexcept { return options_; }

  // civetweb's callbacks (public for the C trampolines in the .cpp; not for callers).
  int serve(mg_connection* connection) noexcept;
  void browser_ready(mg_connection* connection) noexcept;
  void browser_closed(const mg_connection* connection) noexcept;
  void log(const char* line) const noexcept { log_(line); }

 private:
  WebDisplayOptions options_;
  LinkLogFn log_;
  mg_context* context_ = nullptr;
  std::uint16_t port_ = 0;
  std::mutex connections_mutex_;  // civetweb's threads and the writer's: never the control thread
  std::vector<mg_connection*> connections_;
  std::atomic<std::size_t> browsers_{0};
  CountsOf<SinkCounters> counts_;  // the writer's
};

}  // namespace kata::web

#include "hal/web/web_display_server.hpp"

#include <civetweb.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace kata::web {

namespace {

int serve_request(mg_connection* connection, void* server) {
  return static_cast<WebDisplayServer*>(server)->serve(connection);
}
int accept_browser(const mg_connection*, void*) { return 0; }  // 0: accept the WebSocket
void on_ready(mg_connection* connection, void* server) {
  static_cast<WebDisplayServer*>(server)->browser_ready(connection);
}
int on_data(mg_connection*, int, char*, std::size_t, void*) { return 1; }  // the page sends nothing we need: keep open
void on_close(const mg_connection* connection, void* server) {
  static_cast<WebDisplayServer*>(server)->browser_closed(connection);
}

// civetweb's messages (a port in use, ...) go to the server's log rather than civetweb's
// own stderr lines, so a test or the service's journal sees them like any link's faults.
int on_log(const mg_connection* connection, const char* message) {
  const mg_context* context = connection != nullptr ? mg_get_context(connection) : nullptr;
  auto* server = context != nullptr ? static_cast<WebDisplayServer*>(mg_get_user_data(context)) : nullptr;
  char line[512];
  std::snprintf(line, sizeof line, "web display: %s", message != nullptr ? message : "");
  line[std::strcspn(line, "\r\n")] = '\0';  // civetweb's lines may end in a newline; ours never do
  if (server != nullptr) {
    server->log(line);
  } else {
    log_link_to_stderr(line);
  }
  return 1;
}

bool is_numeric_address(const std::string& text) {
  return !text.empty() && text.find_first_not_of("0123456789abcdefABCDEF.:") == std::string::npos;
}

}  // namespace

WebDisplayServer::WebDisplayServer(WebDisplayOptions options, LinkLogFn log) : options_(std::move(options)), log_(log) {
  if (!is_numeric_address(options_.bind)) {
    throw std::invalid_argument("web display: listen address '" + options_.bind +
                                "' must be numeric (127.0.0.1, ::1, 0.0.0.0), not a name");
  }
  if (options_.write_timeout_ms <= 0) throw std::invalid_argument("web display: the write timeout must be positive");
  mg_init_library(MG_FEATURES_WEBSOCKET);
  const bool v6 = options_.bind.find(':') != std::string::npos;
  const std::string listening = (v6 ? "[" + options_.bind + "]" : options_.bind) + ":" + std::to_string(options_.port);
  const std::string timeout = std::to_string(options_.write_timeout_ms);
  const char* settings[] = {"listening_ports",
                            listening.c_str(),
                            "num_threads",
                            "8",
                            "request_timeout_ms",
                            timeout.c_str(),
                            "websocket_timeout_ms",
                            timeout.c_str(),
                            "enable_websocket_ping_pong",
                            "yes",
                            "enable_directory_listing",
                            "no",
                            nullptr};
  mg_callbacks callbacks{};
  callbacks.log_message = on_log;
  mg_init_data init{};
  init.callbacks = &callbacks;
  init.user_data = this;
  init.configuration_options = settings;
  mg_error_data error{};
  unsigned error_code = 0;
  char error_text[256] = "";
  error.code = &error_code;
  error.text = error_text;
  error.text_buffer_size = sizeof error_text;
  context_ = mg_start2(&init, &error);
  if (context_ == nullptr) {
    mg_exit_library();
    throw std::runtime_error("web display on " + listening + ": " +
                             (error_text[0] != '\0' ? error_text : "cannot start"));
  }
  mg_server_port ports[1]{};
  if (mg_get_server_ports(context_, 1, ports) < 1) {
    mg_stop(context_);
    mg_exit_library();
    throw std::runtime_error("web display on " + listening + ": no listening port");
  }
  port_ = static_cast<std::uint16_t>(ports[0].port);
  mg_set_request_handler(context_, "/", serve_request, this);
  mg_set_websocket_handler(context_, "/pose", accept_browser, on_ready, on_data, on_close, this);
}

WebDisplayServer::~WebDisplayServer() {
  mg_stop(context_);  // closes every connection (browser_closed runs) and joins civetweb's threads
  mg_exit_library();
}

int WebDisplayServer::serve(mg_connection* connection) noexcept {
  const mg_request_info* request = mg_get_request_info(connection);
  const std::string_view uri = request->local_uri != nullptr ? request->local_uri : "";
  const std::string_view method = request->request_method != nullptr ? request->request_method : "";
  if (method != "GET" && method != "HEAD") {
    mg_send_http_error(connection, 405, "kata's web display only answers GET");
    return 405;
  }
  std::string_view body;
  const char* type = nullptr;
  if (uri == "/actor.json") {
    body = options_.actor_json;
    type = "application/json";
  } else {
    for (const Asset& asset : options_.assets) {
      if (asset.path == uri) {
        body = asset.body;
        type = asset.content_type.c_str();
      }
    }
  }
  if (type == nullptr) {
    mg_send_http_error(connection, 404, "not found: %s", std::string(uri).c_str());
    return 404;
  }
  mg_printf(connection,
            "HTTP/1.1 200 OK\r\nContent-Type: %s\r\nContent-Length: %zu\r\nCache-Control: no-cache\r\n"
            "Connection: close\r\n\r\n",
            type, body.size());
  if (method == "GET") mg_write(connection, body.data(), body.size());
  return 200;
}

void WebDisplayServer::browser_ready(mg_connection* connection) noexcept {
  const std::lock_guard lock(connections_mutex_);
  connections_.push_back(connection);
  browsers_.store(connections_.size(), std::memory_order_relaxed);
}

void WebDisplayServer::browser_closed(const mg_connection* connection) noexcept {
  const std::lock_guard lock(connections_mutex_);
  std::erase(connections_, connection);
  browsers_.store(connections_.size(), std::memory_order_relaxed);
}

bool WebDisplayServer::send(std::span<const std::uint8_t> packet) noexcept {
  bool all = true;
  const std::lock_guard lock(connections_mutex_);
  for (mg_connection* connection : connections_) {
    const int written = mg_websocket_write(connection, MG_WEBSOCKET_OPCODE_BINARY,
                                           reinterpret_cast<const char*>(packet.data()), packet.size());
    if (written <= 0) all = false;
  }
  counts_.bump(all ? &SinkCounters::packets : &SinkCounters::failures);
  return all;
}

SinkCounters WebDisplayServer::counters() const noexcept { return counts_.snapshot(); }

}  // namespace kata::web

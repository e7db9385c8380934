// The WebSocket sink's server on a real port on loopback: its HTTP answers read over a
// plain socket, and the packets it sends received by civetweb's own WebSocket client,
// byte for byte.
#include "hal/web/web_display_server.hpp"

#include <civetweb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace kata::web {
namespace {

constexpr std::string_view kPage = "<html>the page</html>";
constexpr std::string_view kScript = "console.log(1);";

WebDisplayOptions options() {
  WebDisplayOptions o;
  o.assets = {{"/", "text/html; charset=utf-8", kPage}, {"/kata-display.js", "text/javascript", kScript}};
  o.actor_json = R"({"schema":"kata-actor-1"})";
  return o;
}

// One HTTP/1.1 request, the whole answer (the server closes the connection).
std::string http(std::uint16_t port, const std::string& request) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string answer;
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) {
    ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
    char buffer[4096];
    for (ssize_t n; (n = ::recv(fd, buffer, sizeof buffer, 0)) > 0;) answer.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return answer;
}
std::string get(std::uint16_t port, const std::string& path) {
  return http(port, "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
}

TEST(WebDisplayServer, ServesThePageItsScriptAndActorJsonFromMemory) {
  WebDisplayServer server(options());
  ASSERT_NE(server.port(), 0);
  const std::string page = get(server.port(), "/");
  EXPECT_EQ(page.rfind("HTTP/1.1 200", 0), 0u) << page;
  EXPECT_NE(page.find("Content-Type: text/html"), std::string::npos);
  EXPECT_NE(page.find(std::string(kPage)), std::string::npos);
  EXPECT_NE(get(server.port(), "/kata-display.js").find(std::string(kScript)), std::string::npos);
  const std::string actor = get(server.port(), "/actor.json");
  EXPECT_NE(actor.find("Content-Type: application/json"), std::string::npos);
  EXPECT_NE(actor.find("kata-actor-1"), std::string::npos);
}

TEST(WebDisplayServer, UnknownPathsAre404AndOtherMethods405) {
  WebDisplayServer server(options());
  EXPECT_EQ(get(server.port(), "/etc/passwd").rfind("HTTP/1.1 404", 0), 0u);
  EXPECT_EQ(get(server.port(), "/../../etc/passwd").find("root:"), std::string::npos);
  const std::string post =
      http(server.port(), "POST / HTTP/1.1\r\nHost: x\r\nContent-Length: 2\r\nConnection: close\r\n\r\nhi");
  EXPECT_EQ(post.rfind("HTTP/1.1 405", 0), 0u) << post;
}

// The log given to the server, written from civetweb's threads as well as ours.
std::mutex logged_mutex;
std::vector<std::string> logged;
void record_line(const char* line) noexcept {
  const std::lock_guard lock(logged_mutex);
  logged.emplace_back(line);
}

TEST(WebDisplayServer, RefusesANameAsListenAddressAndAPortInUse) {
  WebDisplayOptions named = options();
  named.bind = "localhost";
  EXPECT_THROW(WebDisplayServer{named}, std::invalid_argument);
  WebDisplayServer first(options());
  WebDisplayOptions same = options();
  same.port = first.port();
  logged.clear();
  EXPECT_THROW((WebDisplayServer{same, record_line}), std::runtime_error);
  // civetweb's own words about the port go to the log the server was given, one line
  // each, not to stderr behind its back.
  const std::lock_guard lock(logged_mutex);
  ASSERT_FALSE(logged.empty());
  EXPECT_EQ(logged.front().rfind("web display: ", 0), 0u) << logged.front();
  EXPECT_NE(logged.front().find(std::to_string(first.port())), std::string::npos) << logged.front();
  for (const std::string& line : logged) EXPECT_EQ(line.find('\n'), std::string::npos) << line;
}

struct Received {
  std::mutex mutex;
  std::vector<std::vector<std::uint8_t>> messages;
  std::atomic<bool> closed{false};
};
int on_message(mg_connection*, int flags, char* data, std::size_t size, void* user) {
  auto* r = static_cast<Received*>(user);
  if ((flags & 0x0f) == MG_WEBSOCKET_OPCODE_BINARY) {
    const std::lock_guard lock(r->mutex);
    r->messages.emplace_back(data, data + size);
  }
  return 1;
}
void on_closed(const mg_connection*, void* user) { static_cast<Received*>(user)->closed = true; }

TEST(WebDisplayServer, EveryPacketGoesToEveryBrowserAsOneBinaryMessage) {
  WebDisplayServer server(options());
  // With nobody connected a send loses nothing.
  const std::array<std::uint8_t, 3> early{1, 2, 3};
  EXPECT_TRUE(server.send(early));
  Received a, b;
  char error[256] = "";
  mg_connection* ca = mg_connect_websocket_client("127.0.0.1", server.port(), 0, error, sizeof error, "/pose", nullptr,
                                                  on_message, on_closed, &a);
  ASSERT_NE(ca, nullptr) << error;
  mg_connection* cb = mg_connect_websocket_client("127.0.0.1", server.port(), 0, error, sizeof error, "/pose", nullptr,
                                                  on_message, on_closed, &b);
  ASSERT_NE(cb, nullptr) << error;
  for (int i = 0; i < 100 && server.browsers() < 2; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(server.browsers(), 2u);
  std::vector<std::array<std::uint8_t, 48>> sent(20);
  for (std::size_t i = 0; i < sent.size(); ++i) {
    sent[i].fill(static_cast<std::uint8_t>(i));
    ASSERT_TRUE(server.send(sent[i]));
  }
  for (Received* r : {&a, &b}) {
    for (int i = 0; i < 200; ++i) {
      {
        const std::lock_guard lock(r->mutex);
        if (r->messages.size() >= sent.size()) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    const std::lock_guard lock(r->mutex);
    ASSERT_EQ(r->messages.size(), sent.size());
    for (std::size_t i = 0; i < sent.size(); ++i) {
      EXPECT_EQ(r->messages[i], std::vector<std::uint8_t>(sent[i].begin(), sent[i].end())) << i;
    }
  }
  EXPECT_EQ(server.counters().packets, sent.size() + 1);
  // A browser that leaves is dropped from the list; the other still gets everything.
  mg_close_connection(ca);
  for (int i = 0; i < 200 && server.browsers() > 1; ++i) {
    server.send(sent[0]);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(server.browsers(), 1u);
  mg_close_connection(cb);
}

}  // namespace
}  // namespace kata::web

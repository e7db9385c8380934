// ServiceNotifier against a real AF_UNIX datagram socket standing in for systemd's
// NOTIFY_SOCKET: what each call sends, byte for byte; WATCHDOG_USEC read; a status line's
// newline cannot start another assignment; and nothing at all without NOTIFY_SOCKET.
#include "platform/linux/service_notifier.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace kata {
namespace {

class NotifySocket {
 public:
  NotifySocket() : path_("/tmp/kata-notify-test-" + std::to_string(::getpid())) {
    ::unlink(path_.c_str());
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, path_.c_str(), sizeof a.sun_path - 1);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  }
  ~NotifySocket() {
    ::close(fd_);
    ::unlink(path_.c_str());
    ::unsetenv("NOTIFY_SOCKET");
    ::unsetenv("WATCHDOG_USEC");
  }
  const std::string& path() const { return path_; }
  std::vector<std::string> received() {
    std::vector<std::string> out;
    pollfd p{fd_, POLLIN, 0};
    while (::poll(&p, 1, 100) > 0) {
      char b[1024];
      const ssize_t n = ::recv(fd_, b, sizeof b, 0);
      if (n < 0) break;
      out.emplace_back(b, static_cast<std::size_t>(n));
    }
    return out;
  }

 private:
  std::string path_;
  int fd_ = -1;
};

TEST(ServiceNotifier, SendsEachNotificationAsOneDatagram) {
  NotifySocket socket;
  ::setenv("NOTIFY_SOCKET", socket.path().c_str(), 1);
  ::setenv("WATCHDOG_USEC", "4000000", 1);
  ServiceNotifier notifier;
  EXPECT_TRUE(notifier.enabled());
  EXPECT_EQ(notifier.watchdog_timeout_ns(), 4'000'000'000);
  notifier.ready("running");
  notifier.watchdog();
  notifier.status("two\nlines");
  notifier.stopping("bye");
  const std::vector<std::string> got = socket.received();
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0], "READY=1\nSTATUS=running");
  EXPECT_EQ(got[1], "WATCHDOG=1");
  EXPECT_EQ(got[2], "STATUS=two lines");
  EXPECT_EQ(got[3], "STOPPING=1\nSTATUS=bye");
  EXPECT_EQ(notifier.failures(), 0u);
  // A status is cut at 400 bytes.
  notifier.status(std::string(1000, 'x').c_str());
  const std::vector<std::string> long_one = socket.received();
  ASSERT_EQ(long_one.size(), 1u);
  EXPECT_EQ(long_one[0].size(), std::string("STATUS=").size() + 400);
}

TEST(ServiceNotifier, DoesNothingWithoutNotifySocket) {
  NotifySocket socket;
  ::unsetenv("NOTIFY_SOCKET");
  ::setenv("WATCHDOG_USEC", "4000000", 1);
  ServiceNotifier notifier;
  EXPECT_FALSE(notifier.enabled());
  EXPECT_EQ(notifier.watchdog_timeout_ns(), 0);
  notifier.ready("x");
  notifier.watchdog();
  EXPECT_TRUE(socket.received().empty());
  EXPECT_EQ(notifier.failures(), 0u);
}

TEST(ServiceNotifier, ASocketNobodyListensOnIsCounted) {
  ::setenv("NOTIFY_SOCKET", "/tmp/kata-no-such-notify-socket", 1);
  ServiceNotifier notifier;
  notifier.watchdog();
  EXPECT_EQ(notifier.failures(), 1u);
  ::unsetenv("NOTIFY_SOCKET");
}

}  // namespace
}  // namespace kata

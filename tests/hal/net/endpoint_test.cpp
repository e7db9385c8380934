#include "hal/net/endpoint.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

namespace kata::net {
namespace {

TEST(Endpoint, ParsesHostPortSpecs) {
  HostPort e = parse_host_port("127.0.0.1:9000");
  EXPECT_EQ(e.host, "127.0.0.1");
  EXPECT_EQ(e.port, 9000);
  e = parse_host_port("display.local:65535");
  EXPECT_EQ(e.host, "display.local");
  EXPECT_EQ(e.port, 65535);
  e = parse_host_port("[::1]:7");
  EXPECT_EQ(e.host, "::1");
  EXPECT_EQ(e.port, 7);
}

TEST(Endpoint, ParsesBindSpecs) {
  // A bare port is loopback: a port opens to other hosts only when its address says so.
  HostPort e = parse_bind_spec("9100");
  EXPECT_EQ(e.host, "127.0.0.1");
  EXPECT_EQ(e.port, 9100);
  EXPECT_EQ(parse_bind_spec("0.0.0.0:9100").host, "0.0.0.0");
  EXPECT_EQ(parse_bind_spec("9100", "").host, "");  // the local end of a sender: any
  e = parse_bind_spec("127.0.0.1:0");
  EXPECT_EQ(e.host, "127.0.0.1");
  EXPECT_EQ(e.port, 0);
}

TEST(Endpoint, RejectsMalformedSpecsNamingThem) {
  for (const char* bad :
       {"", "host", "host:", ":9000", "host:0", "host:65536", "host:12x", "::1:9000", "[::1]9000", "[::1"}) {
    try {
      parse_host_port(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + bad + "'"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(parse_bind_spec("70000"), std::invalid_argument);
  EXPECT_THROW(parse_bind_spec("-1"), std::invalid_argument);
}

TEST(Endpoint, ResolvesAndFormats) {
  const ResolvedAddress a = resolve_udp({"127.0.0.1", 9000}, false);
  EXPECT_EQ(a.family, AF_INET);
  char text[64];
  format_address(a.address, text, sizeof text);
  EXPECT_STREQ(text, "127.0.0.1:9000");
  const ResolvedAddress any = resolve_udp({"", 5}, true);
  format_address(any.address, text, sizeof text);
  EXPECT_STREQ(text, "0.0.0.0:5");
  EXPECT_THROW(resolve_udp({"no-such-host.invalid", 9}, false), std::runtime_error);
}

}  // namespace
}  // namespace kata::net

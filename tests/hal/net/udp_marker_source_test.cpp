// UdpMarkerSource over real UDP on loopback: the test sends KMRK datagrams, good and
// malformed, and reads frames from the source.
#include "hal/net/udp_marker_source.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/protocol/crc32.hpp"
#include "engine/protocol/little_endian.hpp"
#include "engine/protocol/marker_datagram.hpp"
#include "tests/hal/net/manual_clock.hpp"

namespace kata::net {
namespace {

std::vector<std::string> g_log;
void record_log(const char* line) noexcept { g_log.emplace_back(line); }

constexpr std::int64_t kWaitNs = 2'000'000'000;  // generous: loopback delivers in microseconds

MarkerLayout layout_of(std::size_t count) {
  MarkerLayout layout;
  for (std::size_t i = 0; i < count; ++i) layout.labels.push_back("M" + std::to_string(i));
  return layout;
}

class Sender {
 public:
  explicit Sender(std::uint16_t port, std::uint32_t to_address = INADDR_LOOPBACK) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    to_.sin_family = AF_INET;
    to_.sin_port = htons(port);
    to_.sin_addr.s_addr = htonl(to_address);
  }
  ~Sender() { ::close(fd_); }
  void send(const std::vector<std::uint8_t>& bytes) {
    ASSERT_EQ(::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to_), sizeof to_),
              static_cast<ssize_t>(bytes.size()));
  }

 private:
  int fd_ = -1;
  sockaddr_in to_{};
};

Frame frame_of(std::size_t markers, float offset) {
  Frame f;
  f.marker_count = static_cast<std::uint16_t>(markers);
  for (std::size_t i = 0; i < markers; ++i) f.set_marker(i, Vec3f(offset + i, -2.0f * i, 1000.0f + offset));
  return f;
}

std::vector<std::uint8_t> datagram_of(const Frame& f, std::uint32_t sequence) {
  std::vector<std::uint8_t> out(kMarkerDatagramMaxBytes);
  out.resize(encode_marker_datagram(f, 0, sequence, 777, out));
  return out;
}

void reseal(std::vector<std::uint8_t>& bytes) {
  wire::put_u32(bytes.data() + bytes.size() - 4, wire::crc32_of(bytes.data(), bytes.size() - 4));
}

TEST(UdpMarkerSource, DeliversValidDatagramsIntact) {
  test::ManualClock clock;
  UdpMarkerSource source({"127.0.0.1", 0}, layout_of(30), clock, record_log);
  EXPECT_EQ(source.layout().count(), 30u);
  Sender sender(source.bound_port());
  for (std::uint32_t s = 0; s < 200; ++s) {
    Frame sent = frame_of(30, static_cast<float>(s));
    if (s % 10 == 3) sent.valid[s % 30] = false;  // occluded: goes out as NaN
    sender.send(datagram_of(sent, 1000 + s));
    clock.set(5'000'000'000 + s * 1000);
    Frame got;
    ASSERT_EQ(source.next_frame(got, kWaitNs), SourceStatus::kFrame) << s;
    EXPECT_EQ(got.marker_count, 30);
    EXPECT_EQ(got.sequence, 1000u + s);
    EXPECT_EQ(got.capture_time_ns, 5'000'000'000 + s * 1000) << "capture time = the injected clock at arrival";
    EXPECT_EQ(got.valid, sent.valid);
    for (std::size_t i = 0; i < 30; ++i) {
      if (sent.valid[i]) {
        EXPECT_EQ(got.position_mm[i], sent.position_mm[i]);
      }
    }
  }
  EXPECT_EQ(source.counters().frames, 200u);
  EXPECT_EQ(source.counters().bad_input, 0u);
  EXPECT_EQ(source.occluded_markers(), 20u);
}

TEST(UdpMarkerSource, WithoutAnAddressItListensOnLoopbackOnly) {
  // udp:PORT binds 127.0.0.1, not every interface: a datagram to another address of
  // this host (127.0.0.2 stands in for the LAN address, which this machine may lack)
  // does not reach it; one to 127.0.0.1 does.
  test::ManualClock clock;
  UdpMarkerSource source({"", 0}, layout_of(3), clock, record_log);
  Sender elsewhere(source.bound_port(), 0x7F000002);
  elsewhere.send(datagram_of(frame_of(3, 1.0f), 7));
  Frame got;
  EXPECT_EQ(source.next_frame(got, 50'000'000), SourceStatus::kTimeout);
  Sender loopback(source.bound_port());
  loopback.send(datagram_of(frame_of(3, 1.0f), 8));
  ASSERT_EQ(source.next_frame(got, kWaitNs), SourceStatus::kFrame);
  EXPECT_EQ(got.sequence, 8u);
}

TEST(UdpMarkerSource, TimesOutWhenNothingArrives) {
  test::ManualClock clock;
  UdpMarkerSource source({"127.0.0.1", 0}, layout_of(3), clock, record_log);
  Frame f;
  EXPECT_EQ(source.next_frame(f, 20'000'000), SourceStatus::kTimeout);
  EXPECT_EQ(source.next_frame(f, 0), SourceStatus::kTimeout);
}

TEST(UdpMarkerSource, CountsMalformedDatagramsByKindAndKeepsDelivering) {
  g_log.clear();
  test::ManualClock clock;
  UdpMarkerSource source({"127.0.0.1", 0}, layout_of(3), clock, record_log);
  Sender sender(source.bound_port());
  const auto good = [&](std::uint32_t s) { return datagram_of(frame_of(3, static_cast<float>(s)), s); };

  std::vector<std::vector<std::uint8_t>> bad;
  auto d = good(0);
  d.resize(10);
  bad.push_back(d);  // short
  d = good(0);
  d[0] = 'X';
  bad.push_back(d);  // wrong magic
  d = good(0);
  d[4] = 9;
  bad.push_back(d);  // wrong version
  d = good(0);
  d[30] ^= 0x01;
  bad.push_back(d);  // wrong CRC
  d = good(0);
  wire::put_u16(d.data() + 6, 65);
  reseal(d);
  bad.push_back(d);  // absurd count: over 64
  d = good(0);
  wire::put_u16(d.data() + 6, 40000);
  reseal(d);
  bad.push_back(d);                                      // absurd count: not the length
  bad.push_back(std::vector<std::uint8_t>(5000, 0x4B));  // longer than any KMRK datagram
  bad.push_back(datagram_of(frame_of(2, 1.0f), 1));      // valid, but 2 markers for a 3-marker layout

  std::uint32_t sequence = 1;
  std::vector<std::uint64_t> delivered;
  for (int round = 0; round < 2; ++round) {  // twice: the log line comes once per kind
    for (const auto& b : bad) {
      sender.send(b);
      sender.send(good(sequence++));
    }
  }
  // A good datagram carrying a NaN (occluded) and an infinite coordinate.
  auto with_bad_values = good(sequence++);
  wire::put_f32(with_bad_values.data() + 20 + 0, std::numeric_limits<float>::quiet_NaN());
  wire::put_f32(with_bad_values.data() + 20 + 12 + 4, std::numeric_limits<float>::infinity());
  wire::put_f32(with_bad_values.data() + 20 + 24 + 8, -std::numeric_limits<float>::infinity());
  reseal(with_bad_values);
  sender.send(with_bad_values);
  sender.send(good(sequence++));

  Frame f;
  Frame with_bad_values_frame;
  while (source.next_frame(f, 200'000'000) == SourceStatus::kFrame) {
    delivered.push_back(f.sequence);
    if (f.sequence == sequence - 2) with_bad_values_frame = f;
  }
  // Every good datagram comes out, in order; the one with nothing plausible in it
  // (implausible and occluded markers only) does not.
  std::vector<std::uint64_t> expected;
  for (std::uint32_t s = 1; s < sequence; ++s) {
    if (s != sequence - 2) expected.push_back(s);
  }
  EXPECT_EQ(delivered, expected) << "every good datagram comes out, in order";

  EXPECT_EQ(source.fault_count(MarkerInputFault::kShort), 2u);
  EXPECT_EQ(source.fault_count(MarkerInputFault::kBadMagic), 2u);
  EXPECT_EQ(source.fault_count(MarkerInputFault::kBadVersion), 2u);
  EXPECT_EQ(source.fault_count(MarkerInputFault::kBadCrc), 2u);
  EXPECT_EQ(source.fault_count(MarkerInputFault::kBadCount), 6u);
  EXPECT_EQ(source.fault_count(MarkerInputFault::kLayoutMismatch), 2u);
  EXPECT_EQ(source.fault_count(MarkerInputFault::kImplausibleMarker), 2u);
  EXPECT_EQ(source.fault_count(MarkerInputFault::kReceiveError), 0u);
  EXPECT_EQ(source.fault_count(MarkerInputFault::kImplausibleDatagram), 1u);
  EXPECT_EQ(source.counters().bad_input, 17u);  // the garbage one is bad input too
  EXPECT_EQ(source.counters().frames, expected.size());
  EXPECT_EQ(source.occluded_markers(), 0u);  // the one NaN was in the dropped datagram

  EXPECT_EQ(with_bad_values_frame.marker_count, 0);  // never delivered

  // One line per kind: short, magic, version, CRC, count, layout, implausible.
  ASSERT_EQ(g_log.size(), 7u);
  for (const auto& line : g_log) EXPECT_NE(line.find("from 127.0.0.1:"), std::string::npos) << line;
}

TEST(UdpMarkerSource, ADatagramWithSomeImplausibleMarkersIsDeliveredWithThoseInvalidAndCounted) {
  test::ManualClock clock;
  UdpMarkerSource source({"127.0.0.1", 0}, layout_of(3), clock, record_log);
  Sender sender(source.bound_port());
  auto partial = datagram_of(frame_of(3, 1.0f), 1);
  wire::put_f32(partial.data() + 20 + 12, std::numeric_limits<float>::infinity());  // marker 1's x
  reseal(partial);
  sender.send(partial);
  Frame f;
  ASSERT_EQ(source.next_frame(f, 200'000'000), SourceStatus::kFrame);
  EXPECT_TRUE(f.valid[0]);
  EXPECT_FALSE(f.valid[1]);
  EXPECT_TRUE(f.valid[2]);
  EXPECT_EQ(source.fault_count(MarkerInputFault::kImplausibleDatagram), 1u);
  EXPECT_EQ(source.counters().bad_input, 1u);  // shown in the status, not hidden
}

TEST(UdpMarkerSource, WidensTheSequenceAcrossItsWrap) {
  test::ManualClock clock;
  UdpMarkerSource source({"127.0.0.1", 0}, layout_of(1), clock, record_log);
  Sender sender(source.bound_port());
  Frame f;
  for (std::uint32_t s : {0xFFFFFFFEu, 0xFFFFFFFFu, 0u, 1u}) sender.send(datagram_of(frame_of(1, 0.0f), s));
  std::vector<std::uint64_t> got;
  while (source.next_frame(f, 200'000'000) == SourceStatus::kFrame) got.push_back(f.sequence);
  EXPECT_EQ(got, (std::vector<std::uint64_t>{0xFFFFFFFEull, 0xFFFFFFFFull, 0x100000000ull, 0x100000001ull}));
}

TEST(UdpMarkerSource, RefusesABusyPortAndAnOversizedLayout) {
  test::ManualClock clock;
  UdpMarkerSource first({"127.0.0.1", 0}, layout_of(3), clock, record_log);
  try {
    UdpMarkerSource second({"127.0.0.1", first.bound_port()}, layout_of(3), clock, record_log);
    ADD_FAILURE() << "bound twice";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot bind 127.0.0.1:" + std::to_string(first.bound_port())),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(UdpMarkerSource({"127.0.0.1", 0}, layout_of(kMaxMarkers + 1), clock, record_log), std::invalid_argument);
}

}  // namespace
}  // namespace kata::net

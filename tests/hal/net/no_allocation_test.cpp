// The UDP adapters run on the output and acquisition threads after start: sending,
// receiving, rejecting bad datagrams and logging a fault must not touch the heap.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "engine/protocol/marker_datagram.hpp"
#include "engine/protocol/pose_packet.hpp"
#include "hal/net/udp_marker_source.hpp"
#include "hal/net/udp_pose_sink.hpp"
#include "tests/hal/net/manual_clock.hpp"
#include "tests/support/allocation_self_check.hpp"
#include "tools/instrument/allocation_counter.hpp"

namespace kata::net {
namespace {

std::uint64_t g_lines = 0;
void count_line(const char*) noexcept { ++g_lines; }

TEST(UdpNoAllocation, TheCounterSeesADeliberateNewAndMalloc) { test::expect_deliberate_allocations_counted(); }

TEST(UdpNoAllocation, SendingAndReceivingNeverAllocate) {
  test::ManualClock clock;
  MarkerLayout layout;
  for (int i = 0; i < 30; ++i) layout.labels.push_back("M" + std::to_string(i));
  UdpMarkerSource source({"127.0.0.1", 0}, layout, clock, count_line);
  // The sink doubles as the KMRK sender here: the source's port is its destination.
  UdpPoseSink sink({"127.0.0.1", source.bound_port()}, count_line);
  Frame frame;
  frame.marker_count = 30;
  for (std::size_t i = 0; i < 30; ++i) frame.set_marker(i, Vec3f(1.0f * i, 2.0f, 3.0f));
  std::array<std::uint8_t, kMarkerDatagramMaxBytes> datagram{};
  std::array<std::uint8_t, kPosePacketBytes> wrong{};  // a pose packet is no KMRK: bad magic
  encode_pose_packet(PosePacket{}, wrong);
  Frame got;

  const AllocationCountScope counting;
  std::uint64_t frames = 0;
  for (std::uint32_t s = 0; s < 500; ++s) {
    const std::size_t size = encode_marker_datagram(frame, 0, s, s, datagram);
    if (!sink.send(std::span(datagram).first(size))) ADD_FAILURE();
    if (!sink.send(wrong)) ADD_FAILURE();
    if (source.next_frame(got, 2'000'000'000) == SourceStatus::kFrame) ++frames;
  }
  // The last bad datagram, then nothing.
  if (source.next_frame(got, 50'000'000) != SourceStatus::kTimeout) ADD_FAILURE();
  const std::uint64_t allocations = counting.allocations();
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(frames, 500u);
  EXPECT_EQ(source.fault_count(MarkerInputFault::kBadMagic), 500u);
  EXPECT_EQ(g_lines, 1u) << "the bad-magic line, once";
}

}  // namespace
}  // namespace kata::net

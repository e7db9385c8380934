// The reference display's drawing (tools/display, `kata display`): one pose packet drawn
// into a canvas of the window's size, the stick figure and the overlay band, as the
// display does for every packet it shows. The tables are the kiosk installation's (the
// embedded actor's two punches, 41 markers), so the figure is a whole body. Not in it:
// the window's texture upload and present (SDL) and `--headless`'s PNG writing.
// Arguments: width, height. Counter frames_per_s: the packets a second the drawing
// alone could keep up with (the display's budget at 30 and 60 Hz is 33 and 17 ms).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdio>

#include "engine/protocol/pose_packet.hpp"
#include "tests/engine/kiosk/kiosk_installation.hpp"
#include "tools/display/pose_frame.hpp"

namespace kata::bench {
namespace {

void BM_DisplayRender(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0)), height = static_cast<int>(state.range(1));
  static const test::KioskInstallation installation = test::build_kiosk_installation(1);
  display::PoseFrameRenderer renderer(installation.tables);
  picture::Canvas canvas(width, height);
  display::OverlayState overlay;
  overlay.packet_rate_hz = 30.0;
  overlay.latency_known = true;
  overlay.latency_ms = 0.3;
  std::snprintf(overlay.last_move, sizeof overlay.last_move, "right punch, score 0.91");
  const std::uint32_t frames = installation.tables.motions[0].actor_frames;
  PosePacket packet;
  packet.flags = kPoseValid;
  packet.motion = 0;
  packet.primitive = 0;
  std::uint32_t sequence = 0;
  for (auto _ : state) {
    packet.sequence = sequence;
    packet.actor_frame = sequence % frames;  // every frame of the motion in turn
    ++sequence;
    benchmark::DoNotOptimize(renderer.render(packet, &overlay, canvas));
    benchmark::ClobberMemory();
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_DisplayRender)
    ->ArgNames({"width", "height"})
    ->Args({640, 480})
    ->Args({1280, 720})
    ->Args({1920, 1080})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace kata::bench

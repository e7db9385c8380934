// An example of kata embedded in a program (docs/architecture.md, "Embedding kata"):
// only the installed package's public header, engine/kata.hpp.
//
//   kata_consumer write FILE   builds small tables in memory (one motion, one
//                              primitive whose objective follows one user marker
//                              linearly) and writes encode_tables' bytes;
//   kata_consumer run FILE     loads FILE with read_tables, steps a sweep of live frames
//                              through FrameStep::step, then drives the same frames
//                              through a ControlLoop over the program's own ports
//                              (source, sink, clock) and decodes the packets it sends.
// Prints one line per output and exits 0 only when every actor frame is the one the
// constructed tables imply; 1 on a wrong result, 2 on bad usage or a bad file.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <fstream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/kata.hpp"

namespace {

constexpr std::uint32_t kActorFrames = 21;  // one primitive spanning the whole motion
constexpr double kObjectiveStepMm = 10.0;   // objective of actor frame k: 10 k mm
constexpr std::size_t kUserMarkers = 3;     // U0 (the root), U1 (the variable), U2
constexpr double kSweepMm = 200.0;          // U1's travel along x over the primitive

// The root-relative pose of the user at phase s in [0, 1] of the primitive.
kata::Vec3f user_marker(std::size_t u, double s) {
  const double du = static_cast<double>(u);
  if (u == 0) return kata::Vec3f::Zero();
  const double x = u == 1 ? 40.0 + kSweepMm * s : 40.0 * du;
  return kata::Vec3f(static_cast<float>(x), static_cast<float>(100.0 * du), 0.0f);
}

kata::Tables build_tables() {
  kata::Tables t;
  t.rate_hz = 30.0;
  t.user_markers = {"U0", "U1", "U2"};
  t.user_root_markers = {0};
  t.user_reference_size_mm = 200.0f;
  t.user_size_pairs = {kata::SizePair{0, 2, 200.0f}};
  t.actor_markers = {"A0", "A1"};
  t.actor_groups = {"body"};
  t.actor_group_markers = {{0, 1}};

  kata::MotionTable motion;
  motion.name = "reach";
  motion.actor_frames = kActorFrames;
  kata::PrimitiveTable primitive;
  primitive.name = "extend";
  primitive.actor_start = 0;
  primitive.actor_end = kActorFrames;
  primitive.objective_group = 0;
  primitive.variables = {kata::VariableRef{1, 0}};  // U1, x
  // y = range * (x - 40) / sweep, exact: the regression of the one subset.
  const double range = kObjectiveStepMm * (kActorFrames - 1);
  kata::SubsetRegression regression;
  regression.coefficient[0] = range / kSweepMm;
  regression.intercept = -40.0 * range / kSweepMm;
  regression.r2 = 1.0f;
  primitive.subsets = {regression};
  for (std::uint32_t k = 0; k < kActorFrames; ++k) {
    const double s = static_cast<double>(k) / (kActorFrames - 1);
    primitive.objective.push_back(static_cast<float>(kObjectiveStepMm * k));
    primitive.by_objective.push_back(k);
    for (float a : {0.0f, 1.0f}) {
      motion.actor_positions.push_back(static_cast<float>(300.0 * s) + 50.0f * a);
      motion.actor_positions.push_back(0.0f);
      motion.actor_positions.push_back(1000.0f + 100.0f * a);
    }
    for (std::size_t u = 0; u < kUserMarkers; ++u) {
      const kata::Vec3f p = user_marker(u, s);
      primitive.reference.insert(primitive.reference.end(), {p.x(), p.y(), p.z()});
    }
    primitive.reference_actor_frames.push_back(k);  // reference frame k stands for actor frame k
  }
  primitive.reference_frames = kActorFrames;
  primitive.r2 = primitive.adjusted_r2 = 1.0f;
  primitive.predictive_r2 = std::nanf("");
  motion.primitives.push_back(std::move(primitive));
  t.motions.push_back(std::move(motion));
  return t;
}

// The user sweeping the primitive once, one frame per actor frame, standing at (1, 2, 0) m.
std::vector<kata::Frame> sweep() {
  std::vector<kata::Frame> frames(kActorFrames);
  for (std::uint32_t k = 0; k < kActorFrames; ++k) {
    const double s = static_cast<double>(k) / (kActorFrames - 1);
    kata::Frame& f = frames[k];
    f.marker_count = kUserMarkers;
    f.sequence = k;
    f.capture_time_ns = 1'000'000'000 + std::int64_t{k} * 33'333'333;
    for (std::size_t u = 0; u < kUserMarkers; ++u)
      f.set_marker(u, kata::Vec3f(1000.0f, 2000.0f, 0.0f) + user_marker(u, s));
  }
  return frames;
}

// ---- the program's own ports for the loop
class SweepSource final : public kata::MocapSource {
 public:
  explicit SweepSource(const std::vector<kata::Frame>& frames) : frames_(frames) {
    layout_.labels = {"U0", "U1", "U2"};
  }
  const kata::MarkerLayout& layout() const noexcept override { return layout_; }
  kata::SourceStatus next_frame(kata::Frame& out, std::int64_t) noexcept override {
    if (next_ >= frames_.size()) return kata::SourceStatus::kEnd;
    out = frames_[next_++];
    ++delivered_;
    return kata::SourceStatus::kFrame;
  }
  kata::SourceCounters counters() const noexcept override { return {delivered_, 0, 0}; }

 private:
  const std::vector<kata::Frame>& frames_;
  kata::MarkerLayout layout_;
  std::size_t next_ = 0;
  std::uint64_t delivered_ = 0;
};

class DecodingSink final : public kata::PoseSink {
 public:
  explicit DecodingSink(std::size_t capacity) { packets_.reserve(capacity); }
  bool send(std::span<const std::uint8_t> bytes) noexcept override {
    kata::MoveEventPacket event;
    if (kata::decode_move_event_packet(bytes, event) == kata::MoveEventDecodeError::kNone) {
      ++events_;  // a move event after its pose packet (docs/protocol.md)
      return true;
    }
    kata::PosePacket packet;
    if (kata::decode_pose_packet(bytes, packet) != kata::PoseDecodeError::kNone ||
        packets_.size() == packets_.capacity()) {
      ++failures_;
      return false;
    }
    packets_.push_back(packet);
    return true;
  }
  kata::SinkCounters counters() const noexcept override { return {packets_.size() + events_, failures_, 0}; }
  const std::vector<kata::PosePacket>& packets() const { return packets_; }
  std::uint64_t events() const { return events_; }

 private:
  std::vector<kata::PosePacket> packets_;
  std::uint64_t events_ = 0;
  std::uint64_t failures_ = 0;
};

// Time that moves only when the loop sleeps: the run is exact and instant.
class SteppedClock final : public kata::Clock {
 public:
  std::int64_t now_ns() noexcept override { return now_; }
  void sleep_until(std::int64_t deadline_ns) noexcept override {
    if (deadline_ns > now_) now_ = deadline_ns;
  }

 private:
  std::int64_t now_ = 1'000'000'000;
};

int check(bool ok, const char* what) {
  if (!ok) std::fprintf(stderr, "kata_consumer: FAILED: %s\n", what);
  return ok ? 0 : 1;
}

int run(const std::string& path) {
  const kata::Tables tables = kata::read_tables(path);
  std::printf("tables: %zu motion(s), %zu user markers, %.0f Hz\n", tables.motions.size(), tables.user_markers.size(),
              tables.rate_hz);
  const std::vector<kata::Frame> frames = sweep();
  int failures = 0;

  kata::FrameStep step(tables, kata::FrameStepParams{});
  step.set_coordinate_scale(1.0);  // the user is the tables' reference size
  // The actor waits at its first frame (the rest before the move, kPoseRest) until the
  // estimate has risen out of the primitive's start (docs/method.md, "Rests and the
  // course of a motion"), a few frames into the sweep; then every frame is its own,
  // the last one (the move done) flagged as the rest after it.
  const auto on_course = [](std::uint32_t k, std::uint8_t flags, std::uint32_t actor_frame) {
    if ((flags & kata::kPoseValid) == 0) return false;
    if ((flags & kata::kPoseRest) != 0 && actor_frame == 0) return k < kActorFrames / 4;
    return actor_frame == k;  // inside the move, and at its end (done: the rest after it)
  };
  std::size_t exact = 0;
  for (std::uint32_t k = 0; k < frames.size(); ++k) {
    const kata::PoseOutput out = step.step(frames[k]);
    std::printf("step %u: flags %u motion %u primitive %u actor_frame %u estimate %.1f\n", k, unsigned{out.flags},
                unsigned{out.motion}, unsigned{out.primitive}, out.actor_frame, static_cast<double>(out.estimate));
    if (out.motion == 0 && out.primitive == 0 && on_course(k, out.flags, out.actor_frame)) ++exact;
  }
  std::printf("step: %zu of %zu frames on their actor frame (or at the rest before the move)\n", exact, frames.size());
  failures += check(exact == frames.size(), "every stepped frame on the actor frame of its phase");

  // The same sweep through the loop, one period per frame (the source paced by the
  // loop), on this thread with the stepped clock.
  SweepSource source(frames);
  DecodingSink sink(frames.size() + 4);
  SteppedClock clock;
  kata::FrameStep loop_step(tables, kata::FrameStepParams{});
  loop_step.set_coordinate_scale(1.0);
  kata::ControlLoopOptions options;
  options.source_paced_by_loop = true;
  options.max_frames = frames.size();
  kata::StepProcessor processor(loop_step);
  kata::ControlLoop loop(source, processor, sink, clock, nullptr, options);
  for (std::size_t period = 0; period < frames.size() + 4; ++period) {
    loop.wait_period();
    if (!loop.serve_period()) break;
    loop.drain_output();
  }
  std::size_t in_order = 0;
  for (std::size_t i = 0; i < sink.packets().size(); ++i) {
    const kata::PosePacket& p = sink.packets()[i];
    std::printf("packet %u: flags %u actor_frame %u\n", p.sequence, unsigned{p.flags}, p.actor_frame);
    if (p.sequence == i && on_course(static_cast<std::uint32_t>(i), p.flags, p.actor_frame)) ++in_order;
  }
  const kata::LoopStats stats = loop.stats();
  std::printf("loop: %llu frames stepped, %llu packets out, %zu on their actor frame, %llu move events\n",
              static_cast<unsigned long long>(stats.frames_stepped), static_cast<unsigned long long>(stats.packets_out),
              in_order, static_cast<unsigned long long>(sink.events()));
  failures += check(stats.frames_stepped == frames.size() && in_order == frames.size(),
                    "the loop sends one packet per frame, each on the actor frame of its phase");
  return failures == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 || (std::string_view(argv[1]) != "write" && std::string_view(argv[1]) != "run")) {
    std::fprintf(stderr, "usage: kata_consumer write|run TABLES_FILE\n");
    return 2;
  }
  try {
    if (std::string_view(argv[1]) == "write") {
      // The run time writes no file: a program stores the encoded bytes its own way.
      const std::string bytes = kata::encode_tables(build_tables());
      std::ofstream file(argv[2], std::ios::binary);
      file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
      if (!file.flush()) {
        std::fprintf(stderr, "kata_consumer: cannot write %s\n", argv[2]);
        return 2;
      }
      std::printf("wrote %s\n", argv[2]);
      return 0;
    }
    return run(argv[2]);
  } catch (const kata::InputError& error) {
    std::fprintf(stderr, "kata_consumer: %s\n", error.what());
  } catch (const std::exception& error) {
    std::fprintf(stderr, "kata_consumer: error: %s\n", error.what());
  }
  return 2;
}

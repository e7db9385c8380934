#pragma once
// A source whose server is not there yet (a NatNet server not streaming when the kiosk
// starts): "waiting is a state, not an error". It presents the layout the tables want,
// delivers nothing and says what it waits for (waiting_for: the status line), while a
// thread of its own, on the normal scheduler, tries to open the real source every
// retry interval; the moment one opens, its frames flow. The opening (a handshake that
// blocks, a label mapping that allocates) never runs on the acquisition thread, which
// only loads a pointer: so the frame path stays free of allocation and of waits other
// than its own timeout.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "engine/ports/clock.hpp"
#include "engine/ports/mocap_source.hpp"
#include "platform/linux/realtime.hpp"

namespace kata::cli {

class DeferredSource final : public MocapSource {
 public:
  // Opens the real source or throws (std::exception) while it cannot: the server is
  // absent, or what it streams does not suit the tables (said once per distinct reason).
  using Opener = std::function<std::unique_ptr<MocapSource>()>;

  // `layout`: what the opened source will deliver (its layout is checked against it);
  // `waiting_text`: what it waits for ("the NatNet server 10.0.0.5:1510"). Starts the
  // opener thread; the clock must outlive this.
  DeferredSource(MarkerLayout layout, std::string waiting_text, Opener open, Clock& clock,
                 std::int64_t retry_every_ns = 1'000'000'000);
  ~DeferredSource() override;  // stops and joins the opener
  DeferredSource(const DeferredSource&) = delete;
  DeferredSource& operator=(const DeferredSource&) = delete;

  const MarkerLayout& layout() const noexcept override { return layout_; }
  // Until the source is open: sleeps the timeout on the clock and returns kTimeout.
  SourceStatus next_frame(Frame& out, std::int64_t timeout_ns) noexcept override;
  SourceCounters counters() const noexcept override;
  double rate_hz() const noexcept override;
  const char* waiting_for() const noexcept override;

  bool opened() const noexcept { return ready_.load(std::memory_order_acquire) != nullptr; }

 private:
  void keep_trying() noexcept;

  MarkerLayout layout_;
  std::string waiting_text_;
  Opener open_;
  Clock& clock_;
  std::int64_t retry_every_ns_;
  std::unique_ptr<MocapSource> opened_;  // written once by the opener thread, before ready_
  std::atomic<MocapSource*> ready_{nullptr};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;      // under mutex_
  RealtimeThread opener_;  // kata-srcopen, from the one table (its stack is locked with the rest)
};

}  // namespace kata::cli

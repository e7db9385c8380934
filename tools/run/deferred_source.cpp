#include "tools/run/deferred_source.hpp"

#include <chrono>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <utility>

namespace kata::cli {

DeferredSource::DeferredSource(MarkerLayout layout, std::string waiting_text, Opener open, Clock& clock,
                               std::int64_t retry_every_ns)
    : layout_(std::move(layout)),
      waiting_text_(std::move(waiting_text)),
      open_(std::move(open)),
      clock_(clock),
      retry_every_ns_(retry_every_ns) {
  if (retry_every_ns_ <= 0) throw std::invalid_argument("deferred source: the retry interval must be positive");
  opener_ = RealtimeThread::start(thread_spec(ThreadRole::kSourceOpener), [this] { keep_trying(); });
}

DeferredSource::~DeferredSource() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  opener_.join();
}

void DeferredSource::keep_trying() noexcept {
  std::string last_reason;
  for (;;) {
    try {
      std::unique_ptr<MocapSource> source = open_();
      if (source->layout().labels != layout_.labels) {
        throw std::runtime_error("it delivers other markers than the tables want");
      }
      opened_ = std::move(source);
      ready_.store(opened_.get(), std::memory_order_release);
      std::fprintf(stderr, "kata: %s answered: its frames are taken from now on\n", waiting_text_.c_str());
      return;
    } catch (const std::exception& e) {
      // Said once per reason: a server that stays away is not news every second.
      if (e.what() != last_reason) {
        last_reason = e.what();
        std::fprintf(stderr, "kata: still waiting for %s: %s\n", waiting_text_.c_str(), e.what());
      }
    }
    std::unique_lock lock(mutex_);
    if (wake_.wait_for(lock, std::chrono::nanoseconds(retry_every_ns_), [this] { return stop_; })) return;
  }
}

SourceStatus DeferredSource::next_frame(Frame& out, std::int64_t timeout_ns) noexcept {
  if (MocapSource* source = ready_.load(std::memory_order_acquire)) return source->next_frame(out, timeout_ns);
  clock_.sleep_until(clock_.now_ns() + timeout_ns);
  return SourceStatus::kTimeout;
}

SourceCounters DeferredSource::counters() const noexcept {
  const MocapSource* source = ready_.load(std::memory_order_acquire);
  return source != nullptr ? source->counters() : SourceCounters{};
}

double DeferredSource::rate_hz() const noexcept {
  const MocapSource* source = ready_.load(std::memory_order_acquire);
  return source != nullptr ? source->rate_hz() : 0.0;
}

const char* DeferredSource::waiting_for() const noexcept {
  const MocapSource* source = ready_.load(std::memory_order_acquire);
  return source != nullptr ? source->waiting_for() : waiting_text_.c_str();
}

}  // namespace kata::cli

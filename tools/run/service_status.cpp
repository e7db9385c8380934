#include "tools/run/service_status.hpp"

#include <atomic>
#include <cstdio>
#include <stdexcept>

#include "hal/net/endpoint.hpp"
#include "hal/net/udp_status_sender.hpp"
#include "tools/run/link_kinds.hpp"

namespace kata::cli {
namespace {

std::atomic<StatusReporter*> active_reporter{nullptr};

// A hook's text; the hook is the integrator's: whatever it throws must not end housekeeping.
const char* text_of(const ModeSource& source) noexcept {
  const char* text = nullptr;
  try {
    text = source();
  } catch (...) {
    text = "?";
  }
  return text == nullptr ? "?" : text;
}

}  // namespace

StatusDestination parse_status_destination(const std::string& spec) {
  StatusDestination d;
  if (spec == "stderr") return d;
  if (spec == "journal") {
    d.kind = StatusDestination::Kind::kJournal;
    return d;
  }
  if (spec.rfind("udp:", 0) == 0) {
    const net::HostPort hp = net::parse_host_port(spec.substr(4));
    d.kind = StatusDestination::Kind::kUdp;
    d.host = hp.host;
    d.port = hp.port;
    return d;
  }
  throw std::invalid_argument("--status '" + spec + "': expected " + kind_forms(kStatusKinds));
}

StatusReporter::StatusReporter(const StatusDestination& destination, const std::string& bind_address, ControlLoop& loop,
                               ServiceNotifier& notifier, const MocapSource* source)
    : destination_(destination), loop_(loop), notifier_(notifier), source_(source) {
  if (destination.kind == StatusDestination::Kind::kUdp) {
    udp_ = std::make_unique<net::UdpStatusSender>(net::HostPort{destination.host, destination.port}, bind_address);
  }
}

StatusReporter::~StatusReporter() {
  StatusReporter* self = this;
  active_reporter.compare_exchange_strong(self, nullptr);
}

const char* StatusReporter::local_address() const noexcept { return udp_ ? udp_->local_address() : ""; }

std::size_t StatusReporter::compose(const char* stats_line, char* out, std::size_t size) noexcept {
  const LoopStats s = loop_.stats();
  const bool receiving = s.frames_in != last_frames_in_;
  const bool failing = s.sink_failures != last_sink_failures_;
  last_frames_in_ = s.frames_in;
  last_sink_failures_ = s.sink_failures;
  const char* mode = mode_ ? text_of(mode_) : "run";
  const char* extra = extra_ ? text_of(extra_) : nullptr;
  const char* sink = sink_ ? text_of(sink_) : failing ? "failing" : "ok";
  const char* waiting = source_ != nullptr ? source_->waiting_for() : nullptr;
  const char* source = receiving ? "receiving" : "silent";
  if (waiting != nullptr) {
    std::snprintf(source_text_, sizeof source_text_, "waiting for %s", waiting);
    source = source_text_;
  }
  const int n = std::snprintf(out, size, "status: mode %s | source %s | sink %s | %s%s%s", mode, source, sink,
                              extra ? extra : "", extra ? " | " : "", stats_line);
  if (n < 0 || size == 0) return 0;
  return static_cast<std::size_t>(n) < size ? static_cast<std::size_t>(n) : size - 1;
}

void StatusReporter::report(const char* stats_line) noexcept {
  char line[768];
  compose(stats_line, line, sizeof line);
  switch (destination_.kind) {
    case StatusDestination::Kind::kStderr: std::fprintf(stderr, "kata run: %s\n", line); break;
    case StatusDestination::Kind::kJournal: journal_info(line); break;
    case StatusDestination::Kind::kUdp: udp_->send(line); break;
  }
  notifier_.status(line);
}

void StatusReporter::activate(StatusReporter* reporter) noexcept { active_reporter.store(reporter); }

void StatusReporter::emit_to_active(const char* stats_line) noexcept {
  if (StatusReporter* r = active_reporter.load()) r->report(stats_line);
}

}  // namespace kata::cli

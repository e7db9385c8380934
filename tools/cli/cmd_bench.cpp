// kata bench: the engine measuring itself the way cyclictest measures a kernel. The
// real loop (tools/run/engine_runtime: the threads and real-time settings of kata run)
// plays a recording, looped, through the real UDP sink (or with --link serial the real
// serial sink on a pseudo-terminal) to a receiver on this machine that this command
// starts; on the control thread, windows of the engine alternate with
// windows of a bare periodic loop (tools/bench/bare_periodic_loop: the same timer,
// clock, rate and priority, doing nothing but sleep), A B A B, so the machine's drift
// hits both alike. Reports the loop's stage histograms, both wake-up lateness
// distributions and their ratio, misses, drops, throughput and allocations after start.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "platform/linux/stop_signals.hpp"
#include "tools/bench/bare_periodic_loop.hpp"
#include "tools/bench/loopback_receiver.hpp"
#include "tools/bench/run_record.hpp"
#include "tools/bench/window_bootstrap.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/option_checks.hpp"
#include "tools/eval/svg.hpp"
#include "tools/instrument/allocation_counter.hpp"
#include "tools/run/engine_runtime.hpp"

namespace kata::cli {
namespace {

struct BenchOptions {
  EngineSpec engine;
  std::string link = "udp";              // --link: the sink measured, whose far end the bench's receiver is
  std::vector<std::string> extra_sinks;  // --sink: beside the measured sink
  std::string rate = "30";
  double duration_s = 20.0;
  double window_s = 2.0;
  bool window_given = false;  // --window on the command line (else clipped to --duration)
  bool json = false;
  bool markdown = false;
  std::string plot;
  bool a_a = false;  // the bare loop in the engine's windows too: the ratios' noise floor
};

// Each loop keeps at most this many wake-ups in order for the ratios' interval (8 bytes
// each: 32 MB a loop); a longer run quotes the ratios without one.
constexpr std::size_t kMaxKeptWakeUps = 4'000'000;
// The interval: 95 %, from this many bootstrap draws at most, fewer for long runs (each
// draw sorts every kept wake-up of both loops once).
constexpr double kRatioConfidence = 0.95;
constexpr std::size_t kMaxResamples = 2000, kMinResamples = 200;

// "max" -> unpaced; otherwise a rate in Hz in the loop's range.
void apply_rate(const std::string& text, EngineSpec& engine) {
  if (text == "max") {
    engine.unpaced = true;
    engine.rate_hz = 30.0;  // checked by the loop, unused when unpaced
    return;
  }
  // kata run's check, so that both commands take the same rates.
  std::string value = text;
  if (const std::string problem = loop_rate()(value); !problem.empty()) {
    throw usage_error("--rate: " + problem + " (as kata run), nor 'max'");
  }
  engine.rate_hz = std::strtod(text.c_str(), nullptr);
}

struct WindowTimes {
  std::int64_t engine_ns = 0;
  std::int64_t bare_ns = 0;
  std::uint64_t engine_windows = 0;
  std::uint64_t bare_windows = 0;
};

nlohmann::ordered_json summary_json(const LatencyHistogram& h) {
  const LatencyHistogram::Summary s = h.summary();
  return {{"count", s.count},
          {"min", static_cast<double>(s.min_ns) / 1000.0},
          {"mean", std::round(s.mean_ns / 100.0) / 10.0},
          {"p50", s.p50_us},
          {"p99", s.p99_us},
          {"p999", s.p999_us},
          {"max", static_cast<double>(s.max_ns) / 1000.0},
          {"overflow", s.overflow}};
}

// Percentiles are whole-microsecond bins [u, u + 1): the ratio of their midpoints, so
// that a platform waking within a microsecond (bin 0) still gives a finite ratio.
double jitter_ratio(std::int64_t engine_us, std::int64_t bare_us) {
  return std::round(lateness_ratio(engine_us, bare_us) * 1000.0) / 1000.0;
}

// The bootstrap interval of one jitter ratio (tools/bench/window_bootstrap.hpp) as
// [low, high], or null when the run kept too few windows or wake-ups for one.
nlohmann::ordered_json ratio_interval_json(const WindowedSamples& engine, const WindowedSamples& bare, double p) {
  const std::size_t samples = engine.samples_ns.size() + bare.samples_ns.size();
  const std::size_t resamples =
      std::clamp<std::size_t>(samples > 0 ? 200'000'000 / samples : kMaxResamples, kMinResamples, kMaxResamples);
  const std::optional<RatioInterval> interval = bootstrap_ratio_interval(engine, bare, p, kRatioConfidence, resamples);
  if (!interval) return nullptr;
  return {std::round(interval->low * 1000.0) / 1000.0, std::round(interval->high * 1000.0) / 1000.0};
}

std::string interval_text(const nlohmann::ordered_json& interval) {
  if (interval.is_null()) return "no interval";
  char text[64];
  std::snprintf(text, sizeof text, "95%% interval %.3f-%.3f", interval[0].get<double>(), interval[1].get<double>());
  return text;
}

void write_lateness_plot(const LatencyHistogram& engine, const std::string& engine_name, const LatencyHistogram& bare,
                         const std::string& title, const std::string& path) {
  // The x axis covers the bulk of both distributions (twice the larger p99.9, at least
  // 50 us) so a single stall of tens of milliseconds does not squash it; what lies
  // beyond is counted in the legend.
  std::size_t last = 1;
  for (const LatencyHistogram* h : {&engine, &bare}) {
    for (std::size_t b = 0; b < h->bin_count(); ++b) {
      if (h->bin(b) != 0) last = std::max(last, b + 1);
    }
  }
  const auto bulk = static_cast<std::size_t>(
      std::max<std::int64_t>(50, 2 * std::max(engine.percentile_us(0.999), bare.percentile_us(0.999)) + 2));
  last = std::min(last, bulk);
  double top = 1.0;
  for (const LatencyHistogram* h : {&engine, &bare}) {
    for (std::size_t b = 0; b < last; ++b) top = std::max(top, static_cast<double>(h->bin(b)));
  }
  const double x_max = static_cast<double>(last) * 1.05 + 1.0;
  SvgFigure fig(1000, 520, title);
  fig.panel(50, 400, {0, x_max}, {0.5, top * 2.0}, "wake-up lateness (us, 1-us bins)", "periods (log scale)", true);
  std::vector<std::pair<std::string, std::string>> legend;
  std::size_t colour = 0;
  for (const auto& [name, h] : {std::pair<std::string, const LatencyHistogram*>{engine_name, &engine},
                                std::pair<std::string, const LatencyHistogram*>{"bare loop", &bare}}) {
    // A step outline of the bins, as cyclictest histograms are drawn; a point only
    // where the count changes.
    std::vector<double> x, y;
    double previous = -1.0;
    for (std::size_t b = 0; b < last; ++b) {
      const double c = static_cast<double>(h->bin(b));
      if (c == previous) continue;
      if (previous >= 0.0) {
        x.push_back(static_cast<double>(b));
        y.push_back(previous);
      }
      x.push_back(static_cast<double>(b));
      y.push_back(c);
      previous = c;
    }
    x.push_back(static_cast<double>(last));
    y.push_back(previous);
    fig.line(x, y, SvgFigure::colour(colour), 1.2, 0.85);
    std::uint64_t beyond = h->overflow();
    for (std::size_t b = last; b < h->bin_count(); ++b) beyond += h->bin(b);
    char label[200];
    std::snprintf(label, sizeof label, "%s: %llu periods, p50 %lld, p99 %lld, max %.0f us; %llu beyond", name.c_str(),
                  static_cast<unsigned long long>(h->count()), static_cast<long long>(h->percentile_us(0.50)),
                  static_cast<long long>(h->percentile_us(0.99)), static_cast<double>(h->max_ns()) / 1000.0,
                  static_cast<unsigned long long>(beyond));
    legend.emplace_back(label, SvgFigure::colour(colour));
    ++colour;
  }
  fig.legend(legend);
  fig.write(path);
}

void print_summary_row(const char* name, const LatencyHistogram& h) {
  const LatencyHistogram::Summary s = h.summary();
  std::printf("  %-22s %9llu %8.1f %8.1f %6lld %6lld %6lld %9.1f\n", name, static_cast<unsigned long long>(s.count),
              static_cast<double>(s.min_ns) / 1000.0, s.mean_ns / 1000.0, static_cast<long long>(s.p50_us),
              static_cast<long long>(s.p99_us), static_cast<long long>(s.p999_us),
              static_cast<double>(s.max_ns) / 1000.0);
}

// One run as a Markdown block for docs/benchmarks.md: the run record, then one table of
// every distribution (us; p50/p99/p99.9 are 1 us bins), then the counts, all from the
// report's JSON so that the two can never say different things.
void print_markdown(const nlohmann::ordered_json& j, const RunRecord& run, bool unpaced, bool a_a) {
  std::printf("%s", run.markdown_rows().c_str());
  if (unpaced) {
    std::printf("| rate | --rate max: %.3g s back to back, %s frames, %.1f frames/s sustained |\n",
                j["engine_s"].get<double>(), j["frames"].dump().c_str(), j["frames_per_s"].get<double>());
  } else {
    const std::string sender = j["packets_sent_by"].get<std::string>();
    std::printf("| rate | %.6g Hz, %.6g s, %s in %.6g s windows; packets sent by the %s |\n",
                j["rate_hz"].get<double>(), j["duration_s"].get<double>(),
                a_a ? "two bare loops (A/A)" : "engine and bare loop alternating", j["window_s"].get<double>(),
                sender == "control" ? "control thread" : sender.c_str());
  }
  if (j["link"] == "serial") {
    std::printf("| link | the serial sink on a pseudo-terminal, read back by the bench's receiver |\n");
  } else {
    std::printf("| link | the UDP sink on loopback, read back by the bench's receiver |\n");
  }
  std::printf("| settings | %s |\n\n", j["realtime"].get<std::string>().c_str());
  std::printf("| us | count | min | mean | p50 | p99 | p99.9 | max |\n|---|---|---|---|---|---|---|---|\n");
  const auto row = [](const char* name, const nlohmann::ordered_json& d) {
    // An A/A run steps no frame: its stages have no sample, and no row.
    if (d.is_null() || d["count"].get<std::uint64_t>() == 0) return;
    std::printf("| %s | %s | %.1f | %.1f | %s | %s | %s | %.1f |\n", name, d["count"].dump().c_str(),
                d["min"].get<double>(), d["mean"].get<double>(), d["p50"].dump().c_str(), d["p99"].dump().c_str(),
                d["p999"].dump().c_str(), d["max"].get<double>());
  };
  const nlohmann::ordered_json& stages = j["stages_us"];
  row("arrival -> dequeue", stages["arrival_to_dequeue"]);
  row("dequeue -> step end", stages["dequeue_to_step_end"]);
  row("step end -> written", stages["step_end_to_written"]);
  row("**end to end**", j["end_to_end_us"]);
  if (!unpaced) {
    const nlohmann::ordered_json& wake = j["wake_late_us"];
    row(a_a ? "wake-up late, bare (A)" : "wake-up late, engine", a_a ? wake["bare_in_engine_windows"] : wake["engine"]);
    row(a_a ? "wake-up late, bare (B)" : "wake-up late, bare", wake["bare"]);
  }
  for (const auto& sink : j["sinks"]) {
    const std::string name = "sink " + sink["spec"].get<std::string>() + ": step end -> written";
    row(name.c_str(), sink["step_end_to_written_us"]);
  }
  std::printf("\n");
  if (!unpaced) {
    std::printf("Jitter ratio %s: p50 **%.3f** (%s), p99 **%.3f** (%s). ", a_a ? "A/B (A/A run)" : "engine/bare",
                j["jitter_ratio_p50"].get<double>(), interval_text(j["jitter_ratio_p50_ci95"]).c_str(),
                j["jitter_ratio_p99"].get<double>(), interval_text(j["jitter_ratio_p99_ci95"]).c_str());
    std::printf("Deadline misses %s (bare %s). ", j["deadline_misses"].dump().c_str(),
                j["deadline_misses_bare"].dump().c_str());
  }
  const nlohmann::ordered_json& packets = j["packets"];
  std::printf("Drops %s; packets %s sent, %s received, %s bad, %s gaps; allocations after start %s (%s).\n",
              j["drops"]["total"].dump().c_str(), packets["sent"].dump().c_str(), packets["received"].dump().c_str(),
              packets["bad"].dump().c_str(), packets["gaps"].dump().c_str(),
              j["allocations_after_start"].is_null() ? "not counted" : j["allocations_after_start"].dump().c_str(),
              j["allocations_counted"].get<std::string>().c_str());
  for (const auto& sink : j["sinks"]) {
    std::printf("Sink %s: %s packets, %s failures, %s queue drops.\n", sink["spec"].get<std::string>().c_str(),
                sink["packets"].dump().c_str(), sink["failures"].dump().c_str(), sink["queue_drops"].dump().c_str());
  }
}

void bench(BenchOptions o) {
  RunRecord run = RunRecord::start(command_line());
  apply_rate(o.rate, o.engine);
  if (o.engine.source.rfind("replay:", 0) != 0) {
    throw usage_error("--source '" + o.engine.source + "': kata bench plays a recording, --source replay:FILE");
  }
  if (o.window_s > o.duration_s) {
    if (o.window_given && !o.engine.unpaced) {
      char message[160];
      std::snprintf(message, sizeof message, "--window-s %g is longer than --duration-s %g: no room for a bare window",
                    o.window_s, o.duration_s);
      throw usage_error(message);
    }
    o.window_s = o.duration_s / 2.0;  // the default window in a short run: one of each
  }
  // A window shorter than a period measures nothing: its report would be figures of no
  // period at all.
  if (!o.engine.unpaced && o.window_s * o.engine.rate_hz < 1.0) {
    char message[200];
    std::snprintf(message, sizeof message,
                  "a window of %g s at %g Hz holds no whole period: nothing to measure (a longer --duration-s / "
                  "--window-s, or a higher --rate)",
                  o.window_s, o.engine.rate_hz);
    throw usage_error(message);
  }
  if (!o.plot.empty()) check_output_folder("--plot", o.plot);
  const bool unpaced = o.engine.unpaced;
  if (unpaced && o.a_a) throw usage_error("--a-a compares two sleeping loops: it needs a --rate in Hz, not max");
  // Every window's wake-ups are kept in order, for the ratios' interval: at most one
  // wake-up per period, plus one per window (each window restarts the grid).
  const auto windows = static_cast<std::size_t>(std::ceil(o.duration_s / o.window_s)) + 1;
  const double periods = std::ceil(o.duration_s * o.engine.rate_hz) + static_cast<double>(windows) + 16.0;
  const std::size_t kept =
      unpaced || periods > static_cast<double>(kMaxKeptWakeUps) ? 0 : static_cast<std::size_t>(periods);
  o.engine.wake_samples_kept = o.a_a ? 0 : kept;

  // What the control thread uses is declared before the engine, whose destructor
  // joins the threads (should anything below throw), so it outlives them.
  std::unique_ptr<BarePeriodicLoop> bare_loop;
  std::unique_ptr<BarePeriodicLoop> bare_in_engine_windows;  // --a-a
  std::vector<SampleWindow> engine_spans, bare_spans;        // the windows over each loop's kept wake-ups
  engine_spans.reserve(windows + 1);
  bare_spans.reserve(windows + 1);
  std::atomic<bool> go{false};
  WindowTimes times;  // the control thread's; read after join
  LoopbackReceiver receiver(o.link == "serial" ? ReceiverLink::kSerialPty : ReceiverLink::kUdp);
  o.engine.sinks = {receiver.sink_spec()};
  o.engine.sinks.insert(o.engine.sinks.end(), o.extra_sinks.begin(), o.extra_sinks.end());
  // Every frame of the file stepped once, in order, one per period; looped so that any
  // duration is covered.
  o.engine.replay_pace = "loop";
  o.engine.replay_loop = true;
  // Unpaced, control waits for room in the packet queue (ControlLoopOptions::unpaced):
  // the queue's default size then bounds how far output lags, not what is dropped.
  EngineRuntime engine(o.engine);
  ControlLoop& loop = engine.loop();
  MonotonicClock& clock = engine.clock();
  bare_loop = std::make_unique<BarePeriodicLoop>(clock, o.engine.rate_hz, 100'000, kept);
  BarePeriodicLoop& bare = *bare_loop;
  if (o.a_a) bare_in_engine_windows = std::make_unique<BarePeriodicLoop>(clock, o.engine.rate_hz, 100'000, kept);
  // What the engine's windows measure: control's wake-ups, or with --a-a the second bare loop's.
  const LatencyHistogram& wake = o.a_a ? bare_in_engine_windows->lateness() : loop.latency(LoopLatency::kWakeLateness);

  const auto duration_ns = static_cast<std::int64_t>(std::llround(o.duration_s * 1e9));
  const auto window_ns = static_cast<std::int64_t>(std::llround(o.window_s * 1e9));
  auto control_body = [&] {
    // Waits until allocation counting is on, so that the windows count from the start.
    while (!go.load(std::memory_order_acquire)) clock.sleep_until(clock.now_ns() + 1'000'000);
    const std::int64_t t0 = clock.now_ns();
    const std::int64_t end = t0 + duration_ns;
    for (std::int64_t k = 0;; ++k) {
      // Unpaced there is no sleeping loop to compare with: the engine runs throughout.
      const std::int64_t window_end = unpaced ? end : std::min(t0 + (k + 1) * window_ns, end);
      const std::int64_t w0 = clock.now_ns();
      const bool engine_window = unpaced || k % 2 == 0;
      if (engine_window && o.a_a && stop_requested()) break;  // below: control finishes, output drains, the run ends
      // The window's wake-ups are the kept samples its loop adds meanwhile.
      const LatencyHistogram& lateness = engine_window ? wake : bare.lateness();
      std::vector<SampleWindow>& spans = engine_window ? engine_spans : bare_spans;
      const std::size_t first = lateness.kept_samples().size();
      bool going = true;
      if (!engine_window) {
        bare.run_until(window_end);
      } else if (o.a_a) {
        bare_in_engine_windows->run_until(window_end);
      } else {
        going = loop.run_control_until(window_end);
      }
      (engine_window ? times.engine_ns : times.bare_ns) += clock.now_ns() - w0;
      ++(engine_window ? times.engine_windows : times.bare_windows);
      if (spans.size() < spans.capacity()) spans.push_back({first, lateness.kept_samples().size()});
      if (!going) return;  // stopped (a signal)
      if (window_end >= end) break;
    }
    loop.request_stop();
    loop.serve_period();  // control ends (stop requested): output drains, the run is over
  };

  install_stop_signal_handlers();
  receiver.start();
  // With a sink whose server allocates by design (ws:), the frame path's threads count
  // their own allocations from their start; otherwise the whole process from here.
  const bool count_loop_threads = engine.also_allocating() != nullptr;
  reset_allocation_count();
  if (count_loop_threads) engine.count_loop_thread_allocations();
  const RealtimeReport report = engine.start(0.0, nullptr, control_body);
  std::fprintf(stderr, "kata bench: %s\n", report.summary().c_str());
  if (unpaced) {
    std::fprintf(stderr, "kata bench: %.6g s back to back (--rate max: no sleeping, no bare loop)\n", o.duration_s);
  } else {
    std::fprintf(stderr, "kata bench: %.6g s at %.6g Hz, %s alternating in %.6g s windows\n", o.duration_s,
                 o.engine.rate_hz, o.a_a ? "two bare loops (--a-a: no engine)" : "engine and bare loop", o.window_s);
  }
  // From here on the process allocates nothing (engine, receiver and this thread).
  if (!count_loop_threads) {
    reset_allocation_count();
    set_allocation_counting(true);
  }
  go.store(true, std::memory_order_release);
  while (!loop.finished()) {
    if (stop_requested()) loop.request_stop();
    clock.sleep_until(clock.now_ns() + 20'000'000);
  }
  set_allocation_counting(false);
  const std::uint64_t allocations = allocation_count();
  engine.join();
  receiver.stop();
  run.finish();

  const LoopStats stats = loop.stats();
  const ReceiverCounts received = receiver.counts();
  const LatencyHistogram& bare_wake = bare.lateness();
  const double engine_s = static_cast<double>(times.engine_ns) / 1e9;
  const double frames_per_s = engine_s > 0 ? static_cast<double>(stats.frames_stepped) / engine_s : 0.0;
  const std::uint64_t drops = stats.frame_queue_drops + stats.packet_queue_drops + stats.sink_failures;
  const bool counted = malloc_counted();

  nlohmann::ordered_json j;
  j["run"] = run.to_json();
  j["rate_hz"] = unpaced ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(o.engine.rate_hz);
  j["rate"] = unpaced ? "max" : "periodic";
  j["duration_s"] = o.duration_s;
  j["a_a"] = o.a_a;
  j["window_s"] = unpaced ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(o.window_s);
  j["engine_s"] = engine_s;
  j["bare_s"] = static_cast<double>(times.bare_ns) / 1e9;
  j["frames"] = stats.frames_stepped;
  j["periods"] = stats.periods;
  j["frames_per_s"] = std::round(frames_per_s * 10.0) / 10.0;
  j["link"] = o.link;
  j["packets_sent_by"] = loop.sends_on_control() ? "control" : "output thread";
  j["stages_us"] = {{"arrival_to_dequeue", summary_json(loop.latency(LoopLatency::kArrivalToDequeue))},
                    {"dequeue_to_step_end", summary_json(loop.latency(LoopLatency::kDequeueToStepEnd))},
                    {"step_end_to_written", summary_json(loop.latency(LoopLatency::kStepEndToWritten))}};
  j["end_to_end_us"] = summary_json(loop.latency(LoopLatency::kArrivalToWritten));
  if (unpaced) {
    j["wake_late_us"] = {{"engine", nullptr}, {"bare", nullptr}};
    j["jitter_ratio_p50"] = nullptr;
    j["jitter_ratio_p99"] = nullptr;
    j["jitter_ratio_p50_ci95"] = nullptr;
    j["jitter_ratio_p99_ci95"] = nullptr;
  } else {
    if (o.a_a) {
      j["wake_late_us"] = {
          {"engine", nullptr}, {"bare", summary_json(bare_wake)}, {"bare_in_engine_windows", summary_json(wake)}};
    } else {
      j["wake_late_us"] = {{"engine", summary_json(wake)}, {"bare", summary_json(bare_wake)}};
    }
    j["jitter_ratio_p50"] = jitter_ratio(wake.percentile_us(0.50), bare_wake.percentile_us(0.50));
    j["jitter_ratio_p99"] = jitter_ratio(wake.percentile_us(0.99), bare_wake.percentile_us(0.99));
    const WindowedSamples engine_samples{wake.kept_samples(), engine_spans},
        bare_samples{bare_wake.kept_samples(), bare_spans};
    j["jitter_ratio_p50_ci95"] = ratio_interval_json(engine_samples, bare_samples, 0.50);
    j["jitter_ratio_p99_ci95"] = ratio_interval_json(engine_samples, bare_samples, 0.99);
  }
  j["deadline_misses"] = stats.missed_periods;
  j["deadline_misses_bare"] = bare.missed_periods();
  j["drops"] = {{"total", drops},
                {"frame_queue", stats.frame_queue_drops},
                {"packet_queue", stats.packet_queue_drops},
                {"link", stats.sink_failures}};
  j["packets"] = {{"sent", stats.packets_out},
                  {"received", received.packets},
                  {"bad", received.bad},
                  {"gaps", received.gaps},
                  {"out_of_order", received.out_of_order}};
  j["allocations_after_start"] = counted ? nlohmann::ordered_json(allocations) : nlohmann::ordered_json(nullptr);
  j["allocations_counted"] = count_loop_threads ? "frame path threads" : "process";
  nlohmann::ordered_json sinks = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < engine.sink_count(); ++i) {
    const SinkCounters c = engine.sink_counters(i);
    sinks.push_back({{"spec", engine.sink_spec(i)},
                     {"packets", c.packets},
                     {"failures", c.failures},
                     {"queue_drops", c.queue_drops},
                     {"reopens", c.reopens},
                     {"step_end_to_written_us", summary_json(engine.sink_latency(i))}});
  }
  j["sinks"] = std::move(sinks);
  j["realtime"] = report.summary();

  if (!o.plot.empty()) {
    char title[160];
    std::snprintf(title, sizeof title, "kata bench: wake-up lateness at %.6g Hz, %s (%.6g s)", o.engine.rate_hz,
                  o.a_a ? "bare loop vs bare loop (--a-a)" : "engine vs bare loop", o.duration_s);
    write_lateness_plot(wake, o.a_a ? "bare loop in the engine's windows" : "engine", bare_wake, title, o.plot);
  }

  if (o.json) {
    j["schema"] = json_schema("bench");
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  if (o.markdown) {
    print_markdown(j, run, unpaced, o.a_a);
    return;
  }
  if (unpaced) {
    std::printf("kata bench: --rate max, %.3g s back to back: %llu frames, %.1f frames/s sustained\n", engine_s,
                static_cast<unsigned long long>(stats.frames_stepped), frames_per_s);
  } else {
    std::printf("kata bench: %.6g Hz, %llu engine windows (%.3g s) and %llu bare windows (%.3g s): %llu frames\n",
                o.engine.rate_hz, static_cast<unsigned long long>(times.engine_windows), engine_s,
                static_cast<unsigned long long>(times.bare_windows), static_cast<double>(times.bare_ns) / 1e9,
                static_cast<unsigned long long>(stats.frames_stepped));
  }
  std::printf("  packets sent by the %s\n", loop.sends_on_control() ? "control thread, right after the step"
                                                                    : "output thread, through the packet queue");
  std::printf("  %-22s %9s %8s %8s %6s %6s %6s %9s   (us)\n", "", "count", "min", "mean", "p50", "p99", "p99.9", "max");
  print_summary_row("arrival -> dequeue", loop.latency(LoopLatency::kArrivalToDequeue));
  print_summary_row("dequeue -> step end", loop.latency(LoopLatency::kDequeueToStepEnd));
  print_summary_row("step end -> written", loop.latency(LoopLatency::kStepEndToWritten));
  print_summary_row("end to end", loop.latency(LoopLatency::kArrivalToWritten));
  if (!unpaced) {
    print_summary_row(o.a_a ? "wake-up late: bare (A)" : "wake-up late: engine", wake);
    print_summary_row(o.a_a ? "wake-up late: bare (B)" : "wake-up late: bare", bare_wake);
    std::printf("  jitter ratio %s: p50 %.3f (%s), p99 %.3f (%s; over windows)\n",
                o.a_a ? "bare A/B (--a-a)" : "engine/bare", j["jitter_ratio_p50"].get<double>(),
                interval_text(j["jitter_ratio_p50_ci95"]).c_str(), j["jitter_ratio_p99"].get<double>(),
                interval_text(j["jitter_ratio_p99_ci95"]).c_str());
  }
  std::printf(
      "  deadline misses %llu (bare loop %llu) | drops %llu | packets sent %llu, received %llu (bad %llu, "
      "gaps %llu) | %.1f frames/s\n",
      static_cast<unsigned long long>(stats.missed_periods), static_cast<unsigned long long>(bare.missed_periods()),
      static_cast<unsigned long long>(drops), static_cast<unsigned long long>(stats.packets_out),
      static_cast<unsigned long long>(received.packets), static_cast<unsigned long long>(received.bad),
      static_cast<unsigned long long>(received.gaps), frames_per_s);
  for (std::size_t i = 0; i < engine.sink_count(); ++i) {
    const SinkCounters c = engine.sink_counters(i);
    const LatencyHistogram::Summary l = engine.sink_latency(i).summary();
    std::printf(
        "  sink %s: packets %llu failures %llu queue drops %llu | step end -> written us p50 %lld p99 %lld max %.0f\n",
        engine.sink_spec(i).c_str(), static_cast<unsigned long long>(c.packets),
        static_cast<unsigned long long>(c.failures), static_cast<unsigned long long>(c.queue_drops),
        static_cast<long long>(l.p50_us), static_cast<long long>(l.p99_us), static_cast<double>(l.max_ns) / 1e3);
  }
  if (counted) {
    std::printf("  allocations after start: %llu%s\n", static_cast<unsigned long long>(allocations),
                count_loop_threads ? " (the frame path's threads; others allocate by design)" : "");
  } else {
    std::printf("  allocations after start: not counted (this build cannot: sanitizer or not glibc)\n");
  }
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto* command = app.add_subcommand(
      "bench",
      "Measure the engine's latency as cyclictest measures a kernel: the real loop and threads (kata run's, with its "
      "real-time settings) play a recording, looped, one frame per control period, through the real UDP sink to a "
      "receiver on this machine that checks every packet (--link serial: the real serial sink on a pseudo-terminal "
      "instead); windows of the engine alternate with windows of a bare loop "
      "that only sleeps to the same deadlines at the same priority. Reports per stage and end to end latency "
      "(p50/p99/p99.9/max), both loops' wake-up lateness and their ratio, deadline misses, drops, frames/s and heap "
      "allocations after start");
  auto o = std::make_shared<BenchOptions>();
  add_engine_options(*command, o->engine,
                     "the recording to play: replay:FILE (any recording kata reads, resampled to the tables' rate, "
                     "markers matched to the tables' user markers by label)");
  command
      ->add_option("--rate", o->rate,
                   "control periods per second, " + loop_rate().get_description() +
                       " (as kata run), or 'max': periods back to back without sleeping (the sustained frame "
                       "rate; no bare loop then)")
      ->capture_default_str();
  command
      ->add_option("--duration-s,--duration", o->duration_s,
                   "seconds of measurement (engine and bare windows together)")
      ->capture_default_str()
      ->check(number_in(0.1, 86400.0));
  auto* window = command
                     ->add_option("--window-s,--window", o->window_s,
                                  "seconds per window of the engine or the bare loop (A B A B ...)")
                     ->capture_default_str()
                     ->check(number_in(0.05, 3600.0));
  command->add_flag(
      "--json", o->json,
      "print the report as JSON: schema (kata.bench/1), run{date_utc, machine{processor, cpus_online, kernel, "
      "clocksource, cpuidle, governor, isolated_cpus}, load_average_start, load_average_end, build, command}, rate_hz, "
      "frames, frames_per_s, link (udp or serial), "
      "stages_us{arrival_to_dequeue, "
      "dequeue_to_step_end, step_end_to_written}, end_to_end_us and wake_late_us{engine,bare} (each "
      "{count,min,mean,p50,p99,p999,max,overflow}, us), jitter_ratio_p50/p99 and their 95 % bootstrap "
      "intervals over the windows jitter_ratio_p50/p99_ci95 ([low, high]; null with fewer than two "
      "windows of each loop or more than 4000000 periods to keep), a_a, deadline_misses, drops, "
      "packets, allocations_after_start (null when this build cannot count), allocations_counted (process, or "
      "frame path threads with a ws: sink), sinks [{spec, packets, failures, queue_drops, reopens, "
      "step_end_to_written_us: that sink's own, for a queued sink written by its writer}]");
  command
      ->add_option("--link", o->link,
                   "the sink measured, whose far end is the bench's receiver: udp (a socket on 127.0.0.1) or serial "
                   "(a pseudo-terminal this command opens in raw mode: the serial sink writes to its slave, the "
                   "receiver decodes the COBS frames from its master)")
      ->check(CLI::IsMember({"udp", "serial"}))
      ->capture_default_str();
  command
      ->add_option("--sink", o->extra_sinks,
                   "more sinks after the measured one, as kata run's --sink (osc:HOST:PORT, ws:[ADDR:]PORT, udp:, "
                   "serial:), to measure its latency with them attached (the sinks are written in this order)")
      ->take_all();
  command
      ->add_flag("--markdown", o->markdown,
                 "print the report as a Markdown block for a results page: the run (date, machine, load average at "
                 "the start and the end, build, this command line, rate, real-time settings), a table of every "
                 "distribution and a line of the ratios and counts; the same figures as --json, which also carries "
                 "the run record under \"run\"")
      ->excludes("--json");
  command->add_option("--plot", o->plot, "write both loops' wake-up lateness histograms (log counts) as SVG");
  command->add_flag("--a-a", o->a_a,
                    "calibration (an A/A run): the engine's windows run a second bare loop instead of the engine, so "
                    "the jitter ratios compare the platform with itself and show how far they move on this machine "
                    "and run length when nothing differs (wake_late_us.engine is then null and "
                    "wake_late_us.bare_in_engine_windows holds the second loop)");
  command->callback([o, window]() {
    o->window_given = window->count() > 0;
    bench(*o);
  });
}

}  // namespace kata::cli

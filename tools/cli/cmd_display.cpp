// kata display: the reference display. Receives pose packets (UDP datagrams or a COBS
// serial stream) with the project's decoder, checks each against the tables and draws
// the actor's pose for its motion and frame index (tools/display/pose_frame), in an SDL2
// window or, headless, as one PNG per drawn packet. Move-event packets on the same link
// set the overlay's last move (headless: a row of moves.csv); they draw nothing. Ends on --frames, window close /
// Esc, or SIGINT/SIGTERM, then prints one summary line. docs/display.md.
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "engine/io/input_error.hpp"
#include "engine/tables/tables.hpp"
#include "hal/net/endpoint.hpp"
#include "hal/serial/serial_line.hpp"
#include "platform/linux/monotonic_clock.hpp"
#include "platform/linux/stop_signals.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/option_checks.hpp"
#include "tools/display/display_intake.hpp"
#include "tools/display/pose_frame.hpp"
#include "tools/picture/png.hpp"
#if KATA_WITH_SDL2
#include "tools/display/display_window.hpp"
#endif

namespace kata::cli {
namespace {

struct DisplayOptions {
  std::string tables;
  std::string listen;
  bool headless = false;
  std::string out;
  std::uint64_t frames = 0;
  std::string size = "960x720";
  bool fullscreen = false;
  bool no_overlay = false;
  std::string font = picture::default_font_path();
};

// "WxH" -> (W, H), checked against the layout's limits.
std::pair<int, int> parse_size(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X')) {
    throw usage_error("--size '" + text + "': expected WIDTHxHEIGHT, e.g. 960x720");
  }
  try {
    (void)display::frame_layout(w, h);
  } catch (const std::invalid_argument& e) {
    throw usage_error("--size '" + text + "': " + e.what());
  }
  return {w, h};
}

// The link the packets arrive on: a bound UDP socket or a raw serial device.
struct Link {
  int fd = -1;
  bool stream = false;  // serial: a byte stream of COBS frames
  std::string where;    // "udp 127.0.0.1:9000", "serial /dev/ttyUSB0"
  std::string device;   // serial only, for reopening
  int baud = 0;
  ~Link() {
    if (fd >= 0) ::close(fd);
  }
};

std::unique_ptr<Link> open_link(const std::string& spec) {
  auto link = std::make_unique<Link>();
  if (spec.rfind("udp:", 0) == 0) {
    const net::HostPort bind_to =  // a bare port: loopback
        named_spec("--listen", spec.substr(4), [](const std::string& s) { return net::parse_bind_spec(s); });
    // Room for seconds of packets while a PNG is written (headless) or a frame presented.
    const net::BoundUdp socket = net::bind_udp(net::resolve_udp(bind_to, true), "--listen " + spec,
                                               {.nonblocking = true, .receive_buffer_bytes = 4 * 1024 * 1024});
    link->fd = socket.fd;
    link->where = std::string("udp ") + socket.text;
    return link;
  }
  if (spec.rfind("serial:", 0) == 0) {
    const serial::SerialSpec serial_spec =
        named_spec("--listen", spec.substr(7), [](const std::string& s) { return serial::parse_serial_spec(s); });
    const serial::OpenedLine line =
        serial::open_raw_serial_line(serial_spec.device.c_str(), serial_spec.baud, O_RDONLY);
    if (line.fd < 0) {
      throw std::runtime_error("--listen " + spec + ": " + line.failed_step + ": " + net::error_text(line.error));
    }
    link->fd = line.fd;
    link->stream = true;
    link->device = serial_spec.device;
    link->baud = serial_spec.baud;
    link->where = "serial " + serial_spec.device + "@" + std::to_string(serial_spec.baud);
    return link;
  }
  throw usage_error("--listen '" + spec + "': expected udp:[ADDR:]PORT or serial:DEVICE[@BAUD]");
}

// Packets per second over the last kWindow packets received.
class RateMeter {
 public:
  void add(std::int64_t now_ns) noexcept {
    times_[next_ % kWindow] = now_ns;
    ++next_;
  }
  double hz() const noexcept {
    if (next_ < 2) return -1.0;
    const std::size_t n = next_ < kWindow ? next_ : kWindow;
    const std::int64_t newest = times_[(next_ - 1) % kWindow], oldest = times_[(next_ - n) % kWindow];
    return newest > oldest ? (n - 1) * 1e9 / static_cast<double>(newest - oldest) : -1.0;
  }

 private:
  static constexpr std::size_t kWindow = 32;
  std::array<std::int64_t, kWindow> times_{};
  std::size_t next_ = 0;
};

// The display's state between packets: the counters' view, the latest packet, and
// what is drawn where.
class Display {
 public:
  Display(const DisplayOptions& o, const Tables& tables, Link& link)
      : o_(o),
        renderer_(tables, o.font),
        link_(link),
        intake_(renderer_, link_.where.c_str()),
        canvas_(std::make_unique<picture::Canvas>(parse_size(o.size).first, parse_size(o.size).second)) {}

  void open_output() {
    std::error_code error;
    std::filesystem::create_directories(o_.out, error);
    if (error) throw std::runtime_error("--out " + o_.out + ": cannot create the folder: " + error.message());
    const std::string csv_path = o_.out + "/drawn.csv";
    csv_ = std::fopen(csv_path.c_str(), "w");
    if (csv_ == nullptr)
      throw std::runtime_error("--out " + o_.out + ": cannot write " + csv_path + ": " + std::strerror(errno));
    std::fprintf(csv_, "sequence,motion,primitive,actor_frame,flags,latency_us,png\n");
    const std::string moves_path = o_.out + "/moves.csv";
    moves_csv_ = std::fopen(moves_path.c_str(), "w");
    if (moves_csv_ == nullptr) {
      throw std::runtime_error("--out " + o_.out + ": cannot write " + moves_path + ": " + std::strerror(errno));
    }
    std::fprintf(moves_csv_, "event_sequence,pose_sequence,motion,primitive,quality,peak_speed_mm_s,last_move\n");
  }

  ~Display() {
    if (csv_ != nullptr) std::fclose(csv_);
    if (moves_csv_ != nullptr) std::fclose(moves_csv_);
  }

#if KATA_WITH_SDL2
  void open_window() {
    const auto [w, h] = parse_size(o_.size);
    const std::string title = "kata display: " + link_.where;
    window_ = std::make_unique<display::DisplayWindow>(title.c_str(), w, h, o_.fullscreen);
    resize_canvas();
    std::fprintf(stderr, "kata display: window %dx%d (%s video, %d Hz)\n", window_->width(), window_->height(),
                 window_->driver(), window_->refresh_hz());
  }
#endif

  void run() {
    std::fprintf(stderr, "kata display: listening on %s (%s; Ctrl-C stops)\n", link_.where.c_str(),
                 o_.headless ? ("headless, PNG frames to " + o_.out).c_str() : "window");
    while (!done()) {
      const int timeout_ms = o_.headless ? 100 : 1000 / refresh_hz();
      pollfd p{link_.fd, POLLIN, 0};
      const int ready = link_.fd >= 0 ? ::poll(&p, 1, timeout_ms) : (::poll(nullptr, 0, timeout_ms), 0);
      if (ready > 0) {
        if ((p.revents & POLLIN) != 0) {
          read_available();
        } else if ((p.revents & (POLLHUP | POLLERR)) != 0) {
          lost_link(EIO);
        }
      }
      if (link_.fd < 0) reopen_serial();
      if (!o_.headless) update_window();
    }
    // A headless run stopped by a signal still draws what was already queued.
    if (o_.headless && link_.fd >= 0 && !frames_done()) read_available();
  }

  void print_summary(std::FILE* to) const {
    char counts[512];
    intake_.format_counts(counts, sizeof counts);
    const double mean_ms = latency_count_ > 0 ? latency_sum_ms_ / static_cast<double>(latency_count_) : 0.0;
    std::fprintf(to, "kata display: summary: drawn %llu superseded %llu %s latency_mean_ms %.3f latency_max_ms %.3f\n",
                 static_cast<unsigned long long>(drawn_), static_cast<unsigned long long>(superseded_), counts, mean_ms,
                 latency_count_ > 0 ? latency_max_ms_ : 0.0);
    std::fflush(to);
  }

 private:
  bool frames_done() const noexcept { return o_.frames != 0 && drawn_ >= o_.frames; }
  bool done() const noexcept { return stop_requested() || frames_done() || quit_; }
  int refresh_hz() const noexcept {
#if KATA_WITH_SDL2
    if (window_) return window_->refresh_hz() > 0 ? window_->refresh_hz() : 60;
#endif
    return 60;
  }

  void read_available() {
    std::array<std::uint8_t, 2048> buffer{};
    for (;;) {
      if (frames_done()) return;
      sockaddr_storage from{};
      socklen_t from_length = sizeof from;
      const ssize_t n = link_.stream ? ::read(link_.fd, buffer.data(), buffer.size())
                                     : ::recvfrom(link_.fd, buffer.data(), buffer.size(), MSG_TRUNC,
                                                  reinterpret_cast<sockaddr*>(&from), &from_length);
      if (n < 0) {
        if (errno == EINTR) continue;
        if (errno != EAGAIN && errno != EWOULDBLOCK) lost_link(errno);
        return;
      }
      const std::int64_t now = clock_.now_ns();
      if (link_.stream) {
        if (n == 0) return;  // nothing more now (a raw line with VMIN = 0)
        intake_.take_stream(
            std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(n)),
            [&](const PosePacket& packet) { arrived(packet, now); },
            [&](const MoveEventPacket& event) { moved(event); });
      } else {
        // MSG_TRUNC gives the datagram's real size; a longer one than the buffer is
        // longer than a packet too, and decodes as kLong from the buffer's length.
        const std::size_t size =
            static_cast<std::size_t>(n) < buffer.size() ? static_cast<std::size_t>(n) : buffer.size();
        char sender[96];
        net::format_address(from, sender, sizeof sender);
        intake_.take_datagram(
            std::span<const std::uint8_t>(buffer.data(), size), sender,
            [&](const PosePacket& packet) { arrived(packet, now); },
            [&](const MoveEventPacket& event) { moved(event); });
      }
    }
  }

  void arrived(const PosePacket& packet, std::int64_t received_ns) {
    if (frames_done()) return;  // more packets in the last serial chunk than --frames asked for
    rate_.add(received_ns);
    const double latency_ms = static_cast<double>(received_ns - static_cast<std::int64_t>(packet.send_time_ns)) / 1e6;
    latency_sum_ms_ += latency_ms;
    latency_max_ms_ = latency_count_ == 0 ? latency_ms : std::max(latency_max_ms_, latency_ms);
    ++latency_count_;
    if (pending_) ++superseded_;  // the window had not shown the previous one yet
    latest_ = packet;
    latest_latency_ms_ = latency_ms;
    pending_ = true;
    if (o_.headless) draw_latest();
  }

  // A move event the intake passed: the overlay's next pictures show it; no picture of
  // its own (the window shows it with the next pose, a period later at most).
  void moved(const MoveEventPacket& event) {
    display::format_last_move(renderer_.tables(), event, last_move_, sizeof last_move_);
    if (moves_csv_ != nullptr) {
      std::fprintf(moves_csv_, "%u,%u,%u,%u,%.3f,%.1f,%s\n", event.sequence, event.pose_sequence,
                   unsigned{event.motion}, unsigned{event.primitive}, static_cast<double>(event.quality),
                   static_cast<double>(event.peak_speed_mm_s), last_move_);
    }
  }

  display::OverlayState overlay_state() const {
    display::OverlayState s;
    s.packet_rate_hz = rate_.hz();
    s.latency_ms = latest_latency_ms_;
    s.latency_known = true;
    s.gaps = intake_.decoder_counters().missing;
    s.out_of_order = intake_.counts().stale;
    s.bad = intake_.bad_total();
    s.rejected = intake_.counts().rejected_total();
    std::memcpy(s.last_move, last_move_, sizeof s.last_move);
    return s;
  }

  void draw_latest() {
    const display::OverlayState overlay = overlay_state();
    renderer_.render(*latest_, o_.no_overlay ? nullptr : &overlay, *canvas_);
    pending_ = false;
    ++drawn_;
    if (o_.headless) {
      char name[64];
      std::snprintf(name, sizeof name, "pose_%06u.png", latest_->sequence);
      picture::write_png(*canvas_, o_.out + "/" + name);
      std::fprintf(csv_, "%u,%u,%u,%u,%u,%.1f,%s\n", latest_->sequence, unsigned{latest_->motion},
                   unsigned{latest_->primitive}, latest_->actor_frame, unsigned{latest_->flags},
                   latest_latency_ms_ * 1000.0, name);
    }
#if KATA_WITH_SDL2
    if (window_) window_->present(*canvas_);
#endif
  }

  void update_window() {
#if KATA_WITH_SDL2
    const display::WindowEvents events = window_->poll_events();
    if (events.quit) quit_ = true;
    if (events.resized) resize_canvas();
    if (pending_) {
      draw_latest();
    } else if ((events.resized || events.exposed) && latest_) {
      const display::OverlayState overlay = overlay_state();
      renderer_.render(*latest_, o_.no_overlay ? nullptr : &overlay, *canvas_);
      window_->present(*canvas_);
    } else if (events.resized || events.exposed) {
      canvas_->fill(picture::colour::kBackground);
      window_->present(*canvas_);
    }
#endif
  }

#if KATA_WITH_SDL2
  void resize_canvas() {
    // The picture follows the window, within the layout's limits (a tiny window scales).
    const int w = std::clamp(window_->width(), 160, 16384), h = std::clamp(window_->height(), 120, 16384);
    if (w != canvas_->width() || h != canvas_->height()) canvas_ = std::make_unique<picture::Canvas>(w, h);
  }
#endif

  void lost_link(int error) {
    if (!link_.stream) {
      if (!logged_loss_) {
        std::fprintf(stderr, "kata display: %s: receive failed: %s (continuing; not logged again)\n",
                     link_.where.c_str(), net::error_text(error));
        logged_loss_ = true;
      }
      return;
    }
    // A serial device that went away (unplugged, the other end of a pty closed): closed
    // now, reopened below at most every 500 ms.
    if (!logged_loss_) {
      std::fprintf(stderr, "kata display: %s: device lost (%s); reopening every 500 ms (not logged again)\n",
                   link_.where.c_str(), net::error_text(error));
      logged_loss_ = true;
    }
    ::close(link_.fd);
    link_.fd = -1;
    next_reopen_ns_ = clock_.now_ns() + 500'000'000;
  }

  void reopen_serial() {
    if (!link_.stream || clock_.now_ns() < next_reopen_ns_) return;
    const serial::OpenedLine line = serial::open_raw_serial_line(link_.device.c_str(), link_.baud, O_RDONLY);
    if (line.fd >= 0) {
      link_.fd = line.fd;
      std::fprintf(stderr, "kata display: %s: reopened\n", link_.where.c_str());
    } else {
      next_reopen_ns_ = clock_.now_ns() + 500'000'000;
    }
  }

  const DisplayOptions& o_;
  display::PoseFrameRenderer renderer_;
  Link& link_;
  display::DisplayIntake intake_;
  std::unique_ptr<picture::Canvas> canvas_;
#if KATA_WITH_SDL2
  std::unique_ptr<display::DisplayWindow> window_;
#endif
  MonotonicClock clock_;
  RateMeter rate_;
  std::optional<PosePacket> latest_;
  double latest_latency_ms_ = 0.0;
  bool pending_ = false;
  bool quit_ = false;
  bool logged_loss_ = false;
  std::int64_t next_reopen_ns_ = 0;
  std::uint64_t drawn_ = 0, superseded_ = 0;
  double latency_sum_ms_ = 0.0, latency_max_ms_ = 0.0;
  std::uint64_t latency_count_ = 0;
  std::FILE* csv_ = nullptr;
  std::FILE* moves_csv_ = nullptr;
  char last_move_[sizeof(display::OverlayState::last_move)] = "";
};

void run_display(const DisplayOptions& o) {
  if (o.headless && o.out.empty()) throw usage_error("--headless needs --out DIR (where the PNG frames go)");
  if (!o.headless && !o.out.empty()) throw usage_error("--out is for --headless runs (PNG frames)");
  if (o.headless && o.fullscreen) throw usage_error("--fullscreen is for the window, not --headless");
#if !KATA_WITH_SDL2
  if (!o.headless) throw usage_error("this kata was built without SDL2 (libsdl2-dev): only --headless --out DIR");
#endif
  (void)parse_size(o.size);
  // The link first: a bad --listen is said before the tables are read.
  std::unique_ptr<Link> link = open_link(o.listen);
  const Tables tables = read_tables(o.tables);
  install_stop_signal_handlers();
  Display display(o, tables, *link);
  if (o.headless) {
    display.open_output();
  } else {
#if KATA_WITH_SDL2
    display.open_window();
#endif
  }
  try {
    display.run();
  } catch (...) {
    display.print_summary(stdout);
    throw;
  }
  display.print_summary(stdout);
  if (stop_signal() != 0) std::printf("kata display: stopped by signal %d\n", stop_signal());
}

}  // namespace

void add_display_command(CLI::App& app) {
  auto* command = app.add_subcommand(
      "display",
      "The reference display: receives kata run's pose packets on --listen (CRC checked, sequence gaps counted, bad "
      "packets counted and dropped; docs/protocol.md) and draws the actor's pose for each packet's motion and frame "
      "index from --tables as a stick figure, with an overlay (motion and primitive, flags, packet rate, latency from "
      "the packet's send time, gaps, bad and rejected packets, the last move). Packets whose motion, primitive or "
      "frame "
      "index the tables do not have are rejected, not drawn; stale (reordered or repeated) ones are not drawn. The "
      "latency compares this machine's CLOCK_MONOTONIC with the sender's: meaningful only when both run on one "
      "machine (or with synchronised clocks). Ends after --frames, on window close / Esc, or on SIGINT/SIGTERM, then "
      "prints one summary line. docs/display.md");
  auto o = std::make_shared<DisplayOptions>();
  command->add_option("--tables", o->tables, "the tables kata run uses (kata train's output)")->required();
  command
      ->add_option("--listen", o->listen,
                   "where packets arrive: udp:[ADDR:]PORT (one packet per datagram; ADDR defaults to 127.0.0.1, "
                   "0.0.0.0 for every interface; port 0 = any free one, printed at start) or "
                   "serial:DEVICE[@BAUD] (raw termios, COBS frames ended by 0x00; default 115200 baud)")
      ->required();
  command->add_flag("--headless", o->headless,
                    "no window (no display server needed, SDL not started): one PNG per drawn packet in --out");
  command->add_option("--out", o->out,
                      "headless: the folder for the frames, DIR/pose_<sequence>.png, DIR/drawn.csv (sequence, "
                      "motion, primitive, actor frame, flags, latency of each drawn packet) and DIR/moves.csv (each "
                      "move event shown: sequences, motion, primitive, quality, peak speed, the overlay's text)");
  command->add_option("--frames", o->frames, "stop after drawing this many packets (0: no limit)")
      ->capture_default_str();
  command
      ->add_option("--size", o->size,
                   "WIDTHxHEIGHT in pixels: the window's first size (it is resizable), or the PNGs' size")
      ->capture_default_str();
  command->add_flag("--fullscreen", o->fullscreen, "the window covers the screen, no cursor (a kiosk)");
  command->add_flag("--no-overlay", o->no_overlay, "draw only the figure (the overlay band left blank)");
  command
      ->add_option("--font", o->font, "the TrueType font of the overlay (default: fontconfig's match for DejaVu Sans)")
      ->capture_default_str();
  command->callback([o]() { run_display(*o); });
}

}  // namespace kata::cli

#include "tools/eval/segment_plot.hpp"

#include <algorithm>

#include "tools/eval/svg.hpp"

namespace kata::cli {

void write_segment_plot(const Segmentation& seg, const std::string& title, const std::string& path) {
  const double seconds = static_cast<double>(seg.frames) / seg.rate_hz;
  double top_speed = 1;
  for (const auto& s : seg.series.speed) top_speed = std::max(top_speed, *std::max_element(s.begin(), s.end()));
  std::vector<double> time(seg.frames);
  for (std::size_t f = 0; f < seg.frames; ++f) time[f] = static_cast<double>(f) / seg.rate_hz;

  SvgFigure fig(1100, 640, "Segmentation of " + title);
  // Top: every group's speed, as grouped and smoothed.
  fig.panel(40, 230, {0, seconds}, {0, top_speed * 1.05}, "time (s)", "group speed (mm/s)");
  std::vector<std::pair<std::string, std::string>> legend;
  for (std::size_t g = 0; g < seg.series.names.size(); ++g) {
    fig.line(time, seg.series.speed[g], SvgFigure::colour(g), 1.0, 0.8);
    legend.emplace_back(seg.series.names[g], SvgFigure::colour(g));
  }
  fig.legend(legend);

  // Bottom: only the waveforms that survived MDPP, shaded by the primitive they define,
  // and the split points.
  fig.panel(340, 230, {0, seconds}, {0, top_speed * 1.05}, "time (s)", "after MDPP (mm/s)");
  for (const Primitive& p : seg.primitives) {
    if (p.moving) {
      fig.span(static_cast<double>(p.start) / seg.rate_hz, static_cast<double>(p.end) / seg.rate_hz,
               SvgFigure::colour(static_cast<std::size_t>(p.group)), 0.12);
    }
  }
  for (const BellWaveform& w : seg.waveforms) {
    if (!w.survives) continue;
    const auto a = static_cast<std::size_t>(std::max(0.0, w.start));
    const auto b = std::min(seg.frames - 1, static_cast<std::size_t>(w.end + 1));
    std::vector<double> x(time.begin() + static_cast<std::ptrdiff_t>(a),
                          time.begin() + static_cast<std::ptrdiff_t>(b) + 1);
    const auto& s = seg.series.speed[static_cast<std::size_t>(w.group)];
    std::vector<double> y(s.begin() + static_cast<std::ptrdiff_t>(a), s.begin() + static_cast<std::ptrdiff_t>(b) + 1);
    fig.line(x, y, SvgFigure::colour(static_cast<std::size_t>(w.group)), 1.6);
  }
  for (std::size_t split : seg.split_points) fig.vertical(static_cast<double>(split) / seg.rate_hz, "#d00", true);
  fig.text(72, 630,
           std::to_string(seg.moving_count()) +
               " moving primitives; dashed red: split points; shaded: primitives by "
               "defining group");
  fig.write(path);
}

}  // namespace kata::cli

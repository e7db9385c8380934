#include "tools/eval/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "platform/linux/atomic_file.hpp"

namespace kata::cli {

namespace {
std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

// 1, 2, 5 x 10^k ticks covering the range with about `count` steps.
std::vector<double> ticks(PlotRange r, int count) {
  const double span = r.max - r.min;
  if (!(span > 0)) return {r.min};
  const double raw = span / count;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * magnitude >= raw) {
      step = m * magnitude;
      break;
    }
  }
  std::vector<double> out;
  for (double t = std::ceil(r.min / step) * step; t <= r.max + 1e-9 * span; t += step) out.push_back(t);
  return out;
}
}  // namespace

std::string svg_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string SvgFigure::colour(std::size_t i) {
  static const char* palette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                  "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf",
                                  "#393b79", "#637939", "#8c6d31", "#843c39", "#7b4173"};
  return palette[i % (sizeof palette / sizeof palette[0])];
}

SvgFigure::SvgFigure(double width, double height, std::string title) : width_(width), height_(height) {
  body_ += "<text x=\"" + num(width / 2) + "\" y=\"20\" text-anchor=\"middle\" font-size=\"15\">" + svg_escape(title) +
           "</text>\n";
}

double SvgFigure::px(double x) const { return left_ + (x - x_.min) / (x_.max - x_.min) * (width_ - left_ - right_); }

double SvgFigure::py(double y) const {
  double lo = y_.min, hi = y_.max, v = y;
  if (log_y_) {
    lo = std::log10(std::max(lo, 1e-12));
    hi = std::log10(std::max(hi, 1e-12));
    v = std::log10(std::max(v, std::pow(10.0, lo)));
  }
  const double f = hi > lo ? (v - lo) / (hi - lo) : 0;
  return top_ + panel_height_ - std::clamp(f, -0.05, 1.05) * panel_height_;
}

void SvgFigure::panel(double top, double height, PlotRange x, PlotRange y, const std::string& x_label,
                      const std::string& y_label, bool log_y) {
  top_ = top;
  panel_height_ = height;
  x_ = x;
  y_ = y;
  log_y_ = log_y;
  const double x0 = px(x.min), x1 = px(x.max), y0 = py(y.min), y1 = py(y.max);
  body_ += "<rect x=\"" + num(x0) + "\" y=\"" + num(y1) + "\" width=\"" + num(x1 - x0) + "\" height=\"" + num(y0 - y1) +
           "\" fill=\"none\" stroke=\"#444\"/>\n";
  for (double t : ticks(x, 10)) {
    body_ += "<line x1=\"" + num(px(t)) + "\" y1=\"" + num(y0) + "\" x2=\"" + num(px(t)) + "\" y2=\"" + num(y0 + 4) +
             "\" stroke=\"#444\"/><text x=\"" + num(px(t)) + "\" y=\"" + num(y0 + 16) +
             "\" text-anchor=\"middle\" font-size=\"10\">" + svg_escape(std::to_string(static_cast<long long>(t))) +
             "</text>\n";
  }
  std::vector<double> yt;
  if (log_y) {
    for (double d = std::pow(10.0, std::floor(std::log10(std::max(y.min, 1e-12)))); d <= y.max; d *= 10)
      yt.push_back(d);
  } else {
    yt = ticks(y, 5);
  }
  for (double t : yt) {
    char label[32];
    std::snprintf(label, sizeof label, "%g", t);
    body_ += "<line x1=\"" + num(x0 - 4) + "\" y1=\"" + num(py(t)) + "\" x2=\"" + num(x1) + "\" y2=\"" + num(py(t)) +
             "\" stroke=\"#d2d2d2\"/><text x=\"" + num(x0 - 6) + "\" y=\"" + num(py(t) + 3) +
             "\" text-anchor=\"end\" font-size=\"10\">" + label + "</text>\n";
  }
  body_ += "<text x=\"" + num((x0 + x1) / 2) + "\" y=\"" + num(y0 + 30) +
           "\" text-anchor=\"middle\" font-size=\"11\">" + svg_escape(x_label) + "</text>\n";
  body_ += "<text transform=\"translate(16," + num((y0 + y1) / 2) +
           ") rotate(-90)\" text-anchor=\"middle\" font-size=\"11\">" + svg_escape(y_label) + "</text>\n";
}

void SvgFigure::line(const std::vector<double>& x, const std::vector<double>& y, const std::string& colour,
                     double width, double opacity) {
  std::string points;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) points += num(px(x[i])) + "," + num(py(y[i])) + " ";
  body_ += "<polyline fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"" + num(width) + "\" stroke-opacity=\"" +
           num(opacity) + "\" points=\"" + points + "\"/>\n";
}

void SvgFigure::span(double x0, double x1, const std::string& colour, double opacity) {
  body_ += "<rect x=\"" + num(px(x0)) + "\" y=\"" + num(top_) + "\" width=\"" + num(px(x1) - px(x0)) + "\" height=\"" +
           num(panel_height_) + "\" fill=\"" + colour + "\" fill-opacity=\"" + num(opacity) + "\"/>\n";
}

void SvgFigure::vertical(double x, const std::string& colour, bool dashed) {
  body_ += "<line x1=\"" + num(px(x)) + "\" y1=\"" + num(top_) + "\" x2=\"" + num(px(x)) + "\" y2=\"" +
           num(top_ + panel_height_) + "\" stroke=\"" + colour + "\" stroke-width=\"1.5\"" +
           (dashed ? " stroke-dasharray=\"5,3\"" : "") + "/>\n";
}

void SvgFigure::legend(const std::vector<std::pair<std::string, std::string>>& entries) {
  double x = left_ + 8, y = top_ + 14;
  for (const auto& [label, colour] : entries) {
    body_ += "<rect x=\"" + num(x) + "\" y=\"" + num(y - 8) + "\" width=\"10\" height=\"10\" fill=\"" + colour +
             "\"/><text x=\"" + num(x + 14) + "\" y=\"" + num(y + 1) + "\" font-size=\"10\">" + svg_escape(label) +
             "</text>\n";
    x += 20 + 6.5 * static_cast<double>(label.size());
    if (x > width_ - 150) {
      x = left_ + 8;
      y += 14;
    }
  }
}

void SvgFigure::text(double x_px, double y_px, const std::string& s, int size) {
  body_ += "<text x=\"" + num(x_px) + "\" y=\"" + num(y_px) + "\" font-size=\"" + std::to_string(size) + "\">" +
           svg_escape(s) + "</text>\n";
}

void SvgFigure::write(const std::string& path) const {
  const std::string doc = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(width_) + "\" height=\"" +
                          num(height_) +
                          "\" font-family=\"DejaVu Sans, sans-serif\" fill=\"#282828\">\n<rect width=\"100%\" "
                          "height=\"100%\" fill=\"white\"/>\n" +
                          body_ + "</svg>\n";
  write_file_atomically(path, doc);
}

}  // namespace kata::cli

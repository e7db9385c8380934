#pragma once
// A small SVG plot writer for kata's figures (segmentation, latency histograms): panels
// with axes, lines, spans and markers, in one visual style. Text out, no dependencies.
// The style is the PNG pictures' (tools/picture): DejaVu Sans, ink #282828, grid
// #d2d2d2, the same palette (colour(0) is the actor's blue, colour(1) the user's orange).
#include <string>
#include <vector>

namespace kata::cli {

struct PlotRange {
  double min = 0, max = 1;
};

class SvgFigure {
 public:
  SvgFigure(double width, double height, std::string title);

  // Adds a panel occupying the vertical slot [top, top + height) of the figure; later
  // calls draw into the current panel.
  void panel(double top, double height, PlotRange x, PlotRange y, const std::string& x_label,
             const std::string& y_label, bool log_y = false);
  void line(const std::vector<double>& x, const std::vector<double>& y, const std::string& colour, double width = 1.0,
            double opacity = 1.0);
  void span(double x0, double x1, const std::string& colour, double opacity);
  void vertical(double x, const std::string& colour, bool dashed);
  void legend(const std::vector<std::pair<std::string, std::string>>& entries);  // (label, colour)
  void text(double x_px, double y_px, const std::string& s, int size = 12);
  void write(const std::string& path) const;  // atomically

  // A palette of distinguishable colours, cycled.
  static std::string colour(std::size_t i);

 private:
  double px(double x) const;
  double py(double y) const;
  double width_, height_;
  std::string body_;
  double left_ = 70, right_ = 20, top_ = 0, panel_height_ = 0;
  PlotRange x_, y_;
  bool log_y_ = false;
};

std::string svg_escape(const std::string& s);

}  // namespace kata::cli

#include "tools/picture/canvas.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace kata::picture {
namespace {

constexpr int kMaxSide = 16384;

int checked_side(int side, const char* what) {
  if (side < 1 || side > kMaxSide)
    throw std::invalid_argument(std::string("picture ") + what + " " + std::to_string(side) + " is not in 1.." +
                                std::to_string(kMaxSide));
  return side;
}

std::uint8_t mix(std::uint8_t under, std::uint8_t over, double alpha) {
  return static_cast<std::uint8_t>(std::lround(under + (over - under) * alpha));
}

}  // namespace

Canvas::Canvas(int width, int height, Rgb background)
    : width_(checked_side(width, "width")),
      height_(checked_side(height, "height")),
      pixels_(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) * 3),
      clip_x1_(width_),
      clip_y1_(height_) {
  fill(background);
}

Rgb Canvas::at(int x, int y) const {
  if (x < 0 || y < 0 || x >= width_ || y >= height_)
    throw std::out_of_range("pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") is outside the " +
                            std::to_string(width_) + "x" + std::to_string(height_) + " picture");
  const std::size_t i = (static_cast<std::size_t>(y) * width_ + x) * 3;
  return {pixels_[i], pixels_[i + 1], pixels_[i + 2]};
}

void Canvas::fill(Rgb c) { fill_rect(0, 0, width_, height_, c); }

void Canvas::fill_rect(int x, int y, int w, int h, Rgb c) {
  const int x0 = std::max(x, 0), y0 = std::max(y, 0);
  const int x1 = std::min(x + w, width_), y1 = std::min(y + h, height_);
  for (int yy = y0; yy < y1; ++yy) {
    for (int xx = x0; xx < x1; ++xx) {
      const std::size_t i = (static_cast<std::size_t>(yy) * width_ + xx) * 3;
      pixels_[i] = c.r;
      pixels_[i + 1] = c.g;
      pixels_[i + 2] = c.b;
    }
  }
}

void Canvas::blend(int x, int y, Rgb c, double alpha) {
  if (x < clip_x0_ || y < clip_y0_ || x >= clip_x1_ || y >= clip_y1_ || !(alpha > 0.0)) return;
  alpha = std::min(alpha, 1.0);
  const std::size_t i = (static_cast<std::size_t>(y) * width_ + x) * 3;
  pixels_[i] = mix(pixels_[i], c.r, alpha);
  pixels_[i + 1] = mix(pixels_[i + 1], c.g, alpha);
  pixels_[i + 2] = mix(pixels_[i + 2], c.b, alpha);
}

void Canvas::clip(int x, int y, int w, int h) {
  clip_x0_ = std::clamp(x, 0, width_);
  clip_y0_ = std::clamp(y, 0, height_);
  clip_x1_ = std::clamp(x + std::max(w, 0), clip_x0_, width_);
  clip_y1_ = std::clamp(y + std::max(h, 0), clip_y0_, height_);
}

void Canvas::line(double x0, double y0, double x1, double y1, double width, Rgb c) {
  if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1) || !(width > 0.0)) return;
  const double r = width / 2.0;
  // Every pixel whose centre lies within r + 0.5 of the segment; coverage falls off
  // linearly over the last pixel (a one-pixel-wide edge ramp).
  const int px0 = std::max(0, static_cast<int>(std::floor(std::min(x0, x1) - r - 1)));
  const int py0 = std::max(0, static_cast<int>(std::floor(std::min(y0, y1) - r - 1)));
  const int px1 = std::min(width_ - 1, static_cast<int>(std::ceil(std::max(x0, x1) + r + 1)));
  const int py1 = std::min(height_ - 1, static_cast<int>(std::ceil(std::max(y0, y1) + r + 1)));
  const double dx = x1 - x0, dy = y1 - y0;
  const double length2 = dx * dx + dy * dy;
  for (int y = py0; y <= py1; ++y) {
    for (int x = px0; x <= px1; ++x) {
      const double cx = x + 0.5, cy = y + 0.5;
      double t = length2 > 0.0 ? ((cx - x0) * dx + (cy - y0) * dy) / length2 : 0.0;
      t = std::clamp(t, 0.0, 1.0);
      const double ex = cx - (x0 + t * dx), ey = cy - (y0 + t * dy);
      const double distance = std::sqrt(ex * ex + ey * ey);
      blend(x, y, c, std::clamp(r + 0.5 - distance, 0.0, 1.0));
    }
  }
}

void Canvas::disc(double cx, double cy, double radius, Rgb c) { line(cx, cy, cx, cy, 2.0 * radius, c); }

}  // namespace kata::picture

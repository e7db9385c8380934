#pragma once
// An RGB picture in memory that kata's images are drawn on (`kata display`, `kata
// render`): antialiased round-capped lines and discs, rectangles, and text through
// FreeType (text.hpp). Written as PNG by png.hpp. The same pixels go to the display's
// window and to its headless PNG frames, so a test can compare them exactly.
//
// Coordinates are pixels, x to the right and y down, with (0.5, 0.5) the centre of the
// top-left pixel; drawing outside the picture is clipped, never an error.
#include <cstdint>
#include <span>
#include <vector>

namespace kata::picture {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

// The colours of kata's pictures, the SVG plots' palette (tools/eval/svg.cpp).
namespace colour {
inline constexpr Rgb kBackground{255, 255, 255};
inline constexpr Rgb kInk{40, 40, 40};
inline constexpr Rgb kGrid{210, 210, 210};
inline constexpr Rgb kActor{0x1f, 0x77, 0xb4};  // blue: the actor's pose
inline constexpr Rgb kUser{0xff, 0x7f, 0x0e};   // orange: the user's own motion
inline constexpr Rgb kWarning{0xd6, 0x27, 0x28};
}  // namespace colour

class Canvas {
 public:
  // width, height: 1..16384 pixels (std::invalid_argument otherwise).
  Canvas(int width, int height, Rgb background = colour::kBackground);

  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  // Row-major, 3 bytes (R, G, B) per pixel, no padding.
  std::span<const std::uint8_t> rgb() const noexcept { return pixels_; }
  Rgb at(int x, int y) const;  // std::out_of_range outside the picture

  void fill(Rgb c);
  void fill_rect(int x, int y, int w, int h, Rgb c);
  // A stroke of `width` pixels from (x0, y0) to (x1, y1) with round caps, antialiased.
  void line(double x0, double y0, double x1, double y1, double width, Rgb c);
  void disc(double cx, double cy, double radius, Rgb c);
  // Blends c over the pixel with coverage alpha in [0, 1].
  void blend(int x, int y, Rgb c, double alpha);
  // Strokes, discs and text (everything through blend) then touch only this rectangle
  // (within the picture) until unclip(); fill and fill_rect ignore it.
  void clip(int x, int y, int w, int h);
  void unclip() { clip(0, 0, width_, height_); }

  friend bool operator==(const Canvas&, const Canvas&) = default;

 private:
  int width_, height_;
  std::vector<std::uint8_t> pixels_;
  int clip_x0_ = 0, clip_y0_ = 0, clip_x1_, clip_y1_;  // [x0, x1) x [y0, y1)
};

}  // namespace kata::picture

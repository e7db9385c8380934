#include "tools/picture/text.hpp"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace kata::picture {

struct TextRenderer::Face {
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  int pixel_size = 0;
  ~Face() {
    if (face != nullptr) FT_Done_Face(face);
    if (library != nullptr) FT_Done_FreeType(library);
  }
};

namespace {

// The next code point of UTF-8 text at i (advanced past it); '?' for a malformed byte.
char32_t next_code_point(std::string_view text, std::size_t& i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char lead = byte(i);
  int extra = 0;
  char32_t cp = 0;
  if (lead < 0x80) {
    ++i;
    return lead;
  } else if ((lead & 0xE0) == 0xC0) {
    extra = 1;
    cp = lead & 0x1F;
  } else if ((lead & 0xF0) == 0xE0) {
    extra = 2;
    cp = lead & 0x0F;
  } else if ((lead & 0xF8) == 0xF0) {
    extra = 3;
    cp = lead & 0x07;
  } else {
    ++i;
    return U'?';
  }
  if (i + static_cast<std::size_t>(extra) >= text.size()) {  // cut short
    ++i;
    return U'?';
  }
  for (int k = 1; k <= extra; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) {
      ++i;
      return U'?';
    }
    cp = (cp << 6) | (byte(i + k) & 0x3F);
  }
  i += static_cast<std::size_t>(extra) + 1;
  return cp;
}

int checked_size(int pixel_size) {
  if (pixel_size < 6 || pixel_size > 200)
    throw std::invalid_argument("text size " + std::to_string(pixel_size) + " px is not in 6..200");
  return pixel_size;
}

}  // namespace

TextRenderer::TextRenderer(const std::string& font_path) : face_(std::make_unique<Face>()) {
  if (FT_Init_FreeType(&face_->library) != 0) throw std::runtime_error("FreeType could not start");
  if (FT_New_Face(face_->library, font_path.c_str(), 0, &face_->face) != 0)
    throw std::runtime_error(font_path + ": cannot load this font (install fonts-dejavu-core, or give another .ttf)");
}

TextRenderer::~TextRenderer() = default;

double TextRenderer::draw(Canvas& canvas, double x, double y, std::string_view text, int pixel_size, Rgb colour) {
  FT_Face face = face_->face;
  if (face_->pixel_size != checked_size(pixel_size)) {
    FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(pixel_size));
    face_->pixel_size = pixel_size;
  }
  double pen = x;
  for (std::size_t i = 0; i < text.size();) {
    const char32_t cp = next_code_point(text, i);
    if (FT_Load_Char(face, cp, FT_LOAD_RENDER) != 0) continue;
    const FT_GlyphSlot g = face->glyph;
    const int left = static_cast<int>(std::lround(pen)) + g->bitmap_left;
    const int top = static_cast<int>(std::lround(y)) - g->bitmap_top;
    for (unsigned row = 0; row < g->bitmap.rows; ++row) {
      for (unsigned col = 0; col < g->bitmap.width; ++col) {
        const unsigned char coverage = g->bitmap.buffer[row * static_cast<unsigned>(g->bitmap.pitch) + col];
        canvas.blend(left + static_cast<int>(col), top + static_cast<int>(row), colour, coverage / 255.0);
      }
    }
    pen += static_cast<double>(g->advance.x) / 64.0;
  }
  return pen;
}

double TextRenderer::width(std::string_view text, int pixel_size) {
  FT_Face face = face_->face;
  if (face_->pixel_size != checked_size(pixel_size)) {
    FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(pixel_size));
    face_->pixel_size = pixel_size;
  }
  double advance = 0.0;
  for (std::size_t i = 0; i < text.size();) {
    const char32_t cp = next_code_point(text, i);
    if (FT_Load_Char(face, cp, FT_LOAD_DEFAULT) != 0) continue;
    advance += static_cast<double>(face->glyph->advance.x) / 64.0;
  }
  return advance;
}

}  // namespace kata::picture

#include "tools/picture/text.hpp"

#include <fontconfig/fontconfig.h>
#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

namespace kata::picture {

namespace {

std::string match_font(const char* family) {
  FcConfig* config = FcInitLoadConfigAndFonts();
  if (config == nullptr) return {};
  std::string path;
  if (FcPattern* pattern = FcNameParse(reinterpret_cast<const FcChar8*>(family))) {
    FcConfigSubstitute(config, pattern, FcMatchPattern);
    FcDefaultSubstitute(pattern);
    FcResult result = FcResultNoMatch;
    if (FcPattern* font = FcFontMatch(config, pattern, &result)) {
      FcChar8* file = nullptr;
      if (FcPatternGetString(font, FC_FILE, 0, &file) == FcResultMatch && file != nullptr) {
        path = reinterpret_cast<const char*>(file);
      }
      FcPatternDestroy(font);
    }
    FcPatternDestroy(pattern);
  }
  FcConfigDestroy(config);
  return path;
}

}  // namespace

const std::string& default_font_path() {
  static const std::string path = [] {
    std::string found = match_font("DejaVu Sans");
    return found.empty() ? std::string(kDefaultFontPath) : found;
  }();
  return path;
}

// A glyph as FreeType rendered it, kept: FreeType allocates every time it loads a
// glyph, and the display draws the same few characters for every packet.
struct RenderedGlyph {
  bool drawable = false;  // FreeType could load it (else it is skipped, no advance)
  int left = 0, top = 0;  // bitmap offset from the pen position and the baseline
  unsigned width = 0, rows = 0;
  double advance = 0.0;                 // pixels
  std::vector<unsigned char> coverage;  // rows x width, 0..255
};

struct TextRenderer::Face {
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  int pixel_size = 0;                                        // FreeType's current size
  std::map<std::pair<int, char32_t>, RenderedGlyph> glyphs;  // by (pixel size, code point)
  ~Face() {
    if (face != nullptr) FT_Done_Face(face);
    if (library != nullptr) FT_Done_FreeType(library);
  }

  RenderedGlyph render(int size, char32_t cp) {
    if (pixel_size != size) {
      FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(size));
      pixel_size = size;
    }
    RenderedGlyph g;
    if (FT_Load_Char(face, cp, FT_LOAD_RENDER) != 0) return g;
    const FT_GlyphSlot slot = face->glyph;
    g.drawable = true;
    g.left = slot->bitmap_left;
    g.top = slot->bitmap_top;
    g.width = slot->bitmap.width;
    g.rows = slot->bitmap.rows;
    g.advance = static_cast<double>(slot->advance.x) / 64.0;
    g.coverage.resize(static_cast<std::size_t>(g.width) * g.rows);
    for (unsigned row = 0; row < g.rows; ++row) {
      for (unsigned col = 0; col < g.width; ++col) {
        g.coverage[row * g.width + col] = slot->bitmap.buffer[row * static_cast<unsigned>(slot->bitmap.pitch) + col];
      }
    }
    return g;
  }

  // The glyph, rendered on first use; a size's first use renders all of printable
  // ASCII at once, so that text of digits and letters allocates only then.
  const RenderedGlyph& glyph(int size, char32_t cp) {
    auto found = glyphs.find({size, cp});
    if (found != glyphs.end()) return found->second;
    if (glyphs.lower_bound({size, 0}) == glyphs.lower_bound({size + 1, 0})) {
      for (char32_t ascii = 0x20; ascii < 0x7F; ++ascii) glyphs.emplace(std::pair{size, ascii}, render(size, ascii));
      found = glyphs.find({size, cp});
      if (found != glyphs.end()) return found->second;
    }
    return glyphs.emplace(std::pair{size, cp}, render(size, cp)).first->second;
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
  const int size = checked_size(pixel_size);
  double pen = x;
  for (std::size_t i = 0; i < text.size();) {
    const RenderedGlyph& g = face_->glyph(size, next_code_point(text, i));
    if (!g.drawable) continue;
    const int left = static_cast<int>(std::lround(pen)) + g.left;
    const int top = static_cast<int>(std::lround(y)) - g.top;
    for (unsigned row = 0; row < g.rows; ++row) {
      for (unsigned col = 0; col < g.width; ++col) {
        canvas.blend(left + static_cast<int>(col), top + static_cast<int>(row), colour,
                     g.coverage[row * g.width + col] / 255.0);
      }
    }
    pen += g.advance;
  }
  return pen;
}

double TextRenderer::width(std::string_view text, int pixel_size) {
  const int size = checked_size(pixel_size);
  double advance = 0.0;
  for (std::size_t i = 0; i < text.size();) {
    const RenderedGlyph& g = face_->glyph(size, next_code_point(text, i));
    if (g.drawable) advance += g.advance;
  }
  return advance;
}

}  // namespace kata::picture

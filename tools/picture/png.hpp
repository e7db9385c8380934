#pragma once
// PNG files of a Canvas, through libpng: 8-bit RGB, written atomically (a crash never
// leaves half an image), and read back (tests compare pictures pixel for pixel).
#include <string>

#include "tools/picture/canvas.hpp"

namespace kata::picture {

// Throws InputError naming the path when it cannot be written.
void write_png(const Canvas& canvas, const std::string& path);
// Reads any PNG libpng reads, as 8-bit RGB (alpha composed over white). Throws InputError naming the path and
// what is wrong (missing, not a PNG, truncated, too large).
Canvas read_png(const std::string& path);

}  // namespace kata::picture

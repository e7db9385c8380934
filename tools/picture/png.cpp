#include "tools/picture/png.hpp"

#include <png.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "engine/io/input_error.hpp"
#include "platform/linux/atomic_file.hpp"

namespace kata::picture {

// libpng's simplified API (png_image): no callbacks and no longjmp; a failure comes
// back as a return value with the message in image.message.

void write_png(const Canvas& canvas, const std::string& path) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(canvas.width());
  image.height = static_cast<png_uint_32>(canvas.height());
  image.format = PNG_FORMAT_RGB;
  png_alloc_size_t size = 0;
  const int stride = canvas.width() * 3;
  if (png_image_write_to_memory(&image, nullptr, &size, 0, canvas.rgb().data(), stride, nullptr) == 0)
    throw InputError(path, std::string("PNG encoding failed: ") + image.message);
  std::string encoded(size, '\0');
  if (png_image_write_to_memory(&image, encoded.data(), &size, 0, canvas.rgb().data(), stride, nullptr) == 0)
    throw InputError(path, std::string("PNG encoding failed: ") + image.message);
  encoded.resize(size);
  write_file_atomically(path, encoded);
}

Canvas read_png(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw InputError(path, std::string("cannot open (") + std::strerror(errno) + ")");
  const std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_memory(&image, bytes.data(), bytes.size()) == 0)
    throw InputError(path, std::string("not a readable PNG: ") + image.message);
  if (image.width == 0 || image.height == 0 || image.width > 16384 || image.height > 16384) {
    png_image_free(&image);
    throw InputError(path, "PNG of " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                               " pixels (kata reads 1..16384 a side)");
  }
  image.format = PNG_FORMAT_RGB;  // libpng converts (alpha composed on white below)
  Canvas canvas(static_cast<int>(image.width), static_cast<int>(image.height));
  std::vector<std::uint8_t> rgb(PNG_IMAGE_SIZE(image));
  png_color white{255, 255, 255};
  if (png_image_finish_read(&image, &white, rgb.data(), 0, nullptr) == 0)
    throw InputError(path, std::string("PNG decoding failed: ") + image.message);
  for (int y = 0; y < canvas.height(); ++y) {
    for (int x = 0; x < canvas.width(); ++x) {
      const std::size_t i = (static_cast<std::size_t>(y) * canvas.width() + x) * 3;
      canvas.fill_rect(x, y, 1, 1, Rgb{rgb[i], rgb[i + 1], rgb[i + 2]});
    }
  }
  return canvas;
}

}  // namespace kata::picture

#include "engine/io/input_error.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace kata {

namespace {
std::string compose(const std::string& file, InputError::Where where, std::size_t position,
                    const std::string& message) {
  switch (where) {
    case InputError::Where::kByte: return file + ": byte " + std::to_string(position) + ": " + message;
    case InputError::Where::kLine: return file + ":" + std::to_string(position) + ": " + message;
    case InputError::Where::kNone: break;
  }
  return file + ": " + message;
}
}  // namespace

InputError::InputError(const std::string& file, Where where, std::size_t position, const std::string& message)
    : std::runtime_error(compose(file, where, position, message)), file_(file), where_(where), position_(position) {}

InputError::InputError(const std::string& file, const std::string& message)
    : InputError(file, Where::kNone, 0, message) {}

InputError InputError::at_byte(const std::string& file, std::size_t offset, const std::string& message) {
  return InputError(file, Where::kByte, offset, message);
}

InputError InputError::at_line(const std::string& file, std::size_t line, const std::string& message) {
  return InputError(file, Where::kLine, line, message);
}

std::string read_file_bytes(const std::string& path, std::size_t max_bytes, std::string_view magic,
                            const char* not_what) {
  // A regular file only, its size judged before it is opened: a FIFO would block the
  // open (and the command) until someone writes, a directory has no size to read.
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (!error && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    const char* what = std::filesystem::is_directory(status) ? "a directory"
                       : std::filesystem::is_fifo(status)    ? "a FIFO"
                                                             : "not a regular file";
    throw InputError(path, std::string("is ") + what + "; kata reads regular files");
  }
  if (!error && std::filesystem::exists(status)) {
    const std::uintmax_t size = std::filesystem::file_size(path, error);
    if (!error && size > max_bytes) {
      throw InputError(path,
                       "file is " + std::to_string(size) + " bytes; kata reads at most " + std::to_string(max_bytes));
    }
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, std::string("cannot open: ") + std::strerror(errno));
  if (!magic.empty()) {
    std::string head(magic.size(), '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    if (in.gcount() != static_cast<std::streamsize>(head.size()) || head != magic) {
      throw InputError::at_byte(path, 0, not_what);
    }
    in.clear();
  }
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(path, "cannot determine the file size (not a regular file?)");
  if (static_cast<std::size_t>(size) > max_bytes) {
    throw InputError(path,
                     "file is " + std::to_string(size) + " bytes; kata reads at most " + std::to_string(max_bytes));
  }
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.seekg(0, std::ios::beg);
  if (size > 0 && !in.read(bytes.data(), size)) throw InputError(path, "read failed");
  return bytes;
}

std::string number_text(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

}  // namespace kata

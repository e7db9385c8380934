#pragma once
// The one error every file reader throws: what went wrong, in which file, and where
// (a byte offset for binary formats, a line for text). Its what() is the one-line
// message the command line prints. Readers run before any loop starts, so an
// exception is the right tool here; the frame path never sees one.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace kata {

class InputError : public std::runtime_error {
 public:
  enum class Where { kNone, kByte, kLine };

  InputError(const std::string& file, const std::string& message);
  static InputError at_byte(const std::string& file, std::size_t offset, const std::string& message);
  static InputError at_line(const std::string& file, std::size_t line, const std::string& message);

  const std::string& file() const { return file_; }
  Where where() const { return where_; }
  std::size_t position() const { return position_; }  // byte offset or 1-based line

 private:
  InputError(const std::string& file, Where where, std::size_t position, const std::string& message);
  std::string file_;
  Where where_;
  std::size_t position_;
};

// Reads a whole file into memory, refusing files larger than max_bytes (a reader that
// trusts a hostile size could otherwise be made to allocate without bound), and
// anything but a regular file. With `magic`, a file that does not start with it is
// refused (`not_what` says what it is not) after reading only that many bytes: a large
// file of another kind is never read whole.
std::string read_file_bytes(const std::string& path, std::size_t max_bytes, std::string_view magic = {},
                            const char* not_what = "");

// A number as a message shows it: the shortest of fixed or exponent notation, no
// trailing zeros ("%g": 0.5, 120, 1e+06), as the printf reports print it, for the
// messages built as strings (readers' and option checks' errors), so that one value
// reads the same in both.
std::string number_text(double value);

// Upper bound of any input file kata reads: 1 GiB.
inline constexpr std::size_t kMaxInputFileBytes = std::size_t{1} << 30;

}  // namespace kata

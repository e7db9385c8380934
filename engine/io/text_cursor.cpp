#include "engine/io/text_cursor.hpp"

#include <cctype>
#include <charconv>

#include "engine/io/input_error.hpp"

namespace kata {

bool TextCursor::next_line() {
  if (next_ >= text_.size()) return false;
  const std::size_t end = text_.find('\n', next_);
  const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
  line_ = text_.substr(next_, stop - next_);
  if (!line_.empty() && line_.back() == '\r') line_.remove_suffix(1);
  next_ = stop == text_.size() ? stop : stop + 1;
  ++line_number_;
  return true;
}

bool TextCursor::next_content_line(char comment) {
  while (next_line()) {
    const std::string_view t = trim(line_);
    if (!t.empty() && t.front() != comment) return true;
  }
  return false;
}

void TextCursor::fail(const std::string& message) const { throw InputError::at_line(file_, line_number_, message); }

double TextCursor::to_double(std::string_view token, const char* what) const {
  double value = 0.0;
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (first != last && *first == '+') ++first;  // from_chars rejects a leading '+'
  const auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec != std::errc() || ptr != last || token.empty()) {
    fail(std::string("expected a number for ") + what + ", found '" + std::string(token.substr(0, 40)) + "'");
  }
  return value;
}

long long TextCursor::to_integer(std::string_view token, const char* what) const {
  long long value = 0;
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (first != last && *first == '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec != std::errc() || ptr != last || token.empty()) {
    fail(std::string("expected an integer for ") + what + ", found '" + std::string(token.substr(0, 40)) + "'");
  }
  return value;
}

std::vector<std::string_view> split_tokens(std::string_view s, std::string_view delimiters) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    const std::size_t start = s.find_first_not_of(delimiters, i);
    if (start == std::string_view::npos) break;
    const std::size_t stop = s.find_first_of(delimiters, start);
    const std::size_t end = stop == std::string_view::npos ? s.size() : stop;
    out.push_back(s.substr(start, end - start));
    i = end;
  }
  return out;
}

std::vector<std::string_view> split_fields(std::string_view s, char delimiter) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t stop = s.find(delimiter, start);
    if (stop == std::string_view::npos) {
      out.push_back(s.substr(start));
      return out;
    }
    out.push_back(s.substr(start, stop - start));
    start = stop + 1;
  }
}

std::string_view trim(std::string_view s) {
  const auto is_space = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

std::string to_lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace kata

#pragma once
// The kinds of source, sink and status destination `kata run` opens ("KIND:REST" specs), in one registry
// that the command line's validators (tools/cli/cmd_run) and the factories
// (tools/run/engine_runtime) both read, so a kind accepted by one is opened by the
// other and both describe the same forms in their errors.
#include <array>
#include <exception>
#include <span>
#include <string>
#include <string_view>
#include <utility>

namespace kata::cli {

struct LinkKind {
  std::string_view name;  // before the first ':'
  std::string_view form;  // the whole spec, as --help and the errors show it
};

inline constexpr std::array kSourceKinds{
    LinkKind{"replay", "replay:FILE"},
    LinkKind{"udp", "udp:[ADDR:]PORT"},
    LinkKind{"reactor", "reactor[:VID:PID]"},
    LinkKind{"natnet", "natnet:SERVER[:COMMAND_PORT]"},
};
inline constexpr std::array kSinkKinds{
    LinkKind{"udp", "udp:HOST:PORT"},
    LinkKind{"serial", "serial:DEVICE[@BAUD]"},
    LinkKind{"osc", "osc:HOST:PORT"},
    LinkKind{"ws", "ws:[ADDR:]PORT"},
};
// Where the status line goes (--status); stderr and journal are whole specs.
inline constexpr std::array kStatusKinds{
    LinkKind{"stderr", "stderr"},
    LinkKind{"journal", "journal"},
    LinkKind{"udp", "udp:HOST:PORT"},
};

// "KIND:REST" -> {KIND, REST}; "KIND" -> {KIND, ""}.
inline std::pair<std::string, std::string> split_kind(const std::string& spec) {
  const auto colon = spec.find(':');
  if (colon == std::string::npos) return {spec, ""};
  return {spec.substr(0, colon), spec.substr(colon + 1)};
}

// "replay:FILE, udp:[ADDR:]PORT or reactor[:VID:PID]".
inline std::string kind_forms(std::span<const LinkKind> kinds) {
  std::string text;
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    if (i > 0) text += i + 1 == kinds.size() ? " or " : ", ";
    text += kinds[i].form;
  }
  return text;
}

// What a parser of a spec's part says is wrong with `text` (net::parse_* throw
// std::invalid_argument, parse_gpio_spec GpioError, each naming the problem; none opens
// anything); "" when it parses.
template <typename Parse>
std::string parse_problem(const std::string& text, Parse parse) {
  try {
    parse(text);
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

inline bool is_kind(std::span<const LinkKind> kinds, std::string_view name) {
  for (const LinkKind& kind : kinds) {
    if (kind.name == name) return true;
  }
  return false;
}

}  // namespace kata::cli

// kata: the command line, and the composition root that wires the engine's pieces.
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "tools/bench/run_record.hpp"
#include "tools/cli/commands.hpp"
#if KATA_WITH_GPIO
#include "hal/gpio/libgpiod_gpio.hpp"
#endif

namespace kata::cli {

namespace {
std::string& started_command_line() {
  static std::string line;
  return line;
}
}  // namespace

void set_command_line(std::string line) { started_command_line() = std::move(line); }
const std::string& command_line() { return started_command_line(); }

// The first word that is not an option, when no command has that name: `kata nosuch`.
int usage_error(const CLI::App& app, int argc, char** argv, const std::string& what) {
  std::string command, commands;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    commands += (commands.empty() ? "" : ", ") + sub->get_name();
  }
  for (int i = 1; i < argc; ++i) {
    if (argv[i][0] == '-') continue;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
      known |= sub->get_name() == argv[i];
    if (!known && command.empty() && i == 1) {
      std::fprintf(stderr, "kata: error: unknown command '%s' (commands: %s)\nRun 'kata --help' for usage.\n", argv[i],
                   commands.c_str());
      return 2;
    }
    if (known && command.empty()) command = argv[i];
  }
  std::fprintf(stderr, "kata: error: %s\nRun 'kata %s%s--help' for usage.\n", what.c_str(), command.c_str(),
               command.empty() ? "" : " ");
  return 2;
}

}  // namespace kata::cli

int main(int argc, char** argv) {
  kata::cli::set_command_line(kata::shell_command_line(argc, argv));
  CLI::App app{
      "kata: shows an expert actor's version of a user's motion, recognised from a few live markers.\n"
      "Run `kata demo` to see the main job on data kata generates itself; `kata COMMAND --help` for each command."};
  app.require_subcommand(1);
  // The first line is the version (help2man reads it); then the optional adapters'
  // libraries as loaded, which an installer on another distribution needs to know.
#if KATA_WITH_GPIO
  const std::string gpio = kata::LibgpiodGpio::api();
#else
  const std::string gpio = "not built (no libgpiod)";
#endif
  app.set_version_flag("--version", std::string("kata ") + KATA_VERSION + "\n--gpio: " + gpio);
  kata::cli::add_demo_command(app);
  kata::cli::add_inspect_command(app);
  kata::cli::add_convert_command(app);
  kata::cli::add_synth_command(app);
  kata::cli::add_segment_command(app);
  kata::cli::add_train_command(app);
  kata::cli::add_eval_command(app);
  kata::cli::add_run_command(app);
  kata::cli::add_record_command(app);
  kata::cli::add_send_command(app);
  kata::cli::add_bench_command(app);
  kata::cli::add_render_command(app);
  kata::cli::add_control_command(app);
  kata::cli::add_display_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // A usage error (README, "Exit status"): 2, the message and where to look.
    return kata::cli::usage_error(app, argc, argv, e.what());
  } catch (const std::runtime_error& e) {
    // Bad data: a file that does not parse (InputError), recordings that cannot be
    // aligned or trained, a file that cannot be written.
    std::fprintf(stderr, "kata: error: %s\n", e.what());
    return 1;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "kata: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "kata: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}

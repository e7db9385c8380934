// kata: the command line, and the composition root that wires the engine's pieces.
#include <cstdio>
#include <exception>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "tools/kata/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "kata: shows an expert actor's version of a user's motion, recognised from a few live markers.\n"
      "Run `kata demo` to see the main job on data kata generates itself; `kata COMMAND --help` for each command."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "kata 0.1.0");
  kata::cli::add_demo_command(app);
  kata::cli::add_inspect_command(app);
  kata::cli::add_convert_command(app);
  kata::cli::add_synth_command(app);
  kata::cli::add_segment_command(app);
  kata::cli::add_train_command(app);
  kata::cli::add_eval_command(app);
  kata::cli::add_run_command(app);
  kata::cli::add_bench_command(app);
  kata::cli::add_render_command(app);
  kata::cli::add_control_command(app);
  kata::cli::add_display_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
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

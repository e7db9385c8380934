#pragma once
// The frame step's options that every command running it offline shares (`kata eval`,
// `kata render`): the recogniser and retrieval rule and their parameters, and the
// body-size scale, registered once so that they mean the same everywhere.
#include <string>

#include <CLI/CLI.hpp>

#include "tools/eval/eval_run.hpp"

namespace kata::cli {

struct StepChoice {
  std::string recogniser = "smoothed";
  std::string retriever = "predicted";
  // Writes the chosen kinds into params.selected (after parsing; the names are checked).
  void apply(EvalParams& params) const;
};

// Registers --recogniser, --retriever, --candidates, --dp-lag, --smoothed-memory,
// --smoothed-margin, --smoothed-velocity-horizon, --no-pattern-floor and --scale; recogniser_use and
// retriever_use say what the choice is for in this command ("of the --out rows").
void add_step_options(CLI::App& command, StepChoice& choice, EvalParams& params, const std::string& recogniser_use,
                      const std::string& retriever_use);

}  // namespace kata::cli

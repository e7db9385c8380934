#include "tools/cli/step_options.hpp"
#include "tools/cli/option_checks.hpp"

#include <map>

namespace kata::cli {

namespace {
const std::map<std::string, RecogniserKind>& recognisers() {
  static const std::map<std::string, RecogniserKind> names{{"instant", RecogniserKind::kInstant},
                                                           {"one_pass_dp", RecogniserKind::kOnePassDp},
                                                           {"smoothed", RecogniserKind::kSmoothed}};
  return names;
}
const std::map<std::string, RetrieverKind>& retrievers() {
  static const std::map<std::string, RetrieverKind> names{
      {"nearest", RetrieverKind::kNearest}, {"pq", RetrieverKind::kPq}, {"predicted", RetrieverKind::kPredicted}};
  return names;
}
}  // namespace

void StepChoice::apply(EvalParams& params) const {
  params.selected.recogniser.kind = recognisers().at(recogniser);
  params.selected.retriever.kind = retrievers().at(retriever);
}

void add_step_options(CLI::App& command, StepChoice& choice, EvalParams& params, const std::string& recogniser_use,
                      const std::string& retriever_use) {
  command
      .add_option("--recogniser", choice.recogniser,
                  "recogniser " + recogniser_use + ": instant, one_pass_dp or smoothed")
      ->check(CLI::IsMember(recognisers()))
      ->capture_default_str();
  command.add_option("--retriever", choice.retriever, "retrieval rule " + retriever_use + ": nearest, pq or predicted")
      ->check(CLI::IsMember(retrievers()))
      ->capture_default_str();
  command
      .add_option("--candidates", params.selected.retriever.candidates,
                  "n, the nearest frames by index the pq and predicted rules weigh")
      ->capture_default_str()
      ->check(number_in(1, 32));  // the retrievers' kMaxCandidates
  command
      .add_option("--dp-lag-frames,--dp-lag", params.selected.recogniser.one_pass_dp_lag,
                  "frames between the input and One Pass DP's trace-back decision")
      ->capture_default_str()
      ->check(number_in(0, 60));
  command
      .add_option("--smoothed-memory", params.selected.recogniser.smoothed_memory,
                  "smoothed recogniser: the weight in [0, 1) of the past in each primitive's cost")
      ->capture_default_str()
      ->check(number_in(0.0, 0.999));
  command
      .add_option("--smoothed-margin-mm,--smoothed-margin", params.selected.recogniser.smoothed_switch_margin_mm,
                  "smoothed recogniser: how far (mm) another motion's cost must undercut the current one's "
                  "before the recognised motion changes")
      ->capture_default_str()
      ->check(number_in(0.0, 1000.0));
  command
      .add_option("--smoothed-velocity-horizon-s,--smoothed-velocity-horizon",
                  params.selected.recogniser.smoothed_velocity_horizon_s,
                  "smoothed recogniser: the primitive within the recognised motion is chosen on pose and "
                  "velocity, the velocity difference counted as the pose difference it makes over this many "
                  "seconds (0: pose only)")
      ->capture_default_str()
      ->check(number_in(0.0, 10.0));
  command.add_flag_callback(
      "--no-pattern-floor", [&params] { params.selected.pattern_floor = false; },
      "retrieve inside a primitive by the regression alone, as the paper does: without the recogniser's matched "
      "pattern frame as a floor under the actor frame and a limit on how fast the actor runs ahead of it (kata's, on "
      "by default; docs/method.md section 7, 'The pattern as a floor')");
  command
      .add_option("--scale", params.coordinate_scale,
                  "body-size factor applied to the root-relative coordinates (the tables' body size / the user's); "
                  "by default the engine's calibration measures it on the first second of the input")
      ->check(number_in(0.1, 10.0));
}

}  // namespace kata::cli

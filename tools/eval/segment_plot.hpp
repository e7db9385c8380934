#pragma once
// The paper's Figure 5 for one recording: group speeds over time, the bell waveforms
// that survived MDPP, and the split points.
#include <string>

#include "engine/method/segmentation.hpp"

namespace kata::cli {

void write_segment_plot(const Segmentation& seg, const std::string& title, const std::string& path);

}  // namespace kata::cli

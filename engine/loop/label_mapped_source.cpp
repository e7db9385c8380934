#include "engine/loop/label_mapped_source.hpp"

#include <stdexcept>

namespace kata {

LabelMappedSource::LabelMappedSource(MocapSource& inner, const std::vector<std::string>& labels,
                                     const std::string& source_name)
    : inner_(inner) {
  if (labels.empty() || labels.size() > kMaxMarkers) {
    throw std::invalid_argument(source_name + ": " + std::to_string(labels.size()) + " markers requested (1.." +
                                std::to_string(kMaxMarkers) + ")");
  }
  const MarkerLayout& have = inner.layout();
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const int at = have.find(labels[i]);
    if (at < 0) {
      std::string list;
      for (const auto& l : have.labels) list += (list.empty() ? "" : ", ") + l;
      throw std::invalid_argument(source_name + ": marker '" + labels[i] +
                                  "' (wanted by the tables) is not among its " + std::to_string(have.count()) +
                                  " markers: " + list);
    }
    for (std::size_t earlier = 0; earlier < i; ++earlier) {
      if (from_[earlier] == at) {
        throw std::invalid_argument(source_name + ": markers '" + labels[earlier] + "' and '" + labels[i] +
                                    "' would both be read from '" + have.labels[static_cast<std::size_t>(at)] + "'");
      }
    }
    from_[i] = static_cast<std::uint16_t>(at);
  }
  layout_.labels = labels;
  identity_ = have.labels == labels;
}

SourceStatus LabelMappedSource::next_frame(Frame& out, std::int64_t timeout_ns) noexcept {
  if (identity_) return inner_.next_frame(out, timeout_ns);
  const SourceStatus status = inner_.next_frame(scratch_, timeout_ns);
  if (status != SourceStatus::kFrame) return status;
  const std::size_t n = layout_.count();
  out.valid.reset();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint16_t j = from_[i];
    // A marker beyond what the inner frame carries is occluded, not garbage.
    const bool ok = j < scratch_.marker_count && scratch_.valid[j];
    out.position_mm[i] = ok ? scratch_.position_mm[j] : Vec3f::Zero();
    out.valid[i] = ok;
  }
  out.marker_count = static_cast<std::uint16_t>(n);
  out.capture_time_ns = scratch_.capture_time_ns;
  out.sequence = scratch_.sequence;
  return status;
}

}  // namespace kata

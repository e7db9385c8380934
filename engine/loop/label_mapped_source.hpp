#pragma once
// A MocapSource that presents another source's frames with the markers the caller asks
// for, by label and in the caller's order (the tables' user markers): for a live device
// whose own layout is larger or ordered differently (the ReActor's 30 markers). The
// index map is computed at construction; next_frame() copies the wanted markers out of
// the inner frame: no allocation, no exception, no lock. Threads: as the inner source.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/frame.hpp"
#include "engine/ports/mocap_source.hpp"

namespace kata {

class LabelMappedSource final : public MocapSource {
 public:
  // inner must outlive this. Throws std::invalid_argument naming `source_name`, a label
  // the inner layout lacks (and the labels it has), or an empty / oversized label list.
  LabelMappedSource(MocapSource& inner, const std::vector<std::string>& labels, const std::string& source_name);

  const MarkerLayout& layout() const noexcept override { return layout_; }
  SourceStatus next_frame(Frame& out, std::int64_t timeout_ns) noexcept override;
  SourceCounters counters() const noexcept override { return inner_.counters(); }
  double rate_hz() const noexcept override { return inner_.rate_hz(); }
  const char* waiting_for() const noexcept override { return inner_.waiting_for(); }

  // True when the mapping is the identity (the inner layout is exactly `labels`).
  bool identity() const noexcept { return identity_; }

 private:
  MocapSource& inner_;
  MarkerLayout layout_;
  std::array<std::uint16_t, kMaxMarkers> from_{};  // from_[i] = inner index of marker i
  bool identity_ = false;
  Frame scratch_{};
};

}  // namespace kata

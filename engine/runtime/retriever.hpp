#pragma once
// Frame retrieval (method section 7): from the objective estimate y^ inside a primitive,
// which actor frame to show. Stateful (continuity with the frame shown before), sized
// once from the tables, stepped without allocating.
#include <cstdint>
#include <memory>
#include <string_view>

#include "engine/tables/tables.hpp"

namespace kata {

struct Retrieval {
  std::uint32_t actor_frame = 0;  // absolute frame of the motion's actor recording
  float score = 0.0f;             // the rule's score of that frame (lower is better)
};

class Retriever {
 public:
  virtual ~Retriever() = default;
  virtual std::string_view name() const = 0;
  virtual void reset() noexcept = 0;
  // The actor frame for estimate y (mm) inside primitive `primitive` of motion `motion`.
  // noexcept, no allocation. y is finite.
  virtual Retrieval retrieve(std::uint16_t motion, std::uint16_t primitive, double y) noexcept = 0;
};

enum class RetrieverKind {
  kNearest,    // the earlier method: the frame whose objective is nearest y^
  kPq,         // the paper's equation 1: P (estimate) + Q (continuity), standardised over n candidates
  kPredicted,  // kata's: P/Q with continuity measured against where the motion would be one step on
               // (the previous frame advanced by the estimate's smoothed speed, actor frames per
               // step, clamped to the primitive; docs/runtime.md "Retrieval")
};

struct RetrieverParams {
  RetrieverKind kind = RetrieverKind::kPredicted;
  int candidates = 5;  // n, the nearest frames by index considered by kPq and kPredicted
};

// tables must have passed validate_tables and outlive the retriever. Allocates (load time).
std::unique_ptr<Retriever> make_retriever(const Tables& tables, const RetrieverParams& params);

std::string_view to_string(RetrieverKind kind);

}  // namespace kata

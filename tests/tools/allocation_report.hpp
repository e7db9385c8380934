#pragma once
// The allocation count kata eval and kata bench report in their JSON: exactly 0 (the
// engine's rule: nothing allocated on the frame path once running), or null in a
// sanitizer build, where the sanitizer owns malloc and kata cannot count.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "engine/core/build_info.hpp"

namespace kata::test {

inline void expect_no_allocations(const nlohmann::json& allocations) {
#if KATA_SANITIZED_BUILD
  EXPECT_TRUE(allocations.is_null()) << allocations;
#else
  EXPECT_EQ(allocations, 0) << "kata reported allocations on the frame path";
#endif
}

}  // namespace kata::test

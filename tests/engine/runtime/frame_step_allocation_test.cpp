// Proof that the frame step never touches the heap once built: this binary replaces
// every form of global operator new/delete and, with glibc, malloc/calloc/realloc/free
// and the aligned allocators, counts the calls made while a step loop runs, and asserts
// exactly zero. It is a binary of its own because the replacement is process-wide.
#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <vector>

#include "engine/core/build_info.hpp"
#include "engine/runtime/frame_step.hpp"
#include "engine/runtime/move_detector.hpp"
#include "tests/engine/runtime/step_tables.hpp"

namespace {

// Counting is armed only around the loops measured (gtest itself allocates freely).
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};

void note_allocation() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

// ---- C allocator (glibc exports its implementation under __libc_*). Sanitizers bring
// their own malloc; there only operator new is counted.
#if defined(__GLIBC__) && !KATA_SANITIZED_BUILD
#define KATA_COUNT_MALLOC 1
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) noexcept {
  note_allocation();
  return __libc_malloc(n);
}
void* calloc(std::size_t count, std::size_t n) noexcept {
  note_allocation();
  return __libc_calloc(count, n);
}
void* realloc(void* p, std::size_t n) noexcept {
  note_allocation();
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) noexcept {
  note_allocation();
  return __libc_memalign(alignment, n);
}
void* memalign(std::size_t alignment, std::size_t n) noexcept {
  note_allocation();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) noexcept {
  note_allocation();
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void free(void* p) noexcept { __libc_free(p); }
}
namespace {
// operator new counts its own call: it takes memory from beneath the counted malloc.
void* raw_malloc(std::size_t n) { return __libc_malloc(n); }
void* raw_aligned_alloc(std::size_t alignment, std::size_t n) { return __libc_memalign(alignment, n); }
}  // namespace
#else
#define KATA_COUNT_MALLOC 0
namespace {
void* raw_malloc(std::size_t n) { return std::malloc(n); }
void* raw_aligned_alloc(std::size_t alignment, std::size_t n) { return std::aligned_alloc(alignment, n); }
}  // namespace
#endif

// ---- Every replaceable global operator new and delete.
namespace {
void* counted_new(std::size_t n) {
  note_allocation();
  void* p = raw_malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* counted_aligned_new(std::size_t n, std::align_val_t alignment) {
  note_allocation();
  const auto a = static_cast<std::size_t>(alignment);
  void* p = raw_aligned_alloc(a, ((n == 0 ? 1 : n) + a - 1) / a * a);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return counted_new(n); }
void* operator new[](std::size_t n) { return counted_new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  note_allocation();
  return raw_malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  note_allocation();
  return raw_malloc(n == 0 ? 1 : n);
}
void* operator new(std::size_t n, std::align_val_t a) { return counted_aligned_new(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted_aligned_new(n, a); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  try {
    return counted_aligned_new(n, a);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  try {
    return counted_aligned_new(n, a);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

namespace kata {
namespace {

using test::StepTablesShape;

// Counts the allocations made by f.
template <class F>
long allocations_during(F&& f) {
  g_allocations = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_allocations.load();
}

TEST(AllocationCounter, SeesEveryKindOfAllocation) {
  EXPECT_EQ(allocations_during([] { delete new int(1); }), 1);
  EXPECT_EQ(allocations_during([] { delete[] new double[8]; }), 1);
  EXPECT_EQ(allocations_during([] { std::vector<int> v(100); }), 1);
  struct alignas(64) Wide {
    float v[16];
  };
  EXPECT_EQ(allocations_during([] { delete new Wide; }), 1);
  if (KATA_COUNT_MALLOC) {
    EXPECT_EQ(allocations_during([] {
                void* volatile p = std::malloc(10);
                p = std::realloc(p, 1000);
                std::free(p);
                void* volatile q = std::calloc(4, 4);
                std::free(q);
              }),
              3);
  }
}

// The inputs of the loop, made before counting: clean frames walking through every
// primitive, frames with one or several selected markers occluded or NaN, frames with
// every marker invalid, without a root, and of the wrong marker count.
std::vector<Frame> step_inputs(const StepTablesShape& shape, std::size_t count) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<float> noise(0.0f, 5.0f);
  std::vector<Frame> frames;
  frames.reserve(count);
  std::size_t m = 0, p = 0;
  double s = 0;
  for (std::size_t i = 0; i < count; ++i) {
    s += 0.03;
    if (s > 1.0) {
      s = 0;
      p = (p + 1) % shape.primitives;
      if (p == 0) m = (m + 1) % shape.motions;
    }
    Frame f = test::step_user_frame(shape, m, p, s);
    f.capture_time_ns = static_cast<std::int64_t>(i) * 33'333'333;
    for (std::size_t u = 0; u < shape.markers; ++u) {
      f.set_marker(u, f.position_mm[u] + Vec3f(noise(rng), noise(rng), noise(rng)));
    }
    const double r = uniform(rng);
    if (r < 0.15) {
      f.valid[1 + i % shape.variables] = false;  // one selected marker occluded
    } else if (r < 0.25) {
      f.set_marker(1 + (i + 1) % shape.variables, Vec3f::Constant(std::numeric_limits<float>::quiet_NaN()));
      f.set_marker(shape.markers - 1, Vec3f(std::numeric_limits<float>::infinity(), 0.0f, 0.0f));
    } else if (r < 0.28) {
      for (std::size_t v = 1; v <= shape.variables; ++v) f.valid[v] = false;  // every selected marker
    } else if (r < 0.31) {
      f.valid.reset();  // every marker invalid
    } else if (r < 0.33) {
      f.valid[0] = false;  // no root
    } else if (r < 0.34) {
      f.marker_count = static_cast<std::uint16_t>(shape.markers - 1);
    }
    frames.push_back(f);
  }
  return frames;
}

TEST(FrameStepAllocations, ExactlyZeroOverOneHundredThousandStepsOfEveryRecogniserAndRetriever) {
  StepTablesShape shape;
  // Small tables: the loop is 900,000 steps in a Debug build. Their size changes how
  // long a step takes, not whether it allocates (every buffer is sized at load).
  shape.motions = 2;
  shape.primitives = 2;
  shape.frames = 10;
  shape.markers = 6;
  shape.variables = 3;
  const Tables t = test::step_tables(shape);
  ASSERT_EQ(validate_tables(t), "");
  constexpr std::size_t kSteps = 100000;
  const std::vector<Frame> frames = step_inputs(shape, kSteps);
  std::size_t combinations = 0;
  for (RecogniserKind recogniser : {RecogniserKind::kInstant, RecogniserKind::kOnePassDp, RecogniserKind::kSmoothed}) {
    for (RetrieverKind retriever : {RetrieverKind::kNearest, RetrieverKind::kPq, RetrieverKind::kPredicted}) {
      FrameStepParams params;
      params.recogniser.kind = recogniser;
      params.retriever.kind = retriever;
      FrameStep step(t, params);  // allocates: load time
      step.set_coordinate_scale(1.0);
      MoveDetector detector(t);   // so does the move detector
      std::vector<PoseOutput> outputs(kSteps);
      std::size_t events = 0;
      const long allocations = allocations_during([&] {
        MoveEvent event;
        for (std::size_t i = 0; i < kSteps; ++i) {
          outputs[i] = step.step(frames[i]);
          detector.observe(outputs[i], frames[i]);
          while (detector.next_event(event)) ++events;
          if (i == kSteps / 2) {  // a new user mid-way: still no allocation
            step.reset();
            detector.reset();
          }
        }
        detector.rebind(t);
      });
      EXPECT_EQ(allocations, 0) << to_string(recogniser) << " x " << to_string(retriever);
      EXPECT_GT(events, kSteps / 100) << to_string(recogniser) << " x " << to_string(retriever);
      // The loop did real work: each kind of output occurred.
      std::size_t valid = 0, degraded = 0, no_input = 0;
      for (const PoseOutput& o : outputs) {
        valid += (o.flags & kPoseValid) != 0;
        degraded += (o.flags & kPoseDegraded) != 0;
        no_input += (o.flags & kPoseNoInput) != 0;
      }
      EXPECT_GT(valid, kSteps / 2) << to_string(recogniser) << " x " << to_string(retriever);
      EXPECT_GT(degraded, kSteps / 10);
      EXPECT_GT(no_input, kSteps / 20);
      ++combinations;
    }
  }
  EXPECT_EQ(combinations, 9u);
}

}  // namespace
}  // namespace kata

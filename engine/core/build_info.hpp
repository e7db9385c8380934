#pragma once
// Facts about how this binary was built that change what it can promise at run time.
//
// KATA_SANITIZED_BUILD is 1 in an AddressSanitizer, ThreadSanitizer or
// MemorySanitizer build (GCC's __SANITIZE_*__ or clang's __has_feature), else 0. Such a
// runtime owns malloc and its shadow memory, so there kata neither interposes malloc to
// count allocations nor locks memory; the code that would say "0 allocations" or
// "memory locked" says instead that it could not look. A macro, not only a constant,
// because the malloc interposition must be left out of the translation unit entirely.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define KATA_SANITIZED_BUILD 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define KATA_SANITIZED_BUILD 1
#endif
#endif
#ifndef KATA_SANITIZED_BUILD
#define KATA_SANITIZED_BUILD 0
#endif

namespace kata {
inline constexpr bool kSanitizedBuild = KATA_SANITIZED_BUILD != 0;
}  // namespace kata

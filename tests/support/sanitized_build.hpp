#pragma once
// Whether this test binary is built with AddressSanitizer (TIMERIG_SANITIZE, GCC and clang).
//
// There a whole simulated procedure runs 10-40x slower (unoptimised, every access checked). A test
// that repeats one over many seeds for its statistics runs one or two seeds there: the sanitizer
// run looks for memory and undefined-behaviour errors, which a seed finds as well as eight, while
// the accuracy and coverage asserted over all seeds are the normal build's to check.

namespace timerig::test {

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kSanitizedBuild = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kSanitizedBuild = true;
#else
inline constexpr bool kSanitizedBuild = false;
#endif
#else
inline constexpr bool kSanitizedBuild = false;
#endif

/// `full` seeds in a normal build, `sanitized` under the sanitizers.
constexpr int seeds_for_build(int full, int sanitized) { return kSanitizedBuild ? sanitized : full; }

}  // namespace timerig::test

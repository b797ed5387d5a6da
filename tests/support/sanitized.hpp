#pragma once
// Whether this test binary is built with AddressSanitizer (the asan preset). A few long cases
// run a shorter trajectory there: the release suite checks the full one bit for bit, and the
// sanitizer needs each code path run, not run for long. Each such case says how its sanitized
// variant differs and why it still reaches the same code.

namespace av::test {

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool sanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool sanitized = true;
#else
inline constexpr bool sanitized = false;
#endif
#else
inline constexpr bool sanitized = false;
#endif

} // namespace av::test

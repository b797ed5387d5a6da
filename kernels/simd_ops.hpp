#pragma once
/// \file
/// The few lane-wise operations the contact formulas need, overloaded for `double` (the scalar
/// reference) and for `xsimd::batch<double, Arch>`, so one formula serves both.
#include <algorithm>
#include <cmath>

#include <xsimd/xsimd.hpp>

/// Forces the lane accessors into the slot loops: with every combination of law parts
/// instantiated in one translation unit, GCC's inliner otherwise outlines the per-lane gathers
/// (measured: the linear pass 9% slower on one thread).
#define AV_KERN_INLINE [[gnu::always_inline]] inline

namespace av::kern {

inline double choose(bool c, double a, double b) {
  return c ? a : b;
}
inline double vsqrt(double a) {
  return std::sqrt(a);
}
inline double vabs(double a) {
  return std::abs(a);
}
inline double vmax(double a, double b) {
  return std::max(a, b);
}
inline double vcopysign(double mag, double sgn) {
  return std::copysign(mag, sgn);
}
inline double as_value(bool c) {
  return c ? 1.0 : 0.0;
}

template <class A>
xsimd::batch<double, A> choose(const xsimd::batch_bool<double, A>& c,
                               const xsimd::batch<double, A>& a, const xsimd::batch<double, A>& b) {
  return xsimd::select(c, a, b);
}
template <class A> xsimd::batch<double, A> vsqrt(const xsimd::batch<double, A>& a) {
  return xsimd::sqrt(a);
}
template <class A> xsimd::batch<double, A> vabs(const xsimd::batch<double, A>& a) {
  return xsimd::abs(a);
}
template <class A>
xsimd::batch<double, A> vmax(const xsimd::batch<double, A>& a, const xsimd::batch<double, A>& b) {
  return xsimd::max(a, b);
}
template <class A>
xsimd::batch<double, A> vcopysign(const xsimd::batch<double, A>& mag,
                                  const xsimd::batch<double, A>& sgn) {
  return xsimd::copysign(mag, sgn);
}
template <class A> xsimd::batch<double, A> as_value(const xsimd::batch_bool<double, A>& c) {
  return xsimd::select(c, xsimd::batch<double, A>(1.0), xsimd::batch<double, A>(0.0));
}

} // namespace av::kern

#pragma once
/// \file
/// The member count of an aggregate, for field lists that must name every member: the
/// checkpoint's (engine/checkpoint.cpp) and the analysis results' (analysis/result_fields.hpp)
/// static_assert against it, so a member added to a struct cannot be left out silently.
#include <cstddef>
#include <utility>

namespace av {

namespace detail {
struct AnyField {
  template <class T> operator T() const; // never defined: only used in unevaluated contexts
};
template <class T, std::size_t... I> constexpr bool brace_initializable(std::index_sequence<I...>) {
  return requires {
    T{(static_cast<void>(I), AnyField{})...};
  };
}
} // namespace detail

/// Number of members of an aggregate (a struct without constructors): the largest n for which
/// T{x1, ..., xn} compiles.
template <class T, std::size_t N = 0> constexpr std::size_t aggregate_fields() {
  if constexpr (detail::brace_initializable<T>(std::make_index_sequence<N + 1>{}))
    return aggregate_fields<T, N + 1>();
  else
    return N;
}

} // namespace av

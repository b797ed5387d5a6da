#pragma once
/// \file
/// Definitions of the contact passes, included only by the translation units that instantiate
/// them (kernels/contact_kernels.cpp for the scalar reference, kernels/isa/*.cpp per instruction
/// set). One slot body serves both widths: `Lanes` says how a lane group is loaded and stored
/// (plain loads for double, gathers for batches); the arithmetic is contact_law.hpp's.
/// Vector and scalar code give the same bits: the formulas use only +, -, *, /, sqrt, min/max,
/// abs, copysign and selects, all exactly rounded, and the instruction-set units are compiled
/// with -ffp-contract=off so no multiply-add is fused differently from the scalar build.
#include <cstring>
#include <utility>

#include <immintrin.h> // BatchLanes::load_image: the widening conversions xsimd 8 lacks

#include "kernels/contact_kernels.hpp"
#include "kernels/contact_law.hpp"
#include "kernels/laws/normal_hertz.hpp"
#include "kernels/laws/normal_linear.hpp"
#include "kernels/laws/tangential_constant.hpp"
#include "kernels/laws/tangential_mindlin.hpp"

namespace av::kern::detail {

/// One slot at a time, T = double.
struct ScalarLanes {
  using T = double;
  using Index = std::uint32_t;
  static constexpr std::size_t width = 1;
  static Index index(const std::uint32_t* p) { return *p; }
  /// Field F of particle i's record.
  template <std::size_t F> static T field(const double* rec, Index i) {
    return rec[std::size_t{i} * record::stride + F];
  }
  /// Element i of a particle column.
  static T column(const double* col, Index i) { return col[i]; }
  static T load(const double* p) { return *p; }
  static void store(double* p, T v) { *p = v; }
  static void store_flag(std::uint8_t* p, T v) { *p = v > 0.5 ? 1 : 0; }
  /// Four values of one slot, side by side at p.
  static void store_quad(double* p, T a, T b, T c, T d) {
    p[0] = a;
    p[1] = b;
    p[2] = c;
    p[3] = d;
  }
  static T load_flag(const std::uint8_t* p) { return static_cast<double>(*p); }
  static T load_image(const std::int8_t* p) { return static_cast<double>(*p); }
  /// The record of particle q: fields f[0 .. n) at rec + q record::stride.
  template <std::size_t N> static void store_record(double* rec, std::size_t q, const T (&f)[N]) {
    for (std::size_t k = 0; k < N; ++k)
      rec[q * record::stride + k] = f[k];
  }
  /// The larger of a and b as std::max(a, b) gives it: a unless a < b (a NaN b leaves a).
  static T keep_max(T a, T b) { return a < b ? b : a; }
};

/// A group of T::size slots, T = xsimd::batch<double, Arch>. Particle records are gathered lane
/// by lane (scalar loads inserted into the register): on the CPUs measured (AMD Zen 4) this beats
/// the hardware gather instructions, whose cost is per element anyway, and it reads the 32-bit
/// pair indices directly.
template <class Arch> struct BatchLanes {
  using T = xsimd::batch<double, Arch>;
  using Index = const std::uint32_t*;
  static constexpr std::size_t width = T::size;
  AV_KERN_INLINE static Index index(const std::uint32_t* p) { return p; }
  template <std::size_t F, std::size_t... L>
  AV_KERN_INLINE static T field_lanes(const double* rec, Index i, std::index_sequence<L...>) {
    return T{rec[std::size_t{i[L]} * record::stride + F]...};
  }
  /// Field F of the records of particles i[0..width).
  template <std::size_t F> AV_KERN_INLINE static T field(const double* rec, Index i) {
    return field_lanes<F>(rec, i, std::make_index_sequence<width>{});
  }
  template <std::size_t... L>
  AV_KERN_INLINE static T column_lanes(const double* col, Index i, std::index_sequence<L...>) {
    return T{col[i[L]]...};
  }
  /// Elements i[0..width) of a particle column.
  AV_KERN_INLINE static T column(const double* col, Index i) {
    return column_lanes(col, i, std::make_index_sequence<width>{});
  }
  AV_KERN_INLINE static T load(const double* p) { return T::load_unaligned(p); }
  AV_KERN_INLINE static void store(double* p, const T& v) { v.store_unaligned(p); }
  /// Four values per lane, interleaved: lane l's at p[4 l .. 4 l + 3].
  AV_KERN_INLINE static void store_quad(double* p, const T& a, const T& b, const T& c, const T& d) {
    alignas(64) double t[4][width];
    a.store_aligned(t[0]);
    b.store_aligned(t[1]);
    c.store_aligned(t[2]);
    d.store_aligned(t[3]);
    for (std::size_t l = 0; l < width; ++l)
      for (std::size_t q = 0; q < 4; ++q)
        p[4 * l + q] = t[q][l];
  }
  AV_KERN_INLINE static void store_flag(std::uint8_t* p, const T& v) {
    alignas(64) double t[width];
    v.store_aligned(t);
    for (std::size_t l = 0; l < width; ++l)
      p[l] = t[l] > 0.5 ? 1 : 0;
  }
  template <std::size_t... L>
  AV_KERN_INLINE static T load_flag_lanes(const std::uint8_t* p, std::index_sequence<L...>) {
    return T{static_cast<double>(p[L])...};
  }
  AV_KERN_INLINE static T load_flag(const std::uint8_t* p) {
    return load_flag_lanes(p, std::make_index_sequence<width>{});
  }
  /// Image counts (-1, 0, 1, ...) of width slots, as doubles: the bytes sign-extended to 32-bit
  /// integers and converted, two instructions (xsimd 8 has no widening load; inserting lane by
  /// lane cost the contact pass 7% on one thread, measured). Exact: every int8 is a double.
  AV_KERN_INLINE static T load_image(const std::int8_t* p) {
    if constexpr (width == 8) { // AVX-512F (its translation unit implies AVX2)
      return _mm512_cvtepi32_pd(
          _mm256_cvtepi8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p))));
    } else if constexpr (width == 4) { // AVX2
      std::int32_t four;
      std::memcpy(&four, p, sizeof four);
      return _mm256_cvtepi32_pd(_mm_cvtepi8_epi32(_mm_cvtsi32_si128(four)));
    } else { // SSE4.1
      static_assert(width == 2);
      std::int16_t two;
      std::memcpy(&two, p, sizeof two);
      return _mm_cvtepi32_pd(_mm_cvtepi8_epi32(_mm_cvtsi32_si128(two)));
    }
  }
  /// The records of particles q .. q + width: fields f[0 .. n) of lane l at
  /// rec + (q + l) record::stride.
  template <std::size_t N>
  AV_KERN_INLINE static void store_record(double* rec, std::size_t q, const T (&f)[N]) {
    alignas(64) double t[N][width];
    for (std::size_t k = 0; k < N; ++k)
      f[k].store_aligned(t[k]);
    for (std::size_t l = 0; l < width; ++l)
      for (std::size_t k = 0; k < N; ++k)
        rec[(q + l) * record::stride + k] = t[k][l];
  }
  /// Lane by lane, ScalarLanes::keep_max.
  AV_KERN_INLINE static T keep_max(const T& a, const T& b) { return xsimd::select(a < b, b, a); }
};

/// One slot group's terms of the stress sums (StressLanes::Sum order). f = fn n + ft t with
/// t = (-ny, nx), r = d n: f_a r_b, the normal shear fn d nx ny = fn (n_x r_y + n_y r_x)/2 and
/// the tangential one ft d (nx^2 - ny^2)/2 = ft (t_x r_y + t_y r_x)/2; the counts as 0/1.
template <class T> struct StressTerms { T v[StressLanes::count]; };
template <class T>
inline StressTerms<T> stress_terms(T nx, T ny, T d, T fn, T ft, T overlap, T sliding) {
  const T fx = fn * nx - ft * ny, fy = fn * ny + ft * nx;
  StressTerms<T> r;
  r.v[StressLanes::sxx] = fx * d * nx;
  r.v[StressLanes::sxy] = fx * d * ny;
  r.v[StressLanes::syx] = fy * d * nx;
  r.v[StressLanes::syy] = fy * d * ny;
  r.v[StressLanes::sn] = fn * d * nx * ny;
  r.v[StressLanes::st] = ft * d * T(0.5) * (nx * nx - ny * ny);
  r.v[StressLanes::contacts] = choose(overlap > T(0.0), T(1.0), T(0.0));
  r.v[StressLanes::sliding] = sliding;
  return r;
}

/// Items [b, e) (slots or particles) summed into Q sums of stress_lanes lanes each, sum q's lane
/// l at lanes[q * stress_lanes + l] (64-byte aligned): item s goes to lane s % stress_lanes.
/// Scalar items up to the first multiple of stress_lanes, then groups of stress_lanes items
/// (stress_lanes / width vector groups, each with its own register accumulators), then scalar
/// items again; `add(lanes, s, acc)` adds item group s's terms into its accumulators acc[0..Q).
/// Every lane receives its items in order with the same operations, whatever the width, so the
/// sums are the same bits on every instruction set.
template <class L, std::size_t Q, class Add>
inline void lane_sums(double* lanes, std::size_t b, std::size_t e, const Add& add) {
  constexpr std::size_t W = L::width;
  auto one = [&](std::size_t s) {
    double acc[Q];
    for (std::size_t q = 0; q < Q; ++q)
      acc[q] = lanes[q * stress_lanes + s % stress_lanes];
    add(ScalarLanes{}, s, acc);
    for (std::size_t q = 0; q < Q; ++q)
      lanes[q * stress_lanes + s % stress_lanes] = acc[q];
  };
  std::size_t s = b;
  for (; s < e && s % stress_lanes != 0; ++s)
    one(s);
  if constexpr (W > 1) {
    static_assert(stress_lanes % W == 0);
    constexpr std::size_t G = stress_lanes / W;
    using T = typename L::T;
    T a[G][Q];
    for (std::size_t g = 0; g < G; ++g)
      for (std::size_t q = 0; q < Q; ++q)
        a[g][q] = T::load_aligned(lanes + q * stress_lanes + g * W);
    for (; s + stress_lanes <= e; s += stress_lanes)
      for (std::size_t g = 0; g < G; ++g)
        add(L{}, s + g * W, a[g]);
    for (std::size_t g = 0; g < G; ++g)
      for (std::size_t q = 0; q < Q; ++q)
        a[g][q].store_aligned(lanes + q * stress_lanes + g * W);
  }
  for (; s < e; ++s)
    one(s);
}

/// Slots [b, e) of a pass that gives each slot group's stress terms (`body(lanes, s, &terms)`),
/// added into `acc` by lane_sums.
template <class L, class Body>
inline void summed_range(StressLanes& acc, std::size_t b, std::size_t e, const Body& body) {
  lane_sums<L, StressLanes::count>(&acc.lane[0][0], b, e, [&](auto lanes, std::size_t s, auto* a) {
    StressTerms<typename decltype(lanes)::T> r;
    body(lanes, s, &r);
    for (std::size_t q = 0; q < StressLanes::count; ++q)
      a[q] += r.v[q];
  });
}

/// Slots [s, s + L::width): the operations of contact_update, normal_force and (capped)
/// tangential_force, in their order, under the normal law N and the tangential stiffness Ts
/// (kernels/laws/); with `Stress` (modes none and capped) the slots' stress terms are returned
/// as well (zeros otherwise).
template <class L, TangentialMode M, class N, class Ts, bool Stress = false>
inline void contact_slots(const ContactColumns& c, const ContactConstants& k, std::size_t s,
                          StressTerms<typename L::T>* terms = nullptr) {
  using T = typename L::T;
  const auto i = L::index(c.i + s);
  const auto j = L::index(c.j + s);
  const double* rec = c.particles;
  const Separation<T> r = separation(
      L::template field<record::x>(rec, i), L::template field<record::x>(rec, j),
      L::template field<record::y>(rec, i), L::template field<record::y>(rec, j),
      L::load_image(c.image_x + s), L::load_image(c.image_y + s), T(k.offset), T(k.length));
  const T dvx = L::template field<record::vx>(rec, i) - L::template field<record::vx>(rec, j);
  const T dvy = L::template field<record::vy>(rec, i) - L::template field<record::vy>(rec, j);
  T wi(0.0), wj(0.0);
  if constexpr (M != TangentialMode::none) {
    wi = L::template field<record::omega>(rec, i);
    wj = L::template field<record::omega>(rec, j);
  }
  const T ri = L::template field<record::radius>(rec, i);
  const T rj = L::template field<record::radius>(rec, j);
  const PairGeometry<T> g = pair_geometry<M == TangentialMode::history_peculiar>(
      r.dx, r.dy, ri, rj, dvx, dvy, wi, wj, T(k.shear_rate));
  const T normal_factor = N::factor(g.overlap, ri, rj); // 1, unused, for a constant part
  const T fn = normal_force(g.overlap, g.vn, scaled<N>(k.k_n, normal_factor),
                            scaled<N>(k.eta_n, normal_factor), T(k.clamp));
  if (c.nx) { // null: the forces are final and go to pair_force; no one reads these
    L::store(c.nx + s, g.nx);
    L::store(c.ny + s, g.ny);
    L::store(c.dist + s, g.dist);
  }
  L::store(c.overlap + s, g.overlap);
  L::store(c.fn + s, fn);
  if constexpr (M == TangentialMode::none)
    if (c.pair_force)
      L::store_quad(c.pair_force + pair_force_stride * s, fn * g.nx, fn * g.ny, T(0.0), T(0.0));
  if constexpr (Stress && M == TangentialMode::none)
    *terms = stress_terms(g.nx, g.ny, g.dist, fn, T(0.0), g.overlap, T(0.0));
  if constexpr (M != TangentialMode::none) {
    const T xi = L::load(c.xi_t + s);
    const T advanced = k.advance_history ? xi + g.vt * T(k.dt) : xi;
    const T history = choose(g.overlap > T(0.0), advanced, T(0.0));
    if constexpr (M == TangentialMode::history || M == TangentialMode::history_peculiar) {
      L::store(c.vt + s, g.vt);
      L::store(c.xi_t + s, history);
    } else {
      const T tangential_factor = Ts::factor(g.overlap, ri, rj);
      const Tangential<T> t =
          coulomb_tangential(history, g.vt, fn, g.overlap, scaled<Ts>(k.k_t, tangential_factor),
                             scaled<Ts>(k.eta_t, tangential_factor), T(k.mu));
      L::store(c.ft + s, t.ft);
      L::store(c.xi_t + s, t.xi);
      L::store_flag(c.sliding + s, t.sliding);
      if (c.pair_force) { // force_accumulate's operations, so the sums are the same bits
        const T half = T(0.5) * g.overlap;
        L::store_quad(c.pair_force + pair_force_stride * s, fn * g.nx - t.ft * g.ny,
                      fn * g.ny + t.ft * g.nx, t.ft * (ri - half), t.ft * (rj - half));
      }
      if constexpr (Stress)
        *terms = stress_terms(g.nx, g.ny, g.dist, fn, t.ft, g.overlap, t.sliding);
    }
  }
}

/// Stored slots' stress terms (stress_pass); `Frictional` reads ft and sliding.
template <class L, bool Frictional>
inline void stress_slots(const StressColumns& c, std::size_t s, StressTerms<typename L::T>* terms) {
  using T = typename L::T;
  const T ft = Frictional ? L::load(c.ft + s) : T(0.0);
  const T sliding = Frictional ? L::load_flag(c.sliding + s) : T(0.0);
  *terms = stress_terms(L::load(c.nx + s), L::load(c.ny + s), L::load(c.dist + s),
                        L::load(c.fn + s), ft, L::load(c.overlap + s), sliding);
}

/// The factors of the law parts N and Ts at slots [s, s + L::width) for the friction pass,
/// which reads no particle record: the radii come from ContactColumns::radius (1 for a constant
/// part, and then nothing is read).
template <class L, class N, class Ts> struct PartFactors {
  using T = typename L::T;
  T normal = T(1.0), tangential = T(1.0);
  PartFactors(const ContactColumns& c, std::size_t s, const typename L::T& overlap) {
    if constexpr (!N::constant || !Ts::constant) {
      const auto ri = L::column(c.radius, L::index(c.i + s));
      const auto rj = L::column(c.radius, L::index(c.j + s));
      if constexpr (!N::constant)
        normal = N::factor(overlap, ri, rj);
      if constexpr (!Ts::constant)
        tangential = Ts::factor(overlap, ri, rj);
    }
  }
};

template <class L, class N, class Ts>
inline void friction_slots(const ContactColumns& c, const ContactConstants& k, std::size_t s) {
  using T = typename L::T;
  const T overlap = L::load(c.overlap + s);
  const PartFactors<L, N, Ts> f(c, s, overlap);
  const Tangential<T> t = coulomb_tangential(
      L::load(c.xi_t + s), L::load(c.vt + s), L::load(c.fn + s), overlap,
      scaled<Ts>(k.k_t, f.tangential), scaled<Ts>(k.eta_t, f.tangential), T(k.mu));
  L::store(c.ft + s, t.ft);
  L::store(c.xi_t + s, t.xi);
  L::store_flag(c.sliding + s, t.sliding);
}

/// The same slots under a variant law (tangential_variant), with its masks built once a range;
/// the elastic cap is mu times the normal law's elastic force (k_n xi times its factor).
template <class L, class N, class Ts>
inline void friction_variant_slots(const ContactColumns& c, const ContactConstants& k,
                                   const LawMasks<typename L::T>& m, std::size_t s) {
  using T = typename L::T;
  const T overlap = L::load(c.overlap + s);
  const PartFactors<L, N, Ts> f(c, s, overlap);
  const Tangential<T> t =
      tangential_variant(L::load(c.xi_t + s), L::load(c.vt + s), L::load(c.fn + s), overlap,
                         scaled<N>(k.k_n, f.normal), scaled<Ts>(k.k_t, f.tangential),
                         scaled<Ts>(k.eta_t, f.tangential), T(k.mu), T(k.dt), m);
  L::store(c.ft + s, t.ft);
  L::store(c.xi_t + s, t.xi);
  L::store_flag(c.sliding + s, t.sliding);
}

template <class L, TangentialMode M, class N, class Ts>
void contact_range_mode(const ContactColumns& c, const ContactConstants& k, std::size_t b,
                        std::size_t e) {
  if constexpr (M == TangentialMode::none || M == TangentialMode::capped)
    if (c.stress) {
      summed_range<L>(*c.stress, b, e, [&](auto lanes, std::size_t s, auto* terms) {
        contact_slots<decltype(lanes), M, N, Ts, true>(c, k, s, terms);
      });
      return;
    }
  std::size_t s = b;
  if constexpr (L::width > 1)
    for (; s + L::width <= e; s += L::width)
      contact_slots<L, M, N, Ts>(c, k, s);
  for (; s < e; ++s)
    contact_slots<ScalarLanes, M, N, Ts>(c, k, s);
}

/// Calls f(N{}, Ts{}) with the law parts k names: the one place that maps the enums of
/// law_part.hpp to the parts' types, so that the loops are instantiated on each combination.
template <class F> decltype(auto) with_parts(const ContactConstants& k, const F& f) {
  const bool mindlin = k.tangential_stiffness == TangentialStiffness::mindlin;
  if (k.normal == NormalLaw::hertz)
    return mindlin ? f(HertzNormal{}, MindlinTangential{}) : f(HertzNormal{}, ConstantTangential{});
  return mindlin ? f(LinearNormal{}, MindlinTangential{}) : f(LinearNormal{}, ConstantTangential{});
}

template <class L>
void contact_range(const ContactColumns& c, const ContactConstants& k, std::size_t b,
                   std::size_t e) {
  with_parts(k, [&](auto n, auto ts) {
    using N = decltype(n);
    using Ts = decltype(ts);
    // Modes none and history compute no tangential force here: the stiffness part is not read.
    switch (k.tangential) {
    case TangentialMode::none:
      return contact_range_mode<L, TangentialMode::none, N, ConstantTangential>(c, k, b, e);
    case TangentialMode::history:
      return contact_range_mode<L, TangentialMode::history, N, ConstantTangential>(c, k, b, e);
    case TangentialMode::history_peculiar:
      return contact_range_mode<L, TangentialMode::history_peculiar, N, ConstantTangential>(c, k, b,
                                                                                            e);
    case TangentialMode::capped:
      return contact_range_mode<L, TangentialMode::capped, N, Ts>(c, k, b, e);
    }
  });
}

template <class L, class N, class Ts>
void friction_range_parts(const ContactColumns& c, const ContactConstants& k, std::size_t b,
                          std::size_t e) {
  std::size_t s = b;
  if (k.law.standard_projection()) {
    if constexpr (L::width > 1)
      for (; s + L::width <= e; s += L::width)
        friction_slots<L, N, Ts>(c, k, s);
    for (; s < e; ++s)
      friction_slots<ScalarLanes, N, Ts>(c, k, s);
    return;
  }
  if constexpr (L::width > 1) {
    const LawMasks<typename L::T> m(k.law, k.advance_history);
    for (; s + L::width <= e; s += L::width)
      friction_variant_slots<L, N, Ts>(c, k, m, s);
  }
  const LawMasks<double> m1(k.law, k.advance_history);
  for (; s < e; ++s)
    friction_variant_slots<ScalarLanes, N, Ts>(c, k, m1, s);
}

template <class L>
void friction_range(const ContactColumns& c, const ContactConstants& k, std::size_t b,
                    std::size_t e) {
  with_parts(
      k, [&](auto n, auto ts) { friction_range_parts<L, decltype(n), decltype(ts)>(c, k, b, e); });
}

template <class L> void stress_range(const StressColumns& c, std::size_t b, std::size_t e) {
  if (c.ft && c.sliding)
    summed_range<L>(*c.sums, b, e, [&](auto lanes, std::size_t s, auto* terms) {
      stress_slots<decltype(lanes), true>(c, s, terms);
    });
  else
    summed_range<L>(*c.sums, b, e, [&](auto lanes, std::size_t s, auto* terms) {
      stress_slots<decltype(lanes), false>(c, s, terms);
    });
}

/// What a record is formed from, one lane per particle: the state after the drift and the forces
/// of the step; `spin` false: the record's spin is 0 (omega, torque, inv_inertia unused).
template <class T> struct RecordInputs {
  T x, y, vx, vy, fx, fy, inv_mass, radius;
  bool spin;
  T omega, torque, inv_inertia;
};

/// The records of particles [q, q + L::width): position, the velocity and spin predicted by
/// h F/m and h T/I, and the radius. The one place a record is formed: fill_records (from the
/// columns) and drift_pass (from its registers) both write them here.
template <class L>
AV_KERN_INLINE void particle_records(double* rec, std::size_t q, const typename L::T& h,
                                     const RecordInputs<typename L::T>& in) {
  using T = typename L::T;
  const T spin = in.spin ? in.omega + h * in.torque * in.inv_inertia : T(0.0);
  const T f[] = {in.x, in.y,     in.vx + h * in.fx * in.inv_mass, in.vy + h * in.fy * in.inv_mass,
                 spin, in.radius};
  static_assert(record::x == 0 && record::y == 1 && record::vx == 2 && record::vy == 3 &&
                record::omega == 4 && record::radius == 5);
  L::store_record(rec, q, f);
}

/// Particles [q, q + L::width) of drift_pass, in sys::kick_drift_shear's operations and order;
/// their largest squared displacement kept into `dmax`.
template <class L, bool Spin, bool Measure, bool Records>
AV_KERN_INLINE void drift_particles(const DriftColumns& c, const DriftConstants& k, std::size_t q,
                                    typename L::T& dmax) {
  using T = typename L::T;
  const T h(k.h), dt(k.dt), dg(k.dg);
  const T fx = L::load(c.fx + q), fy = L::load(c.fy + q), im = L::load(c.inv_mass + q);
  const T vx = L::load(c.vx + q) + h * fx * im;
  const T vy = L::load(c.vy + q) + h * fy * im;
  T w(0.0), tq(0.0), ii(0.0);
  if (Spin || (Records && c.record_spins)) {
    tq = L::load(c.torque + q);
    ii = L::load(c.inv_inertia + q);
    w = L::load(c.omega + q);
  }
  if constexpr (Spin) {
    w = w + h * tq * ii;
    L::store(c.omega + q, w);
  }
  T x = L::load(c.x + q) + dt * vx;
  const T y = L::load(c.y + q) + dt * vy;
  x = x + dg * y;
  L::store(c.vx + q, vx);
  L::store(c.vy + q, vy);
  L::store(c.x + q, x);
  L::store(c.y + q, y);
  if constexpr (Measure) {
    const T dx = x - L::load(c.x_ref + q) - T(k.dg_ref) * y;
    const T dy = y - L::load(c.y_ref + q);
    dmax = L::keep_max(dmax, dx * dx + dy * dy);
  }
  if constexpr (Records)
    particle_records<L>(
        c.records, q, h,
        {x, y, vx, vy, fx, fy, im, L::load(c.radius + q), c.record_spins, w, tq, ii});
}

template <class L, bool Spin, bool Measure, bool Records>
double drift_range(const DriftColumns& c, const DriftConstants& k, std::size_t b, std::size_t e) {
  double m = 0.0; // MaxValue's start
  std::size_t q = b;
  if constexpr (L::width > 1) {
    typename L::T acc(0.0);
    for (; q + L::width <= e; q += L::width)
      drift_particles<L, Spin, Measure, Records>(c, k, q, acc);
    alignas(64) double lanes[L::width];
    acc.store_aligned(lanes);
    for (double v : lanes)
      m = ScalarLanes::keep_max(m, v);
  }
  for (; q < e; ++q)
    drift_particles<ScalarLanes, Spin, Measure, Records>(c, k, q, m);
  return m;
}

template <class L>
double drift_flags(const DriftColumns& c, const DriftConstants& k, std::size_t b, std::size_t e) {
  const bool spin = c.kick_spins, measure = c.x_ref != nullptr, records = c.records != nullptr;
  auto with = [&](auto s, auto m) {
    return records ? drift_range<L, decltype(s)::value, decltype(m)::value, true>(c, k, b, e)
                   : drift_range<L, decltype(s)::value, decltype(m)::value, false>(c, k, b, e);
  };
  using yes = std::true_type;
  using no = std::false_type;
  if (spin)
    return measure ? with(yes{}, yes{}) : with(yes{}, no{});
  return measure ? with(no{}, yes{}) : with(no{}, no{});
}

/// Particles [b, e) into the kinetic energy lanes (lane_sums: particle q in lane q % 8), the
/// translational and then the rotational term added to the lane.
template <class L, bool Spins>
void kinetic_range(const KineticColumns& c, std::size_t b, std::size_t e) {
  lane_sums<L, 1>(c.lanes, b, e, [&](auto lanes, std::size_t q, auto* acc) {
    using Lanes = decltype(lanes);
    using T = typename Lanes::T;
    const T vx = Lanes::load(c.vx + q), vy = Lanes::load(c.vy + q);
    acc[0] += T(0.5) * (vx * vx + vy * vy) / Lanes::load(c.inv_mass + q);
    if constexpr (Spins) {
      const T w = Lanes::load(c.omega + q);
      acc[0] += T(0.5) * w * w / Lanes::load(c.inv_inertia + q);
    }
  });
}

template <class L> void kinetic_spins(const KineticColumns& c, std::size_t b, std::size_t e) {
  if (c.omega && c.inv_inertia)
    kinetic_range<L, true>(c, b, e);
  else
    kinetic_range<L, false>(c, b, e);
}

} // namespace av::kern::detail

namespace av::kern {

template <class Arch>
void contact_pass::operator()(Arch, const ContactColumns& c, const ContactConstants& k,
                              std::size_t begin, std::size_t end) const {
  detail::contact_range<detail::BatchLanes<Arch>>(c, k, begin, end);
}

template <class Arch>
void stress_pass::operator()(Arch, const StressColumns& c, std::size_t begin,
                             std::size_t end) const {
  detail::stress_range<detail::BatchLanes<Arch>>(c, begin, end);
}

template <class Arch>
void kinetic_pass::operator()(Arch, const KineticColumns& c, std::size_t begin,
                              std::size_t end) const {
  detail::kinetic_spins<detail::BatchLanes<Arch>>(c, begin, end);
}

template <class Arch>
double drift_pass::operator()(Arch, const DriftColumns& c, const DriftConstants& k,
                              std::size_t begin, std::size_t end) const {
  return detail::drift_flags<detail::BatchLanes<Arch>>(c, k, begin, end);
}

template <class Arch>
void tangential_pass::operator()(Arch, const ContactColumns& c, const ContactConstants& k,
                                 std::size_t begin, std::size_t end) const {
  detail::friction_range<detail::BatchLanes<Arch>>(c, k, begin, end);
}

} // namespace av::kern

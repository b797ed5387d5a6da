#pragma once
/// \file
/// Contact passes over pair slots, written once over T = double (the scalar reference, also used
/// for the remainder of each block) and T = xsimd::batch<double, Arch> (the vector body), with
/// the formulas of contact_law.hpp. Each pass is an `Arch` functor whose member template is
/// defined out of class (contact_kernels_impl.hpp) and instantiated only in kernels/isa/, one
/// translation unit per instruction set compiled with its own flags; the `extern template`
/// declarations below keep every other translation unit from instantiating it.
/// Plain pointers only: kernels/ includes nothing of the project.
#include <cstddef>
#include <cstdint>

#include <xsimd/xsimd.hpp>

#include "kernels/contact_law.hpp"
#include "kernels/laws/law_part.hpp"

namespace av::kern {

/// What the fused contact pass does besides geometry and the normal force.
enum class TangentialMode : int {
  none,    ///< mu = 0: no spins read, no history, no tangential force
  history, ///< advance the history and write vt; the Coulomb cap runs later (friction pass)
  /// as `history`, with vt from the peculiar relative velocity (FrictionLaw::Velocity::peculiar)
  history_peculiar,
  capped, ///< history, tangential spring-dashpot and Coulomb cap in the same pass
};

/// Lanes of the stress sums: slot s adds to lane s % stress_lanes of each sum, on every
/// instruction set and in the scalar reference alike, so the sums are the same bits whatever
/// the SIMD width (and, with fixed blocks, whatever the thread count).
inline constexpr std::size_t stress_lanes = 8;

/// Partial sums of the contact stress over a range of slots (SPEC "Stress"), each kept in
/// stress_lanes lanes: sum f_a r_b (f the force on i, r = |r_ij| n), the normal and tangential
/// parts of the symmetric shear, and the counts of touching and sliding slots (exact doubles).
struct StressLanes {
  enum Sum : std::size_t { sxx, sxy, syx, syy, sn, st, contacts, sliding, count };
  alignas(64) double lane[count][stress_lanes] = {};
  /// The lanes of sum q added in lane order (the fixed order every caller uses).
  double total(std::size_t q) const {
    double s = 0.0;
    for (std::size_t l = 0; l < stress_lanes; ++l)
      s += lane[q][l];
    return s;
  }
};

/// A particle as the contact pass reads it: one record of `record::stride` doubles (48 bytes)
/// per particle, so that a slot's two particles cost one or two cache lines each instead of a
/// dozen columns' worth.
namespace record {
enum Field : std::size_t {
  x,      ///< position (d0)
  y,      ///< position (d0)
  vx,     ///< peculiar velocity predicted to the end of the step, v + (dt/2) F/m (d0/t0)
  vy,     ///< as vx
  omega,  ///< spin predicted to the end of the step, omega + (dt/2) T/I (1/t0); 0 without spins
  radius, ///< (d0)
  stride = 6
};
} // namespace record

/// The particle columns fill_records reads; the spin columns null for a frictionless scene.
struct ParticleColumns {
  const double *x = nullptr, *y = nullptr, *vx = nullptr, *vy = nullptr, *fx = nullptr,
               *fy = nullptr, *inv_mass = nullptr, *radius = nullptr;
  const double *omega = nullptr, *torque = nullptr, *inv_inertia = nullptr;
};

/// Writes the records of particles [begin, end) into `rec` (record::stride doubles each), with
/// h = dt/2: the prediction v + (h F) / m is the operation the contact pass used to do for every
/// slot, so the forces are the same bits.
void fill_records(double* rec, const ParticleColumns& p, double h, std::size_t begin,
                  std::size_t end);

/// Doubles per slot of ContactColumns::pair_force: F_x, F_y on i, l_i f_t, l_j f_t.
inline constexpr std::size_t pair_force_stride = 4;
namespace pair_force {
enum Field : std::size_t { fx, fy, torque_i, torque_j };
} // namespace pair_force

/// Columns read and written by the contact passes. Pointers that a mode does not use may be null.
struct ContactColumns {
  // pair slots
  const std::uint32_t* i = nullptr;
  const std::uint32_t* j = nullptr;
  const std::int8_t* image_x = nullptr; ///< periodic x image of j, in box lengths
  const std::int8_t* image_y = nullptr; ///< -1, 0, +1: which y image of j
  /// particles: fill_records' records (the spin read only by the frictional modes)
  const double* particles = nullptr;
  // per slot results
  /// nx, ny and dist null: not stored (the contact pass with final forces in pair_force)
  double *nx = nullptr, *ny = nullptr, *dist = nullptr, *overlap = nullptr, *fn = nullptr;
  double* vt = nullptr;   ///< TangentialMode::history[_peculiar] (read by the friction pass)
  double* xi_t = nullptr; ///< history: read, advanced, written (frictional modes)
  double* ft = nullptr;   ///< TangentialMode::capped and the friction pass
  std::uint8_t* sliding = nullptr;
  /// The particles' radii (d0), read by the friction pass when a law part's constants depend on
  /// the contact (ContactConstants::normal or tangential_stiffness not linear / constant).
  const double* radius = nullptr;
  /// Modes none and capped (whose forces are final in the pass): per slot s, at
  /// pair_force + pair_force_stride * s, the force on i (f_n n + f_t t: x, y) and the torques
  /// -l f_t's factors l_i f_t, l_j f_t with l = r - overlap/2 (zeros without friction), so the
  /// force gather reads one record per slot. Null: not written.
  double* pair_force = nullptr;
  /// Where the contact pass (modes none and capped) adds the stress sums of its slots; null:
  /// no sums.
  StressLanes* stress = nullptr;
};

/// The stored slot columns stress_pass reads; ft and sliding null for a frictionless store.
struct StressColumns {
  const double *nx = nullptr, *ny = nullptr, *dist = nullptr, *fn = nullptr, *overlap = nullptr;
  const double* ft = nullptr;
  const std::uint8_t* sliding = nullptr;
  StressLanes* sums = nullptr; ///< where the sums are added
};

/// Lanes of a kinetic energy sum (kinetic_pass), added in lane order by total().
struct KineticLanes {
  alignas(64) double lane[stress_lanes] = {};
  double total() const {
    double s = 0.0;
    for (double l : lane)
      s += l;
    return s;
  }
};

/// The particle columns kinetic_pass reads (omega and inv_inertia null without spins) and the
/// lanes it adds to: particle q adds to lane q % stress_lanes, in particle order, so the sum is the
/// same bits on every instruction set (and, with fixed blocks, for any thread count).
struct KineticColumns {
  const double *vx = nullptr, *vy = nullptr, *inv_mass = nullptr;
  const double *omega = nullptr, *inv_inertia = nullptr;
  double* lanes = nullptr; ///< stress_lanes doubles, 64-byte aligned
};

/// The particle columns drift_pass reads and writes; omega, torque and inv_inertia are read when
/// spins are kicked or recorded. x_ref (with y_ref) null: no displacement measured; records
/// null: none written.
struct DriftColumns {
  double *x = nullptr, *y = nullptr, *vx = nullptr, *vy = nullptr, *omega = nullptr;
  const double *fx = nullptr, *fy = nullptr, *torque = nullptr, *inv_mass = nullptr,
               *inv_inertia = nullptr, *radius = nullptr;
  const double *x_ref = nullptr, *y_ref = nullptr; ///< the neighbor list's reference positions
  double* records = nullptr; ///< fill_records' layout, record::stride doubles per particle
  bool kick_spins = false;   ///< w += h T/I (a frictionless scene has no torques)
  bool record_spins = false; ///< the records carry the predicted spin (else 0)
};

/// Constants of drift_pass: h = dt/2, the strain step dg of the affine step x += dg y, and
/// dg_ref, the strain since the neighbor reference (NeighborState::displacement2's dg).
struct DriftConstants {
  double dt = 0, h = 0, dg = 0, dg_ref = 0;
};

/// Constants of a contact pass.
struct ContactConstants {
  double offset = 0, length = 0; ///< Lees-Edwards offset and box side (d0)
  double shear_rate = 0;         ///< gamma_dot (1/t0), streaming velocity gamma_dot * dy
  double dt = 0;                 ///< time step (t0); velocities are predicted by dt/2
  double k_n = 0, eta_n = 0;     ///< normal spring (m/t0^2) and dashpot (m/t0)
  double clamp = 0;              ///< 1: f_n >= 0, 0: the linear law
  double k_t = 0, eta_t = 0, mu = 0;
  bool advance_history = true; ///< false for a force evaluation that is not a time step
  TangentialMode tangential = TangentialMode::none;
  /// The law parts (kernels/laws/): the normal law and the tangential stiffness, whose factors
  /// multiply k_n, eta_n and k_t, eta_t at each contact (none for linear and constant).
  NormalLaw normal = NormalLaw::linear;
  TangentialStiffness tangential_stiffness = TangentialStiffness::constant;
  /// The friction pass's conventions: the standard projection (coulomb_tangential, history
  /// advanced by the contact pass) or a variant (tangential_variant, which advances the
  /// history itself: the contact pass must then run with advance_history = false).
  FrictionLaw law;
};

/// Fused contact pass over slots [begin, end): separation with the pair's image shift, normal,
/// overlap, relative velocity at the predicted end-of-step velocities v + (dt/2) F/m, normal
/// force, and per `tangential` the history (+= vt dt while touching, 0 otherwise) and the
/// Coulomb-capped tangential force. Same results as contact_update + normal_force
/// (+ tangential_force), operation for operation. With `c.stress` (modes none and capped,
/// whose forces are final here) it also adds the slots' stress sums, as stress_pass would.
struct contact_pass {
  template <class Arch>
  void operator()(Arch, const ContactColumns& c, const ContactConstants& k, std::size_t begin,
                  std::size_t end) const;
};

/// Friction pass over slots [begin, end): trial f_t = -k_t xi - eta_t vt, Coulomb cap, history
/// rescaled when sliding (coulomb_tangential); with a variant `law`, tangential_variant, which
/// first advances the history by vt dt when `advance_history`. Reads xi_t, vt, fn, overlap;
/// writes ft, xi_t, sliding.
struct tangential_pass {
  template <class Arch>
  void operator()(Arch, const ContactColumns& c, const ContactConstants& k, std::size_t begin,
                  std::size_t end) const;
};

/// Stress sums of stored slots [begin, end) into *c.sums. The same sums, bit for bit, as the
/// contact pass adds while it computes those slots.
struct stress_pass {
  template <class Arch>
  void operator()(Arch, const StressColumns& c, std::size_t begin, std::size_t end) const;
};

/// Kinetic energy of particles [begin, end): 0.5 |v|^2 / (1/m), and 0.5 omega^2 / (1/I) with
/// spins, added into c.lanes.
struct kinetic_pass {
  template <class Arch>
  void operator()(Arch, const KineticColumns& c, std::size_t begin, std::size_t end) const;
};

/// Particles [begin, end), one after the other in the operations of sys::kick_drift_shear: the
/// half kick v += h F/m (and w += h T/I), the drift x += dt v, the affine step x += dg y, then
/// (x_ref set) d2 = (x - x_ref - dg_ref y)^2 + (y - y_ref)^2 and (records set) fill_records'
/// record. Returns the largest d2 (0 when none is measured or none exceeds 0): a maximum, the
/// same bits in any lane order. Every operation is elementwise, so every width gives the same
/// bits.
struct drift_pass {
  template <class Arch>
  double operator()(Arch, const DriftColumns& c, const DriftConstants& k, std::size_t begin,
                    std::size_t end) const;
};

/// The scalar references (T = double throughout), compiled for the baseline target.
void contact_pass_scalar(const ContactColumns& c, const ContactConstants& k, std::size_t begin,
                         std::size_t end);
void stress_pass_scalar(const StressColumns& c, std::size_t begin, std::size_t end);
void kinetic_pass_scalar(const KineticColumns& c, std::size_t begin, std::size_t end);
double drift_pass_scalar(const DriftColumns& c, const DriftConstants& k, std::size_t begin,
                         std::size_t end);
void tangential_pass_scalar(const ContactColumns& c, const ContactConstants& k, std::size_t begin,
                            std::size_t end);

// ---- the instruction sets compiled into kernels/isa/ (widest first) ----
using isa_avx512 = xsimd::avx512bw;        ///< -mavx512f -mavx512cd -mavx512dq -mavx512bw
using isa_avx2 = xsimd::fma3<xsimd::avx2>; ///< -mavx2 -mfma
using isa_sse4_2 = xsimd::sse4_2;          ///< -msse4.2
using compiled_isas = xsimd::arch_list<isa_avx512, isa_avx2, isa_sse4_2>;

#define AV_KERN_EXTERN(Pass, Arch)                                                                 \
  extern template void Pass::operator()<Arch>(                                                     \
      Arch, const ContactColumns&, const ContactConstants&, std::size_t, std::size_t) const;
AV_KERN_EXTERN(contact_pass, isa_avx512)
AV_KERN_EXTERN(contact_pass, isa_avx2)
AV_KERN_EXTERN(contact_pass, isa_sse4_2)
AV_KERN_EXTERN(tangential_pass, isa_avx512)
AV_KERN_EXTERN(tangential_pass, isa_avx2)
AV_KERN_EXTERN(tangential_pass, isa_sse4_2)
#undef AV_KERN_EXTERN
#define AV_KERN_EXTERN_STRESS(Arch)                                                                \
  extern template void stress_pass::operator()<Arch>(Arch, const StressColumns&, std::size_t,      \
                                                     std::size_t) const;
AV_KERN_EXTERN_STRESS(isa_avx512)
AV_KERN_EXTERN_STRESS(isa_avx2)
AV_KERN_EXTERN_STRESS(isa_sse4_2)
#undef AV_KERN_EXTERN_STRESS
#define AV_KERN_EXTERN_KINETIC(Arch)                                                               \
  extern template void kinetic_pass::operator()<Arch>(Arch, const KineticColumns&, std::size_t,    \
                                                      std::size_t) const;
AV_KERN_EXTERN_KINETIC(isa_avx512)
AV_KERN_EXTERN_KINETIC(isa_avx2)
AV_KERN_EXTERN_KINETIC(isa_sse4_2)
#undef AV_KERN_EXTERN_KINETIC
#define AV_KERN_EXTERN_DRIFT(Arch)                                                                 \
  extern template double drift_pass::operator()<Arch>(                                             \
      Arch, const DriftColumns&, const DriftConstants&, std::size_t, std::size_t) const;
AV_KERN_EXTERN_DRIFT(isa_avx512)
AV_KERN_EXTERN_DRIFT(isa_avx2)
AV_KERN_EXTERN_DRIFT(isa_sse4_2)
#undef AV_KERN_EXTERN_DRIFT

} // namespace av::kern

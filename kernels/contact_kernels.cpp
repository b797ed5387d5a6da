// The scalar references: T = double, compiled for the baseline target like the rest of the
// project.
#include "kernels/contact_kernels_impl.hpp"

namespace av::kern {

void fill_records(double* rec, const ParticleColumns& p, double h, std::size_t begin,
                  std::size_t end) {
  const bool spin = p.omega != nullptr;
  for (std::size_t q = begin; q < end; ++q)
    detail::particle_records<detail::ScalarLanes>(
        rec, q, h,
        {p.x[q], p.y[q], p.vx[q], p.vy[q], p.fx[q], p.fy[q], p.inv_mass[q], p.radius[q], spin,
         spin ? p.omega[q] : 0.0, spin ? p.torque[q] : 0.0, spin ? p.inv_inertia[q] : 0.0});
}

void contact_pass_scalar(const ContactColumns& c, const ContactConstants& k, std::size_t begin,
                         std::size_t end) {
  detail::contact_range<detail::ScalarLanes>(c, k, begin, end);
}

void stress_pass_scalar(const StressColumns& c, std::size_t begin, std::size_t end) {
  detail::stress_range<detail::ScalarLanes>(c, begin, end);
}

void kinetic_pass_scalar(const KineticColumns& c, std::size_t begin, std::size_t end) {
  detail::kinetic_spins<detail::ScalarLanes>(c, begin, end);
}

double drift_pass_scalar(const DriftColumns& c, const DriftConstants& k, std::size_t begin,
                         std::size_t end) {
  return detail::drift_flags<detail::ScalarLanes>(c, k, begin, end);
}

void tangential_pass_scalar(const ContactColumns& c, const ContactConstants& k, std::size_t begin,
                            std::size_t end) {
  detail::friction_range<detail::ScalarLanes>(c, k, begin, end);
}

} // namespace av::kern

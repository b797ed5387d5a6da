// The scalar references: T = double, compiled for the baseline target like the rest of the
// project.
#include "kernels/contact_kernels_impl.hpp"

namespace av::kern {

void fill_records(double* rec, const ParticleColumns& p, double h, std::size_t begin,
                  std::size_t end) {
  for (std::size_t q = begin; q < end; ++q) {
    double* r = rec + q * record::stride;
    r[record::x] = p.x[q];
    r[record::y] = p.y[q];
    r[record::vx] = p.vx[q] + h * p.fx[q] * p.inv_mass[q];
    r[record::vy] = p.vy[q] + h * p.fy[q] * p.inv_mass[q];
    r[record::omega] = p.omega ? p.omega[q] + h * p.torque[q] * p.inv_inertia[q] : 0.0;
    r[record::radius] = p.radius[q];
  }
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

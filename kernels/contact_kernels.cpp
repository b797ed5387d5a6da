// The scalar references: T = double, compiled for the baseline target like the rest of the
// project.
#include "kernels/contact_kernels_impl.hpp"

namespace av::kern {

void contact_pass_scalar(const ContactColumns& c, const ContactConstants& k, std::size_t begin,
                         std::size_t end) {
  detail::contact_range<detail::ScalarLanes>(c, k, begin, end);
}

void stress_pass_scalar(const StressColumns& c, std::size_t begin, std::size_t end) {
  detail::stress_range<detail::ScalarLanes>(c, begin, end);
}

void friction_pass_scalar(const ContactColumns& c, const ContactConstants& k, std::size_t begin,
                          std::size_t end) {
  detail::friction_range<detail::ScalarLanes>(c, k, begin, end);
}

} // namespace av::kern

// Instantiations of the contact passes for isa_sse4_2; built with -msse4.2 -ffp-contract=off
// (kernels/CMakeLists.txt) and nothing else in this translation unit.
#include "kernels/contact_kernels_impl.hpp"

namespace av::kern {

template void contact_pass::operator()<isa_sse4_2>(isa_sse4_2, const ContactColumns&,
                                                   const ContactConstants&, std::size_t,
                                                   std::size_t) const;
template void tangential_pass::operator()<isa_sse4_2>(isa_sse4_2, const ContactColumns&,
                                                      const ContactConstants&, std::size_t,
                                                      std::size_t) const;
template void stress_pass::operator()<isa_sse4_2>(isa_sse4_2, const StressColumns&, std::size_t,
                                                  std::size_t) const;
template void kinetic_pass::operator()<isa_sse4_2>(isa_sse4_2, const KineticColumns&, std::size_t,
                                                   std::size_t) const;
template double drift_pass::operator()<isa_sse4_2>(isa_sse4_2, const DriftColumns&,
                                                   const DriftConstants&, std::size_t,
                                                   std::size_t) const;

} // namespace av::kern

// Instantiations of the contact passes for isa_avx512; built with -mavx512f -mavx512cd -mavx512dq
// -mavx512bw -ffp-contract=off (kernels/CMakeLists.txt) and nothing else in this translation unit.
#include "kernels/contact_kernels_impl.hpp"

namespace av::kern {

template void contact_pass::operator()<isa_avx512>(isa_avx512, const ContactColumns&,
                                                   const ContactConstants&, std::size_t,
                                                   std::size_t) const;
template void tangential_pass::operator()<isa_avx512>(isa_avx512, const ContactColumns&,
                                                      const ContactConstants&, std::size_t,
                                                      std::size_t) const;
template void stress_pass::operator()<isa_avx512>(isa_avx512, const StressColumns&, std::size_t,
                                                  std::size_t) const;
template void kinetic_pass::operator()<isa_avx512>(isa_avx512, const KineticColumns&, std::size_t,
                                                   std::size_t) const;
template double drift_pass::operator()<isa_avx512>(isa_avx512, const DriftColumns&,
                                                   const DriftConstants&, std::size_t,
                                                   std::size_t) const;

} // namespace av::kern

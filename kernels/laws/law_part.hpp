#pragma once
/// \file
/// What a contact-law part is, for the slot loops (kernels/contact_kernels_impl.hpp): a struct
/// with `static constexpr bool constant` and `factor(overlap, r_i, r_j)`, the lane-wise factor
/// its constants are multiplied by at a contact (overlap, radii in d0). A constant part's
/// constants are used as they are; the loops are instantiated on the parts a scene chose, so a
/// part no scene chose costs nothing. One header per part (normal_*.hpp, tangential_*.hpp); the
/// scene's choices and what each needs are the rows of engine/contact_model.cpp.
#include "kernels/simd_ops.hpp"

namespace av::kern {

/// The normal laws (contact.normal_law).
enum class NormalLaw : int { linear, hertz };
/// The tangential stiffness laws (contact.tangential_stiffness).
enum class TangentialStiffness : int { constant, mindlin };

/// A part's constant c at a contact: c itself for a constant part (no operation, so the
/// constant laws keep their bits), c times the part's factor otherwise.
template <class Part, class T> T scaled(double c, T factor) {
  if constexpr (Part::constant)
    return T(c);
  else
    return T(c) * factor;
}

} // namespace av::kern

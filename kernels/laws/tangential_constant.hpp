#pragma once
/// \file
/// The constant tangential stiffness (the paper's): k_t = kt_over_kn k_n and
/// eta_t = etat_over_etan eta_n at every contact. Parameters: contact.kt_over_kn,
/// contact.etat_over_etan. Needs: nothing.
#include "kernels/laws/law_part.hpp"

namespace av::kern {

/// Scene value contact.tangential_stiffness = "constant".
struct ConstantTangential {
  static constexpr bool constant = true;
  template <class T> static T factor(T, T, T) { return T(1.0); }
};

} // namespace av::kern

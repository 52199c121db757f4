#pragma once
// CVODE's own vector arithmetic (predictor, corrector updates, error norms) runs through the N_Vector ops
// table. Debian's serial N_Vector does it element by element in scalar code (about 5000 instructions for
// one N_VLinearSum of 240 entries, measured with callgrind): at N = 240 on the O(N) geometric-b path that was
// about two thirds of a step. These replacements do the same arithmetic vectorised: the element-wise ops as
// plain loops with an AVX2 clone (avx2_clone.hpp, the same bits on any CPU), the norms and the rest with Eigen's
// expressions; against Debian's ops the results agree to round-off (sums may be taken in another order).
#include <nvector/nvector_serial.h>

namespace millkin::pbm {

// Installs the vectorised ops in v's table; vectors CVODE clones from v inherit them.
void use_vectorised_serial_ops(N_Vector v);

}  // namespace millkin::pbm

// Compiled vector kernels for SUNDIALS' serial N_Vector.
//
// Debian's libsundials 6.4.1 is built without optimisation (its object code
// keeps every local on the stack: `objdump -d` of N_VWSqrSumLocal_Serial), so
// the serial vector operations CVODE calls through the vector's table of
// operations cost several times what they need to on the small state of this
// model. UseCompiledSerialOps replaces the entries of that table with kernels
// compiled here, with the same arithmetic in the same order as the
// SUNDIALS serial implementation (so results are bit for bit the same): the
// vector stays a serial vector (same content, same ID, same clone and
// destroy), and every clone of it (CVODE's internal vectors, the nonlinear
// and linear solvers') copies the table.
#pragma once

#include <sundials/sundials_nvector.h>

namespace tra {

/// Replaces the arithmetic operations of the serial vector `v` (and so of
/// every later clone of it), including the fused and vector-array ones,
/// which it enables. `v` must be an N_VNew_Serial vector.
/// @throws std::invalid_argument if `v` is not a serial vector.
void UseCompiledSerialOps(N_Vector v);

}  // namespace tra

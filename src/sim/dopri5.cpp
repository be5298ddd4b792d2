#include "sim/dopri5_impl.hpp"

namespace tra {

template class Dopri5Integrator<4>;
template class Dopri5Integrator<7>;
template class Dopri5Integrator<8>;

}  // namespace tra

#include "sim/sensitivity.hpp"

#include "base/format.hpp"

namespace tra {

std::string Sensitivity::Status() const {
  if (!obstruction.found()) return "ok";
  return obstruction.reason + " (" + obstruction.kind + " at t = " + General(obstruction.t, 17) + ")";
}

}  // namespace tra

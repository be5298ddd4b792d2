#include "sim/sensitivity.hpp"

#include <sstream>

namespace tra {

std::string Sensitivity::Status() const {
  if (!obstruction.found()) return "ok";
  std::ostringstream os;
  os.precision(17);
  os << obstruction.reason << " (" << obstruction.kind << " at t = " << obstruction.t << ")";
  return os.str();
}

}  // namespace tra

#include "linear/options.hpp"

namespace tra::linear {
namespace {

using config::Bounds;
using config::Field;
using O = LinearizeOptions;

config::OptionTable<O> MakeTable() {
  return config::OptionTable<O>({
      config::OptionalReal<O>("linearize.t_op", "s",
                              "time of the operating point in the study's simulation; none = its end, sim.t_end",
                              Field(&O::t_op), Bounds::NonNegative()),
      // Below 1e-6 rad/s, e^(j w Ts) - 1 loses more digits than the scan can spare (and at 1e-308 it is 0:
      // L is infinite there); above 1e9 rad/s nothing of the plant or controller is left.
      config::Real<O>("linearize.w_min", "rad/s", "lowest frequency of the analysis and the figures",
                      Field(&O::w_min), Bounds::Closed(1e-6, 1e9)),
      config::Real<O>("linearize.w_max", "rad/s",
                      "highest frequency with the continuous controller (sampled: the Nyquist frequency pi / Ts)",
                      Field(&O::w_max), Bounds::Closed(1e-6, 1e9)),
      config::Integer<O, long>("linearize.points", "-",
                               "log-spaced frequencies scanned for crossings (each one then refined)",
                               Field(&O::points), Bounds::Closed(100, 10000000)),
  });
}

}  // namespace

void LinearizeOptions::Validate() const {
  LinearizeTable().Check(*this);
  if (!(w_max > w_min)) config::Fail("linearize.w_max", "be > linearize.w_min = " + FormatDouble(w_min), w_max);
}

const config::OptionTable<LinearizeOptions>& LinearizeTable() {
  static const config::OptionTable<LinearizeOptions> table = MakeTable();
  return table;
}

}  // namespace tra::linear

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
      config::Real<O>("linearize.w_min", "rad/s", "lowest frequency of the analysis and the figures",
                      Field(&O::w_min), Bounds::Positive()),
      config::Real<O>("linearize.w_max", "rad/s",
                      "highest frequency with the continuous controller (sampled: the Nyquist frequency pi / Ts)",
                      Field(&O::w_max), Bounds::Positive()),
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

// Reference solver: see reference_solver.hpp for the method. Written from
// shared/MODEL.md only; the model, its events and transitions are in
// hybrid_model.hpp, the tableaus in rk_tableau.hpp.
#include "support/reference_solver.hpp"

#include <stdexcept>
#include <utility>

#include "support/rk_tableau.hpp"

namespace tra::testing {
namespace {

template <class Tableau>
ReferenceSolution Solve(const Params& p, const std::vector<NoiseSample>& noise, int substeps) {
  const hybrid::FixedStepRk<Tableau> integrator(substeps);
  hybrid::Model model(p);
  ReferenceSolution out;
  out.rows.reserve(static_cast<size_t>(model.GridIntervals()) + 1);
  model.Run(integrator, noise, [&out](const TrajectoryRow& row) { out.rows.push_back(row); });
  out.events = std::move(model.events);
  out.effort = model.effort;
  out.saturated_time = model.saturated_time;
  out.work = model.work;
  return out;
}

}  // namespace

ReferenceSolution ReferenceSimulate(const Params& p, const std::vector<NoiseSample>& noise,
                                    const ReferenceOptions& opt) {
  switch (opt.scheme) {
    case ReferenceScheme::kDop853: return Solve<Dop853Tableau>(p, noise, opt.substeps);
    case ReferenceScheme::kRk4: return Solve<Rk4Tableau>(p, noise, opt.substeps);
  }
  throw std::invalid_argument("ReferenceOptions.scheme is not a known scheme");
}

}  // namespace tra::testing

// Reference solver: see reference_solver.hpp for the method. Written from
// docs/model.md only; the model, its events and transitions are in
// hybrid_model.hpp, the tableaus in rk_tableau.hpp.
#include "support/reference_solver.hpp"

#include <utility>

#include "support/rk_tableau.hpp"

namespace tra::testing {

ReferenceSolution ReferenceSimulate(const Params& p, const std::vector<NoiseSample>& noise,
                                    const ReferenceOptions& opt) {
  const hybrid::FixedStepRk<Dop853Tableau> integrator(opt.substeps);
  hybrid::Model model(p);
  ReferenceSolution out;
  out.rows.reserve(static_cast<size_t>(model.GridIntervals()) + 1);
  model.Run(integrator, noise, [&out](const TrajectoryRow& row) { out.rows.push_back(row); });
  out.events = std::move(model.events);
  out.effort = model.effort;
  out.saturated_time = model.saturated_time;
  return out;
}

}  // namespace tra::testing

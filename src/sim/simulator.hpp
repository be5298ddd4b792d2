// One simulation of the hybrid plant under a sampled or continuous
// controller, integrated by CVODE (or sim.method=dopri5) with every
// discontinuity located.
#pragma once

#include <exception>
#include <functional>
#include <memory>
#include <vector>

#include "model/noise.hpp"
#include "model/params.hpp"
#include "sim/result.hpp"
#include "sim/sensitivity.hpp"

namespace tra {

/// Called once per grid row (sample instant, or output instant in continuous
/// mode), in time order. It observes; it never changes the simulation.
using RowObserver = std::function<void(const TrajectoryRow&)>;

/// One simulation of a batch (Simulator::RunBatch).
struct BatchItem {
  const Params* params = nullptr;
  RowObserver observer;                             ///< as Run's; may be empty
  const std::vector<NoiseSample>* noise = nullptr;  ///< as Run's
  SimResult result;                                 ///< out: what Run returns
  std::exception_ptr error;                         ///< out: what Run would throw (then no result)
};

/// Reusable simulation engine. It owns the integrators' memory, so a thread that
/// runs many simulations keeps one Simulator; separate Simulators share
/// nothing. Not thread-safe itself: one per thread.
class Simulator {
 public:
  Simulator();
  ~Simulator();
  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Runs one simulation of `params` (which must validate).
  /// @param observer receives every grid row; may be empty (metrics only:
  ///        then nothing is allocated per step).
  /// @param noise the sensor noise of the sampled controller, one sample per
  ///        grid row; when null it is generated from sensor.seed. The
  ///        simulator reads no file: a run that replays sensor.noise_file
  ///        gets the file's samples from its caller (ReadRunNoise in
  ///        src/io/noise_file.hpp).
  /// @throws std::invalid_argument if params do not validate or the noise is
  ///        too short. Integrator failures do not throw: they are reported in
  ///        the result's status and message.
  /// @throws std::logic_error if params name a noise file and `noise` is null.
  SimResult Run(const Params& params, const RowObserver& observer = {},
                const std::vector<NoiseSample>* noise = nullptr);

  /// Runs every item as Run(*params, observer, noise) would, with the same
  /// results bit for bit. The sampled runs with sim.method = dopri5 are run
  /// `lanes` at a time (src/sim/lanes: the stages of their steps computed
  /// together, in the CPU's vector registers where it has them), the others
  /// one by one. Each observer sees its run's rows in order, but the rows of
  /// the runs in lanes interleave: observers must not share state.
  /// @param lanes 1, 2, 4 or 8, or 0 for the widest the CPU offers (sim.lanes).
  /// @throws std::invalid_argument for another number of lanes.
  void RunBatch(std::vector<BatchItem>& items, int lanes);

  /// Runs `params` as Run does with the derivatives with respect to
  /// `options` (checked by ParseSensitivityOptions): those of the trajectory
  /// columns to `tangents`, those of the metrics and of the event times, and
  /// the first obstruction, into `out`. With sim.method=dopri5 they are the
  /// exact derivatives of the computed run (its variational equations on
  /// the same steps); with adams or bdf CVODES's forward sensitivities on
  /// the state's steps (staggered, not in the error test), with the same
  /// jumps at the transitions and the same sampled map. The rows and the
  /// result are the plain run's.
  /// @throws std::invalid_argument as Run, or for options not checked.
  SimResult Differentiate(const Params& params, const std::vector<std::string>& options, Sensitivity& out,
                          const RowObserver& observer = {}, const TangentObserver& tangents = {},
                          const std::vector<NoiseSample>* noise = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The lanes of sim.lanes = `lanes`: lanes itself, or for 0 (auto) the widest the CPU offers.
int ResolveLanes(int lanes);

/// Convenience: one run on a fresh Simulator.
SimResult Simulate(const Params& params, const RowObserver& observer = {},
                   const std::vector<NoiseSample>* noise = nullptr);

}  // namespace tra

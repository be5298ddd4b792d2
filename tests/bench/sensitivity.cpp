#include "bench/sensitivity.hpp"

#include <cstdio>
#include <sstream>

#include "sim/simulator.hpp"

namespace tra::bench {

std::vector<SensitivityCost> MeasureSensitivityCost(bool quick, bool verbose) {
  Params p;  // Case 1
  p.sim.method = Method::kDopri5;
  p.sim.t_end = quick ? 1.0 : 10.0;
  const std::vector<std::string> all = {"mass.mu_k",     "controller.k1", "sim.phi0_deg",  "mass.J_m",
                                        "controller.k2", "controller.C",  "controller.Gamma", "plant.l"};
  const int rounds = quick ? 2 : 5, runs = quick ? 2 : 10;
  std::vector<SensitivityCost> out;
  Simulator sim;
  for (int n : {1, 2, 4, 8}) {
    const std::vector<std::string> options(all.begin(), all.begin() + n);
    std::vector<double> plain, with;
    for (int r = 0; r < rounds; ++r) {
      for (int k = 0; k < runs; ++k) {
        double t0 = ThreadCpuSeconds();
        sim.Run(p);
        plain.push_back(ThreadCpuSeconds() - t0);
        Sensitivity sens;
        t0 = ThreadCpuSeconds();
        sim.Differentiate(p, options, sens);
        with.push_back(ThreadCpuSeconds() - t0);
      }
    }
    SensitivityCost c;
    c.p = n;
    for (const auto& o : options) c.options += (c.options.empty() ? "" : ", ") + o;
    c.plain = Summarize(plain);
    c.with = Summarize(with);
    c.ratio = c.with.median / c.plain.median;
    c.target = 1 + 0.6 * n;
    if (verbose)
      std::fprintf(stderr, "sensitivity: p = %d, plain %.3g ms, with %.3g ms, ratio %.2f (target %.1f)\n", n,
                   1e3 * c.plain.median, 1e3 * c.with.median, c.ratio, c.target);
    out.push_back(c);
  }
  return out;
}

std::string SensitivitySection(const std::vector<SensitivityCost>& costs) {
  std::ostringstream md;
  md.precision(3);
  md << "## Cost of sensitivities: runs with derivatives (sim.sensitivity)\n\n"
     << "The cost of a run that also gives the exact derivatives with respect to p options "
        "(`Simulator::Differentiate`: the hybrid loop and dopri5 on dual numbers of P = 1, 2, 4, 8 lanes, the same "
        "steps as the plain run) against the plain run, Case 1 sampled, AISMC, `sim.method=dopri5`, metrics only, "
        "CPU time of the thread, the two interleaved run by run. The target is at most 1 + 0.6 p times the plain "
        "run.\n\n"
     << "| p | options | plain run (median) | with derivatives (median) | ratio | target | met |\n"
     << "|---|---|---|---|---|---|---|\n";
  std::string unmet;
  for (const SensitivityCost& c : costs) {
    md << "| " << c.p << " | " << c.options << " | " << 1e3 * c.plain.median << " ms | " << 1e3 * c.with.median
       << " ms | " << c.ratio << " | " << c.target << " | " << (c.ratio <= c.target ? "yes" : "no") << " |\n";
    if (!(c.ratio <= c.target)) unmet += (unmet.empty() ? "" : ", ") + std::to_string(c.p);
  }
  md << "\nTarget at most 1 + 0.6 p: " << (unmet.empty() ? "met for every p" : "NOT met for p = " + unmet)
     << " (medians of CPU time on one thread: a ratio within a few hundredths of its target is no clear margin on "
        "a busy machine; run the benchmark again).\n\n"
     << "The plain run does not pay for the derivatives: it is the same code instantiated for `double` "
        "(the dual-number instantiation is a separate one), and its outputs are byte-identical to those before "
        "the derivatives existed.\n\n";
  return md.str();
}

}  // namespace tra::bench

// Whether the residuals at a minimum look like independent noise, per data
// column in time order: the lag-1 autocorrelation of the standardised
// residuals and the Wald-Wolfowitz runs test of their signs. Residuals a
// model explains are white; a misfit that chi2 alone hides (a missing
// effect, a wrong local minimum, sigmas that are right on average only)
// shows as long runs of one sign and an autocorrelation near 1.
//
// Lag-1 autocorrelation: rho = sum_i (z_i - zbar)(z_{i+1} - zbar) / sum_i (z_i - zbar)^2
// over the column's residuals z (about 0 for white noise, with a standard
// error of about 1 / sqrt(n)).
// Runs test (Wald and Wolfowitz 1940): with n+ positive and n- negative
// residuals (zeros dropped), n = n+ + n-, the number of runs R has mean
// mu = 2 n+ n- / n + 1 and variance (mu - 1)(mu - 2) / (n - 1) under
// independence; z = (R - mu) / sd, and the two-sided p-value is
// erfc(|z| / sqrt 2) (the normal approximation: fine from about 20 values).
#pragma once

#include <string>
#include <vector>

#include "fit/problem.hpp"

namespace tra::fit {

struct RunsTest {
  long positive = 0, negative = 0;
  long runs = 0;
  double expected = kUnset;  ///< mu
  double z = kUnset;
  double p_value = kUnset;   ///< two-sided; NaN with fewer than two signs of each kind
};

struct ColumnDiagnostics {
  std::string column;
  long values = 0;
  double lag1_autocorrelation = kUnset;  ///< NaN with fewer than 3 values or no spread
  RunsTest runs;
};

/// rho of `z` (NaN with fewer than 3 values or all equal).
double Lag1Autocorrelation(const std::vector<double>& z);
/// The runs test of the signs of `z`.
RunsTest WaldWolfowitz(const std::vector<double>& z);

/// Per data column of `problem`, from the weighted residuals of an
/// evaluation (Evaluation::residuals: the data values row by row, then the
/// targets, which have no time order and are left out).
std::vector<ColumnDiagnostics> ResidualDiagnostics(const Problem& problem, const std::vector<double>& residuals);

}  // namespace tra::fit

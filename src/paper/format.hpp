// Deterministic number formatting and Markdown tables for the report: the
// same value always gives the same text (printf with a fixed precision, no
// locale, no negative zero).
#pragma once

#include <string>
#include <vector>

namespace tra::paper {

/// `digits` significant digits in fixed notation (no exponent), e.g.
/// Sig(0.0140691, 4) = "0.01407", Sig(5035.62, 4) = "5036"; "n/a" for NaN.
/// A value that rounds to zero prints without a sign.
/// @pre 1 <= digits <= 17
std::string Sig(double v, int digits);

/// `decimals` digits after the point, e.g. Fixed(1.8312, 2) = "1.83"; "n/a" for NaN.
std::string Fixed(double v, int decimals);

/// For the report's CSV files: "%.6g" (6 significant digits, exponent when
/// short), no negative zero; empty for NaN (a missing value).
std::string CsvNumber(double v);

/// A Markdown table. `align` holds one of 'l', 'r', 'c' per column.
std::string MarkdownTable(const std::vector<std::string>& header, const std::string& align,
                          const std::vector<std::vector<std::string>>& rows);

/// Lines of CSV from rows of fields (no quoting: fields hold no comma).
std::string CsvText(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows);

}  // namespace tra::paper

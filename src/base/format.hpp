// Numbers as text for reports, CSV files and terminal tables: one family of
// formatters, each a printf conversion with a fixed precision and no locale,
// so that the same value always gives the same text. They differ in the
// notation and in what a value that is not finite becomes, which the caller
// states where the outputs differ ("n/a" in prose, an empty CSV cell, "-" in
// a terminal table). The exact text that reads back to the same double is
// FormatDouble, beside its reader in base/number.hpp. Also the Markdown
// table and CSV text builders the reports share.
#pragma once

#include <string>
#include <vector>

namespace tra {

/// `digits` significant digits in fixed notation (no exponent), e.g.
/// Sig(0.0140691, 4) = "0.01407", Sig(5035.62, 4) = "5036"; "n/a" for NaN,
/// "inf" / "-inf" for an infinity. A value that rounds to zero prints without a sign.
/// @pre 1 <= digits <= 17
/// @throws std::invalid_argument otherwise
std::string Sig(double v, int digits);

/// Sig, but `non_finite` for NaN and for both infinities (e.g. "n/a" where an
/// infinite value means as little as a missing one).
std::string Sig(double v, int digits, const std::string& non_finite);

/// `decimals` digits after the point, e.g. Fixed(1.8312, 2) = "1.83"; "n/a" for NaN,
/// "inf" / "-inf" for an infinity; a value that rounds to zero prints without a sign.
std::string Fixed(double v, int decimals);

/// printf's "%.*g": `digits` significant digits, in exponent form when the
/// exponent is below -4 or at least `digits` (General(0.123456789, 7) =
/// "0.1234568", General(1234567.8, 3) = "1.23e+06"), trailing zeros dropped, a
/// negative zero kept ("-0"); NaN and infinities as printf writes them ("nan", "inf", "-inf").
std::string General(double v, int digits);

/// General, but `non_finite` for NaN and for both infinities.
std::string General(double v, int digits, const std::string& non_finite);

/// For tables on a terminal: General(v, digits, "-").
std::string Significant(double v, int digits);

/// printf's "%.*e": `decimals` digits after the point of the mantissa, e.g.
/// Scientific(0.000123456, 2) = "1.23e-04"; NaN and infinities as printf writes them ("nan", "inf", "-inf").
std::string Scientific(double v, int decimals);

/// For the reports' CSV files: "%.6g" (6 significant digits, exponent when
/// short), no negative zero; empty for NaN (a missing value), "inf" / "-inf" for an infinity.
std::string CsvNumber(double v);

/// A CSV cell of the exact value (FormatDouble); empty for NaN and for an infinity alike.
std::string ExactCell(double v);

/// `text` for a cell of a Markdown table: every '|' escaped as '\|' (GitHub splits a cell at any
/// other '|', inside code spans too).
std::string MarkdownCell(const std::string& text);

/// A Markdown table (each cell through MarkdownCell). `align` holds one of 'l', 'r', 'c' per column.
/// @throws std::invalid_argument if `align` or a row does not have one entry per column.
std::string MarkdownTable(const std::vector<std::string>& header, const std::string& align,
                          const std::vector<std::vector<std::string>>& rows);

/// Lines of CSV from rows of fields (no quoting: fields hold no comma).
std::string CsvText(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows);

}  // namespace tra

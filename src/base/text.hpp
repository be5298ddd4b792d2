// Small text helpers shared by every reader and writer: trimming, joining and
// splitting lists, comment lines (numbers as text: base/format.hpp).
#pragma once

#include <string>
#include <vector>

namespace tra {

/// `s` without leading and trailing blanks, tabs and carriage returns.
std::string Trim(const std::string& s);

/// The items joined by `separator`.
std::string Join(const std::vector<std::string>& items, const std::string& separator = ", ");

/// Splits "a, b,c" into {"a", "b", "c"}: blanks around items removed, empty items dropped.
std::vector<std::string> SplitList(const std::string& text, char separator = ',');

/// Each line of `text` as an INI/shell comment line: "# LINE\n".
std::string Commented(const std::string& text);

/// `text` (a --help page) fitted to `width` columns (UTF-8 code points): paragraphs of prose (lines
/// that start at column 0) are joined and wrapped anew; indented lines (tables, formulas) and usage
/// lines are broken alone, continuing under their indentation ("usage: " lines under the command).
/// A word longer than the width stays whole.
std::string WrapLines(const std::string& text, std::size_t width);

/// The optimal-string-alignment distance of `a` and `b` (insertions, deletions, substitutions and
/// transpositions of neighbours each count 1), compared without regard to ASCII case.
std::size_t EditDistance(const std::string& a, const std::string& b);

/// The candidates nearest to `word` for a "did you mean" hint: those at the least edit distance,
/// if it is at most 1 for a word of up to 3 letters and max(2, |word| / 3) for a longer one ("ouput"
/// is 2 from "out"), in their given order; none for an exact match.
std::vector<std::string> Nearest(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace tra

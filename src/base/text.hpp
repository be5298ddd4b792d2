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

}  // namespace tra

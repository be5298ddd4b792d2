// Running gnuplot: the script goes to its standard input, the data inline as
// `$name << EOD` blocks inside the script. gnuplot is started with
// posix_spawnp and an argument vector (never through a shell), and its exit
// status is checked.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "base/errors.hpp"

namespace tra::plot {

/// gnuplot could not be run, or it reported an error.
class GnuplotError : public ToolError {
 public:
  explicit GnuplotError(const std::string& what) : ToolError(what, "or pass --no-figures") {}
};

/// The gnuplot executable could not be started (not installed, not on PATH).
class GnuplotNotFound : public GnuplotError {
 public:
  using GnuplotError::GnuplotError;
};

/// Runs `executable` (looked up on PATH if it has no '/') with the argument
/// `-d` (no init files, so a user's ~/.gnuplot cannot change the figures)
/// and `script` as its standard input. Its standard output and error are
/// collected in an unnamed temporary file, so nothing can block on a full pipe.
/// @throws GnuplotNotFound if the program cannot be started,
///         GnuplotError if it exits with a non-zero status or is killed; the
///         message ends with the last lines gnuplot printed.
void RunGnuplot(const std::string& script, const std::string& executable = "gnuplot");

/// Checks that `executable` runs and has the pngcairo and svg terminals.
/// @throws GnuplotNotFound or GnuplotError with a message that says what to install.
void CheckGnuplot(const std::string& executable = "gnuplot");

/// `text` as a gnuplot single-quoted string literal (a quote inside is doubled).
/// @throws std::invalid_argument if `text` holds a newline or a NUL.
std::string GnuplotQuote(const std::string& text);

/// A data block `$name << EOD` ... `EOD` from rows of already formatted
/// fields, comma-separated (the script must `set datafile separator comma`).
/// An empty field reads as missing data.
/// @throws std::invalid_argument if `name` is not an identifier, a row is
///         empty, or a field is "EOD" or holds a comma, a double quote or a
///         line break.
std::string DataBlock(const std::string& name, const std::vector<std::vector<std::string>>& rows);

}  // namespace tra::plot

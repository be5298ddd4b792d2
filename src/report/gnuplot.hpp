// The gnuplot runner is plot/gnuplot.hpp; this header keeps its former
// report:: names for code not yet moved to plot::. New code includes
// plot/gnuplot.hpp.
#pragma once

#include "plot/gnuplot.hpp"

namespace tra::report {

using plot::CheckGnuplot;
using plot::DataBlock;
using plot::GnuplotError;
using plot::GnuplotNotFound;
using plot::GnuplotQuote;
using plot::RunGnuplot;

}  // namespace tra::report

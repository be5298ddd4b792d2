// One figure: its data and gnuplot commands (FigureSpec), the full script
// that draws it, and the one routine that draws it into files.
#pragma once

#include <string>

namespace tra::plot {

/// The files a figure is drawn into.
enum class Formats {
  kPngAndSvg,  ///< STEM.png (pngcairo) and STEM.svg, from the same commands
  kPng,        ///< STEM.png only
};

/// One figure: a file stem, its data and its script body.
struct FigureSpec {
  std::string stem;                       ///< DIR/STEM.png (and .svg)
  int width = 1000, height = 750;         ///< pixels
  std::string data;                       ///< the data blocks (DataBlock), defined once
  std::string body;                       ///< gnuplot commands after the terminal and output are set
  int font_size = 12;                     ///< points, of the terminal font DejaVu Sans
  Formats formats = Formats::kPngAndSvg;  ///< the files drawn
};

/// The full script for one figure: the data, then the body drawn with
/// pngcairo into `png_path` and, for Formats::kPngAndSvg, once more with svg
/// into `svg_path` (ignored for Formats::kPng). UTF-8, comma-separated data.
/// @throws std::invalid_argument if a path holds a line break or a NUL.
std::string FigureScript(const FigureSpec& figure, const std::string& png_path, const std::string& svg_path);

/// Draws `figure` into DIR/STEM.png (and DIR/STEM.svg): gnuplot writes
/// temporary files in DIR, renamed to their final names only once it has
/// succeeded, so that a failure leaves no half-drawn figure and keeps an
/// earlier one. DIR must exist.
/// @throws GnuplotNotFound / GnuplotError (gnuplot.hpp) if gnuplot fails,
///         std::runtime_error if a file cannot be renamed; the temporary
///         files are removed in every case.
void DrawFigure(const FigureSpec& figure, const std::string& dir, const std::string& gnuplot = "gnuplot");

}  // namespace tra::plot

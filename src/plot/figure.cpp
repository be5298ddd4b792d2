#include "plot/figure.hpp"

#include <unistd.h>

#include <cstdio>
#include <stdexcept>
#include <vector>

#include "plot/gnuplot.hpp"

namespace tra::plot {
namespace {

// The terminal line and output of one drawing of the body.
std::string Terminal(const FigureSpec& figure, const char* terminal, const std::string& path) {
  return std::string("set terminal ") + terminal + " size " + std::to_string(figure.width) + "," +
         std::to_string(figure.height) + " font 'DejaVu Sans," + std::to_string(figure.font_size) +
         "' linewidth 1.2 background '#ffffff'\nset output " + GnuplotQuote(path) + "\n";
}

}  // namespace

std::string FigureScript(const FigureSpec& figure, const std::string& png_path, const std::string& svg_path) {
  std::string s = figure.data + "set encoding utf8\nset datafile separator comma\n";
  s += Terminal(figure, "pngcairo", png_path) + figure.body + "unset output\n";
  if (figure.formats == Formats::kPng) return s;
  s += "reset\nset datafile separator comma\n";
  s += Terminal(figure, "svg", svg_path) + figure.body + "unset output\n";
  return s;
}

void DrawFigure(const FigureSpec& figure, const std::string& dir, const std::string& gnuplot) {
  const std::string base = dir + "/" + figure.stem;
  std::vector<std::string> paths = {base + ".png"};
  if (figure.formats == Formats::kPngAndSvg) paths.push_back(base + ".svg");
  const std::string suffix = ".tmp-" + std::to_string(::getpid());
  try {
    RunGnuplot(FigureScript(figure, paths[0] + suffix, paths.size() > 1 ? paths[1] + suffix : ""), gnuplot);
    for (const std::string& path : paths) {
      if (std::rename((path + suffix).c_str(), path.c_str()) != 0)
        throw std::runtime_error("cannot rename to " + path);
    }
  } catch (...) {
    for (const std::string& path : paths) std::remove((path + suffix).c_str());
    throw;
  }
}

}  // namespace tra::plot

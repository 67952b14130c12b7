#pragma once
// Small SVG plotting module for benchmark outputs (in the bench library: link it and
// #include "plots.hpp"; the mapping bench can use histogram() for insertion times). Deterministic
// output: no randomness, no timestamps, so equal data give byte-identical SVG files.
#include <mavplan/svg.hpp>

#include <string>
#include <utility>
#include <vector>

namespace mavplan::bench::plots {

struct Series {
  std::string name;
  std::vector<double> values;  // NaN values are ignored
};

struct Curve {
  std::string name;
  std::vector<std::pair<double, double>> points;  // (x, y), x increasing
};

// Per series: a box (quartiles, median line, whiskers to the last value within 1.5 IQR) over
// a strip of every value. `log_scale`: log10 y axis (values <= 0 are dropped).
SvgDocument boxStripPlot(const std::string& title, const std::string& y_label,
                         const std::vector<Series>& series, bool log_scale);

// Lines through each curve's points; `steps`: draw as a step function (value holds until the
// next point), as for best cost over time.
SvgDocument curvePlot(const std::string& title, const std::string& x_label, const std::string& y_label,
                      const std::vector<Curve>& curves, bool steps);

// Overlaid histograms (outlines) on common bins spanning all series; `log_x`: log10-spaced
// bins (values <= 0 dropped). Counts are normalized to fractions when `normalize`.
SvgDocument histogram(const std::string& title, const std::string& x_label, const std::vector<Series>& series,
                      int bins, bool log_x, bool normalize);

// The colour of series i (a fixed 10-colour cycle).
std::string color(std::size_t i);

}  // namespace mavplan::bench::plots

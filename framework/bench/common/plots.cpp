// The generic SVG plotting module (boxStripPlot, curvePlot, histogram): no dependency on the
// bench's data types, so the mapping bench links it too (in the bench library).
#include "plots.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace mavplan::bench::plots {

namespace {

constexpr double kW = 760, kH = 420, kLeft = 80, kRight = 20, kTop = 40, kBottom = 80;

std::string tickText(double v) {
  std::ostringstream out;
  out.precision(6);  // 1000 and 0.05, never 1e+03
  out << v;
  return out.str();
}

// A y (or x) axis mapping data to pixels, linear or log10.
struct Axis {
  double lo = 0, hi = 1;
  bool log = false;
  double p0 = 0, p1 = 1;  // pixel range (p0 for lo)
  double map(double v) const {
    const double a = log ? std::log10(v) : v;
    return p0 + (a - lo) / (hi - lo) * (p1 - p0);
  }
  std::vector<double> ticks() const {  // data values
    std::vector<double> out;
    if (log) {
      for (int e = static_cast<int>(std::floor(lo)); e <= static_cast<int>(std::ceil(hi)); ++e)
        if (e >= lo - 1e-9 && e <= hi + 1e-9) out.push_back(std::pow(10.0, e));
      return out;
    }
    const double span = hi - lo;
    const double raw = span / 5;
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    const double step = raw / mag < 2 ? 2 * mag : raw / mag < 5 ? 5 * mag : 10 * mag;
    for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * span; t += step)
      out.push_back(std::abs(t) < 1e-12 * step ? 0 : t);
    return out;
  }
};

Axis makeAxis(std::vector<double> values, bool log, double p0, double p1) {
  Axis a;
  a.log = log;
  a.p0 = p0;
  a.p1 = p1;
  std::vector<double> v;
  for (double x : values)
    if (std::isfinite(x) && (!log || x > 0)) v.push_back(log ? std::log10(x) : x);
  if (v.empty()) return a;
  a.lo = *std::min_element(v.begin(), v.end());
  a.hi = *std::max_element(v.begin(), v.end());
  if (!log) a.lo = std::min(a.lo, 0.0);
  if (a.hi - a.lo < 1e-12) a.hi = a.lo + (log ? 1.0 : std::max(1.0, std::abs(a.lo)));
  const double pad = 0.05 * (a.hi - a.lo);
  if (log) a.lo -= pad;
  a.hi += pad;
  if (log) {  // whole decades look clearer when the range is wide
    if (a.hi - a.lo > 2) a.lo = std::floor(a.lo), a.hi = std::ceil(a.hi);
  }
  return a;
}

void frame(SvgDocument& svg, const std::string& title, const std::string& x_label,
           const std::string& y_label) {
  svg.rect(0, 0, kW, kH, R"(fill="white")");
  svg.text(kW / 2, 22, title, R"(font-family="sans-serif" font-size="15")", "middle");
  svg.text(kW / 2, kH - 10, x_label, R"(font-family="sans-serif" font-size="12")", "middle");
  svg.beginGroup("transform=\"translate(18," + std::to_string(static_cast<int>((kTop + kH - kBottom) / 2)) +
                 ") rotate(-90)\"");
  svg.text(0, 0, y_label, R"(font-family="sans-serif" font-size="12")", "middle");
  svg.endGroup();
  svg.rect(kLeft, kTop, kW - kLeft - kRight, kH - kTop - kBottom, R"(fill="none" stroke="#444")");
}

void yTicks(SvgDocument& svg, const Axis& y) {
  for (double t : y.ticks()) {
    const double py = y.map(t);
    svg.line(kLeft - 4, py, kW - kRight, py, R"(stroke="#ddd")");
    svg.text(kLeft - 6, py + 4, tickText(t), R"(font-family="sans-serif" font-size="10")", "end");
  }
}

void xTicks(SvgDocument& svg, const Axis& x) {
  for (double t : x.ticks()) {
    const double px = x.map(t);
    svg.line(px, kH - kBottom, px, kH - kBottom + 4, R"(stroke="#444")");
    svg.text(px, kH - kBottom + 16, tickText(t), R"(font-family="sans-serif" font-size="10")", "middle");
  }
}

void legend(SvgDocument& svg, const std::vector<std::string>& names) {
  double x = kLeft;
  const double y = kH - kBottom + 36;
  for (std::size_t i = 0; i < names.size(); ++i) {
    svg.rect(x, y - 9, 10, 10, "fill=\"" + color(i) + "\"");
    svg.text(x + 14, y, names[i], R"(font-family="sans-serif" font-size="11")");
    x += 24 + 7.0 * names[i].size();
  }
}

// Linear interpolation between order statistics of sorted `v` (same rule as the summary's).
double sortedQuantile(const std::vector<double>& v, double q) {
  const double pos = q * (v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

std::vector<double> finite(const std::vector<double>& v, bool positive) {
  std::vector<double> out;
  for (double x : v)
    if (std::isfinite(x) && (!positive || x > 0)) out.push_back(x);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

std::string color(std::size_t i) {
  static const char* kColors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                  "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  return kColors[i % 10];
}

SvgDocument boxStripPlot(const std::string& title, const std::string& y_label,
                         const std::vector<Series>& series, bool log_scale) {
  SvgDocument svg(kW, kH);
  frame(svg, title, "", y_label);
  std::vector<double> all;
  for (const auto& s : series) all.insert(all.end(), s.values.begin(), s.values.end());
  const Axis y = makeAxis(all, log_scale, kH - kBottom, kTop);
  yTicks(svg, y);
  const double slot = (kW - kLeft - kRight) / std::max<std::size_t>(1, series.size());
  for (std::size_t i = 0; i < series.size(); ++i) {
    const double cx = kLeft + slot * (i + 0.5);
    const std::vector<double> v = finite(series[i].values, log_scale);
    svg.text(cx, kH - kBottom + 16, series[i].name, R"(font-family="sans-serif" font-size="11")", "middle");
    svg.text(cx, kH - kBottom + 30, "n=" + std::to_string(v.size()),
             R"(font-family="sans-serif" font-size="9")", "middle");
    if (v.empty()) continue;
    // Strip: deterministic jitter from the value's rank.
    for (std::size_t k = 0; k < v.size(); ++k) {
      const double jitter = (static_cast<double>((k * 7919) % 101) / 100.0 - 0.5) * slot * 0.5;
      svg.circle(cx + jitter, y.map(v[k]), 1.6, "fill=\"" + color(i) + "\" fill-opacity=\"0.35\"");
    }
    const double q1 = sortedQuantile(v, 0.25), q2 = sortedQuantile(v, 0.5), q3 = sortedQuantile(v, 0.75);
    const double iqr = q3 - q1;
    double lo = q1, hi = q3;
    for (double x : v) {
      if (x >= q1 - 1.5 * iqr) lo = std::min(lo, x);
      if (x <= q3 + 1.5 * iqr) hi = std::max(hi, x);
    }
    const double bw = slot * 0.3;
    const std::string stroke = "stroke=\"" + color(i) + "\" stroke-width=\"1.5\"";
    svg.rect(cx - bw / 2, y.map(q3), bw, std::max(0.5, y.map(q1) - y.map(q3)), "fill=\"none\" " + stroke);
    svg.line(cx - bw / 2, y.map(q2), cx + bw / 2, y.map(q2), "stroke=\"black\" stroke-width=\"2\"");
    svg.line(cx, y.map(q3), cx, y.map(hi), stroke);
    svg.line(cx, y.map(q1), cx, y.map(lo), stroke);
  }
  return svg;
}

SvgDocument curvePlot(const std::string& title, const std::string& x_label, const std::string& y_label,
                      const std::vector<Curve>& curves, bool steps) {
  SvgDocument svg(kW, kH);
  frame(svg, title, x_label, y_label);
  std::vector<double> xs, ys;
  for (const auto& c : curves)
    for (const auto& [x, y] : c.points) xs.push_back(x), ys.push_back(y);
  const Axis x = makeAxis(xs, false, kLeft, kW - kRight);
  Axis y = makeAxis(ys, false, kH - kBottom, kTop);
  if (!ys.empty()) {  // costs: zoom to the data rather than from 0
    const auto [mn, mx] = std::minmax_element(ys.begin(), ys.end());
    const double pad = std::max(1e-6, 0.05 * (*mx - *mn));
    y.lo = *mn - pad;
    y.hi = *mx + pad;
  }
  xTicks(svg, x);
  yTicks(svg, y);
  std::vector<std::string> names;
  for (std::size_t i = 0; i < curves.size(); ++i) {
    names.push_back(curves[i].name);
    std::vector<std::pair<double, double>> px;
    for (std::size_t k = 0; k < curves[i].points.size(); ++k) {
      const auto [cx, cy] = curves[i].points[k];
      if (!std::isfinite(cx) || !std::isfinite(cy)) continue;
      if (steps && !px.empty()) px.emplace_back(x.map(cx), px.back().second);
      px.emplace_back(x.map(cx), y.map(cy));
    }
    svg.polyline(px, "fill=\"none\" stroke=\"" + color(i) + "\" stroke-width=\"1.8\"");
  }
  legend(svg, names);
  return svg;
}

SvgDocument histogram(const std::string& title, const std::string& x_label, const std::vector<Series>& series,
                      int bins, bool log_x, bool normalize) {
  SvgDocument svg(kW, kH);
  frame(svg, title, x_label, normalize ? "fraction" : "count");
  std::vector<double> all;
  for (const auto& s : series) all.insert(all.end(), s.values.begin(), s.values.end());
  const Axis x = makeAxis(all, log_x, kLeft, kW - kRight);
  bins = std::max(1, bins);
  std::vector<std::vector<double>> counts(series.size(), std::vector<double>(bins, 0.0));
  double top = 0;
  for (std::size_t i = 0; i < series.size(); ++i) {
    const std::vector<double> v = finite(series[i].values, log_x);
    for (double val : v) {
      const double a = log_x ? std::log10(val) : val;
      int b = static_cast<int>((a - x.lo) / (x.hi - x.lo) * bins);
      counts[i][std::clamp(b, 0, bins - 1)] += 1;
    }
    for (double& c : counts[i]) {
      if (normalize && !v.empty()) c /= v.size();
      top = std::max(top, c);
    }
  }
  Axis y;
  y.lo = 0;
  y.hi = top > 0 ? top * 1.05 : 1;
  y.p0 = kH - kBottom;
  y.p1 = kTop;
  xTicks(svg, x);
  yTicks(svg, y);
  std::vector<std::string> names;
  const double bw = (kW - kLeft - kRight) / bins;
  for (std::size_t i = 0; i < series.size(); ++i) {
    names.push_back(series[i].name);
    std::vector<std::pair<double, double>> px = {{kLeft, y.map(0)}};
    for (int b = 0; b < bins; ++b) {
      px.emplace_back(kLeft + b * bw, y.map(counts[i][b]));
      px.emplace_back(kLeft + (b + 1) * bw, y.map(counts[i][b]));
    }
    px.emplace_back(kW - kRight, y.map(0));
    svg.polyline(px, "fill=\"" + color(i) + "\" fill-opacity=\"0.15\" stroke=\"" + color(i) +
                         "\" stroke-width=\"1.5\"");
  }
  legend(svg, names);
  return svg;
}

}  // namespace mavplan::bench::plots

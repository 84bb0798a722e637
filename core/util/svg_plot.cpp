#include "core/util/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace vantage {

namespace {

std::string escapeXml(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string number(double v, int precision = 6) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", precision, std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) { lo = std::min(lo, v), hi = std::max(hi, v); }
  bool empty() const { return lo > hi; }
};

std::vector<double> axisTicks(Range r, bool fromZero) {
  if (r.empty()) r = {0.0, 1.0};
  if (fromZero && r.lo >= 0) r.lo = 0.0;
  if (r.hi - r.lo <= 0) r.hi = r.lo + (r.lo == 0 ? 1.0 : std::abs(r.lo) * 0.1);
  return niceTicks(r.lo, r.hi);
}

}  // namespace

std::vector<double> niceTicks(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {0.0, 1.0};
  if (hi < lo) std::swap(lo, hi);
  if (hi == lo) hi = lo + 1.0;
  const double raw = (hi - lo) / std::max(target, 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * magnitude;
    if (step >= raw) break;
  }
  const double first = std::floor(lo / step + 1e-9) * step;
  std::vector<double> ticks;
  for (int i = 0;; ++i) {
    const double t = first + i * step;
    ticks.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
    if (t >= hi - step * 1e-9) break;
  }
  return ticks;
}

std::string renderSvgPlot(const SvgPlot& plot) {
  Range xr, yr;
  for (const SvgSeries& s : plot.series) {
    const size_t n = std::min(s.x.size(), s.y.size());
    for (size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      xr.add(s.x[i]);
      yr.add(s.y[i]);
    }
  }
  const std::vector<double> xt = axisTicks(xr, plot.xFromZero);
  const std::vector<double> yt = axisTicks(yr, plot.yFromZero);
  const double x0 = xt.front(), x1 = xt.back(), y0 = yt.front(), y1 = yt.back();

  const double W = plot.widthPx, H = plot.heightPx;
  const double left = 80, right = W - 30, top = 50, bottom = H - 60;
  auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * (right - left); };
  auto py = [&](double y) { return bottom - (y - y0) / (y1 - y0) * (bottom - top); };

  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << plot.widthPx << "\" height=\""
    << plot.heightPx << "\" viewBox=\"0 0 " << plot.widthPx << " " << plot.heightPx
    << "\" font-family=\"sans-serif\" font-size=\"13\">\n";
  o << "<rect x=\"0\" y=\"0\" width=\"" << W << "\" height=\"" << H << "\" fill=\"white\"/>\n";
  o << "<text class=\"title\" x=\"" << number(W / 2) << "\" y=\"28\" text-anchor=\"middle\" "
    << "font-size=\"16\" font-weight=\"bold\">" << escapeXml(plot.title) << "</text>\n";

  // Grid and ticks.
  for (double t : xt) {
    const std::string x = number(px(t));
    o << "<line x1=\"" << x << "\" y1=\"" << number(top) << "\" x2=\"" << x << "\" y2=\""
      << number(bottom) << "\" stroke=\"#e0e0e0\"/>\n";
    o << "<line x1=\"" << x << "\" y1=\"" << number(bottom) << "\" x2=\"" << x << "\" y2=\""
      << number(bottom + 5) << "\" stroke=\"black\"/>\n";
    o << "<text class=\"tick x\" x=\"" << x << "\" y=\"" << number(bottom + 20)
      << "\" text-anchor=\"middle\">" << number(t) << "</text>\n";
  }
  for (double t : yt) {
    const std::string y = number(py(t));
    o << "<line x1=\"" << number(left) << "\" y1=\"" << y << "\" x2=\"" << number(right)
      << "\" y2=\"" << y << "\" stroke=\"#e0e0e0\"/>\n";
    o << "<line x1=\"" << number(left - 5) << "\" y1=\"" << y << "\" x2=\"" << number(left)
      << "\" y2=\"" << y << "\" stroke=\"black\"/>\n";
    o << "<text class=\"tick y\" x=\"" << number(left - 8) << "\" y=\"" << number(py(t) + 4)
      << "\" text-anchor=\"end\">" << number(t) << "</text>\n";
  }
  o << "<rect class=\"plot-area\" x=\"" << number(left) << "\" y=\"" << number(top) << "\" width=\""
    << number(right - left) << "\" height=\"" << number(bottom - top)
    << "\" fill=\"none\" stroke=\"black\"/>\n";
  o << "<text class=\"label x\" x=\"" << number((left + right) / 2) << "\" y=\"" << number(H - 18)
    << "\" text-anchor=\"middle\">" << escapeXml(plot.xLabel) << "</text>\n";
  o << "<text class=\"label y\" x=\"18\" y=\"" << number((top + bottom) / 2)
    << "\" text-anchor=\"middle\" transform=\"rotate(-90 18 " << number((top + bottom) / 2)
    << ")\">" << escapeXml(plot.yLabel) << "</text>\n";

  // Series, then the legend on top of them.
  for (const SvgSeries& s : plot.series) {
    o << "<polyline class=\"series\" data-name=\"" << escapeXml(s.name) << "\" fill=\"none\" "
      << "stroke=\"" << escapeXml(s.color) << "\" stroke-width=\"1.5\" points=\"";
    const size_t n = std::min(s.x.size(), s.y.size());
    bool first = true;
    for (size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      if (!first) o << ' ';
      first = false;
      o << number(px(s.x[i]), 7) << ',' << number(py(s.y[i]), 7);
    }
    o << "\"/>\n";
  }
  // About 7 px per character of the legend's 12 px font.
  size_t longest = 0;
  for (const auto& series : plot.series) longest = std::max(longest, series.name.size());
  const double legendW = std::max(150.0, 60.0 + 7.0 * static_cast<double>(longest)), rowH = 20;
  const double lx = right - legendW - 10, ly = top + 10;
  o << "<g class=\"legend\">\n<rect x=\"" << number(lx) << "\" y=\"" << number(ly) << "\" width=\""
    << number(legendW) << "\" height=\""
    << number(rowH * static_cast<double>(plot.series.size()) + 10)
    << "\" fill=\"white\" fill-opacity=\"0.85\" stroke=\"#888\"/>\n";
  for (size_t i = 0; i < plot.series.size(); ++i) {
    const double y = ly + 15 + rowH * static_cast<double>(i);
    o << "<line x1=\"" << number(lx + 10) << "\" y1=\"" << number(y) << "\" x2=\""
      << number(lx + 40) << "\" y2=\"" << number(y) << "\" stroke=\""
      << escapeXml(plot.series[i].color) << "\" stroke-width=\"2\"/>\n";
    o << "<text class=\"legend-entry\" x=\"" << number(lx + 48) << "\" y=\"" << number(y + 4)
      << "\">" << escapeXml(plot.series[i].name) << "</text>\n";
  }
  o << "</g>\n</svg>\n";
  return o.str();
}

}  // namespace vantage

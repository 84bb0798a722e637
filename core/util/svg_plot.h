// A small SVG line-plot writer for reports readable without the data (e.g. vantage-track's
// error.svg in the style of the paper's Figure 8): line series, axes with ticks and
// labels, a legend and a title. Pure text, no dependency.
#pragma once

#include <string>
#include <vector>

namespace vantage {

struct SvgSeries {
  std::string name;               // legend text
  std::string color = "#1f77b4";  // any SVG colour
  std::vector<double> x, y;       // same length; pairs with a non-finite value are skipped
};

struct SvgPlot {
  std::string title, xLabel, yLabel;
  int widthPx = 900, heightPx = 500;
  // Each axis covers [0, max] when all data are >= 0 and yFromZero/xFromZero, else the
  // data's range, widened to whole ticks.
  bool xFromZero = true, yFromZero = true;
  std::vector<SvgSeries> series;
};

// Round tick values ("nice numbers": 1, 2 or 5 times a power of ten) covering [lo, hi]:
// the step is the smallest such number >= (hi - lo) / target, the first tick <= lo and the
// last >= hi.
std::vector<double> niceTicks(double lo, double hi, int target = 6);

// The plot as a standalone SVG document. Each series is one <polyline class="series">
// with a data-name attribute and one point per finite pair; the plot area is the
// <rect class="plot-area">; tick labels are <text class="tick x|y">.
std::string renderSvgPlot(const SvgPlot& plot);

}  // namespace vantage

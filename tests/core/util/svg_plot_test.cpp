#include "core/util/svg_plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <sstream>

namespace vantage {
namespace {

std::string attribute(const std::string& element, const std::string& name) {
  const std::regex re(" " + name + "=\"([^\"]*)\"");
  std::smatch m;
  return std::regex_search(element, m, re) ? m[1].str() : std::string();
}

std::vector<std::string> elements(const std::string& svg, const std::string& tag) {
  std::vector<std::string> out;
  const std::regex re("<" + tag + "\\b[^>]*>");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator();
       ++it)
    out.push_back(it->str());
  return out;
}

TEST(NiceTicks, CoverTheRangeWithRoundSteps) {
  const std::vector<double> t = niceTicks(0.0, 37.3);
  ASSERT_GE(t.size(), 3u);
  EXPECT_LE(t.front(), 0.0);
  EXPECT_GE(t.back(), 37.3);
  EXPECT_DOUBLE_EQ(t[1] - t[0], 10.0);  // the smallest 1-2-5 step >= 37.3 / 6
  const std::vector<double> u = niceTicks(-0.013, 0.021);
  EXPECT_LE(u.front(), -0.013);
  EXPECT_GE(u.back(), 0.021);
  EXPECT_NEAR(u[1] - u[0], 0.01, 1e-12);  // >= 0.034 / 6
  const std::vector<double> w = niceTicks(0.0, 3.0, 6);
  EXPECT_EQ(w, (std::vector<double>{0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0}));
}

TEST(SvgPlot, SeriesAxesAndLegendAreInTheDocument) {
  SvgPlot plot;
  plot.title = "Error & <drift>";
  plot.xLabel = "time (min)";
  plot.yLabel = "error (px)";
  SvgSeries a{"without correction", "#d62728", {}, {}}, b{"with correction", "#1f77b4", {}, {}};
  for (int i = 0; i < 200; ++i) {
    a.x.push_back(0.05 * i);
    a.y.push_back(0.2 * i);
    b.x.push_back(0.05 * i);
    b.y.push_back(1.0 + std::sin(i));
  }
  b.y[7] = NAN;  // skipped
  plot.series = {a, b};
  const std::string svg = renderSvgPlot(plot);

  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find("Error &amp; &lt;drift&gt;"), std::string::npos);
  EXPECT_NE(svg.find(">time (min)<"), std::string::npos);
  EXPECT_NE(svg.find(">without correction<"), std::string::npos);
  EXPECT_NE(svg.find(">with correction<"), std::string::npos);

  const std::vector<std::string> lines = elements(svg, "polyline");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(attribute(lines[0], "data-name"), "without correction");
  EXPECT_EQ(attribute(lines[1], "data-name"), "with correction");

  std::vector<std::string> areas;
  for (const std::string& r : elements(svg, "rect"))
    if (attribute(r, "class") == "plot-area") areas.push_back(r);
  ASSERT_EQ(areas.size(), 1u);
  const double left = std::stod(attribute(areas[0], "x")),
               top = std::stod(attribute(areas[0], "y"));
  const double right = left + std::stod(attribute(areas[0], "width"));
  const double bottom = top + std::stod(attribute(areas[0], "height"));
  size_t expected[2] = {200, 199};
  for (int s = 0; s < 2; ++s) {
    std::istringstream points(attribute(lines[static_cast<size_t>(s)], "points"));
    std::string pair;
    size_t n = 0;
    double maxY = -1e9, minY = 1e9;
    while (points >> pair) {
      const auto comma = pair.find(',');
      const double x = std::stod(pair.substr(0, comma)), y = std::stod(pair.substr(comma + 1));
      EXPECT_GE(x, left - 1e-6);
      EXPECT_LE(x, right + 1e-6);
      EXPECT_GE(y, top - 1e-6);
      EXPECT_LE(y, bottom + 1e-6);
      maxY = std::max(maxY, y), minY = std::min(minY, y);
      ++n;
    }
    EXPECT_EQ(n, expected[s]);
    EXPECT_LE(maxY - minY, bottom - top + 1e-6);
  }

  // The axis labels span the data: x 0..9.95, y 0..39.8.
  std::vector<double> xs, ys;
  const std::regex tick("<text class=\"tick (x|y)\"[^>]*>([^<]*)</text>");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), tick); it != std::sregex_iterator();
       ++it)
    ((*it)[1] == "x" ? xs : ys).push_back(std::stod((*it)[2]));
  ASSERT_GE(xs.size(), 3u);
  ASSERT_GE(ys.size(), 3u);
  EXPECT_LE(*std::min_element(xs.begin(), xs.end()), 0.0);
  EXPECT_GE(*std::max_element(xs.begin(), xs.end()), 9.95);
  EXPECT_LE(*std::min_element(ys.begin(), ys.end()), 0.0);
  EXPECT_GE(*std::max_element(ys.begin(), ys.end()), 39.8);
}

TEST(SvgPlot, EmptyPlotIsStillADocument) {
  SvgPlot plot;
  plot.series = {SvgSeries{"nothing", "black", {}, {}}};
  const std::string svg = renderSvgPlot(plot);
  EXPECT_EQ(elements(svg, "polyline").size(), 1u);
  EXPECT_EQ(attribute(elements(svg, "polyline")[0], "points"), "");
}

}  // namespace
}  // namespace vantage

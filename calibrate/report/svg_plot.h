// A small SVG line/scatter plot and horizontal bar chart writer for the reports (the browser
// page uses a chart library; report.md needs only static figures).
#pragma once

#include <string>
#include <vector>

namespace demcal::report {

struct Series {
  std::string label;
  std::vector<double> x, y;
  std::string colour = "#1f77b4";
  bool line = true;     ///< joined by a polyline
  bool markers = false; ///< dots at the points
  bool dashed = false;
};

struct Band {  ///< a horizontal band, e.g. the measured angle ± its uncertainty
  double y_lo, y_hi;
  std::string colour = "#d62728";
  std::string label;
};

struct VLine {
  double x;
  std::string colour = "#2ca02c";
  std::string label;
};

struct Plot {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  std::vector<Band> bands;
  std::vector<VLine> vlines;
  std::vector<std::pair<double, double>> x_spans;  ///< shaded x intervals (e.g. the coefficient's interval)
};

/// SVG text of the plot (640 × 400 px), axes scaled to the data with a 5 % margin.
std::string to_svg(const Plot& p);

/// One bar of a horizontal bar chart: from `lo` to `hi` along x, with a whisker of half-length
/// `lo_err` at lo and `hi_err` at hi (a tornado chart's term: its deltas ± their se).
struct Bar {
  std::string label;
  double lo = 0, hi = 0;
  double lo_err = 0, hi_err = 0;
  std::string colour = "#1f77b4";
};

struct BarChart {
  std::string title, x_label;
  std::vector<Bar> bars;      ///< top to bottom
  std::vector<VLine> vlines;  ///< labelled above the frame
};

/// SVG text of the bar chart (640 px wide, 24 px per bar), x scaled to the bars, whiskers and
/// lines with a 5 % margin; labels left of the bars.
std::string to_svg(const BarChart& c);

}  // namespace demcal::report

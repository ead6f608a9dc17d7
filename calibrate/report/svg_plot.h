// A small SVG line/scatter plot writer for the calibration report (the browser page uses a
// chart library; report.md needs only static figures).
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

}  // namespace demcal::report

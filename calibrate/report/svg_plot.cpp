#include "calibrate/report/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace demcal::report {

namespace {

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}

double nice_step(double range) {
  const double raw = range / 6.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * mag >= raw) return m * mag;
  }
  return 10 * mag;
}

}  // namespace

std::string to_svg(const Plot& p) {
  const double W = 640, H = 400, L = 70, R = 20, T = 40, B = 55;
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  auto take_x = [&](double v) { if (std::isfinite(v)) x0 = std::min(x0, v), x1 = std::max(x1, v); };
  auto take_y = [&](double v) { if (std::isfinite(v)) y0 = std::min(y0, v), y1 = std::max(y1, v); };
  for (const Series& s : p.series) {
    for (double v : s.x) take_x(v);
    for (double v : s.y) take_y(v);
  }
  for (const Band& b : p.bands) take_y(b.y_lo), take_y(b.y_hi);
  for (const VLine& v : p.vlines) take_x(v.x);
  for (const auto& sp : p.x_spans) take_x(sp.first), take_x(sp.second);
  if (!(x1 > x0)) x0 -= 1, x1 += 1;
  if (!(y1 > y0)) y0 -= 1, y1 += 1;
  const double mx = 0.05 * (x1 - x0), my = 0.08 * (y1 - y0);
  x0 -= mx, x1 += mx, y0 -= my, y1 += my;
  auto X = [&](double v) { return L + (v - x0) / (x1 - x0) * (W - L - R); };
  auto Y = [&](double v) { return H - B - (v - y0) / (y1 - y0) * (H - T - B); };
  std::ostringstream o;
  char buf[256];
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o << "<text x=\"" << W / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">" << esc(p.title) << "</text>\n";
  for (const auto& sp : p.x_spans) {
    std::snprintf(buf, sizeof buf, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"#2ca02c\" opacity=\"0.12\"/>\n",
                  X(sp.first), T, X(sp.second) - X(sp.first), H - T - B);
    o << buf;
  }
  for (const Band& b : p.bands) {
    std::snprintf(buf, sizeof buf, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"%s\" opacity=\"0.15\"/>\n",
                  L, Y(b.y_hi), W - L - R, Y(b.y_lo) - Y(b.y_hi), b.colour.c_str());
    o << buf;
  }
  // Axes and ticks.
  std::snprintf(buf, sizeof buf, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" stroke=\"black\"/>\n",
                L, T, W - L - R, H - T - B);
  o << buf;
  const double sx = nice_step(x1 - x0), sy = nice_step(y1 - y0);
  for (double v = std::ceil(x0 / sx) * sx; v <= x1; v += sx) {
    std::snprintf(buf, sizeof buf, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ccc\"/><text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%g</text>\n",
                  X(v), T, X(v), H - B, X(v), H - B + 16, std::abs(v) < 1e-12 * sx ? 0.0 : v);
    o << buf;
  }
  for (double v = std::ceil(y0 / sy) * sy; v <= y1; v += sy) {
    std::snprintf(buf, sizeof buf, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ccc\"/><text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%g</text>\n",
                  L, Y(v), W - R, Y(v), L - 6, Y(v) + 4, std::abs(v) < 1e-12 * sy ? 0.0 : v);
    o << buf;
  }
  o << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 15 << "\" text-anchor=\"middle\">" << esc(p.x_label) << "</text>\n";
  o << "<text transform=\"translate(18," << (T + H - B) / 2 << ") rotate(-90)\" text-anchor=\"middle\">" << esc(p.y_label)
    << "</text>\n";
  for (const VLine& v : p.vlines) {
    std::snprintf(buf, sizeof buf, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" stroke-width=\"2\"/>\n",
                  X(v.x), T, X(v.x), H - B, v.colour.c_str());
    o << buf;
  }
  // Series and legend.
  double ly = T + 16;
  for (const Series& s : p.series) {
    if (s.line && s.x.size() > 1) {
      o << "<polyline fill=\"none\" stroke=\"" << s.colour << "\" stroke-width=\"1.6\""
        << (s.dashed ? " stroke-dasharray=\"6,4\"" : "") << " points=\"";
      for (size_t k = 0; k < s.x.size(); ++k) {
        if (!std::isfinite(s.y[k])) continue;
        std::snprintf(buf, sizeof buf, "%.1f,%.1f ", X(s.x[k]), Y(s.y[k]));
        o << buf;
      }
      o << "\"/>\n";
    }
    if (s.markers) {
      for (size_t k = 0; k < s.x.size(); ++k) {
        if (!std::isfinite(s.y[k])) continue;
        std::snprintf(buf, sizeof buf, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3.5\" fill=\"%s\"/>\n", X(s.x[k]), Y(s.y[k]),
                      s.colour.c_str());
        o << buf;
      }
    }
    if (!s.label.empty()) {
      std::snprintf(buf, sizeof buf, "<rect x=\"%.1f\" y=\"%.1f\" width=\"12\" height=\"3\" fill=\"%s\"/><text x=\"%.1f\" y=\"%.1f\">",
                    W - R - 190, ly - 4, s.colour.c_str(), W - R - 172, ly);
      o << buf << esc(s.label) << "</text>\n";
      ly += 16;
    }
  }
  for (const Band& b : p.bands) {
    if (b.label.empty()) continue;
    std::snprintf(buf, sizeof buf, "<rect x=\"%.1f\" y=\"%.1f\" width=\"12\" height=\"8\" fill=\"%s\" opacity=\"0.3\"/><text x=\"%.1f\" y=\"%.1f\">",
                  W - R - 190, ly - 8, b.colour.c_str(), W - R - 172, ly);
    o << buf << esc(b.label) << "</text>\n";
    ly += 16;
  }
  o << "</svg>\n";
  return o.str();
}

std::string to_svg(const BarChart& c) {
  const double W = 640, L = 200, R = 20, T = 56, B = 45, row = 24;
  const double H = T + B + row * static_cast<double>(std::max<size_t>(1, c.bars.size()));
  double x0 = 1e300, x1 = -1e300;
  auto take = [&](double v) { if (std::isfinite(v)) x0 = std::min(x0, v), x1 = std::max(x1, v); };
  for (const Bar& b : c.bars) take(b.lo - b.lo_err), take(b.lo + b.lo_err), take(b.hi - b.hi_err), take(b.hi + b.hi_err);
  for (const VLine& v : c.vlines) take(v.x);
  if (!(x1 > x0)) x0 -= 1, x1 += 1;
  const double mx = 0.05 * (x1 - x0);
  x0 -= mx, x1 += mx;
  auto X = [&](double v) { return L + (v - x0) / (x1 - x0) * (W - L - R); };
  std::ostringstream o;
  char buf[320];
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o << "<text x=\"" << W / 2 << "\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">" << esc(c.title) << "</text>\n";
  std::snprintf(buf, sizeof buf, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" stroke=\"black\"/>\n",
                L, T, W - L - R, H - T - B);
  o << buf;
  const double sx = nice_step(x1 - x0);
  for (double v = std::ceil(x0 / sx) * sx; v <= x1; v += sx) {
    std::snprintf(buf, sizeof buf, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ccc\"/><text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%g</text>\n",
                  X(v), T, X(v), H - B, X(v), H - B + 16, std::abs(v) < 1e-12 * sx ? 0.0 : v);
    o << buf;
  }
  o << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 10 << "\" text-anchor=\"middle\">" << esc(c.x_label) << "</text>\n";
  for (size_t k = 0; k < c.vlines.size(); ++k) {
    const VLine& v = c.vlines[k];
    std::snprintf(buf, sizeof buf, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" stroke-width=\"2\"/>"
                  "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\" fill=\"%s\">",
                  X(v.x), T, X(v.x), H - B, v.colour.c_str(), X(v.x), T - 6 - 13.0 * static_cast<double>(k), v.colour.c_str());
    o << buf << esc(v.label) << "</text>\n";
  }
  for (size_t k = 0; k < c.bars.size(); ++k) {
    const Bar& b = c.bars[k];
    const double y = T + row * (static_cast<double>(k) + 0.5);
    const double a = X(std::min(b.lo, b.hi)), e = X(std::max(b.lo, b.hi));
    std::snprintf(buf, sizeof buf, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">", L - 6, y + 4);
    o << buf << esc(b.label.size() > 30 ? b.label.substr(0, 29) + "…" : b.label) << "</text>\n";
    std::snprintf(buf, sizeof buf, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"14\" fill=\"%s\" opacity=\"0.75\"/>\n",
                  a, y - 7, std::max(1.0, e - a), b.colour.c_str());
    o << buf;
    for (const auto& [at, err] : {std::pair{b.lo, b.lo_err}, std::pair{b.hi, b.hi_err}}) {
      if (!(err > 0)) continue;
      std::snprintf(buf, sizeof buf, "<path d=\"M%.1f %.1fV%.1fM%.1f %.1fH%.1fM%.1f %.1fV%.1f\" stroke=\"black\" fill=\"none\"/>\n",
                    X(at - err), y - 4, y + 4, X(at - err), y, X(at + err), X(at + err), y - 4, y + 4);
      o << buf;
    }
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace demcal::report

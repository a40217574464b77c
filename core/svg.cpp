#include "cafes/core/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace cafes::svg {

namespace {
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

std::string tick_label(double v, double step) {
  char buf[32];
  const int decimals = step >= 1 ? 0 : std::min(6, static_cast<int>(std::ceil(-std::log10(step))));
  std::snprintf(buf, sizeof buf, "%.*f", decimals, std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}
}  // namespace

std::string colour(std::size_t i) {
  static const char* palette[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00",
                                  "#56B4E9", "#F0E442", "#000000", "#8C564B", "#7F7F7F"};
  return palette[i % (sizeof palette / sizeof palette[0])];
}

std::string escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

Document::Document(double width, double height) : width_(width), height_(height) {}

void Document::rect(double x, double y, double w, double h, const std::string& fill, const std::string& stroke,
                    double opacity, const std::string& title) {
  body_ += "<rect x=\"" + num(x) + "\" y=\"" + num(y) + "\" width=\"" + num(std::max(0.0, w)) + "\" height=\"" +
           num(std::max(0.0, h)) + "\" fill=\"" + fill + "\" stroke=\"" + stroke + "\"";
  if (opacity < 1.0) body_ += " fill-opacity=\"" + num(opacity) + "\"";
  if (title.empty()) {
    body_ += "/>\n";
  } else {
    body_ += "><title>" + escape(title) + "</title></rect>\n";
  }
}

void Document::line(double x1, double y1, double x2, double y2, const std::string& stroke, double width,
                    const std::string& dash) {
  body_ += "<line x1=\"" + num(x1) + "\" y1=\"" + num(y1) + "\" x2=\"" + num(x2) + "\" y2=\"" + num(y2) +
           "\" stroke=\"" + stroke + "\" stroke-width=\"" + num(width) + "\"";
  if (!dash.empty()) body_ += " stroke-dasharray=\"" + dash + "\"";
  body_ += "/>\n";
}

void Document::polyline(const std::vector<std::pair<double, double>>& points, const std::string& stroke,
                        double width, const std::string& dash) {
  if (points.empty()) return;
  body_ += "<polyline fill=\"none\" stroke=\"" + stroke + "\" stroke-width=\"" + num(width) +
           "\" stroke-linejoin=\"round\"";
  if (!dash.empty()) body_ += " stroke-dasharray=\"" + dash + "\"";
  body_ += " points=\"";
  for (const auto& [x, y] : points) body_ += num(x) + "," + num(y) + " ";
  body_ += "\"/>\n";
}

void Document::polygon(const std::vector<std::pair<double, double>>& points, const std::string& fill,
                       const std::string& stroke, double opacity) {
  if (points.empty()) return;
  body_ += "<polygon fill=\"" + fill + "\" stroke=\"" + stroke + "\"";
  if (opacity < 1.0) body_ += " fill-opacity=\"" + num(opacity) + "\"";
  body_ += " points=\"";
  for (const auto& [x, y] : points) body_ += num(x) + "," + num(y) + " ";
  body_ += "\"/>\n";
}

void Document::circle(double cx, double cy, double r, const std::string& fill, const std::string& stroke) {
  body_ += "<circle cx=\"" + num(cx) + "\" cy=\"" + num(cy) + "\" r=\"" + num(r) + "\" fill=\"" + fill +
           "\" stroke=\"" + stroke + "\"/>\n";
}

void Document::text(double x, double y, const std::string& text, double size, const std::string& anchor,
                    const std::string& fill, double rotate_deg) {
  body_ += "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" font-size=\"" + num(size) + "\" text-anchor=\"" +
           anchor + "\" fill=\"" + fill + "\"";
  if (rotate_deg != 0) body_ += " transform=\"rotate(" + num(rotate_deg) + " " + num(x) + " " + num(y) + ")\"";
  body_ += ">" + escape(text) + "</text>\n";
}

void Document::raw(const std::string& markup) { body_ += markup; }

std::string Document::str() const {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(width_) + "\" height=\"" + num(height_) +
         "\" viewBox=\"0 0 " + num(width_) + " " + num(height_) +
         "\" font-family=\"Helvetica, Arial, sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n" +
         body_ + "</svg>\n";
}

std::vector<double> nice_ticks(double lo, double hi, int count) {
  if (!(hi > lo)) hi = lo + 1.0;
  const double raw = (hi - lo) / std::max(1, count);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + 1e-9 * step; t += step) ticks.push_back(t);
  return ticks;
}

void Chart::draw(Document& doc, double x0, double y0, double w, double h) const {
  const double left = 70, right = 170, top = 36, bottom = 50;
  const double px = x0 + left, py = y0 + top, pw = w - left - right, ph = h - top - bottom;
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  for (const Series& s : series) {
    for (const auto& [x, y] : s.points) {
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      xmin = std::min(xmin, x), xmax = std::max(xmax, x), ymin = std::min(ymin, y), ymax = std::max(ymax, y);
    }
  }
  for (const auto& [y, label] : y_refs) ymin = std::min(ymin, y), ymax = std::max(ymax, y);
  if (!std::isfinite(xmin)) xmin = 0, xmax = 1, ymin = 0, ymax = 1;
  for (const auto& [x, label] : x_refs) {
    if (std::isfinite(x)) xmin = std::min(xmin, x), xmax = std::max(xmax, x);
  }
  if (y_from_zero) ymin = std::min(0.0, ymin);
  if (xmax <= xmin) xmax = xmin + 1;
  if (ymax <= ymin) ymax = ymin + 1;
  const std::vector<double> xt = nice_ticks(xmin, xmax), yt = nice_ticks(ymin, ymax);
  xmin = std::min(xmin, xt.front()), xmax = std::max(xmax, xt.back());
  ymin = std::min(ymin, yt.front()), ymax = std::max(ymax, yt.back());
  auto X = [&](double x) { return px + (x - xmin) / (xmax - xmin) * pw; };
  auto Y = [&](double y) { return py + ph - (y - ymin) / (ymax - ymin) * ph; };

  doc.text(x0 + w / 2, y0 + 22, title, 15, "middle");
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1, ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  for (double t : xt) {
    doc.line(X(t), py, X(t), py + ph, "#e5e5e5");
    doc.text(X(t), py + ph + 16, tick_label(t, xstep), 11, "middle");
  }
  for (double t : yt) {
    doc.line(px, Y(t), px + pw, Y(t), "#e5e5e5");
    doc.text(px - 6, Y(t) + 4, tick_label(t, ystep), 11, "end");
  }
  doc.rect(px, py, pw, ph, "none", "#444");
  doc.text(px + pw / 2, y0 + h - 10, x_label, 12, "middle");
  doc.text(x0 + 16, py + ph / 2, y_label, 12, "middle", "#222", -90);
  for (const auto& [y, label] : y_refs) {
    doc.line(px, Y(y), px + pw, Y(y), "#B00020", 1.2, "6,4");
    doc.text(px + pw - 4, Y(y) - 4, label, 11, "end", "#B00020");
  }
  for (const auto& [x, label] : x_refs) {
    if (!std::isfinite(x)) continue;
    doc.line(X(x), py, X(x), py + ph, "#888888", 0.8, "3,3");
    if (!label.empty()) doc.text(X(x) + 2, py + 10, label, 9, "start", "#555");
  }
  for (std::size_t i = 0; i < series.size(); ++i) {
    const Series& s = series[i];
    const std::string c = s.colour.empty() ? colour(i) : s.colour;
    std::vector<std::pair<double, double>> pts;
    for (const auto& [x, y] : s.points) {
      if (std::isfinite(x) && std::isfinite(y)) pts.emplace_back(X(x), Y(y));
    }
    doc.polyline(pts, c, 1.8, s.dash);
    if (s.markers) {
      for (const auto& [x, y] : pts) doc.circle(x, y, 2.5, c);
    }
    const double ly = py + 8 + 18.0 * static_cast<double>(i);
    doc.line(px + pw + 12, ly, px + pw + 36, ly, c, 2.5, s.dash);
    doc.text(px + pw + 42, ly + 4, s.label, 11);
  }
}

std::string Chart::render() const {
  Document doc(width, height);
  draw(doc, 0, 0, width, height);
  return doc.str();
}

}  // namespace cafes::svg

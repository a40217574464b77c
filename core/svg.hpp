#pragma once
/// A small SVG writer and an x–y chart on top of it, shared by every command that
/// draws (`scale`, `plan --svg`, `simulate --svg`, `design --svg`).
#include <string>
#include <utility>
#include <vector>

namespace cafes::svg {

/// Distinct, colour-blind-friendly colours; colour(i) cycles through them.
std::string colour(std::size_t i);
/// Escapes &, <, >, " for SVG text and attributes.
std::string escape(const std::string& text);

/// An SVG document built element by element (user units = pixels).
class Document {
 public:
  Document(double width, double height);
  void rect(double x, double y, double w, double h, const std::string& fill,
            const std::string& stroke = "none", double opacity = 1.0, const std::string& title = "");
  void line(double x1, double y1, double x2, double y2, const std::string& stroke, double width = 1.0,
            const std::string& dash = "");
  void polyline(const std::vector<std::pair<double, double>>& points, const std::string& stroke,
                double width = 1.5, const std::string& dash = "");
  void polygon(const std::vector<std::pair<double, double>>& points, const std::string& fill,
               const std::string& stroke = "none", double opacity = 1.0);
  void circle(double cx, double cy, double r, const std::string& fill, const std::string& stroke = "none");
  /// anchor: "start", "middle" or "end".
  void text(double x, double y, const std::string& text, double size = 12, const std::string& anchor = "start",
            const std::string& fill = "#222", double rotate_deg = 0);
  /// Raw element markup (already escaped).
  void raw(const std::string& markup);
  std::string str() const;
  double width() const { return width_; }
  double height() const { return height_; }

 private:
  double width_, height_;
  std::string body_;
};

/// "Nice" tick positions covering [lo, hi] with about `count` ticks.
std::vector<double> nice_ticks(double lo, double hi, int count = 6);

/// One data series of a Chart.
struct Series {
  std::string label;
  std::vector<std::pair<double, double>> points;  ///< (x, y) in data units
  std::string colour;                               ///< empty = automatic
  std::string dash;                                 ///< SVG stroke-dasharray, empty = solid
  bool markers = false;                             ///< draw a dot at each point
};

/// An x–y line chart with axes, ticks, labels, title and legend.
struct Chart {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  /// Horizontal reference lines: (y value, label).
  std::vector<std::pair<double, std::string>> y_refs;
  /// Vertical reference lines (event markers): (x value, label; label may be empty).
  std::vector<std::pair<double, std::string>> x_refs;
  double width = 720, height = 440;
  bool y_from_zero = false;
  /// Renders into `doc` inside the box (x0, y0, w, h); returns nothing.
  void draw(Document& doc, double x0, double y0, double w, double h) const;
  /// A stand-alone SVG document.
  std::string render() const;
};

}  // namespace cafes::svg

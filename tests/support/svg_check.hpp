#pragma once
// Reading back the SVG the charts write, for tests of their geometric promises: a
// small reader for the subset core/svg.* emits (elements, attributes, text, nested
// groups, path commands M/L/H/V/Z) and an independent WCAG 2.x contrast formula.
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace cafes::test {

struct SvgBox {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool overlaps(const SvgBox& o, double tol = 0.05) const {
    return x0 < o.x1 - tol && o.x0 < x1 - tol && y0 < o.y1 - tol && o.y0 < y1 - tol;
  }
  bool contains(double x, double y, double tol = 0.05) const {
    return x >= x0 - tol && x <= x1 + tol && y >= y0 - tol && y <= y1 + tol;
  }
};

struct SvgElement {
  std::string name;                          ///< "rect", "text", "path", ...
  std::map<std::string, std::string> attr;
  std::string text;                          ///< character content (text, title)
  std::vector<int> groups;                   ///< ids of the enclosing <g>, outermost first
  std::vector<std::string> classes;          ///< their class attributes ("" when none)
  std::map<std::string, std::string> inherited;  ///< fill/stroke of the nearest group that sets them
  double num(const std::string& key) const;  ///< attribute as a number (throws when absent)
  bool in(const std::string& cls) const;     ///< inside a group of that class
  std::string fill() const;                  ///< own fill, else inherited, else "black"
};

struct SvgDoc {
  std::vector<SvgElement> elements;          ///< document order; <g> elements are not listed
  /// Every point an element covers: rect corners, line ends, circle box, polyline,
  /// polygon and path vertices.
  static std::vector<std::pair<double, double>> points(const SvgElement& e);
  /// The rects of class "frame".
  std::vector<SvgBox> frames() const;
  /// Text of every <text> inside groups of class `cls`.
  std::vector<std::string> texts_in(const std::string& cls) const;
  /// All <text> contents.
  std::vector<std::string> texts() const;
};

SvgDoc parse_svg(const std::string& svg);

/// A placed label: its chip, text and colours.
struct SvgLabel {
  SvgBox chip;
  std::string text, ink, fill;
};
/// The groups of class "label" (chip rect + text).
std::vector<SvgLabel> svg_labels(const SvgDoc& doc);

/// WCAG 2.x contrast ratio of two "#rrggbb" / "#rgb" / "white" / "black" colours,
/// written here apart from core/svg.cpp.
double wcag_contrast(const std::string& a, const std::string& b);

}  // namespace cafes::test

#pragma once
/// SVG charts shared by every command that draws (`scale --svg`, `plan --svg`,
/// `simulate --svg`, `design --svg`): a small SVG writer, colours with WCAG contrast,
/// text metrics, label placement without overlaps, nice axes, legends and an x–y chart.
/// The conventions every chart follows are in docs/charts.md.
///
/// Coordinates are SVG user units (= CSS pixels), y down. Elements that tests and
/// tooling look for carry a `class`: `frame` (a plot's data rectangle), `legend`
/// (a legend group), `label` (a placed label group: its opaque `rect` chip and its
/// `text`).
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace cafes::svg {

// ---- colours ------------------------------------------------------------------------

/// An sRGB colour, components in [0, 1].
struct Rgb {
  double r = 0, g = 0, b = 0;
};

/// Reads "#rgb", "#rrggbb", "white" or "black"; throws std::invalid_argument otherwise.
Rgb parse_colour(const std::string& text);
/// "#rrggbb".
std::string to_hex(const Rgb& c);
/// `top` painted with opacity `alpha` (0..1) over the opaque `bottom`.
Rgb mix(const Rgb& top, const Rgb& bottom, double alpha);
/// WCAG 2.x relative luminance (linearised sRGB, 0.2126 R + 0.7152 G + 0.0722 B).
double relative_luminance(const Rgb& c);
/// WCAG 2.x contrast ratio (L1 + 0.05) / (L2 + 0.05), L1 the lighter; 1..21.
double contrast_ratio(const Rgb& a, const Rgb& b);
/// `colour` darkened (on light backgrounds) or lightened (on dark ones) just enough to
/// reach `min_ratio` against `background`; black or white when nothing nearer does.
std::string readable_on(const std::string& colour, const std::string& background, double min_ratio = 4.5);

/// Series colour i: ten distinct colour-blind-friendly colours (Okabe–Ito and
/// neighbours), then golden-angle hues so that every series of a long list keeps its
/// own colour. Always "#rrggbb".
std::string colour(std::size_t i);
/// Escapes &, <, >, " for SVG text and attributes.
std::string escape(const std::string& text);

// ---- geometry and text ---------------------------------------------------------------

/// An axis-aligned box, x0 <= x1, y0 <= y1.
struct Box {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
  /// Interiors intersect (boxes that only touch do not overlap).
  bool overlaps(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
  bool contains(const Box& o) const { return o.x0 >= x0 && o.x1 <= x1 && o.y0 >= y0 && o.y1 <= y1; }
  Box inflated(double d) const { return {x0 - d, y0 - d, x1 + d, y1 + d}; }
};

/// Advance width of `utf8` at font size `size_px`, from the advance widths of DejaVu
/// Sans (the sans-serif that librsvg and most Linux browsers fall back to; Helvetica
/// and Arial are narrower, so boxes err on the large side).
double text_width(const std::string& utf8, double size_px);
/// The box a text element covers: baseline at y, ascent 0.76 em, descent 0.24 em;
/// anchor "start", "middle" or "end".
Box text_box(double x, double y, const std::string& text, double size_px, const std::string& anchor = "start");
/// The chip of a label centred at (cx, cy): the text's box padded by `pad` (Document::label).
Box label_box(double cx, double cy, const std::string& text, double size_px, double pad = 1.5);

/// Places labels so that none overlaps another, an obstacle, or leaves the area.
/// Obstacles are boxes and line segments, each with an owner id, so that a label may
/// sit on what it labels (its own bar) but on nothing else. A uniform grid keeps
/// queries local, so thousands of labels place in linear time.
class LabelPlacer {
 public:
  explicit LabelPlacer(const Box& area, double cell_px = 48);
  void add_box(const Box& box, int owner = -1);
  /// A stroke from (x1, y1) to (x2, y2), `half_width` wide on each side.
  void add_segment(double x1, double y1, double x2, double y2, double half_width = 1.0, int owner = -1);
  /// Inside the area and clear of every obstacle and label, except those of `ignore_owner`.
  bool is_free(const Box& box, int ignore_owner = -2) const;
  /// The index of the first free candidate, which becomes an obstacle (owner -1);
  /// nullopt when none is free.
  std::optional<std::size_t> place(const std::vector<Box>& candidates, int ignore_owner = -2);

 private:
  struct Item {
    Box box;                  // bounding box (for segments: of the stroke)
    bool segment = false;
    double x1 = 0, y1 = 0, x2 = 0, y2 = 0, half_width = 0;
    int owner = -1;
  };
  bool hits(const Item& item, const Box& box) const;
  void insert(Item item);
  Box area_;
  double cell_;
  int cols_, rows_;
  std::vector<Item> items_;
  std::vector<std::vector<std::size_t>> grid_;
  mutable std::vector<unsigned> seen_;
  mutable unsigned stamp_ = 0;
};

// ---- SVG document ---------------------------------------------------------------------

/// An SVG document built element by element (user units = pixels). Coordinates are
/// written to a tenth of a pixel. An empty fill (rect, circle) inherits the group's.
class Document {
 public:
  Document(double width, double height);
  void rect(double x, double y, double w, double h, const std::string& fill, const std::string& stroke = "none",
            double opacity = 1.0, const std::string& title = "");
  void line(double x1, double y1, double x2, double y2, const std::string& stroke, double width = 1.0,
            const std::string& dash = "");
  void polyline(const std::vector<std::pair<double, double>>& points, const std::string& stroke, double width = 1.5,
                const std::string& dash = "");
  /// Several open polylines as one path element (compact for many pieces).
  void path(const std::vector<std::vector<std::pair<double, double>>>& pieces, const std::string& stroke,
            double width = 1.5, const std::string& dash = "", double opacity = 1.0);
  void polygon(const std::vector<std::pair<double, double>>& points, const std::string& fill,
               const std::string& stroke = "none", double opacity = 1.0, const std::string& title = "");
  void circle(double cx, double cy, double r, const std::string& fill, const std::string& stroke = "none");
  /// anchor: "start", "middle" or "end".
  void text(double x, double y, const std::string& text, double size = 12, const std::string& anchor = "start",
            const std::string& fill = "#222222", double rotate_deg = 0);
  /// A label: `text` on an opaque chip of colour `chip` covering `box` (from text_box,
  /// padded), in a group of class "label". The caller picks a text colour readable on
  /// the chip (readable_on).
  void label(const Box& box, const std::string& text, double size, const std::string& text_colour,
             const std::string& chip, const std::string& title = "");
  /// A plot's data rectangle (class "frame"), outlined.
  void frame(const Box& box);
  /// Opens a group with raw attributes (already escaped), e.g. `class="legend"`.
  void begin_group(const std::string& attributes);
  /// Opens a group clipped to `box`.
  void begin_clip(const Box& box);
  void end_group();
  /// Raw element markup (already escaped).
  void raw(const std::string& markup);
  std::string str() const;
  double width() const { return width_; }
  double height() const { return height_; }

 private:
  double width_, height_;
  std::string defs_, body_;
  int clips_ = 0;
};

// ---- axes, legends, charts ------------------------------------------------------------

/// A linear axis with "nice" ticks (1, 2, 2.5 or 5 times a power of ten).
struct Axis {
  double lo = 0, hi = 1;   ///< the drawn range, data units
  double step = 1;         ///< tick spacing
  std::vector<double> ticks;  ///< in [lo, hi]
  /// The tick's text with as many decimals as the step needs ("0.25", "100").
  std::string label(double v) const;
};
/// An axis covering [lo, hi] with about `count` ticks: the range is first widened by
/// `pad_fraction` of its length on each side, then (with `snap`) out to whole steps.
Axis nice_axis(double lo, double hi, int count = 6, double pad_fraction = 0.0, bool snap = true);

/// A legend: a column of swatches with their labels, and headings.
class Legend {
 public:
  enum class Swatch { none, line, box, circle, square, glyph };
  struct Entry {
    Swatch swatch = Swatch::none;
    std::string label;
    std::string colour;   ///< line/glyph colour, box/circle/square fill
    std::string stroke;   ///< box/circle/square outline ("none")
    std::string dash;     ///< line dash
    std::string glyph;    ///< Swatch::glyph: the character(s) drawn
    double width = 2.0;   ///< line width
    double opacity = 1.0; ///< box fill opacity
    bool heading = false;
  };
  void heading(const std::string& text);
  void line(const std::string& label, const std::string& colour, double width = 2.0, const std::string& dash = "");
  void box(const std::string& label, const std::string& fill, const std::string& stroke = "none", double opacity = 1.0);
  void circle(const std::string& label, const std::string& fill, const std::string& stroke = "none");
  void square(const std::string& label, const std::string& fill);
  void glyph(const std::string& label, const std::string& glyph, const std::string& colour);
  /// Text only (explanations, "… and 48 more").
  void note(const std::string& text);
  /// The entries of `other`, after these.
  void append(const Legend& other);
  bool empty() const { return entries_.empty(); }
  const std::vector<Entry>& entries() const { return entries_; }
  double width() const;
  double height() const;
  /// Draws the legend with its top-left corner at (x, y), in a group of class "legend".
  void draw(Document& doc, double x, double y) const;

  static constexpr double kRow = 16, kSize = 11, kSwatch = 24, kGap = 6;

 private:
  std::vector<Entry> entries_;
};

/// One data series of a Chart.
struct Series {
  std::string label;
  std::vector<std::pair<double, double>> points;  ///< (x, y) in data units
  std::string colour;                               ///< empty = automatic
  std::string dash;                                 ///< SVG stroke-dasharray, empty = solid
  bool markers = false;                             ///< draw a dot at each point
  double width = 1.8;                               ///< stroke width
  bool line = true;                                 ///< false: markers only
};

/// Where a Chart put its data: the frame box and the data → pixel maps.
struct Frame {
  Box box;
  Axis x, y;
  double X(double v) const { return box.x0 + (v - x.lo) / (x.hi - x.lo) * box.width(); }
  double Y(double v) const { return box.y1 - (v - y.lo) / (y.hi - y.lo) * box.height(); }
};

/// An x–y line chart with axes, ticks, labels, title and legend. Series are clipped to
/// the frame; horizontal reference lines are in the legend and labelled in the plot
/// where the label clears every curve.
struct Chart {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  /// Horizontal reference lines: (y value, label).
  std::vector<std::pair<double, std::string>> y_refs;
  /// Faint vertical marks under the series (events): (x value, colour).
  std::vector<std::pair<double, std::string>> x_marks;
  double width = 720, height = 440;
  bool y_from_zero = false;
  /// Fixed data ranges; unset = the data's, padded (y) and snapped to whole ticks.
  std::optional<std::pair<double, double>> x_range, y_range;
  /// Fraction of the y range left free above and below the data.
  double y_pad = 0.05;
  /// Extra room above the frame (for marks a caller adds, e.g. event lanes), px.
  double top_extra = 0;
  /// Legend entries added after the series' and the reference lines'.
  Legend extra_legend;
  /// Renders into `doc` inside the box (x0, y0, w, h).
  Frame draw(Document& doc, double x0, double y0, double w, double h) const;
  /// A stand-alone SVG document.
  std::string render() const;
};

/// The pieces of the polyline `points` that lie inside `box` (Liang–Barsky per segment).
std::vector<std::vector<std::pair<double, double>>> clip_polyline(const std::vector<std::pair<double, double>>& points,
                                                                  const Box& box);

}  // namespace cafes::svg

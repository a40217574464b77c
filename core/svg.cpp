#include "cafes/core/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace cafes::svg {

namespace {

/// At most `decimals` decimals (coordinates: a tenth of a pixel), trailing zeros
/// dropped ("12.5", "3", "-0.3").
std::string num(double v, int decimals = 1) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

double channel_to_linear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

Rgb from_hsl(double h_deg, double s, double l) {
  const double c = (1 - std::abs(2 * l - 1)) * s;
  const double hp = std::fmod(h_deg, 360.0) / 60.0;
  const double x = c * (1 - std::abs(std::fmod(hp, 2.0) - 1));
  double r = 0, g = 0, b = 0;
  if (hp < 1) r = c, g = x;
  else if (hp < 2) r = x, g = c;
  else if (hp < 3) g = c, b = x;
  else if (hp < 4) g = x, b = c;
  else if (hp < 5) r = x, b = c;
  else r = c, b = x;
  const double m = l - c / 2;
  return {r + m, g + m, b + m};
}

/// Advance widths of DejaVu Sans for U+0020..U+007E, 1/1000 em.
constexpr short kAsciiWidth[95] = {
    318, 401, 460, 838, 636, 950, 780, 275, 390, 390, 500, 838, 318, 361, 318, 337, 636, 636, 636, 636,
    636, 636, 636, 636, 636, 636, 337, 337, 838, 838, 838, 531, 1000, 684, 686, 698, 770, 632, 575, 775,
    752, 295, 295, 656, 557, 863, 748, 787, 603, 787, 695, 635, 611, 732, 684, 989, 685, 611, 685, 390,
    337, 390, 838, 500, 500, 613, 635, 550, 635, 615, 352, 635, 634, 278, 278, 579, 278, 974, 634, 612,
    635, 635, 411, 521, 392, 634, 592, 818, 592, 592, 525, 636, 337, 636, 838};

double code_point_width(unsigned cp) {
  if (cp >= 0x20 && cp <= 0x7E) return kAsciiWidth[cp - 0x20];
  switch (cp) {
    case 0xB7: return 318;    // ·
    case 0xB0: return 500;    // °
    case 0xB2: case 0xB3: return 401;  // ² ³
    case 0xB5: return 636;    // µ
    case 0x2013: return 500;  // –
    case 0x2014: return 1000; // —
    case 0x2026: return 1000; // …
    case 0x2009: return 200;  // thin space
    default: break;
  }
  if (cp >= 0x370 && cp <= 0x3FF) return 650;  // Greek
  if (cp >= 0x2190 && cp <= 0x22FF) return 838;  // arrows, − × ≤ ≥ and other operators
  if (cp >= 0xC0 && cp <= 0x24F) return 700;   // accented Latin
  return 1000;
}

}  // namespace

// ---- colours ------------------------------------------------------------------------

Rgb parse_colour(const std::string& text) {
  if (text == "white") return {1, 1, 1};
  if (text == "black") return {0, 0, 0};
  const bool short_form = text.size() == 4, long_form = text.size() == 7;
  if (!text.empty() && text[0] == '#' && (short_form || long_form)) {
    int v[6];
    bool ok = true;
    for (std::size_t i = 1; i < text.size(); ++i) ok = ok && (v[i - 1] = hex_digit(text[i])) >= 0;
    if (ok && short_form) return {v[0] * 17 / 255.0, v[1] * 17 / 255.0, v[2] * 17 / 255.0};
    if (ok) return {(v[0] * 16 + v[1]) / 255.0, (v[2] * 16 + v[3]) / 255.0, (v[4] * 16 + v[5]) / 255.0};
  }
  throw std::invalid_argument("not a colour: '" + text + "' (expected #rgb, #rrggbb, white or black)");
}

std::string to_hex(const Rgb& c) {
  auto byte = [](double v) { return static_cast<int>(std::lround(std::clamp(v, 0.0, 1.0) * 255)); };
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", byte(c.r), byte(c.g), byte(c.b));
  return buf;
}

Rgb mix(const Rgb& top, const Rgb& bottom, double alpha) {
  const double a = std::clamp(alpha, 0.0, 1.0);
  return {a * top.r + (1 - a) * bottom.r, a * top.g + (1 - a) * bottom.g, a * top.b + (1 - a) * bottom.b};
}

double relative_luminance(const Rgb& c) {
  return 0.2126 * channel_to_linear(c.r) + 0.7152 * channel_to_linear(c.g) + 0.0722 * channel_to_linear(c.b);
}

double contrast_ratio(const Rgb& a, const Rgb& b) {
  const double la = relative_luminance(a), lb = relative_luminance(b);
  return (std::max(la, lb) + 0.05) / (std::min(la, lb) + 0.05);
}

std::string readable_on(const std::string& colour, const std::string& background, double min_ratio) {
  const Rgb c = parse_colour(colour), bg = parse_colour(background);
  if (contrast_ratio(c, bg) >= min_ratio) return to_hex(c);
  // Towards black on light backgrounds, towards white on dark ones; the contrast
  // grows monotonically along the way, so bisect for the smallest change that works.
  const Rgb black{0, 0, 0}, white{1, 1, 1};
  const bool light = contrast_ratio(black, bg) >= contrast_ratio(white, bg);
  const Rgb target = light ? black : white;
  if (contrast_ratio(target, bg) < min_ratio) return to_hex(target);
  double lo = 0, hi = 1;
  for (int i = 0; i < 30; ++i) {
    const double t = 0.5 * (lo + hi);
    (contrast_ratio(mix(target, c, t), bg) >= min_ratio ? hi : lo) = t;
  }
  // The hex rounding may cost a hair of contrast: step on until the written colour passes.
  for (double t = hi;; t = std::min(1.0, t + 0.01)) {
    const std::string h = to_hex(mix(target, c, t));
    if (contrast_ratio(parse_colour(h), bg) >= min_ratio || t >= 1.0) return h;
  }
}

std::string colour(std::size_t i) {
  static const char* palette[] = {"#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00",
                                  "#56b4e9", "#f0e442", "#000000", "#8c564b", "#7f7f7f"};
  if (i < 10) return palette[i];
  return to_hex(from_hsl(std::fmod(17.0 + 137.508 * static_cast<double>(i), 360.0), 0.65, i % 2 ? 0.38 : 0.52));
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

// ---- geometry and text ---------------------------------------------------------------

double text_width(const std::string& s, double size_px) {
  double w = 0;
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    unsigned cp = c;
    std::size_t n = 1;
    if (c >= 0xF0) cp = c & 0x07, n = 4;
    else if (c >= 0xE0) cp = c & 0x0F, n = 3;
    else if (c >= 0xC0) cp = c & 0x1F, n = 2;
    for (std::size_t k = 1; k < n && i + k < s.size(); ++k) cp = (cp << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3F);
    w += code_point_width(cp);
    i += n;
  }
  return w / 1000.0 * size_px;
}

Box text_box(double x, double y, const std::string& text, double size_px, const std::string& anchor) {
  const double w = text_width(text, size_px);
  const double x0 = anchor == "middle" ? x - w / 2 : anchor == "end" ? x - w : x;
  return {x0, y - 0.76 * size_px, x0 + w, y + 0.24 * size_px};
}

Box label_box(double cx, double cy, const std::string& text, double size_px, double pad) {
  const double w = text_width(text, size_px) + 2 * pad, h = size_px + 2 * pad;
  return {cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2};
}

LabelPlacer::LabelPlacer(const Box& area, double cell_px) : area_(area), cell_(std::max(4.0, cell_px)) {
  cols_ = std::max(1, static_cast<int>(std::ceil(area.width() / cell_)));
  rows_ = std::max(1, static_cast<int>(std::ceil(area.height() / cell_)));
  grid_.resize(static_cast<std::size_t>(cols_) * static_cast<std::size_t>(rows_));
}

void LabelPlacer::insert(Item item) {
  if (!item.box.overlaps(area_.inflated(1))) return;  // nothing inside the area can meet it
  const std::size_t id = items_.size();
  const int c0 = std::clamp(static_cast<int>(std::floor((item.box.x0 - area_.x0) / cell_)), 0, cols_ - 1);
  const int c1 = std::clamp(static_cast<int>(std::floor((item.box.x1 - area_.x0) / cell_)), 0, cols_ - 1);
  const int r0 = std::clamp(static_cast<int>(std::floor((item.box.y0 - area_.y0) / cell_)), 0, rows_ - 1);
  const int r1 = std::clamp(static_cast<int>(std::floor((item.box.y1 - area_.y0) / cell_)), 0, rows_ - 1);
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) grid_[static_cast<std::size_t>(r) * cols_ + c].push_back(id);
  }
  items_.push_back(item);
  seen_.push_back(0);
}

void LabelPlacer::add_box(const Box& box, int owner) {
  Item it;
  it.box = box;
  it.owner = owner;
  insert(it);
}

void LabelPlacer::add_segment(double x1, double y1, double x2, double y2, double half_width, int owner) {
  Item it;
  it.segment = true;
  it.x1 = x1, it.y1 = y1, it.x2 = x2, it.y2 = y2, it.half_width = half_width, it.owner = owner;
  it.box = Box{std::min(x1, x2), std::min(y1, y2), std::max(x1, x2), std::max(y1, y2)}.inflated(half_width);
  insert(it);
}

bool LabelPlacer::hits(const Item& item, const Box& box) const {
  if (!item.box.overlaps(box)) return false;
  if (!item.segment) return true;
  // Liang–Barsky: does the segment meet the box grown by the stroke's half width?
  const Box b = box.inflated(item.half_width);
  const double dx = item.x2 - item.x1, dy = item.y2 - item.y1;
  double t0 = 0, t1 = 1;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {item.x1 - b.x0, b.x1 - item.x1, item.y1 - b.y0, b.y1 - item.y1};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0) {
      if (q[k] <= 0) return false;
      continue;
    }
    const double t = q[k] / p[k];
    if (p[k] < 0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
    if (t0 >= t1) return false;
  }
  return true;
}

bool LabelPlacer::is_free(const Box& box, int ignore_owner) const {
  if (!area_.contains(box)) return false;
  ++stamp_;
  const int c0 = std::clamp(static_cast<int>(std::floor((box.x0 - area_.x0) / cell_)), 0, cols_ - 1);
  const int c1 = std::clamp(static_cast<int>(std::floor((box.x1 - area_.x0) / cell_)), 0, cols_ - 1);
  const int r0 = std::clamp(static_cast<int>(std::floor((box.y0 - area_.y0) / cell_)), 0, rows_ - 1);
  const int r1 = std::clamp(static_cast<int>(std::floor((box.y1 - area_.y0) / cell_)), 0, rows_ - 1);
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      for (std::size_t id : grid_[static_cast<std::size_t>(r) * cols_ + c]) {
        if (seen_[id] == stamp_) continue;
        seen_[id] = stamp_;
        const Item& it = items_[id];
        if (it.owner >= 0 && it.owner == ignore_owner) continue;
        if (hits(it, box)) return false;
      }
    }
  }
  return true;
}

std::optional<std::size_t> LabelPlacer::place(const std::vector<Box>& candidates, int ignore_owner) {
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (is_free(candidates[i], ignore_owner)) {
      add_box(candidates[i]);
      return i;
    }
  }
  return std::nullopt;
}

// ---- SVG document ---------------------------------------------------------------------

Document::Document(double width, double height) : width_(width), height_(height) {}

void Document::rect(double x, double y, double w, double h, const std::string& fill, const std::string& stroke,
                    double opacity, const std::string& title) {
  body_ += "<rect x=\"" + num(x) + "\" y=\"" + num(y) + "\" width=\"" + num(std::max(0.0, w)) + "\" height=\"" +
           num(std::max(0.0, h)) + "\"";
  if (!fill.empty()) body_ += " fill=\"" + fill + "\"";
  if (stroke != "none") body_ += " stroke=\"" + stroke + "\"";
  if (opacity < 1.0) body_ += " fill-opacity=\"" + num(opacity, 2) + "\"";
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
  body_.back() = '"';
  body_ += "/>\n";
}

void Document::path(const std::vector<std::vector<std::pair<double, double>>>& pieces, const std::string& stroke,
                    double width, const std::string& dash, double opacity) {
  std::string d;
  for (const auto& piece : pieces) {
    if (piece.size() < 2) continue;
    std::string last_y;
    for (std::size_t k = 0; k < piece.size(); ++k) {
      std::string y = num(piece[k].second);
      if (k > 0 && y == last_y) {  // horizontal: the y is already there
        d += 'H';
        d += num(piece[k].first);
        continue;
      }
      d += k == 0 ? 'M' : 'L';
      d += num(piece[k].first);
      d += ' ';
      d += y;
      last_y = std::move(y);
    }
  }
  if (d.empty()) return;
  body_ += "<path fill=\"none\" stroke=\"" + stroke + "\" stroke-width=\"" + num(width) +
           "\" stroke-linejoin=\"round\"";
  if (!dash.empty()) body_ += " stroke-dasharray=\"" + dash + "\"";
  if (opacity < 1.0) body_ += " stroke-opacity=\"" + num(opacity, 2) + "\"";
  body_ += " d=\"" + d + "\"/>\n";
}

void Document::polygon(const std::vector<std::pair<double, double>>& points, const std::string& fill,
                       const std::string& stroke, double opacity, const std::string& title) {
  if (points.empty()) return;
  body_ += "<polygon fill=\"" + fill + "\"";
  if (stroke != "none") body_ += " stroke=\"" + stroke + "\"";
  if (opacity < 1.0) body_ += " fill-opacity=\"" + num(opacity, 2) + "\"";
  body_ += " points=\"";
  for (const auto& [x, y] : points) body_ += num(x) + "," + num(y) + " ";
  body_.back() = '"';
  if (title.empty()) {
    body_ += "/>\n";
  } else {
    body_ += "><title>" + escape(title) + "</title></polygon>\n";
  }
}

void Document::circle(double cx, double cy, double r, const std::string& fill, const std::string& stroke) {
  body_ += "<circle cx=\"" + num(cx) + "\" cy=\"" + num(cy) + "\" r=\"" + num(r) + "\"";
  if (!fill.empty()) body_ += " fill=\"" + fill + "\"";
  if (stroke != "none") body_ += " stroke=\"" + stroke + "\"";
  body_ += "/>\n";
}

void Document::text(double x, double y, const std::string& text, double size, const std::string& anchor,
                    const std::string& fill, double rotate_deg) {
  body_ += "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" font-size=\"" + num(size) + "\"";
  if (anchor != "start") body_ += " text-anchor=\"" + anchor + "\"";
  body_ += " fill=\"" + fill + "\"";
  if (rotate_deg != 0) body_ += " transform=\"rotate(" + num(rotate_deg) + " " + num(x) + " " + num(y) + ")\"";
  body_ += ">" + escape(text) + "</text>\n";
}

void Document::label(const Box& box, const std::string& text, double size, const std::string& text_colour,
                     const std::string& chip, const std::string& title) {
  body_ += "<g class=\"label\">";
  if (!title.empty()) body_ += "<title>" + escape(title) + "</title>";
  body_ += "\n";
  rect(box.x0, box.y0, box.width(), box.height(), chip);
  const double baseline = box.y0 + 0.5 * (box.height() - size) + 0.76 * size;
  this->text(0.5 * (box.x0 + box.x1), baseline, text, size, "middle", text_colour);
  body_ += "</g>\n";
}

void Document::frame(const Box& box) {
  body_ += "<rect class=\"frame\" x=\"" + num(box.x0) + "\" y=\"" + num(box.y0) + "\" width=\"" + num(box.width()) +
           "\" height=\"" + num(box.height()) + "\" fill=\"none\" stroke=\"#444444\"/>\n";
}

void Document::begin_group(const std::string& attributes) { body_ += "<g " + attributes + ">\n"; }

void Document::begin_clip(const Box& box) {
  const std::string id = "clip" + std::to_string(++clips_);
  defs_ += "<clipPath id=\"" + id + "\"><rect x=\"" + num(box.x0) + "\" y=\"" + num(box.y0) + "\" width=\"" +
           num(box.width()) + "\" height=\"" + num(box.height()) + "\"/></clipPath>\n";
  body_ += "<g clip-path=\"url(#" + id + ")\">\n";
}

void Document::end_group() { body_ += "</g>\n"; }

void Document::raw(const std::string& markup) { body_ += markup; }

std::string Document::str() const {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(width_) + "\" height=\"" + num(height_) +
         "\" viewBox=\"0 0 " + num(width_) + " " + num(height_) +
         "\" font-family=\"Helvetica, Arial, sans-serif\">\n" + (defs_.empty() ? "" : "<defs>\n" + defs_ + "</defs>\n") +
         "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n" + body_ + "</svg>\n";
}

// ---- axes, legends, charts ------------------------------------------------------------

std::string Axis::label(double v) const {
  int decimals = 0;
  for (double s = step; decimals < 6 && std::abs(s - std::round(s)) > 1e-6 * std::max(1.0, std::abs(s)); s *= 10) {
    ++decimals;
  }
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, std::abs(v) < 1e-9 * std::abs(step) ? 0.0 : v);
  return buf;
}

Axis nice_axis(double lo, double hi, int count, double pad_fraction, bool snap) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = 0, hi = 1;
  if (hi < lo) std::swap(lo, hi);
  if (hi - lo <= 1e-12 * std::max(1.0, std::abs(lo))) {
    const double d = lo == 0 ? 1.0 : 0.1 * std::abs(lo);
    lo -= d, hi += d;
  }
  const double pad = pad_fraction * (hi - lo);
  lo -= pad, hi += pad;
  const double raw = (hi - lo) / std::max(1, count);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw * (1 - 1e-9)) break;
  }
  Axis a;
  a.step = step;
  a.lo = snap ? std::floor(lo / step + 1e-9) * step : lo;
  a.hi = snap ? std::ceil(hi / step - 1e-9) * step : hi;
  for (double k = std::ceil(a.lo / step - 1e-9); k * step <= a.hi + 1e-9 * step; k += 1) {
    a.ticks.push_back(std::abs(k) < 0.5 ? 0.0 : k * step);
  }
  return a;
}

void Legend::heading(const std::string& text) {
  Entry e;
  e.label = text;
  e.heading = true;
  entries_.push_back(e);
}

void Legend::line(const std::string& label, const std::string& colour, double width, const std::string& dash) {
  Entry e;
  e.swatch = Swatch::line, e.label = label, e.colour = colour, e.width = width, e.dash = dash;
  entries_.push_back(e);
}

void Legend::box(const std::string& label, const std::string& fill, const std::string& stroke, double opacity) {
  Entry e;
  e.swatch = Swatch::box, e.label = label, e.colour = fill, e.stroke = stroke, e.opacity = opacity;
  entries_.push_back(e);
}

void Legend::circle(const std::string& label, const std::string& fill, const std::string& stroke) {
  Entry e;
  e.swatch = Swatch::circle, e.label = label, e.colour = fill, e.stroke = stroke;
  entries_.push_back(e);
}

void Legend::square(const std::string& label, const std::string& fill) {
  Entry e;
  e.swatch = Swatch::square, e.label = label, e.colour = fill;
  entries_.push_back(e);
}

void Legend::glyph(const std::string& label, const std::string& glyph, const std::string& colour) {
  Entry e;
  e.swatch = Swatch::glyph, e.label = label, e.glyph = glyph, e.colour = colour;
  entries_.push_back(e);
}

void Legend::append(const Legend& other) {
  entries_.insert(entries_.end(), other.entries_.begin(), other.entries_.end());
}

void Legend::note(const std::string& text) {
  Entry e;
  e.label = text;
  entries_.push_back(e);
}

double Legend::width() const {
  double w = 0;
  for (const Entry& e : entries_) {
    const double text = text_width(e.label, e.heading ? kSize + 1 : kSize);
    w = std::max(w, e.heading || e.swatch == Swatch::none ? text : kSwatch + kGap + text);
  }
  return w;
}

double Legend::height() const {
  double h = 0;
  for (std::size_t i = 0; i < entries_.size(); ++i) h += (entries_[i].heading && i > 0 ? 8 : 0) + kRow;
  return h;
}

void Legend::draw(Document& doc, double x, double y) const {
  if (entries_.empty()) return;
  doc.begin_group("class=\"legend\"");
  double row = y;
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    const Entry& e = entries_[i];
    if (e.heading && i > 0) row += 8;
    const double mid = row + kRow / 2, base = mid + 0.38 * kSize;
    if (e.heading || e.swatch == Swatch::none) {
      doc.text(x, base, e.label, e.heading ? kSize + 1 : kSize, "start", e.heading ? "#222222" : "#555555");
      row += kRow;
      continue;
    }
    switch (e.swatch) {
      case Swatch::line: doc.line(x, mid, x + kSwatch, mid, e.colour, e.width, e.dash); break;
      case Swatch::box: doc.rect(x, mid - 5.5, kSwatch, 11, e.colour, e.stroke, e.opacity); break;
      case Swatch::circle: doc.circle(x + kSwatch / 2, mid, 3.5, e.colour, e.stroke); break;
      case Swatch::square: doc.rect(x + kSwatch / 2 - 4, mid - 4, 8, 8, e.colour); break;
      case Swatch::glyph: doc.text(x + kSwatch / 2, base, e.glyph, kSize + 1, "middle", e.colour); break;
      case Swatch::none: break;
    }
    doc.text(x + kSwatch + kGap, base, e.label, kSize, "start", "#222222");
    row += kRow;
  }
  doc.end_group();
}

std::vector<std::vector<std::pair<double, double>>> clip_polyline(const std::vector<std::pair<double, double>>& pts,
                                                                  const Box& box) {
  std::vector<std::vector<std::pair<double, double>>> out;
  bool open = false;  // the last piece ends at the previous point
  auto inside = [&](const std::pair<double, double>& p) {
    return p.first >= box.x0 && p.first <= box.x1 && p.second >= box.y0 && p.second <= box.y1;
  };
  if (pts.size() == 1 && inside(pts[0])) out.push_back(pts);
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const auto [xa, ya] = pts[i];
    const auto [xb, yb] = pts[i + 1];
    const double dx = xb - xa, dy = yb - ya;
    double t0 = 0, t1 = 1;
    const double p[4] = {-dx, dx, -dy, dy};
    const double q[4] = {xa - box.x0, box.x1 - xa, ya - box.y0, box.y1 - ya};
    bool visible = true;
    for (int k = 0; k < 4 && visible; ++k) {
      if (p[k] == 0) {
        visible = q[k] >= 0;
        continue;
      }
      const double t = q[k] / p[k];
      if (p[k] < 0) t0 = std::max(t0, t);
      else t1 = std::min(t1, t);
      visible = t0 <= t1;
    }
    if (!visible) {
      open = false;
      continue;
    }
    const std::pair<double, double> a{xa + t0 * dx, ya + t0 * dy}, b{xa + t1 * dx, ya + t1 * dy};
    if (!open || t0 > 0) out.push_back({a});
    out.back().push_back(b);
    open = t1 >= 1;
  }
  return out;
}

Frame Chart::draw(Document& doc, double x0, double y0, double w, double h) const {
  // Data ranges.
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  for (const Series& s : series) {
    for (const auto& [x, y] : s.points) {
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      xmin = std::min(xmin, x), xmax = std::max(xmax, x), ymin = std::min(ymin, y), ymax = std::max(ymax, y);
    }
  }
  for (const auto& [y, label] : y_refs) ymin = std::min(ymin, y), ymax = std::max(ymax, y);
  if (!std::isfinite(xmin)) xmin = 0, xmax = 1;
  if (!std::isfinite(ymin)) ymin = 0, ymax = 1;
  Frame f;
  f.x = x_range ? nice_axis(x_range->first, x_range->second, 6, 0, false) : nice_axis(xmin, xmax, 6);
  if (y_range) {
    f.y = nice_axis(y_range->first, y_range->second, 6, 0, false);
  } else {
    if (y_from_zero) ymin = std::min(0.0, ymin);
    const double r = ymax - ymin, lo = y_from_zero && ymin == 0 ? 0.0 : ymin - y_pad * r;
    f.y = nice_axis(lo, ymax + y_pad * r, 6);
  }

  // Legend: the series, the reference lines, then the caller's entries.
  Legend legend;
  for (std::size_t i = 0; i < series.size(); ++i) {
    const Series& s = series[i];
    const std::string c = s.colour.empty() ? colour(i) : s.colour;
    if (s.label.empty()) continue;
    if (s.line) legend.line(s.label, c, std::max(1.0, s.width), s.dash);
    else legend.circle(s.label, c);
  }
  for (const auto& [y, label] : y_refs) legend.line(label, "#b00020", 1.2, "6,4");
  legend.append(extra_legend);

  const double left = 70, top = 36 + top_extra, bottom = 50, right = legend.empty() ? 24 : legend.width() + 36;
  f.box = {x0 + left, y0 + top, x0 + w - right, y0 + h - bottom};
  const Box& b = f.box;

  doc.text(x0 + w / 2, y0 + 22, title, 15, "middle");
  for (double t : f.x.ticks) {
    doc.line(f.X(t), b.y0, f.X(t), b.y1, "#e5e5e5");
    doc.text(f.X(t), b.y1 + 16, f.x.label(t), 11, "middle");
  }
  for (double t : f.y.ticks) {
    doc.line(b.x0, f.Y(t), b.x1, f.Y(t), "#e5e5e5");
    doc.text(b.x0 - 6, f.Y(t) + 4, f.y.label(t), 11, "end");
  }
  doc.text(0.5 * (b.x0 + b.x1), y0 + h - 10, x_label, 12, "middle");
  doc.text(x0 + 16, 0.5 * (b.y0 + b.y1), y_label, 12, "middle", "#222222", -90);

  LabelPlacer placer(b.inflated(-2));
  std::vector<std::vector<std::vector<std::pair<double, double>>>> pieces(series.size());
  std::vector<std::vector<std::pair<double, double>>> dots(series.size());
  for (std::size_t i = 0; i < series.size(); ++i) {
    std::vector<std::pair<double, double>> px;
    for (const auto& [x, y] : series[i].points) {
      if (std::isfinite(x) && std::isfinite(y)) px.emplace_back(f.X(x), f.Y(y));
    }
    if (series[i].line) pieces[i] = clip_polyline(px, b);
    for (const auto& piece : pieces[i]) {
      for (std::size_t k = 0; k + 1 < piece.size(); ++k) {
        placer.add_segment(piece[k].first, piece[k].second, piece[k + 1].first, piece[k + 1].second, 2.5);
      }
    }
    if (series[i].markers) {
      for (const auto& [x, y] : px) {
        if (b.contains(Box{x, y, x, y})) {
          dots[i].emplace_back(x, y);
          placer.add_box(Box{x, y, x, y}.inflated(3));
        }
      }
    }
  }
  for (std::size_t r = 0; r < y_refs.size(); ++r) {
    const double y = f.Y(y_refs[r].first);
    if (y >= b.y0 && y <= b.y1) placer.add_segment(b.x0, y, b.x1, y, 1.0, static_cast<int>(r));
  }
  for (std::size_t r = 0; r < y_refs.size(); ++r) {
    const double y = f.Y(y_refs[r].first);
    if (y < b.y0 || y > b.y1) continue;
    doc.line(b.x0, y, b.x1, y, "#b00020", 1.2, "6,4");
    const std::string& text = y_refs[r].second;
    const Box chip = label_box(0, 0, text, 11);
    std::vector<Box> cands;
    for (double fx : {1.0, 0.0, 0.5, 0.75, 0.25}) {
      const double cx = b.x0 + 4 + chip.width() / 2 + fx * (b.width() - 8 - chip.width());
      cands.push_back(label_box(cx, y - 2 - chip.height() / 2, text, 11));
      cands.push_back(label_box(cx, y + 2 + chip.height() / 2, text, 11));
    }
    if (const auto k = placer.place(cands, static_cast<int>(r))) doc.label(cands[*k], text, 11, "#b00020", "white");
  }
  doc.begin_clip(b);
  if (x_marks.size() <= 400) {
    for (const auto& [x, c] : x_marks) doc.line(f.X(x), b.y0, f.X(x), b.y1, c, 0.7, "2,3");
  }
  for (std::size_t i = 0; i < series.size(); ++i) {
    const Series& s = series[i];
    const std::string c = s.colour.empty() ? colour(i) : s.colour;
    if (s.line) doc.path(pieces[i], c, s.width, s.dash);
    for (const auto& [x, y] : dots[i]) doc.circle(x, y, s.line ? 2.5 : 3.5, c);
  }
  doc.end_group();
  doc.frame(b);
  legend.draw(doc, b.x1 + 14, b.y0);
  return f;
}

std::string Chart::render() const {
  Document doc(width, height);
  draw(doc, 0, 0, width, height);
  return doc.str();
}

}  // namespace cafes::svg

#include "tests/support/svg_check.hpp"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace cafes::test {

namespace {

std::string decode(std::string s) {
  const std::pair<const char*, const char*> entities[] = {{"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&amp;", "&"}};
  for (const auto& [from, to] : entities) {
    for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + 1)) {
      s.replace(at, std::string(from).size(), to);
    }
  }
  return s;
}

std::map<std::string, std::string> attributes(const std::string& tag) {
  std::map<std::string, std::string> out;
  std::size_t i = 0;
  while (i < tag.size()) {
    while (i < tag.size() && (tag[i] == ' ' || tag[i] == '\n')) ++i;
    const std::size_t eq = tag.find('=', i);
    if (eq == std::string::npos) break;
    const std::string key = tag.substr(i, eq - i);
    const std::size_t q1 = tag.find('"', eq), q2 = tag.find('"', q1 + 1);
    if (q1 == std::string::npos || q2 == std::string::npos) throw std::runtime_error("bad attribute in <" + tag + ">");
    out[key] = decode(tag.substr(q1 + 1, q2 - q1 - 1));
    i = q2 + 1;
  }
  return out;
}

double channel(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

double luminance(const std::string& colour) {
  std::string h = colour;
  if (h == "white") h = "#ffffff";
  if (h == "black") h = "#000000";
  if (h.size() == 4 && h[0] == '#') h = std::string("#") + h[1] + h[1] + h[2] + h[2] + h[3] + h[3];
  if (h.size() != 7 || h[0] != '#') throw std::runtime_error("not a colour: " + colour);
  const double r = std::strtol(h.substr(1, 2).c_str(), nullptr, 16) / 255.0;
  const double g = std::strtol(h.substr(3, 2).c_str(), nullptr, 16) / 255.0;
  const double b = std::strtol(h.substr(5, 2).c_str(), nullptr, 16) / 255.0;
  return 0.2126 * channel(r) + 0.7152 * channel(g) + 0.0722 * channel(b);
}

}  // namespace

double SvgElement::num(const std::string& key) const {
  const auto it = attr.find(key);
  if (it == attr.end()) throw std::runtime_error("<" + name + "> has no " + key);
  return std::stod(it->second);
}

bool SvgElement::in(const std::string& cls) const {
  for (const std::string& c : classes) {
    if (c == cls) return true;
  }
  return false;
}

std::string SvgElement::fill() const {
  if (attr.count("fill")) return attr.at("fill");
  if (inherited.count("fill")) return inherited.at("fill");
  return "black";
}

SvgDoc parse_svg(const std::string& svg) {
  SvgDoc doc;
  struct Open {
    bool group;
    int id;
    std::string cls;
    std::map<std::string, std::string> attr;
    std::size_t element;  // index into doc.elements (non-group)
  };
  std::vector<Open> stack;
  int next_group = 0;
  std::size_t i = 0;
  while (i < svg.size()) {
    const std::size_t lt = svg.find('<', i);
    if (lt == std::string::npos) break;
    if (lt > i && !stack.empty() && !stack.back().group) {
      doc.elements[stack.back().element].text += decode(svg.substr(i, lt - i));
    }
    const std::size_t gt = svg.find('>', lt);
    if (gt == std::string::npos) throw std::runtime_error("unterminated tag");
    std::string tag = svg.substr(lt + 1, gt - lt - 1);
    i = gt + 1;
    if (tag.empty() || tag[0] == '?' || tag[0] == '!') continue;
    if (tag[0] == '/') {
      if (stack.empty()) throw std::runtime_error("unbalanced </" + tag + ">");
      stack.pop_back();
      continue;
    }
    const bool self_closing = tag.back() == '/';
    if (self_closing) tag.pop_back();
    const std::size_t sp = tag.find_first_of(" \n");
    const std::string name = tag.substr(0, sp);
    const auto attr = sp == std::string::npos ? std::map<std::string, std::string>{} : attributes(tag.substr(sp + 1));
    if (name == "g") {
      Open o{true, next_group++, attr.count("class") ? attr.at("class") : "", attr, 0};
      if (!self_closing) stack.push_back(o);
      continue;
    }
    SvgElement e;
    e.name = name;
    e.attr = attr;
    for (const Open& o : stack) {
      if (!o.group) continue;
      e.groups.push_back(o.id);
      e.classes.push_back(o.cls);
      for (const char* key : {"fill", "stroke"}) {
        if (o.attr.count(key)) e.inherited[key] = o.attr.at(key);
      }
    }
    doc.elements.push_back(e);
    if (!self_closing) stack.push_back({false, -1, "", {}, doc.elements.size() - 1});
  }
  if (!stack.empty()) throw std::runtime_error("unclosed elements at the end");
  return doc;
}

std::vector<std::pair<double, double>> SvgDoc::points(const SvgElement& e) {
  std::vector<std::pair<double, double>> p;
  if (e.name == "rect" && e.attr.count("x")) {
    const double x = e.num("x"), y = e.num("y"), w = e.num("width"), h = e.num("height");
    p = {{x, y}, {x + w, y + h}};
  } else if (e.name == "line") {
    p = {{e.num("x1"), e.num("y1")}, {e.num("x2"), e.num("y2")}};
  } else if (e.name == "circle") {
    const double r = e.num("r");
    p = {{e.num("cx") - r, e.num("cy") - r}, {e.num("cx") + r, e.num("cy") + r}};
  } else if (e.name == "polyline" || e.name == "polygon") {
    const std::string s = e.attr.at("points");
    const char* c = s.c_str();
    char* end = nullptr;
    while (true) {
      const double x = std::strtod(c, &end);
      if (end == c) break;
      c = end + (*end == ',' ? 1 : 0);
      const double y = std::strtod(c, &end);
      p.emplace_back(x, y);
      c = end;
    }
  } else if (e.name == "path") {
    const std::string d = e.attr.at("d");
    double x = 0, y = 0;
    std::size_t k = 0;
    auto number = [&]() {
      char* end = nullptr;
      const double v = std::strtod(d.c_str() + k, &end);
      k = static_cast<std::size_t>(end - d.c_str());
      while (k < d.size() && (d[k] == ' ' || d[k] == ',')) ++k;
      return v;
    };
    while (k < d.size()) {
      const char cmd = d[k++];
      if (cmd == 'M' || cmd == 'L') x = number(), y = number();
      else if (cmd == 'H') x = number();
      else if (cmd == 'V') y = number();
      else if (cmd == 'Z' || cmd == ' ') continue;
      else throw std::runtime_error(std::string("path command not read: ") + cmd);
      p.emplace_back(x, y);
    }
  } else if (e.name == "text") {
    p = {{e.num("x"), e.num("y")}};
  }
  return p;
}

std::vector<SvgBox> SvgDoc::frames() const {
  std::vector<SvgBox> out;
  for (const SvgElement& e : elements) {
    if (e.name == "rect" && e.attr.count("class") && e.attr.at("class") == "frame") {
      out.push_back({e.num("x"), e.num("y"), e.num("x") + e.num("width"), e.num("y") + e.num("height")});
    }
  }
  return out;
}

std::vector<std::string> SvgDoc::texts_in(const std::string& cls) const {
  std::vector<std::string> out;
  for (const SvgElement& e : elements) {
    if (e.name == "text" && e.in(cls)) out.push_back(e.text);
  }
  return out;
}

std::vector<std::string> SvgDoc::texts() const {
  std::vector<std::string> out;
  for (const SvgElement& e : elements) {
    if (e.name == "text") out.push_back(e.text);
  }
  return out;
}

std::vector<SvgLabel> svg_labels(const SvgDoc& doc) {
  std::map<int, SvgLabel> by_group;
  std::vector<int> order;
  for (const SvgElement& e : doc.elements) {
    if (!e.in("label")) continue;
    int id = -1;
    for (std::size_t k = 0; k < e.groups.size(); ++k) {
      if (e.classes[k] == "label") id = e.groups[k];
    }
    if (!by_group.count(id)) order.push_back(id);
    SvgLabel& l = by_group[id];
    if (e.name == "rect") {
      l.chip = {e.num("x"), e.num("y"), e.num("x") + e.num("width"), e.num("y") + e.num("height")};
      l.fill = e.fill();
    } else if (e.name == "text") {
      l.text = e.text;
      l.ink = e.fill();
    }
  }
  std::vector<SvgLabel> out;
  for (int id : order) out.push_back(by_group[id]);
  return out;
}

double wcag_contrast(const std::string& a, const std::string& b) {
  const double la = luminance(a), lb = luminance(b);
  return (std::max(la, lb) + 0.05) / (std::min(la, lb) + 0.05);
}

}  // namespace cafes::test

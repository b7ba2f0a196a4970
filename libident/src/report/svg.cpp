#include "ident/report/svg.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>

namespace ident::report {
namespace {

constexpr int kLeft = 64, kRight = 12, kTop0 = 28, kBottom = 38;

void check_sizes(std::size_t expected, std::size_t got, const char* what) {
  if (expected != got)
    throw std::invalid_argument(
        fmt::format("SvgPlot::{}: expected {} values, got {}", what, expected, got));
}

// Range of the finite values; false when there is none.
bool extend(const std::vector<double>& v, double& lo, double& hi) {
  bool any = false;
  for (double x : v) {
    if (!std::isfinite(x)) continue;
    lo = std::min(lo, x);
    hi = std::max(hi, x);
    any = true;
  }
  return any;
}

void pad(double& lo, double& hi) {
  if (!(lo <= hi)) {
    lo = 0.0;
    hi = 1.0;
    return;
  }
  double span = hi - lo;
  if (span <= 0.0) span = std::max(1.0, std::abs(lo));
  lo -= 0.05 * span;
  hi += 0.05 * span;
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi) || target < 1) return {lo};
  const double raw = (hi - lo) / target;
  const double e = std::floor(std::log10(raw));
  // Ticks as integer * 10^e, with 10^e applied by division when e < 0 (0.6, not
  // 0.6000000000000001).
  const double up = std::pow(10.0, std::abs(e));
  auto scale = [&](double k) { return e < 0 ? k / up : k * up; };
  double m = 1.0;
  for (double c : {1.0, 2.0, 5.0, 10.0}) {
    m = c;
    if (scale(c) >= raw / 1.4)
      break;  // a step a little under raw: rather one tick more than one less
  }
  const double step = scale(m);
  std::vector<double> ticks;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1.0)
    ticks.push_back(k == 0.0 ? 0.0 : scale(k * m));
  return ticks;
}

std::string format_number(double v, int digits) {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (v == 0.0) return "0";
  return fmt::format("{:.{}g}", v, digits);
}

std::string xml_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

SvgPlot::SvgPlot(std::string id, int width, int height, std::string title)
    : id_(std::move(id)), title_(std::move(title)), width_(width), height_(height) {
  if (width <= kLeft + kRight || height <= kTop0 + 16 + kBottom)
    throw std::invalid_argument("SvgPlot: plot too small");
}

void SvgPlot::set_x_range(double lo, double hi) {
  x_set_ = true;
  x_lo_ = lo;
  x_hi_ = hi > lo ? hi : lo + 1.0;
}
void SvgPlot::set_y_range(double lo, double hi) {
  y_set_ = true;
  y_lo_ = lo;
  y_hi_ = hi > lo ? hi : lo + 1.0;
}
void SvgPlot::set_labels(std::string x_label, std::string y_label) {
  x_label_ = std::move(x_label);
  y_label_ = std::move(y_label);
}

void SvgPlot::line(const std::vector<double>& x, const std::vector<double>& y,
                   const std::string& color, const std::string& label, double width, bool dashed) {
  check_sizes(x.size(), y.size(), "line");
  series_.push_back({Kind::kLine, x, y, {}, color, label, width, 1.0, dashed});
}
void SvgPlot::scatter(const std::vector<double>& x, const std::vector<double>& y,
                      const std::string& color, const std::string& label, double size) {
  check_sizes(x.size(), y.size(), "scatter");
  series_.push_back({Kind::kScatter, x, y, {}, color, label, size, 1.0, false});
}
void SvgPlot::band(const std::vector<double>& x, const std::vector<double>& y_lo,
                   const std::vector<double>& y_hi, const std::string& color,
                   const std::string& label, double opacity, double stroke) {
  check_sizes(x.size(), y_lo.size(), "band");
  check_sizes(x.size(), y_hi.size(), "band");
  series_.push_back({Kind::kBand, x, y_lo, y_hi, color, label, stroke, opacity, false});
}
void SvgPlot::vline(double x, const std::string& color, const std::string& label, bool dashed) {
  series_.push_back({Kind::kVline, {x}, {}, {}, color, label, 1.0, 1.0, dashed});
}

// render() in steps: the axis ranges, the layout (legend placement, plot area, the data-to-px
// map), then the frame, the grid, the series (clipped to the area), the labels and the legend,
// each appended to the same string.
namespace {

struct Range {
  double lo, hi;
};

struct LegendEntry {
  std::string label, color;
};

// The plot area and the map from user units to px.
struct Frame {
  Range x, y;
  int top;
  double legend_y, pw, ph;
  double px(double v) const { return kLeft + (v - x.lo) / (x.hi - x.lo) * pw; }
  double py(double v) const { return top + (y.hi - v) / (y.hi - y.lo) * ph; }
};

// The legend goes right of the title when both fit on one line, else on a line of its own.
Frame layout(Range x, Range y, int width, int height, const std::string& title,
             const std::vector<LegendEntry>& legend) {
  double legend_w = 0.0;
  for (const LegendEntry& e : legend) legend_w += 18.0 + 6.5 * static_cast<double>(e.label.size());
  const bool two_lines =
      kLeft + 7.0 * static_cast<double>(title.size()) + legend_w > width - kRight;
  const int top = two_lines ? kTop0 + 16 : kTop0;
  return {x,
          y,
          top,
          two_lines ? 25.0 : 9.0,
          static_cast<double>(width - kLeft - kRight),
          static_cast<double>(height - top - kBottom)};
}

void render_frame(std::string& o, const Frame& f, int width, int height, const std::string& id,
                  const std::string& title) {
  auto out = std::back_inserter(o);
  fmt::format_to(out,
                 "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"{}\" "
                 "height=\"{}\" viewBox=\"0 0 {} {}\" role=\"img\">\n",
                 width, height, width, height);
  fmt::format_to(out, "<title>{}</title>\n", xml_escape(title));
  fmt::format_to(out,
                 "<defs><clipPath id=\"{}-c\"><rect x=\"{}\" y=\"{}\" width=\"{}\" "
                 "height=\"{}\"/></clipPath></defs>\n",
                 xml_escape(id), kLeft, f.top, f.pw, f.ph);
  fmt::format_to(
      out, "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#fff\" stroke=\"#888\"/>\n",
      kLeft, f.top, f.pw, f.ph);
}

// Grid lines and tick labels on both axes, and the y = 0 line when it is inside the range.
void render_grid(std::string& o, const Frame& f) {
  std::string grid, labels;
  for (double t : nice_ticks(f.x.lo, f.x.hi, std::max(2, static_cast<int>(f.pw / 90)))) {
    const double x = f.px(t);
    fmt::format_to(std::back_inserter(grid), "M{:.1f} {}v{}", x, f.top, f.ph);
    fmt::format_to(std::back_inserter(labels),
                   "<text x=\"{:.1f}\" y=\"{}\" text-anchor=\"middle\">{}</text>", x,
                   f.top + f.ph + 14, format_number(t, 6));
  }
  for (double t : nice_ticks(f.y.lo, f.y.hi, std::max(2, static_cast<int>(f.ph / 45)))) {
    const double y = f.py(t);
    fmt::format_to(std::back_inserter(grid), "M{} {:.1f}h{}", kLeft, y, f.pw);
    fmt::format_to(std::back_inserter(labels),
                   "<text x=\"{}\" y=\"{:.1f}\" text-anchor=\"end\">{}</text>", kLeft - 4, y + 4,
                   format_number(t, 6));
  }
  auto out = std::back_inserter(o);
  fmt::format_to(out,
                 "<path d=\"{}\" stroke=\"#e4e4e4\" fill=\"none\"/>\n<g class=\"tick\">{}</g>\n",
                 grid, labels);
  if (f.y.lo < 0.0 && f.y.hi > 0.0)
    fmt::format_to(out, "<path d=\"M{} {:.1f}h{}\" stroke=\"#aaa\"/>\n", kLeft, f.py(0.0), f.pw);
}

// Path data of a polyline, broken (a new M) at every non-finite point.
std::string line_path(const Frame& f, const std::vector<double>& x, const std::vector<double>& y) {
  std::string d;
  bool pen = false;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
      pen = false;
      continue;
    }
    fmt::format_to(std::back_inserter(d), "{}{:.1f} {:.1f}", pen ? "L" : "M", f.px(x[i]),
                   f.py(y[i]));
    pen = true;
  }
  return d;
}

// Path data of dots: a zero-length stroke per finite point.
std::string scatter_path(const Frame& f, const std::vector<double>& x,
                         const std::vector<double>& y) {
  std::string d;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (std::isfinite(x[i]) && std::isfinite(y[i]))
      fmt::format_to(std::back_inserter(d), "M{:.1f} {:.1f}h0", f.px(x[i]), f.py(y[i]));
  }
  return d;
}

// Path data of a band: each finite run is one closed polygon, along y_hi and back along y_lo.
std::string band_path(const Frame& f, const std::vector<double>& x, const std::vector<double>& y_lo,
                      const std::vector<double>& y_hi) {
  std::string d;
  auto dd = std::back_inserter(d);
  auto ok = [&](std::size_t k) {
    return std::isfinite(x[k]) && std::isfinite(y_lo[k]) && std::isfinite(y_hi[k]);
  };
  std::size_t i = 0;
  while (i < x.size()) {
    while (i < x.size() && !ok(i)) ++i;
    std::size_t j = i;
    while (j < x.size() && ok(j)) ++j;
    if (j > i) {
      for (std::size_t k = i; k < j; ++k)
        fmt::format_to(dd, "{}{:.1f} {:.1f}", k == i ? "M" : "L", f.px(x[k]), f.py(y_hi[k]));
      for (std::size_t k = j; k-- > i;)
        fmt::format_to(dd, "L{:.1f} {:.1f}", f.px(x[k]), f.py(y_lo[k]));
      d += "Z";
    }
    i = j;
  }
  return d;
}

void write_line(std::string& o, const std::string& d, const std::string& color, double width,
                bool dashed) {
  fmt::format_to(std::back_inserter(o),
                 "<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\"{}/>\n", d, color,
                 width, dashed ? " stroke-dasharray=\"6 4\"" : "");
}

void write_scatter(std::string& o, const std::string& d, const std::string& color, double size) {
  fmt::format_to(std::back_inserter(o),
                 "<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" "
                 "stroke-linecap=\"round\"/>\n",
                 d, color, size);
}

// A filled band, outlined in its colour when stroke > 0.
void write_band(std::string& o, const std::string& d, const std::string& color, double opacity,
                double stroke) {
  auto out = std::back_inserter(o);
  fmt::format_to(out, "<path d=\"{}\" fill=\"{}\" fill-opacity=\"{}\"", d, color, opacity);
  if (stroke > 0.0)
    fmt::format_to(out, " stroke=\"{}\" stroke-width=\"{}\" stroke-linejoin=\"round\"", color,
                   stroke);
  o += "/>\n";
}

// A vertical marker across the plot area; nothing for a non-finite x.
void write_vline(std::string& o, const Frame& f, double x, const std::string& color, bool dashed) {
  if (!std::isfinite(x)) return;
  fmt::format_to(std::back_inserter(o),
                 "<path d=\"M{:.1f} {}v{}\" stroke=\"{}\" stroke-width=\"1.2\"{}/>\n", f.px(x),
                 f.top, f.ph, color, dashed ? " stroke-dasharray=\"4 3\"" : "");
}

// Title, axis labels and the legend (right-aligned, entries in order of first use).
void render_labels(std::string& o, const Frame& f, int width, int height, const std::string& title,
                   const std::string& x_label, const std::string& y_label,
                   const std::vector<LegendEntry>& legend) {
  auto out = std::back_inserter(o);
  fmt::format_to(out, "<text class=\"ttl\" x=\"{}\" y=\"17\">{}</text>\n", kLeft,
                 xml_escape(title));
  if (!x_label.empty()) {
    fmt::format_to(out, "<text x=\"{:.1f}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n",
                   kLeft + f.pw / 2, height - 6, xml_escape(x_label));
  }
  if (!y_label.empty()) {
    fmt::format_to(
        out,
        "<text transform=\"translate(13 {:.1f}) rotate(-90)\" text-anchor=\"middle\">{}</text>\n",
        f.top + f.ph / 2, xml_escape(y_label));
  }
  double x = width - kRight;
  std::string items;
  for (auto it = legend.rbegin(); it != legend.rend(); ++it) {
    const double w = 18.0 + 6.5 * static_cast<double>(it->label.size());
    x -= w;
    fmt::format_to(std::back_inserter(items),
                   "<rect x=\"{:.1f}\" y=\"{}\" width=\"10\" height=\"10\" fill=\"{}\"/><text "
                   "x=\"{:.1f}\" y=\"{}\">{}</text>",
                   x, f.legend_y, it->color, x + 13, f.legend_y + 9, xml_escape(it->label));
  }
  if (!items.empty()) fmt::format_to(out, "<g class=\"legend\">{}</g>\n", items);
}

}  // namespace

// The set ranges, else the finite data's range padded by 5 % (markers do not widen y).
SvgPlot::Ranges SvgPlot::axis_ranges() const {
  Ranges r{x_lo_, x_hi_, y_lo_, y_hi_};
  if (x_set_ && y_set_) return r;
  double ax = HUGE_VAL, bx = -HUGE_VAL, ay = HUGE_VAL, by = -HUGE_VAL;
  for (const Series& s : series_) {
    extend(s.x, ax, bx);
    if (s.kind != Kind::kVline) extend(s.y, ay, by);
    if (s.kind == Kind::kBand) extend(s.y2, ay, by);
  }
  if (!x_set_) {
    r.x_lo = ax;
    r.x_hi = bx;
    pad(r.x_lo, r.x_hi);
  }
  if (!y_set_) {
    r.y_lo = ay;
    r.y_hi = by;
    pad(r.y_lo, r.y_hi);
  }
  return r;
}

std::string SvgPlot::render() const {
  const Ranges r = axis_ranges();
  std::vector<LegendEntry> legend;  // one entry per distinct label, in order of first use
  for (const Series& s : series_) {
    if (s.label.empty()) continue;
    if (std::none_of(legend.begin(), legend.end(),
                     [&](const LegendEntry& l) { return l.label == s.label; }))
      legend.push_back({s.label, s.color});
  }
  const Frame f = layout({r.x_lo, r.x_hi}, {r.y_lo, r.y_hi}, width_, height_, title_, legend);

  std::string o;
  render_frame(o, f, width_, height_, id_, title_);
  render_grid(o, f);
  fmt::format_to(std::back_inserter(o), "<g clip-path=\"url(#{}-c)\">\n", xml_escape(id_));
  for (const Series& s : series_) {
    switch (s.kind) {
      case Kind::kLine:
        write_line(o, line_path(f, s.x, s.y), s.color, s.width, s.dashed);
        break;
      case Kind::kScatter:
        write_scatter(o, scatter_path(f, s.x, s.y), s.color, s.width);
        break;
      case Kind::kBand:
        write_band(o, band_path(f, s.x, s.y, s.y2), s.color, s.opacity, s.width);
        break;
      case Kind::kVline:
        write_vline(o, f, s.x[0], s.color, s.dashed);
        break;
    }
  }
  o += "</g>\n";
  render_labels(o, f, width_, height_, title_, x_label_, y_label_, legend);
  o += "</svg>\n";
  return o;
}

}  // namespace ident::report

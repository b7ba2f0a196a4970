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

std::string SvgPlot::render() const {
  double xlo = x_lo_, xhi = x_hi_, ylo = y_lo_, yhi = y_hi_;
  if (!x_set_ || !y_set_) {
    double ax = HUGE_VAL, bx = -HUGE_VAL, ay = HUGE_VAL, by = -HUGE_VAL;
    for (const Series& s : series_) {
      extend(s.x, ax, bx);
      if (s.kind != Kind::kVline) extend(s.y, ay, by);
      if (s.kind == Kind::kBand) extend(s.y2, ay, by);
    }
    if (!x_set_) {
      xlo = ax;
      xhi = bx;
      pad(xlo, xhi);
    }
    if (!y_set_) {
      ylo = ay;
      yhi = by;
      pad(ylo, yhi);
    }
  }
  std::vector<const Series*> legend;
  double legend_w = 0.0;
  for (const Series& s : series_) {
    if (s.label.empty()) continue;
    if (std::none_of(legend.begin(), legend.end(),
                     [&](const Series* l) { return l->label == s.label; })) {
      legend.push_back(&s);
      legend_w += 18.0 + 6.5 * static_cast<double>(s.label.size());
    }
  }
  // The legend goes right of the title when both fit on one line, else on a line of its own.
  const bool two_lines =
      kLeft + 7.0 * static_cast<double>(title_.size()) + legend_w > width_ - kRight;
  const int top = two_lines ? kTop0 + 16 : kTop0;
  const double legend_y = two_lines ? 25.0 : 9.0;
  const double pw = width_ - kLeft - kRight, ph = height_ - top - kBottom;
  auto px = [&](double x) { return kLeft + (x - xlo) / (xhi - xlo) * pw; };
  auto py = [&](double y) { return top + (yhi - y) / (yhi - ylo) * ph; };

  std::string o;
  auto out = std::back_inserter(o);
  fmt::format_to(out,
                 "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"{}\" "
                 "height=\"{}\" viewBox=\"0 0 {} {}\" role=\"img\">\n",
                 width_, height_, width_, height_);
  fmt::format_to(out, "<title>{}</title>\n", xml_escape(title_));
  fmt::format_to(out,
                 "<defs><clipPath id=\"{}-c\"><rect x=\"{}\" y=\"{}\" width=\"{}\" "
                 "height=\"{}\"/></clipPath></defs>\n",
                 xml_escape(id_), kLeft, top, pw, ph);
  fmt::format_to(
      out, "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#fff\" stroke=\"#888\"/>\n",
      kLeft, top, pw, ph);
  // Grid and ticks.
  std::string grid, labels;
  for (double t : nice_ticks(xlo, xhi, std::max(2, static_cast<int>(pw / 90)))) {
    const double x = px(t);
    fmt::format_to(std::back_inserter(grid), "M{:.1f} {}v{}", x, top, ph);
    fmt::format_to(std::back_inserter(labels),
                   "<text x=\"{:.1f}\" y=\"{}\" text-anchor=\"middle\">{}</text>", x, top + ph + 14,
                   format_number(t, 6));
  }
  for (double t : nice_ticks(ylo, yhi, std::max(2, static_cast<int>(ph / 45)))) {
    const double y = py(t);
    fmt::format_to(std::back_inserter(grid), "M{} {:.1f}h{}", kLeft, y, pw);
    fmt::format_to(std::back_inserter(labels),
                   "<text x=\"{}\" y=\"{:.1f}\" text-anchor=\"end\">{}</text>", kLeft - 4, y + 4,
                   format_number(t, 6));
  }
  fmt::format_to(out,
                 "<path d=\"{}\" stroke=\"#e4e4e4\" fill=\"none\"/>\n<g class=\"tick\">{}</g>\n",
                 grid, labels);
  if (ylo < 0.0 && yhi > 0.0)
    fmt::format_to(out, "<path d=\"M{} {:.1f}h{}\" stroke=\"#aaa\"/>\n", kLeft, py(0.0), pw);

  fmt::format_to(out, "<g clip-path=\"url(#{}-c)\">\n", xml_escape(id_));
  for (const Series& s : series_) {
    std::string d;
    auto dd = std::back_inserter(d);
    switch (s.kind) {
      case Kind::kLine: {
        bool pen = false;
        for (std::size_t i = 0; i < s.x.size(); ++i) {
          if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
            pen = false;
            continue;
          }
          fmt::format_to(dd, "{}{:.1f} {:.1f}", pen ? "L" : "M", px(s.x[i]), py(s.y[i]));
          pen = true;
        }
        fmt::format_to(out, "<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\"{}/>\n",
                       d, s.color, s.width, s.dashed ? " stroke-dasharray=\"6 4\"" : "");
        break;
      }
      case Kind::kScatter:
        for (std::size_t i = 0; i < s.x.size(); ++i) {
          if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
            fmt::format_to(dd, "M{:.1f} {:.1f}h0", px(s.x[i]), py(s.y[i]));
        }
        fmt::format_to(out,
                       "<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" "
                       "stroke-linecap=\"round\"/>\n",
                       d, s.color, s.width);
        break;
      case Kind::kBand: {
        // Each finite run is one closed polygon: along y_hi, back along y_lo.
        std::size_t i = 0;
        while (i < s.x.size()) {
          auto ok = [&](std::size_t k) {
            return std::isfinite(s.x[k]) && std::isfinite(s.y[k]) && std::isfinite(s.y2[k]);
          };
          while (i < s.x.size() && !ok(i)) ++i;
          std::size_t j = i;
          while (j < s.x.size() && ok(j)) ++j;
          if (j > i) {
            for (std::size_t k = i; k < j; ++k)
              fmt::format_to(dd, "{}{:.1f} {:.1f}", k == i ? "M" : "L", px(s.x[k]), py(s.y2[k]));
            for (std::size_t k = j; k-- > i;)
              fmt::format_to(dd, "L{:.1f} {:.1f}", px(s.x[k]), py(s.y[k]));
            d += "Z";
          }
          i = j;
        }
        fmt::format_to(out, "<path d=\"{}\" fill=\"{}\" fill-opacity=\"{}\"", d, s.color,
                       s.opacity);
        if (s.width > 0.0)
          fmt::format_to(out, " stroke=\"{}\" stroke-width=\"{}\" stroke-linejoin=\"round\"",
                         s.color, s.width);
        o += "/>\n";
        break;
      }
      case Kind::kVline:
        if (std::isfinite(s.x[0])) {
          fmt::format_to(out, "<path d=\"M{:.1f} {}v{}\" stroke=\"{}\" stroke-width=\"1.2\"{}/>\n",
                         px(s.x[0]), top, ph, s.color, s.dashed ? " stroke-dasharray=\"4 3\"" : "");
        }
        break;
    }
  }
  o += "</g>\n";
  // Title, axis labels, legend (one entry per distinct label, in order of first use).
  fmt::format_to(out, "<text class=\"ttl\" x=\"{}\" y=\"17\">{}</text>\n", kLeft,
                 xml_escape(title_));
  if (!x_label_.empty()) {
    fmt::format_to(out, "<text x=\"{:.1f}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n",
                   kLeft + pw / 2, height_ - 6, xml_escape(x_label_));
  }
  if (!y_label_.empty()) {
    fmt::format_to(
        out,
        "<text transform=\"translate(13 {:.1f}) rotate(-90)\" text-anchor=\"middle\">{}</text>\n",
        top + ph / 2, xml_escape(y_label_));
  }
  double x = width_ - kRight;
  std::string items;
  for (auto it = legend.rbegin(); it != legend.rend(); ++it) {
    const double w = 18.0 + 6.5 * static_cast<double>((*it)->label.size());
    x -= w;
    fmt::format_to(std::back_inserter(items),
                   "<rect x=\"{:.1f}\" y=\"{}\" width=\"10\" height=\"10\" fill=\"{}\"/><text "
                   "x=\"{:.1f}\" y=\"{}\">{}</text>",
                   x, legend_y, (*it)->color, x + 13, legend_y + 9, xml_escape((*it)->label));
  }
  if (!items.empty()) fmt::format_to(out, "<g class=\"legend\">{}</g>\n", items);
  o += "</svg>\n";
  return o;
}

}  // namespace ident::report

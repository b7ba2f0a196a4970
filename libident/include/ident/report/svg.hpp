#pragma once
// A small SVG plot writer for the HTML reports: one x-y panel with axes, ticks, grid, legend and
// four kinds of series (polyline, scatter, filled band, vertical marker). Deterministic: the same
// calls give the same bytes (coordinates in px with one decimal, no ids from counters or clocks
// beyond the `id` given to the plot).
//
// Data are in user units; render() maps them linearly into the plot area. Non-finite values are
// skipped (a polyline is broken there). Series outside the axis range are clipped to the area.

#include <string>
#include <vector>

namespace ident::report {

/// "Nice" tick positions (steps 1, 2, 5 x 10^k) covering [lo, hi], about `target` of them.
/// lo < hi, both finite (else a single tick at lo). Ticks lie inside [lo, hi].
[[nodiscard]] std::vector<double> nice_ticks(double lo, double hi, int target = 6);

/// Short, deterministic text for a number shown to people (tick labels, tables): up to
/// `digits` significant digits, no trailing zeros, "-" for NaN, "inf"/"-inf".
[[nodiscard]] std::string format_number(double v, int digits = 4);

/// Escapes & < > " ' for HTML/SVG text and attributes.
[[nodiscard]] std::string xml_escape(const std::string& text);

class SvgPlot {
 public:
  /// `id` must be unique in the page (used for the clip path). Size in px.
  SvgPlot(std::string id, int width, int height, std::string title);

  /// Axis ranges; without a call the range is taken from the data (5 % padding).
  void set_x_range(double lo, double hi);
  void set_y_range(double lo, double hi);
  void set_labels(std::string x_label, std::string y_label);

  /// Polyline through (x[i], y[i]); sizes must match (std::invalid_argument "expected N, got M").
  void line(const std::vector<double>& x, const std::vector<double>& y, const std::string& color,
            const std::string& label, double width = 1.2, bool dashed = false);
  /// Dots of diameter `size` px (drawn as one path of round-capped zero-length strokes).
  void scatter(const std::vector<double>& x, const std::vector<double>& y, const std::string& color,
               const std::string& label, double size = 2.5);
  /// Filled area between y_lo and y_hi over x (an envelope), outlined with a `stroke` px line of
  /// the same colour so that a band thinner than a pixel still shows.
  void band(const std::vector<double>& x, const std::vector<double>& y_lo,
            const std::vector<double>& y_hi, const std::string& color, const std::string& label,
            double opacity = 0.3, double stroke = 0.0);
  /// A vertical line at x across the plot area (events).
  void vline(double x, const std::string& color, const std::string& label, bool dashed = false);

  [[nodiscard]] std::string render() const;
  [[nodiscard]] std::size_t series_count() const { return series_.size(); }

 private:
  enum class Kind { kLine, kScatter, kBand, kVline };
  struct Series {
    Kind kind;
    std::vector<double> x, y, y2;
    std::string color, label;
    double width = 1.0, opacity = 1.0;
    bool dashed = false;
  };
  struct Ranges {
    double x_lo, x_hi, y_lo, y_hi;
  };
  /// The set ranges, else the finite data's, padded by 5 % (markers do not widen y).
  [[nodiscard]] Ranges axis_ranges() const;
  std::string id_, title_, x_label_, y_label_;
  int width_, height_;
  bool x_set_ = false, y_set_ = false;
  double x_lo_ = 0.0, x_hi_ = 1.0, y_lo_ = 0.0, y_hi_ = 1.0;
  std::vector<Series> series_;
};

}  // namespace ident::report

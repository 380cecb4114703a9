#include "reports/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/errors.hpp"
#include "reports/html.hpp"

namespace timerig::reports {

namespace {

constexpr const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#17becf"};
constexpr std::size_t kPaletteSize = sizeof(kPalette) / sizeof(kPalette[0]);
// An SVG with hundreds of thousands of nodes makes a page unusable; the CSV keeps every point.
constexpr std::size_t kMaxDrawnPoints = 4000;

struct Series {
  std::string label;
  std::string style;
  std::vector<double> x, y, lower, upper;
};

struct Marker {
  std::string label;
  double x;
};

std::vector<double> numbers(const nlohmann::json& j, const std::string& key, const std::string& where) {
  std::vector<double> out;
  if (!j.contains(key)) {
    return out;
  }
  const auto& a = j.at(key);
  if (!a.is_array()) {
    throw BadInput(fmt::format("{}: '{}' must be an array of numbers", where, key));
  }
  out.reserve(a.size());
  for (const auto& v : a) {
    if (!v.is_number()) {
      throw BadInput(fmt::format("{}: '{}' holds {}, expected numbers", where, key, v.dump()));
    }
    out.push_back(v.get<double>());
  }
  return out;
}

std::vector<Series> read_series(const nlohmann::json& plot, const std::string& where) {
  std::vector<Series> out;
  std::size_t i = 0;
  for (const auto& s : plot.at("series")) {
    const std::string w = fmt::format("{}.series[{}]", where, i++);
    if (!s.is_object() || !s.contains("label") || !s.contains("x") || !s.contains("y")) {
      throw BadInput(w + ": a series needs 'label', 'x' and 'y'");
    }
    Series ser{
        s.at("label").get<std::string>(), s.value("style", std::string{}), numbers(s, "x", w), numbers(s, "y", w),
        numbers(s, "lower", w),           numbers(s, "upper", w)};
    if (ser.x.size() != ser.y.size()) {
      throw BadInput(fmt::format("{}: 'x' has {} values but 'y' has {}", w, ser.x.size(), ser.y.size()));
    }
    if ((!ser.lower.empty() && ser.lower.size() != ser.x.size()) ||
        (!ser.upper.empty() && ser.upper.size() != ser.x.size())) {
      throw BadInput(w + ": 'lower' and 'upper' must have as many values as 'x'");
    }
    out.push_back(std::move(ser));
  }
  return out;
}

/// "Nice" tick positions (1, 2, 5 × 10^k) covering [lo, hi].
std::vector<double> ticks(double lo, double hi, int target = 6) {
  std::vector<double> out;
  const double span = hi - lo;
  if (!(span > 0) || !std::isfinite(span)) {
    return {lo};
  }
  const double raw = span / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  }
  for (double t = std::ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) {
    out.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
  }
  return out;
}

struct Frame {
  double x0, x1, y0, y1;  // data range
  double left = 70, right = 20, top = 34, bottom = 48;
  int width, height;
  [[nodiscard]] double px(double x) const { return left + (x - x0) / (x1 - x0) * (width - left - right); }
  [[nodiscard]] double py(double y) const { return height - bottom - (y - y0) / (y1 - y0) * (height - top - bottom); }
};

void widen(double& lo, double& hi) {
  if (!(hi > lo)) {
    const double pad = std::abs(lo) > 0 ? std::abs(lo) * 0.1 : 1.0;
    lo -= pad;
    hi += pad;
  }
}

std::size_t stride_for(std::size_t n) { return n > kMaxDrawnPoints ? (n + kMaxDrawnPoints - 1) / kMaxDrawnPoints : 1; }

/// Tick labels with enough digits that neighbours differ (1.25e+07 vs 1.2500012e+07).
std::string tick_label(double t, const std::vector<double>& all) {
  const double step = all.size() > 1 ? std::abs(all[1] - all[0]) : 0.0;
  int digits = 4;
  if (step > 0 && t != 0) {
    digits = std::clamp(static_cast<int>(std::ceil(std::log10(std::abs(t) / step))) + 1, 4, 12);
  }
  return format_number(t, digits);
}

std::string axes(const Frame& f, const std::string& title, const std::string& xl, const std::string& yl) {
  std::string out;
  out += fmt::format(R"(<text x="{}" y="20" font-size="15" font-weight="bold">{}</text>)", f.left, escape(title));
  out += fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="none" stroke="#999"/>)",
                     f.left, f.top, f.width - f.left - f.right, f.height - f.top - f.bottom);
  const auto xt = ticks(f.x0, f.x1);
  for (const double t : xt) {
    const double x = f.px(t);
    out += fmt::format(R"(<line x1="{0:.1f}" y1="{1:.1f}" x2="{0:.1f}" y2="{2:.1f}" stroke="#eee"/>)", x, f.top,
                       f.height - f.bottom);
    out += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" font-size="11" text-anchor="middle">{}</text>)", x,
                       f.height - f.bottom + 15, tick_label(t, xt));
  }
  const auto yt = ticks(f.y0, f.y1, 5);
  for (const double t : yt) {
    const double y = f.py(t);
    out += fmt::format(R"(<line x1="{0:.1f}" y1="{1:.1f}" x2="{2:.1f}" y2="{1:.1f}" stroke="#eee"/>)", f.left, y,
                       f.width - f.right);
    out += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" font-size="11" text-anchor="end">{}</text>)", f.left - 5, y + 4,
                       tick_label(t, yt));
  }
  out += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" font-size="12" text-anchor="middle">{}</text>)",
                     (f.left + f.width - f.right) / 2, f.height - 10.0, escape(xl));
  out += fmt::format(
      R"svg(<text transform="translate(16,{:.1f}) rotate(-90)" font-size="12" text-anchor="middle">{}</text>)svg",
      (f.top + f.height - f.bottom) / 2, escape(yl));
  return out;
}

struct LegendLayout {
  std::vector<std::pair<double, double>> at;  // (x, y) of each entry's swatch
  int rows = 0;
};

// Legend entries flow left to right under the title and wrap, so many series never overlap it.
LegendLayout layout_legend(const std::vector<Series>& series, double left, double right_edge) {
  LegendLayout l;
  if (series.size() < 2 && (series.empty() || series[0].label.empty())) {
    return l;
  }
  double x = left;
  l.rows = 1;
  for (const auto& s : series) {
    const double w = 22 + 6.5 * static_cast<double>(s.label.size());
    if (x + w > right_edge && x > left) {
      x = left;
      ++l.rows;
    }
    l.at.emplace_back(x, 26.0 + 14.0 * (l.rows - 1));
    x += w;
  }
  return l;
}

std::string legend(const std::vector<Series>& series, const LegendLayout& l) {
  std::string out;
  for (std::size_t i = 0; i < l.at.size(); ++i) {
    const auto [x, y] = l.at[i];
    out += fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="10" height="10" fill="{}"/>)", x, y,
                       kPalette[i % kPaletteSize]);
    out +=
        fmt::format(R"(<text x="{:.1f}" y="{:.1f}" font-size="11">{}</text>)", x + 13, y + 9, escape(series[i].label));
  }
  return out;
}

std::string polyline(const Series& s, const Frame& f, const char* color, bool step) {
  std::string pts;
  const std::size_t stride = stride_for(s.x.size());
  double prev_y = 0;
  for (std::size_t i = 0; i < s.x.size(); i += stride) {
    if (step && i > 0) {
      pts += fmt::format("{:.1f},{:.1f} ", f.px(s.x[i]), prev_y);
    }
    prev_y = f.py(s.y[i]);
    pts += fmt::format("{:.1f},{:.1f} ", f.px(s.x[i]), prev_y);
  }
  return fmt::format(R"(<polyline class="series" fill="none" stroke="{}" stroke-width="1.6" points="{}"/>)", color,
                     pts);
}

std::string band(const Series& s, const Frame& f, const char* color) {
  if (s.lower.empty() || s.upper.empty()) {
    return {};
  }
  std::string pts;
  const std::size_t stride = stride_for(s.x.size());
  for (std::size_t i = 0; i < s.x.size(); i += stride) {
    pts += fmt::format("{:.1f},{:.1f} ", f.px(s.x[i]), f.py(s.upper[i]));
  }
  for (std::size_t i = (s.x.size() - 1) / stride * stride + 1; i-- > 0;) {
    if (i % stride == 0) {
      pts += fmt::format("{:.1f},{:.1f} ", f.px(s.x[i]), f.py(s.lower[i]));
    }
  }
  return fmt::format(R"(<polygon class="band" fill="{}" fill-opacity="0.2" stroke="none" points="{}"/>)", color, pts);
}

std::string points(const Series& s, const Frame& f, const char* color) {
  std::string out;
  const std::size_t stride = stride_for(s.x.size());
  for (std::size_t i = 0; i < s.x.size(); i += stride) {
    out += fmt::format(R"(<circle cx="{:.1f}" cy="{:.1f}" r="2.2" fill="{}" fill-opacity="0.7"/>)", f.px(s.x[i]),
                       f.py(s.y[i]), color);
  }
  return out;
}

std::string bars(const Series& s, const Frame& f, const char* color) {
  std::string out;
  double width = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < s.x.size(); ++i) {
    width = std::min(width, std::abs(s.x[i] - s.x[i - 1]));
  }
  if (!std::isfinite(width) || width <= 0) {
    width = (f.x1 - f.x0) / 50;
  }
  const double base = f.py(std::max(0.0, f.y0));
  const std::size_t stride = stride_for(s.x.size());
  for (std::size_t i = 0; i < s.x.size(); i += stride) {
    const double xl = f.px(s.x[i] - width / 2);
    const double w = std::max(0.8, f.px(s.x[i] + width / 2) - xl);
    const double top = f.py(s.y[i]);
    out += fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="{}" fill-opacity="0.75"/>)",
                       xl, std::min(top, base), w, std::abs(base - top), color);
  }
  return out;
}

std::string markers_svg(const std::vector<Marker>& markers, const Frame& f) {
  std::string out;
  int row = 0;
  for (const auto& m : markers) {
    if (m.x < f.x0 || m.x > f.x1) {
      continue;
    }
    const double x = f.px(m.x);
    out += fmt::format(
        R"(<line class="marker" x1="{0:.1f}" y1="{1:.1f}" x2="{0:.1f}" y2="{2:.1f}" stroke="#444" stroke-dasharray="4 3"/>)",
        x, f.top, f.height - f.bottom);
    out += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" font-size="11" fill="#444">{} = {}</text>)", x + 3,
                       f.top + 13 + 13.0 * (row++ % 3), escape(m.label), format_number(m.x));
  }
  return out;
}

// A timing diagram: each series is one signal row; y holds its level (0/1 or an analog fraction) at
// the times in x, drawn as a step trace in its own lane.
std::string timing(const std::vector<Series>& series, const Frame& f_in) {
  Frame f = f_in;
  f.left = 150;
  std::string out;
  const double lane = (f.height - f.top - f.bottom) / std::max<double>(1.0, static_cast<double>(series.size()));
  for (std::size_t i = 0; i < series.size(); ++i) {
    const auto& s = series[i];
    const double hi = f.top + lane * static_cast<double>(i) + lane * 0.2;
    const double lo = f.top + lane * static_cast<double>(i + 1) - lane * 0.2;
    double ymin = 0, ymax = 1;
    for (const double v : s.y) {
      ymin = std::min(ymin, v);
      ymax = std::max(ymax, v);
    }
    auto level = [&](double v) { return lo - (v - ymin) / (ymax - ymin) * (lo - hi); };
    std::string pts;
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      if (k > 0) {
        pts += fmt::format("{:.1f},{:.1f} ", f.px(s.x[k]), level(s.y[k - 1]));
      }
      pts += fmt::format("{:.1f},{:.1f} ", f.px(s.x[k]), level(s.y[k]));
    }
    out += fmt::format(R"(<text x="6" y="{:.1f}" font-size="12">{}</text>)", (hi + lo) / 2 + 4, escape(s.label));
    out += fmt::format(R"(<polyline class="series" fill="none" stroke="{}" stroke-width="1.8" points="{}"/>)",
                       kPalette[i % kPaletteSize], pts);
  }
  for (const double t : ticks(f.x0, f.x1)) {
    out += fmt::format(R"(<text x="{:.1f}" y="{:.1f}" font-size="11" text-anchor="middle">{}</text>)", f.px(t),
                       f.height - f.bottom + 15, format_number(t));
  }
  return out;
}

}  // namespace

void check_plot(const nlohmann::json& plot, const std::string& where) {
  if (!plot.is_object()) {
    throw BadInput(where + ": a plot must be an object");
  }
  for (const char* key : {"id", "title", "kind", "series"}) {
    if (!plot.contains(key)) {
      throw BadInput(fmt::format("{}: plot lacks '{}'", where, key));
    }
  }
  const auto kind = plot.at("kind").get<std::string>();
  if (kind != "histogram" && kind != "line" && kind != "scatter" && kind != "timing") {
    throw BadInput(fmt::format("{}: kind: got \"{}\", expected histogram, line, scatter or timing", where, kind));
  }
  if (!plot.at("series").is_array()) {
    throw BadInput(where + ": 'series' must be an array");
  }
  (void)read_series(plot, where);
}

std::string render_plot_svg(const nlohmann::json& plot, SvgSize size) {
  const std::string id = plot.value("id", std::string{"unnamed"});
  const std::string where = "plot '" + id + "'";
  check_plot(plot, where);
  const auto series = read_series(plot, where);
  const auto kind = plot.at("kind").get<std::string>();
  std::vector<Marker> markers;
  for (const auto& m : plot.value("markers", nlohmann::json::array())) {
    markers.push_back({m.value("label", std::string{}), m.value("x", 0.0)});
  }

  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
      if (!s.lower.empty()) {
        y0 = std::min(y0, s.lower[i]);
        y1 = std::max(y1, s.upper[i]);
      }
    }
  }
  for (const auto& m : markers) {
    x0 = std::min(x0, m.x);
    x1 = std::max(x1, m.x);
  }
  if (!std::isfinite(x0)) {
    x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  }
  if (kind == "histogram") {
    y0 = std::min(0.0, y0);
    const double pad = (x1 - x0) * 0.03;
    x0 -= pad;
    x1 += pad;
  }
  widen(x0, x1);
  widen(y0, y1);
  if (kind != "timing") {
    const double pad = (y1 - y0) * 0.05;
    y1 += pad;
    if (kind != "histogram") {
      y0 -= pad;
    }
  }
  Frame f{x0, x1, y0, y1};
  f.width = size.width;
  const LegendLayout leg = kind == "timing" ? LegendLayout{} : layout_legend(series, f.left, f.width - f.right);
  f.top = 34 + 14.0 * leg.rows;
  f.height = kind == "timing" ? std::max(160, 40 + 60 * static_cast<int>(series.size())) : size.height;

  std::string body;
  if (kind == "timing") {
    body += fmt::format(R"(<text x="10" y="20" font-size="15" font-weight="bold">{}</text>)",
                        escape(plot.at("title").get<std::string>()));
    body += timing(series, f);
    body += markers_svg(markers, f);
  } else {
    body += axes(f, plot.at("title").get<std::string>(), plot.value("x_label", std::string{}),
                 plot.value("y_label", std::string{}));
    for (std::size_t i = 0; i < series.size(); ++i) {
      const auto& s = series[i];
      const char* color = kPalette[i % kPaletteSize];
      std::string style = s.style;
      if (style.empty()) {
        style = kind == "histogram" ? "bars" : kind == "scatter" ? "points" : "line";
      }
      body += band(s, f, color);
      if (style == "bars") {
        body += bars(s, f, color);
      } else if (style == "points") {
        body += points(s, f, color);
      } else if (style == "step") {
        body += polyline(s, f, color, true);
      } else if (style != "band") {
        body += polyline(s, f, color, false);
      }
    }
    body += markers_svg(markers, f);
    body += legend(series, leg);
  }
  return fmt::format(
      R"(<svg id="plot-{}" class="plot plot-{}" width="{}" height="{}" viewBox="0 0 {} {}" role="img" aria-label="{}">{}</svg>)",
      safe_id(id), kind, f.width, f.height, f.width, f.height, escape(plot.at("title").get<std::string>()), body);
}

}  // namespace timerig::reports

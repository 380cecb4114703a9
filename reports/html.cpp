#include "reports/html.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace timerig::reports {

std::string escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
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

std::string format_number(double value, int significant) {
  if (!std::isfinite(value)) {
    return std::isnan(value) ? "n/a" : (value > 0 ? "inf" : "-inf");
  }
  const double mag = std::abs(value);
  if (mag == 0.0) {
    return "0";
  }
  if (mag < 1e-3 || mag >= 1e7) {
    return fmt::format("{:.{}g}", value, significant);
  }
  // Plain decimals in the everyday range (10000, not 1e+04), trailing zeros dropped.
  const int decimals = std::max(0, significant - 1 - static_cast<int>(std::floor(std::log10(mag))));
  std::string text = fmt::format("{:.{}f}", value, decimals);
  if (text.find('.') != std::string::npos) {
    text.erase(text.find_last_not_of('0') + 1);
    if (text.back() == '.') {
      text.pop_back();
    }
  }
  return text == "-0" ? "0" : text;
}

std::string safe_id(std::string_view text) {
  std::string out;
  for (const char c : text) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_';
    out += ok ? c : '-';
  }
  return out.empty() ? "unnamed" : out;
}

namespace {
// Plain system font stacks only: a page must look the same offline and never fetch a font.
constexpr std::string_view kStyle = R"(
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:2em auto;max-width:1180px;color:#222;padding:0 1em}
h1{font-size:1.6em;margin-bottom:.2em}h2{font-size:1.25em;margin-top:1.6em;border-bottom:1px solid #ddd}
table{border-collapse:collapse;margin:.6em 0;font-size:.92em}
th,td{border:1px solid #ccc;padding:.25em .6em;text-align:left;vertical-align:top}
th{background:#f3f3f3}td.num{text-align:right;font-variant-numeric:tabular-nums}
table.nested{margin:0;font-size:1em}table.nested th{font-weight:normal}
.pass{background:#e3f6e3}.fail{background:#fbe0e0}.marginal{background:#fff3cd}.unchecked{color:#777}
.characterized{background:#e6eefb}.error,.aborted{background:#fbe0e0}.badge{display:inline-block;padding:.1em .6em;border-radius:.3em;font-weight:bold}
figure{margin:1em 0}figcaption{font-size:.9em;color:#555}
svg text{font-family:system-ui,sans-serif}
pre{background:#f7f7f7;padding:.6em;overflow-x:auto;font-size:.85em}
.muted{color:#777}
)";
}  // namespace

std::string page(const std::string& title, const std::string& body_html) {
  return fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<title>{}</title>\n<link rel=\"icon\" "
      "href=\"data:,\">\n<style>{}</style>\n</head>\n<body>\n{}\n</body>\n</html>\n",
      escape(title), kStyle, body_html);
}

}  // namespace timerig::reports

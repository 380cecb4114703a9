#pragma once
// Small helpers for writing self-contained HTML: escaping, number formatting, and the page frame
// with its inline stylesheet (no scripts, no fonts, nothing fetched at view time).

#include <string>
#include <string_view>

namespace timerig::reports {

/// Escapes &, <, >, " and ' for text and attribute values.
std::string escape(std::string_view text);
/// A number with `significant` digits, without trailing noise ("12.5", "0.00031", "1.2e+09").
std::string format_number(double value, int significant = 4);
/// An id usable in HTML and SVG (letters, digits, '-', '_'; anything else becomes '-').
std::string safe_id(std::string_view text);
/// The complete page: doctype, charset, title, inline CSS, then `body_html`.
std::string page(const std::string& title, const std::string& body_html);

}  // namespace timerig::reports

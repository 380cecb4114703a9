#include "reports/index_page.hpp"

#include <fmt/format.h>

#include "reports/html.hpp"
#include "reports/svg_plot.hpp"

namespace timerig::reports {

std::string render_index_html(const std::string& title, const std::vector<IndexEntry>& entries,
                              const nlohmann::json& extra_plots, const std::string& footer_html) {
  std::string body = fmt::format("<h1>{}</h1>\n", escape(title));
  body +=
      "<table id=\"index\"><tr><th>procedure</th><th>subject</th><th>conditions</th><th>outcome</th>"
      "<th>measurements (fail / marginal / total)</th><th>started (UTC)</th><th>report</th></tr>\n";
  for (const auto& e : entries) {
    const auto& r = e.record;
    int fail = 0, marginal = 0, total = 0;
    for (const auto& m : r.value("measurements", nlohmann::json::array())) {
      ++total;
      const auto o = m.value("outcome", std::string{});
      fail += o == "fail" ? 1 : 0;
      marginal += o == "marginal" ? 1 : 0;
    }
    const auto outcome = r.value("outcome", std::string{"?"});
    const auto subject = r.value("subject", nlohmann::json::object());
    body += fmt::format(
        "<tr class=\"{}\"><td>{}</td><td>{} {}</td><td>{}</td><td>{}</td><td class=\"num\">{} / {} / {}</td>"
        "<td>{}</td><td><a href=\"{}\">{}</a></td></tr>\n",
        safe_id(outcome), escape(r.value("procedure", nlohmann::json::object()).value("name", std::string{})),
        escape(subject.value("model", std::string{})), escape(subject.value("unit", std::string{})),
        escape(r.value("conditions", std::string{})), escape(outcome), fail, marginal, total,
        escape(r.value("started_utc", std::string{})), escape(e.href), escape(e.href));
  }
  body += "</table>\n";
  if (!extra_plots.empty()) {
    body += "<h2>History</h2>\n";
    for (const auto& p : extra_plots) {
      body += "<figure>" + render_plot_svg(p) + "</figure>\n";
    }
  }
  body += footer_html;
  return page(title, body);
}

}  // namespace timerig::reports

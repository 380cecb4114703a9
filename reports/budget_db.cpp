// Budget stages from the calibration DB: the latest value of a key/quantity names the record the
// stage's distribution comes from (its histogram), or, for a record without one, the key's stored
// quantiles of the same family.
#include <map>

#include <fmt/format.h>

#include "calibration/store.hpp"
#include "core/errors.hpp"
#include "reports/budget.hpp"
#include "reports/quantile_distribution.hpp"

namespace timerig::reports {

namespace {

double unit_ns(const std::string& unit) {
  if (unit == "ns") return 1.0;
  if (unit == "us" || unit == "µs") return 1e3;
  if (unit == "ms") return 1e6;
  if (unit == "s") return 1e9;
  return 0.0;
}

bool has_histogram(const nlohmann::json& record, const std::string& plot_id) {
  const auto plots = record.value("raw", nlohmann::json::object()).value("plots", nlohmann::json::array());
  for (const auto& plot : plots) {
    if (plot.value("kind", std::string{}) == "histogram" &&
        (plot_id.empty() || plot.value("id", std::string{}) == plot_id)) {
      return true;
    }
  }
  return false;
}

/// "measure_to_arrival_p99_us" -> {"measure_to_arrival", "p99", "us"}; "exposure_us" -> {"exposure", "", "us"}.
struct QuantityName {
  std::string stem, tag, unit;
};
QuantityName split_quantity(const std::string& quantity) {
  QuantityName q;
  std::string rest = quantity;
  const auto last = rest.rfind('_');
  if (last != std::string::npos && unit_ns(rest.substr(last + 1)) > 0) {
    q.unit = rest.substr(last + 1);
    rest = rest.substr(0, last);
  }
  const auto tag = rest.rfind('_');
  if (tag != std::string::npos && quantile_of_tag(rest.substr(tag + 1))) {
    q.tag = rest.substr(tag + 1);
    rest = rest.substr(0, tag);
  }
  q.stem = rest;
  return q;
}

std::string percent(double p) { return fmt::format("p{:g}", p * 100.0); }

}  // namespace

DbStage stage_from_db(const std::string& url, const std::string& key, const std::string& quantity,
                      const std::string& plot_id, const std::string& unit) {
  auto store = calibration::open_store(url);
  const auto calibration = store->show(key);  // BadInput naming the known keys when unknown
  const calibration::StoredValue* chosen = nullptr;
  std::vector<std::string> quantities;
  for (const auto& v : calibration.latest) {
    quantities.push_back(v.value.quantity);
    if (v.value.quantity == quantity) {
      chosen = &v;
    }
  }
  if (chosen == nullptr) {
    throw BadInput(
        fmt::format("{}: key '{}' has no quantity '{}' (it has: {})", url, key, quantity, fmt::join(quantities, ", ")));
  }
  const std::string& record_id = chosen->provenance.record_id;
  const std::string where = fmt::format("db {} key {} quantity {} record {}", url, key, quantity, record_id);
  const auto record = store->record_json(record_id);
  if (has_histogram(record, plot_id)) {
    return {stage_from_record_json(record, where, plot_id, unit), where};
  }
  if (!plot_id.empty()) {
    throw BadInput(fmt::format("{}: record {} (latest for {}/{}) has no histogram plot with id '{}'", url, record_id,
                               key, quantity, plot_id));
  }
  // No histogram: the key's stored quantiles of the quantity's family, from the same record.
  const auto family = split_quantity(quantity);
  std::vector<QuantileKnot> knots;
  std::vector<std::string> used;
  std::map<double, std::string> tags;
  for (const auto& v : calibration.latest) {
    const auto q = split_quantity(v.value.quantity);
    const double scale = unit_ns(v.value.unit.empty() ? q.unit : v.value.unit);
    if (q.stem != family.stem || q.tag.empty() || scale == 0.0 || v.provenance.record_id != record_id) {
      continue;
    }
    const double p = *quantile_of_tag(q.tag);
    knots.push_back({p, v.value.value * scale});
    tags[p] = v.value.quantity;
  }
  for (const auto& [p, name] : tags) {
    used.push_back(percent(p));
  }
  if (tags.size() < 2) {
    throw BadInput(
        fmt::format("{}: record {} (latest for {}/{}) has no histogram plot in raw.plots, and key '{}' has {} stored "
                    "quantile(s) {}_pNN_<unit> from that record (a distribution needs two or more, e.g. {}_p50_us and "
                    "{}_p99_us)",
                    url, record_id, key, quantity, key, tags.size(), family.stem, family.stem, family.stem));
  }
  return {distribution_through_quantiles(std::move(knots)),
          fmt::format("{} (no histogram in the record: empirical through the stored quantiles {} of {})", where,
                      fmt::join(used, ", "), family.stem)};
}

}  // namespace timerig::reports

#include "rig/sync/exchange_csv.hpp"

#include <charconv>
#include <fstream>
#include <string_view>

#include <fmt/format.h>

#include "core/errors.hpp"

namespace timerig::rig {

namespace {

template <class T>
bool parse_field(std::string_view& rest, T& out) {
  const auto comma = rest.find(',');
  const std::string_view field = rest.substr(0, comma);
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), out);
  if (ec != std::errc{} || end != field.data() + field.size()) {
    return false;
  }
  rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
  return true;
}

RigTime ticks_to_rig(std::uint64_t ticks, std::uint32_t timer_hz) {
  const std::uint64_t whole = ticks / timer_hz;
  const std::uint64_t rest = ticks % timer_hz;
  return RigTime::from_ns(static_cast<std::int64_t>(whole * 1000000000ULL + rest * 1000000000ULL / timer_hz));
}

}  // namespace

std::vector<SyncExchange> read_exchanges_csv(const std::string& path, std::uint32_t timer_hz) {
  std::ifstream in(path);
  if (!in) {
    throw BadInput(fmt::format("{}: cannot read", path));
  }
  std::string line;
  if (!std::getline(in, line) || line != kExchangesCsvHeader) {
    throw BadInput(fmt::format("{}:1: expected the header \"{}\"", path, kExchangesCsvHeader));
  }
  std::vector<SyncExchange> out;
  for (std::size_t number = 2; std::getline(in, line); ++number) {
    if (line.empty()) {
      continue;
    }
    std::string_view rest(line);
    std::int64_t t1 = 0;
    std::uint64_t t2 = 0;
    std::uint64_t t3 = 0;
    std::int64_t t4 = 0;
    if (!parse_field(rest, t1) || !parse_field(rest, t2) || !parse_field(rest, t3) || !parse_field(rest, t4) ||
        !rest.empty()) {
      throw BadInput(
          fmt::format("{}:{}: got \"{}\", expected t1_ns,t2_ticks,t3_ticks,t4_ns (integers)", path, number, line));
    }
    out.push_back(
        {HostTime::from_ns(t1), ticks_to_rig(t2, timer_hz), ticks_to_rig(t3, timer_hz), HostTime::from_ns(t4)});
  }
  return out;
}

}  // namespace timerig::rig

#include <catch2/catch.hpp>

#include <deque>

#include "core/errors.hpp"
#include "drivers/edges/rfc2783/rfc2783_source.hpp"

using namespace timerig;
using namespace timerig::drivers;

namespace {
// A scripted kernel at the PPS ioctl boundary: each fetch returns the next pps_info.
class ScriptedPps final : public PpsApi {
 public:
  ScriptedPps(int caps, std::deque<pps_info_t> script, int* mode_out)
      : caps_(caps), script_(std::move(script)), mode_(mode_out) {}
  int capabilities() override { return caps_; }
  void set_mode(int mode) override { *mode_ = mode; }
  std::optional<pps_info_t> fetch(Duration /*timeout*/) override {
    if (script_.empty()) {
      return std::nullopt;
    }
    auto i = script_.front();
    script_.pop_front();
    return i;
  }

 private:
  int caps_;
  std::deque<pps_info_t> script_;
  int* mode_;
};

pps_info_t info(unsigned long aseq, std::int64_t assert_ns, unsigned long cseq, std::int64_t clear_ns) {
  pps_info_t i{};
  i.assert_sequence = aseq;
  i.assert_tu.tspec = {static_cast<time_t>(assert_ns / 1000000000), static_cast<long>(assert_ns % 1000000000)};
  i.clear_sequence = cseq;
  i.clear_tu.tspec = {static_cast<time_t>(clear_ns / 1000000000), static_cast<long>(clear_ns % 1000000000)};
  return i;
}
}  // namespace

TEST_CASE("RFC 2783: assert and clear stamps become edges; sequence jumps are lost edges") {
  const std::int64_t s = 1000000000;
  const std::int64_t realtime_offset = 1700000000LL * s;  // CLOCK_REALTIME - CLOCK_MONOTONIC
  std::deque<pps_info_t> script = {
      info(41, realtime_offset + 99 * s, 40, realtime_offset + 98 * s + 100000000),  // held before open
      info(42, realtime_offset + 100 * s + 1234, 40, realtime_offset + 98 * s + 100000000),
      info(42, realtime_offset + 100 * s + 1234, 41, realtime_offset + 100 * s + 100000000),  // only clear
      info(42, realtime_offset + 100 * s + 1234, 41, realtime_offset + 100 * s + 100000000),  // nothing new
      info(45, realtime_offset + 103 * s + 77, 44, realtime_offset + 103 * s + 100000000),    // 2 asserts lost
  };
  int mode = 0;
  Rfc2783Options o;
  o.capture_clear = true;
  o.realtime_minus_monotonic = Duration{realtime_offset};
  Rfc2783Source src("pps0", std::make_unique<ScriptedPps>(PPS_CAPTUREBOTH | PPS_TSFMT_TSPEC, script, &mode), o);
  CHECK((mode & PPS_CAPTUREBOTH) == PPS_CAPTUREBOTH);
  for (int i = 0; i < 6; ++i) {
    src.poll(milliseconds(10));
  }
  const auto edges = src.take_edges();
  REQUIRE(edges.size() == 4);
  CHECK(edges[0].polarity == Polarity::rising);
  CHECK(edges[0].canonical.ns() == 100 * s + 1234);  // realtime stamp moved onto CLOCK_MONOTONIC
  CHECK(edges[0].sequence == 42);
  CHECK(edges[1].polarity == Polarity::falling);
  CHECK(edges[1].canonical.ns() == 100 * s + 100000000);
  CHECK(edges[2].sequence == 45);
  CHECK(edges[2].canonical.ns() == 103 * s + 77);
  CHECK(edges[3].polarity == Polarity::falling);
  CHECK(src.lost_edges() == 2 + 2);  // asserts 43, 44 and clears 42, 43
  CHECK(src.take_edges().empty());
}

TEST_CASE("RFC 2783: a source that cannot capture the requested edge is refused") {
  int mode = 0;
  Rfc2783Options o;
  o.capture_clear = true;
  CHECK_THROWS_AS(
      Rfc2783Source("pps0", std::make_unique<ScriptedPps>(PPS_CAPTUREASSERT, std::deque<pps_info_t>{}, &mode), o),
      DeviceError);
}

TEST_CASE("RFC 2783: opening a path that is not a PPS device fails as a device error") {
  CHECK_THROWS_AS(TimeppsApi("/dev/null"), DeviceError);
  CHECK_THROWS_AS(TimeppsApi("/nonexistent/pps9"), DeviceError);
}

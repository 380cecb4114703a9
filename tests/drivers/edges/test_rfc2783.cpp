#include <catch2/catch.hpp>

#include <deque>
#include <utility>

#include "core/errors.hpp"
#include "drivers/edges/rfc2783/rfc2783_source.hpp"

using namespace timerig;
using namespace timerig::drivers;

namespace {
constexpr std::int64_t kS = 1000000000;
constexpr std::int64_t kRealtimeOffset = 1700000000LL * kS;  // CLOCK_REALTIME - CLOCK_MONOTONIC

/// What the scripted kernel was asked to do.
struct PpsCalls {
  int set_params = 0;
  int mode_set = 0;  ///< the mode of the last PPS_SETPARAMS
};

// A scripted kernel at the PPS ioctl boundary: each fetch returns the next pps_info.
class ScriptedPps final : public PpsApi {
 public:
  ScriptedPps(int caps, std::deque<pps_info_t> script, PpsCalls* calls, int mode = PPS_TSFMT_TSPEC, int refuse_with = 0)
      : caps_(caps), mode_(mode), refuse_with_(refuse_with), script_(std::move(script)), calls_(calls) {}
  int capabilities() override { return caps_; }
  pps_params_t params() override {
    pps_params_t p{};
    p.api_version = PPS_API_VERS_1;
    p.mode = mode_;
    return p;
  }
  int set_params(const pps_params_t& p) override {
    ++calls_->set_params;
    if (refuse_with_ != 0) {
      return refuse_with_;
    }
    calls_->mode_set = p.mode;
    mode_ = p.mode;
    return 0;
  }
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
  int mode_;
  int refuse_with_;
  std::deque<pps_info_t> script_;
  PpsCalls* calls_;
};

/// CLOCK_REALTIME against the host clock, read twice per fetch (before and after): the n-th reading
/// is scripted; past the script the last one holds.
class ScriptedRealtime final : public RealtimeClock {
 public:
  explicit ScriptedRealtime(std::deque<RealtimeReading> readings) : readings_(std::move(readings)) {}
  [[nodiscard]] RealtimeReading read() const override {
    const RealtimeReading r = readings_.front();
    if (readings_.size() > 1) {
      readings_.pop_front();
    }
    return r;
  }

 private:
  mutable std::deque<RealtimeReading> readings_;
};

std::unique_ptr<RealtimeClock> fixed_realtime(std::int64_t offset_ns) {
  return std::make_unique<ScriptedRealtime>(std::deque<RealtimeReading>{{HostTime{}, Duration{offset_ns}}});
}

timespec ts_of(std::int64_t ns) { return {static_cast<time_t>(ns / kS), static_cast<long>(ns % kS)}; }

pps_info_t info(unsigned long aseq, std::int64_t assert_ns, unsigned long cseq, std::int64_t clear_ns) {
  pps_info_t i{};
  i.assert_sequence = aseq;
  i.assert_tu.tspec = ts_of(assert_ns);
  i.clear_sequence = cseq;
  i.clear_tu.tspec = ts_of(clear_ns);
  return i;
}
}  // namespace

TEST_CASE("RFC 2783: assert and clear stamps become edges; sequence jumps are lost edges") {
  const std::int64_t s = kS;
  const std::int64_t realtime_offset = kRealtimeOffset;
  std::deque<pps_info_t> script = {
      info(41, realtime_offset + 99 * s, 40, realtime_offset + 98 * s + 100000000),  // held before open
      info(42, realtime_offset + 100 * s + 1234, 40, realtime_offset + 98 * s + 100000000),
      info(42, realtime_offset + 100 * s + 1234, 41, realtime_offset + 100 * s + 100000000),  // only clear
      info(42, realtime_offset + 100 * s + 1234, 41, realtime_offset + 100 * s + 100000000),  // nothing new
      info(45, realtime_offset + 103 * s + 77, 44, realtime_offset + 103 * s + 100000000),    // 2 asserts lost
  };
  PpsCalls calls;
  Rfc2783Options o;
  o.capture_clear = true;
  Rfc2783Source src("pps0", std::make_unique<ScriptedPps>(PPS_CAPTUREBOTH | PPS_TSFMT_TSPEC, script, &calls), o,
                    fixed_realtime(realtime_offset));
  CHECK((calls.mode_set & PPS_CAPTUREBOTH) == PPS_CAPTUREBOTH);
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

TEST_CASE("RFC 2783: a device already capturing asserts keeps the mode its other user set") {
  // chrony's refclock has the device capturing asserts, with its own offset and echo settings.
  const int chrony_mode = PPS_CAPTUREASSERT | PPS_OFFSETASSERT | PPS_ECHOASSERT | PPS_TSFMT_TSPEC;
  PpsCalls calls;
  Rfc2783Source src("/dev/pps0",
                    std::make_unique<ScriptedPps>(PPS_CAPTUREBOTH | PPS_OFFSETASSERT | PPS_ECHOASSERT | PPS_TSFMT_TSPEC,
                                                  std::deque<pps_info_t>{}, &calls, chrony_mode),
                    Rfc2783Options{}, fixed_realtime(0));
  CHECK(calls.set_params == 0);  // PPS_SETPARAMS is never called: nothing needs CAP_SYS_TIME
  CHECK_FALSE(src.set_capture_mode());
}

TEST_CASE("RFC 2783: capture that is off is turned on, keeping the other mode bits") {
  // Another consumer captures clear edges only; we need asserts too.
  PpsCalls calls;
  Rfc2783Source src(
      "/dev/pps0",
      std::make_unique<ScriptedPps>(PPS_CAPTUREBOTH | PPS_OFFSETCLEAR | PPS_TSFMT_TSPEC, std::deque<pps_info_t>{},
                                    &calls, PPS_CAPTURECLEAR | PPS_OFFSETCLEAR | PPS_TSFMT_TSPEC),
      Rfc2783Options{}, fixed_realtime(0));
  CHECK(calls.set_params == 1);
  CHECK(calls.mode_set == (PPS_CAPTUREASSERT | PPS_CAPTURECLEAR | PPS_OFFSETCLEAR | PPS_TSFMT_TSPEC));
  CHECK(src.set_capture_mode());
}

TEST_CASE("RFC 2783: capture off and PPS_SETPARAMS refused names the capability that is missing") {
  PpsCalls calls;
  CHECK_THROWS_WITH(
      Rfc2783Source("/dev/pps0",
                    std::make_unique<ScriptedPps>(PPS_CAPTUREASSERT | PPS_TSFMT_TSPEC, std::deque<pps_info_t>{}, &calls,
                                                  PPS_TSFMT_TSPEC, EPERM),
                    Rfc2783Options{}, fixed_realtime(0)),
      Catch::Contains("/dev/pps0") && Catch::Contains("assert capture is off") && Catch::Contains("CAP_SYS_TIME") &&
          Catch::Contains("chrony"));
  CHECK(calls.set_params == 1);
}

TEST_CASE("RFC 2783: a realtime step or leap second between pulses moves no canonical stamp") {
  // Pulses at host 100..104 s. The realtime clock is stepped back one second (a leap second) at
  // 101.5 s, and forward 3 s (an NTP step) during the fetch that returns the pulse of 103 s.
  const std::int64_t leap = kRealtimeOffset - kS;
  const std::int64_t stepped = leap + 3 * kS;
  std::deque<pps_info_t> script = {
      info(9, kRealtimeOffset + 99 * kS, 0, 0),  // baseline held before open
      info(10, kRealtimeOffset + 100 * kS, 0, 0),
      info(11, kRealtimeOffset + 101 * kS, 0, 0),
      info(12, leap + 102 * kS, 0, 0),
      info(13, leap + 103 * kS, 0, 0),  // stamped before the step in this fetch
      info(14, stepped + 104 * kS, 0, 0),
  };
  const auto reading = [](std::int64_t host_ns, std::int64_t offset) {
    return RealtimeReading{HostTime::from_ns(host_ns), Duration{offset}};
  };
  std::deque<RealtimeReading> readings;
  for (int k = 0; k < 6; ++k) {
    const std::int64_t at = (99 + k) * kS;
    const std::int64_t off = at < 101 * kS + kS / 2 ? kRealtimeOffset : leap;
    readings.push_back(reading(at - kS / 2, k == 4 ? leap : off));                        // before the fetch
    readings.push_back(reading(at + 1000, k == 4 ? stepped : (k == 5 ? stepped : off)));  // after it
  }
  PpsCalls calls;
  Rfc2783Source src("pps0", std::make_unique<ScriptedPps>(PPS_CAPTUREASSERT | PPS_TSFMT_TSPEC, script, &calls),
                    Rfc2783Options{}, std::make_unique<ScriptedRealtime>(readings));
  for (int i = 0; i < 6; ++i) {
    src.poll(milliseconds(10));
  }
  const auto edges = src.take_edges();
  REQUIRE(edges.size() == 5);
  for (std::size_t i = 0; i < edges.size(); ++i) {
    CAPTURE(i);
    CHECK(edges[i].canonical.ns() == static_cast<std::int64_t>(100 + i) * kS);
  }
  CHECK(src.lost_edges() == 0);
}

TEST_CASE("RFC 2783: a source that cannot capture the requested edge is refused") {
  PpsCalls calls;
  Rfc2783Options o;
  o.capture_clear = true;
  CHECK_THROWS_AS(
      Rfc2783Source("pps0", std::make_unique<ScriptedPps>(PPS_CAPTUREASSERT, std::deque<pps_info_t>{}, &calls), o,
                    fixed_realtime(0)),
      DeviceError);
}

TEST_CASE("RFC 2783: opening a path that is not a PPS device fails as a device error") {
  CHECK_THROWS_AS(TimeppsApi("/dev/null"), DeviceError);
  CHECK_THROWS_AS(TimeppsApi("/nonexistent/pps9"), DeviceError);
}

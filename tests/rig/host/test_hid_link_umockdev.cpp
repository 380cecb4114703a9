// The HID link (hidapi, hidraw backend) against an emulated /dev/hidraw0: umockdev replays a
// dialog in our own protocol — the host's requests as 65-byte writes (report ID 0 + report), the
// rig's replies as 64-byte reports computed by the real firmware core on a fake HAL — and answers
// hidapi's HIDIOCGRDESCSIZE probe from an in-process ioctl handler. Runs under umockdev-wrapper.

#include <fcntl.h>
#include <linux/hidraw.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <umockdev.h>
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "rig/firmware/core/firmware_core.hpp"
#include "rig/host/hid_link.hpp"
#include "tests/rig/firmware/fake_hal.hpp"
#include "tests/support/scratch_dir.hpp"
#include "tests/support/settable_host_clock.hpp"
#include "tests/support/umockdev_ioctl_thread.hpp"

using namespace timerig;
using namespace timerig::rig;
using namespace timerig::rig::protocol;

namespace {

std::string script_escape(const std::vector<std::uint8_t>& bytes) {
  std::string out;
  for (const auto b : bytes) {
    if (b < 32) {
      out += '^';
      out += static_cast<char>(b + 64);
    } else if (b == '^') {
      out += "^`";
    } else {
      out += static_cast<char>(b);
    }
  }
  return out;
}

std::vector<std::uint8_t> report(const std::vector<std::uint8_t>& frame, bool with_report_id) {
  const std::size_t offset = with_report_id ? 1 : 0;
  std::vector<std::uint8_t> r(host::HidLink::kReportSize + offset, 0);
  for (std::size_t i = 0; i < frame.size() && i + offset < r.size(); ++i) {
    r[i + offset] = frame[i];
  }
  return r;
}

/// Answers hidapi's HIDIOCGRDESCSIZE probe (the only ioctl the hidraw backend needs here).
gboolean answer_descriptor_probe(UMockdevIoctlBase* /*self*/, UMockdevIoctlClient* client, gpointer /*data*/) {
  if (umockdev_ioctl_client_get_request(client) != HIDIOCGRDESCSIZE) {
    return FALSE;
  }
  UMockdevIoctlData* arg = umockdev_ioctl_client_get_arg(client);
  UMockdevIoctlData* size = umockdev_ioctl_data_resolve(arg, 0, sizeof(int), nullptr);
  const int descriptor_size = 34;
  std::memcpy(size->data, &descriptor_size, sizeof descriptor_size);
  umockdev_ioctl_client_complete(client, 0, 0);
  return TRUE;
}

}  // namespace

TEST_CASE("HID link: frames of our protocol go out as reports and the rig's replies come back stamped") {
  UMockdevTestbed* testbed = umockdev_testbed_new();
  // A device node without contents is emulated as a PTY, which the script runner drives.
  GError* error = nullptr;
  REQUIRE(umockdev_testbed_add_from_string(testbed,
                                           "P: /devices/virtual/hidraw/hidraw0\nN: hidraw0\nE: SUBSYSTEM=hidraw\n"
                                           "E: DEVNAME=/dev/hidraw0\nA: dev=241:0\n",
                                           &error));

  // The dialog: each request as the host will write it, each reply as the real core answers it.
  testing::FakeHal hal;
  hal.raw = 777000;
  firmware::FirmwareCore core(hal, {1, 0, 0});
  const std::vector<std::vector<std::uint8_t>> requests = {
      testing::request(Hello{0x1234}, 0), testing::request(TimesyncRequest{5000000000}, 1),
      testing::request(ConfigureInput{1, kEdgesBoth}, 2), testing::request(StatusRequest{}, 3)};
  const auto script_path = (test::scratch_dir("hid") / "hid.script").string();
  std::ofstream script(script_path);
  std::vector<std::vector<Frame>> expected;
  for (const auto& req : requests) {
    script << "w 0 " << script_escape(report(req, true)) << "\n";
    hal.raw += 1000;
    core.on_rx(req.data(), req.size(), hal.raw);
    const std::vector<std::uint8_t> tx = hal.tx;
    expected.push_back(hal.take_frames());
    // The rig sends each frame in its own report.
    std::vector<std::uint8_t> frame;
    for (const auto b : tx) {
      frame.push_back(b);
      if (b == 0) {
        script << "r 0 " << script_escape(report(frame, false)) << "\n";
        frame.clear();
      }
    }
  }
  script.close();
  const bool loaded = umockdev_testbed_load_script(testbed, "/dev/hidraw0", script_path.c_str(), &error) != 0;
  INFO((error != nullptr ? error->message : ""));
  REQUIRE(loaded);
  test::IoctlHandlerThread probe(testbed, "/dev/hidraw0", &answer_descriptor_probe, nullptr);
  INFO(probe.error());
  REQUIRE(probe.attached());

  {
    // The emulated node is a PTY: raw mode lets bytes pass untouched, as they do on a hidraw node.
    const int fd = ::open("/dev/hidraw0", O_RDWR | O_NOCTTY);
    REQUIRE(fd >= 0);
    termios tio{};
    REQUIRE(tcgetattr(fd, &tio) == 0);
    cfmakeraw(&tio);
    REQUIRE(tcsetattr(fd, TCSANOW, &tio) == 0);
    ::close(fd);
  }
  test::SettableHostClock clock{5000000000};
  host::HidLink link("/dev/hidraw0", clock);
  REQUIRE(link.name() == "hid:/dev/hidraw0");
  REQUIRE(link.max_chunk() == 64);
  std::vector<std::pair<HostTime, Frame>> received;
  FrameDecoder decoder;
  link.on_receive([&](HostTime at, std::span<const std::uint8_t> bytes) {
    for (const auto b : bytes) {
      if (decoder.push(b) == FrameDecoder::Result::frame) {
        received.emplace_back(at, decoder.frame());
      }
    }
  });
  for (std::size_t i = 0; i < requests.size(); ++i) {
    clock.ns += 1000000;
    link.write(requests[i]);
    const std::size_t want = received.size() + expected[i].size();
    for (int attempt = 0; attempt < 200 && received.size() < want; ++attempt) {
      link.poll(milliseconds(10));
    }
    REQUIRE(received.size() == want);
    for (std::size_t k = 0; k < expected[i].size(); ++k) {
      const auto& [at, frame] = received[want - expected[i].size() + k];
      REQUIRE(at.ns() == clock.ns.load());
      REQUIRE(frame.type == expected[i][k].type);
      REQUIRE(frame.seq == expected[i][k].seq);
      REQUIRE(std::memcmp(frame.payload, expected[i][k].payload, frame.payload_length) == 0);
    }
  }
  Identify id{};
  REQUIRE(received[0].second.get(id));
  REQUIRE(+id.nonce == 0x1234);
  REQUIRE(std::string(id.serial) == "FAKE-1");
  TimesyncResponse ts{};
  REQUIRE(received[1].second.get(ts));
  REQUIRE(+ts.t1_ns == 5000000000);
  REQUIRE(+ts.t2_ticks == 779000);
  link.close();
  REQUIRE_FALSE(link.is_open());
  REQUIRE_THROWS_AS(link.write(requests[0]), DeviceError);
  g_object_unref(testbed);
}

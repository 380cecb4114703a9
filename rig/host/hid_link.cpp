#include "rig/host/hid_link.hpp"

#include <hidapi/hidapi.h>

#include <algorithm>
#include <array>
#include <cwchar>

#include <fmt/format.h>

#include "rig/host/rig_link_registry.hpp"
#include "rig/host/rig_section_keys.hpp"

namespace timerig::rig::host {

namespace {
std::string hid_error_text(hid_device* device) {
  const wchar_t* text = hid_error(device);
  if (text == nullptr) {
    return "unknown error";
  }
  std::string out;
  for (const wchar_t* p = text; *p != 0; ++p) {
    out.push_back(*p < 128 ? static_cast<char>(*p) : '?');
  }
  return out;
}
}  // namespace

HidLink::HidLink(const std::string& path, const HostClock& clock) : where_(path), clock_(clock) {
  if (hid_init() != 0) {
    throw DeviceError("hidapi: initialisation failed");
  }
  device_ = hid_open_path(path.c_str());
  if (device_ == nullptr) {
    throw DeviceError(fmt::format("hid: cannot open {}: {}", path, hid_error_text(nullptr)));
  }
}

HidLink::HidLink(unsigned short vid, unsigned short pid, const std::string& serial, const HostClock& clock)
    : where_(fmt::format("{:04x}:{:04x}", vid, pid)), clock_(clock) {
  if (hid_init() != 0) {
    throw DeviceError("hidapi: initialisation failed");
  }
  std::wstring wide(serial.begin(), serial.end());
  device_ = hid_open(vid, pid, serial.empty() ? nullptr : wide.c_str());
  if (device_ == nullptr) {
    throw DeviceError(fmt::format("hid: no device {}{}", where_, serial.empty() ? "" : " serial " + serial));
  }
}

HidLink::~HidLink() { close(); }

void HidLink::do_write(std::span<const std::uint8_t> bytes) {
  // Report ID 0 (the rig's descriptor has no report IDs) followed by the 64-byte report.
  while (!bytes.empty()) {
    std::array<std::uint8_t, kReportSize + 1> report{};
    const std::size_t n = std::min(bytes.size(), kReportSize);
    std::copy_n(bytes.begin(), n, report.begin() + 1);
    if (hid_write(device_, report.data(), report.size()) < 0) {
      mark_lost(fmt::format("write failed: {}", hid_error_text(device_)));
      throw DeviceError(name() + ": link lost: " + lost_reason(), true);
    }
    bytes = bytes.subspan(n);
  }
}

void HidLink::do_poll(Duration max_wait) {
  std::array<std::uint8_t, kReportSize> report{};
  int wait_ms = static_cast<int>(std::max<std::int64_t>(0, max_wait.count() / 1000000));
  for (;;) {
    const int n = hid_read_timeout(device_, report.data(), report.size(), wait_ms);
    if (n < 0) {
      mark_lost(fmt::format("read failed: {}", hid_error_text(device_)));
      return;
    }
    if (n == 0) {
      return;
    }
    deliver(clock_.now(), std::span<const std::uint8_t>(report.data(), static_cast<std::size_t>(n)));
    wait_ms = 0;  // drain what is queued without waiting again
  }
}

void HidLink::do_close() {
  if (device_ != nullptr) {
    hid_close(device_);
    device_ = nullptr;
  }
}

RigLinkBackend hid_rig_link_backend() {
  return {"hid", [](const config::DeviceConfig& section, const config::Bench&) -> RigLinkRegistry::Opener {
            const auto& node = section.node;
            node.expect_keys(rig_section_keys({"driver", "path", "vid", "pid", "serial"}));
            if (node.has("path")) {
              const std::string path = node.string("path");
              return [path](Runtime& runtime) { return RigLink{{}, std::make_unique<HidLink>(path, runtime.clock())}; };
            }
            if (!node.has("vid") || !node.has("pid")) {
              node.fail("path", "either `path: /dev/hidrawN` or both `vid:` and `pid:`");
            }
            const auto vid = static_cast<unsigned short>(node.integer("vid", config::Range::between(0, 0xFFFF)));
            const auto pid = static_cast<unsigned short>(node.integer("pid", config::Range::between(0, 0xFFFF)));
            const std::string serial = node.string_or("serial", "");
            return [vid, pid, serial](Runtime& runtime) {
              return RigLink{{}, std::make_unique<HidLink>(vid, pid, serial, runtime.clock())};
            };
          }};
}

}  // namespace timerig::rig::host

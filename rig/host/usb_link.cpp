#include "rig/host/usb_link.hpp"

#include <libusb.h>

#include <algorithm>
#include <array>

#include <fmt/format.h>

#include "rig/host/rig_link_registry.hpp"
#include "rig/host/rig_section_keys.hpp"

namespace timerig::rig::host {

UsbLink::UsbLink(const UsbLinkOptions& options, const HostClock& clock) : options_(options), clock_(clock) {
  if (const int rc = libusb_init(&context_); rc != 0) {
    throw DeviceError(fmt::format("libusb: init failed: {}", libusb_error_name(rc)));
  }
  handle_ = libusb_open_device_with_vid_pid(context_, options_.vid, options_.pid);
  if (handle_ == nullptr) {
    libusb_exit(context_);
    context_ = nullptr;
    throw DeviceError(fmt::format("usb: no device {:04x}:{:04x}", options_.vid, options_.pid));
  }
  libusb_set_auto_detach_kernel_driver(handle_, 1);
  if (const int rc = libusb_claim_interface(handle_, options_.interface); rc != 0) {
    libusb_close(handle_);
    libusb_exit(context_);
    handle_ = nullptr;
    context_ = nullptr;
    throw DeviceError(fmt::format("usb {:04x}:{:04x}: cannot claim interface {}: {}", options_.vid, options_.pid,
                                  options_.interface, libusb_error_name(rc)));
  }
}

UsbLink::~UsbLink() { close(); }

std::string UsbLink::name() const { return fmt::format("usb:{:04x}:{:04x}", options_.vid, options_.pid); }

void UsbLink::do_write(std::span<const std::uint8_t> bytes) {
  std::vector<std::uint8_t> buffer(bytes.begin(), bytes.end());
  int transferred = 0;
  const int rc = libusb_bulk_transfer(handle_, options_.ep_out, buffer.data(), static_cast<int>(buffer.size()),
                                      &transferred, 1000);
  if (rc != 0 || transferred != static_cast<int>(buffer.size())) {
    mark_lost(fmt::format("bulk OUT failed: {}", libusb_error_name(rc)));
    throw DeviceError(name() + ": link lost: " + lost_reason(), true);
  }
}

void UsbLink::do_poll(Duration max_wait) {
  std::array<std::uint8_t, kPacketSize> packet{};
  // libusb treats a timeout of 0 as "forever": wait at least a millisecond.
  auto timeout_ms = static_cast<unsigned>(std::max<std::int64_t>(1, max_wait.count() / 1000000));
  for (;;) {
    int transferred = 0;
    const int rc = libusb_bulk_transfer(handle_, options_.ep_in, packet.data(), static_cast<int>(packet.size()),
                                        &transferred, timeout_ms);
    if (rc == LIBUSB_ERROR_TIMEOUT && transferred == 0) {
      return;
    }
    if (rc != 0 && rc != LIBUSB_ERROR_TIMEOUT) {
      mark_lost(fmt::format("bulk IN failed: {}", libusb_error_name(rc)));
      return;
    }
    deliver(clock_.now(), std::span<const std::uint8_t>(packet.data(), static_cast<std::size_t>(transferred)));
    timeout_ms = 1;
  }
}

void UsbLink::do_close() {
  if (handle_ != nullptr) {
    libusb_release_interface(handle_, options_.interface);
    libusb_close(handle_);
    handle_ = nullptr;
  }
  if (context_ != nullptr) {
    libusb_exit(context_);
    context_ = nullptr;
  }
}

RigLinkBackend usb_rig_link_backend() {
  return {"usb", [](const config::DeviceConfig& section, const config::Bench&) -> RigLinkRegistry::Opener {
            const auto& node = section.node;
            node.expect_keys(rig_section_keys({"driver", "vid", "pid", "interface", "ep_out", "ep_in"}));
            UsbLinkOptions options;
            options.vid = static_cast<std::uint16_t>(node.integer("vid", config::Range::between(0, 0xFFFF)));
            options.pid = static_cast<std::uint16_t>(node.integer("pid", config::Range::between(0, 0xFFFF)));
            options.interface = static_cast<int>(node.integer_or("interface", 0, config::Range::between(0, 255)));
            options.ep_out =
                static_cast<std::uint8_t>(node.integer_or("ep_out", 0x01, config::Range::between(0x01, 0x0F)));
            options.ep_in =
                static_cast<std::uint8_t>(node.integer_or("ep_in", 0x81, config::Range::between(0x81, 0x8F)));
            return [options](Runtime& runtime) {
              return RigLink{{}, std::make_unique<UsbLink>(options, runtime.clock())};
            };
          }};
}

}  // namespace timerig::rig::host

#include "rig/host/usb_link.hpp"

#include <libusb.h>

#include <algorithm>
#include <utility>

#include <fmt/format.h>

#include "rig/host/rig_link_registry.hpp"
#include "rig/host/rig_section_keys.hpp"

namespace timerig::rig::host {

namespace {
const char* transfer_status_text(int status) {
  switch (status) {
    case LIBUSB_TRANSFER_NO_DEVICE:
      return "the device went away (unplugged or reset)";
    case LIBUSB_TRANSFER_STALL:
      return "the endpoint stalled";
    case LIBUSB_TRANSFER_OVERFLOW:
      return "the device sent more than a packet";
    case LIBUSB_TRANSFER_TIMED_OUT:
      return "timed out";
    default:
      return "transfer error";
  }
}
}  // namespace

UsbLink::UsbLink(const UsbLinkOptions& options, const HostClock& clock) : options_(options), clock_(clock) {
  if (const int rc = libusb_init(&context_); rc != 0) {
    throw DeviceError(fmt::format("libusb: init failed: {}", libusb_error_name(rc)));
  }
  handle_ = libusb_open_device_with_vid_pid(context_, options_.vid, options_.pid);
  if (handle_ == nullptr) {
    release();
    throw DeviceError(fmt::format("usb: no device {:04x}:{:04x}", options_.vid, options_.pid));
  }
  libusb_set_auto_detach_kernel_driver(handle_, 1);
  if (const int rc = libusb_claim_interface(handle_, options_.interface); rc != 0) {
    release();
    throw DeviceError(fmt::format("usb {:04x}:{:04x}: cannot claim interface {}: {}", options_.vid, options_.pid,
                                  options_.interface, libusb_error_name(rc)));
  }
  in_buffers_.resize(kPendingIn);
  for (std::size_t i = 0; i < kPendingIn; ++i) {
    libusb_transfer* t = libusb_alloc_transfer(0);
    if (t == nullptr) {
      release();
      throw DeviceError(name() + ": cannot allocate a transfer");
    }
    in_transfers_.push_back(t);
    // No timeout: an IN transfer waits for the rig's next packet for as long as it takes.
    libusb_fill_bulk_transfer(t, handle_, options_.ep_in, in_buffers_[i].data(), static_cast<int>(kPacketSize),
                              &UsbLink::on_in_complete, this, 0);
    if (const int rc = libusb_submit_transfer(t); rc != 0) {
      // Those already submitted are cancelled and come back once their events are handled.
      in_flight_ = static_cast<int>(i);
      stopping_ = true;
      handle_events();
      release();
      throw DeviceError(fmt::format("{}: cannot submit an IN transfer: {}", name(), libusb_error_name(rc)));
    }
  }
  in_flight_ = static_cast<int>(kPendingIn);
  events_ = std::thread([this] { handle_events(); });
}

UsbLink::~UsbLink() { close(); }

std::string UsbLink::name() const { return fmt::format("usb:{:04x}:{:04x}", options_.vid, options_.pid); }

void LIBUSB_CALL UsbLink::on_in_complete(libusb_transfer* transfer) {
  static_cast<UsbLink*>(transfer->user_data)->in_completed(transfer);
}

void UsbLink::in_completed(libusb_transfer* transfer) {
  // The arrival stamp comes first: the packet has just been reaped from the kernel.
  const HostTime arrival = clock_.now();
  switch (transfer->status) {
    case LIBUSB_TRANSFER_COMPLETED:
      if (transfer->actual_length > 0) {
        Packet p{arrival, {}, static_cast<std::size_t>(transfer->actual_length)};
        std::copy_n(transfer->buffer, p.size, p.bytes.begin());
        {
          std::lock_guard lock(mutex_);
          packets_.push_back(p);
        }
        arrived_.notify_one();
      }
      break;
    case LIBUSB_TRANSFER_CANCELLED:
      --in_flight_;
      return;
    default:
      // Stalled, gone (unplugged, the rig reset its USB) or failed: the link is lost.
      --in_flight_;
      fail(fmt::format("bulk IN failed: {}", transfer_status_text(transfer->status)));
      return;
  }
  if (stopping_) {
    --in_flight_;
    return;
  }
  if (const int rc = libusb_submit_transfer(transfer); rc != 0) {
    --in_flight_;
    fail(fmt::format("bulk IN resubmit failed: {}", libusb_error_name(rc)));
  }
}

void UsbLink::fail(const std::string& why) {
  {
    std::lock_guard lock(mutex_);
    if (failure_.empty()) {
      failure_ = why;
    }
  }
  arrived_.notify_one();
}

void UsbLink::handle_events() {
  // Until closing, and then until every cancelled transfer has come back. Transfers are cancelled
  // here, on the thread their callbacks run on, so none is resubmitted after its cancellation.
  bool cancelled = false;
  for (;;) {
    if (stopping_ && !cancelled) {
      for (libusb_transfer* t : in_transfers_) {
        libusb_cancel_transfer(t);  // one no longer pending answers NOT_FOUND: nothing to wait for
      }
      cancelled = true;
    }
    if (stopping_ && in_flight_ == 0) {
      return;
    }
    timeval tv{0, 100'000};
    const int rc = libusb_handle_events_timeout_completed(context_, &tv, nullptr);
    if (rc != 0 && rc != LIBUSB_ERROR_INTERRUPTED) {
      fail(fmt::format("libusb event handling failed: {}", libusb_error_name(rc)));
      if (stopping_) {
        return;
      }
    }
  }
}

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
  std::deque<Packet> packets;
  std::string failure;
  {
    std::unique_lock lock(mutex_);
    arrived_.wait_for(lock, max_wait, [this] { return !packets_.empty() || !failure_.empty(); });
    packets.swap(packets_);
    failure = failure_;
  }
  for (const auto& p : packets) {
    deliver(p.arrival, std::span<const std::uint8_t>(p.bytes.data(), p.size));
  }
  if (!failure.empty()) {
    mark_lost(failure);
  }
}

void UsbLink::do_close() {
  if (events_.joinable()) {
    stopping_ = true;
    libusb_interrupt_event_handler(context_);
    events_.join();
  }
  release();
}

void UsbLink::release() {
  // A transfer still in flight (event handling failed while closing) is leaked, never freed under libusb.
  if (in_flight_ == 0) {
    for (libusb_transfer* t : in_transfers_) {
      libusb_free_transfer(t);
    }
  }
  in_transfers_.clear();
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
  return {
      "usb", [](const config::DeviceConfig& section, const config::Bench&) -> RigLinkRegistry::Opener {
        const auto& node = section.node;
        node.expect_keys(rig_section_keys({"driver", "vid", "pid", "interface", "ep_out", "ep_in"}));
        UsbLinkOptions options;
        options.vid = static_cast<std::uint16_t>(node.integer("vid", config::Range::between(0, 0xFFFF)));
        options.pid = static_cast<std::uint16_t>(node.integer("pid", config::Range::between(0, 0xFFFF)));
        options.interface = static_cast<int>(node.integer_or("interface", 0, config::Range::between(0, 255)));
        options.ep_out = static_cast<std::uint8_t>(node.integer_or("ep_out", 0x01, config::Range::between(0x01, 0x0F)));
        options.ep_in = static_cast<std::uint8_t>(node.integer_or("ep_in", 0x81, config::Range::between(0x81, 0x8F)));
        return [options](Runtime& runtime) { return RigLink{{}, std::make_unique<UsbLink>(options, runtime.clock())}; };
      }};
}

}  // namespace timerig::rig::host

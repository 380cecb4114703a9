// The USB bulk link (libusb-1.0) against a umockdev-emulated device: sysfs carries the device's
// descriptors (vendor-specific interface 0, bulk OUT 0x01, bulk IN 0x81) and an in-process usbdevfs
// handler plays the rig: URBs submitted to OUT feed the real firmware core on a fake HAL, its replies
// complete the URBs submitted to IN, and a discarded (cancelled) IN URB is reaped as cancelled, as
// the kernel does. Packets can also arrive from the rig's side at chosen times, on their own thread:
// the emulated arrival is when the packet is ready, and a pending IN URB completes with it then.
//
// The kernel's usbdevfs fd polls writable only once a URB has completed; umockdev's node always
// polls ready, which would leave libusb spinning on REAPURBNDELAY. So a reap that finds nothing is
// held (up to kReapHold) and answered the moment a URB completes: libusb's event thread sleeps
// until there is something to reap, as it does on the kernel. Runs under umockdev-wrapper.

#include <linux/usbdevice_fs.h>
#include <sys/ioctl.h>
#include <umockdev.h>

#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

#include "rig/firmware/core/firmware_core.hpp"
#include "rig/host/usb_link.hpp"
#include "tests/rig/firmware/fake_hal.hpp"
#include "tests/support/settable_host_clock.hpp"
#include "tests/support/umockdev_ioctl_thread.hpp"

using namespace timerig;
using namespace timerig::rig;
using namespace timerig::rig::protocol;

namespace {

/// The rig behind usbdevfs. Runs on its own GLib main context in its own thread.
class UsbRig {
 public:
  UsbRig(UMockdevTestbed* testbed, const char* devnode) : core_(hal_, {2, 0, 1}) {
    hal_.raw = 4242000;
    // Serving starts here, once the rig is fully set up.
    io_.emplace(testbed, devnode, &UsbRig::on_ioctl, this);
  }
  ~UsbRig() {
    io_->stop();  // no ioctl runs any more: the URBs can go
    if (held_reap_ != nullptr) {
      g_object_unref(held_reap_);
    }
    for (auto& u : done_) {
      umockdev_ioctl_data_unref(u.urb);
    }
    for (auto& u : pending_in_) {
      umockdev_ioctl_data_unref(u.urb);
    }
  }
  [[nodiscard]] bool attached() const { return io_->attached(); }
  [[nodiscard]] std::size_t bytes_received() const { return bytes_out_.load(); }
  [[nodiscard]] int discarded() const { return discarded_.load(); }

  /// A packet the rig sends on its own (a captured edge's report): ready now, stamped on `clock`.
  /// Returns its emulated arrival.
  HostTime arrive(std::vector<std::uint8_t> packet, const HostClock& clock) {
    std::lock_guard lock(mutex_);
    const HostTime at = clock.now();
    arrivals_.push_back(std::move(packet));
    complete_pending_in();
    answer_held_reap();
    return at;
  }

 private:
  struct Urb {
    UMockdevIoctlData* urb;     // the client's struct usbdevfs_urb
    UMockdevIoctlData* buffer;  // its data buffer
  };

  static gboolean on_ioctl(UMockdevIoctlBase* /*self*/, UMockdevIoctlClient* client, gpointer self) {
    return static_cast<UsbRig*>(self)->handle(client) ? TRUE : FALSE;
  }

  /// How long a reap that finds nothing waits for a URB to complete before it answers EAGAIN.
  static constexpr guint kReapHoldMs = 1;

  bool handle(UMockdevIoctlClient* client) {
    std::lock_guard lock(mutex_);
    const unsigned long request = umockdev_ioctl_client_get_request(client);
    UMockdevIoctlData* arg = umockdev_ioctl_client_get_arg(client);
    switch (request) {
      case USBDEVFS_GET_CAPABILITIES: {
        UMockdevIoctlData* caps = umockdev_ioctl_data_resolve(arg, 0, sizeof(std::uint32_t), nullptr);
        const std::uint32_t none = USBDEVFS_CAP_BULK_CONTINUATION;
        umockdev_ioctl_data_update(caps, 0, const_cast<guint8*>(reinterpret_cast<const guint8*>(&none)), sizeof none);
        umockdev_ioctl_client_complete(client, 0, 0);
        return true;
      }
      case USBDEVFS_GETDRIVER:
        umockdev_ioctl_client_complete(client, -1, ENODATA);  // no kernel driver bound
        return true;
      case USBDEVFS_DISCONNECT_CLAIM:
      case USBDEVFS_CLAIMINTERFACE:
      case USBDEVFS_RELEASEINTERFACE:
      case USBDEVFS_SETINTERFACE:
      case USBDEVFS_CLEAR_HALT:
      case USBDEVFS_RESETEP:
        umockdev_ioctl_client_complete(client, 0, 0);
        return true;
      case USBDEVFS_SUBMITURB:
        submit(client, arg);
        return true;
      case USBDEVFS_DISCARDURB:
        discard(client);
        return true;
      case USBDEVFS_REAPURBNDELAY:
      case USBDEVFS_REAPURB:
        complete_pending_in();
        if (done_.empty() && held_reap_ == nullptr) {
          hold_reap(client);
        } else {
          reap(client, arg);
        }
        return true;
      default:
        return false;  // answered by umockdev (ENOTTY)
    }
  }

  void submit(UMockdevIoctlClient* client, UMockdevIoctlData* arg) {
    UMockdevIoctlData* urb = umockdev_ioctl_data_resolve(arg, 0, sizeof(usbdevfs_urb), nullptr);
    usbdevfs_urb u{};
    std::memcpy(&u, urb->data, sizeof u);
    UMockdevIoctlData* buffer =
        umockdev_ioctl_data_resolve(urb, offsetof(usbdevfs_urb, buffer), static_cast<gsize>(u.buffer_length), nullptr);
    umockdev_ioctl_data_ref(urb);
    if ((u.endpoint & 0x80U) == 0) {
      // OUT: the host's frame reaches the rig, which answers into its transmit buffer.
      bytes_out_ += static_cast<std::size_t>(u.buffer_length);
      hal_.raw += 1000;
      core_.on_rx(buffer->data, static_cast<std::size_t>(u.buffer_length), hal_.raw);
      set_result(urb, 0, u.buffer_length);
      done_.push_back({urb, buffer});
    } else {
      pending_in_.push_back({urb, buffer});
    }
    complete_pending_in();
    umockdev_ioctl_client_complete(client, 0, 0);
    answer_held_reap();
  }

  void hold_reap(UMockdevIoctlClient* client) {
    held_reap_ = UMOCKDEV_IOCTL_CLIENT(g_object_ref(client));
    const unsigned generation = ++held_generation_;
    GSource* timeout = g_timeout_source_new(kReapHoldMs);
    auto* context = new std::pair<UsbRig*, unsigned>(this, generation);
    g_source_set_callback(
        timeout,
        [](gpointer data) -> gboolean {
          const auto [self, held] = *static_cast<std::pair<UsbRig*, unsigned>*>(data);
          std::lock_guard lock(self->mutex_);
          if (self->held_reap_ != nullptr && self->held_generation_ == held) {
            umockdev_ioctl_client_complete(self->held_reap_, -1, EAGAIN);
            g_object_unref(std::exchange(self->held_reap_, nullptr));
          }
          return G_SOURCE_REMOVE;
        },
        context, [](gpointer data) { delete static_cast<std::pair<UsbRig*, unsigned>*>(data); });
    g_source_attach(timeout, g_main_context_get_thread_default());
    g_source_unref(timeout);
  }

  /// A held reap gets the URB that has just completed.
  void answer_held_reap() {
    if (held_reap_ != nullptr && !done_.empty()) {
      UMockdevIoctlClient* client = std::exchange(held_reap_, nullptr);
      reap(client, umockdev_ioctl_client_get_arg(client));
      g_object_unref(client);
    }
  }

  void discard(UMockdevIoctlClient* client) {
    // A timed-out IN URB is cancelled: reaped with -ENOENT and nothing in it.
    if (pending_in_.empty()) {
      umockdev_ioctl_client_complete(client, -1, EINVAL);
      return;
    }
    Urb u = pending_in_.front();
    pending_in_.pop_front();
    set_result(u.urb, -ENOENT, 0);
    done_.push_back(u);
    ++discarded_;
    umockdev_ioctl_client_complete(client, 0, 0);
  }

  void reap(UMockdevIoctlClient* client, UMockdevIoctlData* arg) {
    if (done_.empty()) {
      umockdev_ioctl_client_complete(client, -1, EAGAIN);
      return;
    }
    Urb u = done_.front();
    done_.pop_front();
    UMockdevIoctlData* out = umockdev_ioctl_data_resolve(arg, 0, sizeof(void*), nullptr);
    umockdev_ioctl_data_set_ptr(out, 0, u.urb);
    umockdev_ioctl_client_complete(client, 0, 0);
    umockdev_ioctl_data_unref(u.urb);
  }

  /// Completes pending IN URBs with the rig's transmitted bytes, one frame per packet, then with
  /// the packets that arrived on their own.
  void complete_pending_in() {
    while (!pending_in_.empty() && !arrivals_.empty()) {
      Urb u = pending_in_.front();
      pending_in_.pop_front();
      const auto& packet = arrivals_.front();
      const auto n = std::min(packet.size(), static_cast<std::size_t>(u.buffer->data_len));
      umockdev_ioctl_data_update(u.buffer, 0, const_cast<guint8*>(packet.data()), n);
      set_result(u.urb, 0, static_cast<int>(n));
      done_.push_back(u);
      arrivals_.pop_front();
    }
    while (!pending_in_.empty() && tx_offset_ < hal_.tx.size()) {
      Urb u = pending_in_.front();
      pending_in_.pop_front();
      std::size_t n = 0;
      const auto capacity = static_cast<std::size_t>(u.buffer->data_len);
      while (tx_offset_ < hal_.tx.size() && n < capacity) {
        const std::uint8_t b = hal_.tx[tx_offset_++];
        u.buffer->data[n++] = b;
        if (b == 0) {
          break;
        }
      }
      umockdev_ioctl_data_update(u.buffer, 0, u.buffer->data, u.buffer->data_len);
      set_result(u.urb, 0, static_cast<int>(n));
      done_.push_back(u);
    }
  }

  static void set_result(UMockdevIoctlData* urb, int status, int actual) {
    usbdevfs_urb u{};
    std::memcpy(&u, urb->data, sizeof u);
    u.status = status;
    u.actual_length = actual;
    // Only the result fields change; the buffer pointer stays as resolved.
    umockdev_ioctl_data_update(urb, offsetof(usbdevfs_urb, status), reinterpret_cast<guint8*>(&u.status),
                               sizeof u.status);
    umockdev_ioctl_data_update(urb, offsetof(usbdevfs_urb, actual_length), reinterpret_cast<guint8*>(&u.actual_length),
                               sizeof u.actual_length);
  }

  testing::FakeHal hal_;
  firmware::FirmwareCore core_;
  std::size_t tx_offset_ = 0;
  std::deque<Urb> pending_in_;
  std::deque<Urb> done_;
  std::atomic<std::size_t> bytes_out_{0};
  std::atomic<int> discarded_{0};
  std::mutex mutex_;  // the rig's side and the ioctl handler's thread both complete URBs
  std::deque<std::vector<std::uint8_t>> arrivals_;
  UMockdevIoctlClient* held_reap_ = nullptr;
  unsigned held_generation_ = 0;
  std::optional<test::IoctlHandlerThread> io_;
};

// Device, configuration, interface and two bulk endpoint descriptors of the rig's USB function.
constexpr const char* kDevice =
    "P: /devices/pci0000:00/0000:00:14.0/usb1/1-1\n"
    "N: bus/usb/001/002\n"
    "E: SUBSYSTEM=usb\n"
    "E: DEVTYPE=usb_device\n"
    "E: DEVNAME=/dev/bus/usb/001/002\n"
    "E: BUSNUM=001\n"
    "E: DEVNUM=002\n"
    "A: busnum=1\n"
    "A: devnum=2\n"
    "A: speed=12\n"
    "A: bConfigurationValue=1\n"
    "A: bNumConfigurations=1\n"
    "A: idVendor=1209\n"
    "A: idProduct=7453\n"
    "A: dev=189:1\n"
    "H: descriptors=120100020000004009125374000100000001"
    "0902200001010080320904000002FF000000070501024000000705810240000000\n";

/// The testbed holding the rig's USB device, and the rig serving it.
class EmulatedRig {
 public:
  EmulatedRig() {
    GError* error = nullptr;
    REQUIRE(umockdev_testbed_add_from_string(testbed_, kDevice, &error));
    rig_.emplace(testbed_, "/dev/bus/usb/001/002");
    REQUIRE(rig_->attached());
  }
  ~EmulatedRig() {
    rig_.reset();
    g_object_unref(testbed_);
  }
  EmulatedRig(const EmulatedRig&) = delete;
  EmulatedRig& operator=(const EmulatedRig&) = delete;
  UsbRig& rig() { return *rig_; }

 private:
  UMockdevTestbed* testbed_ = umockdev_testbed_new();
  std::optional<UsbRig> rig_;
};

const host::UsbLinkOptions kRigOptions{.vid = 0x1209, .pid = 0x7453};

}  // namespace

TEST_CASE("USB bulk link: frames of our protocol travel as URBs to the rig's core and back") {
  EmulatedRig emulated;
  UsbRig& rig = emulated.rig();

  test::SettableHostClock clock{7000000000};
  host::UsbLink link(kRigOptions, clock);
  REQUIRE(link.name() == "usb:1209:7453");
  std::vector<std::pair<HostTime, Frame>> received;
  FrameDecoder decoder;
  link.on_receive([&](HostTime at, std::span<const std::uint8_t> bytes) {
    for (const auto b : bytes) {
      if (decoder.push(b) == FrameDecoder::Result::frame) {
        received.emplace_back(at, decoder.frame());
      }
    }
  });

  const auto hello = testing::request(Hello{0xCAFE}, 0);
  link.write(hello);
  REQUIRE(rig.bytes_received() == hello.size());
  for (int i = 0; i < 20 && received.empty(); ++i) {
    link.poll(milliseconds(5));
  }
  REQUIRE(received.size() == 1);
  Identify id{};
  REQUIRE(received[0].second.get(id));
  REQUIRE(+id.nonce == 0xCAFE);
  REQUIRE(+id.fw_major == 2);
  REQUIRE(received[0].first.ns() == clock.ns.load());

  link.write(testing::request(TimesyncRequest{123456789}, 1));
  for (int i = 0; i < 20 && received.size() < 2; ++i) {
    link.poll(milliseconds(5));
  }
  REQUIRE(received.size() == 2);
  TimesyncResponse ts{};
  REQUIRE(received[1].second.get(ts));
  REQUIRE(+ts.t1_ns == 123456789);
  REQUIRE(+ts.t2_ticks == 4244000);

  // Nothing more to read: the IN transfers stay pending and nothing is delivered; closing the
  // link cancels every one of them.
  link.poll(milliseconds(20));
  REQUIRE(received.size() == 2);
  REQUIRE(rig.discarded() == 0);
  link.close();
  REQUIRE_FALSE(link.is_open());
  REQUIRE(rig.discarded() == static_cast<int>(host::UsbLink::kPendingIn));
}

TEST_CASE("USB bulk link: a packet is stamped when it arrives, not when the runtime next pumps the link") {
  EmulatedRig emulated;
  UsbRig& rig = emulated.rig();

  const MonotonicHostClock clock;
  host::UsbLink link(kRigOptions, clock);
  std::vector<HostTime> stamps;
  link.on_receive([&](HostTime at, std::span<const std::uint8_t> /*bytes*/) { stamps.push_back(at); });

  // The rig sends 20 packets 3.3 ms apart from its own side, while the runtime pumps the link for
  // 1 ms of every 5 ms slice (the other devices' pumps and the procedure take the rest).
  constexpr int kPackets = 20;
  std::vector<HostTime> arrivals(kPackets);
  std::thread rig_side([&] {
    const HostTime start = clock.now() + milliseconds(10);
    for (int k = 0; k < kPackets; ++k) {
      const HostTime due = start + microseconds(3300) * k;
      std::this_thread::sleep_for(std::chrono::nanoseconds(std::max<std::int64_t>(0, (due - clock.now()).count())));
      arrivals[static_cast<std::size_t>(k)] = rig.arrive({static_cast<std::uint8_t>(k + 1), 0}, clock);
    }
  });
  const HostTime give_up = clock.now() + seconds(2);
  while (stamps.size() < kPackets && clock.now() < give_up) {
    link.poll(milliseconds(1));
    std::this_thread::sleep_for(std::chrono::milliseconds(4));
  }
  rig_side.join();
  REQUIRE(stamps.size() == kPackets);
  std::vector<Duration> late;
  for (std::size_t k = 0; k < stamps.size(); ++k) {
    CAPTURE(k);
    late.push_back(stamps[k] - arrivals[k]);
    CHECK(late.back() >= Duration{0});
  }
  std::sort(late.begin(), late.end());
  const auto within_1ms = std::count_if(late.begin(), late.end(), [](Duration d) { return d < milliseconds(1); });
  std::printf("USB bulk link: arrival stamp delay p50 %.0f us, max %.0f us, %d of %d within 1 ms\n",
              to_microseconds(late[late.size() / 2]), to_microseconds(late.back()), static_cast<int>(within_1ms),
              kPackets);
  // Stamped in the completion callback, a packet's stamp is within 1 ms of its arrival (the
  // emulation's own socket round trips take ~0.2 ms). A host loaded by other work deschedules the
  // emulation's threads now and then, so some may be later; stamps taken at the next pump are late
  // by up to the 4 ms gap between pumps for most packets (a median of 2-5 ms).
  CHECK(late[late.size() / 2] < microseconds(500));
  CHECK(within_1ms >= kPackets * 3 / 5);
  link.close();
}

#pragma once
// A GPIO chip emulated at the ioctl boundary with umockdev (the test runs under umockdev-wrapper):
// the testbed holds /dev/gpiochip0 and its sysfs entry, so libgpiod opens it as a real chip; an
// in-process ioctl handler answers the GPIO v1 uAPI (chip info, line info, line-event and
// line-handle requests, set values). A line-event request hands back a pipe into which the test
// writes struct gpioevent_data records, exactly what the kernel's event fd would deliver; a
// line-handle request hands back a second emulated node whose SET_LINE_VALUES calls are recorded.

#include <fcntl.h>
#include <linux/gpio.h>
#include <sys/ioctl.h>
#include <umockdev.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace timerig::test {

class GpioChipEmulation {
 public:
  static constexpr unsigned kLines = 8;

  GpioChipEmulation() {
    if (::pipe(event_pipe_) != 0) {
      throw std::runtime_error("pipe");
    }
    testbed_ = umockdev_testbed_new();
    handler_ = umockdev_ioctl_base_new();
    g_signal_connect(handler_, "handle-ioctl", G_CALLBACK(&GpioChipEmulation::on_ioctl), this);
    GError* error = nullptr;
    add("/dev/gpiochip0",
        "P: /devices/platform/gpio-mock/gpiochip0\nN: gpiochip0\nE: SUBSYSTEM=gpio\n"
        "E: DEVNAME=/dev/gpiochip0\nA: dev=254:0\\n\n");
    add("/dev/gpiochip0-handle",
        "P: /devices/platform/gpio-mock/gpiochip0-handle\nN: gpiochip0-handle\nE: SUBSYSTEM=gpio-handle\n"
        "E: DEVNAME=/dev/gpiochip0-handle\nA: dev=254:1\\n\n");
    handle_fd_ = ::open("/dev/gpiochip0-handle", O_RDWR);
    if (handle_fd_ < 0 || error != nullptr) {
      throw std::runtime_error("umockdev: cannot open the emulated line handle");
    }
  }
  ~GpioChipEmulation() {
    ::close(event_pipe_[1]);
    g_clear_object(&handler_);
    g_clear_object(&testbed_);
  }
  GpioChipEmulation(const GpioChipEmulation&) = delete;
  GpioChipEmulation& operator=(const GpioChipEmulation&) = delete;

  /// The v1 uAPI's per-line event FIFO: while it holds this many unread events, the kernel drops
  /// each new one (and tells nobody).
  static constexpr int kKernelFifoEvents = 16;

  /// Queues one kernel event on the requested line (stamp in ns, as the kernel reports it), or
  /// drops it as the kernel does when the line's FIFO is full.
  void push_event(std::uint64_t stamp_ns, bool rising) {
    int queued_bytes = 0;
    if (::ioctl(event_pipe_[0], FIONREAD, &queued_bytes) != 0) {
      throw std::runtime_error("FIONREAD");
    }
    if (queued_bytes / static_cast<int>(sizeof(gpioevent_data)) >= kKernelFifoEvents) {
      ++dropped_by_kernel;
      return;
    }
    gpioevent_data ev{};
    ev.timestamp = stamp_ns;
    ev.id = rising ? GPIOEVENT_EVENT_RISING_EDGE : GPIOEVENT_EVENT_FALLING_EDGE;
    if (::write(event_pipe_[1], &ev, sizeof ev) != static_cast<ssize_t>(sizeof ev)) {
      throw std::runtime_error("write event");
    }
  }

  std::atomic<unsigned> dropped_by_kernel{0};
  std::atomic<unsigned> event_offset{~0U};
  std::atomic<unsigned> event_flags{0};
  std::atomic<unsigned> handle_offset{~0U};
  std::atomic<unsigned> handle_flags{0};
  std::string consumer() {
    std::lock_guard<std::mutex> lock(mutex_);
    return consumer_;
  }
  std::vector<int> values_set() {
    std::lock_guard<std::mutex> lock(mutex_);
    return values_;
  }

 private:
  void add(const char* node, const char* record) {
    GError* error = nullptr;
    if (!umockdev_testbed_attach_ioctl(testbed_, node, handler_, &error) ||
        !umockdev_testbed_add_from_string(testbed_, record, &error)) {
      const std::string what = error ? error->message : "unknown";
      g_clear_error(&error);
      throw std::runtime_error("umockdev: " + what);
    }
  }

  template <class T>
  static T* resolve(UMockdevIoctlClient* client, UMockdevIoctlData** data) {
    *data = umockdev_ioctl_data_resolve(umockdev_ioctl_client_get_arg(client), 0, sizeof(T), nullptr);
    return reinterpret_cast<T*>((*data)->data);
  }

  static gboolean on_ioctl(UMockdevIoctlBase* /*handler*/, UMockdevIoctlClient* client, gpointer self_ptr) {
    auto* self = static_cast<GpioChipEmulation*>(self_ptr);
    const unsigned long request = umockdev_ioctl_client_get_request(client);
    UMockdevIoctlData* data = nullptr;
    long result = 0;
    int error = 0;
    switch (request) {
      case GPIO_GET_CHIPINFO_IOCTL: {
        auto* info = resolve<gpiochip_info>(client, &data);
        std::memset(info, 0, sizeof *info);
        std::strcpy(info->name, "gpiochip0");
        std::strcpy(info->label, "timerig-mock");
        info->lines = kLines;
        break;
      }
      case GPIO_GET_LINEINFO_IOCTL: {
        auto* info = resolve<gpioline_info>(client, &data);
        const unsigned offset = info->line_offset;
        if (offset >= kLines) {
          result = -1;
          error = EINVAL;
          break;
        }
        std::memset(info, 0, sizeof *info);
        info->line_offset = offset;
        std::snprintf(info->name, sizeof info->name, "LINE%u", offset);
        break;
      }
      case GPIO_GET_LINEEVENT_IOCTL: {
        auto* req = resolve<gpioevent_request>(client, &data);
        self->event_offset = req->lineoffset;
        self->event_flags = req->eventflags;
        {
          std::lock_guard<std::mutex> lock(self->mutex_);
          self->consumer_ = req->consumer_label;
        }
        req->fd = self->event_pipe_[0];
        break;
      }
      case GPIO_GET_LINEHANDLE_IOCTL: {
        auto* req = resolve<gpiohandle_request>(client, &data);
        self->handle_offset = req->lineoffsets[0];
        self->handle_flags = req->flags;
        req->fd = self->handle_fd_;
        break;
      }
      case GPIOHANDLE_SET_LINE_VALUES_IOCTL: {
        auto* values = resolve<gpiohandle_data>(client, &data);
        std::lock_guard<std::mutex> lock(self->mutex_);
        self->values_.push_back(values->values[0]);
        break;
      }
      default:
        return FALSE;
    }
    if (data != nullptr) {
      umockdev_ioctl_data_unref(data);
    }
    umockdev_ioctl_client_complete(client, result, error);
    return TRUE;
  }

  UMockdevTestbed* testbed_ = nullptr;
  UMockdevIoctlBase* handler_ = nullptr;
  int event_pipe_[2] = {-1, -1};
  int handle_fd_ = -1;
  std::mutex mutex_;
  std::string consumer_;
  std::vector<int> values_;
};

}  // namespace timerig::test

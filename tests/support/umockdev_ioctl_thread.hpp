#pragma once
// Serves umockdev ioctl requests for one emulated device node from a GLib main context running in
// its own thread: umockdev hands a preloaded client's ioctls to the context that attached the
// handler, and the code under test blocks in ioctl() on the test's thread meanwhile.

#include <umockdev.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace timerig::test {

class IoctlHandlerThread {
 public:
  using Handler = gboolean (*)(UMockdevIoctlBase* self, UMockdevIoctlClient* client, gpointer user_data);

  /// Attaches `on_ioctl` (called with `user_data`) to `devnode` and returns once it is attached.
  IoctlHandlerThread(UMockdevTestbed* testbed, const char* devnode, Handler on_ioctl, gpointer user_data) {
    thread_ = std::thread([this, testbed, devnode, on_ioctl, user_data] {
      context_ = g_main_context_new();
      g_main_context_push_thread_default(context_);
      handler_ = umockdev_ioctl_base_new();
      g_signal_connect(handler_, "handle-ioctl", G_CALLBACK(on_ioctl), user_data);
      GError* error = nullptr;
      attached_ = umockdev_testbed_attach_ioctl(testbed, devnode, handler_, &error) != 0;
      if (error != nullptr) {
        error_ = error->message;
        g_error_free(error);
      }
      {
        std::lock_guard lock(mutex_);
        ready_ = true;
      }
      ready_cv_.notify_all();
      while (!stop_) {
        g_main_context_iteration(context_, TRUE);
      }
      g_main_context_pop_thread_default(context_);
    });
    std::unique_lock lock(mutex_);
    ready_cv_.wait(lock, [this] { return ready_; });
  }
  IoctlHandlerThread(const IoctlHandlerThread&) = delete;
  IoctlHandlerThread& operator=(const IoctlHandlerThread&) = delete;
  ~IoctlHandlerThread() { stop(); }

  /// Stops serving and joins the thread (idempotent): call it before freeing what the handler uses.
  void stop() {
    if (!thread_.joinable()) {
      return;
    }
    stop_ = true;
    g_main_context_wakeup(context_);
    thread_.join();
    g_object_unref(handler_);
    g_main_context_unref(context_);
  }

  [[nodiscard]] bool attached() const { return attached_; }
  [[nodiscard]] const std::string& error() const { return error_; }

 private:
  std::thread thread_;
  GMainContext* context_ = nullptr;
  UMockdevIoctlBase* handler_ = nullptr;
  std::atomic<bool> stop_{false};
  bool attached_ = false;
  std::string error_;
  std::mutex mutex_;
  std::condition_variable ready_cv_;
  bool ready_ = false;
};

}  // namespace timerig::test

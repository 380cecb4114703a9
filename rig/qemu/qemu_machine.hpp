#pragma once
// Runs the rig firmware in qemu-system-arm's netduinoplus2 (an STM32F405) as a child process:
//
//   qemu-system-arm -M netduinoplus2 -nodefaults -display none -accel tcg -kernel FIRMWARE
//     -chardev socket,id=s0,path=DIR/serial.sock,server=on,wait=on -serial chardev:s0
//     -qtest unix:DIR/qtest.sock,server=on,wait=off -qtest-log /dev/null
//
// The serial chardev is the rig's link (USART1); QEMU waits for it to be connected before the
// firmware starts, so no boot message is lost. The qtest socket drives the SYSCFG's GPIO inputs,
// which is how input edges reach the firmware (there is no GPIO model). `-accel tcg` is explicit
// because -qtest alone selects the qtest accelerator, under which the CPU never runs. Never
// `-icount`: it skews the emulated timer against host time by thousands of ppm.
//
// The machine is stopped (SIGTERM, then SIGKILL after a grace period) when the object goes away,
// on every path out, including exceptions; the child also gets SIGTERM if this process dies.

#include <sys/types.h>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/time/clock.hpp"
#include "rig/qemu/stream_socket_link.hpp"

namespace timerig::rig::host {

struct QemuOptions {
  std::string firmware;                  ///< the ELF to boot
  std::string qemu = "qemu-system-arm";  ///< the binary, looked up in PATH unless it has a slash
  bool semihosting = false;              ///< for self-test images that report through semihosting
  bool qtest = true;                     ///< open the qtest socket for edge injection
  Duration connect_timeout = seconds(5);
};

class QemuMachine {
 public:
  /// Starts QEMU and connects the serial link and the qtest socket. Throws DeviceError when QEMU
  /// cannot be found or started (with the tail of its output) and BadInput when the firmware file
  /// does not exist.
  QemuMachine(QemuOptions options, const HostClock& clock);
  ~QemuMachine();
  QemuMachine(const QemuMachine&) = delete;
  QemuMachine& operator=(const QemuMachine&) = delete;

  /// The serial link to the firmware; handed out once.
  std::unique_ptr<StreamSocketLink> take_serial_link();

  /// Drives the SYSCFG GPIO input `gpio` (port * 16 + pin: 0 = PA0 -> EXTI0) to `level`.
  void set_gpio_input(unsigned gpio, bool level);

  /// One step of an input sequence: GPIO input `gpio` goes to `level`.
  struct GpioLevel {
    unsigned gpio;
    bool level;
  };
  /// Applies `steps` as fast as QEMU takes them: every command is written before any reply is read
  /// (an edge flood).
  void set_gpio_inputs(const std::vector<GpioLevel>& steps);

  /// Called while a qtest command waits for its reply. QEMU blocks, global lock held, once its serial
  /// socket's buffer is full (a few hundred single-byte writes), and then answers no qtest command
  /// either: whoever owns the serial link must keep reading it meanwhile (pump its Link).
  void while_waiting(std::function<void()> pump) { pump_ = std::move(pump); }

  /// The QEMU process id (-1 once stopped).
  [[nodiscard]] pid_t pid() const { return pid_; }
  /// True while the QEMU process runs.
  bool running();
  /// Stops QEMU: SIGTERM, up to `grace` to exit, then SIGKILL. Idempotent.
  void stop(Duration grace = seconds(2));
  /// The exit status once stopped (or -1).
  [[nodiscard]] int exit_status() const { return exit_status_; }
  /// What QEMU printed (errors at start-up end up here).
  [[nodiscard]] std::string output() const;
  [[nodiscard]] const std::string& firmware() const { return options_.firmware; }

  /// The full path of `name` in PATH, or "" when absent.
  static std::string find_in_path(const std::string& name);

 private:
  std::string qtest_command(const std::string& line);
  void qtest_send(const std::string& line);
  std::string qtest_reply(const std::string& what);
  static std::string gpio_command(unsigned gpio, bool level);
  void reap(bool block);

  QemuOptions options_;
  const HostClock& clock_;
  std::string dir_;
  pid_t pid_ = -1;
  int exit_status_ = -1;
  int qtest_fd_ = -1;
  std::string qtest_buffer_;
  std::unique_ptr<StreamSocketLink> serial_;
  std::function<void()> pump_;
};

}  // namespace timerig::rig::host

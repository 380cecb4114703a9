#include "rig/qemu/qemu_machine.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/errors.hpp"

namespace timerig::rig::host {
namespace {

std::string make_temp_dir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "timerig-qemu-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    throw DeviceError(std::string("qemu: cannot create a temporary directory: ") + std::strerror(errno));
  }
  return pattern;
}

}  // namespace

std::string QemuMachine::find_in_path(const std::string& name) {
  if (name.find('/') != std::string::npos) {
    return ::access(name.c_str(), X_OK) == 0 ? name : "";
  }
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + name;
    if (::access(candidate.c_str(), X_OK) == 0) {
      return candidate;
    }
  }
  return "";
}

QemuMachine::QemuMachine(QemuOptions options, const HostClock& clock) : options_(std::move(options)), clock_(clock) {
  if (!std::filesystem::is_regular_file(options_.firmware)) {
    throw BadInput("qemu: firmware image not found: " + options_.firmware);
  }
  const std::string qemu = find_in_path(options_.qemu);
  if (qemu.empty()) {
    throw DeviceError("qemu: " + options_.qemu + " not found (Debian package qemu-system-arm)");
  }
  dir_ = make_temp_dir();
  const std::string serial_sock = dir_ + "/serial.sock";
  const std::string qtest_sock = dir_ + "/qtest.sock";
  const std::string log = dir_ + "/qemu.log";

  std::vector<std::string> args = {qemu,
                                   "-M",
                                   "netduinoplus2",
                                   "-nodefaults",
                                   "-display",
                                   "none",
                                   "-accel",
                                   "tcg",
                                   "-kernel",
                                   options_.firmware,
                                   "-chardev",
                                   "socket,id=s0,path=" + serial_sock + ",server=on,wait=on",
                                   "-serial",
                                   "chardev:s0"};
  if (options_.qtest) {
    args.insert(args.end(), {"-qtest", "unix:" + qtest_sock + ",server=on,wait=off", "-qtest-log", "/dev/null"});
  }
  if (options_.semihosting) {
    args.insert(args.end(), {"-semihosting-config", "enable=on,target=native"});
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  const pid_t parent = ::getpid();
  pid_ = ::fork();
  if (pid_ < 0) {
    throw DeviceError(std::string("qemu: fork failed: ") + std::strerror(errno));
  }
  if (pid_ == 0) {
    // Child: only async-signal-safe calls until exec. QEMU goes when we go.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    const int null_in = ::open("/dev/null", O_RDONLY);
    if (null_in >= 0) ::dup2(null_in, 0);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }

  try {
    // QEMU creates the serial socket first and blocks on it; the qtest socket comes after.
    const int serial_fd = connect_unix_socket(serial_sock, options_.connect_timeout);
    if (serial_fd < 0) {
      throw DeviceError("qemu: the serial socket never opened; QEMU said: " + output());
    }
    serial_ = std::make_unique<StreamSocketLink>(serial_fd, "qemu:" + options_.firmware, clock_);
    if (options_.qtest) {
      qtest_fd_ = connect_unix_socket(qtest_sock, options_.connect_timeout);
      if (qtest_fd_ < 0) {
        throw DeviceError("qemu: the qtest socket never opened; QEMU said: " + output());
      }
    }
  } catch (...) {
    stop();
    throw;
  }
}

QemuMachine::~QemuMachine() { stop(); }

std::unique_ptr<StreamSocketLink> QemuMachine::take_serial_link() {
  if (!serial_) {
    throw DeviceError("qemu: the serial link was already handed out");
  }
  return std::move(serial_);
}

void QemuMachine::qtest_send(const std::string& text) {
  if (qtest_fd_ < 0) {
    throw DeviceError("qemu: no qtest socket (started without qtest, or stopped)");
  }
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::send(qtest_fd_, text.data() + done, text.size() - done, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      throw DeviceError(std::string("qemu: qtest write failed: ") + std::strerror(errno), true);
    }
    done += static_cast<std::size_t>(n);
  }
}

std::string QemuMachine::qtest_reply(const std::string& what) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (true) {
    const auto nl = qtest_buffer_.find('\n');
    if (nl != std::string::npos) {
      std::string reply = qtest_buffer_.substr(0, nl);
      qtest_buffer_.erase(0, nl + 1);
      // Asynchronous "IRQ raise/lower" notices only come with irq_intercept, which is never asked for.
      return reply;
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      throw DeviceError("qemu: no qtest reply to '" + what + "'", true);
    }
    if (pump_) pump_();
    pollfd p{qtest_fd_, POLLIN, 0};
    if (::poll(&p, 1, pump_ ? 1 : 100) > 0) {
      char buffer[4096];
      const ssize_t n = ::recv(qtest_fd_, buffer, sizeof buffer, 0);
      if (n <= 0) {
        throw DeviceError("qemu: the qtest socket closed", true);
      }
      qtest_buffer_.append(buffer, static_cast<std::size_t>(n));
    }
  }
}

std::string QemuMachine::qtest_command(const std::string& line) {
  qtest_send(line + "\n");
  return qtest_reply(line);
}

std::string QemuMachine::gpio_command(unsigned gpio, bool level) {
  return "set_irq_in /machine/unattached/device[0]/syscfg unnamed-gpio-in " + std::to_string(gpio) +
         (level ? " 1" : " 0");
}

void QemuMachine::set_gpio_input(unsigned gpio, bool level) {
  const std::string command = gpio_command(gpio, level);
  const std::string reply = qtest_command(command);
  if (reply.rfind("OK", 0) != 0) {
    throw DeviceError("qemu: qtest refused '" + command + "': " + reply);
  }
}

void QemuMachine::set_gpio_inputs(const std::vector<GpioLevel>& steps) {
  std::string batch;
  for (const auto& step : steps) batch += gpio_command(step.gpio, step.level) + "\n";
  qtest_send(batch);
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const std::string reply = qtest_reply("set_irq_in sequence");
    if (reply.rfind("OK", 0) != 0) {
      throw DeviceError("qemu: qtest refused an edge of the sequence: " + reply);
    }
  }
}

void QemuMachine::reap(bool block) {
  if (pid_ <= 0) return;
  int status = 0;
  const pid_t r = ::waitpid(pid_, &status, block ? 0 : WNOHANG);
  if (r == pid_) {
    exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    pid_ = -1;
  }
}

bool QemuMachine::running() {
  reap(false);
  return pid_ > 0;
}

void QemuMachine::stop(Duration grace) {
  serial_.reset();
  if (qtest_fd_ >= 0) {
    ::close(qtest_fd_);
    qtest_fd_ = -1;
  }
  if (running()) {
    ::kill(pid_, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + grace;
    while (running() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (running()) {
      ::kill(pid_, SIGKILL);
      reap(true);
    }
  }
  if (!dir_.empty()) {
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
    dir_.clear();
  }
}

std::string QemuMachine::output() const {
  if (dir_.empty()) return "";
  std::ifstream in(dir_ + "/qemu.log");
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  if (s.size() > 2000) s = s.substr(s.size() - 2000);
  return s.empty() ? "(nothing)" : s;
}

}  // namespace timerig::rig::host

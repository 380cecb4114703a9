// `timerig commission` without --yes on a terminal: it asks before anything spins. The binary runs
// on a pseudo-terminal (forkpty), so isatty() is true for it exactly as in an operator's shell; a
// "n" (or anything but y/yes) ends it with exit 2 and nothing commanded, a "y" commissions.

#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <string>

#include <fmt/format.h>

#include "tests/support/paths.hpp"

using namespace timerig;

namespace {

struct Session {
  int status = -1;
  std::string transcript;
};

/// Runs `args` on a new pty; once `prompt` appears in its output, types `answer`; returns the exit
/// status and everything it printed. Gives up (status -1) after 60 s.
Session run_on_pty(const std::string& args, const std::string& prompt, const std::string& answer) {
  int master = -1;
  const pid_t pid = ::forkpty(&master, nullptr, nullptr, nullptr);
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const std::string cmd = test::binary_path("timerig") + " " + args;
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  Session s;
  bool answered = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  char buf[4096];
  while (std::chrono::steady_clock::now() < deadline) {
    const ssize_t n = ::read(master, buf, sizeof buf);
    if (n > 0) {
      s.transcript.append(buf, static_cast<std::size_t>(n));
      if (!answered && s.transcript.find(prompt) != std::string::npos) {
        REQUIRE(::write(master, answer.data(), answer.size()) == static_cast<ssize_t>(answer.size()));
        answered = true;
      }
      continue;
    }
    if (n < 0 && errno == EINTR) {
      continue;
    }
    break;  // EIO: the child closed the terminal (exited)
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(master);
  s.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return s;
}

}  // namespace

TEST_CASE("commission asks on a terminal: 'n' commands nothing, 'y' commissions") {
  const auto dir = std::filesystem::temp_directory_path() / ("timerig-prompt-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const std::string args = fmt::format("--quiet commission --bench {} --airframe {} --out {}",
                                       test::source_path("fixtures/benches/mock-can.yaml"),
                                       test::source_path("fixtures/airframes/quad-mock.yaml"), dir.string());
  const std::string prompt = "[y/N]";

  const Session no = run_on_pty(args, prompt, "n\n");
  INFO(no.transcript);
  CHECK_THAT(no.transcript, Catch::Contains("4 motor(s) of 'quad-mock-0001' will spin up to throttle"));
  CHECK(no.status == 2);
  CHECK_THAT(no.transcript, Catch::Contains("not confirmed, nothing was commanded"));
  CHECK_FALSE(std::filesystem::exists(dir));  // no record: nothing ran

  const Session yes = run_on_pty(args, prompt, "y\n");
  INFO(yes.transcript);
  CHECK(yes.status == 0);
  CHECK(std::filesystem::exists(dir));
  std::filesystem::remove_all(dir);
}

#include "procedures/conditions/load_generators.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <vector>

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include "core/errors.hpp"

namespace timerig::procedures::conditions {

std::string LoadSpec::describe() const {
  std::vector<std::string> parts;
  if (cpu_threads > 0) parts.push_back(fmt::format("{} cpu threads", cpu_threads));
  if (memory_mb > 0) parts.push_back(fmt::format("{} MB memory", memory_mb));
  if (io_mb_s > 0) parts.push_back(fmt::format("{} MB/s io", io_mb_s));
  if (mock) parts.push_back(fmt::format("mock traffic {} Hz of {}", mock->traffic_hz, mock->service->describe()));
  return parts.empty() ? "no load" : fmt::format("{}", fmt::join(parts, ", "));
}

nlohmann::json LoadSpec::to_json() const {
  nlohmann::json j = {{"cpu_threads", cpu_threads}, {"memory_mb", memory_mb}, {"io_mb_s", io_mb_s}};
  if (io_mb_s > 0) {
    j["io_dir"] = io_dir;
  }
  if (mock) {
    j["mock"] = {{"traffic_hz", mock->traffic_hz}, {"service", mock->service->describe()}};
  }
  return j;
}

nlohmann::json LoadGenerators::achieved_json() const {
  const double s = std::max(1e-9, std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count());
  return {{"duration_s", s},
          {"threads", threads_.size()},
          {"cpu_iterations_per_s", static_cast<double>(cpu_iterations_.load()) / s},
          {"memory_mb_rewritten_per_s", static_cast<double>(memory_touched_.load()) / (1024.0 * 1024.0) / s},
          {"io_mb_written_per_s", static_cast<double>(io_written_.load()) / (1024.0 * 1024.0) / s}};
}

LoadSpec parse_load(const config::Bench& bench) {
  LoadSpec spec;
  const auto node = bench.root().optional_child("load");
  if (!node) {
    return spec;
  }
  node->expect_map("a load map {cpu_threads, memory_mb, io_mb_s, io_dir, mock}");
  node->expect_keys({"cpu_threads", "memory_mb", "io_mb_s", "io_dir", "mock"});
  spec.cpu_threads = static_cast<int>(node->integer_or("cpu_threads", 0, {0, 256}));
  spec.memory_mb = node->number_or("memory_mb", 0, {0, 1 << 20});
  spec.io_mb_s = node->number_or("io_mb_s", 0, {0, 10000});
  spec.io_dir = node->string_or("io_dir", "/tmp");
  if (const auto mock = node->optional_child("mock")) {
    mock->expect_map("a mock traffic map {traffic_hz, service}");
    mock->expect_keys({"traffic_hz", "service"});
    spec.mock = MockTraffic{mock->number("traffic_hz", config::Range::positive()),
                            stats::parse_distribution(mock->child("service"))};
  }
  return spec;
}

LoadGenerators::LoadGenerators(const LoadSpec& spec) {
  for (int i = 0; i < spec.cpu_threads; ++i) {
    threads_.emplace_back([this] {
      volatile double sink = 1.0;
      while (!stop_.load(std::memory_order_relaxed)) {
        for (int k = 0; k < 10000; ++k) {
          sink = sink * 1.0000001 + 1e-9;
        }
        cpu_iterations_.fetch_add(10000, std::memory_order_relaxed);
      }
    });
  }
  if (spec.memory_mb > 0) {
    const auto bytes = static_cast<std::size_t>(spec.memory_mb * 1024 * 1024);
    threads_.emplace_back([this, bytes] {
      std::vector<unsigned char> buffer(bytes);
      unsigned char value = 0;
      while (!stop_.load(std::memory_order_relaxed)) {
        // One write per page keeps every page resident and the memory bus busy.
        for (std::size_t i = 0; i < buffer.size() && !stop_.load(std::memory_order_relaxed); i += 4096) {
          buffer[i] = value;
        }
        ++value;
        memory_touched_.fetch_add(bytes, std::memory_order_relaxed);
      }
    });
  }
  if (spec.io_mb_s > 0) {
    io_file_ = (std::filesystem::path(spec.io_dir) / fmt::format("timerig-load-{}.bin", ::getpid())).string();
    const int fd = ::open(io_file_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (fd < 0) {
      throw DeviceError(fmt::format("load.io_dir: cannot create {}", io_file_));
    }
    const double rate = spec.io_mb_s * 1024 * 1024;
    threads_.emplace_back([this, fd, rate] {
      std::vector<char> chunk(256 * 1024, 'x');
      const auto period = std::chrono::duration<double>(static_cast<double>(chunk.size()) / rate);
      auto next = std::chrono::steady_clock::now();
      std::size_t written_in_file = 0;
      while (!stop_.load(std::memory_order_relaxed)) {
        if (::write(fd, chunk.data(), chunk.size()) > 0) {
          io_written_.fetch_add(chunk.size(), std::memory_order_relaxed);
          written_in_file += chunk.size();
        }
        ::fsync(fd);
        if (written_in_file > 64U * 1024 * 1024) {  // bounded disk use: start over
          (void)::lseek(fd, 0, SEEK_SET);
          written_in_file = 0;
        }
        next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
        std::this_thread::sleep_until(next);
      }
      ::close(fd);
    });
  }
}

LoadGenerators::~LoadGenerators() {
  stop_ = true;
  for (auto& t : threads_) {
    t.join();
  }
  if (!io_file_.empty()) {
    std::error_code ec;
    std::filesystem::remove(io_file_, ec);
  }
}

}  // namespace timerig::procedures::conditions

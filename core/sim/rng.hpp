#pragma once
// Seeded randomness for the simulated world. Each mock takes its own stream, derived from the run's
// seed and a stable name, so adding a device to a bench does not change what the others draw.

#include <cstdint>
#include <random>
#include <string_view>

namespace timerig::sim {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// An independent stream for the named component (FNV-1a of the name mixed into the seed).
  [[nodiscard]] static Rng stream(std::uint64_t seed, std::string_view name) {
    std::uint64_t h = 1469598103934665603ULL;
    for (const char c : name) {
      h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
    }
    return Rng(splitmix(seed ^ h));
  }

  double uniform(double lo = 0.0, double hi = 1.0) { return std::uniform_real_distribution<double>(lo, hi)(engine_); }
  double normal(double mean = 0.0, double sd = 1.0) {
    return sd > 0 ? std::normal_distribution<double>(mean, sd)(engine_) : mean;
  }
  bool bernoulli(double p) { return p > 0 && uniform() < p; }
  std::uint64_t next_u64() { return engine_(); }
  std::mt19937_64& engine() { return engine_; }

 private:
  static std::uint64_t splitmix(std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30U)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27U)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31U);
  }
  std::mt19937_64 engine_;
};

}  // namespace timerig::sim

#pragma once
// Aravis' fake GigE Vision camera, served on loopback from the test process for the lifetime of
// this object (one per network namespace: tests using it hold the aravis_gv_fake RESOURCE_LOCK).

#include <arv.h>

#include <catch2/catch.hpp>

#include <cstdint>
#include <string>

namespace timerig::test {

class AravisGvFake {
 public:
  explicit AravisGvFake(const std::string& serial) : fake_(arv_gv_fake_camera_new("127.0.0.1", serial.c_str())) {
    REQUIRE(fake_ != nullptr);
    REQUIRE(arv_gv_fake_camera_is_running(fake_));
  }
  /// The fake described by the GenICam file `genicam` instead of its own.
  AravisGvFake(const std::string& serial, const std::string& genicam)
      : fake_(arv_gv_fake_camera_new_full("127.0.0.1", serial.c_str(), genicam.c_str())) {
    REQUIRE(fake_ != nullptr);
    REQUIRE(arv_gv_fake_camera_is_running(fake_));
  }
  ~AravisGvFake() { g_object_unref(fake_); }
  AravisGvFake(const AravisGvFake&) = delete;
  AravisGvFake& operator=(const AravisGvFake&) = delete;

  /// The grid (1/hz) on which the fake looks for a pending trigger; 25 Hz unless set.
  void set_trigger_frequency(double hz) {
    arv_fake_camera_set_trigger_frequency(arv_gv_fake_camera_get_fake_camera(fake_), hz);
  }
  /// The fake's register at `address` (bootstrap or GenICam), as a client reads it.
  [[nodiscard]] std::uint32_t read_register(std::uint32_t address) {
    guint32 value = 0;
    REQUIRE(arv_fake_camera_read_register(arv_gv_fake_camera_get_fake_camera(fake_), address, &value));
    return value;
  }
  void write_register(std::uint32_t address, std::uint32_t value) {
    REQUIRE(arv_fake_camera_write_register(arv_gv_fake_camera_get_fake_camera(fake_), address, value));
  }
  /// Where the cameras opened on it connect.
  [[nodiscard]] static std::string address() { return "127.0.0.1"; }

 private:
  ArvGvFakeCamera* fake_;
};

}  // namespace timerig::test

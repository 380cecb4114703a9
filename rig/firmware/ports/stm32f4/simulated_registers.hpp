#pragma once
// The host build of the board code (TIMERIG_SIMULATED_REGISTERS) reaches its registers through
// this instead of memory: every read and write goes to the RegisterFile a test installs, which
// models the peripherals, can let time pass or take an interrupt between any two accesses, and
// sees the interrupt masks and waits. Never part of the MCU build.

#include <stdint.h>

namespace timerig::stm32f4::simulated {

class RegisterFile {
 public:
  virtual uint32_t read(uintptr_t address) = 0;
  virtual void write(uintptr_t address, uint32_t value) = 0;
  virtual void write8(uintptr_t address, uint8_t value) = 0;
  /// Masks interrupts of `priority` and below (BASEPRI_MAX); returns the previous mask.
  virtual uint32_t raise_mask(uint8_t priority) = 0;
  /// Restores a mask; an interrupt it was holding off is taken now.
  virtual void restore_mask(uint32_t previous) = 0;
  /// WFI: lets time pass until an interrupt has been taken.
  virtual void wait_for_interrupt() = 0;

 protected:
  RegisterFile() = default;
  ~RegisterFile() = default;
  RegisterFile(const RegisterFile&) = default;
  RegisterFile& operator=(const RegisterFile&) = default;
};

/// Makes `file` the register file of every access from now on (nullptr: none).
void install(RegisterFile* file);
/// The installed register file (a board-code access without one is a test bug and aborts).
RegisterFile& installed();

/// One register, used like the `volatile uint32_t&` of the MCU build: reading converts, assigning
/// writes, and `|=` / `&=` are a read and then a write (two accesses, as on the MCU).
class Register {
 public:
  explicit Register(uintptr_t address) : address_(address) {}
  Register(const Register&) = default;
  ~Register() = default;
  // NOLINTNEXTLINE(google-explicit-constructor): it stands for a volatile reference
  operator uint32_t() const { return installed().read(address_); }
  const Register& operator=(uint32_t value) const {
    installed().write(address_, value);
    return *this;
  }
  // Assigning one register to another copies its value, never the address.
  const Register& operator=(const Register& other) const { return *this = static_cast<uint32_t>(other); }
  const Register& operator|=(uint32_t bits) const { return *this = static_cast<uint32_t>(*this) | bits; }
  const Register& operator&=(uint32_t bits) const { return *this = static_cast<uint32_t>(*this) & bits; }

 private:
  uintptr_t address_;
};

}  // namespace timerig::stm32f4::simulated

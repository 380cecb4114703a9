#pragma once
// A simulated STM32F405/F411 register file for the board code's host build: TIM2 (free-running
// counter, output compare with OCxREF and the pin it drives, input capture with overcapture), GPIOA
// (modes, pulls, the pad level each pin shows), USART1 (TX data and shift register, RX with overrun),
// RCC (HSE/HSI/PLL start-up and the clock switch), PWR (voltage scale), FLASH (wait states), SysTick
// (counting at the CPU clock), and the NVIC (priorities, BASEPRI, preemption, entry latency).
//
// Time is the TIM2 count (1 us at the board's prescaler); CPU time for RCC and SysTick is counted
// per register access. A test can let time pass or take an interrupt before any access the main
// context makes (`before_main_access`), which is how every interleaving of the main loop's register
// updates with the TIM2 interrupt is reached. What the reference manuals forbid (a capture/compare
// selection written while the channel is on, a PLL reconfigured while running, the CPU clocked above
// what the flash wait states, bus limits or voltage scale allow, a peripheral touched with its clock
// off, a USART data register overwritten) is recorded as a violation.

#include <cstdint>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "simulated_registers.hpp"

namespace timerig::test::board {

enum class Part { f405, f411 };
enum class PinLevel : std::uint8_t { low, high, floating };

struct PinChange {
  std::uint64_t at;  ///< sim time (TIM2 ticks since the start)
  PinLevel level;
};

/// Thrown when the board code polls a register past the access budget: on hardware it would hang.
struct BoardCodeHangs : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class SimulatedStm32 final : public stm32f4::simulated::RegisterFile {
 public:
  /// Installs itself as the register file of the board code; the destructor uninstalls it.
  explicit SimulatedStm32(Part part = Part::f405);
  ~SimulatedStm32();
  SimulatedStm32(const SimulatedStm32&) = delete;
  SimulatedStm32& operator=(const SimulatedStm32&) = delete;

  // --- RegisterFile ---------------------------------------------------------------------------
  std::uint32_t read(std::uintptr_t address) override;
  void write(std::uintptr_t address, std::uint32_t value) override;
  void write8(std::uintptr_t address, std::uint8_t value) override;
  std::uint32_t raise_mask(std::uint8_t priority) override;
  void restore_mask(std::uint32_t previous) override;
  void wait_for_interrupt() override;

  // --- driving it -------------------------------------------------------------------------------
  /// Called before each register access of the main context (not of an interrupt handler), with
  /// its index since reset_access_count(). It may advance() time, which takes interrupts.
  std::function<void(std::size_t index)> before_main_access;
  [[nodiscard]] std::size_t main_accesses() const { return main_accesses_; }
  void reset_access_count() { main_accesses_ = 0; }
  /// Counter ticks each register access takes (0: accesses take no time).
  std::uint32_t ticks_per_access = 0;
  /// Ticks from an interrupt's request until its handler starts.
  std::uint32_t interrupt_latency_ticks = 0;
  /// Register accesses after which polling counts as a hang (BoardCodeHangs).
  std::uint64_t access_budget = 50'000'000;

  /// Lets `ticks` of time pass, producing compare matches, captures, USART bytes and interrupts.
  void advance(std::uint64_t ticks);
  /// Lets time pass until the counter reads `counter` (the next time it does).
  void advance_to_counter(std::uint32_t counter);
  [[nodiscard]] std::uint64_t now() const { return now_; }
  [[nodiscard]] std::uint32_t counter() const;

  /// Drives input pin `pin` of GPIOA (an external signal) to `high`, `after` ticks from now.
  void drive_input(unsigned pin, bool high, std::uint64_t after = 0);
  /// The level at the pad of a GPIOA pin, and its history of changes.
  [[nodiscard]] PinLevel pin_level(unsigned pin) const;
  [[nodiscard]] const std::vector<PinChange>& pin_history(unsigned pin) const { return pins_[pin].history; }

  // --- clocks -----------------------------------------------------------------------------------
  bool crystal_present = true;
  double hse_startup_ns = 2e6;  ///< crystal start-up time
  bool pll_locks = true;
  double pll_lock_ns = 200e3;
  double cpu_cycles_per_access = 4;  ///< CPU time an access takes, in cycles of the current HCLK
  [[nodiscard]] double hclk_hz() const;
  [[nodiscard]] double apb1_hz() const;
  [[nodiscard]] double apb2_hz() const;
  [[nodiscard]] double cpu_time_ns() const { return cpu_ns_; }

  // --- USART1 -----------------------------------------------------------------------------------
  /// Bytes the USART has finished sending, in order.
  [[nodiscard]] const std::vector<std::uint8_t>& transmitted() const { return transmitted_; }
  std::uint32_t usart_byte_ticks = 22;  ///< 10 bits at 460800 baud
  /// A byte arriving on RX `after` ticks from now.
  void receive_byte(std::uint8_t value, std::uint64_t after = 0);

  // --- inspection -------------------------------------------------------------------------------
  /// A register's value as the hardware holds it, without the side effects of a read.
  [[nodiscard]] std::uint32_t peek(std::uintptr_t address) const;
  [[nodiscard]] const std::vector<std::string>& violations() const { return violations_; }
  /// Interrupt handlers run so far, per IRQ number.
  [[nodiscard]] std::uint64_t interrupts_taken(unsigned irq) const;

 private:
  struct Pin {
    bool driven = false;  // an external signal drives the pad
    bool external_high = false;
    PinLevel level = PinLevel::floating;
    std::vector<PinChange> history;
  };
  struct InputEdge {
    std::uint64_t at;
    unsigned pin;
    bool high;
  };
  struct RxByte {
    std::uint64_t at;
    std::uint8_t value;
  };

  void access(std::uintptr_t address);
  void violation(const std::string& what);
  void spend_cpu_time();
  // Time
  void run_until(std::uint64_t t);
  [[nodiscard]] std::uint64_t next_event_after_now() const;
  void process_events_at_now();
  // TIM2
  [[nodiscard]] std::uint32_t cnt_at(std::uint64_t t) const;
  [[nodiscard]] unsigned ccmr_field(unsigned channel) const;
  [[nodiscard]] bool channel_is_output(unsigned channel) const { return (ccmr_field(channel) & 0b11U) == 0; }
  void apply_forced_modes();
  void schedule_matches();
  void compare_match(unsigned channel);
  void capture(unsigned channel);
  void tim2_write(std::uint32_t offset, std::uint32_t value);
  std::uint32_t tim2_read(std::uint32_t offset);
  // GPIO
  void update_pins();
  [[nodiscard]] PinLevel compute_pin(unsigned pin) const;
  [[nodiscard]] unsigned pin_mode(unsigned pin) const { return (gpio_.at(0x00) >> (2 * pin)) & 0b11U; }
  [[nodiscard]] unsigned pin_af(unsigned pin) const;
  [[nodiscard]] bool input_high(unsigned pin) const;
  // USART
  void usart_write(std::uint32_t offset, std::uint32_t value);
  std::uint32_t usart_read(std::uint32_t offset);
  void usart_byte_done();
  // RCC, PWR, FLASH, SysTick
  void rcc_write(std::uint32_t offset, std::uint32_t value);
  void update_oscillators();
  void check_clock_limits();
  [[nodiscard]] double sysclk_hz() const;
  [[nodiscard]] double pll_out_hz() const;
  [[nodiscard]] std::uint32_t systick_cvr() const;
  void systick_reanchor();
  // NVIC
  [[nodiscard]] bool irq_requested(unsigned irq) const;
  [[nodiscard]] std::uint8_t priority_of(unsigned irq) const;
  [[nodiscard]] bool may_preempt(unsigned irq) const;
  void take_interrupts();
  void note_requests();

  Part part_;
  std::uint64_t now_ = 0;
  std::size_t main_accesses_ = 0;
  std::uint64_t total_accesses_ = 0;
  bool in_hook_ = false;
  std::vector<std::string> violations_;

  // TIM2 registers (offset -> value) and the counter's anchor.
  std::map<std::uint32_t, std::uint32_t> tim2_;
  std::uint32_t cnt_at_anchor_ = 0;
  std::uint64_t cnt_anchor_ = 0;
  bool ocref_[4] = {};
  std::uint64_t next_match_[4] = {~0ULL, ~0ULL, ~0ULL, ~0ULL};
  std::vector<InputEdge> input_edges_;

  std::map<std::uint32_t, std::uint32_t> gpio_;
  Pin pins_[16];

  std::map<std::uint32_t, std::uint32_t> usart_;
  bool tdr_full_ = false;
  std::uint8_t tdr_ = 0;
  bool shifting_ = false;
  std::uint8_t shift_ = 0;
  std::uint64_t shift_done_at_ = 0;
  std::uint8_t rdr_ = 0;
  std::vector<RxByte> rx_bytes_;
  std::vector<std::uint8_t> transmitted_;

  std::map<std::uint32_t, std::uint32_t> rcc_;
  std::map<std::uint32_t, std::uint32_t> pwr_;
  std::uint32_t flash_acr_ = 0;
  double cpu_ns_ = 0;
  double hse_on_at_ns_ = -1;
  double pll_on_at_ns_ = -1;
  bool vos_written_while_pll_off_ = false;

  std::uint32_t systick_csr_ = 0;
  std::uint32_t systick_rvr_ = 0;
  std::uint32_t systick_cvr_at_anchor_ = 0;
  double systick_anchor_ns_ = 0;
  double systick_anchor_hz_ = 16e6;

  std::uint32_t nvic_iser_[3] = {};
  std::uint8_t nvic_ipr_[96] = {};
  std::uint8_t basepri_ = 0;
  std::vector<std::uint8_t> active_;  // priorities of the handlers running, innermost last
  std::map<unsigned, std::uint64_t> requested_since_;
  std::map<unsigned, std::uint64_t> taken_;
};

}  // namespace timerig::test::board

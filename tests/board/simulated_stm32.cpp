#include "tests/board/simulated_stm32.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

extern "C" void TIM2_IRQHandler();
extern "C" void USART1_IRQHandler();

namespace timerig::test::board {

namespace {

constexpr std::uintptr_t kTim2 = 0x4000'0000;
constexpr std::uintptr_t kPwr = 0x4000'7000;
constexpr std::uintptr_t kUsart1 = 0x4001'1000;
constexpr std::uintptr_t kGpioa = 0x4002'0000;
constexpr std::uintptr_t kRcc = 0x4002'3800;
constexpr std::uintptr_t kFlash = 0x4002'3C00;
constexpr std::uintptr_t kSysTick = 0xE000'E010;
constexpr std::uintptr_t kNvicIser = 0xE000'E100;
constexpr std::uintptr_t kNvicIpr = 0xE000'E400;
constexpr std::uintptr_t kBlock = 0x400;

constexpr unsigned kIrqTim2 = 28;
constexpr unsigned kIrqUsart1 = 37;

// TIM2 offsets and bits (RM0090 18.4).
constexpr std::uint32_t kCr1 = 0x00, kDier = 0x0C, kSr = 0x10, kEgr = 0x14, kCcmr1 = 0x18, kCcmr2 = 0x1C, kCcer = 0x20,
                        kCnt = 0x24, kPsc = 0x28, kArr = 0x2C, kCcr1 = 0x34;
constexpr std::uint32_t kCen = 1U << 0;
constexpr std::uint64_t kNever = std::numeric_limits<std::uint64_t>::max();
constexpr std::uint64_t kWrap = 1ULL << 32U;

// USART offsets and bits (RM0090 30.6).
constexpr std::uint32_t kUsartSr = 0x00, kUsartDr = 0x04, kUsartCr1 = 0x0C;
constexpr std::uint32_t kOre = 1U << 3, kRxne = 1U << 5, kTc = 1U << 6, kTxe = 1U << 7;
constexpr std::uint32_t kRe = 1U << 2, kTe = 1U << 3, kRxneie = 1U << 5, kTcie = 1U << 6, kTxeie = 1U << 7,
                        kUe = 1U << 13;

// RCC offsets and bits (RM0090 7.3).
constexpr std::uint32_t kRccCr = 0x00, kRccPllcfgr = 0x04, kRccCfgr = 0x08, kRccAhb1enr = 0x30, kRccApb1enr = 0x40,
                        kRccApb2enr = 0x44;
constexpr std::uint32_t kHsion = 1U << 0, kHsirdy = 1U << 1, kHseon = 1U << 16, kHserdy = 1U << 17, kPllon = 1U << 24,
                        kPllrdy = 1U << 25;
constexpr std::uint32_t kCrWritable = kHsion | kHseon | (1U << 18) | (1U << 19) | kPllon | (1U << 26);
constexpr std::uint32_t kPllsrcHse = 1U << 22;
constexpr double kHsiHz = 16e6;
constexpr double kHseHz = 8e6;

// PWR (RM0090 5.4, RM0383 5.4).
constexpr std::uint32_t kPwrCr = 0x00, kPwrCsr = 0x04;
constexpr std::uint32_t kVosrdy = 1U << 14;

bool in_block(std::uintptr_t address, std::uintptr_t base) { return address >= base && address < base + kBlock; }

unsigned ahb_divider(std::uint32_t hpre) {
  static constexpr unsigned kDividers[8] = {2, 4, 8, 16, 64, 128, 256, 512};
  return (hpre & 0b1000U) == 0 ? 1 : kDividers[hpre & 0b111U];
}
unsigned apb_divider(std::uint32_t ppre) { return (ppre & 0b100U) == 0 ? 1 : 1U << ((ppre & 0b11U) + 1); }

}  // namespace

SimulatedStm32::SimulatedStm32(Part part) : part_(part) {
  tim2_[kArr] = 0xFFFF'FFFF;
  gpio_[0x00] = 0xA800'0000;  // MODER: PA13/14/15 debug
  gpio_[0x04] = 0;
  gpio_[0x08] = 0x0C00'0000;
  gpio_[0x0C] = 0x6400'0000;  // PUPDR
  gpio_[0x14] = 0;
  gpio_[0x20] = 0;
  gpio_[0x24] = 0;
  usart_[kUsartSr] = kTxe | kTc;
  rcc_[kRccCr] = 0x0000'0083;
  rcc_[kRccPllcfgr] = 0x2400'3010;
  rcc_[kRccCfgr] = 0;
  rcc_[kRccAhb1enr] = 0x0010'0000;
  rcc_[kRccApb1enr] = 0;
  rcc_[kRccApb2enr] = 0;
  pwr_[kPwrCr] = part_ == Part::f405 ? 0x0000'4000 : 0x0000'8000;
  pwr_[kPwrCsr] = 0;
  for (unsigned p = 0; p < 16; ++p) {
    pins_[p].level = compute_pin(p);
  }
  stm32f4::simulated::install(this);
}

SimulatedStm32::~SimulatedStm32() { stm32f4::simulated::install(nullptr); }

// --- accesses -------------------------------------------------------------------------------------

void SimulatedStm32::violation(const std::string& what) {
  if (std::find(violations_.begin(), violations_.end(), what) == violations_.end()) {
    violations_.push_back(what);
  }
}

void SimulatedStm32::spend_cpu_time() {
  systick_reanchor();
  cpu_ns_ += cpu_cycles_per_access * 1e9 / hclk_hz();
}

void SimulatedStm32::access(std::uintptr_t address) {
  if (++total_accesses_ > access_budget) {
    throw BoardCodeHangs(
        fmt::format("the board code made {} register accesses (last at 0x{:08x}) without finishing: "
                    "on the board it would hang",
                    access_budget, address));
  }
  if (active_.empty() && !in_hook_) {
    if (before_main_access) {
      in_hook_ = true;
      before_main_access(main_accesses_);
      in_hook_ = false;
    }
    ++main_accesses_;
  }
  spend_cpu_time();
  if (ticks_per_access != 0) {
    run_until(now_ + ticks_per_access);
  }
}

std::uint32_t SimulatedStm32::read(std::uintptr_t address) {
  access(address);
  if (in_block(address, kTim2)) {
    if ((rcc_[kRccApb1enr] & 1U) == 0) {
      violation("TIM2 read with its clock off (RCC_APB1ENR.TIM2EN)");
      return 0;
    }
    return tim2_read(static_cast<std::uint32_t>(address - kTim2));
  }
  if (in_block(address, kGpioa)) {
    if ((rcc_[kRccAhb1enr] & 1U) == 0) {
      violation("GPIOA read with its clock off (RCC_AHB1ENR.GPIOAEN)");
      return 0;
    }
    const auto offset = static_cast<std::uint32_t>(address - kGpioa);
    if (offset == 0x10) {
      std::uint32_t idr = 0;
      for (unsigned p = 0; p < 16; ++p) {
        idr |= (input_high(p) ? 1U : 0U) << p;
      }
      return idr;
    }
    return gpio_[offset];
  }
  if (in_block(address, kUsart1)) {
    if ((rcc_[kRccApb2enr] & (1U << 4)) == 0) {
      violation("USART1 read with its clock off (RCC_APB2ENR.USART1EN)");
      return 0;
    }
    return usart_read(static_cast<std::uint32_t>(address - kUsart1));
  }
  if (in_block(address, kRcc)) {
    update_oscillators();
    return rcc_[static_cast<std::uint32_t>(address - kRcc)];
  }
  if (in_block(address, kPwr)) {
    if ((rcc_[kRccApb1enr] & (1U << 28)) == 0) {
      violation("PWR read with its clock off (RCC_APB1ENR.PWREN)");
      return 0;
    }
    update_oscillators();
    return pwr_[static_cast<std::uint32_t>(address - kPwr)];
  }
  if (address == kFlash) {
    return flash_acr_;
  }
  if (address == kSysTick) {
    return systick_csr_;
  }
  if (address == kSysTick + 4) {
    return systick_rvr_;
  }
  if (address == kSysTick + 8) {
    return systick_cvr();
  }
  if (address >= kNvicIser && address < kNvicIser + 12) {
    return nvic_iser_[(address - kNvicIser) / 4];
  }
  violation(fmt::format("read of an unmodelled address 0x{:08x}", address));
  return 0;
}

void SimulatedStm32::write(std::uintptr_t address, std::uint32_t value) {
  access(address);
  if (in_block(address, kTim2)) {
    if ((rcc_[kRccApb1enr] & 1U) == 0) {
      violation("TIM2 written with its clock off (RCC_APB1ENR.TIM2EN)");
      return;
    }
    tim2_write(static_cast<std::uint32_t>(address - kTim2), value);
  } else if (in_block(address, kGpioa)) {
    if ((rcc_[kRccAhb1enr] & 1U) == 0) {
      violation("GPIOA written with its clock off (RCC_AHB1ENR.GPIOAEN)");
      return;
    }
    const auto offset = static_cast<std::uint32_t>(address - kGpioa);
    if (offset == 0x18) {  // BSRR
      gpio_[0x14] = (gpio_[0x14] | (value & 0xFFFFU)) & ~(value >> 16U);
    } else if (offset != 0x10) {
      gpio_[offset] = value;
    }
    update_pins();
  } else if (in_block(address, kUsart1)) {
    if ((rcc_[kRccApb2enr] & (1U << 4)) == 0) {
      violation("USART1 written with its clock off (RCC_APB2ENR.USART1EN)");
      return;
    }
    usart_write(static_cast<std::uint32_t>(address - kUsart1), value);
  } else if (in_block(address, kRcc)) {
    rcc_write(static_cast<std::uint32_t>(address - kRcc), value);
  } else if (in_block(address, kPwr)) {
    if ((rcc_[kRccApb1enr] & (1U << 28)) == 0) {
      violation("PWR written with its clock off (RCC_APB1ENR.PWREN)");
      return;
    }
    const auto offset = static_cast<std::uint32_t>(address - kPwr);
    if (offset == kPwrCr) {
      const std::uint32_t vos_mask = part_ == Part::f405 ? (1U << 14) : (0b11U << 14);
      if (((pwr_[kPwrCr] ^ value) & vos_mask) != 0 && (rcc_[kRccCr] & kPllon) != 0) {
        violation("PWR_CR.VOS changed while the PLL was on (it may only change with the PLL off)");
      }
      pwr_[kPwrCr] = value;
      check_clock_limits();
    }
  } else if (address == kFlash) {
    flash_acr_ = value;
    check_clock_limits();
  } else if (address == kSysTick) {
    systick_reanchor();
    systick_csr_ = value & 0x7U;
  } else if (address == kSysTick + 4) {
    systick_rvr_ = value & 0x00FF'FFFFU;
  } else if (address == kSysTick + 8) {
    // Any write clears the current value; the counter reloads from RVR on its next tick.
    systick_reanchor();
    systick_cvr_at_anchor_ = 0;
  } else if (address >= kNvicIser && address < kNvicIser + 12) {
    nvic_iser_[(address - kNvicIser) / 4] |= value;
  } else {
    violation(fmt::format("write of an unmodelled address 0x{:08x}", address));
  }
  take_interrupts();
}

void SimulatedStm32::write8(std::uintptr_t address, std::uint8_t value) {
  access(address);
  if (address >= kNvicIpr && address < kNvicIpr + sizeof nvic_ipr_) {
    nvic_ipr_[address - kNvicIpr] = value;
  } else {
    violation(fmt::format("byte write of an unmodelled address 0x{:08x}", address));
  }
}

std::uint32_t SimulatedStm32::raise_mask(std::uint8_t priority) {
  const std::uint32_t previous = basepri_;
  const auto p = static_cast<std::uint8_t>(priority & 0xF0U);
  if (p != 0 && (basepri_ == 0 || p < basepri_)) {
    basepri_ = p;
  }
  return previous;
}

void SimulatedStm32::restore_mask(std::uint32_t previous) {
  basepri_ = static_cast<std::uint8_t>(previous & 0xF0U);
  take_interrupts();
}

void SimulatedStm32::wait_for_interrupt() {
  std::uint64_t before = 0;
  for (const auto& [irq, n] : taken_) before += n;
  while (true) {
    std::uint64_t after = 0;
    for (const auto& [irq, n] : taken_) after += n;
    if (after != before) {
      return;
    }
    const std::uint64_t next = next_event_after_now();
    if (next == kNever) {
      throw BoardCodeHangs("the board code waits for an interrupt (WFI) that nothing will ever raise");
    }
    run_until(next);
  }
}

// --- time -----------------------------------------------------------------------------------------

void SimulatedStm32::advance(std::uint64_t ticks) { run_until(now_ + ticks); }

void SimulatedStm32::advance_to_counter(std::uint32_t target) {
  const std::uint32_t ahead = target - counter();
  run_until(now_ + (ahead == 0 ? kWrap : ahead));
}

std::uint32_t SimulatedStm32::counter() const { return cnt_at(now_); }

std::uint32_t SimulatedStm32::cnt_at(std::uint64_t t) const {
  const auto cr1 = tim2_.find(kCr1);
  if (cr1 == tim2_.end() || (cr1->second & kCen) == 0) {
    return cnt_at_anchor_;
  }
  return static_cast<std::uint32_t>(cnt_at_anchor_ + (t - cnt_anchor_));
}

std::uint64_t SimulatedStm32::next_event_after_now() const {
  std::uint64_t next = kNever;
  for (const std::uint64_t m : next_match_) next = std::min(next, m);
  for (const auto& e : input_edges_) next = std::min(next, e.at);
  for (const auto& b : rx_bytes_) next = std::min(next, b.at);
  if (shifting_) next = std::min(next, shift_done_at_);
  for (const auto& [irq, since] : requested_since_) {
    const std::uint64_t due = since + interrupt_latency_ticks;
    if (due > now_) next = std::min(next, due);
  }
  return std::max(next, now_);
}

void SimulatedStm32::run_until(std::uint64_t t) {
  while (true) {
    const std::uint64_t next = next_event_after_now();
    if (next > t) {
      break;
    }
    now_ = next;
    process_events_at_now();
    take_interrupts();
  }
  now_ = std::max(now_, t);
  take_interrupts();
}

void SimulatedStm32::process_events_at_now() {
  // Input edges, in the order they were scheduled.
  std::stable_sort(input_edges_.begin(), input_edges_.end(),
                   [](const InputEdge& a, const InputEdge& b) { return a.at < b.at; });
  while (!input_edges_.empty() && input_edges_.front().at <= now_) {
    const InputEdge e = input_edges_.front();
    input_edges_.erase(input_edges_.begin());
    const bool was_high = input_high(e.pin);
    pins_[e.pin].driven = true;
    pins_[e.pin].external_high = e.high;
    update_pins();
    const bool is_high = input_high(e.pin);
    if (was_high == is_high || pin_mode(e.pin) != 0b10U || pin_af(e.pin) != 1) {
      continue;
    }
    for (unsigned c = 0; c < 4; ++c) {
      const unsigned ccs = ccmr_field(c) & 0b11U;
      // CCxS = 01: the channel's own input TIx; 10: its neighbour's (TI1 <-> TI2, TI3 <-> TI4).
      const unsigned own_pin = c;  // PA0..PA3 carry TI1..TI4 on AF1
      const unsigned source = ccs == 0b01U ? own_pin : ccs == 0b10U ? (own_pin ^ 1U) : 99U;
      if (source != e.pin) continue;
      const std::uint32_t ccer = tim2_[kCcer] >> (4 * c);
      if ((ccer & 1U) == 0) continue;
      const unsigned polarity = ((ccer >> 1U) & 1U) | (((ccer >> 3U) & 1U) << 1U);  // CCxNP:CCxP
      const bool wanted = polarity == 0b00U ? is_high : polarity == 0b01U ? !is_high : polarity == 0b11U;
      if (polarity == 0b10U) violation("CCxNP:CCxP = 10 is reserved");
      if (wanted) capture(c);
    }
  }
  // Compare matches: the counter has just entered CCRx.
  for (unsigned c = 0; c < 4; ++c) {
    if (next_match_[c] == now_) {
      next_match_[c] = now_ + kWrap;
      compare_match(c);
    }
  }
  if (shifting_ && shift_done_at_ <= now_) {
    usart_byte_done();
  }
  while (!rx_bytes_.empty() && rx_bytes_.front().at <= now_) {
    const RxByte b = rx_bytes_.front();
    rx_bytes_.erase(rx_bytes_.begin());
    const std::uint32_t cr1u = usart_[kUsartCr1];
    if ((cr1u & kUe) == 0 || (cr1u & kRe) == 0) continue;
    if ((usart_[kUsartSr] & kRxne) != 0) {
      usart_[kUsartSr] |= kOre;
    } else {
      rdr_ = b.value;
      usart_[kUsartSr] |= kRxne;
    }
  }
  note_requests();
}

// --- TIM2 -----------------------------------------------------------------------------------------

unsigned SimulatedStm32::ccmr_field(unsigned channel) const {
  const auto it = tim2_.find(channel < 2 ? kCcmr1 : kCcmr2);
  const std::uint32_t ccmr = it == tim2_.end() ? 0 : it->second;
  return (ccmr >> (8 * (channel % 2))) & 0xFFU;
}

void SimulatedStm32::apply_forced_modes() {
  for (unsigned c = 0; c < 4; ++c) {
    if (!channel_is_output(c)) continue;
    const unsigned ocm = (ccmr_field(c) >> 4U) & 0b111U;
    if (ocm == 0b100U) ocref_[c] = false;
    if (ocm == 0b101U) ocref_[c] = true;
  }
}

void SimulatedStm32::compare_match(unsigned channel) {
  tim2_[kSr] |= 1U << (channel + 1);
  const unsigned ocm = (ccmr_field(channel) >> 4U) & 0b111U;
  if (ocm == 0b001U) ocref_[channel] = true;
  if (ocm == 0b010U) ocref_[channel] = false;
  if (ocm == 0b011U) ocref_[channel] = !ocref_[channel];
  update_pins();
}

void SimulatedStm32::capture(unsigned channel) {
  const std::uint32_t flag = 1U << (channel + 1);
  if ((tim2_[kSr] & flag) != 0) {
    tim2_[kSr] |= 1U << (channel + 9);  // CCxOF: the previous capture is overwritten unread
  }
  tim2_[kCcr1 + 4 * channel] = counter();
  tim2_[kSr] |= flag;
}

std::uint32_t SimulatedStm32::tim2_read(std::uint32_t offset) {
  if (offset == kCnt) {
    return counter();
  }
  if (offset >= kCcr1 && offset < kCcr1 + 16) {
    const unsigned c = (offset - kCcr1) / 4;
    if (!channel_is_output(c)) {
      tim2_[kSr] &= ~(1U << (c + 1));  // reading a capture clears CCxIF
    }
  }
  return tim2_[offset];
}

void SimulatedStm32::tim2_write(std::uint32_t offset, std::uint32_t value) {
  switch (offset) {
    case kCr1:
      cnt_at_anchor_ = counter();
      cnt_anchor_ = now_;
      tim2_[kCr1] = value;
      break;
    case kSr:
      tim2_[kSr] &= value;  // rc_w0
      break;
    case kEgr:
      if ((value & 1U) != 0) {  // UG: the counter restarts and the prescaler loads
        cnt_at_anchor_ = 0;
        cnt_anchor_ = now_;
        tim2_[kSr] |= 1U;
      }
      break;
    case kCcmr1:
    case kCcmr2: {
      const unsigned first = offset == kCcmr1 ? 0 : 2;
      std::uint32_t accepted = value;
      for (unsigned k = 0; k < 2; ++k) {
        const unsigned c = first + k;
        const std::uint32_t ccs_mask = 0b11U << (8 * k);
        const bool enabled = ((tim2_[kCcer] >> (4 * c)) & 1U) != 0;
        if (enabled && ((tim2_[offset] ^ value) & ccs_mask) != 0) {
          violation(fmt::format("CC{}S written while CC{}E was set (RM0090: writable only with the channel off)", c + 1,
                                c + 1));
          accepted = (accepted & ~ccs_mask) | (tim2_[offset] & ccs_mask);
        }
        const unsigned field = (accepted >> (8 * k)) & 0xFFU;
        if ((field & 0b11U) == 0) {
          if ((field & 0b1000U) != 0) violation("OCxPE preload is not modelled");
          if (((field >> 4U) & 0b110U) == 0b110U) violation("PWM modes are not modelled");
        }
      }
      tim2_[offset] = accepted;
      apply_forced_modes();
      break;
    }
    case kCnt:
      cnt_at_anchor_ = value;
      cnt_anchor_ = now_;
      break;
    case kArr:
      if (value != 0xFFFF'FFFFU) violation("an auto-reload other than 2^32 - 1 is not modelled");
      tim2_[kArr] = value;
      break;
    default:
      tim2_[offset] = value;
      break;
  }
  schedule_matches();
  update_pins();
  note_requests();
}

void SimulatedStm32::schedule_matches() {
  const auto cr1 = tim2_.find(kCr1);
  const bool counting = cr1 != tim2_.end() && (cr1->second & kCen) != 0;
  for (unsigned c = 0; c < 4; ++c) {
    if (!counting || !channel_is_output(c)) {
      next_match_[c] = kNever;
      continue;
    }
    // A match is the counter entering CCRx: a value written equal to the count matches a wrap later.
    const std::uint32_t ahead = tim2_[kCcr1 + 4 * c] - counter();
    next_match_[c] = now_ + (ahead == 0 ? kWrap : ahead);
  }
}

// --- GPIO -----------------------------------------------------------------------------------------

unsigned SimulatedStm32::pin_af(unsigned pin) const {
  const std::uint32_t afr = gpio_.at(pin < 8 ? 0x20U : 0x24U);
  return (afr >> (4 * (pin % 8))) & 0xFU;
}

PinLevel SimulatedStm32::compute_pin(unsigned pin) const {
  const unsigned mode = pin_mode(pin);
  const Pin& p = pins_[pin];
  const auto undriven = [&] {
    if (p.driven) return p.external_high ? PinLevel::high : PinLevel::low;
    const unsigned pull = (gpio_.at(0x0C) >> (2 * pin)) & 0b11U;
    return pull == 0b01U ? PinLevel::high : pull == 0b10U ? PinLevel::low : PinLevel::floating;
  };
  switch (mode) {
    case 0b00U:
      return undriven();
    case 0b01U:
      return ((gpio_.at(0x14) >> pin) & 1U) != 0 ? PinLevel::high : PinLevel::low;
    case 0b10U:
      if (pin >= 2 && pin <= 3 && pin_af(pin) == 1) {
        const unsigned c = pin;  // PA2 = TIM2_CH3, PA3 = TIM2_CH4
        const auto ccer_it = tim2_.find(kCcer);
        const std::uint32_t ccer = (ccer_it == tim2_.end() ? 0 : ccer_it->second) >> (4 * c);
        if (!channel_is_output(c) || (ccer & 1U) == 0) return PinLevel::floating;
        const bool inverted = ((ccer >> 1U) & 1U) != 0;
        return ocref_[c] != inverted ? PinLevel::high : PinLevel::low;
      }
      return undriven();
    default:
      return PinLevel::floating;
  }
}

bool SimulatedStm32::input_high(unsigned pin) const { return compute_pin(pin) == PinLevel::high; }

void SimulatedStm32::update_pins() {
  for (unsigned p = 0; p < 16; ++p) {
    const PinLevel level = compute_pin(p);
    if (level != pins_[p].level) {
      pins_[p].level = level;
      pins_[p].history.push_back(PinChange{now_, level});
    }
  }
}

PinLevel SimulatedStm32::pin_level(unsigned pin) const { return pins_[pin].level; }

void SimulatedStm32::drive_input(unsigned pin, bool high, std::uint64_t after) {
  input_edges_.push_back(InputEdge{now_ + after, pin, high});
  if (after == 0) {
    run_until(now_);
  }
}

// --- USART1 ---------------------------------------------------------------------------------------

std::uint32_t SimulatedStm32::usart_read(std::uint32_t offset) {
  if (offset == kUsartDr) {
    usart_[kUsartSr] &= ~(kRxne | kOre);
    note_requests();
    return rdr_;
  }
  return usart_[offset];
}

void SimulatedStm32::usart_write(std::uint32_t offset, std::uint32_t value) {
  if (offset != kUsartDr) {
    if (offset == kUsartSr) {
      usart_[kUsartSr] &= value | ~(kRxne | kTc);  // RXNE and TC are rc_w0
    } else {
      usart_[offset] = value;
    }
    note_requests();
    return;
  }
  const std::uint32_t cr1 = usart_[kUsartCr1];
  if ((cr1 & kUe) == 0 || (cr1 & kTe) == 0) {
    violation("USART1 DR written with the transmitter off");
    return;
  }
  const auto byte = static_cast<std::uint8_t>(value);
  if (!shifting_) {
    shifting_ = true;
    shift_ = byte;
    shift_done_at_ = now_ + usart_byte_ticks;
    usart_[kUsartSr] &= ~kTc;
  } else if (!tdr_full_) {
    tdr_full_ = true;
    tdr_ = byte;
    usart_[kUsartSr] &= ~kTxe;
  } else {
    violation("USART1 DR written while TXE was clear: a byte was lost");
  }
  note_requests();
}

void SimulatedStm32::usart_byte_done() {
  transmitted_.push_back(shift_);
  if (tdr_full_) {
    tdr_full_ = false;
    shift_ = tdr_;
    shift_done_at_ = now_ + usart_byte_ticks;
    usart_[kUsartSr] |= kTxe;
  } else {
    shifting_ = false;
    usart_[kUsartSr] |= kTc;
  }
}

void SimulatedStm32::receive_byte(std::uint8_t value, std::uint64_t after) {
  rx_bytes_.push_back(RxByte{now_ + after, value});
}

// --- RCC, PWR, FLASH, SysTick -----------------------------------------------------------------------

double SimulatedStm32::pll_out_hz() const {
  const std::uint32_t cfg = rcc_.at(kRccPllcfgr);
  const double input = (cfg & kPllsrcHse) != 0 ? kHseHz : kHsiHz;
  const unsigned m = cfg & 0x3FU;
  const unsigned n = (cfg >> 6U) & 0x1FFU;
  const unsigned p = 2 * (((cfg >> 16U) & 0b11U) + 1);
  if (m < 2) return 0;
  return input / m * n / p;
}

double SimulatedStm32::sysclk_hz() const {
  switch ((rcc_.at(kRccCfgr) >> 2U) & 0b11U) {
    case 0b01U:
      return kHseHz;
    case 0b10U:
      return pll_out_hz();
    default:
      return kHsiHz;
  }
}

double SimulatedStm32::hclk_hz() const { return sysclk_hz() / ahb_divider((rcc_.at(kRccCfgr) >> 4U) & 0xFU); }
double SimulatedStm32::apb1_hz() const { return hclk_hz() / apb_divider((rcc_.at(kRccCfgr) >> 10U) & 0b111U); }
double SimulatedStm32::apb2_hz() const { return hclk_hz() / apb_divider((rcc_.at(kRccCfgr) >> 13U) & 0b111U); }

void SimulatedStm32::update_oscillators() {
  std::uint32_t& cr = rcc_[kRccCr];
  const bool hse_ready = (cr & kHseon) != 0 && crystal_present && cpu_ns_ - hse_on_at_ns_ >= hse_startup_ns;
  cr = hse_ready ? (cr | kHserdy) : (cr & ~kHserdy);
  const std::uint32_t cfg = rcc_[kRccPllcfgr];
  const bool source_ready = (cfg & kPllsrcHse) != 0 ? hse_ready : (cr & kHsirdy) != 0;
  const double input = ((cfg & kPllsrcHse) != 0 ? kHseHz : kHsiHz) / std::max(1U, cfg & 0x3FU);
  const double vco = input * ((cfg >> 6U) & 0x1FFU);
  const bool valid = (cfg & 0x3FU) >= 2 && input >= 0.95e6 && input <= 2.1e6 && vco >= 100e6 && vco <= 432e6;
  const bool pll_ready =
      (cr & kPllon) != 0 && pll_locks && source_ready && valid && cpu_ns_ - pll_on_at_ns_ >= pll_lock_ns;
  cr = pll_ready ? (cr | kPllrdy) : (cr & ~kPllrdy);
  // The regulator reaches the selected scale once the PLL runs (RM0383 5.4.1: VOSRDY).
  pwr_[kPwrCsr] = part_ == Part::f411 && pll_ready ? kVosrdy : 0;
  // The clock switch follows SW once the selected source is ready.
  std::uint32_t& cfgr = rcc_[kRccCfgr];
  const std::uint32_t sw = cfgr & 0b11U;
  const bool ready = sw == 0b00U || (sw == 0b01U && hse_ready) || (sw == 0b10U && pll_ready);
  if (ready && ((cfgr >> 2U) & 0b11U) != sw) {
    systick_reanchor();
    cfgr = (cfgr & ~(0b11U << 2U)) | (sw << 2U);
    check_clock_limits();
  }
}

void SimulatedStm32::rcc_write(std::uint32_t offset, std::uint32_t value) {
  update_oscillators();
  switch (offset) {
    case kRccCr: {
      std::uint32_t& cr = rcc_[kRccCr];
      const std::uint32_t sws = (rcc_[kRccCfgr] >> 2U) & 0b11U;
      const bool hse_in_use = sws == 0b01U || (sws == 0b10U && (rcc_[kRccPllcfgr] & kPllsrcHse) != 0);
      std::uint32_t next = (cr & ~kCrWritable) | (value & kCrWritable);
      if (hse_in_use) next |= kHseon;  // the hardware keeps a running clock source on
      if (sws == 0b10U) next |= kPllon;
      if ((next & kHseon) != 0 && (cr & kHseon) == 0) hse_on_at_ns_ = cpu_ns_;
      if ((next & kPllon) != 0 && (cr & kPllon) == 0) pll_on_at_ns_ = cpu_ns_;
      cr = next;
      break;
    }
    case kRccPllcfgr:
      if ((rcc_[kRccCr] & kPllon) != 0) {
        violation("RCC_PLLCFGR written while the PLL was on");
        return;
      }
      rcc_[kRccPllcfgr] = value;
      break;
    case kRccCfgr:
      systick_reanchor();
      rcc_[kRccCfgr] = (value & ~(0b11U << 2U)) | (rcc_[kRccCfgr] & (0b11U << 2U));
      check_clock_limits();
      break;
    default:
      rcc_[offset] = value;
      break;
  }
  update_oscillators();
}

void SimulatedStm32::check_clock_limits() {
  const double hclk = hclk_hz();
  const double mhz = hclk / 1e6;
  // Wait states at 2.7-3.6 V: RM0090 table 10 (30 MHz a state up to 168), RM0383 table 5.
  unsigned needed = 0;
  if (part_ == Part::f405) {
    needed = mhz <= 30 ? 0 : static_cast<unsigned>(std::ceil(mhz / 30.0)) - 1;
  } else {
    needed = mhz <= 30 ? 0 : mhz <= 64 ? 1 : mhz <= 90 ? 2 : 3;
  }
  const unsigned latency = flash_acr_ & (part_ == Part::f405 ? 0x7U : 0xFU);
  if (latency < needed) {
    violation(fmt::format("HCLK {:.0f} MHz with {} flash wait states ({} needed)", mhz, latency, needed));
  }
  const double max_hclk = part_ == Part::f405 ? 168e6 : 100e6;
  if (hclk > max_hclk * 1.0001) violation(fmt::format("HCLK {:.0f} MHz above the part's maximum", mhz));
  const bool on_pll = ((rcc_[kRccCfgr] >> 2U) & 0b11U) == 0b10U;
  if (on_pll && part_ == Part::f411) {
    const unsigned vos = (pwr_[kPwrCr] >> 14U) & 0b11U;
    const double scale_max = vos == 0b11U ? 100e6 : vos == 0b10U ? 84e6 : 64e6;
    if (hclk > scale_max * 1.0001) {
      violation(fmt::format("HCLK {:.0f} MHz in voltage scale VOS={:02b} (scale 1 needed above 84 MHz)", mhz, vos));
    }
  }
  if (on_pll && part_ == Part::f405 && (pwr_[kPwrCr] & (1U << 14)) == 0 && hclk > 144e6) {
    violation(fmt::format("HCLK {:.0f} MHz in voltage scale 2", mhz));
  }
  const double apb1_max = part_ == Part::f405 ? 42e6 : 50e6;
  const double apb2_max = part_ == Part::f405 ? 84e6 : 100e6;
  if (apb1_hz() > apb1_max * 1.0001) violation(fmt::format("APB1 at {:.0f} MHz above its maximum", apb1_hz() / 1e6));
  if (apb2_hz() > apb2_max * 1.0001) violation(fmt::format("APB2 at {:.0f} MHz above its maximum", apb2_hz() / 1e6));
}

std::uint32_t SimulatedStm32::systick_cvr() const {
  if ((systick_csr_ & 1U) == 0) {
    return systick_cvr_at_anchor_;
  }
  const double hz = (systick_csr_ & 4U) != 0 ? systick_anchor_hz_ : systick_anchor_hz_ / 8;
  const auto n = static_cast<std::uint64_t>(std::floor((cpu_ns_ - systick_anchor_ns_) * hz / 1e9));
  const std::uint64_t v = systick_cvr_at_anchor_;
  if (n <= v) {
    return static_cast<std::uint32_t>(v - n);
  }
  const std::uint64_t period = std::uint64_t{systick_rvr_} + 1;
  return static_cast<std::uint32_t>(systick_rvr_ - (n - v - 1) % period);
}

void SimulatedStm32::systick_reanchor() {
  systick_cvr_at_anchor_ = systick_cvr();
  systick_anchor_ns_ = cpu_ns_;
  systick_anchor_hz_ = hclk_hz();
}

// --- NVIC -----------------------------------------------------------------------------------------

bool SimulatedStm32::irq_requested(unsigned irq) const {
  if (irq == kIrqTim2) {
    const auto sr = tim2_.find(kSr);
    const auto dier = tim2_.find(kDier);
    if (sr == tim2_.end() || dier == tim2_.end()) return false;
    return (sr->second & dier->second & 0x5FU) != 0;
  }
  if (irq == kIrqUsart1) {
    const std::uint32_t cr1 = usart_.count(kUsartCr1) != 0 ? usart_.at(kUsartCr1) : 0;
    const std::uint32_t sr = usart_.at(kUsartSr);
    if ((cr1 & kUe) == 0) return false;
    return ((cr1 & kRxneie) != 0 && (sr & (kRxne | kOre)) != 0) || ((cr1 & kTxeie) != 0 && (sr & kTxe) != 0) ||
           ((cr1 & kTcie) != 0 && (sr & kTc) != 0);
  }
  return false;
}

std::uint8_t SimulatedStm32::priority_of(unsigned irq) const { return nvic_ipr_[irq] & 0xF0U; }

bool SimulatedStm32::may_preempt(unsigned irq) const {
  const std::uint8_t p = priority_of(irq);
  if (!active_.empty() && p >= active_.back()) return false;
  if (basepri_ != 0 && p >= basepri_) return false;
  return true;
}

void SimulatedStm32::note_requests() {
  for (const unsigned irq : {kIrqTim2, kIrqUsart1}) {
    if (irq_requested(irq)) {
      requested_since_.emplace(irq, now_);
    } else {
      requested_since_.erase(irq);
    }
  }
}

void SimulatedStm32::take_interrupts() {
  for (int storm = 0;; ++storm) {
    if (storm > 1'000'000) {
      throw BoardCodeHangs("an interrupt handler returned 1000000 times without clearing its request");
    }
    note_requests();
    unsigned best = 0;
    bool found = false;
    for (const auto& [irq, since] : requested_since_) {
      const bool enabled = (nvic_iser_[irq / 32] & (1U << (irq % 32))) != 0;
      if (!enabled || !may_preempt(irq) || now_ < since + interrupt_latency_ticks) continue;
      if (!found || priority_of(irq) < priority_of(best)) {
        best = irq;
        found = true;
      }
    }
    if (!found) return;
    requested_since_.erase(best);
    ++taken_[best];
    active_.push_back(priority_of(best));
    try {
      if (best == kIrqTim2) {
        TIM2_IRQHandler();
      } else {
        USART1_IRQHandler();
      }
    } catch (...) {
      active_.pop_back();
      throw;
    }
    active_.pop_back();
  }
}

std::uint64_t SimulatedStm32::interrupts_taken(unsigned irq) const {
  const auto it = taken_.find(irq);
  return it == taken_.end() ? 0 : it->second;
}

std::uint32_t SimulatedStm32::peek(std::uintptr_t address) const {
  if (in_block(address, kTim2)) {
    const auto offset = static_cast<std::uint32_t>(address - kTim2);
    if (offset == kCnt) return counter();
    const auto it = tim2_.find(offset);
    return it == tim2_.end() ? 0 : it->second;
  }
  if (in_block(address, kGpioa)) {
    const auto it = gpio_.find(static_cast<std::uint32_t>(address - kGpioa));
    return it == gpio_.end() ? 0 : it->second;
  }
  if (in_block(address, kUsart1)) {
    const auto it = usart_.find(static_cast<std::uint32_t>(address - kUsart1));
    return it == usart_.end() ? 0 : it->second;
  }
  if (in_block(address, kRcc)) return rcc_.at(static_cast<std::uint32_t>(address - kRcc));
  if (in_block(address, kPwr)) return pwr_.at(static_cast<std::uint32_t>(address - kPwr));
  if (address == kFlash) return flash_acr_;
  if (address == kSysTick) return systick_csr_;
  if (address == kSysTick + 4) return systick_rvr_;
  if (address == kSysTick + 8) return systick_cvr();
  if (address >= kNvicIser && address < kNvicIser + 12) return nvic_iser_[(address - kNvicIser) / 4];
  return 0;
}

}  // namespace timerig::test::board

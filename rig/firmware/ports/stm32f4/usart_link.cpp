#include "usart_link.hpp"

#include "pin_map.hpp"
#include "registers.hpp"
#include "rig_timer.hpp"

namespace timerig::stm32f4::usart_link {
namespace {

using namespace usart_bits;

struct RxByte {
  uint32_t stamp;
  uint8_t value;
};

// Single-producer/single-consumer rings: the interrupt owns one index, the main loop the other.
constexpr size_t kRxSize = 512;
constexpr size_t kTxSize = 1024;
RxByte g_rx[kRxSize];
volatile size_t g_rx_head = 0;  // written by the RX interrupt
volatile size_t g_rx_tail = 0;  // written by the main loop
uint8_t g_tx[kTxSize];
volatile size_t g_tx_head = 0;  // written by the main loop
volatile size_t g_tx_tail = 0;  // written by the TX interrupt
volatile uint32_t g_overruns = 0;
uint32_t g_baud = 115'200;
#if defined(TIMERIG_QEMU)
// Wire-time model: bytes sent since `g_tx_anchor` (a counter value) are due at 10 bit times each.
uint32_t g_tx_anchor = 0;
uint32_t g_tx_sent_since_anchor = 0;
bool g_tx_idle = true;
#endif

decltype(auto) usart(Usart r) { return reg(base::USART1, r); }

/// CR1 while running: the transmit interrupt is switched on only while bytes wait. CR1 is only ever
/// written whole (never read-modify-written), so the main loop and the interrupt cannot undo each
/// other's change.
constexpr uint32_t kCr1Running = CR1_UE | CR1_TE | CR1_RE | CR1_RXNEIE;

void configure_pin(pins::Pin pin) {
  const unsigned n = pin.number;
  reg(base::GPIOA, Gpio::PUPDR) =
      (reg(base::GPIOA, Gpio::PUPDR) & ~(0b11u << (2 * n))) | (uint32_t{pin.pull} << (2 * n));
  const auto afr = n < 8 ? Gpio::AFRL : Gpio::AFRH;
  const unsigned shift = (n % 8) * 4;
  reg(base::GPIOA, afr) = (reg(base::GPIOA, afr) & ~(0xFu << shift)) | (uint32_t{pin.alternate_function} << shift);
  reg(base::GPIOA, Gpio::MODER) =
      (reg(base::GPIOA, Gpio::MODER) & ~(0b11u << (2 * n))) | (gpio_mode::ALTERNATE << (2 * n));
}

/// Makes sure queued bytes are on their way: the TXE interrupt sends them (board), or the paced
/// sender does (QEMU).
void start_sending() {
#if defined(TIMERIG_QEMU)
  service();
#else
  usart(Usart::CR1) = kCr1Running | CR1_TXEIE;
#endif
}

}  // namespace

void init(uint32_t baud, uint32_t peripheral_hz) {
  g_rx_head = 0;
  g_rx_tail = 0;
  g_tx_head = 0;
  g_tx_tail = 0;
  g_overruns = 0;
  reg(base::RCC, Rcc::AHB1ENR) |= rcc_bits::AHB1ENR_GPIOAEN;
  reg(base::RCC, Rcc::APB2ENR) |= rcc_bits::APB2ENR_USART1EN;
  (void)static_cast<uint32_t>(reg(base::RCC, Rcc::APB2ENR));  // two bus cycles before they answer (errata 2.1.13)
  configure_pin(pins::kLinkTx);
  configure_pin(pins::kLinkRx);
  // Oversampling by 16: BRR holds fck/baud as 12.4 fixed point, which is fck/baud rounded.
  g_baud = baud;
  usart(Usart::BRR) = (peripheral_hz + baud / 2) / baud;
  usart(Usart::CR1) = kCr1Running;
  nvic_enable(Irq::USART1, kUsartPriority);  // above the timer's capture/compare so no byte is overrun
}

void write(const uint8_t* data, size_t length) {
  for (size_t i = 0; i < length; ++i) {
    const size_t next = (g_tx_head + 1) % kTxSize;
    while (next == g_tx_tail) {
      // Full: what is queued must be moving before there is anything to wait for.
      start_sending();
#if defined(TIMERIG_QEMU)
      // Plain instructions between counter reads keep the emulator's I/O thread from being starved
      // of its lock (see main.cpp).
      for (int k = 0; k < 2000; ++k) asm volatile("");
#else
      // Each byte sent is a TXE interrupt, which ends the wait (one that came just before it is
      // followed by the next byte's, the queue being full).
      wait_for_interrupt();
#endif
    }
    g_tx[g_tx_head] = data[i];
    compiler_barrier();
    g_tx_head = next;
  }
  start_sending();
}

bool service() {
#if defined(TIMERIG_QEMU)
  const uint32_t now = rig_timer_now();
  if (g_tx_idle) {
    if (g_tx_tail == g_tx_head) return false;
    g_tx_idle = false;
    g_tx_anchor = now;
    g_tx_sent_since_anchor = 0;
  }
  while (g_tx_tail != g_tx_head) {
    // 1 MHz ticks: byte k of a burst leaves its UART at anchor + k * 10 / baud seconds.
    const uint32_t due = g_tx_anchor + static_cast<uint32_t>(uint64_t{g_tx_sent_since_anchor} * 10'000'000u / g_baud);
    if (static_cast<int32_t>(now - due) < 0) return true;
    usart(Usart::DR) = g_tx[g_tx_tail];
    g_tx_tail = (g_tx_tail + 1) % kTxSize;
    ++g_tx_sent_since_anchor;
  }
  // The last byte is on the wire; the line is idle after its 10 bit times.
  g_tx_idle = true;
  return false;
#else
  return g_tx_tail != g_tx_head;
#endif
}

size_t read_chunk(uint8_t* out, size_t capacity, uint32_t& last_stamp) {
  size_t n = 0;
  while (n < capacity && g_rx_tail != g_rx_head) {
    const RxByte b = g_rx[g_rx_tail];
    compiler_barrier();
    g_rx_tail = (g_rx_tail + 1) % kRxSize;
    out[n++] = b.value;
    last_stamp = b.stamp;
    if (b.value == 0) {
      break;
    }
  }
  return n;
}

bool rx_pending() { return g_rx_tail != g_rx_head; }

uint32_t rx_overruns() { return g_overruns; }

}  // namespace timerig::stm32f4::usart_link

using namespace timerig::stm32f4;

extern "C" void USART1_IRQHandler() {
  using namespace usart_bits;
  const uint32_t sr = reg(base::USART1, Usart::SR);
  if ((sr & SR_RXNE) != 0) {
    // Stamp first: the byte has just completed its stop bit.
    const uint32_t stamp = rig_timer_now();
    const auto value = static_cast<uint8_t>(reg(base::USART1, Usart::DR));
    const size_t next = (usart_link::g_rx_head + 1) % usart_link::kRxSize;
    if (next != usart_link::g_rx_tail) {
      usart_link::g_rx[usart_link::g_rx_head] = {stamp, value};
      compiler_barrier();
      usart_link::g_rx_head = next;
    } else {
      usart_link::g_overruns = usart_link::g_overruns + 1;
    }
  }
  if ((sr & SR_ORE) != 0) {
    const uint32_t discarded = reg(base::USART1, Usart::DR);  // SR then DR clears the overrun flag
    (void)discarded;
    usart_link::g_overruns = usart_link::g_overruns + 1;
  }
  if ((reg(base::USART1, Usart::CR1) & CR1_TXEIE) != 0 && (sr & SR_TXE) != 0) {
    if (usart_link::g_tx_tail != usart_link::g_tx_head) {
      reg(base::USART1, Usart::DR) = usart_link::g_tx[usart_link::g_tx_tail];
      usart_link::g_tx_tail = (usart_link::g_tx_tail + 1) % usart_link::kTxSize;
    } else {
      reg(base::USART1, Usart::CR1) = usart_link::kCr1Running;  // all sent: transmit interrupt off
    }
  }
}

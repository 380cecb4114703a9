#pragma once
// USART1 as the rig's link, interrupt driven in both directions. Every received byte is stamped
// with the rig counter in the RX interrupt, so the firmware knows when each frame's last byte (the
// COBS delimiter) arrived, independent of how late the main loop gets to it.

#include <stddef.h>
#include <stdint.h>

namespace timerig::stm32f4::usart_link {

void init(uint32_t baud, uint32_t peripheral_hz);

/// Queues bytes for transmission; waits for room when the queue is full, however long the write
/// (main context only, with the USART interrupt unmasked).
void write(const uint8_t* data, size_t length);

/// Moves received bytes into `out`, up to and including the first frame delimiter (0x00), at most
/// `capacity` bytes. Returns the count, with `last_stamp` the counter when the last one arrived.
size_t read_chunk(uint8_t* out, size_t capacity, uint32_t& last_stamp);

/// Main-loop work. The board's USART sends from its TXE interrupt. QEMU's USART would send every
/// byte the instant it is written, which no real link does; the QEMU build instead releases bytes
/// here at the configured baud rate (10 bits a byte), so the firmware's transmit timing, and what
/// backs up in its queues, is the board's. Returns true while bytes wait to be sent.
bool service();

/// True when received bytes are waiting.
bool rx_pending();

/// Bytes lost because the RX queue or the USART's own register overflowed.
uint32_t rx_overruns();

}  // namespace timerig::stm32f4::usart_link

// libFuzzer entry for the DroneCAN receive path: the input is a stream of frames (4 bytes of
// identifier, 1 byte of length, then that many data bytes) fed through the transfer reassembler,
// and every completed transfer through the message decoders; each decoded message is re-encoded
// and decoded again, which must give the same values.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "drivers/can/dronecan/esc_messages.hpp"
#include "drivers/can/dronecan/transfer.hpp"

using namespace timerig::can;
using namespace timerig::can::dronecan;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  TransferReassembler r;
  r.accept(kRawCommandId, kRawCommandSignature);
  r.accept(kEscStatusId, kEscStatusSignature);
  std::size_t off = 0;
  while (off + 5 <= size) {
    CanFrame f;
    std::uint32_t id = 0;
    std::memcpy(&id, data + off, 4);
    f.id = id & 0x1FFFFFFFU;
    f.extended = (id & 0x80000000U) == 0U;
    f.len = data[off + 4] % 9;
    off += 5;
    const std::size_t n = std::min<std::size_t>(f.len, size - off);
    std::memcpy(f.data.data(), data + off, n);
    off += n;
    // Bit packing is checked on any bytes, whether or not they reassemble.
    (void)decode_raw_command(f.payload());
    if (auto t = r.push(f)) {
      if (auto s = decode_esc_status(t->payload)) {
        const auto again = decode_esc_status(encode(*s));
        if (!again || again->rpm != s->rpm || again->esc_index != s->esc_index ||
            again->error_count != s->error_count) {
          std::abort();
        }
      }
      if (auto c = decode_raw_command(t->payload)) {
        const auto again = decode_raw_command(encode(*c));
        if (!again || again->cmd != c->cmd) {
          std::abort();
        }
      }
    }
  }
  return 0;
}

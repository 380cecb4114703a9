// Compiled by arm-none-eabi-g++ with -ffreestanding -fno-exceptions -fno-rtti: the protocol and the
// firmware core's headers must need nothing beyond what a bare-metal toolchain provides.
#include "rig/firmware/core/hal.hpp"
#include "rig/protocol/protocol.hpp"

using namespace timerig::rig::protocol;

unsigned encode_hello(unsigned char* out) { return encode_message(Hello{7}, 3, out, kMaxWireFrame); }
int count_frames(const unsigned char* bytes, unsigned n) {
  FrameDecoder decoder;
  int frames = 0;
  for (unsigned i = 0; i < n; ++i) {
    frames += decoder.push(bytes[i]) == FrameDecoder::Result::frame ? 1 : 0;
  }
  return frames;
}

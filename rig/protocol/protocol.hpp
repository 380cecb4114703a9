#pragma once
// The rig protocol in one include: framing (COBS + CRC-32), message structs, stream decoder.
#include "rig/protocol/cobs.hpp"
#include "rig/protocol/crc32.hpp"
#include "rig/protocol/frame.hpp"
#include "rig/protocol/messages.hpp"

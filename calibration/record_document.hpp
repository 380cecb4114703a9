#pragma once
// How the store keeps a record's full JSON: the exact text the record was imported as, compressed
// with zstd. A commissioning record is mostly its plotted samples (doubles written with every
// digit that makes them read back exactly), so the text is kept byte for byte rather than re-encoded:
// what comes back parses to the same doubles, bit for bit, and dumps to the same text.

#include <cstddef>
#include <string>
#include <string_view>

namespace timerig::calibration {

/// The `encoding` column of record_documents for a zstd frame of the record's JSON text.
inline constexpr std::string_view kZstdJson = "zstd-json";

/// A zstd frame (with its content checksum) of `text`.
std::string compress_record_text(std::string_view text);

/// The text of a frame written by compress_record_text. Throws StoreError, naming `what`, when the
/// frame is damaged, fails its checksum, or does not hold `expected_size` bytes.
std::string decompress_record_text(std::string_view frame, std::size_t expected_size, const std::string& what);

}  // namespace timerig::calibration

#include "calibration/record_document.hpp"

#include <zstd.h>

#include <memory>

#include <fmt/format.h>

#include "calibration/store.hpp"

namespace timerig::calibration {

namespace {
// Level 1: on these records (JSON of high-entropy doubles) higher levels save under 2 % until 16
// and then cost a hundred times the time, which an import holds against every other bench.
constexpr int kLevel = 1;

struct CctxDeleter {
  void operator()(ZSTD_CCtx* c) const { ZSTD_freeCCtx(c); }
};
}  // namespace

std::string compress_record_text(std::string_view text) {
  const std::unique_ptr<ZSTD_CCtx, CctxDeleter> ctx(ZSTD_createCCtx());
  if (!ctx) {
    throw StoreError("calibration store: zstd: cannot allocate a compression context");
  }
  ZSTD_CCtx_setParameter(ctx.get(), ZSTD_c_compressionLevel, kLevel);
  ZSTD_CCtx_setParameter(ctx.get(), ZSTD_c_checksumFlag, 1);
  std::string frame(ZSTD_compressBound(text.size()), '\0');
  const std::size_t n = ZSTD_compress2(ctx.get(), frame.data(), frame.size(), text.data(), text.size());
  if (ZSTD_isError(n) != 0) {
    throw StoreError(fmt::format("calibration store: zstd: {}", ZSTD_getErrorName(n)));
  }
  frame.resize(n);
  return frame;
}

std::string decompress_record_text(std::string_view frame, std::size_t expected_size, const std::string& what) {
  const unsigned long long declared = ZSTD_getFrameContentSize(frame.data(), frame.size());
  if (declared == ZSTD_CONTENTSIZE_ERROR || declared == ZSTD_CONTENTSIZE_UNKNOWN || declared != expected_size) {
    throw StoreError(fmt::format("calibration store: {}: the stored document is damaged (its zstd frame {})", what,
                                 declared == ZSTD_CONTENTSIZE_ERROR
                                     ? std::string("is not a zstd frame")
                                     : fmt::format("does not hold {} bytes", expected_size)));
  }
  std::string text(expected_size, '\0');
  const std::size_t n = ZSTD_decompress(text.data(), text.size(), frame.data(), frame.size());
  if (ZSTD_isError(n) != 0 || n != expected_size) {
    throw StoreError(fmt::format("calibration store: {}: the stored document is damaged: {}", what,
                                 ZSTD_isError(n) != 0 ? ZSTD_getErrorName(n) : "short frame"));
  }
  return text;
}

}  // namespace timerig::calibration

#include "drivers/camera/jpeg_restart_cutter.hpp"

#include <algorithm>
#include <cstring>

namespace timerig::drivers::camera {

namespace {

constexpr std::uint8_t kSof0 = 0xC0;  // baseline
constexpr std::uint8_t kSof1 = 0xC1;  // extended sequential, Huffman
constexpr std::uint8_t kDht = 0xC4;
constexpr std::uint8_t kRst0 = 0xD0;
constexpr std::uint8_t kEoi = 0xD9;
constexpr std::uint8_t kSos = 0xDA;
constexpr std::uint8_t kDri = 0xDD;

int be16(const std::uint8_t* p) { return (p[0] << 8) | p[1]; }

void put_be16(std::uint8_t* p, int v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v & 0xFF);
}

/// What the markers before the scan say.
struct Header {
  std::size_t sof_dims = 0;    ///< offset of the frame header's height (the width follows)
  std::size_t scan_start = 0;  ///< offset of the first entropy-coded byte
  int width = 0;
  int height = 0;
  int mcu_width = 0;
  int mcu_height = 0;
  int restart_interval = 0;
};

/// Reads SOI .. SOS; nullopt for anything but a single interleaved baseline/extended Huffman scan.
std::optional<Header> read_header(const std::uint8_t* p, std::size_t n) {
  Header h;
  int components = 0;
  bool have_sof = false;
  std::size_t pos = 2;  // after SOI (checked by the caller)
  while (true) {
    if (pos + 4 > n || p[pos] != 0xFF) {
      return std::nullopt;
    }
    while (pos < n && p[pos] == 0xFF) {
      ++pos;  // fill bytes may precede any marker
    }
    if (pos + 3 > n) {
      return std::nullopt;
    }
    const std::uint8_t marker = p[pos++];
    const auto length = static_cast<std::size_t>(be16(p + pos));
    if (length < 2 || pos + length > n) {
      return std::nullopt;
    }
    const std::uint8_t* seg = p + pos + 2;
    if (marker == kSof0 || marker == kSof1) {
      if (have_sof || length < 8) {
        return std::nullopt;
      }
      components = seg[5];
      if (seg[0] != 8 || components < 1 || components > 4 || length != 8 + 3 * static_cast<std::size_t>(components)) {
        return std::nullopt;
      }
      h.sof_dims = pos + 3;
      h.height = be16(seg + 1);
      h.width = be16(seg + 3);
      int h_max = 1;
      int v_max = 1;
      for (int c = 0; c < components; ++c) {
        const std::uint8_t factors = seg[6 + 3 * c + 1];
        h_max = std::max(h_max, factors >> 4);
        v_max = std::max(v_max, factors & 0x0F);
      }
      // A single-component scan is not interleaved: its MCU is one block whatever the factors say.
      h.mcu_width = components == 1 ? 8 : 8 * h_max;
      h.mcu_height = components == 1 ? 8 : 8 * v_max;
      have_sof = true;
    } else if ((marker >= 0xC2 && marker <= 0xCF && marker != kDht) || (marker >= kRst0 && marker <= kEoi)) {
      return std::nullopt;  // progressive, lossless, arithmetic, hierarchical; or a marker out of place
    } else if (marker == kDri) {
      if (length != 4) {
        return std::nullopt;
      }
      h.restart_interval = be16(seg);
    } else if (marker == kSos) {
      if (!have_sof || length < 3 || seg[0] != components) {
        return std::nullopt;  // a scan of some components only: the frame has several scans
      }
      h.scan_start = pos + length;
      return h;
    }
    pos += length;
  }
}

// Cutting pays for the byte scan and the copy only when it leaves most of the entropy decoding out.
constexpr int kMaxKeptPercent = 60;

}  // namespace

std::optional<JpegCut> JpegRestartCutter::cut(const std::uint8_t* jpeg, std::size_t size, int width, int height,
                                              const cv::Rect& region) {
  const auto header = read_header(jpeg, size);
  if (!header || header->width != width || header->height != height || header->restart_interval == 0 ||
      header->width == 0 || header->height == 0) {
    return std::nullopt;
  }
  const Header& h = *header;
  const int mcus_per_row = (h.width + h.mcu_width - 1) / h.mcu_width;
  const int mcu_rows = (h.height + h.mcu_height - 1) / h.mcu_height;
  if (mcus_per_row % h.restart_interval != 0) {
    return std::nullopt;  // intervals straddle MCU rows
  }
  const int per_row = mcus_per_row / h.restart_interval;
  const int interval_width = h.restart_interval * h.mcu_width;
  const int first_col = region.x / interval_width;
  const int last_col = (region.x + region.width - 1) / interval_width;
  const int first_row = region.y / h.mcu_height;
  const int last_row = (region.y + region.height - 1) / h.mcu_height;
  const long kept = static_cast<long>(last_col - first_col + 1) * (last_row - first_row + 1);
  if (kept * 100 > static_cast<long>(per_row) * mcu_rows * kMaxKeptPercent) {
    return std::nullopt;
  }

  // Every interval up to the region's last one: its first byte, and where its marker begins.
  const std::size_t needed =
      static_cast<std::size_t>(last_row) * static_cast<std::size_t>(per_row) + static_cast<std::size_t>(last_col) + 1;
  starts_.assign(1, h.scan_start);
  ends_.clear();
  std::size_t pos = h.scan_start;
  while (ends_.size() < needed) {
    const void* hit = std::memchr(jpeg + pos, 0xFF, size - pos);
    if (hit == nullptr) {
      return std::nullopt;
    }
    pos = static_cast<std::size_t>(static_cast<const std::uint8_t*>(hit) - jpeg);
    if (pos + 1 >= size) {
      return std::nullopt;
    }
    const std::uint8_t next = jpeg[pos + 1];
    if (next == 0x00 || next == 0xFF) {
      pos += next == 0x00 ? 2 : 1;  // a stuffed data byte, or a fill byte before a marker
      continue;
    }
    if (next >= kRst0 && next <= kRst0 + 7) {
      if (next - kRst0 != static_cast<int>(ends_.size() % 8)) {
        return std::nullopt;  // a marker lost or out of order: let the full decode report it
      }
      ends_.push_back(pos);
      starts_.push_back(pos + 2);
      pos += 2;
      continue;
    }
    ends_.push_back(pos);  // the marker that ends the scan
    if (ends_.size() < needed) {
      return std::nullopt;  // fewer intervals than the frame's size says
    }
  }

  // The header, with the cut's size; the intervals in order, renumbered; end of image.
  const int x0 = first_col * interval_width;
  const int y0 = first_row * h.mcu_height;
  const int cut_width = std::min(h.width, (last_col + 1) * interval_width) - x0;
  const int cut_height = std::min(h.height, (last_row + 1) * h.mcu_height) - y0;
  out_.assign(jpeg, jpeg + h.scan_start);
  put_be16(out_.data() + h.sof_dims, cut_height);
  put_be16(out_.data() + h.sof_dims + 2, cut_width);
  int written = 0;
  for (int row = first_row; row <= last_row; ++row) {
    for (int col = first_col; col <= last_col; ++col) {
      if (written > 0) {
        out_.push_back(0xFF);
        out_.push_back(static_cast<std::uint8_t>(kRst0 + (written - 1) % 8));
      }
      const auto k = static_cast<std::size_t>(row) * static_cast<std::size_t>(per_row) + static_cast<std::size_t>(col);
      out_.insert(out_.end(), jpeg + starts_[k], jpeg + ends_[k]);
      ++written;
    }
  }
  out_.push_back(0xFF);
  out_.push_back(kEoi);
  return JpegCut{out_.data(), out_.size(), cut_width, cut_height,
                 cv::Rect(region.x - x0, region.y - y0, region.width, region.height)};
}

}  // namespace timerig::drivers::camera

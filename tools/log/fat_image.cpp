// SPDX-License-Identifier: BSD-3-Clause
#include "fat_image.h"

#include <cstring>
#include <stdexcept>

namespace quadlog {
namespace {
uint16_t u16(const uint8_t* p) { return (uint16_t)(p[0] | (p[1] << 8)); }
uint32_t u32(const uint8_t* p) { return u16(p) | ((uint32_t)u16(p + 2) << 16); }
[[noreturn]] void fail(const std::string& why) { throw std::runtime_error(why); }
}  // namespace

FatImage::FatImage(std::vector<uint8_t> bytes) : img_(std::move(bytes)) {
  auto at = [&](size_t off, size_t n) {
    if (off + n > img_.size()) fail("card image truncated (offset " + std::to_string(off) + ")");
    return img_.data() + off;
  };
  const uint8_t* b = at(0, 512);
  if (u16(b + 510) != 0xAA55) fail("no boot sector or MBR signature in block 0");
  if (!std::memcmp(b + 3, "EXFAT   ", 8)) fail("exFAT volume: not supported (format the card FAT32)");
  bool bpb = (b[0] == 0xEB || b[0] == 0xE9) && u16(b + 11) == 512;
  if (!bpb) {
    for (int i = 0; i < 4 && !volume_; ++i) {
      const uint8_t* p = b + 446 + 16 * i;
      if (p[4] != 0 && u32(p + 8) != 0) volume_ = (size_t)u32(p + 8) * 512;
    }
    if (!volume_) fail("no partition and no FAT boot sector");
    b = at(volume_, 512);
    if (!std::memcmp(b + 3, "EXFAT   ", 8)) fail("exFAT volume: not supported (format the card FAT32)");
    if (u16(b + 510) != 0xAA55 || u16(b + 11) != 512) fail("partition holds no FAT boot sector");
  }
  const uint32_t spc = b[13], reserved = u16(b + 14), fats = b[16];
  root_entries_ = u16(b + 17);
  const uint32_t total = u16(b + 19) ? u16(b + 19) : u32(b + 32);
  const uint32_t fat_blocks = u16(b + 22) ? u16(b + 22) : u32(b + 36);
  if (!spc || !reserved || !fats || !fat_blocks || !total) fail("bad FAT geometry");
  const uint32_t root_blocks = (root_entries_ * 32 + 511) / 512;
  const uint32_t meta = reserved + fats * fat_blocks + root_blocks;
  if (meta >= total) fail("bad FAT geometry");
  clusters_ = (total - meta) / spc;
  if (clusters_ < 4085) fail("FAT12 volume: not supported");
  fat32_ = clusters_ >= 65525;
  cluster_bytes_ = spc * 512;
  fat_ = volume_ + (size_t)reserved * 512;
  root_ = fat_ + (size_t)fats * fat_blocks * 512;
  data_ = root_ + (size_t)root_blocks * 512;
  root_cluster_ = fat32_ ? u32(b + 44) : 0;

  std::vector<uint8_t> dir;
  if (fat32_) {
    uint32_t c = root_cluster_;
    for (uint32_t hops = 0; c >= 2 && c < clusters_ + 2 && hops <= clusters_; ++hops) {
      const uint8_t* p = at(cluster_offset(c), cluster_bytes_);
      dir.insert(dir.end(), p, p + cluster_bytes_);
      c = next_cluster(c);
    }
  } else {
    const uint8_t* p = at(root_, root_blocks * 512);
    dir.assign(p, p + root_blocks * 512);
  }
  for (size_t off = 0; off + 32 <= dir.size(); off += 32) {
    const uint8_t* e = dir.data() + off;
    if (e[0] == 0x00) break;
    if (e[0] == 0xE5 || e[11] == 0x0F || (e[11] & 0x18)) continue;  // deleted, long name, volume, directory
    std::string base(reinterpret_cast<const char*>(e), 8), ext(reinterpret_cast<const char*>(e + 8), 3);
    while (!base.empty() && base.back() == ' ') base.pop_back();
    while (!ext.empty() && ext.back() == ' ') ext.pop_back();
    FatFile f;
    f.name = base;
    if (!ext.empty()) {
      f.name += ".";
      f.name += ext;
    }
    f.size = u32(e + 28);
    f.first_cluster = ((uint32_t)u16(e + 20) << 16 & (fat32_ ? 0xFFFFFFFFu : 0)) | u16(e + 26);
    files_.push_back(f);
  }
}

size_t FatImage::cluster_offset(uint32_t c) const { return data_ + (size_t)(c - 2) * cluster_bytes_; }

uint32_t FatImage::next_cluster(uint32_t c) const {
  size_t off = fat_ + (size_t)c * (fat32_ ? 4 : 2);
  if (off + 4 > img_.size()) return 0;
  return fat32_ ? (u32(img_.data() + off) & 0x0FFFFFFF) : u16(img_.data() + off);
}

std::vector<uint8_t> FatImage::read(const FatFile& f) const {
  std::vector<uint8_t> out;
  out.reserve(f.size);
  uint32_t c = f.first_cluster;
  const uint32_t eoc = fat32_ ? 0x0FFFFFF8 : 0xFFF8;
  while (out.size() < f.size) {
    if (c < 2 || c >= clusters_ + 2) fail(f.name + ": broken cluster chain at cluster " + std::to_string(c));
    size_t off = cluster_offset(c);
    size_t n = std::min<size_t>(cluster_bytes_, f.size - out.size());
    if (off + n > img_.size()) fail(f.name + ": cluster beyond the image");
    out.insert(out.end(), img_.begin() + (std::ptrdiff_t)off, img_.begin() + (std::ptrdiff_t)(off + n));
    if (out.size() < f.size) {
      c = next_cluster(c);
      if (c >= eoc) fail(f.name + ": cluster chain shorter than the file size");
    }
  }
  return out;
}

}  // namespace quadlog

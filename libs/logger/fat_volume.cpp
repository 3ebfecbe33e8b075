// SPDX-License-Identifier: BSD-3-Clause
#include "fat_volume.h"

#include <string.h>

#include "hal/progmem.h"

namespace logger {
namespace {
constexpr uint16_t kBlock = SdSpiCard::kBlockBytes;
constexpr uint32_t kFat32Mask = 0x0FFFFFFFUL;
constexpr uint8_t kEntryBytes = 32;
constexpr uint8_t kAttrLongName = 0x0F, kAttrArchive = 0x20, kAttrVolume = 0x08;
constexpr uint16_t kDate1980_01_01 = (0 << 9) | (1 << 5) | 1;  // no clock on board: the FAT epoch

inline uint16_t rd16(const uint8_t* p) { return (uint16_t)(p[0] | (p[1] << 8)); }
inline uint32_t rd32(const uint8_t* p) { return (uint32_t)rd16(p) | ((uint32_t)rd16(p + 2) << 16); }
inline void wr16(uint8_t* p, uint16_t v) {
  p[0] = (uint8_t)v;
  p[1] = (uint8_t)(v >> 8);
}
inline void wr32(uint8_t* p, uint32_t v) {
  wr16(p, (uint16_t)v);
  wr16(p + 2, (uint16_t)(v >> 16));
}

bool is_exfat(const uint8_t* s) { return memcmp_P(s + 3, PSTR("EXFAT   "), 8) == 0; }

// A boot sector with a BPB: a jump, 512-byte sectors, a power-of-two cluster, reserved sectors, FATs.
bool is_bpb(const uint8_t* s) {
  uint8_t spc = s[13];
  return (s[0] == 0xEB || s[0] == 0xE9) && rd16(s + 11) == kBlock && spc != 0 && (spc & (spc - 1)) == 0 &&
         rd16(s + 14) != 0 && s[16] != 0;
}

bool is_fat_partition(uint8_t type) {
  return type == 0x01 || type == 0x04 || type == 0x06 || type == 0x0E || type == 0x0B || type == 0x0C ||
         type == 0x07;  // 0x07: exFAT (or NTFS): read to name the refusal
}

// LOGnnnnn.BIN as a directory entry's 11 name bytes: nnnnn, or -1.
int32_t log_number(const uint8_t* e) {
  if (e[0] != 'L' || e[1] != 'O' || e[2] != 'G' || e[8] != 'B' || e[9] != 'I' || e[10] != 'N') return -1;
  int32_t n = 0;
  for (uint8_t i = 3; i < 8; ++i) {
    if (e[i] < '0' || e[i] > '9') return -1;
    n = n * 10 + (e[i] - '0');
  }
  return n;
}
}  // namespace

const char* fat_error_name(FatError e) {
  switch (e) {
    case FatError::kNone: return PSTR("ok");
    case FatError::kIo: return PSTR("card-io");
    case FatError::kNoFileSystem: return PSTR("no-fat-file-system");
    case FatError::kExfat: return PSTR("exfat-unsupported-format-fat32");
    case FatError::kFat12: return PSTR("fat12-unsupported");
    case FatError::kBadGeometry: return PSTR("bad-geometry");
    case FatError::kRootFull: return PSTR("root-directory-full");
    case FatError::kNoSpace: return PSTR("card-full");
    case FatError::kNamesUsed: return PSTR("log-names-used-up");
    case FatError::kTooSlow: return PSTR("too-slow");
  }
  return PSTR("?");
}

FatError FatVolume::mount(SdSpiCard& card, uint8_t* s) {
  type_ = FatType::kNone;
  volume_start_ = 0;
  if (card.read_block(0, s) != SdError::kNone) return FatError::kIo;
  if (rd16(s + 510) != 0xAA55) return FatError::kNoFileSystem;
  if (is_exfat(s)) return FatError::kExfat;
  if (!is_bpb(s)) {  // an MBR: the first FAT partition
    uint32_t lba = 0;
    for (uint8_t i = 0; i < 4 && !lba; ++i) {
      const uint8_t* p = s + 446 + 16 * i;
      if (is_fat_partition(p[4])) lba = rd32(p + 8);
    }
    if (!lba) return FatError::kNoFileSystem;
    volume_start_ = lba;
    if (card.read_block(lba, s) != SdError::kNone) return FatError::kIo;
    if (rd16(s + 510) != 0xAA55) return FatError::kNoFileSystem;
    if (is_exfat(s)) return FatError::kExfat;
    if (!is_bpb(s)) return FatError::kNoFileSystem;
  }
  blocks_per_cluster_ = s[13];
  const uint16_t reserved = rd16(s + 14);
  fat_count_ = s[16];
  const uint16_t root_entries = rd16(s + 17);
  const uint32_t total = rd16(s + 19) ? rd16(s + 19) : rd32(s + 32);
  fat_blocks_ = rd16(s + 22) ? rd16(s + 22) : rd32(s + 36);
  if (!fat_blocks_ || !total) return FatError::kBadGeometry;
  root_blocks_ = (uint16_t)(((uint32_t)root_entries * kEntryBytes + kBlock - 1) / kBlock);
  const uint32_t meta = reserved + (uint32_t)fat_count_ * fat_blocks_ + root_blocks_;
  if (meta >= total) return FatError::kBadGeometry;
  clusters_ = (total - meta) / blocks_per_cluster_;
  fat_start_ = volume_start_ + reserved;
  root_start_ = fat_start_ + (uint32_t)fat_count_ * fat_blocks_;
  data_start_ = root_start_ + root_blocks_;
  fat_writes_ = fat_count_;
  if (clusters_ < 4085) return FatError::kFat12;
  if (clusters_ < 65525) {
    type_ = FatType::kFat16;
    root_cluster_ = 0;
    fsinfo_block_ = 0;
  } else {
    type_ = FatType::kFat32;
    root_cluster_ = rd32(s + 44);
    fsinfo_block_ = rd16(s + 48);
    if (fsinfo_block_ == 0xFFFF) fsinfo_block_ = 0;
    const uint8_t ext_flags = s[40];
    if (ext_flags & 0x80) {  // mirroring off: only the active FAT (bits 0-3) is used (fatgen103)
      const uint8_t active = ext_flags & 0x0F;
      if (active >= fat_count_) return FatError::kBadGeometry;
      fat_start_ += active * fat_blocks_;
      fat_writes_ = 1;
    }
  }
  // The FAT must hold an entry for every cluster.
  if ((uint32_t)(clusters_ + 2) > fat_blocks_ * (uint32_t)entries_per_sector()) return FatError::kBadGeometry;
  return FatError::kNone;
}

uint32_t FatVolume::fat_entry(const uint8_t* sector, uint16_t index) const {
  if (type_ == FatType::kFat32) return rd32(sector + 4 * index) & kFat32Mask;
  return rd16(sector + 2 * index);
}

void FatVolume::set_fat_entry(uint8_t* sector, uint16_t index, uint32_t value) const {
  if (type_ == FatType::kFat32) {
    uint8_t* p = sector + 4 * index;
    wr32(p, (rd32(p) & ~kFat32Mask) | (value & kFat32Mask));  // the top 4 bits are reserved: kept
  } else {
    wr16(sector + 2 * index, (uint16_t)value);
  }
}

void FatVolume::link_entries(uint8_t* sector, uint16_t first, uint16_t last, uint32_t next) const {
  if (type_ == FatType::kFat32) {
    uint8_t* p = sector + 4 * first;
    for (uint16_t i = first; i <= last; ++i, ++next, p += 4) {
      p[0] = (uint8_t)next;
      p[1] = (uint8_t)(next >> 8);
      p[2] = (uint8_t)(next >> 16);
      p[3] = (uint8_t)((p[3] & 0xF0) | ((uint8_t)(next >> 24) & 0x0F));  // the top 4 bits are reserved: kept
    }
  } else {
    uint8_t* p = sector + 2 * first;
    for (uint16_t i = first; i <= last; ++i, ++next, p += 2) wr16(p, (uint16_t)next);
  }
}

FatError FatVolume::read_fat_entry(SdSpiCard& card, uint8_t* scratch, uint32_t cluster, uint32_t& value) {
  if (card.read_block(fat_start_ + cluster / entries_per_sector(), scratch) != SdError::kNone) return FatError::kIo;
  value = fat_entry(scratch, (uint16_t)(cluster % entries_per_sector()));
  return FatError::kNone;
}

void FreeRunSearch::feed(const uint8_t* sector, bool fat32, uint32_t base, uint16_t first, uint16_t end) {
  // The entry loops count in 16 bits over a pointer; the 32-bit run arithmetic runs once a run.
  const uint8_t step = fat32 ? 4 : 2;
  const uint8_t* p = sector + first * step;
  uint16_t i = first;
  while (i < end && !done()) {
    const uint16_t free_from = i;
    if (fat32) {
      for (; i < end && !(p[0] | p[1] | p[2] | (p[3] & 0x0F)); ++i) p += 4;
    } else {
      for (; i < end && !(p[0] | p[1]); ++i) p += 2;
    }
    if (i != free_from) {
      if (!run_length) run_start = base + free_from;
      run_length += (uint16_t)(i - free_from);
      if (run_length > best_length) {
        best_start = run_start;
        best_length = run_length;
      }
    }
    if (i < end) {  // a used entry ends the run
      run_length = 0;
      ++i;
      p += step;
    }
  }
}

FatError FatVolume::create_contiguous(SdSpiCard& card, uint8_t* s, uint32_t want_blocks, uint32_t min_blocks,
                                      LogFile& out, const Deadline& deadline) {
  if (type_ == FatType::kNone) return FatError::kNoFileSystem;
  // 1. The root directory: the highest LOG number and the first free entry.
  int32_t highest = -1;
  uint32_t slot_block = 0;
  uint8_t slot_index = 0;
  bool have_slot = false, end = false;
  uint32_t cluster = root_cluster_;
  for (uint32_t hops = 0; !end && hops <= clusters_; ++hops) {
    if (deadline.passed()) return FatError::kTooSlow;
    const uint32_t first = type_ == FatType::kFat16 ? root_start_ : cluster_block(cluster);
    const uint16_t count = type_ == FatType::kFat16 ? root_blocks_ : blocks_per_cluster_;
    for (uint16_t b = 0; b < count && !end; ++b) {
      if (card.read_block(first + b, s) != SdError::kNone) return FatError::kIo;
      for (uint8_t i = 0; i < kBlock / kEntryBytes; ++i) {
        const uint8_t* e = s + i * kEntryBytes;
        if (e[0] == 0x00 || e[0] == 0xE5) {
          if (!have_slot) {
            have_slot = true;
            slot_block = first + b;
            slot_index = i;
          }
          if (e[0] == 0x00) {  // end of the directory: nothing after it is in use
            end = true;
            break;
          }
          continue;
        }
        if (e[11] == kAttrLongName || (e[11] & kAttrVolume)) continue;
        int32_t n = log_number(e);
        if (n > highest) highest = n;
      }
    }
    if (type_ == FatType::kFat16) break;
    uint32_t next;
    if (read_fat_entry(card, s, cluster, next) != FatError::kNone) return FatError::kIo;
    if (next < 2 || next >= 0x0FFFFFF8UL) break;
    cluster = next;
  }
  if (!have_slot) return FatError::kRootFull;
  if (highest >= 99999) return FatError::kNamesUsed;

  // 2. The FAT: the first free run of want clusters, else the longest.
  const uint32_t max_clusters = (0x800000UL - 1) / blocks_per_cluster_;  // file size below 4 GiB
  uint32_t want = (want_blocks + blocks_per_cluster_ - 1) / blocks_per_cluster_;
  uint32_t need = (min_blocks + blocks_per_cluster_ - 1) / blocks_per_cluster_;
  if (want > max_clusters) want = max_clusters;
  if (want == 0) want = 1;
  if (need == 0) need = 1;
  if (need > want) need = want;
  const uint16_t eps = entries_per_sector();
  const bool fat32 = type_ == FatType::kFat32;
  const uint32_t end_cluster = clusters_ + 2;
  FreeRunSearch search(want);
  for (uint32_t sector = 0, base = 0; base < end_cluster && !search.done(); ++sector, base += eps) {
    if (deadline.passed()) return FatError::kTooSlow;
    if (card.read_block(fat_start_ + sector, s) != SdError::kNone) return FatError::kIo;
    const uint32_t left = end_cluster - base;
    search.feed(s, fat32, base, base ? 0 : 2, left < eps ? (uint16_t)left : eps);
  }
  if (search.best_length < need) return FatError::kNoSpace;
  const uint32_t best_start = search.best_start;
  const uint32_t n = search.best_length < want ? search.best_length : want;
  const uint32_t last = best_start + n - 1;

  // 3. The chain in every FAT copy kept: FAT before directory, so a cut in between leaves lost
  //    clusters (fsck's mildest finding) and never a file over free clusters. Last sector first:
  //    what a cut or the deadline leaves written is a tail ending in end-of-chain. Each sector is
  //    read once from the FAT in use and written to every copy (mirroring, as Linux and SdFat do).
  const uint32_t eoc = fat32 ? 0x0FFFFFFFUL : 0xFFFFUL;
  const uint32_t first_sector = best_start / eps;
  for (uint32_t sector = last / eps + 1; sector-- > first_sector;) {
    if (deadline.passed()) return FatError::kTooSlow;
    const uint32_t base = sector * eps;
    const uint16_t lo = best_start > base ? (uint16_t)(best_start - base) : 0;
    const uint16_t hi = last - base < eps ? (uint16_t)(last - base) : (uint16_t)(eps - 1);  // inclusive
    if (card.read_block(fat_start_ + sector, s) != SdError::kNone) return FatError::kIo;
    link_entries(s, lo, hi, base + lo + 1);
    if (base + hi == last) set_fat_entry(s, hi, eoc);
    for (uint8_t copy = 0; copy < fat_writes_; ++copy) {
      if (card.write_block(fat_start_ + copy * fat_blocks_ + sector, s) != SdError::kNone) return FatError::kIo;
    }
  }
  if (fsinfo_block_) {
    const uint32_t block = volume_start_ + fsinfo_block_;
    if (card.read_block(block, s) != SdError::kNone) return FatError::kIo;
    if (rd32(s) == 0x41615252UL && rd32(s + 484) == 0x61417272UL) {
      uint32_t free_count = rd32(s + 488);
      if (free_count != 0xFFFFFFFFUL) wr32(s + 488, free_count >= n ? free_count - n : 0);
      wr32(s + 492, last + 1 < clusters_ + 2 ? last + 1 : 2);
      if (card.write_block(block, s) != SdError::kNone) return FatError::kIo;
    }
  }

  // 4. The directory entry, size = the whole run.
  const uint32_t number = (uint32_t)(highest + 1);
  if (card.read_block(slot_block, s) != SdError::kNone) return FatError::kIo;
  uint8_t* e = s + slot_index * kEntryBytes;
  memset(e, 0, kEntryBytes);
  memcpy_P(e, PSTR("LOG00000BIN"), 11);
  uint32_t v = number;
  for (uint8_t i = 7; i >= 3; --i) {
    e[i] = (uint8_t)('0' + v % 10);
    v /= 10;
  }
  e[11] = kAttrArchive;
  wr16(e + 16, kDate1980_01_01);
  wr16(e + 18, kDate1980_01_01);
  wr16(e + 20, (uint16_t)(best_start >> 16));
  wr16(e + 24, kDate1980_01_01);
  wr16(e + 26, (uint16_t)best_start);
  const uint32_t blocks = n * blocks_per_cluster_;
  wr32(e + 28, blocks * kBlock);
  if (card.write_block(slot_block, s) != SdError::kNone) return FatError::kIo;
  out.number = number;
  out.first_block = cluster_block(best_start);
  out.block_count = blocks;
  return FatError::kNone;
}

}  // namespace logger

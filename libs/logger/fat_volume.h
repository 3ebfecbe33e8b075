// SPDX-License-Identifier: BSD-3-Clause
// fat_volume.h - just enough FAT16/FAT32 to create one contiguous, pre-allocated log file (what
// SdFat's createContiguous does), following Microsoft's FAT specification (fatgen103):
// the FAT type comes from the count of data clusters (< 4085 FAT12, < 65525 FAT16, else FAT32),
// never from the BPB's type string. The card may carry an MBR (first FAT partition) or the file
// system straight from block 0 ("superfloppy"). exFAT (64 GB cards and up) and FAT12 are
// refused with a named reason.
//
// create_contiguous() finds the first free run of clusters long enough (the longest one if none
// is), links it as one chain in every FAT copy, updates the FAT32 FSInfo free count, and writes
// the 8.3 entry LOGnnnnn.BIN (next number after the highest present) into the root directory
// with the file size set to the whole run: every later write is a raw block write inside the
// file, so the volume stays consistent for a PC (fsck clean) at any instant.
//
// The work is one pass over the FAT, a sector at a time, and a chain over the run's FAT
// sectors: on the AVR the per-entry cost is what counts (a 32 MiB file in 512-byte clusters is
// 65,536 entries, docs/logging.md), so the inner loops walk a sector with a pointer and 16-bit
// indices, no 32-bit division per entry. A deadline bounds the whole call: a card or a format
// too slow for it ends in kTooSlow, never in a boot that waits on.
#pragma once

#include <stdint.h>

#include "sd_spi_card.h"

namespace logger {

enum class FatError : uint8_t {
  kNone = 0,
  kIo,            // the card failed a read or a write
  kNoFileSystem,  // no boot sector signature, no FAT partition
  kExfat,         // exFAT: not supported (format the card FAT32)
  kFat12,         // too small a volume
  kBadGeometry,   // sector size other than 512, zero fields
  kRootFull,      // no free root directory entry
  kNoSpace,       // no free run of the minimum size
  kNamesUsed,     // LOG99999.BIN exists
  kTooSlow,       // the deadline passed (a slow card, or tiny clusters): no file made
};
const char* fat_error_name(FatError e);

enum class FatType : uint8_t { kNone, kFat16, kFat32 };

struct LogFile {
  uint32_t number;       // nnnnn of LOGnnnnn.BIN
  uint32_t first_block;  // card block of the first byte
  uint32_t block_count;  // blocks allocated (the file's size / 512)
};

// A blocking call's time budget, read off the caller's clock.
struct Deadline {
  MicrosClock clock;  // null: no deadline
  uint32_t start_us;
  uint32_t budget_us;
  bool passed() const { return clock && (uint32_t)(clock() - start_us) > budget_us; }
};

// The first run of `want` free clusters, else the longest, fed one FAT sector at a time (the
// scan of create_contiguous, public for its tests).
struct FreeRunSearch {
  uint32_t want;
  uint32_t run_start;
  uint32_t run_length;
  uint32_t best_start;
  uint32_t best_length;
  explicit FreeRunSearch(uint32_t want_clusters)
      : want(want_clusters), run_start(0), run_length(0), best_start(0), best_length(0) {}
  bool done() const { return best_length >= want; }
  // Entries first..end-1 of a FAT sector whose entry 0 is cluster `base` (FAT32: the top 4
  // bits are reserved, an entry is free when the low 28 are zero). Stops once done().
  void feed(const uint8_t* sector, bool fat32, uint32_t base, uint16_t first, uint16_t end);
};

class FatVolume {
 public:
  // scratch: one 512-byte buffer, only used during the call.
  FatError mount(SdSpiCard& card, uint8_t* scratch);
  FatType type() const { return type_; }
  uint32_t cluster_count() const { return clusters_; }
  uint16_t blocks_per_cluster() const { return blocks_per_cluster_; }

  // Wants want_blocks, takes at least min_blocks (rounded up to whole clusters, capped below 4 GiB).
  // Past the deadline it stops at the next FAT sector: in the directory walk and the scan the
  // card is untouched; in the chain (written last sector first) what was written is a chain no
  // directory entry points at (lost clusters for fsck, never a broken file).
  FatError create_contiguous(SdSpiCard& card, uint8_t* scratch, uint32_t want_blocks, uint32_t min_blocks, LogFile& out,
                             const Deadline& deadline = Deadline());

 private:
  uint32_t fat_entry(const uint8_t* sector, uint16_t index) const;
  void set_fat_entry(uint8_t* sector, uint16_t index, uint32_t value) const;
  // Entries first..last (inclusive) of a FAT sector as a chain: entry i points at `next` + i - first.
  void link_entries(uint8_t* sector, uint16_t first, uint16_t last, uint32_t next) const;
  uint16_t entries_per_sector() const { return type_ == FatType::kFat32 ? 128 : 256; }
  uint32_t cluster_block(uint32_t cluster) const { return data_start_ + (cluster - 2) * blocks_per_cluster_; }
  FatError read_fat_entry(SdSpiCard& card, uint8_t* scratch, uint32_t cluster, uint32_t& value);

  FatType type_ = FatType::kNone;
  uint32_t volume_start_ = 0;
  uint32_t fat_start_ = 0;
  uint32_t fat_blocks_ = 0;
  uint8_t fat_count_ = 0;
  uint8_t fat_writes_ = 0;     // copies kept up to date: all (mirrored), or the active one (FAT32)
  uint32_t root_start_ = 0;    // FAT16: the fixed root directory's first block
  uint16_t root_blocks_ = 0;   // FAT16
  uint32_t root_cluster_ = 0;  // FAT32
  uint32_t data_start_ = 0;
  uint32_t clusters_ = 0;  // data clusters: 2 .. clusters_ + 1
  uint16_t blocks_per_cluster_ = 0;
  uint16_t fsinfo_block_ = 0;  // FAT32, relative to the volume; 0: none
};

}  // namespace logger

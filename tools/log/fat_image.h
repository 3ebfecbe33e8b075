// SPDX-License-Identifier: BSD-3-Clause
// fat_image.h - the files of a card image's root directory (FAT16/FAT32, MBR or superfloppy),
// read on the host for `quad-log extract`. Independent of libs/logger's writer on purpose: the
// tests check one against the other (and both against dosfstools and mtools).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace quadlog {

struct FatFile {
  std::string name;  // 8.3, e.g. LOG00003.BIN
  uint32_t size = 0;
  uint32_t first_cluster = 0;
};

class FatImage {
 public:
  // Throws std::runtime_error with a one-line reason (no file system, exFAT, FAT12, ...).
  explicit FatImage(std::vector<uint8_t> bytes);
  std::string type() const { return fat32_ ? "FAT32" : "FAT16"; }
  const std::vector<FatFile>& root_files() const { return files_; }
  // The file's bytes along its cluster chain; throws on a broken chain.
  std::vector<uint8_t> read(const FatFile& file) const;

 private:
  uint32_t next_cluster(uint32_t c) const;
  size_t cluster_offset(uint32_t c) const;

  std::vector<uint8_t> img_;
  bool fat32_ = false;
  size_t volume_ = 0, fat_ = 0, root_ = 0, data_ = 0;
  uint32_t root_entries_ = 0, root_cluster_ = 0, clusters_ = 0, cluster_bytes_ = 0;
  std::vector<FatFile> files_;
};

}  // namespace quadlog

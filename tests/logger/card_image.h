// SPDX-License-Identifier: BSD-3-Clause
// card_image.h - card images for the logger tests: made by mkfs.vfat, checked by fsck.vfat -n,
// files put in and taken out with mtools, in a temporary directory per test process.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace test_support {

std::string temp_dir();  // created once per process, removed at exit
// Runs a shell command, returns its exit status; output into *output when given.
int run(const std::string& command, std::string* output = nullptr);

struct Image {
  std::string path;
  std::string mtools_target;  // path for mtools (with @@offset for a partitioned image)
};
// fat: 16 or 32; size in MiB; mbr: a partition table with the volume at block 2048.
Image make_image(const std::string& name, int fat, int size_mib, int sectors_per_cluster, bool mbr = false);
bool fsck_clean(const Image& image, std::string* report = nullptr);
std::vector<uint8_t> mcopy_out(const Image& image, const std::string& file);  // empty on failure
void mcopy_in(const Image& image, const std::string& name, size_t bytes);
// Files NAME0..NAME<count-1>.DAT of `bytes` each, in one mcopy call.
void mcopy_in_many(const Image& image, const std::string& stem, int count, size_t bytes);
void mdel(const Image& image, const std::string& names);  // one or more, space separated
uint64_t free_bytes(const Image& image);                  // as mdir reports it

}  // namespace test_support

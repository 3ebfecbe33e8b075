// SPDX-License-Identifier: BSD-3-Clause
#include "card_image.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace test_support {
namespace fs = std::filesystem;

namespace {
struct TempDir {
  std::string path;
  TempDir() {
    path = (fs::temp_directory_path() / ("quad_logger_test_" + std::to_string(getpid()))).string();
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};
}  // namespace

std::string temp_dir() {
  static TempDir dir;
  return dir.path;
}

int run(const std::string& command, std::string* output) {
  std::string cmd = command + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  char buf[512];
  std::string out;
  while (fgets(buf, sizeof buf, p)) out += buf;
  int status = pclose(p);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

Image make_image(const std::string& name, int fat, int size_mib, int sectors_per_cluster, bool mbr) {
  Image img;
  img.path = temp_dir() + "/" + name + ".img";
  fs::remove(img.path);
  const long blocks = (long)size_mib * 2048;
  {
    std::ofstream f(img.path, std::ios::binary);
    f.seekp(blocks * 512 - 1);
    f.put(0);
  }
  std::string cmd = std::string(QUAD_MKFS_VFAT) + " -F " + std::to_string(fat) + " -s " +
                    std::to_string(sectors_per_cluster) + " -n QUADLOG ";
  if (mbr) {
    // The partition table first (one FAT32-LBA partition from block 2048), then the volume.
    std::fstream f(img.path, std::ios::binary | std::ios::in | std::ios::out);
    uint8_t e[16] = {0x00, 0, 0, 0, (uint8_t)(fat == 32 ? 0x0C : 0x0E), 0, 0, 0};
    uint32_t start = 2048, count = (uint32_t)(blocks - 2048);
    for (int i = 0; i < 4; ++i) {
      e[8 + i] = (uint8_t)(start >> (8 * i));
      e[12 + i] = (uint8_t)(count >> (8 * i));
    }
    f.seekp(446);
    f.write(reinterpret_cast<const char*>(e), 16);
    f.seekp(510);
    f.put((char)0x55);
    f.put((char)0xAA);
    cmd += "--offset 2048 -h 2048 " + img.path + " " + std::to_string((blocks - 2048) / 2);
    img.mtools_target = img.path + "@@1M";
  } else {
    cmd += img.path;
    img.mtools_target = img.path;
  }
  std::string out;
  if (run(cmd, &out) != 0) throw std::runtime_error("mkfs.vfat failed: " + cmd + "\n" + out);
  return img;
}

bool fsck_clean(const Image& image, std::string* report) {
  std::string out;
  std::string target = image.path;
  int rc;
  if (image.mtools_target != image.path) {
    // fsck.vfat has no offset option: check a copy of the partition.
    std::string part = image.path + ".part";
    run("dd if=" + image.path + " of=" + part + " bs=512 skip=2048 status=none");
    rc = run(std::string(QUAD_FSCK_VFAT) + " -n " + part, &out);
    fs::remove(part);
  } else {
    rc = run(std::string(QUAD_FSCK_VFAT) + " -n " + target, &out);
  }
  if (report) *report = out;
  return rc == 0;
}

std::vector<uint8_t> mcopy_out(const Image& image, const std::string& file) {
  std::string out_path = temp_dir() + "/mcopy_" + file;
  fs::remove(out_path);
  if (run("MTOOLS_SKIP_CHECK=1 " + std::string(QUAD_MCOPY) + " -n -i " + image.mtools_target + " ::" + file + " " +
          out_path) != 0) {
    return {};
  }
  std::ifstream in(out_path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

namespace {
std::string filled_file(const std::string& name, size_t bytes) {
  std::string path = temp_dir() + "/" + name;
  std::ofstream f(path, std::ios::binary);
  std::string chunk(4096, 'x');
  for (size_t n = 0; n < bytes; n += chunk.size())
    f.write(chunk.data(), (std::streamsize)std::min(chunk.size(), bytes - n));
  return path;
}
void mcopy_paths(const Image& image, const std::string& paths) {
  std::string out;
  if (run("MTOOLS_SKIP_CHECK=1 " + std::string(QUAD_MCOPY) + " -i " + image.mtools_target + " " + paths + " ::",
          &out) != 0) {
    throw std::runtime_error("mcopy failed: " + out);
  }
}
}  // namespace

void mcopy_in(const Image& image, const std::string& name, size_t bytes) {
  mcopy_paths(image, filled_file(name, bytes));
}

void mcopy_in_many(const Image& image, const std::string& stem, int count, size_t bytes) {
  std::string paths;
  for (int i = 0; i < count; ++i) paths += " " + filled_file(stem + std::to_string(i) + ".DAT", bytes);
  mcopy_paths(image, paths);
}

uint64_t free_bytes(const Image& image) {
  std::string out;
  run("MTOOLS_SKIP_CHECK=1 mdir -i " + image.mtools_target + " ::", &out);
  size_t at = out.find(" bytes free");
  if (at == std::string::npos) throw std::runtime_error("mdir: no free count in " + out);
  size_t begin = out.rfind('\n', at);
  std::string digits;
  for (size_t i = begin == std::string::npos ? 0 : begin; i < at; ++i) {
    if (out[i] >= '0' && out[i] <= '9') digits += out[i];
  }
  return std::stoull(digits);
}

void mdel(const Image& image, const std::string& name) {
  std::string out;
  std::string targets;
  std::stringstream names(name);
  for (std::string n; names >> n;) targets += " ::" + n;
  if (run("MTOOLS_SKIP_CHECK=1 " + std::string(QUAD_MDEL) + " -i " + image.mtools_target + targets, &out) != 0) {
    throw std::runtime_error("mdel failed: " + out);
  }
}

}  // namespace test_support

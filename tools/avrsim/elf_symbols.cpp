// SPDX-License-Identifier: BSD-3-Clause
#include "elf_symbols.h"

#include <fcntl.h>
#include <gelf.h>
#include <libelf.h>
#include <unistd.h>

namespace avrsim {

bool read_elf_symbols(const std::string& path, std::map<std::string, ElfSymbol>* out, std::string* error) {
  if (elf_version(EV_CURRENT) == EV_NONE) {
    *error = "libelf initialisation failed";
    return false;
  }
  int fd = open(path.c_str(), O_RDONLY);
  if (fd < 0) {
    *error = "cannot open " + path;
    return false;
  }
  Elf* elf = elf_begin(fd, ELF_C_READ, nullptr);
  Elf_Scn* scn = nullptr;
  while (elf && (scn = elf_nextscn(elf, scn)) != nullptr) {
    GElf_Shdr shdr;
    if (!gelf_getshdr(scn, &shdr) || shdr.sh_type != SHT_SYMTAB || shdr.sh_entsize == 0) continue;
    Elf_Data* data = elf_getdata(scn, nullptr);
    size_t n = shdr.sh_size / shdr.sh_entsize;
    for (size_t i = 0; i < n; ++i) {
      GElf_Sym sym;
      if (!gelf_getsym(data, (int)i, &sym)) continue;
      const char* name = elf_strptr(elf, shdr.sh_link, sym.st_name);
      if (!name || !*name) continue;
      (*out)[name] = ElfSymbol{(uint32_t)sym.st_value, (uint32_t)sym.st_size};
    }
  }
  if (elf) elf_end(elf);
  close(fd);
  return true;
}

}  // namespace avrsim

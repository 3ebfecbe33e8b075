// SPDX-License-Identifier: BSD-3-Clause
// elf_symbols.h - the symbol table of an AVR image (libelf), for tools that look into a running
// image: task tables, statistics, routine entry points. Names as in the ELF (local ones too);
// data-space symbols have values 0x800000 and up.
#pragma once

#include <stdint.h>

#include <map>
#include <string>

namespace avrsim {

struct ElfSymbol {
  uint32_t value = 0, size = 0;
};

// False and a one-line reason in *error when the file cannot be read.
bool read_elf_symbols(const std::string& path, std::map<std::string, ElfSymbol>* out, std::string* error);

}  // namespace avrsim

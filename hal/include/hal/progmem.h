// SPDX-License-Identifier: BSD-3-Clause
// progmem.h - constant strings kept in flash on the AVR (SRAM is 8 KiB), plain memory on the host.
#pragma once

#if defined(__AVR__)
#include <avr/pgmspace.h>
#else
#include <stdint.h>
#include <string.h>
#ifndef PROGMEM
#define PROGMEM
#endif
#ifndef PSTR
#define PSTR(s) (s)
#endif
#ifndef pgm_read_byte
#define pgm_read_byte(p) (*(const uint8_t*)(p))
#endif
#ifndef pgm_read_word
#define pgm_read_word(p) (*(const uint16_t*)(p))
#endif
#ifndef pgm_read_ptr
#define pgm_read_ptr(p) (*(const void* const*)(p))
#endif
#ifndef memcpy_P
#define memcpy_P memcpy
#endif
#ifndef memcmp_P
#define memcmp_P memcmp
#endif
#ifndef strlen_P
#define strlen_P strlen
#endif
#ifndef strncmp_P
#define strncmp_P strncmp
#endif
#ifndef pgm_read_float
#define pgm_read_float(p) (*(const float*)(p))
#endif
#endif

// Entry `index` of a table of names in program memory (a switch over PSTRs would put a pointer
// table in SRAM), "?" past its end.
template <unsigned N>
inline const char* progmem_name(const char* const (&table)[N], unsigned index) {
  return index < N ? (const char*)pgm_read_ptr(&table[index]) : PSTR("?");
}

// SPDX-License-Identifier: BSD-3-Clause
// nmea_support.h - building sentences and feeding them, for the gps tests.
#pragma once

#include <stdint.h>
#include <stdio.h>

#include <fstream>
#include <sstream>
#include <string>

#include "gps.h"

namespace nmea_test {

// XOR of the characters between '$' and '*', computed here independently of the parser.
inline uint8_t xor_of(const std::string& body) {
  uint8_t x = 0;
  for (char c : body) x = (uint8_t)(x ^ (uint8_t)c);
  return x;
}

// Two upper-case hex digits, as NMEA writes a checksum.
inline std::string hex2(uint8_t v) {
  const char* digits = "0123456789ABCDEF";
  return {digits[v >> 4], digits[v & 0x0F]};
}

// "$" body "*hh" CR LF with the correct checksum.
inline std::string sentence(const std::string& body, const char* line_end = "\r\n") {
  return "$" + body + "*" + hex2(xor_of(body)) + line_end;
}

// The same with a checksum off by one.
inline std::string bad_sentence(const std::string& body) {
  return "$" + body + "*" + hex2((uint8_t)(xor_of(body) ^ 1u)) + "\r\n";
}

// Feeds every byte; returns how many sentences encode() reported complete.
inline int feed(gps::NmeaParser& parser, const std::string& bytes, uint32_t now_ms = 0) {
  int completed = 0;
  for (char c : bytes) completed += parser.encode((uint8_t)c, now_ms) ? 1 : 0;
  return completed;
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace nmea_test

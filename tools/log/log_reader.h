// SPDX-License-Identifier: BSD-3-Clause
// log_reader.h - reads the flight log libs/logger writes (docs/logging.md): the valid prefix
// of 512-byte blocks, the schema they carry, and every record as scaled values.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace quadlog {

struct Column {
  std::string name, unit;
  char storage = 0;
  double scale = 1.0;
  size_t offset = 0;  // in the record, after the type byte
};

struct RecordType {
  uint8_t id = 0;
  std::string name;
  size_t length = 0;
  std::vector<Column> columns;
  int column(const std::string& name) const;  // index, or -1
};

struct Record {
  uint8_t type = 0;
  uint32_t block = 0;          // sequence number of the block it came in
  std::vector<double> values;  // scaled, in the columns' units; times unwrapped past 2^32 us
};

struct Log {
  uint8_t version = 0;
  uint32_t session = 0;
  uint32_t blocks_valid = 0;    // the valid prefix, schema blocks included
  uint32_t blocks_total = 0;    // blocks in the input
  uint32_t blocks_dropped = 0;  // after the prefix and not blank: torn or stale
  std::string end_reason;       // why the prefix ended
  uint32_t rows_dropped = 0;    // by the writer, as the last valid block says
  std::map<uint8_t, RecordType> types;
  std::vector<Record> records;

  const RecordType* type_named(const std::string& name) const;
  std::vector<const Record*> of_type(uint8_t id) const;
};

// Throws std::runtime_error when the first block is not a log block (not a log at all).
Log read_log(const std::vector<uint8_t>& bytes);
std::vector<uint8_t> read_file(const std::string& path);  // throws std::runtime_error

}  // namespace quadlog

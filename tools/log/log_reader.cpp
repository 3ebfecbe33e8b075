// SPDX-License-Identifier: BSD-3-Clause
#include "log_reader.h"

#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "log_format.h"

namespace quadlog {
namespace fmt = logger::format;

namespace {
size_t storage_bytes(char s) {
  switch (s) {
    case 'B':
    case 'b': return 1;
    case 'H':
    case 'h': return 2;
    case 'I':
    case 'i':
    case 'f': return 4;
    default: return 0;
  }
}

double raw_value(const uint8_t* p, char s) {
  switch (s) {
    case 'B': return p[0];
    case 'b': return (int8_t)p[0];
    case 'H': return fmt::get_u16(p);
    case 'h': return (int16_t)fmt::get_u16(p);
    case 'I': return fmt::get_u32(p);
    case 'i': return (int32_t)fmt::get_u32(p);
    case 'f': {
      uint32_t u = fmt::get_u32(p);
      float f;
      std::memcpy(&f, &u, 4);
      return f;
    }
  }
  return 0;
}

std::string fixed_string(const char* p, size_t n) { return std::string(p, strnlen(p, n)); }

bool blank(const uint8_t* b) {
  for (size_t i = 0; i < fmt::kBlockBytes; ++i) {
    if (b[i] != b[0]) return false;
  }
  return b[0] == 0x00 || b[0] == 0xFF;
}
}  // namespace

int RecordType::column(const std::string& n) const {
  for (size_t i = 0; i < columns.size(); ++i) {
    if (columns[i].name == n) return (int)i;
  }
  return -1;
}

const RecordType* Log::type_named(const std::string& n) const {
  for (const auto& [id, t] : types) {
    if (t.name == n) return &t;
  }
  return nullptr;
}

std::vector<const Record*> Log::of_type(uint8_t id) const {
  std::vector<const Record*> out;
  for (const Record& r : records) {
    if (r.type == id) out.push_back(&r);
  }
  return out;
}

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

Log read_log(const std::vector<uint8_t>& bytes) {
  Log log;
  log.blocks_total = (uint32_t)(bytes.size() / fmt::kBlockBytes);
  if (log.blocks_total == 0 || fmt::get_u32(bytes.data()) != fmt::kMagic) {
    throw std::runtime_error("not a flight log (no QLOG block at the start)");
  }
  if (bytes[4] != fmt::kVersion) {
    throw std::runtime_error("log format version " + std::to_string(bytes[4]) +
                             " is newer than this quad-log reads (1)");
  }
  if (!fmt::block_intact(bytes.data())) throw std::runtime_error("the log's first block is damaged (CRC)");
  const uint8_t* first = bytes.data();
  log.version = first[4];
  log.session = fmt::get_u32(first + 8);
  std::map<uint8_t, std::vector<Column>> pending;  // COL records before/after their FMT
  std::map<uint8_t, uint64_t> time_base, last_raw_time;
  uint32_t seq = 0;
  for (; seq < log.blocks_total; ++seq) {
    const uint8_t* b = bytes.data() + (size_t)seq * fmt::kBlockBytes;
    if (!fmt::block_intact(b)) {
      log.end_reason = blank(b) ? "end of data (blank block)" : "torn or foreign block";
      break;
    }
    if (fmt::get_u32(b + 8) != log.session) {
      log.end_reason = "stale block of another file (session differs)";
      break;
    }
    if (fmt::get_u32(b + 12) != seq) {
      log.end_reason = "stale block (sequence number out of order)";
      break;
    }
    log.rows_dropped = fmt::get_u32(b + 16);
    const uint16_t used = fmt::get_u16(b + 6);
    const uint8_t* p = b + fmt::kHeaderBytes;
    const uint8_t* end = p + used;
    while (p < end) {
      const uint8_t type = *p;
      if (type == fmt::kRecordFmt) {
        if (end - p < (long)sizeof(fmt::FmtRecord)) break;
        fmt::FmtRecord f;
        std::memcpy(&f, p, sizeof f);
        RecordType& t = log.types[f.record_type];
        t.id = f.record_type;
        t.length = f.length;
        t.name = fixed_string(f.name, sizeof f.name);
        p += sizeof f;
        continue;
      }
      if (type == fmt::kRecordCol) {
        if (end - p < (long)sizeof(fmt::ColRecord)) break;
        fmt::ColRecord c;
        std::memcpy(&c, p, sizeof c);
        auto it = log.types.find(c.record_type);
        if (it != log.types.end() && c.index == it->second.columns.size()) {
          Column col;
          col.name = fixed_string(c.name, sizeof c.name);
          col.unit = fixed_string(c.unit, sizeof c.unit);
          col.storage = c.storage;
          col.scale = c.scale;
          col.offset = 1;
          for (const Column& prev : it->second.columns) col.offset += storage_bytes(prev.storage);
          it->second.columns.push_back(col);
        }
        p += sizeof c;
        continue;
      }
      auto it = log.types.find(type);
      if (it == log.types.end() || it->second.length == 0 || p + it->second.length > end) {
        break;  // unknown type: the rest of this block cannot be framed
      }
      const RecordType& t = it->second;
      Record r;
      r.type = type;
      r.block = seq;
      for (const Column& c : t.columns) {
        if (c.offset + storage_bytes(c.storage) > t.length) break;
        double raw = raw_value(p + c.offset, c.storage);
        if (c.name == "t_s" && c.storage == 'I') {  // unwrap the 32-bit microsecond clock
          uint64_t& base = time_base[type];
          uint64_t& last = last_raw_time[type];
          if ((uint64_t)raw + base + 0x80000000ULL < last) base += 0x100000000ULL;
          last = (uint64_t)raw + base;
          raw = (double)last;
        }
        r.values.push_back(raw * c.scale);
      }
      log.records.push_back(std::move(r));
      p += t.length;
    }
  }
  log.blocks_valid = seq;
  if (seq == log.blocks_total) log.end_reason = "end of file";
  for (uint32_t s = seq; s < log.blocks_total; ++s) {
    if (!blank(bytes.data() + (size_t)s * fmt::kBlockBytes)) ++log.blocks_dropped;
  }
  return log;
}

}  // namespace quadlog

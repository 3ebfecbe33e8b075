// SPDX-License-Identifier: BSD-3-Clause
// cases_logger.cpp - the SD card log's per-row work (libs/logger): what a row costs in the
// loop, and the SPI slice the log task moves per iteration.
#include <string.h>

#include "bench.h"
#include "crc.h"
#include "hal/progmem.h"
#include "hal/spi.h"
#include "log_format.h"

namespace {
namespace fmt = logger::format;
volatile float g_value = 0.1234f;  // read per field: no common subexpression to share
uint8_t g_block[fmt::kBlockBytes];
fmt::Row g_row;

__attribute__((noinline)) void fill_row() {
  g_row.type = fmt::kRecordRow;
  g_row.t_s = 123456789UL;
  g_row.roll_sp_rad = fmt::to_i16(g_value, fmt::row_per_unit::roll_sp_rad);
  g_row.pitch_sp_rad = fmt::to_i16(g_value, fmt::row_per_unit::pitch_sp_rad);
  g_row.yaw_rate_sp = fmt::to_i16(g_value, fmt::row_per_unit::yaw_rate_sp);
  g_row.collective_sp = fmt::to_i16(g_value, fmt::row_per_unit::collective_sp);
  g_row.script = fmt::to_i16(g_value, fmt::row_per_unit::script);
  g_row.roll_rad = fmt::to_i16(g_value, fmt::row_per_unit::roll_rad);
  g_row.pitch_rad = fmt::to_i16(g_value, fmt::row_per_unit::pitch_rad);
  g_row.yaw_rad = fmt::to_i16(g_value, fmt::row_per_unit::yaw_rad);
  g_row.p_rad_s = fmt::to_i16(g_value, fmt::row_per_unit::p_rad_s);
  g_row.q_rad_s = fmt::to_i16(g_value, fmt::row_per_unit::q_rad_s);
  g_row.r_rad_s = fmt::to_i16(g_value, fmt::row_per_unit::r_rad_s);
  g_row.ax_m_s2 = fmt::to_i16(g_value, fmt::row_per_unit::ax_m_s2);
  g_row.ay_m_s2 = fmt::to_i16(g_value, fmt::row_per_unit::ay_m_s2);
  g_row.az_m_s2 = fmt::to_i16(g_value, fmt::row_per_unit::az_m_s2);
  g_row.u1 = fmt::to_i16(g_value, fmt::row_per_unit::u1);
  g_row.u2 = fmt::to_i16(g_value, fmt::row_per_unit::u2);
  g_row.u3 = fmt::to_i16(g_value, fmt::row_per_unit::u3);
  g_row.u4 = fmt::to_i16(g_value, fmt::row_per_unit::u4);
  bench::keep(g_row);
}
}  // namespace

void bench_logger_cases() {
  // The 18 float columns of a row (setpoints, script, attitude, rates, accelerations, U1..U4)
  // stored as scaled int16, the rest copied as they are: what log_task.cpp's append_row does.
  BENCH_CASE("logger.row_fill", 10, { fill_row(); });
  // Copying a row into the block being filled (FlightLog::append without a seal).
  BENCH_CASE("logger.row_copy", 10, {
    memcpy(g_block + fmt::kHeaderBytes + (bench_i % 7) * sizeof g_row, &g_row, sizeof g_row);
    bench::keep(g_block);
  });
  // Sealing a full block: header and the CRC16 over 510 bytes; once every 7 rows.
  BENCH_CASE("logger.seal_block", 4, {
    fmt::seal_block(g_block, 0, 7 * sizeof g_row, 0x12345678UL, bench_i, 0);
    bench::keep(g_block);
  });
  // Per logged row, all but the SPI: fill, copy, and every 7th row the block's seal.
  BENCH_CASE("logger.per_row_without_spi", 7, {
    fill_row();
    memcpy(g_block + fmt::kHeaderBytes + bench_i * sizeof g_row, &g_row, sizeof g_row);
    if (bench_i == 6) fmt::seal_block(g_block, 0, 7 * sizeof g_row, 0x12345678UL, bench_i, 0);
    bench::keep(g_block);
  });
  // The log task's worst iteration, all but the SPI: a row that fills a block and seals it.
  BENCH_CASE("logger.worst_iteration_without_spi", 1, {
    fill_row();
    memcpy(g_block + fmt::kHeaderBytes + 6 * sizeof g_row, &g_row, sizeof g_row);
    fmt::seal_block(g_block, 0, 7 * sizeof g_row, 0x12345678UL, bench_i, 0);
    bench::keep(g_block);
  });
  // The log task's SPI slice per iteration at 8 MHz (config::log_config().bytes_per_step). simavr
  // 1.6 times every SPI byte as 100 us (1600 cycles) whatever the clock (simavr-1.6.md): the
  // driver's own cycles per byte are this figure / 160 - 1600; on the chip a byte at F_CPU/2
  // takes 16 cycles of shifting plus that code.
  hal::spi::init(8000000UL);
  BENCH_CASE("logger.spi_slice_160_bytes", 1, { hal::spi::transfer(g_block, nullptr, 160); });
  bench::report_size(PSTR("logger::format::Row"), sizeof(fmt::Row));
}

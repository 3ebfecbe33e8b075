// SPDX-License-Identifier: BSD-3-Clause
// Host fakes for the simple peripherals: SPI, ESC PWM, pulse capture, GPIO, EEPROM, system.
#include <string.h>

#include "edge_ring.h"
#include "eeprom_range.h"
#include "fake_hal.h"
#include "hal/adc.h"
#include "hal/clock.h"
#include "hal/eeprom.h"
#include "hal/esc_pwm.h"
#include "hal/gpio.h"
#include "hal/pulse_capture.h"
#include "hal/spi.h"
#include "hal/system.h"
#include "host_internal.h"
#include "pulse_decoder.h"
#include "pwm_math.h"
#include "spi_divider.h"

namespace hal {
namespace {
fake::SpiDevice* g_spi_device = nullptr;
uint32_t g_spi_clock_hz = 0;
uint32_t g_spi_bytes = 0;
uint64_t g_spi_tick_remainder = 0;  // fractions of a 0.5 us tick, in units of 1 / clock_hz

// Chip select of the SD card: SS 53 = PB0 (hal/include/hal/spi.h), low = selected.
constexpr uint8_t kSpiSelectPort = 1;  // gpio::Port::B
constexpr uint8_t kSpiSelectMask = 1u << 0;

uint16_t g_esc_frame_hz = 0;
uint16_t g_esc_pulse[esc::kOutputCount] = {};

detail::EdgeRing g_edges;        // what the fake "ISR" stores, as on the AVR
detail::PulseDecoder g_decoder;  // the reader's

constexpr uint8_t kPorts = 11;
uint8_t g_port_out[kPorts] = {};
uint8_t g_port_ddr[kPorts] = {};
uint8_t g_port_in[kPorts] = {};
// The host's interrupts are the test calling in: no lock; the clock is composed already, so the
// overflow count is its upper half and no TOV is ever pending.
struct HostLock {
  struct Guard {
    Guard() {}  // user-provided: a scope guard, not an unused variable
  };
  static uint32_t overflows() { return clock::now_ticks() >> 16; }
  static uint8_t levels() { return (uint8_t)(g_port_in[(uint8_t)gpio::Port::K] & pulse_capture::kChannelMask); }
};

uint8_t g_reset_cause = system::kResetPowerOn;
bool g_wdt_on = false;
uint32_t g_wdt_kicks = 0;
// RAM the start-up code leaves alone, and the watchdog interrupt's marker in it.
uint8_t g_retained[system::kRetainedBytes];
bool g_watchdog_marker = false;
uint32_t g_power_ons = 0;

uint16_t g_adc_counts[adc::kChannelCount] = {};
int8_t g_adc_started = -1;

uint8_t g_eeprom[eeprom::kSizeBytes];
uint32_t g_eeprom_writes = 0;
uint64_t g_eeprom_busy_until_ticks = 0;  // simulated time the cell being written is done
}  // namespace

// ---- fakes ---------------------------------------------------------------------------------
namespace fake {
// Power-on: the retained RAM holds garbage (a different pattern at every power-on).
void reset() {
  uint32_t x = 0x9E3779B9u * ++g_power_ons;
  for (uint8_t& b : g_retained) {
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    b = (uint8_t)x;
  }
  g_watchdog_marker = false;
  detail::reset_peripherals();
  detail::reset_eeprom();
}
void warm_reset(uint8_t mcusr) {
  detail::reset_peripherals();
  g_reset_cause = (uint8_t)(mcusr | (g_watchdog_marker ? system::kResetWatchdog : 0));
  g_watchdog_marker = false;
}
void watchdog_expire() { g_watchdog_marker = true; }
void adc_set_counts(uint8_t channel, uint16_t counts) {
  if (channel < adc::kChannelCount) g_adc_counts[channel] = counts > 1023 ? 1023 : counts;
}
namespace detail {
void reset_peripherals() {
  detail::reset_clock();
  detail::reset_uart();
  detail::reset_i2c();
  detail::reset_spi();
  detail::reset_esc();
  detail::reset_pulse_capture();
  detail::reset_gpio();
  detail::reset_system();
  g_adc_started = -1;
}
}  // namespace detail
void spi_attach(SpiDevice* device) {
  g_spi_device = device;
  if (device) device->select(!(g_port_out[kSpiSelectPort] & kSpiSelectMask));
}
uint32_t spi_bytes() { return g_spi_bytes; }
void pulse_capture_set_levels(uint8_t levels) {
  g_port_in[(uint8_t)gpio::Port::K] = levels;
  const uint32_t now = clock::now_ticks();
  g_edges.push((uint16_t)now, (uint16_t)(now >> 16), (uint8_t)(levels & pulse_capture::kChannelMask));
}
uint8_t gpio_port_output(uint8_t port_index) { return port_index < kPorts ? g_port_out[port_index] : 0; }
uint8_t gpio_port_direction(uint8_t port_index) { return port_index < kPorts ? g_port_ddr[port_index] : 0; }
void gpio_set_input(uint8_t port_index, uint8_t levels) {
  if (port_index < kPorts) g_port_in[port_index] = levels;
}
void set_reset_cause(uint8_t mcusr) { g_reset_cause = mcusr; }
bool watchdog_enabled() { return g_wdt_on; }
uint32_t watchdog_kicks() { return g_wdt_kicks; }
uint32_t eeprom_byte_writes() { return g_eeprom_writes; }
uint8_t* eeprom_cells() { return g_eeprom; }

namespace detail {
void reset_spi() {
  g_spi_device = nullptr;
  g_spi_clock_hz = 0;
  g_spi_bytes = 0;
  g_spi_tick_remainder = 0;
}
void reset_esc() {
  g_esc_frame_hz = 0;
  for (uint16_t& p : g_esc_pulse) p = 0;
}
void reset_pulse_capture() {
  g_edges.reset();
  g_decoder.reset(pulse_capture::kChannelMask);
}
void reset_gpio() {
  memset(g_port_out, 0, sizeof g_port_out);
  memset(g_port_ddr, 0, sizeof g_port_ddr);
  memset(g_port_in, 0, sizeof g_port_in);
}
void reset_system() {
  g_reset_cause = system::kResetPowerOn;
  g_wdt_on = false;
  g_wdt_kicks = 0;
}
void reset_eeprom() {
  memset(g_eeprom, 0xFF, sizeof g_eeprom);  // an erased EEPROM reads 0xFF
  g_eeprom_writes = 0;
  g_eeprom_busy_until_ticks = 0;
}
}  // namespace detail
}  // namespace fake

// ---- SPI -----------------------------------------------------------------------------------
namespace spi {
void init(uint32_t clock_hz) {
  detail::spi_divider_index(board::kCpuHz, clock_hz, &g_spi_clock_hz);
  // As on the AVR: SS 53 an output, driven high (nothing selected).
  gpio::set_mode(gpio::Pin{gpio::Port::B, 0}, gpio::Mode::kOutput);
  gpio::write(gpio::Pin{gpio::Port::B, 0}, true);
}
uint32_t clock_hz() { return g_spi_clock_hz; }
uint8_t transfer(uint8_t out) {
  ++g_spi_bytes;
  uint8_t in = 0xFF;
  if (g_spi_device) {
    g_spi_device->set_time_us(fake::clock_total_ticks() / clock::kTicksPerUs);
    in = g_spi_device->exchange(out);
  }
  // 8 SCK periods; an uninitialised unit counts as the slowest divider (F_CPU / 128).
  uint32_t hz = g_spi_clock_hz ? g_spi_clock_hz : 125000UL;
  g_spi_tick_remainder += 8ULL * clock::kTickHz;
  fake::clock_advance_ticks(g_spi_tick_remainder / hz);
  g_spi_tick_remainder %= hz;
  return in;
}
void transfer(const uint8_t* out, uint8_t* in, uint16_t length) {
  for (uint16_t i = 0; i < length; ++i) {
    uint8_t b = transfer(out ? out[i] : 0xFF);
    if (in) in[i] = b;
  }
}
}  // namespace spi

// ---- ESC PWM -------------------------------------------------------------------------------
namespace esc {
bool init(uint16_t frame_hz) {
  if (!detail::frame_hz_valid(frame_hz)) return false;
  g_esc_frame_hz = frame_hz;
  for (uint16_t& p : g_esc_pulse) p = kMinPulseUs * kTicksPerUs;
  return true;
}
void write_ticks(const uint16_t pulse_ticks_in[kOutputCount]) {
  if (!g_esc_frame_hz) return;
  for (uint8_t i = 0; i < kOutputCount; ++i) {
    g_esc_pulse[i] = (uint16_t)(detail::pulse_to_ocr(pulse_ticks_in[i]) + 1);
  }
}
uint16_t pulse_ticks(uint8_t channel) { return channel < kOutputCount ? g_esc_pulse[channel] : 0; }
uint16_t frame_hz() { return g_esc_frame_hz; }
}  // namespace esc

// ---- pulse capture -------------------------------------------------------------------------
namespace pulse_capture {
void init() {
  g_edges.reset();
  g_decoder.reset(pulse_capture::kChannelMask);
}
void read(Snapshot& out) {
  detail::drain<HostLock>(g_edges, g_decoder);
  out = g_decoder.snapshot();
}
}  // namespace pulse_capture

// ---- GPIO ----------------------------------------------------------------------------------
namespace gpio {
void set_mode(Pin pin, Mode mode) {
  uint8_t p = (uint8_t)pin.port, m = (uint8_t)(1u << pin.bit);
  if (p >= kPorts) return;
  if (mode == Mode::kOutput) {
    g_port_ddr[p] |= m;
  } else {
    g_port_ddr[p] &= (uint8_t)~m;
    if (mode == Mode::kInputPullup) {
      g_port_out[p] |= m;
    } else {
      g_port_out[p] &= (uint8_t)~m;
    }
  }
}
void write(Pin pin, bool high) {
  uint8_t p = (uint8_t)pin.port, m = (uint8_t)(1u << pin.bit);
  if (p >= kPorts) return;
  const bool was_high = g_port_out[p] & m;
  if (high) {
    g_port_out[p] |= m;
  } else {
    g_port_out[p] &= (uint8_t)~m;
  }
  if (p == kSpiSelectPort && m == kSpiSelectMask && was_high != high && g_spi_device) g_spi_device->select(!high);
}
bool read(Pin pin) {
  uint8_t p = (uint8_t)pin.port, m = (uint8_t)(1u << pin.bit);
  if (p >= kPorts) return false;
  return (g_port_ddr[p] & m) ? (g_port_out[p] & m) : (g_port_in[p] & m);
}
void toggle(Pin pin) { write(pin, !(g_port_out[(uint8_t)pin.port] & (1u << pin.bit))); }
}  // namespace gpio

// ---- EEPROM --------------------------------------------------------------------------------
namespace eeprom {
bool read(uint16_t address, void* data, uint16_t length) {
  if (!detail::eeprom_in_range(address, length)) return false;
  memcpy(data, g_eeprom + address, length);
  return true;
}
bool update(uint16_t address, const void* data, uint16_t length) {
  if (!detail::eeprom_in_range(address, length)) return false;
  const uint8_t* src = (const uint8_t*)data;
  for (uint16_t i = 0; i < length; ++i) {
    if (g_eeprom[address + i] != src[i]) {
      // As eeprom_update_block(): wait for the previous cell, then start this one.
      const uint64_t now = fake::clock_total_ticks();
      if (now < g_eeprom_busy_until_ticks) fake::clock_advance_ticks(g_eeprom_busy_until_ticks - now);
      g_eeprom[address + i] = src[i];
      ++g_eeprom_writes;
      g_eeprom_busy_until_ticks = fake::clock_total_ticks() + (uint64_t)kWriteTime_us * clock::kTicksPerUs;
    }
  }
  return true;
}
bool ready() { return fake::clock_total_ticks() >= g_eeprom_busy_until_ticks; }
}  // namespace eeprom

// ---- ADC ----------------------------------------------------------------------------------
namespace adc {
void init() { g_adc_started = -1; }
void start(uint8_t channel) { g_adc_started = (int8_t)(channel & 0x0F); }
bool read(uint16_t& counts) {
  if (g_adc_started < 0) return false;
  counts = g_adc_counts[g_adc_started];
  g_adc_started = -1;
  return true;
}
}  // namespace adc

// ---- system --------------------------------------------------------------------------------
namespace system {
uint8_t reset_cause() { return g_reset_cause; }
void watchdog_enable(WatchdogTimeout) { g_wdt_on = true; }
void watchdog_kick() { ++g_wdt_kicks; }
void watchdog_disable() { g_wdt_on = false; }
void interrupts_enable() {}
uint8_t* retained_ram() { return g_retained; }
uint16_t stack_unused_bytes() { return 0; }
}  // namespace system

}  // namespace hal

// SPDX-License-Identifier: BSD-3-Clause
// fake_hal.h - controls for the host HAL, for tests and host tools only.
//
// Time on the host is simulated: it moves only when a test advances it, when a modelled bus
// spends it (an I2C byte, a spinning TWI poll), when delay_us() is called or when wait_tick()
// sleeps to the next tick, so every test is deterministic. The fakes keep their state in one place; reset() restores power-on.
#pragma once

#include <stdint.h>

#include <string>
#include <vector>

#include "hal/pulse_capture.h"
#include "i2c_device.h"

namespace hal {
namespace fake {

// Everything back to power-on state (clock 0, no devices, empty buffers, watchdog off; the
// retained RAM holds garbage).
void reset();
// A reset with the RAM kept (watchdog, brown-out, reset button): the peripherals as after
// reset(), hal::system::retained_ram() unchanged. mcusr: what the application's .init3 reads
// (0 through the Mega's bootloader, which clears it); a pending watchdog_expire() adds
// kResetWatchdog as the AVR's marker does.
void warm_reset(uint8_t mcusr);

// ---- clock ---------------------------------------------------------------------------------
// The host clock runs the same overflow composition as the AVR: a 16-bit counter at 2 MHz plus
// an overflow count extended by a simulated TIMER5_OVF ISR.
void clock_advance_ticks(uint64_t ticks);
void clock_advance_us(uint64_t us);
void clock_set_ticks(uint64_t ticks);  // absolute, in 0.5 us ticks since init
uint64_t clock_total_ticks();
// Simulates the window in which the counter overflowed but the ISR has not run yet.
void clock_hold_overflow_isr(bool hold);

// ---- UART ----------------------------------------------------------------------------------
// Bytes arriving on a port, as the RX ISR would queue them (full ring: dropped and counted).
void uart_receive(uint8_t port, const std::string& bytes);
// Everything "transmitted" so far on a port, and clears it.
std::string uart_take_output(uint8_t port);
// While paused, written bytes stay queued in the TX ring (to test a full ring).
void uart_pause_tx(uint8_t port, bool paused);
void uart_inject_errors(uint8_t port, uint16_t overruns, uint16_t framing);

// ---- I2C -----------------------------------------------------------------------------------
void i2c_attach(uint8_t address, I2cDevice* device);
void i2c_detach(uint8_t address);
// SCL held low by a slave: the TWI unit never completes an operation (TWINT stays 0). A slave
// stuck mid-byte lets go after recover_bus(); a permanent fault (shorted line) does not.
void i2c_set_bus_stuck(bool stuck, bool permanent = false);
// Lines seen during recover_bus(): one char per change, 'C'/'c' SCL high/low, 'D'/'d' SDA.
std::string i2c_recovery_trace();
// Simulated time one byte on the bus takes at the configured clock (9 bit times).
uint32_t i2c_byte_ticks();

// ---- SPI -----------------------------------------------------------------------------------
// A slave on the SPI bus. The fake drives it as the wires would: select() when the chip-select
// pin SS 53 (PB0) changes (low = selected), set_time_us() with the simulated time before every
// byte, exchange() per byte. Every byte spends 8 SCK periods of simulated time at the clock
// spi::init() set, so busy periods and deadlines play out as on the board.
class SpiDevice {
 public:
  virtual ~SpiDevice() = default;
  virtual uint8_t exchange(uint8_t mosi) = 0;
  virtual void select(bool /*selected*/) {}
  virtual void set_time_us(uint64_t /*t_us*/) {}
};
void spi_attach(SpiDevice* device);  // null: MISO floats high (0xFF)
uint32_t spi_bytes();                // bytes exchanged since reset()

// ---- ESC PWM -------------------------------------------------------------------------------
// (hal::esc::pulse_ticks() reads back what was programmed.)

// ---- pulse capture -------------------------------------------------------------------------
// Pin levels (bit n = PKn) changing now: runs the same decoder as ISR(PCINT2_vect).
void pulse_capture_set_levels(uint8_t levels);

// ---- GPIO ----------------------------------------------------------------------------------
uint8_t gpio_port_output(uint8_t port_index);  // PORTx latch
uint8_t gpio_port_direction(uint8_t port_index);
void gpio_set_input(uint8_t port_index, uint8_t levels);  // what PINx reads on input pins

// ---- system --------------------------------------------------------------------------------
void set_reset_cause(uint8_t mcusr);
// The watchdog's first stage ran (the loop stopped kicking): its interrupt leaves the marker
// that the next warm_reset() reports as a watchdog reset.
void watchdog_expire();

// ---- ADC -----------------------------------------------------------------------------------
// What a conversion of `channel` reads (0..1023), until set again; reset() does not change it.
void adc_set_counts(uint8_t channel, uint16_t counts);
bool watchdog_enabled();
uint32_t watchdog_kicks();

// ---- EEPROM --------------------------------------------------------------------------------
uint32_t eeprom_byte_writes();  // cells actually written (update() skips equal ones)
// The cells themselves, hal::eeprom::kSizeBytes of them: a test reads them, corrupts them or
// carries them over a power_up() (reset() erases them to 0xFF). A written cell keeps
// hal::eeprom::ready() false for kWriteTime_us of simulated time; update() waits it out.
uint8_t* eeprom_cells();

}  // namespace fake
}  // namespace hal

// SPDX-License-Identifier: BSD-3-Clause
// app.cpp - bring-up and the timer-driven main loop over the task table. No algorithm lives
// here: configuration is in config.h, the wiring in flight.cpp, behaviour in libs/.
#include <stdint.h>

#include "app.h"
#include "config.h"
#include "console.h"
#include "flight.h"
#include "hal/clock.h"
#include "hal/esc_pwm.h"
#include "hal/gpio.h"
#include "hal/i2c.h"
#include "hal/progmem.h"
#include "hal/pulse_capture.h"
#include "hal/system.h"
#include "hal/uart.h"
#include "log_task.h"
#include "report.h"
#include "scheduler.h"
#include "telemetry_task.h"

#ifndef QUAD_VERSION
#define QUAD_VERSION "unknown"
#endif

namespace {

uint8_t g_console_rx_storage[config::kConsoleRxBytes];
uint8_t g_console_tx_storage[config::kConsoleTxBytes];
hal::ByteRing g_console_rx(g_console_rx_storage, config::kConsoleRxBytes);
hal::ByteRing g_console_tx(g_console_tx_storage, config::kConsoleTxBytes);
uint8_t g_gps_rx_storage[config::kGpsRxBytes];
uint8_t g_gps_tx_storage[config::kGpsTxBytes];
hal::ByteRing g_gps_rx(g_gps_rx_storage, config::kGpsRxBytes);
hal::ByteRing g_gps_tx(g_gps_tx_storage, config::kGpsTxBytes);

sched::LoopStats g_loop_stats(config::kLoopPeriodCycles);
sched::Scheduler g_scheduler;

void task_report_flight() { report::flight_line(); }
void task_report_safety() { report::safety_line(); }
void task_report_loop() { report::loop_line(g_loop_stats, g_scheduler); }
void task_report_log() { report::log_line(); }

// The task table: rate (Hz, dividing config::kLoopHz) and budget (us) of everything the loop
// runs, in execution order within a tick. Budgets are the measured worst cases with margin
// (docs/figures.md).
const char kNameSensors[] PROGMEM = "sensors";
const char kNameRadio[] PROGMEM = "radio";
const char kNameControl[] PROGMEM = "control";
const char kNameGps[] PROGMEM = "gps";
const char kNameLog[] PROGMEM = "log";
const char kNameNav[] PROGMEM = "nav";
const char kNameLed[] PROGMEM = "led";
const char kNameBattery[] PROGMEM = "battery";
const char kNameTelemetry[] PROGMEM = "telemetry";
const char kNameCalibration[] PROGMEM = "calibration";
const char kNameReportFlight[] PROGMEM = "report-flight";
const char kNameReportSafety[] PROGMEM = "report-safety";
const char kNameReportLoop[] PROGMEM = "report-loop";
const char kNameReportLog[] PROGMEM = "report-log";
const sched::TaskSpec kTasks[] PROGMEM = {
    {flight::sensors_task, config::kLoopHz, 3500, kNameSensors},  // 2,659 us worst: bursts read before the tick
    {flight::radio_task, config::kLoopHz, 700, kNameRadio},       // 479 us worst: edges decoded here
    {flight::control_task, config::kLoopHz, 2500, kNameControl},
    {flight::gps_task, config::kLoopHz, 1500, kNameGps},
    // After the flight tasks, so the row holds this iteration's values; a slice of SPI per run.
    {log_task::run, config::kLogHz, 3000, kNameLog},  // 2,583 us worst in quad-sitl with a card
    {flight::nav_task, config::kNavHz, 3000, kNameNav},
    {flight::led_task, 10, 100, kNameLed},
    {flight::battery_task, config::kBatteryHz, 300, kNameBattery},        // 213 us worst in quad-sitl
    {telemetry_task::run, config::kLoopHz, 1000, kNameTelemetry},         // MAVLink on USART1
    {flight::calibration_task, config::kLoopHz, 1000, kNameCalibration},  // console, gestures, EEPROM
    // Three lines on consecutive ticks (the scheduler staggers equal rates by table position), so
    // each fits the console's 128-byte ring.
    {task_report_flight, config::kReportHz, 4000, kNameReportFlight},
    {task_report_safety, config::kReportHz, 4000, kNameReportSafety},
    {task_report_loop, config::kReportHz, 4000, kNameReportLoop},
    {task_report_log, config::kReportHz, 4000, kNameReportLog},
};
sched::TaskStats g_task_stats[sizeof(kTasks) / sizeof(kTasks[0])];

uint32_t g_now_ms = 0;
uint16_t g_now_sub_ms_us = 0;                      // the part of a millisecond g_now_ms has not counted yet
sched::LoopHealth g_loop_health(config::kLoopHz);  // healthy after a clean second

// reset= is what the reset record and MCUSR together say (flight::recall_reset()); mcusr= is the
// register as .init3 saw it (0 through the Mega's bootloader) with the watchdog interrupt's mark.
void print_banner() {
  uint8_t cause = hal::system::reset_cause();
  console::text_P(PSTR("\r\nquadfc " QUAD_VERSION " " QUAD_MCU_NAME " "));
  console::u32(config::kCpuHz / 1000000UL);
  console::text_P(PSTR("MHz loop "));
  console::u32(config::kLoopHz);
  console::text_P(PSTR("Hz reset="));
  console::text_P(safety::reset_kind_name(flight::reset_kind()));
  console::text_P(PSTR(" mcusr=0x"));
  console::hex8(cause);
  console::newline();
  console::drain();
}

}  // namespace

namespace app {

void setup() {
  // Motors first: the ESCs must see a valid minimum pulse from the first frame on.
  hal::esc::init(config::kEscFrameHz);
  hal::clock::init();
  hal::gpio::set_mode(config::kLedPin, hal::gpio::Mode::kOutput);
  hal::uart::open(config::kConsolePort, config::kConsoleBaud, &g_console_rx, &g_console_tx);
  hal::uart::open(config::kGpsPort, config::kGpsBaud, &g_gps_rx, &g_gps_tx);
  telemetry_task::open_port();
  hal::pulse_capture::init();
  hal::system::interrupts_enable();

  flight::recall_reset();
  print_banner();
  flight::init();
  log_task::init();  // blocking card start-up: before the watchdog and the loop tick
  if (g_scheduler.init(kTasks, g_task_stats, sizeof(kTasks) / sizeof(kTasks[0]), config::kLoopHz) !=
      sched::Scheduler::Error::kNone) {
    console::text_P(PSTR("fatal: task table rates do not divide the loop rate\r\n"));
    for (;;) {  // motors stay at the minimum pulse; no watchdog, so no reboot loop
    }
  }
  g_now_ms = 0;
  g_now_sub_ms_us = 0;
  g_loop_health.reset();
  g_loop_stats.reset();
  telemetry_task::init();  // plans the streams from the loop clock just reset
  hal::system::watchdog_enable(config::kWatchdog);
  hal::clock::start_tick(config::kLoopPeriodTicks);
  hal::i2c::start_before_tick(config::kSensorPrefetch_us);
}

void run_iteration() {
  uint16_t ticks_seen = hal::clock::wait_tick();
  uint32_t start = hal::clock::now_ticks();
  // Whole milliseconds at any loop rate (2.5 ms a tick at 400 Hz): carry the microseconds.
  uint32_t sub_us = g_now_sub_ms_us + (uint32_t)ticks_seen * config::kLoopPeriod_us;
  while (sub_us >= 1000) {
    sub_us -= 1000;
    ++g_now_ms;
  }
  g_now_sub_ms_us = (uint16_t)sub_us;
  flight::begin_iteration(g_now_ms);
  g_scheduler.run_tick(hal::clock::now_ticks, config::kSlowTaskDeadline_us);
  uint32_t busy = (hal::clock::now_ticks() - start) * hal::clock::kCpuCyclesPerTick;
  g_loop_stats.record(busy, ticks_seen);
  flight::set_loop_healthy(g_loop_health.update(g_loop_stats));
  hal::system::watchdog_kick();
}

const sched::LoopStats& loop_stats() { return g_loop_stats; }
const sched::Scheduler& scheduler() { return g_scheduler; }
uint32_t now_ms() { return g_now_ms; }

}  // namespace app

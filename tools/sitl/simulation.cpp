// SPDX-License-Identifier: BSD-3-Clause
#include "simulation.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <avr_adc.h>
#include <avr_eeprom.h>
#include <avr_extint.h>
#include <avr_ioport.h>
#include <avr_uart.h>
#include <sim_avr.h>
#include <sim_cycle_timers.h>
#include <sim_gdb.h>
#include <sim_interrupts.h>
#include <sim_io.h>
#include <sim_irq.h>
#include <sim_vcd_file.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstring>
#include <ctime>
#include <deque>
#include <map>
#include <random>
#include <sstream>
#include <vector>

#include "airframe.h"
#include "avrsim.h"
#include "calibration.h"
#include "elf_symbols.h"
#include "gy80_board.h"
#include "model.h"
#include "nmea_out.h"
#include "twi_unit.h"

namespace sitl {
namespace {

constexpr double kFcpu = 16e6;
constexpr double kRad2Deg = 57.29577951308232;
constexpr uint16_t kRamEnd = 0x21FF;  // ATmega2560: 8 KiB SRAM at 0x200..0x21FF
constexpr uint16_t kSramStart = 0x200;
constexpr uint8_t kPaint = 0xC5;  // stack paint: an unlikely byte
constexpr uint16_t kMcusr = 0x54, kTimsk5 = 0x73;
constexpr uint8_t kTimer5CompaVector = 47;
constexpr double kDividerRatio = 4.03;                                  // 10k/3.3k battery divider on A0
constexpr double kNominalPackV = 16.0;                                  // the model's thrust holds at this pack voltage
constexpr int kStickMin = 1024, kStickCenter = 1536, kStickMax = 2048;  // libs/stick_mapping
constexpr int kSwitchLow = 1000, kSwitchHigh = 2000;
constexpr double kRxFrameS = 0.020;  // 50 Hz receiver frames
constexpr double kRxGapUs = 50;      // between one channel's fall and the next one's rise

const char* vector_name(int v) {
  switch (v) {
    case 11: return "PCINT2";
    case 12: return "WDT";
    case 24: return "SPI_STC";
    case 25: return "USART0_RX";
    case 26: return "USART0_UDRE";
    case 27: return "USART0_TX";
    case 29: return "ADC";
    case 36: return "USART1_RX";
    case 37: return "USART1_UDRE";
    case 39: return "TWI";
    case 47: return "TIMER5_COMPA";
    case 48: return "TIMER5_COMPB";
    case 50: return "TIMER5_OVF";
    case 51: return "USART2_RX";
    case 52: return "USART2_UDRE";
    default: return nullptr;
  }
}

using Symbol = avrsim::ElfSymbol;

// A sensor that answers its address and returns noise: a chip gone mad or a bad contact.
class GarbageDevice : public hal::fake::I2cDevice {
 public:
  explicit GarbageDevice(std::mt19937* rng) : rng_(rng) {}
  bool on_start(bool) override { return true; }
  bool on_write(uint8_t) override { return true; }
  uint8_t on_read(bool) override { return (uint8_t)((*rng_)() & 0xFF); }

 private:
  std::mt19937* rng_;
};

struct Value {
  bool numeric = true;
  double num = 0;
  std::string str;
};

// Minimal running statistics with a fixed-width histogram; with `keep`, every value too, for the
// 99th percentile (a 40 s bench keeps ~4,000 a series).
struct Spread {
  uint64_t n = 0;
  double sum = 0, sum2 = 0;
  uint64_t max = 0, min = UINT64_MAX;
  std::map<uint64_t, uint64_t> histogram;  // bin start -> count
  uint64_t bin = 0;
  bool keep = false;
  std::vector<uint64_t> values;
  void add(uint64_t v) {
    if (keep) values.push_back(v);
    ++n;
    sum += (double)v;
    sum2 += (double)v * (double)v;
    max = std::max(max, v);
    min = std::min(min, v);
    if (bin) histogram[v / bin * bin]++;
  }
  nlohmann::json json() const {
    nlohmann::json j = {{"count", n}};
    if (n) {
      j["mean"] = std::round(sum / (double)n * 10) / 10;
      j["max"] = max;
      j["min"] = min;
      if (keep) j["p99"] = percentile(0.99);
    }
    if (bin && n) {
      nlohmann::json h = nlohmann::json::array();
      for (const auto& kv : histogram) h.push_back({kv.first, kv.second});
      j["histogram_bin"] = bin;
      j["histogram"] = h;
    }
    return j;
  }
  // Nearest-rank percentile: the smallest value with at least q of the values at or below it.
  uint64_t percentile(double q) const {
    if (values.empty()) return 0;
    std::vector<uint64_t> v(values);
    size_t rank = (size_t)std::ceil(q * (double)v.size());
    rank = rank ? rank - 1 : 0;
    std::nth_element(v.begin(), v.begin() + (long)rank, v.end());
    return v[rank];
  }
};

}  // namespace

// NOLINTNEXTLINE(cert-msc51-cpp): its rng is default-built here and seeded from the scenario in setup()
struct Simulation::Impl {
  Options opt;
  std::unique_ptr<avrsim::Board> board;
  avr_t* avr = nullptr;
  std::map<std::string, Symbol> symbols;
  std::unique_ptr<avrsim::TwiUnit> twi;
  std::unique_ptr<avrsim::SpiUnit> spi;
  devices::Gy80Board gy80;
  model::Quadcopter quad;
  std::mt19937 rng;  // seeded from the scenario in setup(): the same seed flies the same run
  std::normal_distribution<double> gauss{0.0, 1.0};
  GarbageDevice garbage{&rng};
  std::string sensor_fault[4];  // per Gy80Board::kAddresses: "", "absent", "garbage"

  // time: simavr's cycle counter restarts at every chip reset; ours does not
  uint64_t cycle_base = 0;  // stays 0: after_reset() keeps simavr's counter monotonic
  uint64_t cycle_at_reset = 0;
  uint64_t now() const { return cycle_base + avr->cycle; }
  double now_s() const { return (double)now() / kFcpu; }
  uint64_t step_cycles = 16000;
  uint64_t next_step = 0, next_rx = 0, next_gps = 0, next_u1 = 0, end_cycle = 0;
  bool attention = false, finished = false, reset_seen = false, brownout_pending = false;
  void (*chip_reset)(avr_t*) = nullptr;
  int resets = 0;

  // receiver
  // Channel 7 is the altitude-hold switch (PK6): a seven-channel receiver, the switch off.
  static constexpr int kRxChannels = 7;
  double stick[kRxChannels] = {kStickMin, kStickCenter, kStickCenter, kStickCenter, kSwitchLow, kSwitchLow, kSwitchLow};
  bool wire_cut[kRxChannels] = {};
  double glitch_us[kRxChannels] = {};
  struct Edge {
    uint64_t at;
    uint8_t ch;
    bool high;
  };
  std::vector<Edge> edges;
  size_t edge_i = 0;
  uint64_t frame_start = 0;
  bool pin_high[kRxChannels] = {};

  // pilot
  bool hold = false;
  double hold_alt = 0, hold_i = 0;

  // ESC and model
  double esc_us[4] = {};
  double esc_frame_hz = 0;
  double gust_us = 0, gust_until_s = -1;
  double battery_v = 16.0;  // the paper's 4S pack at 4.0 V a cell (firmware/config.h)
  avr_irq_t* adc0 = nullptr;

  // GPS
  std::string gps_mode;  // "", "outage", "garbage"
  std::deque<uint8_t> gps_q;
  uint64_t gps_second = 0;
  avr_irq_t* gps_in = nullptr;
  avr_uart_t* gps_uart = nullptr;
  uint64_t gps_bytes = 0;
  double gps_noise_n = 0, gps_noise_e = 0;
  double gps_reported_n = NAN, gps_reported_e = NAN;  // the last fix sent, about the origin (m)

  // USART1 <-> UDP
  int udp = -1;
  sockaddr_in peer{};
  bool have_peer = false;
  std::deque<uint8_t> u1_q;
  avr_irq_t* u1_in = nullptr;

  // console
  std::string console, line;
  struct Status {
    std::string state, rx, cal;
    double imu = NAN, fw_roll = NAN, fw_pitch = NAN, fw_yaw = NAN, fw_north = NAN, fw_east = NAN;
    bool script = false;
    double fw_overruns = 0, fw_missed = 0, failsafes = 0, i2c_recoveries = 0, fw_loop_max = 0, fw_loop_avg = 0;
    int lines = 0;
    std::string last_flight_line, last_loop_line;
  } status;

  // profiling
  bool in_iteration = false;
  uint64_t tick_at = 0, last_tick_at = 0;
  Spread loop, tick_interval, jitter;
  uint64_t loop_overruns = 0;
  uint64_t loop_period_cycles = 0;  // period_cycles()
  // The longest iteration and what ran in it: (task index, us).
  uint64_t worst_iteration_cycles = 0, worst_iteration_at = 0;
  std::vector<std::pair<size_t, uint32_t>> worst_iteration;
  std::map<int, Spread> isr;
  std::map<int, uint64_t> isr_entry;
  uint16_t heap_start = 0;
  size_t stack_high_water = 0;
  struct Hook {
    Impl* self;
    int vector;
  };
  std::vector<std::unique_ptr<Hook>> hooks;

  // scenario state
  size_t event_i = 0;
  struct Result {
    bool decided = false, passed = false;
    double t_s = 0;
    Value value;
  };
  std::vector<Result> results;
  nlohmann::json events = nlohmann::json::array();
  std::vector<TraceRow> trace;
  uint64_t trace_every = 160000, next_trace = 0;
  double max_abs_roll = 0, max_abs_pitch = 0, max_alt = 0, armed_s = 0;
  std::string last_state;
  std::string phase = "power-up";  // the scenario's last `phase`
  std::string progress_shown;      // what the last progress line said (without the time)
  double progress_shown_s = -1e9;
  bool progress_tty = false;
  size_t waypoint_i = 0;  // the next waypoint to reach
  std::vector<double> waypoint_reached_s, waypoint_closest_m;

  // VCD
  std::unique_ptr<avr_vcd_t> vcd;
  avr_irq_t* trace_irqs = nullptr;

  double wall_s = 0, cpu_s = 0;

  // ---------------------------------------------------------------------------------------
  static Impl* of(avr_t* avr) { return static_cast<Impl*>(avr->custom.data); }

  void log_event(const std::string& what) {
    events.push_back({{"t_s", std::round(now_s() * 1e4) / 1e4}, {"event", what}});
  }

  // ---- timers (simavr cycle timers; all are re-armed after a chip reset) ----
  void arm(uint64_t at_sim, avr_cycle_timer_t cb) {
    uint64_t rel = at_sim > now() ? at_sim - now() : 1;
    avr_cycle_timer_register(avr, rel, cb, this);
  }
  uint64_t to_avr(uint64_t sim) const { return sim > cycle_base ? sim - cycle_base : 1; }
  void arm_all() {
    arm(next_step, &Impl::step_cb);
    arm(next_rx, &Impl::rx_cb);
    arm(next_gps, &Impl::gps_cb);
    if (!u1_q.empty()) arm(next_u1, &Impl::u1_cb);
  }

  static uint64_t step_cb(avr_t* avr, uint64_t, void*) {
    Impl* s = of(avr);
    s->physics_step();
    s->next_step += s->step_cycles;
    return s->to_avr(s->next_step);
  }

  // ---- receiver: seven pulse trains, one channel after the other within each 20 ms frame ----
  void build_frame() {
    edges.clear();
    edge_i = 0;
    double t_us = 0;
    for (int ch = 0; ch < kRxChannels; ++ch) {
      double w = glitch_us[ch] > 0 ? glitch_us[ch] : stick[ch];
      glitch_us[ch] = 0;
      if (!wire_cut[ch] && w > 0) {
        edges.push_back({frame_start + (uint64_t)std::llround(t_us * 16), (uint8_t)ch, true});
        edges.push_back({frame_start + (uint64_t)std::llround((t_us + w) * 16), (uint8_t)ch, false});
      }
      t_us += w + kRxGapUs;
    }
  }
  static uint64_t rx_cb(avr_t* avr, uint64_t, void*) {
    Impl* s = of(avr);
    const uint64_t t = s->now();
    while (s->edge_i < s->edges.size() && s->edges[s->edge_i].at <= t) {
      const Edge& e = s->edges[s->edge_i++];
      if (e.high && s->wire_cut[e.ch]) continue;
      s->set_rx_pin(e.ch, e.high);
    }
    if (s->edge_i >= s->edges.size()) {
      s->frame_start += (uint64_t)(kRxFrameS * kFcpu);
      s->build_frame();
      s->next_rx = s->edges.empty() ? s->frame_start : std::min(s->edges[0].at, s->frame_start);
      if (s->edges.empty()) s->edge_i = 0;
    } else {
      s->next_rx = s->edges[s->edge_i].at;
    }
    if (s->next_rx <= t) s->next_rx = t + 1;
    return s->to_avr(s->next_rx);
  }
  void set_rx_pin(int ch, bool high) {
    pin_high[ch] = high;
    board->set_input_pin('K', (uint8_t)ch, high);
  }

  // ---- GPS: one byte per 10 bit times at 4800 baud; a second's sentences 100 ms after it ----
  static uint64_t gps_cb(avr_t* avr, uint64_t, void*) {
    Impl* s = of(avr);
    const uint64_t byte_cycles = (uint64_t)(kFcpu * 10 / 4800);
    const uint64_t t = s->now();
    const uint64_t second_at = (uint64_t)((double)s->gps_second * kFcpu + 0.1 * kFcpu);
    if (t >= second_at) {
      s->queue_gps_second();
      ++s->gps_second;
    }
    if (!s->gps_q.empty()) {
      // A byte goes on the wire only when simavr's receiver has taken the last one: its RX
      // pump, not our clock, then paces delivery (at the UBRR2 baud), and nothing overruns.
      if (!s->gps_uart || s->gps_uart->input.read == s->gps_uart->input.write) {
        if (s->gps_in) avr_raise_irq(s->gps_in, s->gps_q.front());
        s->gps_q.pop_front();
        ++s->gps_bytes;
        s->next_gps = t + byte_cycles;
      } else {
        s->next_gps = t + 800;  // look again in 50 us
      }
    } else {
      s->next_gps = (uint64_t)((double)s->gps_second * kFcpu + 0.1 * kFcpu);
    }
    return s->to_avr(s->next_gps);
  }
  void queue_gps_second() {
    const model::Output o = quad.output();
    GpsFix fix;
    const double r_earth = 6371000.0;
    if (gps_second % 1 == 0) {  // a slowly wandering error, as a real receiver's
      gps_noise_n = 0.9 * gps_noise_n + 0.6 * gauss(rng);
      gps_noise_e = 0.9 * gps_noise_e + 0.6 * gauss(rng);
    }
    const double n = o.x[model::kX] + gps_noise_n, e = o.x[model::kY] + gps_noise_e;
    if (gps_mode != "outage") {
      gps_reported_n = n;
      gps_reported_e = e;
    }
    fix.lat_deg = opt.scenario.origin_lat_deg + n / r_earth * kRad2Deg;
    fix.lon_deg =
        opt.scenario.origin_lon_deg + e / (r_earth * std::cos(opt.scenario.origin_lat_deg / kRad2Deg)) * kRad2Deg;
    fix.alt_m = opt.scenario.origin_alt_m + o.altitude_m() + 0.5 * gauss(rng);
    const auto& raw = quad.raw();
    fix.ground_speed_m_s = std::hypot(raw[model::Quadcopter::kRawVn], raw[model::Quadcopter::kRawVe]);
    fix.course_deg =
        std::fmod(std::atan2(raw[model::Quadcopter::kRawVe], raw[model::Quadcopter::kRawVn]) * kRad2Deg + 360, 360);
    fix.valid = gps_mode != "outage";
    std::string text = em406a_second(fix, 12 * 3600.0 + (double)gps_second, gps_second % 5 == 0);
    if (gps_mode == "garbage") {
      for (char& c : text) {
        if (rng() % 7 == 0) c = (char)(rng() & 0xFF);  // torn bytes, checksums fail
      }
    }
    for (char c : text) gps_q.push_back((uint8_t)c);
  }

  // ---- USART1 <-> UDP ----
  static uint64_t u1_cb(avr_t* avr, uint64_t, void*) {
    Impl* s = of(avr);
    if (s->u1_q.empty()) return 0;
    if (s->u1_in) avr_raise_irq(s->u1_in, s->u1_q.front());
    s->u1_q.pop_front();
    s->next_u1 = s->now() + s->u1_byte_cycles();
    return s->u1_q.empty() ? 0 : s->to_avr(s->next_u1);
  }
  // One 8N1 frame from UBRRn and U2Xn (datasheet 22.3.1).
  uint64_t uart_byte_cycles(uint16_t ucsra, uint16_t ubrrl) const {
    uint32_t ubrr = avr->data[ubrrl] | ((avr->data[ubrrl + 1] & 0x0F) << 8);
    uint32_t div = (avr->data[ucsra] & 2) ? 8 : 16;
    return (uint64_t)10 * (ubrr + 1) * div;
  }
  uint64_t u1_byte_cycles() const { return uart_byte_cycles(0xC8, 0xCC); }
  void pump_udp() {
    std::string out = board->take_uart_output(1);
    if (udp < 0) return;
    if (!out.empty() && have_peer) {
      sendto(udp, out.data(), out.size(), 0, reinterpret_cast<sockaddr*>(&peer), sizeof peer);
    }
    uint8_t buf[512];
    for (;;) {
      sockaddr_in from{};
      socklen_t len = sizeof from;
      ssize_t n = recvfrom(udp, buf, sizeof buf, MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &len);
      if (n <= 0) break;
      peer = from;
      have_peer = true;
      const bool was_empty = u1_q.empty();
      for (ssize_t i = 0; i < n; ++i) u1_q.push_back(buf[i]);
      if (was_empty) {
        next_u1 = now() + 1;
        arm(next_u1, &Impl::u1_cb);
      }
    }
  }

  // ---- ESC outputs from Timer3/Timer4 (fast PWM mode 14, TOP = ICRn) ----
  static double prescale(uint8_t tccrb) {
    static const double k[8] = {0, 1, 8, 64, 256, 1024, 0, 0};
    return k[tccrb & 7];
  }
  uint16_t reg16(uint16_t lo) const { return (uint16_t)(avr->data[lo] | (avr->data[lo + 1] << 8)); }
  double decode_esc(uint16_t tccra_addr, uint8_t com1_bit, uint16_t ocr_addr, uint16_t ddr_addr,
                    uint8_t ddr_bit) const {
    const uint8_t a = avr->data[tccra_addr], b = avr->data[tccra_addr + 1];
    const bool mode14 = (a & 3) == 2 && ((b >> 3) & 3) == 3;
    const double ps = prescale(b);
    if (!mode14 || ps == 0 || !(a & (1 << com1_bit)) || !(avr->data[ddr_addr] & (1 << ddr_bit))) return 0;
    return (reg16(ocr_addr) + 1.0) * ps / 16.0;  // high for OCR + 1 timer counts
  }
  void decode_escs() {
    esc_us[0] = decode_esc(0x90, 3, 0x9C, 0x2D, 5);   // pin 3: OC3C, PE5
    esc_us[1] = decode_esc(0x90, 7, 0x98, 0x2D, 3);   // pin 5: OC3A, PE3
    esc_us[2] = decode_esc(0xA0, 7, 0xA8, 0x101, 3);  // pin 6: OC4A, PH3
    esc_us[3] = decode_esc(0xA0, 5, 0xAA, 0x101, 4);  // pin 7: OC4B, PH4
    const double ps = prescale(avr->data[0x91]);
    esc_frame_hz = ps != 0 ? kFcpu / ((reg16(0x96) + 1.0) * ps) : 0;
  }

  // ---- battery: pack volts through the divider to ADC0 (millivolts) ----
  void set_battery(double v) {
    battery_v = v;
    if (adc0) avr_raise_irq(adc0, (uint32_t)std::lround(std::min(5.0, v / kDividerRatio) * 1000.0));
  }

  // ---- the physics step: pilot, motors, model, sensors, console, assertions ----
  void physics_step() {
    const double dt = (double)step_cycles / kFcpu;
    const double t = now_s();
    board->correct_uart_timing();
    while (event_i < opt.scenario.events.size() && opt.scenario.events[event_i].t_s <= t + 1e-9) {
      apply(opt.scenario.events[event_i++]);
    }
    if (hold) fly_altitude(dt);
    decode_escs();
    model::Pulses p = {esc_us[0], esc_us[1], esc_us[2], esc_us[3]};
    if (t < gust_until_s) {  // left pair (3, 4) up, right pair (1, 2) down: rolls right
      for (int i = 0; i < 4; ++i) {
        if (p[i] > 0) p[i] += (i >= 2 ? gust_us : -gust_us);
      }
    }
    // The pack's voltage drives the motors: rotor speed goes with volts times the ESC's duty (a KV
    // motor), so above the ESC's minimum the pulse acts as if scaled by V / 16 V (the default
    // pack, on which the model's thrust figures hold). A tired pack needs more collective to hover.
    const double supply = battery_v / kNominalPackV, esc_min = quad.params().esc_min_pulse_us;
    for (double& pi : p) {
      if (pi > esc_min) pi = esc_min + (pi - esc_min) * supply;
    }
    quad.set_pulses_us(p);
    quad.step(dt);
    feed_sensors();
    const uint64_t t_us = now() / 16;
    gy80.set_time_us(t_us);
    if (spi && spi->slave()) spi->slave()->set_time_us(t_us);
    read_console();
    pump_udp();
    check_assertions(false);
    metrics(dt);
    if (now() >= next_trace) {
      record_trace();
      next_trace += trace_every;
    }
    if (opt.progress && (now() / step_cycles) % (uint64_t)opt.physics_hz == 0) progress_line(t);
    track_waypoints(t);
    if (now() >= end_cycle) {
      finished = true;
      attention = true;
    }
  }

  // On a terminal one line rewritten every simulated second; otherwise (a log, ctest) a line when
  // the phase or the firmware's state changes and every 10 simulated seconds.
  void progress_line(double t) {
    const std::string what =
        "phase=" + phase + " state=" + (status.state.empty() ? "?" : status.state) + (status.script ? " script" : "");
    // Progress on stderr: a line that cannot be written has nowhere else to go.
    if (progress_tty) {
      (void)std::fprintf(stderr, "\rquad-sitl: %s t=%.0f/%.0f s %s\033[K", opt.scenario.name.c_str(), t,
                         opt.scenario.duration_s, what.c_str());
      (void)std::fflush(stderr);
      return;
    }
    if (what == progress_shown && t - progress_shown_s < 10 - 1e-6) return;
    (void)std::fprintf(stderr, "quad-sitl: %s t=%.0f/%.0f s %s\n", opt.scenario.name.c_str(), t,
                       opt.scenario.duration_s, what.c_str());
    progress_shown = what;
    progress_shown_s = t;
  }

  void track_waypoints(double t) {
    const auto& wps = opt.scenario.waypoints;
    if (waypoint_i >= wps.size()) return;
    const model::Output o = quad.output();
    const double d = std::hypot(o.x[model::kX] - wps[waypoint_i].north_m, o.x[model::kY] - wps[waypoint_i].east_m);
    waypoint_closest_m[waypoint_i] = std::min(waypoint_closest_m[waypoint_i], d);
    if (d <= wps[waypoint_i].radius_m) {
      waypoint_reached_s[waypoint_i] = t;
      log_event("waypoint " + std::to_string(waypoint_i + 1) + " reached");
      ++waypoint_i;
    }
  }

  void fly_altitude(double dt) {
    // A person on the throttle stick: trim near hover, push on the height error, damp the climb.
    const double alt = quad.output().altitude_m();
    const double climb = -quad.raw()[model::Quadcopter::kRawVd];
    const double trim = kStickMin + airframe::kHoverCommand * (kStickMax - kStickMin);
    const double err = hold_alt - alt;
    hold_i = std::max(-150.0, std::min(150.0, hold_i + 25.0 * err * dt));
    const double u = trim + hold_i + 90.0 * err - 120.0 * climb;
    stick[0] = std::max((double)kStickMin, std::min((double)kStickMax, u));
  }

  void feed_sensors() {
    const model::Output o = quad.sensed_output();
    // The sensor board's axes: the body's, or as mounted tilted on the frame (board-tilt).
    const double deg = 3.14159265358979 / 180.0;
    const Eigen::Matrix3d mount_t =
        model::rotation_body_to_ned(opt.scenario.board_roll_deg * deg, opt.scenario.board_pitch_deg * deg, 0.0)
            .transpose();
    const auto& fb = o.specific_force_body_m_s2;
    const Eigen::Vector3d f = mount_t * Eigen::Vector3d(fb[0], fb[1], fb[2]);
    const Eigen::Vector3d w = mount_t * Eigen::Vector3d(o.x[model::kP], o.x[model::kQ], o.x[model::kR]);
    gy80.set_specific_force_m_s2(quad::Vec3f{(float)f[0], (float)f[1], (float)f[2]});
    gy80.set_rates_rad_s(quad::Vec3f{(float)w[0], (float)w[1], (float)w[2]});
    // Earth field (gauss, NED) of a mid-latitude site into body axes.
    const Eigen::Matrix3d r = model::rotation_body_to_ned(o.x[model::kRoll], o.x[model::kPitch], o.x[model::kYaw]);
    const Eigen::Vector3d b = mount_t * (r.transpose() * Eigen::Vector3d(0.216, 0.008, 0.424));
    gy80.set_field_gauss(quad::Vec3f{(float)b[0], (float)b[1], (float)b[2]});
    const double h = opt.scenario.origin_alt_m + o.altitude_m();
    gy80.set_pressure_pa(101325.0 * std::pow(1.0 - 2.25577e-5 * h, 5.25588));
  }

  // ---- faults and inputs ----
  void apply(const Event& e) {
    const auto& w = e.words;
    std::string all;
    for (const auto& x : w) all += (all.empty() ? "" : " ") + x;
    log_event(all);
    const std::string& c = w[0];
    auto num = [&](size_t i) { return std::strtod(w[i].c_str(), nullptr); };
    if (c == "throttle" || c == "roll" || c == "pitch" || c == "yaw") {
      const int ch = c == "throttle" ? 0 : c == "roll" ? 1 : c == "pitch" ? 2 : 3;
      stick[ch] = w[1] == "center" ? (ch == 0 ? kStickMin : kStickCenter) : num(1);
      if (ch == 0) hold = false;
    } else if (c == "kill") {
      stick[5] = w[1] == "run" ? kSwitchHigh : kSwitchLow;
    } else if (c == "script") {
      stick[4] = w[1] == "on" ? kSwitchHigh : kSwitchLow;
    } else if (c == "althold") {
      stick[6] = w[1] == "on" ? kSwitchHigh : kSwitchLow;
    } else if (c == "hold") {
      hold = w[1] != "off";
      if (hold) hold_alt = num(1);
    } else if (c == "radio" || c == "wire") {
      const bool cut = (c == "radio" ? w[1] == "lost" : w[2] == "cut");
      const int first = c == "radio" ? 0 : (int)num(1) - 1, last = c == "radio" ? kRxChannels - 1 : first;
      for (int ch = first; ch <= last; ++ch) {
        wire_cut[ch] = cut;
        if (cut && pin_high[ch]) set_rx_pin(ch, false);  // a cut wire reads low
      }
    } else if (c == "glitch") {
      glitch_us[(int)num(1) - 1] = num(2);
    } else if (c == "sensor") {
      static const char* names[4] = {"accel", "gyro", "mag", "baro"};
      static const uint8_t addr[4] = {devices::Adxl345Model::kAddress, devices::L3g4200dModel::kAddress,
                                      devices::Hmc5883lModel::kAddress, devices::Bmp085Model::kAddress};
      for (int i = 0; i < 4; ++i) {
        if (w[1] != names[i]) continue;
        for (int k = 0; k < 4; ++k) {
          if (devices::Gy80Board::kAddresses[k] != addr[i]) continue;
          sensor_fault[k] = w[2] == "ok" ? "" : w[2];
          gy80.model(addr[i])->set_absent(w[2] == "absent");
        }
      }
    } else if (c == "gps") {
      gps_mode = w[1] == "ok" ? "" : w[1];
    } else if (c == "sd") {
      if (spi) {
        spi->set_fault(w[1] == "pulled"    ? avrsim::SpiUnit::Fault::kPulled
                       : w[1] == "stalled" ? avrsim::SpiUnit::Fault::kStalled
                                           : avrsim::SpiUnit::Fault::kNone);
      }
    } else if (c == "battery") {
      set_battery(num(1));
    } else if (c == "stuck-loop") {
      avr->data[kTimsk5] &= (uint8_t) ~(1 << 1);  // OCIE5A: the loop tick never comes again
    } else if (c == "brownout") {
      brownout_pending = true;
      attention = true;
    } else if (c == "phase") {
      phase.clear();
      for (size_t i = 1; i < w.size(); ++i) phase += (i > 1 ? " " : "") + w[i];
    } else if (c == "gust") {
      gust_us = num(1);
      gust_until_s = now_s() + num(2);
    }
  }

  hal::fake::I2cDevice* lookup(uint8_t address) {
    for (int k = 0; k < 4; ++k) {
      if (devices::Gy80Board::kAddresses[k] == address && sensor_fault[k] == "garbage") return &garbage;
    }
    return gy80.device(address);
  }

  // ---- console: USART0 text, parsed status lines ----
  void read_console() {
    std::string out = board->take_uart_output(0);
    if (out.empty()) return;
    // A failed write stays in ferror(opt.console); its owner checks that when it closes it.
    if (opt.console) (void)std::fwrite(out.data(), 1, out.size(), opt.console);
    console += out;
    for (char ch : out) {
      if (ch == '\r') continue;
      if (ch != '\n') {
        if (line.size() < 512) line += ch;
        continue;
      }
      parse_line(line);
      line.clear();
    }
  }
  // A console figure; a garbled one (torn UART text) is NaN, unknown, never 0.
  static double number(const std::string& text) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    return end != text.c_str() && *end == '\0' ? v : NAN;
  }
  // "a,b,c": exactly n comma-separated figures.
  static bool numbers(const std::string& text, double* out, int n) {
    const char* p = text.c_str();
    for (int i = 0; i < n; ++i) {
      char* end = nullptr;
      out[i] = std::strtod(p, &end);
      if (end == p || *end != (i + 1 < n ? ',' : '\0')) return false;
      p = end + 1;
    }
    return true;
  }
  static bool field(const std::string& l, const std::string& key, std::string* v) {
    size_t p = l.find(" " + key + "=");
    if (p == std::string::npos) {
      if (l.compare(0, key.size() + 1, key + "=") != 0) return false;
      p = 0;
    } else {
      p += 1;
    }
    p += key.size() + 1;
    size_t e = l.find(' ', p);
    *v = l.substr(p, e == std::string::npos ? std::string::npos : e - p);
    return true;
  }
  void parse_line(const std::string& l) {
    std::string v;
    static const char* states[] = {"disarmed", "armed", "failsafe-hold", "failsafe-descend"};
    for (const char* st : states) {
      const size_t n = std::strlen(st);
      if (l.compare(0, n, st) == 0 && l.size() > n && l[n] == ' ') {
        ++status.lines;
        status.last_flight_line = l;
        if (status.state != st) log_event(std::string("firmware state ") + st);
        status.state = st;
        if (field(l, "rx", &v)) status.rx = v;
        if (field(l, "cal", &v)) status.cal = v;
        if (field(l, "imu", &v)) status.imu = (double)std::strtol(v.c_str(), nullptr, 16);
        status.script = l.size() >= 7 && l.compare(l.size() - 7, 7, " script") == 0;
        double ne[2] = {NAN, NAN};
        if (field(l, "ne", &v) && numbers(v, ne, 2)) {
          status.fw_north = ne[0];
          status.fw_east = ne[1];
        } else {
          status.fw_north = status.fw_east = NAN;
        }
        if (field(l, "rpy", &v)) {
          double rpy[3] = {NAN, NAN, NAN};
          if (numbers(v, rpy, 3)) {
            status.fw_roll = rpy[0];
            status.fw_pitch = rpy[1];
            status.fw_yaw = rpy[2];
          }
        }
        return;
      }
    }
    if (l.compare(0, 5, "loop ") == 0) {
      status.last_loop_line = l;
      if (field(l, "overruns", &v)) status.fw_overruns = number(v);
      if (field(l, "missed", &v)) status.fw_missed = number(v);
      if (field(l, "failsafes", &v)) status.failsafes = number(v);
      if (field(l, "i2c-recoveries", &v)) status.i2c_recoveries = number(v);
      if (field(l, "max", &v)) status.fw_loop_max = std::max(status.fw_loop_max, number(v));
      if (field(l, "avg", &v)) status.fw_loop_avg = number(v);
      return;
    }
    if (l.compare(0, 7, "quadfc ") == 0) log_event("banner: " + l);
    if (l.compare(0, 15, "arming refused:") == 0 || l.compare(0, 6, "fatal:") == 0 ||
        l.compare(0, 12, "over budget:") == 0 || l.compare(0, 4, "imu:") == 0) {
      log_event("console: " + l);
    }
  }

  // ---- quantities and assertions ----
  Value quantity(const std::string& q) {
    Value v;
    const model::Output o = quad.output();
    auto num = [&](double x) {
      v.num = x;
      return v;
    };
    auto str = [&](const std::string& s) {
      v.numeric = false;
      v.str = s;
      return v;
    };
    if (q == "roll") return num(o.x[model::kRoll] * kRad2Deg);
    if (q == "pitch") return num(o.x[model::kPitch] * kRad2Deg);
    if (q == "yaw") return num(o.x[model::kYaw] * kRad2Deg);
    if (q == "altitude") return num(o.altitude_m());
    if (q == "climb") return num(-quad.raw()[model::Quadcopter::kRawVd]);
    if (q == "speed") {
      const auto& r = quad.raw();
      return num(std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]));
    }
    if (q == "rotor_min") return num(*std::min_element(o.rotor_rad_s.begin(), o.rotor_rad_s.end()));
    if (q == "rotor_max") return num(*std::max_element(o.rotor_rad_s.begin(), o.rotor_rad_s.end()));
    if (q == "on_ground") return num(o.on_ground ? 1 : 0);
    if (q == "north") return num(o.x[model::kX]);
    if (q == "east") return num(o.x[model::kY]);
    if (q == "distance") return num(std::hypot(o.x[model::kX], o.x[model::kY]));
    if (q == "waypoints_reached") return num((double)waypoint_i);
    if (q.size() == 4 && q.compare(0, 3, "esc") == 0) return num(esc_us[q[3] - '1']);
    if (q == "esc_min") return num(*std::min_element(esc_us, esc_us + 4));
    if (q == "esc_max") return num(*std::max_element(esc_us, esc_us + 4));
    if (q == "state") return str(status.state);
    if (q == "rx") return str(status.rx);
    if (q == "cal") return str(status.cal);
    if (q == "imu") return num(status.imu);
    if (q == "fw_roll") return num(status.fw_roll);
    if (q == "fw_pitch") return num(status.fw_pitch);
    if (q == "fw_yaw") return num(status.fw_yaw);
    if (q == "fw_overruns") return num(status.fw_overruns);
    if (q == "fw_missed") return num(status.fw_missed);
    if (q == "failsafes") return num(status.failsafes);
    if (q == "i2c_recoveries") return num(status.i2c_recoveries);
    if (q == "fw_loop_max") return num(status.fw_loop_max);
    if (q == "console") return str(console);
    if (q == "status_lines") return num(status.lines);
    if (q == "max_loop_cycles") return num((double)loop.max * (loop.n ? 1 : 0));
    if (q == "mean_loop_cycles") return num(loop.n ? loop.sum / (double)loop.n : 0);
    if (q == "p99_loop_cycles") return num((double)loop.percentile(0.99));
    if (q == "loop_overruns") return num((double)loop_overruns);
    if (q == "tick_jitter_cycles") return num(jitter.n ? (double)jitter.max : 0);
    if (q == "iterations") return num((double)loop.n);
    if (q == "resets") return num(resets);
    if (q == "stack_bytes") return num((double)std::max(stack_high_water, scan_stack()));
    if (q == "twi_bytes") return num((double)twi->stats().bytes);
    if (q == "spi_bytes") return num(spi ? (double)spi->stats().bytes : 0);
    return num(NAN);
  }
  static bool holds(const Condition& c, const Value& v) {
    if (c.op == "contains") return !v.numeric && v.str.find(c.text) != std::string::npos;
    if (!v.numeric) {
      if (v.str.empty()) return false;  // no status line yet: unknown, neither == nor !=
      const bool eq = v.str == c.text;
      return c.op == "==" ? eq : c.op == "!=" ? !eq : false;
    }
    double x = c.absolute ? std::fabs(v.num) : v.num;
    if (std::isnan(x)) return false;
    const double y = c.number;
    if (c.op == "<") return x < y;
    if (c.op == "<=") return x <= y;
    if (c.op == ">") return x > y;
    if (c.op == ">=") return x >= y;
    if (c.op == "==") return x == y;
    if (c.op == "!=") return x != y;
    return false;
  }
  void decide(size_t i, bool passed, const Value& v) {
    Result& r = results[i];
    r.decided = true;
    r.passed = passed;
    r.t_s = now_s();
    r.value = v;
  }
  void check_assertions(bool at_end) {
    const double t = now_s() + 1e-9;
    for (size_t i = 0; i < opt.scenario.assertions.size(); ++i) {
      const Assertion& a = opt.scenario.assertions[i];
      Result& r = results[i];
      if (r.decided) continue;
      switch (a.kind) {
        case Assertion::Kind::kAt:
          if (t >= a.t0_s) {
            Value v = quantity(a.cond.quantity);
            decide(i, holds(a.cond, v), v);
          }
          break;
        case Assertion::Kind::kBy:
          if (t < a.t0_s) break;
          if (t <= a.t1_s + 1e-3) {
            Value v = quantity(a.cond.quantity);
            if (holds(a.cond, v)) decide(i, true, v);
          } else {
            decide(i, false, quantity(a.cond.quantity));
          }
          break;
        case Assertion::Kind::kDuring:
          if (t >= a.t0_s && t <= a.t1_s + 1e-3) {
            Value v = quantity(a.cond.quantity);
            if (!holds(a.cond, v)) decide(i, false, v);
            else r.value = v;
          } else if (t > a.t1_s + 1e-3) {
            decide(i, true, r.value);
          }
          break;
        case Assertion::Kind::kEnd:
          if (at_end) {
            Value v = quantity(a.cond.quantity);
            decide(i, holds(a.cond, v), v);
          }
          break;
      }
      if (at_end && !r.decided) decide(i, a.kind == Assertion::Kind::kDuring, quantity(a.cond.quantity));
    }
  }

  void metrics(double dt) {
    const model::Output o = quad.output();
    if (status.state == "armed" || status.state.compare(0, 8, "failsafe") == 0) armed_s += dt;
    max_abs_roll = std::max(max_abs_roll, std::fabs(o.x[model::kRoll]) * kRad2Deg);
    max_abs_pitch = std::max(max_abs_pitch, std::fabs(o.x[model::kPitch]) * kRad2Deg);
    max_alt = std::max(max_alt, o.altitude_m());
  }
  void record_trace() {
    const model::Output o = quad.output();
    TraceRow r;
    r.t_s = now_s();
    r.roll_deg = o.x[model::kRoll] * kRad2Deg;
    r.pitch_deg = o.x[model::kPitch] * kRad2Deg;
    r.yaw_deg = o.x[model::kYaw] * kRad2Deg;
    r.alt_m = o.altitude_m();
    r.fw_roll_deg = status.fw_roll;
    r.fw_pitch_deg = status.fw_pitch;
    r.north_m = o.x[model::kX];
    r.east_m = o.x[model::kY];
    r.gps_north_m = gps_reported_n;
    r.gps_east_m = gps_reported_e;
    r.fw_north_m = status.fw_north;
    r.fw_east_m = status.fw_east;
    for (int i = 0; i < 4; ++i) r.esc_us[i] = esc_us[i];
    for (int i = 0; i < kRxChannels; ++i) r.stick_us[i] = wire_cut[i] ? 0 : stick[i];
    trace.push_back(r);
  }

  // ---- profiling: ISR entry/exit, loop tick, sleep, stack ----
  static void isr_cb(avr_irq_t*, uint32_t value, void* param) {
    Hook* h = static_cast<Hook*>(param);
    Impl* s = h->self;
    const uint64_t t = s->now();
    if (value) {
      s->isr_entry[h->vector] = t;
      if (h->vector == kTimer5CompaVector) s->on_tick(t);
    } else {
      auto it = s->isr_entry.find(h->vector);
      if (it != s->isr_entry.end()) {
        s->isr[h->vector].add(t - it->second);
        s->isr_entry.erase(it);
      }
    }
  }
  // The loop period the image was built with: sched::LoopStats keeps it as its first member
  // (firmware/app.cpp: g_loop_stats, set from config::kLoopPeriodCycles by its constructor).
  uint64_t period_cycles() {
    if (!loop_period_cycles) {
      for (const auto& kv : symbols) {
        if (kv.first.find("g_loop_stats") == std::string::npos || kv.second.value < 0x800000) continue;
        const uint32_t a = kv.second.value - 0x800000;
        loop_period_cycles = ram16(a) | (ram16(a + 2) << 16);
      }
      if (!loop_period_cycles) loop_period_cycles = 160000;  // an image without the symbol: 100 Hz
    }
    return loop_period_cycles;
  }
  void on_tick(uint64_t t) {
    if (in_iteration) ++loop_overruns;  // the previous iteration has not slept yet
    const uint64_t period = period_cycles();
    if (last_tick_at) {
      const uint64_t d = t - last_tick_at;
      tick_interval.add(d);
      jitter.add(d > period ? d - period : period - d);
    }
    last_tick_at = t;
    if (!in_iteration) tick_at = t;
    in_iteration = true;
  }
  static void sleep_cb(avr_t* avr, uint64_t) {
    Impl* s = of(avr);
    if (s->in_iteration) {
      s->in_iteration = false;
      const uint64_t busy = s->now() - s->tick_at;
      const bool worst = busy > s->loop.max || !s->loop.n;
      s->loop.add(busy);
      // Every task that ran in this iteration has finished: its last_us is this run's.
      s->sample_tasks(worst ? &s->worst_iteration : nullptr);
      if (worst) {
        s->worst_iteration_cycles = busy;
        s->worst_iteration_at = s->tick_at;
      }
    }
  }
  // NOLINTNEXTLINE(readability-make-member-function-const): it writes the simulated chip's RAM
  void paint_stack() {
    if (!heap_start) return;
    for (uint32_t a = heap_start; a <= kRamEnd; ++a) avr->data[a] = kPaint;
  }
  size_t scan_stack() const {
    if (!heap_start) return 0;
    uint32_t a = heap_start;
    while (a <= kRamEnd && avr->data[a] == kPaint) ++a;
    return kRamEnd + 1 - a;
  }
  static void reset_cb(avr_t* avr) {
    Impl* s = of(avr);
    if (s->chip_reset) s->chip_reset(avr);
    s->cycle_at_reset = avr->cycle;  // simavr zeroes the counter after this hook
    s->reset_seen = true;
    s->attention = true;
  }
  void after_reset() {
    // simavr 1.6 zeroes the cycle counter at the end of avr_reset(), after its peripherals
    // re-armed their timers on the old count: put the count back, time stays monotonic and
    // those timers fire when they should.
    if (avr->cycle < cycle_at_reset) avr->cycle += cycle_at_reset;
    reset_seen = false;
    ++resets;
    for (uint8_t i = 0; i < 8; ++i) avr_extint_set_strict_lvl_trig(avr, i, 0);  // reset restores it
    stack_high_water = std::max(stack_high_water, scan_stack());
    paint_stack();
    twi->reset();
    if (spi) spi->reset();
    in_iteration = false;
    last_tick_at = 0;
    isr_entry.clear();
    for (int ch = 0; ch < kRxChannels; ++ch) board->set_input_pin('K', (uint8_t)ch, pin_high[ch]);
    set_battery(battery_v);
    const uint8_t mcusr = avr->data[kMcusr];
    char b[64];
    (void)std::snprintf(b, sizeof b, "chip reset (MCUSR 0x%02X)", mcusr);  // 27 characters
    log_event(b);
    arm_all();
  }

  static void quiet_logger(avr_t*, const int level, const char* format, va_list ap) {
    if (level <= LOG_ERROR) {
      // Diagnostics on stderr: one that cannot be written has nowhere else to go.
      (void)std::fputs("quad-sitl: simavr: ", stderr);
      (void)std::vfprintf(stderr, format, ap);
    }
  }

  bool setup(std::string* error) {
    avr_global_logger_set(&Impl::quiet_logger);  // simavr's chatter ("Loaded ...") off stdout
    board = avrsim::Board::load(opt.elf, error);
    if (!board) return false;
    avr = board->avr();
    avr->custom.data = this;
    avr->log = LOG_NONE;
    if (!avrsim::read_elf_symbols(opt.elf, &symbols, error)) return false;
    // The stack may grow down to the end of the static data (.data, .bss, .noinit): no heap.
    for (const char* name : {"__heap_start", "_end", "__bss_end"}) {
      auto hs = symbols.find(name);
      if (hs != symbols.end() && hs->second.value >= 0x800000) {
        heap_start = (uint16_t)(hs->second.value - 0x800000);
        break;
      }
    }
    find_tasks();
    if (!opt.blank_eeprom && !opt.scenario.blank_eeprom) {
      const calibration::Calibration c = calibration::ideal_board(
          stick_mapping::Config(), (uint16_t)airframe::kPulseMin_us, (uint16_t)airframe::kPulseMax_us);
      std::vector<uint8_t> image(storage::footprint(calibration::kRecord));
      storage::encode(calibration::kRecord, &c, image.data());
      avr_eeprom_desc_t ee = {image.data(), calibration::kRecord.address, (uint32_t)image.size()};
      avr_ioctl(avr, AVR_IOCTL_EEPROM_SET, &ee);
    }
    loop.keep = true;
    rng.seed(opt.scenario.seed);
    board->install_pcint2();
    twi.reset(new avrsim::TwiUnit(avr, [this](uint8_t a) { return lookup(a); }));
    spi.reset(new avrsim::SpiUnit(avr, 'B', 0));
    // Sensor imperfections, seeded from the scenario (the models' data rates and quirks are theirs).
    const uint32_t seed = opt.scenario.seed;
    gy80.gyro.set_noise_rad_s(0.0015, seed * 4 + 1);
    gy80.gyro.set_zero_rate_level_rad_s(0.012, -0.009, 0.006);
    gy80.accel.set_noise_m_s2(0.04, seed * 4 + 2);
    gy80.mag.set_noise_gauss(0.002, seed * 4 + 3);
    gy80.baro.set_noise_pa(2.0, seed * 4 + 4);
    gy80.set_temperature_c(25.0);
    quad.reset_on_ground();
    feed_sensors();
    // I/O wiring
    gps_in = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('2'), UART_IRQ_INPUT);
    for (avr_io_t* io = avr->io_port; io; io = io->next) {
      if (io->kind && std::string(io->kind) == "uart" && reinterpret_cast<avr_uart_t*>(io)->name == '2') {
        gps_uart = reinterpret_cast<avr_uart_t*>(io);
      }
    }
    u1_in = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('1'), UART_IRQ_INPUT);
    adc0 = avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC0);
    avr->vcc = avr->avcc = avr->aref = 5000;
    set_battery(opt.scenario.battery_v);
    if (opt.udp_port > 0) {
      udp = socket(AF_INET, SOCK_DGRAM, 0);
      sockaddr_in a{};
      a.sin_family = AF_INET;
      a.sin_port = htons((uint16_t)opt.udp_port);
      a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      if (udp < 0 || bind(udp, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        *error = "cannot bind UDP port " + std::to_string(opt.udp_port) + " on 127.0.0.1";
        return false;
      }
    }
    // profiling hooks: every registered vector's "running" irq, the sleep callback, resets
    for (int i = 0; i < avr->interrupts.vector_count; ++i) {
      avr_int_vector_t* v = avr->interrupts.vector[i];
      if (!v || !v->vector) continue;
      bool dup = false;
      for (const auto& h : hooks) dup = dup || h->vector == v->vector;
      if (dup) continue;  // the last registered one (ours) is the one raised
      hooks.emplace_back(new Hook{this, v->vector});
    }
    for (auto& h : hooks) {
      for (int i = avr->interrupts.vector_count - 1; i >= 0; --i) {
        avr_int_vector_t* v = avr->interrupts.vector[i];
        if (v && v->vector == h->vector) {
          avr_irq_register_notify(v->irq + AVR_INT_IRQ_RUNNING, &Impl::isr_cb, h.get());
          break;
        }
      }
    }
    avr->sleep = &Impl::sleep_cb;
    chip_reset = avr->reset;
    avr->reset = &Impl::reset_cb;
    paint_stack();
    if (!opt.vcd_path.empty() && !setup_vcd(error)) return false;
    // timers
    step_cycles = (uint64_t)std::llround(kFcpu / opt.physics_hz);
    end_cycle = (uint64_t)std::llround(opt.scenario.duration_s * kFcpu);
    trace_every = (uint64_t)std::llround(kFcpu / opt.trace_hz);
    progress_tty = isatty(STDERR_FILENO) != 0;
    waypoint_reached_s.assign(opt.scenario.waypoints.size(), NAN);
    waypoint_closest_m.assign(opt.scenario.waypoints.size(), INFINITY);
    next_step = step_cycles;
    frame_start = (uint64_t)(0.005 * kFcpu);  // the receiver's first frame 5 ms after power-up
    build_frame();
    next_rx = edges.empty() ? frame_start : edges[0].at;
    next_gps = (uint64_t)(0.1 * kFcpu);
    arm_all();
    results.assign(opt.scenario.assertions.size(), Result());
    if (opt.gdb) {
      avr->gdb_port = 1234;
      if (avr_gdb_init(avr) != 0) {
        *error = "cannot listen for gdb on port 1234";
        return false;
      }
      avr->state = cpu_Stopped;
      (void)std::fprintf(stderr, "quad-sitl: waiting for avr-gdb on port 1234 (target remote :1234)\n");
    }
    return true;
  }

  bool setup_vcd(std::string* error) {
    vcd.reset(new avr_vcd_t);
    std::memset(vcd.get(), 0, sizeof(avr_vcd_t));
    if (avr_vcd_init(avr, opt.vcd_path.c_str(), vcd.get(), 1000) != 0) {
      *error = "cannot write " + opt.vcd_path;
      vcd.reset();
      return false;
    }
    static const char* names[] = {"twi_status", "spi_cs"};
    trace_irqs = avr_alloc_irq(&avr->irq_pool, 0, 2, names);
    twi->set_trace_irq(trace_irqs);
    struct Pin {
      char port;
      int bit;
      const char* name;
    };
    static const Pin pins[] = {{'E', 5, "esc1_pin3"}, {'E', 3, "esc2_pin5"},    {'H', 3, "esc3_pin6"},
                               {'H', 4, "esc4_pin7"}, {'K', 0, "rx1_throttle"}, {'K', 1, "rx2_roll"},
                               {'K', 2, "rx3_pitch"}, {'K', 3, "rx4_yaw"},      {'K', 4, "rx5_script"},
                               {'K', 5, "rx6_kill"},  {'B', 0, "sd_cs_pin53"},  {'B', 7, "led_pin13"}};
    for (const Pin& p : pins) {
      avr_irq_t* irq = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ(p.port), p.bit);
      if (irq) avr_vcd_add_signal(vcd.get(), irq, 1, p.name);
    }
    avr_vcd_add_signal(vcd.get(), trace_irqs, 8, "twi_status");
    avr_vcd_start(vcd.get());
    return true;
  }

  // The firmware's task table and its statistics (firmware/app.cpp: kTasks, g_task_stats), found
  // by symbol; layouts as avr-gcc lays them out (no padding, 16-bit pointers). The table is in
  // flash (PROGMEM); an image with it in SRAM (before 0.2.0) is read there.
  const Symbol* task_specs = nullptr;
  const Symbol* task_stats = nullptr;
  std::vector<uint32_t> task_runs_seen;
  std::vector<Spread> task_us;  // every run's duration, sampled from last_us after it ran
  void find_tasks() {
    for (const auto& kv : symbols) {
      if (kv.first.find("kTasks") != std::string::npos) task_specs = &kv.second;
      if (kv.first.find("g_task_stats") != std::string::npos && kv.second.value >= 0x800000) task_stats = &kv.second;
    }
    if (!task_specs || !task_stats || task_specs->size % 8 || task_stats->size % 10 ||
        task_specs->size / 8 != task_stats->size / 10) {
      task_specs = task_stats = nullptr;
      return;
    }
    task_runs_seen.assign(task_specs->size / 8, 0);
    Spread kept;
    kept.keep = true;
    task_us.assign(task_specs->size / 8, kept);
  }
  uint32_t ram16(uint32_t a) const { return (uint32_t)(avr->data[a] | (avr->data[a + 1] << 8)); }
  // A 16-bit field of task spec i (byte offset `at`), from flash or SRAM, wherever the table is.
  uint32_t spec16(uint32_t i, uint32_t at) const {
    const uint32_t v = task_specs->value;
    if (v < 0x800000) return (uint32_t)(avr->flash[v + 8 * i + at] | (avr->flash[v + 8 * i + at + 1] << 8));
    return ram16(v - 0x800000 + 8 * i + at);
  }
  // Called when the loop goes to sleep, so every run is seen at any loop rate. `ran`: the tasks of
  // this iteration.
  void sample_tasks(std::vector<std::pair<size_t, uint32_t>>* ran = nullptr) {
    if (!task_stats) return;
    if (ran) ran->clear();
    for (size_t i = 0; i < task_runs_seen.size(); ++i) {
      const uint32_t st = task_stats->value - 0x800000 + 10 * (uint32_t)i;
      const uint32_t runs = ram16(st) | (ram16(st + 2) << 16);
      if (runs != task_runs_seen[i]) {
        if (runs > task_runs_seen[i]) {
          task_us[i].add(ram16(st + 4));
          if (ran) ran->push_back({i, ram16(st + 4)});
        }
        task_runs_seen[i] = runs;
      }
    }
  }
  std::string task_name(uint32_t i) const {
    std::string name;
    for (uint32_t a = spec16(i, 6); a < avr->flashend && avr->flash[a] && name.size() < 32; ++a)
      name += (char)avr->flash[a];
    return name;
  }
  nlohmann::json worst_iteration_json() const {
    nlohmann::json tasks = nlohmann::json::array();
    if (task_specs)
      for (const auto& r : worst_iteration) tasks.push_back({{"name", task_name((uint32_t)r.first)}, {"us", r.second}});
    return {{"cycles", worst_iteration_cycles}, {"t_s", (double)worst_iteration_at / 16e6}, {"tasks", tasks}};
  }

  nlohmann::json tasks_json() {
    nlohmann::json out = nlohmann::json::array();
    const Symbol* specs = task_specs;
    const Symbol* stats = task_stats;
    if (!specs || !stats) return out;
    const uint32_t n = specs->size / 8;
    for (uint32_t i = 0; i < n; ++i) {
      // sched::TaskSpec on avr-gcc: run (2), rate_hz (2), budget_us (2), name (2, flash)
      const uint32_t st = stats->value - 0x800000 + 10 * i;
      out.push_back({{"name", task_name(i)},
                     {"rate_hz", spec16(i, 2)},
                     {"budget_us", spec16(i, 4)},
                     {"runs", ram16(st) | (ram16(st + 2) << 16)},
                     {"max_us", ram16(st + 6)},
                     {"max_cycles", ram16(st + 6) * 16},
                     {"overruns", ram16(st + 8)},
                     {"p99_us", task_us[i].percentile(0.99)},
                     {"mean_us", task_us[i].n ? std::round(task_us[i].sum / (double)task_us[i].n * 10) / 10 : 0.0},
                     {"mean_cycles", task_us[i].n ? std::round(task_us[i].sum / (double)task_us[i].n * 16) : 0.0}});
    }
    return out;
  }
};

Simulation::Simulation() : impl_(new Impl) {}
Simulation::~Simulation() {
  if (impl_->vcd) avr_vcd_close(impl_->vcd.get());
  if (impl_->udp >= 0) close(impl_->udp);
  // the units go before the chip they hook into
  impl_->twi.reset();
  impl_->spi.reset();
}

std::unique_ptr<Simulation> Simulation::create(const Options& options, std::string* error) {
  std::unique_ptr<Simulation> s(new Simulation());
  s->impl_->opt = options;
  if (!(options.physics_hz >= 1000 && options.physics_hz <= 100000)) {
    *error = "physics rate must be 1000..100000 Hz";
    return nullptr;
  }
  if (!s->impl_->setup(error)) return nullptr;
  return s;
}

void Simulation::attach_spi(avrsim::SpiSlave* slave) {
  if (impl_->spi) impl_->spi->attach(slave);
}

bool Simulation::run(std::string* error) {
  Impl& s = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  avr_t* avr = s.avr;
  bool ok = true;
  while (!s.finished) {
    while (!s.attention) {
      const int st = avr_run(avr);
      if (st == cpu_Done || st == cpu_Crashed) {
        s.log_event(st == cpu_Done ? "cpu stopped (sleep with interrupts off)" : "cpu crashed");
        if (st == cpu_Crashed) {
          *error = "the image crashed at pc 0x" + [&] {
            char b[16];
            (void)std::snprintf(b, sizeof b, "%05X", (unsigned)avr->pc);  // 5 of 16: a 17-bit pc
            return std::string(b);
          }();
          ok = false;
        }
        s.finished = true;
        break;
      }
    }
    s.attention = false;
    if (s.reset_seen) s.after_reset();
    if (s.brownout_pending) {
      s.brownout_pending = false;
      s.reset_seen = false;
      avr_reset(avr);               // runs reset_cb
      avr->data[kMcusr] |= 1 << 2;  // BORF
      s.after_reset();
    }
  }
  s.read_console();
  s.check_assertions(true);
  if (s.opt.progress && s.progress_tty) (void)std::fputc('\n', stderr);  // end the rewritten line
  s.stack_high_water = std::max(s.stack_high_water, s.scan_stack());
  s.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.cpu_s = (double)(std::clock() - c0) / CLOCKS_PER_SEC;
  return ok;
}

int Simulation::failed_assertions() const {
  int n = 0;
  for (const auto& r : impl_->results) n += r.decided && r.passed ? 0 : 1;
  return n;
}

const std::string& Simulation::console_text() const { return impl_->console; }
const std::vector<TraceRow>& Simulation::trace() const { return impl_->trace; }
double Simulation::wall_seconds() const { return impl_->wall_s; }
double Simulation::cpu_seconds() const { return impl_->cpu_s; }
double Simulation::simulated_seconds() const { return impl_->now_s(); }

nlohmann::json Simulation::summary() const {
  Impl& s = *impl_;
  nlohmann::json j;
  j["scenario"] = s.opt.scenario.name;
  j["seed"] = s.opt.scenario.seed;
  j["simulated_s"] = std::round(s.now_s() * 1e4) / 1e4;
  j["cycles"] = s.now();
  j["physics_hz"] = s.opt.physics_hz;
  nlohmann::json as = nlohmann::json::array();
  int failed = 0;
  for (size_t i = 0; i < s.opt.scenario.assertions.size(); ++i) {
    const Assertion& a = s.opt.scenario.assertions[i];
    const auto& r = s.results[i];
    static const char* kinds[] = {"at", "by", "from", "end"};
    nlohmann::json row = {{"line", a.line},
                          {"kind", kinds[(int)a.kind]},
                          {"condition", a.cond.source},
                          {"passed", r.passed},
                          {"t_s", std::round(r.t_s * 1e4) / 1e4}};
    if (a.kind == Assertion::Kind::kAt || a.kind == Assertion::Kind::kDuring) row["t0_s"] = a.t0_s;
    if (a.kind != Assertion::Kind::kEnd && a.kind != Assertion::Kind::kAt) row["t1_s"] = a.t1_s;
    if (a.cond.quantity != "console") {
      if (r.value.numeric) {
        row["value"] = std::isfinite(r.value.num) ? nlohmann::json(std::round(r.value.num * 1000) / 1000)
                                                  : nlohmann::json(nullptr);
      } else {
        row["value"] = r.value.str;
      }
    }
    failed += r.passed ? 0 : 1;
    as.push_back(row);
  }
  j["assertions"] = as;
  j["passed"] = failed == 0;
  j["failed"] = failed;
  nlohmann::json timing;
  timing["loop_busy_cycles"] = s.loop.json();
  timing["loop_overruns"] = s.loop_overruns;
  timing["tick_interval_cycles"] = s.tick_interval.json();
  timing["tick_jitter_cycles"] = s.jitter.json();
  timing["period_cycles"] = s.period_cycles();
  timing["tasks"] = s.tasks_json();
  timing["worst_iteration"] = s.worst_iteration_json();
  nlohmann::json isr = nlohmann::json::object();
  for (const auto& kv : s.isr) {
    const char* n = vector_name(kv.first);
    isr[n ? n : ("vector_" + std::to_string(kv.first))] = kv.second.json();
  }
  timing["isr_cycles"] = isr;
  j["timing"] = timing;
  j["stack"] = {
      {"high_water_bytes", s.stack_high_water},
      {"sram_bytes", 8192},
      {"static_bytes", s.heap_start ? s.heap_start - kSramStart : 0},
      {"free_bytes_at_worst", s.heap_start ? (long)(kRamEnd + 1 - s.heap_start) - (long)s.stack_high_water : 0}};
  const auto& tw = s.twi->stats();
  j["bus"]["twi"] = {{"scl_hz", std::round(kFcpu / s.twi->scl_period_cycles())},
                     {"starts", tw.starts},
                     {"repeated_starts", tw.repeated_starts},
                     {"stops", tw.stops},
                     {"bytes", tw.bytes},
                     {"busy_cycles", tw.busy_cycles}};
  if (s.spi) {
    const auto& sp = s.spi->stats();
    j["bus"]["spi"] = {{"attached", s.spi->slave() != nullptr},
                       {"bytes", sp.bytes},
                       {"busy_cycles", sp.busy_cycles},
                       {"selects", sp.selects},
                       {"collisions", sp.collisions}};
  }
  j["gps_bytes_sent"] = s.gps_bytes;
  j["esc_frame_hz"] = std::round(s.esc_frame_hz * 10) / 10;
  const model::Output o = s.quad.output();
  j["flight"] = {{"max_abs_roll_deg", std::round(s.max_abs_roll * 100) / 100},
                 {"max_abs_pitch_deg", std::round(s.max_abs_pitch * 100) / 100},
                 {"max_altitude_m", std::round(s.max_alt * 1000) / 1000},
                 {"final_altitude_m", std::round(o.altitude_m() * 1000) / 1000},
                 {"final_north_m", std::round(o.x[model::kX] * 1000) / 1000},
                 {"final_east_m", std::round(o.x[model::kY] * 1000) / 1000},
                 {"last_touchdown_m_s", std::round(s.quad.last_touchdown_speed_m_s() * 1000) / 1000},
                 {"armed_or_failsafe_s", std::round(s.armed_s * 1000) / 1000}};
  nlohmann::json wps = nlohmann::json::array();
  for (size_t i = 0; i < s.opt.scenario.waypoints.size(); ++i) {
    const Waypoint& w = s.opt.scenario.waypoints[i];
    nlohmann::json row = {
        {"north_m", w.north_m}, {"east_m", w.east_m}, {"radius_m", w.radius_m}, {"reached", i < s.waypoint_i}};
    if (i < s.waypoint_i) row["t_s"] = std::round(s.waypoint_reached_s[i] * 1e4) / 1e4;
    if (std::isfinite(s.waypoint_closest_m[i])) row["closest_m"] = std::round(s.waypoint_closest_m[i] * 1000) / 1000;
    wps.push_back(row);
  }
  j["waypoints"] = wps;
  j["firmware"] = {{"state", s.status.state},
                   {"status_lines", s.status.lines},
                   {"last_status", s.status.last_flight_line},
                   {"last_loop", s.status.last_loop_line},
                   {"resets", s.resets}};
  j["events"] = s.events;
  return j;
}

}  // namespace sitl

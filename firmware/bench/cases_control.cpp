// SPDX-License-Identifier: BSD-3-Clause
// cases_control.cpp - the control chain: PID, every registered law (the generated list, so a
// new law folder is measured without editing this file), the shipped laws' special cases,
// mixer, stick mapping, and the whole map -> law -> mix path. Inputs come from volatile tables indexed by the repetition, so every
// repetition sees different numbers and nothing folds at compile time.
#include <stdint.h>

#include "bench.h"
#include "control_all_laws.h"
#include "mixer.h"
#include "pid.h"
#include "stick_mapping.h"

namespace {

constexpr uint8_t kInputs = 32;
constexpr uint16_t kReps = 64;

volatile float g_in[kInputs][8];
volatile uint16_t g_pulse_in[kInputs][4];
quad::VirtualCommands g_small_u[kInputs];  // inside the mixer's range

uint16_t g_lcg = 12345;
float noise(float scale) {
  g_lcg = (uint16_t)(g_lcg * 25173u + 13849u);
  return scale * ((float)(int16_t)g_lcg / 32768.0f);
}

quad::AttitudeState state_at(uint8_t i) {
  quad::AttitudeState s = {g_in[i][0], g_in[i][1], g_in[i][2], g_in[i][3], g_in[i][4], g_in[i][5], 0, 0};
  return s;
}
quad::Setpoints setpoints_at(uint8_t i) {
  quad::Setpoints sp = {g_in[i][6], -g_in[i][6], g_in[i][7], 0.6f};
  return sp;
}
quad::ReceiverPulses pulses_at(uint8_t i) {
  quad::ReceiverPulses rx;
  for (uint8_t j = 0; j < 4; ++j) rx.pulse_us[j] = g_pulse_in[i][j];
  rx.pulse_us[4] = rx.pulse_us[5] = 1024;
  rx.fresh = 0x3F;
  rx.t_us = 0;
  return rx;
}

pid::Pid g_rate_pid;
control::CascadePid g_cascade, g_cascade_rescaled;
control::StateFeedback g_sf_dense;
mixer::Mixer g_mixer;
stick_mapping::StickMapping g_sticks;

// "control.<law>_update": one update of the law with its own defaults, armed, at the 100 Hz dt.
template <class Law>
void law_case() {
  static Law law;  // static: the laws' state stays off the small stack
  law.init();
  law.set_armed(true);
  BENCH_CASE_NAMED(bench::announce(PSTR("control."), Law::name_P(), PSTR("_update"), kReps), kReps, {
    uint8_t i = (uint8_t)(bench_i % kInputs);
    bench::keep(law.update(state_at(i), setpoints_at(i), 0.01f));
  });
  bench::report_size(PSTR("control law "), Law::name_P(), sizeof(Law));
}

template <class... Laws>
void every_law_case() {
  const bool done[] = {(law_case<Laws>(), true)...};
  (void)done;
}

}  // namespace

// A case over the input table: `i` picks this repetition's inputs.
#define CONTROL_CASE(name, ...)               \
  BENCH_CASE(name, kReps, {                   \
    uint8_t i = (uint8_t)(bench_i % kInputs); \
    __VA_ARGS__;                              \
  })

void bench_control_cases() {
  for (uint8_t i = 0; i < kInputs; ++i) {
    for (uint8_t j = 0; j < 3; ++j) g_in[i][j] = noise(0.3f);
    for (uint8_t j = 3; j < 6; ++j) g_in[i][j] = noise(2.0f);
    g_in[i][6] = noise(0.3f);
    g_in[i][7] = noise(1.0f);
    for (uint8_t j = 0; j < 4; ++j) g_pulse_in[i][j] = (uint16_t)(1536 + (int16_t)noise(600.0f));
    g_small_u[i] = {0.55f, noise(0.05f), noise(0.05f), noise(0.05f)};
  }
  bench::report_size(PSTR("pid::Pid"), sizeof(pid::Pid));
  bench::report_size(PSTR("mixer::Mixer"), sizeof(mixer::Mixer));
  bench::report_size(PSTR("stick_mapping::StickMapping"), sizeof(stick_mapping::StickMapping));

  pid::Config rc;
  rc.kp = 0.2209f;
  rc.td_s = 0.014f;
  rc.derivative_cutoff_hz = 5.0f;
  rc.out_min = -6.3f;
  rc.out_max = 6.3f;
  g_rate_pid.configure(rc);
  g_cascade.set_armed(true);
  g_cascade_rescaled.set_armed(true);
  control::StateFeedback::Config dense = control::StateFeedback::default_config();
  for (uint8_t r = 0; r < 3; ++r)
    for (uint8_t c = 0; c < 6; ++c)
      if (dense.k[r][c] == 0.0f) dense.k[r][c] = 0.001f;  // a generated LQR K has no zeros
  g_sf_dense.configure(dense);
  g_sf_dense.set_armed(true);

  CONTROL_CASE("pid.compute_filtered_d", bench::keep(g_rate_pid.compute(g_in[i][6], g_in[i][3])));
  every_law_case<QUAD_CONTROL_LAW_TYPES>();
  CONTROL_CASE("control.cascade_pid_update_new_dt",
               bench::keep(g_cascade_rescaled.update(state_at(i), setpoints_at(i), (bench_i & 1) ? 0.012f : 0.01f)));
  // Altitude hold: the same law with the vertical loops of vertical_loop.h (height P -> climb-rate PI).
  CONTROL_CASE("control.cascade_pid_update_altitude", {
    quad::AttitudeState s = state_at(i);
    s.altitude_m = 3.0f + g_in[i][6];
    s.climb_rate_m_s = g_in[i][7];
    quad::Setpoints sp = setpoints_at(i);
    sp.vertical_mode = quad::VerticalMode::kAltitude;
    sp.altitude_m = 3.0f;
    bench::keep(g_cascade.update(s, sp, 0.01f));
  });
  CONTROL_CASE("control.state_feedback_dense_k", bench::keep(g_sf_dense.update(state_at(i), setpoints_at(i), 0.01f)));
  CONTROL_CASE("mixer.mix_in_range", bench::keep(g_mixer.mix(g_small_u[i], true)));
  CONTROL_CASE("mixer.mix_saturating", {
    quad::VirtualCommands u = {0.9f, g_in[i][7], 0.8f, -0.9f};
    bench::keep(g_mixer.mix(u, true));
  });
  CONTROL_CASE("stick_mapping.map", bench::keep(g_sticks.map(pulses_at(i))));
  CONTROL_CASE("chain.map_cascade_mix", {
    quad::Setpoints sp = g_sticks.map(pulses_at(i));
    bench::keep(g_mixer.mix(g_cascade.update(state_at(i), sp, 0.01f), true));
  });
}

// SPDX-License-Identifier: BSD-3-Clause
#include "cal_console.h"

#include "console.h"
#include "hal/progmem.h"

namespace cal_console {
namespace {

void degrees(float rad) { console::fixed((int32_t)(rad * 572.957795f), 1); }  // tenths of a degree
void milli(float v) { console::fixed((int32_t)(v * 1000.0f + (v >= 0 ? 0.5f : -0.5f)), 3); }
void vec(const char* label_P, const quad::Vec3f& v) {
  console::text_P(label_P);
  milli(v.x);
  console::text_P(PSTR(","));
  milli(v.y);
  console::text_P(PSTR(","));
  milli(v.z);
}

const char kFaces[] PROGMEM = "+x-x+y-y+z-z";
void face(uint8_t f) {
  char name[3] = {(char)pgm_read_byte(&kFaces[2 * (f % 6)]), (char)pgm_read_byte(&kFaces[2 * (f % 6) + 1]), 0};
  console::text(name);
}

void done_list(uint8_t done) {
  if (done & calibration::kDoneLevel) console::text_P(PSTR(" level"));
  if (done & calibration::kDoneSixPosition) console::text_P(PSTR(" accel"));
  if (done & calibration::kDoneCompass) console::text_P(PSTR(" compass"));
  if (done & calibration::kDoneTransmitter) console::text_P(PSTR(" rc"));
  if (done & calibration::kDoneEsc) console::text_P(PSTR(" esc"));
  if (!done) console::text_P(PSTR(" nothing"));
}

void ranges(const calibration::Calibration& c) {
  for (uint8_t i = 0; i < 4; ++i) {
    console::text_P(PSTR(" ch"));
    console::u32(i + 1u);
    console::text_P(PSTR("="));
    console::u32(c.rc[i].min_us);
    console::text_P(PSTR("/"));
    console::u32(c.rc[i].center_us);
    console::text_P(PSTR("/"));
    console::u32(c.rc[i].max_us);
  }
}

void results(calibration::Procedure p, const calibration::Figures& f, const calibration::Calibration& c) {
  switch (p) {
    case calibration::Procedure::kLevel:
      console::text_P(PSTR(" trim roll="));
      degrees(f.trim_roll_rad);
      console::text_P(PSTR(" pitch="));
      degrees(f.trim_pitch_rad);
      console::text_P(PSTR(" deg"));
      break;
    case calibration::Procedure::kSixPosition:
      vec(PSTR(" offset="), c.accel_offset_m_s2);
      vec(PSTR(" scale="), c.accel_scale);
      console::text_P(PSTR(" residual="));
      milli(f.residual);
      console::text_P(PSTR("m/s2"));
      break;
    case calibration::Procedure::kCompass:
      vec(PSTR(" hard-iron="), c.hard_iron_gauss);
      console::text_P(PSTR("G field="));
      milli(f.field_gauss);
      console::text_P(PSTR("G residual="));
      console::fixed((int32_t)(f.residual * 1000.0f), 1);
      console::text_P(PSTR("% axes="));
      milli(f.axis_ratio);
      console::text_P(PSTR(" coverage="));
      console::u32(f.coverage);
      console::text_P(PSTR("/26"));
      break;
    case calibration::Procedure::kTransmitter: ranges(c); break;
    case calibration::Procedure::kEsc:
      console::text_P(PSTR(" range="));
      console::u32(c.esc_min_us);
      console::text_P(PSTR(".."));
      console::u32(c.esc_max_us);
      console::text_P(PSTR("us"));
      break;
    case calibration::Procedure::kNone: break;
  }
}

}  // namespace

void loaded(storage::Status status, const calibration::Calibration& c) {
  console::text_P(PSTR("calibration: "));
  if (status == storage::Status::kOk) {
    console::text_P(PSTR("loaded"));
    done_list(c.done);
  } else {
    console::text_P(PSTR("eeprom "));
    console::text_P(storage::status_name(status));
    console::text_P(PSTR(", defaults"));
  }
  console::newline();
}

void event(const calibration::Event& e, const calibration::Figures& f, const calibration::Calibration& c) {
  console::text_P(PSTR("cal "));
  console::text_P(calibration::procedure_name(e.procedure));
  console::text_P(PSTR(": "));
  console::text_P(calibration::message_name(e.message));
  switch (e.message) {
    case calibration::Message::kFaceCaptured:
      console::text_P(PSTR(" "));
      face((uint8_t)(e.value >> 4));
      console::text_P(PSTR(" "));
      console::u32(e.value & 0x0F);
      console::text_P(PSTR("/6"));
      break;
    case calibration::Message::kFaceRepeated:
      console::text_P(PSTR(" "));
      face(e.value);
      break;
    case calibration::Message::kCoverage:
      console::text_P(PSTR(" "));
      console::u32(e.value);
      console::text_P(PSTR("/26"));
      break;
    case calibration::Message::kFailed:
      console::text_P(PSTR(": "));
      console::text_P(calibration::failure_name((calibration::Failure)e.value));
      results(e.procedure, f, c);
      break;
    case calibration::Message::kAborted:
      if (!e.value) break;  // "cal abort"
      // The ESC sequence stopped by itself: every reason, and what the ESCs now get.
      console::text_P(PSTR(":"));
      for (uint8_t bit = 1; bit; bit = (uint8_t)(bit << 1)) {
        if (!(e.value & bit)) continue;
        console::text_P(PSTR(" "));
        console::text_P(calibration::esc_stop_name(bit));
      }
      console::text_P(PSTR(", minimum out, nothing taught"));
      break;
    case calibration::Message::kDone: results(e.procedure, f, c); break;
    default: break;
  }
  console::newline();
}

void show(const calibration::Calibration& c) {
  console::text_P(PSTR("cal:"));
  done_list(c.done);
  vec(PSTR(" accel-offset="), c.accel_offset_m_s2);
  vec(PSTR(" scale="), c.accel_scale);
  vec(PSTR(" level-up="), c.level_up);
  console::newline();
  vec(PSTR("cal: hard-iron="), c.hard_iron_gauss);
  console::text_P(PSTR(" decl="));
  degrees(c.declination_rad);
  ranges(c);
  console::newline();
}

void unknown_command() {
  console::text_P(PSTR("commands: cal level|accel|compass|rc|esc|confirm|done|abort|show, cal decl <deg>"));
  console::newline();
}

}  // namespace cal_console

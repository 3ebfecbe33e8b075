// SPDX-License-Identifier: BSD-3-Clause
// calibration.h - field calibration a pilot does with the firmware alone: the accelerometer
// (one-position level, six-position offset and scale), the compass (hard and soft iron), the
// transmitter's endpoints and centres, and the ESCs' throttle range; what is stored (one EEPROM
// record, libs/storage) and how it is applied to every IMU sample.
//
// Everything here is pure: samples, pulses, the safety conditions and the time come in as
// arguments; no fit keeps a sample array (the AVR has 8 KiB of RAM): each accumulates sums.
//
// Procedures (docs/calibration.md has the pilot's side and the gesture table):
// - Level (one position, MultiWii's "acc calibration"): 1 s of still samples with the craft
//   level; the direction of gravity the board then sees becomes the trim rotation that makes
//   that reading level (applied to accelerometer, gyro and compass alike, as a board alignment,
//   so it composes with the six-position offsets instead of replacing them). Refused beyond
//   kMaxLevelTrim_rad (the craft was not level) or when it moved.
// - Six-position (ArduPilot's): the craft still on each of its six faces in any order, 1 s
//   each; a face is recognised by the axis gravity lies along (within ~25 deg) and kept once.
//   Offset and scale per axis from a least-squares fit of an axis-aligned ellipsoid to twelve
//   points, the means of the two half-seconds of each face (linear: one 6x6 solve); the fit
//   quality is the RMS of |corrected| - g over the twelve (noise, drift and a craft not quite
//   still show in it). Refused when the craft moved during a face (any axis'
//   range over the second beyond kMaxStillSpan_m_s2: that face starts over), or when the fit
//   is implausible (scale outside 0.8..1.25, offset beyond 3 m/s^2, residual beyond 0.2 m/s^2).
// - Compass: the user turns the craft through every attitude for up to 90 s; an ellipsoid
//   x'Ax + 2v'x = 1 is fitted to the samples by least squares over the normal equations (45 +
//   9 sums), giving the hard iron c = -A^-1 v and the soft iron W = sqrt(A) normalised to unit
//   determinant (a symmetric square root, so it adds no rotation: the heading is not biased).
//   Coverage: 26 direction bins (faces, edges and corners of a cube) around the running centre,
//   at least kMinCoverageBins of them, and every axis' raw range at least 1.5 ellipsoid radii.
//   Fit residual: the RMS radial error as a fraction of the field. Refused below coverage, for
//   a residual above 5 %, a soft iron with axes more than 1.6:1 or a field outside 0.1..1.5 G.
// - Transmitter: sticks centred and throttle down for 1 s (the centres), then every stick to
//   both ends; done when all four sticks have a plausible range and are back at the centre
//   with the throttle down for 1 s (or on the console's "cal done"). Plausible: at least
//   kMinStickRange_us between the ends, ends inside 800..2200 us, the centre in the middle half.
//   The switches' (channels 5, 6) ends are kept when they were moved.
// - ESC throttle range: the standard sequence, console only: the warning (propellers off,
//   battery out) and a "cal confirm" within 30 s; then the maximum pulse on all four outputs
//   until the battery is connected, the ESCs have beeped and "cal confirm" comes (60 s at
//   most, then the minimum and a failure); then the minimum for 4 s and done. The kill switch
//   wins over all of it: the sequence starts with channel 6 where the pilot keeps it on the
//   ground (kill), the confirmation needs it in run, and once it has been seen in run, channel 6
//   back in kill, the radio link or channel 6 lost, the throttle stick raised or the craft armed
//   stops the sequence at once (esc_stops(): the minimum from the same loop iteration on,
//   nothing taught, the reason on the console). Refused at the start armed, with the throttle
//   stick up or without the radio (the kill switch must be seen).
// All: only disarmed (refused otherwise; the supervisor refuses to arm while one runs), one at
// a time, "cal abort" stops any, each has an overall timeout.
#pragma once

#include <stdint.h>

#include "hal/board.h"
#include "quad_types.h"
#include "receiver.h"
#include "stick_mapping.h"
#include "storage.h"

namespace calibration {

constexpr float kGravity_m_s2 = 9.80665f;

// ---- what is stored ------------------------------------------------------------------------
enum Done : uint8_t {
  kDoneLevel = 1u << 0,
  kDoneSixPosition = 1u << 1,
  kDoneCompass = 1u << 2,
  kDoneTransmitter = 1u << 3,
  kDoneEsc = 1u << 4,
};

struct ChannelRange {
  uint16_t min_us;
  uint16_t center_us;  // sticks only (the throttle's is unused)
  uint16_t max_us;
};

// The EEPROM record (storage::Record with kLayoutVersion; bump it when this struct changes).
struct Calibration {
  // Accelerometer: corrected = R (scale * (raw - offset)), R the level trim (from level_up).
  quad::Vec3f accel_offset_m_s2;
  quad::Vec3f accel_scale;
  quad::Vec3f level_up;  // unit specific force of the level craft, after offset/scale
  // Compass: corrected = R W (raw - hard_iron); W symmetric: xx, xy, xz, yy, yz, zz.
  quad::Vec3f hard_iron_gauss;
  float soft_iron[6];
  float declination_rad;  // true = magnetic + declination (east positive)
  ChannelRange rc[quad::kReceiverChannels];
  uint16_t esc_min_us, esc_max_us;  // the range the ESCs were taught
  uint8_t done;                     // Done bits
  uint8_t reserved;                 // 124 bytes: a multiple of 4, so the same size on the AVR and the
                                    // host (float alignment), which tools write images with
};
static_assert(sizeof(Calibration) == 124, "the record must have the same layout on the AVR and the host");
constexpr uint8_t kLayoutVersion = 1;
constexpr uint8_t kRecordId = 0xCA;
// The record at the start of the EEPROM (the EEPROM map: docs/calibration.md; the parameter
// store goes after storage::end_of(kRecord)).
constexpr storage::Record kRecord = {0, kRecordId, kLayoutVersion, sizeof(Calibration)};
static_assert(storage::fits(kRecord, hal::board::kEepromBytes), "the calibration record must fit the EEPROM");
// Identity corrections, the transmitter's ends from `sticks` (config.h's table), nothing done.
Calibration defaults(const stick_mapping::Config& sticks, uint16_t esc_min_us, uint16_t esc_max_us);

// A board whose sensors need no correction with the level and ESC range marked done: what the
// simulator (quad-sitl) and the end-to-end tests start from, their chip models being ideal.
Calibration ideal_board(const stick_mapping::Config& sticks, uint16_t esc_min_us, uint16_t esc_max_us);

// Arming: "not calibrated" where it matters. The accelerometer counts as calibrated after a level
// or a six-position calibration, the ESCs after the range sequence; `need_*` false (config.h)
// drops a requirement.
bool accel_ready(const Calibration& c, bool need);
bool esc_ready(const Calibration& c, bool need);

// The stick mapping with the calibrated ends and centres put in (unchanged before a transmitter
// calibration). Dead bands, reversal and limits stay `base`'s.
stick_mapping::Config stick_config(const Calibration& c, const stick_mapping::Config& base);

// The receiver's failsafe detection from the calibrated ends (unchanged, `base`, before a
// transmitter calibration): the throttle pulse that is the receiver's own failsafe sits
// kThrottleFailsafeMargin_us below the measured throttle minimum (ArduPilot: FS_THR_VALUE some
// tens of us below RC3_MIN; the paper's 1024 us minimum and its 975 us value are 49 apart), so
// a receiver set to a throttle below the pilot's closed stick is seen as link loss at once; the
// valid pulse range is widened (never narrowed: uncalibrated switches keep config.h's range) to
// take every calibrated end with kValidMargin_us to spare, so a transmitter set to 125 % is not
// lost at full stick; the values a held channel falls back to are the calibrated centres and the
// throttle minimum. The throttle failsafe stays a valid pulse (valid margin > failsafe margin).
constexpr uint16_t kThrottleFailsafeMargin_us = 50;
constexpr uint16_t kValidMargin_us = 100;
static_assert(kValidMargin_us > kThrottleFailsafeMargin_us, "the receiver's failsafe throttle must be a valid pulse");
receiver::Config receiver_config(const Calibration& c, const receiver::Config& base);

// ---- applying it ---------------------------------------------------------------------------
// Precomputes the trim rotation (no trig in the loop). apply(): offset and scale of the
// accelerometer, the iron of the compass only when it has a new reading (`fresh`, quad::SensorBit:
// the estimator uses it only then), a 3x3 rotation of the vectors only when a level trim is set,
// and nothing for a part that is still the identity (cycles: README, quad-bench calibration.*).
class Corrector {
 public:
  void configure(const Calibration& c);
  void apply(quad::ImuSample& sample, uint8_t fresh) const;
  bool trimmed() const { return trimmed_; }

 private:
  const Calibration* c_ = nullptr;
  float r_[9];  // set by configure() when trimmed (no initial image: it would sit in .data)
  bool trimmed_ = false;
  bool accel_identity_ = true, mag_identity_ = true;
};

// Trim rotation taking unit vector `up` onto (0, 0, -1) about their common perpendicular
// (row-major). Identity for up = (0, 0, -1).
void trim_rotation(const quad::Vec3f& up, float r[9]);

// ---- building blocks (public for the tests) --------------------------------------------------
// Whether the craft sat still through a window of kStillSamples samples (1 s at 100 Hz): sums
// and extremes, no array. Plain data (it lives in the Session's union): restart() before use.
constexpr uint8_t kStillSamples = 100;
constexpr float kMaxStillSpan_m_s2 = 0.6f;  // ADXL345 noise at 100 Hz is ~0.04 m/s^2 rms
class StillWindow {
 public:
  enum class Result : uint8_t { kCollecting, kStill, kMoved };
  // kMoved as soon as an axis' range exceeds kMaxStillSpan_m_s2 (the next sample starts a new
  // window); kStill after a full window within it. The means are those of the window that just
  // ended still, until the next add().
  Result add(const quad::Vec3f& v);
  quad::Vec3f mean() const;
  // The means of the window's first and second halves (their difference shows a slow drift).
  quad::Vec3f first_half_mean() const;
  quad::Vec3f second_half_mean() const;
  float span() const { return span_; }  // the largest axis range of the window so far
  void restart() { n_ = 0; }

 private:
  quad::Vec3f sum_, half_sum_, min_, max_;
  float span_;
  uint8_t n_;
};

constexpr float kMaxLevelTrim_rad = 0.2618f;  // 15 deg
constexpr float kMaxAccelOffset_m_s2 = 3.0f;
constexpr float kMinAccelScale = 0.8f, kMaxAccelScale = 1.25f;
constexpr float kMaxSixPositionResidual_m_s2 = 0.2f;

// Face index 0..5 = +x, -x, +y, -y, +z, -z of the (raw) specific force; -1 when gravity is not
// along one axis within ~25 deg or |f| is not within 25 % of g.
int8_t face_of(const quad::Vec3f& mean_m_s2);

struct AccelFit {
  bool ok;
  quad::Vec3f offset_m_s2, scale;
  float residual_m_s2;  // RMS over the faces of |scale (mean - offset)| - g
};
// The six-position fit accumulated as the faces come in (two points a face: ~17k cycles on the
// AVR), solved at the end (~2 ms): no 100-ms stall of the loop.
class SixPositionFit {
 public:
  void reset();
  void add(const quad::Vec3f& mean_m_s2);
  // Destroys the sums. The quality is computed over `points` (the face means).
  AccelFit solve(const quad::Vec3f* points, uint8_t n);

 private:
  float ata_[21];
  float atb_[6];
};
// The six-position fit from the face means (index: face_of()) and, optionally, six more points
// of the same faces (the second half-windows; null: the six alone, an exact fit).
AccelFit fit_six_position(const quad::Vec3f means[6], const quad::Vec3f* more = nullptr);

// Least-squares ellipsoid over accumulated normal equations.
class EllipsoidFit {
 public:
  // Samples in gauss; scaled internally by kScale_gauss so the sums stay near 1 in float.
  void reset();
  void add(const quad::Vec3f& m_gauss);
  uint16_t count() const { return n_; }
  uint8_t coverage() const;  // direction bins seen (of 26)
  struct Result {
    bool ok;
    quad::Vec3f hard_iron_gauss;
    float soft_iron[6];
    float field_gauss;  // radius after W (the corrected field strength)
    float residual;     // RMS radial error / radius
    float axis_ratio;   // longest / shortest ellipsoid axis
    bool covered;       // every raw axis range >= 1.5 ellipsoid radii
  };
  // The fit in bounded steps, one per loop iteration (each under ~16,000 AVR cycles where the
  // whole fit took ~154,000: quad-bench calibration.ellipsoid_step_*): begin_solve() once the
  // samples are in, then solve_step() until it returns true with the result in `r` (at most
  // kMaxSolveSteps calls). add() must not be called in between. Destroys the sums.
  void begin_solve();
  bool solve_step(Result& r);
  bool solving() const { return step_ != kNotSolving; }
  Result solve();  // every step at once (the same arithmetic)
  static constexpr uint8_t kMaxSolveSteps = 9 + 2 + 2 + 1 + 3 * 8 + 7;

  static constexpr float kScale_gauss = 0.5f;

 private:
  bool fail(Result& r);
  void scale();
  void soft_iron();
  void finish(Result& out);
  static constexpr uint8_t kNotSolving = 0xFF;
  // The sums while collecting and factorising; the eigen decomposition's working set once the
  // residual's sums are taken (the two never live at the same time).
  struct Sums {
    float ata[45];  // upper triangle of D'D, row-major (L' after the factorisation)
    float atb[9];
  };
  struct Decomposition {
    float a[3][3];  // A, rotated towards its eigenvalues
    float v[9];     // eigenvectors (columns, row-major)
    float c[3];     // centre, scaled units
    float s;        // 1 + c'Ac
    float ssr;      // the algebraic residual's sum of squares
    float ie[3];    // 1 / eigenvalues
    float root[3];  // sqrt(eigenvalue / s): W0's eigenvalues
    float radius;   // 1 / det(W0)^(1/3), scaled units
    Result result;  // filled over the last steps
  };
  union {
    Sums sums_;
    Decomposition eig_;
  };
  float p_[9];    // the quadric's parameters (the solve's right-hand side, then its solution)
  float inv_[9];  // 1 / L_ii
  quad::Vec3f min_, max_;
  uint32_t bins_;
  uint16_t n_;
  uint8_t step_;  // the solve's next step, kNotSolving outside one
  uint8_t rotation_;
  bool rotated_;  // in this Jacobi sweep
};
constexpr uint8_t kMinCoverageBins = 20;  // "cal done" or the timeout fit from here on
constexpr uint8_t kAutoFinishBins = 24;   // the procedure fits by itself from here on
constexpr float kMaxCompassResidual = 0.05f;
constexpr float kMaxSoftIronRatio = 1.6f;
constexpr float kMinField_gauss = 0.1f, kMaxField_gauss = 1.5f;
constexpr uint16_t kMinCompassSamples = 300;

// Symmetric 3x3 (xx, xy, xz, yy, yz, zz): eigenvalues and eigenvectors (columns of v, row-major)
// by cyclic Jacobi. For the soft-iron square root.
void symmetric_eigen(const float s[6], float eigenvalues[3], float v[9]);

constexpr uint16_t kMinStickRange_us = 600;
constexpr uint16_t kMinPulse_us = 800, kMaxPulse_us = 2200;
// Whether a measured stick range is one a transmitter gives (see the header comment).
bool plausible_stick(const ChannelRange& r, bool centred);

// ---- gestures -------------------------------------------------------------------------------
enum class Procedure : uint8_t { kNone, kLevel, kSixPosition, kCompass, kTransmitter, kEsc };
// "level", "accel", "compass", "rc", "esc" (program memory).
const char* procedure_name(Procedure p);

// Stick positions on raw pulses (so they work before the transmitter is calibrated).
constexpr uint16_t kStickLow_us = 1250, kStickHigh_us = 1750;
constexpr uint16_t kGestureHold_ms = 1000;
// The documented table (docs/calibration.md), disarmed with channel 6 in kill, held 1 s:
//   throttle low,  yaw left,  pitch back, roll centre: level
//   throttle high, yaw left,  pitch back, roll centre: six-position
//   throttle high, yaw right, pitch back, roll centre: compass
//   throttle low,  yaw right, pitch back, roll centre: transmitter
// (pitch back = a short pulse, MultiWii's "pitch low"). The ESC range has no gesture: it needs
// the console's confirmation.
Procedure gesture_of(const uint16_t pulse_us[quad::kReceiverChannels]);
class GestureDetector {
 public:
  // Gestures count only disarmed, with channel 6 in kill and the link up. Fires once per holding.
  Procedure update(const uint16_t pulse_us[quad::kReceiverChannels], bool armed, bool kill_switch_on, bool rc_link,
                   uint16_t dt_ms);

 private:
  Procedure held_ = Procedure::kNone;
  uint16_t held_ms_ = 0;
  bool fired_ = false;
};

// ---- console commands (USART0) --------------------------------------------------------------
// "cal level|accel|compass|rc|esc", "cal confirm", "cal done", "cal abort", "cal show",
// "cal decl <degrees>" (declination, east positive). Results save themselves.
enum class CommandKind : uint8_t { kNone, kStart, kConfirm, kDone, kAbort, kShow, kDeclination, kUnknown };
struct Command {
  CommandKind kind;
  Procedure procedure;  // kStart
  float value;          // kDeclination: radians
};
// Assembles lines a byte at a time (CR or LF ends one; overlong lines are dropped whole).
class CommandReader {
 public:
  // A command when `byte` completed a non-empty line, else kind kNone.
  Command feed(uint8_t byte);
  static constexpr uint8_t kMaxLine = 24;

 private:
  char line_[kMaxLine + 1];
  uint8_t n_ = 0;
  bool overflow_ = false;
};
Command parse_command(const char* line);

// ---- the session: one procedure at a time ----------------------------------------------------
enum class Message : uint8_t {
  kStarted,
  kRefusedArmed,
  kRefusedThrottleUp,
  kRefusedBusy,
  kRefusedNoSensor,
  kHoldStill,     // level: waiting for stillness
  kMoved,         // a still window failed: that face/level starts over
  kFaceCaptured,  // value: face index * 16 + faces done
  kFaceRepeated,  // value: face index
  kCoverage,      // value: bins seen
  kCentresTaken,
  kMoveSticks,
  kEscRemoveProps,  // waiting for "cal confirm"
  kEscMaxConnectBattery,
  kEscMin,
  kDone,
  kFailed,  // value: Failure
  kTimedOut,
  kAborted,
  kNotRunning,  // confirm/done/abort with nothing running
  kDeclinationSet,
  kRefusedNoRadio,   // the ESC range needs the radio link and channel 6 (the kill switch) seen
  kEscKillSwitchOn,  // "cal confirm" with channel 6 in kill: the sequence waits for run
  kRefusedNoMemory,  // no working memory given (set_work(): the SD log's ring is full, a card stall)
  kCount,
};
enum class Failure : uint8_t { kNone, kImplausible, kPoorFit, kCoverage, kTooFewSamples, kMoved, kNotLevel };
const char* message_name(Message m);  // program memory
const char* failure_name(Failure f);  // program memory

struct Event {
  Procedure procedure;
  Message message;
  uint8_t value;
};

// What the session looks at, every loop iteration.
struct Inputs {
  uint32_t now_ms;
  bool armed;
  bool throttle_low;  // safety kThrottleLow with the link up (the stick is down)
  bool rc_link;
  const quad::ReceiverPulses* rx;
  const quad::ImuSample* raw;  // before correction
  uint8_t fresh;               // quad::SensorBit updated this iteration
  uint8_t healthy;
  // Channel 6 (receiver::KillSwitchOutput): the defaults are "not seen", which stops the ESC range.
  bool kill = true;              // in the kill position
  bool kill_channel_ok = false;  // channel 6's own pulses alive
};

// Why the ESC range sequence must stop now (or may not start): a bitmask, 0 = it may go on. The
// kill switch counts once it has been seen in run during the sequence (`kill_released`): before
// that, kill is where the pilot keeps it on the ground and the outputs are at the minimum anyway.
// Pure: Session checks it every iteration and again right before the pulses go out.
enum EscStop : uint8_t {
  kEscStopArmed = 1u << 0,
  kEscStopThrottleUp = 1u << 1,
  kEscStopRadioLost = 1u << 2,        // the stick link lost: neither the stick nor the switch is seen
  kEscStopKillChannelLost = 1u << 3,  // channel 6 itself silent: the kill switch is not seen
  kEscStopKillSwitch = 1u << 4,       // channel 6 in kill (after it was seen in run)
};
uint8_t esc_stops(const Inputs& in, bool kill_released);
// "armed", "throttle-up", "radio-lost", "kill-channel-lost", "kill-switch" (program memory).
const char* esc_stop_name(uint8_t bit);

struct Figures {   // of the last finished procedure, for the console
  float residual;  // six-position: m/s^2; compass: fraction of the field
  float field_gauss;
  float axis_ratio;
  float trim_roll_rad, trim_pitch_rad;
  uint8_t coverage;
};

class Session {
 public:
  // The procedures' working sums (kWorkBytes) live in memory the caller lends while one runs
  // (the firmware: the SD log ring's last block, docs/calibration.md); null takes it back. Ignored
  // while a procedure runs (it keeps its sums).
  void set_work(void* memory);
  bool has_work() const { return w_ != nullptr; }
  // Starts `p` (gesture, console, MAVLink's PREFLIGHT_CALIBRATION). Refused (an event says why)
  // when armed, busy, without working memory, the throttle is up or the radio is not seen (ESC
  // range) or the sensor is missing. True: it started.
  bool start(Procedure p, const Inputs& in);
  void command(const Command& c, const Inputs& in, Calibration& cal);
  // One loop iteration. Results go into `cal` (only on success); changed() then says to save.
  void update(const Inputs& in, Calibration& cal);

  bool active() const { return procedure_ != Procedure::kNone; }
  Procedure procedure() const { return procedure_; }
  // The compass fit is running its steps (one per update(); samples are not taken meanwhile).
  bool fitting() const { return procedure_ == Procedure::kCompass && w_ && w_->compass.fit.solving(); }
  // The ESC outputs while the ESC procedure runs (true: use `pulses` instead of the mixer's).
  // Checks esc_stops() on `in` first (the kill switch read this iteration stops the sequence
  // before its pulses go out: false, the mixer's disarmed minimum).
  bool esc_override(const Inputs& in, quad::MotorPulses& pulses, const Calibration& cal);
  // Events in order, up to kQueue pending (older ones are dropped when full).
  bool next_event(Event& e);
  bool take_changed() {
    const bool c = changed_;
    changed_ = false;
    return c;
  }
  const Figures& figures() const { return figures_; }

  static constexpr uint8_t kQueue = 4;
  static constexpr uint32_t kLevelTimeout_ms = 10000;
  static constexpr uint32_t kSixPositionTimeout_ms = 180000;
  static constexpr uint32_t kCompassTimeout_ms = 90000;
  static constexpr uint32_t kTransmitterTimeout_ms = 60000;
  static constexpr uint32_t kEscConfirmTimeout_ms = 30000;
  static constexpr uint32_t kEscMaxTimeout_ms = 60000;
  static constexpr uint32_t kEscMin_ms = 4000;

 private:
  void emit(Message m, uint8_t value = 0);
  void finish(Message m, Failure f = Failure::kNone);
  void update_level(const Inputs& in, Calibration& cal);
  void update_six(const Inputs& in, Calibration& cal);
  void update_compass(const Inputs& in, Calibration& cal, bool finish_now);
  void step_compass(Calibration& cal);
  void update_rc(const Inputs& in, Calibration& cal, bool finish_now);
  void update_esc(const Inputs& in, Calibration& cal, bool confirm);
  bool esc_guard(const Inputs& in);  // false: stopped (esc_stops())
  void finish_rc(Calibration& cal);

  enum class EscStep : uint8_t { kConfirm, kMax, kMin };
  struct Esc {
    EscStep step;
    bool kill_released;  // channel 6 seen in run since the start
  };
  // One procedure at a time: their working sums share the RAM.
  struct Six {  // also the level's (faces unused)
    StillWindow still;
    SixPositionFit fit;    // both half-windows of each face
    quad::Vec3f means[6];  // for the fit quality
    uint8_t faces;         // bit per face done
  };
  struct Compass {
    EllipsoidFit fit;
    quad::Vec3f last;
    uint8_t last_coverage;
  };
  struct Rc {
    ChannelRange range[quad::kReceiverChannels];
    uint32_t centre_sum[4];
    uint8_t centre_n;
    bool centres_taken;
    uint16_t settled_ms;
  };
  union Work {  // plain data: start() clears it
    Six six;
    Compass compass;
    Rc rc;
    Esc esc;
  };

 public:
  static constexpr uint16_t kWorkBytes = sizeof(Work);

 private:
  Work* w_ = nullptr;
  Procedure procedure_ = Procedure::kNone;
  uint32_t started_ms_ = 0, step_ms_ = 0;
  Event queue_[kQueue];
  uint8_t head_ = 0, count_ = 0;
  bool changed_ = false;
  bool moving_reported_ = false;
  Figures figures_ = {0, 0, 0, 0, 0, 0};
};

}  // namespace calibration

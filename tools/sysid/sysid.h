// SPDX-License-Identifier: BSD-3-Clause
// sysid.h - frequency-domain system identification from flight logs, after CIFER (Tischler &
// Remple, "Aircraft and Rotorcraft System Identification"), the tool the paper used:
//   log (CSV) -> segment (one input, one output, uniform time) -> frequency response by
//   overlapped Hann-windowed FFT averaging at several window lengths, combined into one
//   composite (FRESPID/COMPOSITE) -> lower-order transfer function with a pure delay fitted
//   with CIFER's cost (NAVFIT) -> time-domain check on another segment (VERIFY).
//
// Units: time in s, frequency in rad/s, magnitude in dB, phase in degrees (unwrapped).
// Polynomials are in descending powers of s; denominators are monic.
// Every function reports bad input by throwing sysid::Error with a one-line message.
#pragma once

#include <cmath>
#include <complex>
#include <istream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace sysid {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// ---------------------------------------------------------------------------------------------
// Logs

// A CSV file with a header row: one column per name, every value a double (NaN where a field
// is "nan" or not a number; the segment reader refuses those in the columns it uses).
struct Table {
  std::string source;  // file name, for messages
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;  // columns[c][row]
  std::vector<int> line;                     // file line of each row, for messages
  size_t rows() const { return line.size(); }
  int find(const std::string& name) const;  // -1 if absent
};

// Reads a comma-separated file (also ';' or tab, taken from the header line). Blank lines and
// lines starting with '#' are skipped. A final line with too few fields (a log cut off by power
// loss) is dropped with a note in *note; a short line anywhere else is an error.
Table read_csv(const std::string& path, std::string* note = nullptr);
Table parse_csv(std::istream& in, const std::string& source, std::string* note = nullptr);

// Time histories on a uniform grid, ready for analysis.
struct Segment {
  std::vector<double> t_s, input, output;
  double dt_s = 0;
  bool resampled = false;  // linear interpolation onto a uniform grid was needed
  double jitter = 0;       // max |dt - median dt| / median dt in the raw log
};

struct SegmentRequest {
  std::string input, output;
  std::string time;  // empty: the first of "t_s", "time_s", "t", "time"
  bool has_t0 = false, has_t1 = false;
  double t0_s = 0, t1_s = 0;  // window, inclusive
  size_t min_samples = 64;
  bool require_excited_input = true;  // refuse a constant input (nothing to identify)
  bool require_varying_output = true;
};

// Selects the columns and window. Sample times must increase. A log with jitter (late loop
// iterations, up to twice the median step) is resampled onto a uniform grid at the median step
// by linear interpolation: the same interpolation acts on input and output, so it cancels in
// H = Gxy/Gxx. A gap longer than kMaxGapSteps median steps is refused instead, because
// interpolating across it would invent data: the message names where the gap is.
constexpr double kMaxGapSteps = 3.0;
Segment extract_segment(const Table& table, const SegmentRequest& request);
// What is wrong with the request's window by itself (--t1 not after --t0), or "".
std::string window_error(const SegmentRequest& request);

// ---------------------------------------------------------------------------------------------
// Transfer functions

// How the logged input relates to what the aircraft saw between samples.
//  kZeroOrder: the logged input is a command the 100 Hz loop held for one step (setpoints, the
//    chirp from libs/chirp). The held staircase lags its samples by half a step; the frequency
//    response is divided by the hold's response exp(-jw dt/2) sin(w dt/2)/(w dt/2), so the
//    fitted delay is the aircraft's own, and simulation holds the input the same way.
//  kSampled: the input is a sampled continuous signal (a stick). No correction (CIFER's
//    convention); simulation interpolates linearly between samples. On held-command data this
//    reports a delay dt/2 longer.
enum class InputHold { kZeroOrder, kSampled };
const char* to_string(InputHold hold);
InputHold input_hold_from_string(const std::string& name);  // "zoh" or "sampled"

struct TransferFunction {
  std::vector<double> num{1.0};  // descending powers of s
  std::vector<double> den{1.0};  // descending, monic (den[0] == 1)
  double delay_s = 0;
  std::complex<double> response(double w_rad_s) const;  // T(jw), delay included
  int num_order() const { return (int)num.size() - 1; }
  int den_order() const { return (int)den.size() - 1; }
};

// The highest order fit writes, and validate reads.
constexpr int kMaxOrder = 8;

// Checks orders (num <= den <= kMaxOrder, den monic, finite coefficients, delay >= 0).
void check_model(const TransferFunction& model);

// Roots of a descending-power polynomial (companion-matrix eigenvalues).
std::vector<std::complex<double>> roots(const std::vector<double>& descending);

// The exact response of `model` to the samples u (dt_s apart), for the input held as `hold`
// describes, starting at rest; the input before the first sample is taken as u[0]. Uses a
// state-space realization discretized with matrix exponentials over the two parts of each step
// that the (fractional) delay creates, so the delay needs no rounding to whole samples.
std::vector<double> simulate(const TransferFunction& model, const std::vector<double>& u, double dt_s, InputHold hold);

// ---------------------------------------------------------------------------------------------
// Frequency response

struct FrequencyResponseOptions {
  std::vector<double> windows_s;  // empty: five, log-spaced from record/2 down to record/12
  double overlap = 0.75;          // Hann at 75 % overlap weights every sample equally
  int points_per_decade = 40;
  InputHold hold = InputHold::kZeroOrder;
};

struct FrequencyResponse {
  std::vector<double> w_rad_s;
  std::vector<std::complex<double>> h;  // composite H = Gxy / Gxx (hold removed)
  std::vector<double> magnitude_db, phase_deg, coherence;
  std::vector<double> random_error;           // random error of |H| (relative) and phase (rad), for
                                              // the composite's coherence and averages, few-average
                                              // corrected
  std::vector<double> gxx, gyy;               // one-sided auto-spectra, units^2 per rad/s
  std::vector<int> window;                    // index of the window with the lowest random error
  std::vector<double> windows_s;              // the windows used
  std::vector<double> averages;               // effective independent averages of each window
  bool trim_start = false, trim_end = false;  // record starts/ends in trim (extended there)
  double dt_s = 0;
  InputHold hold = InputHold::kZeroOrder;
};

// Random error of |H| (relative) and of the phase (rad) for coherence g2 and n independent
// averages (Bendat & Piersol): sqrt(1 - g2) / (sqrt(g2) sqrt(2 n)).
double random_error(double coherence, double averages);
// The same for few averages, where the estimated coherence reads high (by about 1/n when the
// true coherence is 0) and the estimate scatters more: coherence taken as (n g2 - 1)/(n - 1)
// and n - 1 averages. sysid_test checks it against the scatter of simulated estimates; the
// plain formula understates it about 1.6-fold with this tool's longest windows.
double random_error_few_averages(double coherence, double averages);

FrequencyResponse estimate_frequency_response(const std::vector<double>& input, const std::vector<double>& output,
                                              double dt_s, const FrequencyResponseOptions& options);

// ---------------------------------------------------------------------------------------------
// Transfer-function fit (CIFER NAVFIT cost)

constexpr double kCoherenceMin = 0.6;    // fit only where g2 >= this
constexpr double kGoodCost = 50;         // J <= 50: nearly indistinguishable
constexpr double kAcceptableCost = 100;  // J <= 100: acceptable for flight-dynamics work

struct FitOptions {
  int num_order = 0;
  int den_order = 1;
  bool fit_delay = false;
  double delay_max_s = 0.5;  // upper end of the delay scan
  double w_min_rad_s = 0;    // band; both 0: where the input autospectrum is within 30 dB
  double w_max_rad_s = 0;    //   of its peak
  double coherence_min = kCoherenceMin;
  // Coefficients held at a value: "b<k>" for the s^k numerator term, "a<k>" for the s^k
  // denominator term (k < den order), "tau" for the delay. E.g. {"b0", 0} for a zero at s = 0.
  std::vector<std::pair<std::string, double>> fixed;
};

struct Parameter {
  std::string name;
  double value = 0;
  bool fixed = false;
  double cr_bound = 0;       // Cramer-Rao bound sqrt((H^-1)_ii), H the Hessian of J
  double insensitivity = 0;  // 1 / sqrt(H_ii)
};

struct FitResult {
  TransferFunction model;
  bool refused = false;  // too little coherent data: no model
  std::string refusal;
  double cost_J = 0;
  double coherence_mean = 0;  // mean g2 over every frequency in the band
  double band_lo_rad_s = 0, band_hi_rad_s = 0;
  int points_in_band = 0, points_used = 0;
  std::vector<bool> used;  // per frequency of the response
  std::vector<Parameter> parameters;
  std::vector<std::complex<double>> poles, zeros;
  std::vector<std::string> warnings;
  std::string quality;  // "good", "acceptable", "poor", "refused"
};

// CIFER's cost over the frequencies marked in `used`:
//   J = (20/nw) sum W_g [(|H|dB - |T|dB)^2 + 0.01745 (phase difference in deg)^2],
//   W_g = [1.58 (1 - exp(-g2))]^2, phase difference wrapped to +-180 deg.
double cifer_cost(const FrequencyResponse& fr, const std::vector<bool>& used, const TransferFunction& model);

// Throws Error if the options themselves are wrong (orders, band, --fix names and values,
// thresholds), before any data is read: a command-line error, not a bad log.
void check_fit_options(const FitOptions& options);

// Starts from a Sanathanan-Koerner linear least-squares fit on the response, scanned over the
// delay, then refines all free parameters with Levenberg-Marquardt on J. No initial guess.
FitResult fit_transfer_function(const FrequencyResponse& fr, const FitOptions& options);

// ---------------------------------------------------------------------------------------------
// Time-domain validation (CIFER VERIFY)

struct Validation {
  std::vector<double> t_s, input, measured, predicted;
  double input_trim = 0;   // input reference subtracted before simulating
  double output_bias = 0;  // constant added to the model output (least squares)
  double rms_error = 0;    // in output units
  double nrmse = 0;        // ||y - yhat|| / ||y - mean(y)||
  double theil = 0;        // Theil's U on deviations from trim
  double peak_error = 0;   // max |y - yhat|
  double peak_error_t_s = 0;
  double measured_peak = 0;  // max |y - trim| for scale
};

// Simulates `model` on the segment's input (less its trim, the mean of the first trim_s) and
// compares with the measured output after removing one output bias by least squares.
Validation validate(const TransferFunction& model, const Segment& segment, InputHold hold, double trim_s = 0.2);

// ---------------------------------------------------------------------------------------------
// Reports

nlohmann::json to_json(const FrequencyResponse& fr, const FitResult& fit);
// Where a fit came from, added to its JSON by quad-sysid fit.
struct FitSource {
  std::string csv, input, output;
  const Segment* segment = nullptr;
};
nlohmann::json fit_json(const FrequencyResponse& fr, const FitResult& fit, const FitSource& source);
nlohmann::json to_json(const Validation& v);
// Reads num, den, delay_s and input_hold from a fit's JSON (as fit_json writes it, or written by
// hand with just those keys). A key that a fit's JSON does not have is refused (a misspelt
// "hold" must not be ignored).
TransferFunction model_from_json(const nlohmann::json& j, InputHold* hold = nullptr);
std::string describe(const TransferFunction& model);
// The model's phase on w_rad_s (deg), unwrapped along it and shifted by whole turns so that the
// value at index `at` is within 180 deg of near_deg (at >= size: no shift).
std::vector<double> unwrapped_phase_deg(const TransferFunction& model, const std::vector<double>& w_rad_s,
                                        double near_deg,
                                        size_t at);  // "2.305 s / (s^2 + 3.894 s + 3.967) e^(-0.197 s)"

// PNG figures through gnuplot (tools/plot): Bode magnitude and phase with the model, and the
// coherence with the 0.6 line; and a validation time history. Throw Error on failure.
void plot_bode(const std::string& png_path, const FrequencyResponse& fr, const FitResult& fit,
               const std::string& title);
void plot_validation(const std::string& png_path, const Validation& v, const std::string& title,
                     const std::string& input_name = "input", const std::string& output_name = "output");

// ---------------------------------------------------------------------------------------------
// Several inputs (CIFER MISOSA) and a structured state-space model (DERIVID)

// Input and output columns over one or more time windows of a log (the records of several
// sweeps, one per axis, or one record where all inputs move). Each record is extracted as
// extract_segment does (uniform grid, gaps refused); all records share one sample step.
struct MimoRequest {
  std::vector<std::string> inputs, outputs;
  std::string time;
  std::vector<std::pair<double, double>> windows_s;  // empty: the whole log
  size_t min_samples = 128;                          // per record
};
struct MimoRecord {
  std::vector<double> t_s;
  std::vector<std::vector<double>> inputs, outputs;  // [channel][sample]
};
struct MimoData {
  std::vector<std::string> input_names, output_names;
  std::vector<MimoRecord> records;
  double dt_s = 0;
  bool resampled = false;
};
// Refuses an input that is constant over every record and an output constant over all of them.
MimoData extract_mimo(const Table& table, const MimoRequest& request);

// One element of the frequency-response matrix: output `output` over input `input`.
struct MimoElement {
  std::vector<std::complex<double>> h;  // conditioned on the other inputs (hold removed)
  std::vector<double> magnitude_db, phase_deg;
  std::vector<double> coherence;               // partial coherence (the others' part removed)
  std::vector<double> random_error;            // of |H| (relative) and phase (rad), from the
                                               // partial coherence and n - (inputs - 1) averages
  std::vector<std::complex<double>> h_single;  // plain single-input estimate G_iy / G_ii
  std::vector<double> coherence_single;        // its ordinary coherence
  std::vector<double> points_per_cell;         // grid points per resolution cell of the
                                               // element's dominant window
};
struct MimoResponse {
  std::vector<std::string> input_names, output_names;
  std::vector<double> w_rad_s;
  std::vector<MimoElement> elements;                    // [output * inputs + input]
  std::vector<std::vector<double>> multiple_coherence;  // [output][frequency]: all inputs together
  std::vector<std::vector<double>> gxx;                 // [input][frequency] autospectra
  std::vector<std::vector<double>> points_per_cell;     // [output][frequency]: grid points per
                                                        // resolution cell of the dominant window
  std::vector<double> windows_s, averages;
  double dt_s = 0;
  InputHold hold = InputHold::kZeroOrder;
  size_t inputs() const { return input_names.size(); }
  size_t outputs() const { return output_names.size(); }
  const MimoElement& at(size_t output, size_t input) const { return elements[output * inputs() + input]; }
  // The band where input i carries power (autospectrum within 30 dB of its peak).
  std::pair<double, double> input_band(size_t input) const;
};

// H = Gxx^-1 Gxy at every frequency, for every window length (segments never straddle two
// records; their spectra are summed, which is CIFER's concatenation of records), windows
// combined per element by its own conditioned random error (COMPOSITE).
MimoResponse estimate_mimo_response(const MimoData& data, const FrequencyResponseOptions& options);
// One element as a single-input response (for cifer_cost, fit_transfer_function, plot_bode).
FrequencyResponse element_response(const MimoResponse& fr, size_t output, size_t input);

nlohmann::json to_json(const MimoResponse& fr);
// A grid of panels per input/output pair: magnitude, phase and coherence (partial and the
// plain single-input one, with the 0.6 line).
void plot_mimo(const std::string& png_path, const MimoResponse& fr, const std::string& title);

// x' = A x + B u(t - tau), y = the states named in `outputs`. Every entry of A and B and every
// delay is a number (fixed) or the name of a parameter, optionally negated ("-Lq").
struct StateSpaceStructure {
  struct Entry {
    int parameter = -1;  // -1: fixed at value
    double value = 0;    // the fixed value, or the sign of the parameter (+1 / -1)
  };
  struct Param {
    std::string name;
    double value = 0;  // initial (in a structure) or identified (after a fit)
    bool fixed = false;
    double model = NAN;  // the model's value beside it (quad-model's linearization), if known
  };
  std::vector<std::string> states, inputs, outputs;
  std::vector<std::vector<Entry>> a, b;  // a[row][col], b[row][input]
  std::vector<Entry> delays;             // per input, s
  std::vector<Param> params;
  std::vector<int> output_state;       // state index of each output
  std::vector<double> values() const;  // every parameter's value
};

// Reads a structure (docs/sysid.md); one-line Error naming what is wrong.
StateSpaceStructure structure_from_json(const nlohmann::json& j);
nlohmann::json to_json(const StateSpaceStructure& s);
// The responses of every output to every input at w (rows outputs, columns inputs), delays
// included, for parameter values `theta`.
std::vector<std::complex<double>> state_space_response(const StateSpaceStructure& s, const std::vector<double>& theta,
                                                       double w_rad_s);

struct StateSpaceFitOptions {
  double coherence_min = kCoherenceMin;
  int min_points = 10;  // a pair enters the cost with at least this many coherent frequencies
};
struct PairFit {
  std::string input, output;
  bool used = false;
  int points = 0;
  double cost_J = 0;  // the pair's NAVFIT cost at the solution (also for pairs left out)
};
struct StateSpaceFit {
  StateSpaceStructure model;                 // the structure with the identified values
  std::vector<Parameter> parameters;         // free and fixed, with Cramer-Rao bounds, insensitivities
  std::vector<std::string> correlated_with;  // per parameter: the one it trades off most with
  std::vector<PairFit> pairs;
  double cost_ave = 0;                    // J averaged over the pairs used (CIFER's J_ave)
  std::vector<std::string> undetermined;  // CR > 20 % or insensitivity > 10 %: drop or fix them
  std::vector<std::string> warnings;
  bool refused = false;
  std::string refusal;
  int iterations = 0;
};

// Minimises the sum over the coherent pairs of CIFER's cost (each pair's J = 20/n sum
// W_g [dB^2 + 0.01745 deg^2] over its frequencies with partial coherence >= the threshold) by
// Levenberg-Marquardt from the structure's values. Cramer-Rao bounds are the covariance of this
// estimator given each point's random error (the sandwich (J'J)^-1 J' V J (J'J)^-1, V the
// residual variances, counted once per resolution cell), insensitivities the same with the
// other parameters held.
StateSpaceFit fit_state_space(const MimoResponse& fr, const StateSpaceStructure& structure,
                              const StateSpaceFitOptions& options = {});
nlohmann::json to_json(const StateSpaceFit& fit);

// The time response of the model to inputs held for a step (zoh) and delayed, from rest.
std::vector<std::vector<double>> simulate_state_space(const StateSpaceStructure& s,
                                                      const std::vector<std::vector<double>>& inputs, double dt_s);

// VERIFY for a state-space model: every output simulated from every input of the record (each
// less its trim, the mean of the first trim_s), one output bias each by least squares.
std::vector<Validation> validate_state_space(const StateSpaceStructure& model, const MimoRecord& record, double dt_s,
                                             double trim_s = 0.2);
}  // namespace sysid

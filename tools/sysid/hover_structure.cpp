// SPDX-License-Identifier: BSD-3-Clause
#include "hover_structure.h"

#include <algorithm>

#include "linear.h"

namespace sysid {

StateSpaceStructure hover_structure(const model::Params& p, double altitude_m) {
  model::Trim trim;
  std::string err;
  if (!model::hover_trim(p, altitude_m, &trim, &err)) throw Error("structure: the model does not trim: " + err);
  const model::Linear lin = model::linearize(p, trim, model::physical_virtual_inputs(p, trim));
  StateSpaceStructure s;
  const int rows[] = {model::kP, model::kQ, model::kR, model::kRoll, model::kPitch};
  const char* row_name[] = {"L", "M", "N", "", ""};
  const char* col_name[] = {"p", "q", "r", "phi", "theta"};
  const int inputs[] = {1, 2, 3};  // U2 U3 U4 in the virtual-input B
  const char* in_name[] = {"delta_lat", "delta_lon", "delta_ped"};
  s.states = {"p", "q", "r", "phi", "theta"};
  s.inputs = {"roll_torque_n_m", "pitch_torque_n_m", "yaw_torque_n_m"};
  s.outputs = s.states;
  const std::vector<std::string> free = {"Lp",          "Mq",          "Nr",          "Lq",          "Mp",
                                         "L_delta_lat", "M_delta_lon", "N_delta_ped", "L_delta_lon", "M_delta_lat"};
  auto is_free = [&](const std::string& n) { return std::find(free.begin(), free.end(), n) != free.end(); };
  auto add = [&](const std::string& name, double value) {
    StateSpaceStructure::Entry e;
    if (!is_free(name)) {
      e.value = value;
      return e;
    }
    StateSpaceStructure::Param par;
    par.name = name;
    par.value = value;
    par.model = value;
    e.parameter = (int)s.params.size();
    e.value = 1.0;
    s.params.push_back(par);
    return e;
  };
  for (int r = 0; r < 5; ++r) {
    std::vector<StateSpaceStructure::Entry> a_row, b_row;
    for (int c = 0; c < 5; ++c) {
      a_row.push_back(add(std::string(row_name[r]) + col_name[c], lin.A(rows[r], rows[c])));
    }
    for (int c = 0; c < 3; ++c)
      b_row.push_back(add(std::string(row_name[r]) + "_" + in_name[c], lin.B(rows[r], inputs[c])));
    s.a.push_back(a_row);
    s.b.push_back(b_row);
  }
  const double lag = p.motor_lag ? p.motor_time_constant_s : 0.0;
  const double delay = p.actuator_delay_s + p.sensor_delay_s + lag;
  for (const char* n : {"tau_lat", "tau_lon", "tau_ped"}) {
    StateSpaceStructure::Param par;
    par.name = n;
    par.value = delay;
    par.model = delay;
    StateSpaceStructure::Entry e;
    e.parameter = (int)s.params.size();
    e.value = 1.0;
    s.params.push_back(par);
    s.delays.push_back(e);
  }
  for (size_t o = 0; o < s.outputs.size(); ++o) s.output_state.push_back((int)o);
  return s;
}

}  // namespace sysid

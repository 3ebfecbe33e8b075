// SPDX-License-Identifier: BSD-3-Clause
#include "laws.h"

#include <memory>

#include "control_active_law.h"

#include "mixer.h"

namespace cli {
namespace {

template <typename Law>
model::LawStep armed(std::shared_ptr<Law> law) {
  law->set_armed(true);
  return model::LawStep(
      [law](const quad::AttitudeState& s, const quad::Setpoints& sp, float dt) { return law->update(s, sp, dt); });
}

template <typename Law>
model::LawFactory contract_factory() {
  return [] {
    auto law = std::make_shared<Law>();
    law->init();
    return armed(law);
  };
}

// One entry per registered class, in the generated order (QUAD_CONTROL_LAW_TYPES).
template <typename... Laws>
struct Registry {
  static model::LawFactory find(const std::string& name) {
    model::LawFactory found;
    const bool hits[] = {
        (name == control::RegisteredLaw<Laws>::folder() ? (found = contract_factory<Laws>(), true) : false)...};
    (void)hits;
    return found;
  }
  static std::vector<std::string> names() { return {control::RegisteredLaw<Laws>::folder()...}; }
};
using AllLaws = Registry<QUAD_CONTROL_LAW_TYPES>;

}  // namespace

std::vector<std::string> registered_laws() { return AllLaws::names(); }

std::string active_law() { return QUAD_CONTROL_LAW_NAME; }

model::LawFactory registered_law_factory(const std::string& name) { return AllLaws::find(name); }

model::LawFactory state_feedback_factory(const control::StateFeedback::Config& config) {
  return [config] {
    auto law = std::make_shared<control::StateFeedback>();
    law->init();
    law->configure(config);
    return armed(law);
  };
}

model::MixStep mixer_as_flown() {
  auto mix = std::make_shared<mixer::Mixer>();
  return [mix](const quad::VirtualCommands& u) {
    const quad::MotorPulses q = mix->mix(u, true);
    return model::Pulses{double(q.pulse_us[0]), double(q.pulse_us[1]), double(q.pulse_us[2]), double(q.pulse_us[3])};
  };
}

model::MixStep mixer_unrounded() {
  auto mix = std::make_shared<mixer::Mixer>();
  return [mix](const quad::VirtualCommands& u) {
    float m[quad::kMotorCount];
    mix->mix_commands(u, true, m);
    const double lo = mix->config().min_pulse_us, hi = mix->config().max_pulse_us;
    model::Pulses p;
    for (int i = 0; i < 4; ++i) p[i] = lo + m[i] * (hi - lo);
    return p;
  };
}

control::StateFeedback::Config state_feedback_config(const Eigen::MatrixXd& k) {
  control::StateFeedback::Config c = control::StateFeedback::default_config();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 6; ++j) c.k[i][j] = static_cast<float>(k(i, j));
  }
  return c;
}

}  // namespace cli

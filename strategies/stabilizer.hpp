// Stabilizers: one gradient-type update of the voltages from a reading, shared by
// the `hybrid`, `sgd` and `spsa` strategies.
//
// update() probes through the port as it needs (each probe is one period, phase
// probe, its error counts) and returns the next voltages. A probe whose reading
// shows a new target ends the update: its gradient would mix two targets, so no
// step is taken and the caller continues from that reading.
// One stabilizer per trial; not thread-safe.
#pragma once

#include <memory>
#include <string>

#include "framework/config/schema.hpp"
#include "framework/core/random.hpp"
#include "framework/loop/port.hpp"

namespace poltrack {

// Finite-difference stochastic gradient descent on the driven stages' voltages.
struct SgdOptions {
  double dd = 0.2;                      // V, perturbation of each voltage
  std::int64_t m = 1;                   // evaluations averaged per difference
  std::string differences = "central";  // central | forward
  std::string step = "proportional";    // proportional: gain*error + offset; constant: rate
  double gain = 10.0;                   // V^2 per unit chord
  double offset = 0.1;                  // V^2
  double rate = 0.5;                    // V^2, the constant step
  double momentum = 0.0;                // heavy-ball factor in [0, 1)
  std::string gradient = "measured";    // measured | oracle (true model, no time cost)
};

// Simultaneous-perturbation stochastic approximation (Spall): two measurements
// per gradient estimate, Rademacher perturbations from the strategy's stream.
struct SpsaOptions {
  std::string gains = "proportional";  // decaying: a/(k+1+A)^alpha, c/(k+1)^gamma;
                                       // constant: a, c; proportional: gain*error + offset, c
  double a = 0.5;                      // V^2
  double c = 0.2;                      // V
  double A = 10.0;                     // iterations
  double alpha = 0.602;
  double gamma = 0.101;
};

// Staying inside the driver's range: when a driven voltage's magnitude passes
// reset_at * v_limit (of the calibrated device), its stage moves to the equivalent
// setting of least retardation (Device::shortest_equivalent) — the same rotation, a
// retardation 2 pi m shorter along the same axis. A gradient tracker follows a
// drifting SOP by winding its retardation up without bound and would otherwise end
// clamped at the limit, where its gradient vanishes.
struct ResetOptions {
  double reset_at = 0.9;  // fraction of v_limit; 0 = never
};

class Stabilizer {
 public:
  virtual ~Stabilizer() = default;
  // From reading `r` (taken with r->applied; measured chord `err` to r->target).
  // Returns false if a probe showed a new target; then r points at that reading.
  virtual bool update(Port& port, const Reading*& r, double err, Voltages& next) = 0;
};

std::unique_ptr<Stabilizer> make_sgd(const SgdOptions& o, const ResetOptions& reset);
std::unique_ptr<Stabilizer> make_spsa(const SpsaOptions& s, const SgdOptions& proportional, const ResetOptions& reset,
                                      RandomStream rng);

// Applies the reset of ResetOptions to the first `stages` stages of v.
void keep_inside(const Device& device, const ResetOptions& reset, int stages, Voltages& v);

template <class Opt>
void add_reset_field(Schema<Opt>& s) {
  s.number("reset_at", static_cast<double Opt::*>(&ResetOptions::reset_at), "1",
           "fraction of v_limit past which a stage moves to its equivalent setting of least retardation (0 = never)",
           between(0, 1));
}

// The schema fields of SgdOptions / SpsaOptions for a strategy whose options
// derive from them; `prefix` is put before the SPSA names.
template <class Opt>
void add_sgd_fields(Schema<Opt>& s) {
  s.number("dd", static_cast<double Opt::*>(&SgdOptions::dd), "V", "finite-difference perturbation of each voltage",
           positive_volts())
      .integer("m", static_cast<std::int64_t Opt::*>(&SgdOptions::m), "count",
               "evaluations averaged per finite difference", between(1, 1000))
      .choice("differences", static_cast<std::string Opt::*>(&SgdOptions::differences), {"central", "forward"},
              "central: 2 probes per voltage; forward: 1 probe per voltage, the current reading as base")
      .choice("step", static_cast<std::string Opt::*>(&SgdOptions::step), {"proportional", "constant"},
              "proportional: gain * error + offset (the paper's); constant: rate")
      .number("gain", static_cast<double Opt::*>(&SgdOptions::gain), "V^2",
              "step = gain * error + offset, times the gradient (1/V)")
      .number("offset", static_cast<double Opt::*>(&SgdOptions::offset), "V^2",
              "constant part of the proportional step")
      .number("rate", static_cast<double Opt::*>(&SgdOptions::rate), "V^2", "the constant step", positive())
      .number("momentum", static_cast<double Opt::*>(&SgdOptions::momentum), "1", "heavy-ball momentum factor",
              Range{0.0, 1.0, false, true})
      .choice("gradient", static_cast<std::string Opt::*>(&SgdOptions::gradient), {"measured", "oracle"},
              "measured: probes cost periods; oracle: instant true-model gradient (reference code)");
}

template <class Opt>
void add_spsa_fields(Schema<Opt>& s, const std::string& prefix) {
  s.choice(prefix + "gains", static_cast<std::string Opt::*>(&SpsaOptions::gains),
           {"proportional", "constant", "decaying"},
           "proportional: a_k = gain * error + offset; constant: a_k = a, c_k = c; decaying: Spall's a/(k+1+A)^alpha, "
           "c/(k+1)^gamma")
      .number(prefix + "a", static_cast<double Opt::*>(&SpsaOptions::a), "V^2",
              "step gain a (constant and decaying gains)", positive())
      .number(prefix + "c", static_cast<double Opt::*>(&SpsaOptions::c), "V", "perturbation size c", positive_volts())
      .number(prefix + "A", static_cast<double Opt::*>(&SpsaOptions::A), "iterations",
              "stability constant A of the decaying gains", at_least(0))
      .number(prefix + "alpha", static_cast<double Opt::*>(&SpsaOptions::alpha), "1", "decay exponent of a_k",
              between(0, 2))
      .number(prefix + "gamma", static_cast<double Opt::*>(&SpsaOptions::gamma), "1", "decay exponent of c_k",
              between(0, 2));
}

// The loop of a stabilizer-only strategy (sgd, spsa): measure `start`, then one
// update per reading until the trial ends; a missing reading holds the voltages.
void run_stabilizer(Port& port, Stabilizer& stabilizer, const Voltages& start);

// Measured chord of a reading against `target`, or `fallback` for a missing reading.
double measured_chord(const Reading& r, const Stokes& target, double fallback);

}  // namespace poltrack

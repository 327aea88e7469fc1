// Every strategy and plant the application knows, by name. A new one is one
// file in strategies/ or plants/ plus one line here.
#include "app/registrations.hpp"

namespace poltrack {

void register_calibrations(Registry&);
void register_hybrid(Registry&);
void register_hold(Registry&);
void register_oracle(Registry&);
void register_predictive(Registry&);
void register_sgd(Registry&);
void register_spsa(Registry&);
void register_nlopt(Registry&);
void register_birefringence(Registry&);
void register_lightning(Registry&);
void register_linbo3_device(Registry&);
void register_paper_arcs(Registry&);
void register_random_walk(Registry&);
void register_replay(Registry&);
void register_scrambler(Registry&);
void register_static_drift(Registry&);
void register_target_schedules(Registry&);
void register_waveplates(Registry&);
void register_zoh(Registry&);

Registry make_registry() {
  Registry r;
  register_calibrations(r);
  register_hybrid(r);
  register_hold(r);
  register_oracle(r);
  register_predictive(r);
  register_sgd(r);
  register_spsa(r);
  register_nlopt(r);
  register_birefringence(r);
  register_lightning(r);
  register_linbo3_device(r);
  register_paper_arcs(r);
  register_random_walk(r);
  register_replay(r);
  register_scrambler(r);
  register_static_drift(r);
  register_target_schedules(r);
  register_waveplates(r);
  register_zoh(r);
  return r;
}

}  // namespace poltrack

// Every strategy and plant the application knows, by name. A new one is one
// file in strategies/ or plants/ plus one line here.
#include "registrations.hpp"

namespace poltrack {

void register_hybrid(Registry&);
void register_paper_arcs(Registry&);
void register_static_drift(Registry&);
void register_target_schedules(Registry&);

Registry make_registry() {
  Registry r;
  register_hybrid(r);
  register_paper_arcs(r);
  register_static_drift(r);
  register_target_schedules(r);
  return r;
}

}  // namespace poltrack

add_library(poltrack_plants STATIC birefringence.cpp ou_spline.cpp paper_arcs.cpp random_walk.cpp rotation_ode.cpp
                                   static_drift.cpp target_schedules.cpp waveplates.cpp)
target_link_libraries(poltrack_plants PUBLIC poltrack::config
                      PRIVATE SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunnonlinsolfixedpoint)
add_library(poltrack::plants ALIAS poltrack_plants)

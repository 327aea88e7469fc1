add_library(poltrack_plants STATIC birefringence.cpp lightning.cpp linbo3_device.cpp ou_spline.cpp paper_arcs.cpp random_walk.cpp rotation_ode.cpp replay.cpp scrambler.cpp sop_playback.cpp
                                   static_drift.cpp target_schedules.cpp waveplates.cpp sop_series.cpp)
target_link_libraries(poltrack_plants PUBLIC poltrack::config
                      PRIVATE SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunnonlinsolfixedpoint)
add_library(poltrack::plants ALIAS poltrack_plants)

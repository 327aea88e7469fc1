add_library(poltrack_plants STATIC paper_arcs.cpp static_drift.cpp target_schedules.cpp)
target_link_libraries(poltrack_plants PUBLIC poltrack::config)
add_library(poltrack::plants ALIAS poltrack_plants)

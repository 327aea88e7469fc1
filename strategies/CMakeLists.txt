add_library(poltrack_strategies STATIC hybrid.cpp hold.cpp oracle.cpp sgd.cpp spsa.cpp stabilizer.cpp nlopt.cpp
                                       calibrations.cpp device_fit.cpp predictive.cpp loop_model.cpp sop_tracker.cpp zoh.cpp)
target_link_libraries(poltrack_strategies PUBLIC poltrack::config)
target_link_libraries(poltrack_strategies PRIVATE ${NLOPT_LIBRARIES})
add_library(poltrack::strategies ALIAS poltrack_strategies)

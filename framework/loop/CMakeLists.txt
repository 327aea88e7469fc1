# The one-trial loop: port, strategy and plant interfaces, environment, recorder, metrics.
poltrack_layer(loop SOURCES port.cpp environment.cpp hold_error.cpp window_mean.cpp recorder.cpp metrics.cpp stage_properties.cpp USES hardware stats)
target_link_libraries(poltrack_loop PRIVATE fmt::fmt)

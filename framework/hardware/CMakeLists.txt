# The LiNbO3 controller device and the polarimeter.
poltrack_layer(hardware SOURCES device.cpp device_model.cpp polarimeter.cpp USES format)

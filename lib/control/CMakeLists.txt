tempo_library(tempo_control SOURCES observers.cpp bilateral.cpp device_packet.cpp DEPS tempo_robot)

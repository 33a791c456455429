tempo_library(tempo_control SOURCES observers.cpp bilateral.cpp DEPS tempo_robot)

tempo_library(tempo_robot SOURCES touch_model.cpp friction.cpp DEPS tempo_core Eigen3::Eigen)

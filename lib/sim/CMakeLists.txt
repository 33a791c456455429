tempo_library(tempo_sim SOURCES plant.cpp paper_contact.cpp arm.cpp pair.cpp sim_config.cpp waypoints.cpp scenarios.cpp pair_log.cpp DEPS tempo_control tempo_data)

tempo_library(tempo_writing SOURCES letters.cpp plan.cpp operator_forces.cpp DEPS tempo_sim)

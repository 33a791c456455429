tempo_library(tempo_writing SOURCES letters.cpp plan.cpp DEPS tempo_sim)

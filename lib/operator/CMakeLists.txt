tempo_library(tempo_operator SOURCES letters.cpp plan.cpp DEPS tempo_sim)

tempo_library(tempo_run SOURCES rollout.cpp DEPS tempo_record tempo_model)

tempo_library(tempo_eval SOURCES judge.cpp offline.cpp DEPS tempo_operator tempo_model)

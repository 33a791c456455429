tempo_library(tempo_eval SOURCES judge.cpp DEPS tempo_operator)

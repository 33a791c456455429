tempo_library(tempo_judge SOURCES judge.cpp DEPS tempo_writing)

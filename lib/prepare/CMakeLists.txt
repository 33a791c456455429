tempo_library(tempo_prepare SOURCES prepare.cpp DEPS tempo_data)

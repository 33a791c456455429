tempo_library(tempo_prepare SOURCES prepare.cpp stage.cpp DEPS tempo_data)

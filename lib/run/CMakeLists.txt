tempo_library(tempo_run SOURCES rollout.cpp playback.cpp ensemble.cpp sources.cpp corrected.cpp stages.cpp
              DEPS tempo_record tempo_model ${CMAKE_DL_LIBS})

tempo_library(tempo_eval SOURCES judge.cpp offline.cpp DEPS tempo_operator tempo_model)
# The trial grid needs the autonomous loop (lib/run), which needs the judge above: a target of its own.
tempo_library(tempo_grid SOURCES grid.cpp grid_io.cpp judge_files.cpp DEPS tempo_run)

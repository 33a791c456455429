# The top of the library: the trial grid (it runs the autonomous loop, lib/run), its files, judging recorded
# files, and the teacher-forced predictions of tempo-evaluate offline.
tempo_library(tempo_grid SOURCES grid.cpp grid_io.cpp judge_files.cpp offline.cpp stages.cpp DEPS tempo_run)

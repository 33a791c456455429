# One thin main per executable: CLI11 parses, the config is loaded and checked, one library call does the
# work, the exit code says how it went (docs/reference.md, "Exit codes").
function(tempo_app name sources)
  add_executable(${name} ${sources})
  target_compile_options(${name} PRIVATE ${TEMPO_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARGN})
endfunction()

tempo_app(tempo-bilateral tempo_bilateral.cpp tempo_sim)
tempo_app(tempo-record tempo_record.cpp tempo_record)
tempo_app(tempo-prepare tempo_prepare.cpp tempo_prepare)
tempo_app(tempo-train tempo_train.cpp tempo_train)
# A tool's subcommands in files of their own (commands.h).
tempo_app(tempo-evaluate "tempo_evaluate.cpp;evaluate_commands.cpp" tempo_grid)
tempo_app(tempo-run "tempo_run.cpp;run_playback.cpp;run_correct.cpp" tempo_run)
tempo_app(tempo-device-sim tempo_device_sim.cpp tempo_device)

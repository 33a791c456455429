# Google Benchmark binaries; `make bench` runs them and prints one table (scripts/bench_table.py).
add_executable(bench_sim bench_sim.cpp)
target_compile_options(bench_sim PRIVATE ${TEMPO_WARNINGS})
target_link_libraries(bench_sim PRIVATE tempo_sim benchmark::benchmark)

# One model step: the real-time engine against libtorch (links torch: the libtorch side of the comparison).
add_executable(bench_model bench_model.cpp)
target_compile_options(bench_model PRIVATE ${TEMPO_WARNINGS})
target_link_libraries(bench_model PRIVATE tempo_train benchmark::benchmark)

# Google Benchmark binaries; `make bench` runs them and prints one table (scripts/bench_table.py).
add_executable(bench_sim bench_sim.cpp)
target_compile_options(bench_sim PRIVATE ${TEMPO_WARNINGS})
target_link_libraries(bench_sim PRIVATE tempo_sim benchmark::benchmark)

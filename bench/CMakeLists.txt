# Google Benchmark binaries; `make bench` runs them and prints one table (scripts/bench_table.py).
add_executable(bench_sim bench_sim.cpp)
target_compile_options(bench_sim PRIVATE ${TEMPO_WARNINGS})
target_link_libraries(bench_sim PRIVATE tempo_run benchmark::benchmark)
add_dependencies(bench_sim tempo_device_sim)
target_compile_definitions(bench_sim PRIVATE TEMPO_SIM_DEVICE="$<TARGET_FILE:tempo_device_sim>")

# One model step: the real-time engine against libtorch (links torch: the libtorch side of the comparison).
add_executable(bench_model bench_model.cpp)
target_compile_options(bench_model PRIVATE ${TEMPO_WARNINGS})
target_include_directories(bench_model PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(bench_model PRIVATE tempo_train benchmark::benchmark)

# The plant against MuJoCo stepping the same arm (tests/mujoco_arm.h, the cross-check's model).
find_package(mujoco REQUIRED)
add_executable(bench_plant bench_plant.cpp)
target_compile_options(bench_plant PRIVATE ${TEMPO_WARNINGS})
target_include_directories(bench_plant PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(bench_plant PRIVATE tempo_sim mujoco::mujoco benchmark::benchmark)

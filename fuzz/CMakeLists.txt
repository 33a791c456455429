# libFuzzer targets (make fuzz), built with clang under -fsanitize=fuzzer,address,undefined by a configure
# with -DTEMPO_FUZZ=ON, which builds only the libraries without libtorch (train_config.cpp is compiled in
# here: it includes no torch header).
function(tempo_fuzzer name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/lib)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

tempo_fuzzer(fuzz_config fuzz_config.cpp ${CMAKE_SOURCE_DIR}/lib/train/train_config.cpp)
target_link_libraries(fuzz_config PRIVATE tempo_grid tempo_prepare)
tempo_fuzzer(fuzz_csv_import fuzz_csv_import.cpp)
target_link_libraries(fuzz_csv_import PRIVATE tempo_record)
tempo_fuzzer(fuzz_device_packet fuzz_device_packet.cpp)
target_link_libraries(fuzz_device_packet PRIVATE tempo_device)

tempo_library(tempo_sim SOURCES plant.cpp paper_contact.cpp arm.cpp pair.cpp sim_config.cpp waypoints.cpp scenarios.cpp pair_log.cpp device_server.cpp DEPS tempo_control tempo_data)
# The simulated Touch as a device library (control/tempo_device.h): what a run config's "device" loads in
# the tests. The static libraries it holds are built position-independent for it.
set_target_properties(tempo_core tempo_robot tempo_control tempo_data tempo_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(tempo_device_sim SHARED device_plugin.cpp)
target_link_libraries(tempo_device_sim PRIVATE tempo_sim)
target_compile_options(tempo_device_sim PRIVATE ${TEMPO_WARNINGS})

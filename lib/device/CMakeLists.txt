# A robot arm behind the device boundary: the link (in process, a device library, a device process over
# UDP), the simulated Touch opened from a trial's description, its UDP server (tempo-device-sim).
tempo_library(tempo_device SOURCES link.cpp simulated.cpp server.cpp DEPS tempo_writing ${CMAKE_DL_LIBS})
# The simulated Touch as a device library (control/tempo_device.h): what a config's "device" loads in the
# tests. The static libraries it holds are built position-independent for it.
set_target_properties(tempo_core tempo_robot tempo_control tempo_data tempo_sim tempo_writing tempo_device
                      PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(tempo_device_sim SHARED plugin.cpp)
target_link_libraries(tempo_device_sim PRIVATE tempo_device)
target_compile_options(tempo_device_sim PRIVATE ${TEMPO_WARNINGS})

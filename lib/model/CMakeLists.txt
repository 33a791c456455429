# The model without libtorch: variants, the model.h5 artifact and the real-time inference engine. The
# libtorch side (training) is lib/train, a target of its own, so that only it pays torch's compile time.
set(TEMPO_MODEL_SOURCES model_spec.cpp artifact.cpp engine.cpp lstm_kernel_generic.cpp)
# No floating-point traps are used, and without them the gate loops (exp, sigmoid, tanh) vectorise.
set_source_files_properties(lstm_kernel_generic.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  list(APPEND TEMPO_MODEL_SOURCES lstm_kernel_avx2.cpp lstm_kernel_avx512.cpp)
  set_source_files_properties(lstm_kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-mavx2;-mfma")
  set_source_files_properties(lstm_kernel_avx512.cpp PROPERTIES COMPILE_OPTIONS
                              "-fno-trapping-math;-mavx512f;-mfma")
  set_source_files_properties(lstm_kernel_generic.cpp PROPERTIES COMPILE_DEFINITIONS TEMPO_HAVE_SIMD_KERNELS)
endif()
tempo_library(tempo_model SOURCES ${TEMPO_MODEL_SOURCES} DEPS tempo_data)

# Training with libtorch, in a target of its own: only these sources include torch's headers.
# The fused LSTM layer calls BLAS (Debian's libblas, OpenBLAS through the alternatives) for its products,
# and splits its work with at::parallel_for, which is OpenMP in Debian's libtorch and, being inline, runs
# in parallel only where the caller is compiled with OpenMP.
find_package(BLAS REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
tempo_library(tempo_train SOURCES train_config.cpp fused_lstm.cpp lstm_module.cpp trainer.cpp stage.cpp
              DEPS tempo_model ${TORCH_LIBRARIES} ${BLAS_LIBRARIES} OpenMP::OpenMP_CXX)
# No floating-point traps are used, and without them the gate loops (exp, sigmoid, tanh) vectorise.
set_source_files_properties(fused_lstm.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;${OpenMP_CXX_FLAGS}")

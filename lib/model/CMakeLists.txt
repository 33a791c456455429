# The model without libtorch: variants, the model.h5 artifact and the real-time inference engine. The
# libtorch side (training) is lib/train, a target of its own, so that only it pays torch's compile time.
tempo_library(tempo_model SOURCES model_spec.cpp artifact.cpp engine.cpp DEPS tempo_data)

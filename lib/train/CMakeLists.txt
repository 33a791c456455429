# Training with libtorch, in a target of its own: only these sources include torch's headers.
tempo_library(tempo_train SOURCES train_config.cpp lstm_module.cpp trainer.cpp DEPS tempo_model ${TORCH_LIBRARIES})

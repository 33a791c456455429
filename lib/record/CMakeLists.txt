tempo_library(tempo_record SOURCES record_config.cpp recorder.cpp import_csv.cpp stages.cpp DEPS tempo_judge tempo_device tempo_sim tempo_data)

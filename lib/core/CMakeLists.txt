tempo_library(tempo_core
  SOURCES atomic_file.cpp json_reader.cpp version.cpp
  DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(tempo_core PRIVATE TEMPO_VERSION="${PROJECT_VERSION}"
  TEMPO_DATA_DIR="${TEMPO_DATA_DIR}")

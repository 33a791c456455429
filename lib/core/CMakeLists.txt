tempo_library(tempo_core
  SOURCES atomic_file.cpp json_reader.cpp version.cpp tool_main.cpp progress.cpp sha256.cpp udp.cpp stop_signal.cpp
  DEPS nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_definitions(tempo_core PRIVATE TEMPO_VERSION="${PROJECT_VERSION}"
  TEMPO_DATA_DIR="${TEMPO_DATA_DIR}")

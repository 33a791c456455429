// libFuzzer target (make fuzz): the bytes as a device CSV log, imported as tempo-record import does
// (record/import_csv.h), then timed by the letter judge. The import must return a demonstration or throw
// tempo's InputError; any other exception, a crash or a sanitizer report is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "core/error.h"
#include "core/version.h"
#include "judge/judge.h"
#include "record/import_csv.h"
#include "record/recorder.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tempo;
  static const robot::RobotModel robot(robot::LoadRobotParameters(DataDir() + "/robots/touch.json"));
  static const std::string file = "/tmp/tempo_fuzz_csv_import." + std::to_string(::getpid()) + ".csv";
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (f == nullptr) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    const data::Demonstration d = record::ImportCsvDemonstration(file, "A", 3.0, 0, 1000, robot);
    record::MeasuredTime(d, judge::JudgeConfig{});
  } catch (const InputError&) {
  }
  std::remove(file.c_str());
  return 0;
}

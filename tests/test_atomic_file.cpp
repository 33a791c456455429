#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>

#include "core/atomic_file.h"
#include "core/error.h"

namespace tempo {
namespace {

std::string TempPath(const std::string& name) { return ::testing::TempDir() + "tempo_atomic_" + name; }
bool Exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

TEST(AtomicOutput, LeavesNothingAtTheTargetWithoutCommit) {
  const std::string target = TempPath("uncommitted.txt");
  std::remove(target.c_str());
  {
    AtomicOutput out(target);
    std::ofstream(out.temp_path()) << "partial";
    EXPECT_TRUE(Exists(out.temp_path()));
  }
  EXPECT_FALSE(Exists(target));
}

TEST(AtomicOutput, KeepsThePreviousFileUntilCommitThenReplacesIt) {
  const std::string target = TempPath("replace.txt");
  WriteTextFileAtomically(target, "old");
  {
    AtomicOutput out(target);
    std::ofstream(out.temp_path()) << "new";
    EXPECT_EQ(ReadTextFile(target), "old");
    out.Commit();
  }
  EXPECT_EQ(ReadTextFile(target), "new");
}

TEST(ReadTextFile, NamesTheFileWhenItIsMissingOrADirectory) {
  try {
    ReadTextFile(TempPath("does-not-exist.json"));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("does-not-exist.json: no such file"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadTextFile(::testing::TempDir()), InputError);
}

TEST(WriteTextFileAtomically, FailsClearlyInAMissingDirectory) {
  EXPECT_THROW(WriteTextFileAtomically("/nonexistent-dir-tempo/x.txt", "x"), IoError);
}

}  // namespace
}  // namespace tempo

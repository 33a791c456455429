#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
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

// A killed writer's temporary file is removed by the next writer of the same target; a live writer's is not.
TEST(AtomicOutput, RemovesTheTemporaryFilesOfDeadWritersOnly) {
  const std::string target = TempPath("stale.txt");
  const std::string mine = AtomicOutput(target).temp_path();  // <target>.tmp.<host>.<our pid>
  const std::string prefix = mine.substr(0, mine.rfind('.') + 1);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(0);
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);  // a pid no process has now
  const std::string dead = prefix + std::to_string(child), live = prefix + std::to_string(::getppid());
  const std::string other_host = target + ".tmp.elsewhere." + std::to_string(child);
  for (const std::string& p : {dead, live, other_host}) std::ofstream(p) << "partial";
  WriteTextFileAtomically(target, "new");
  EXPECT_FALSE(Exists(dead));
  EXPECT_TRUE(Exists(live));
  EXPECT_TRUE(Exists(other_host));
  std::remove(live.c_str());
  std::remove(other_host.c_str());
}

TEST(CheckCanCreate, LeavesNothingBehindAndKeepsAnExistingTarget) {
  const std::string target = TempPath("check.txt");
  std::remove(target.c_str());
  CheckCanCreate(target);
  EXPECT_FALSE(Exists(target));
  EXPECT_FALSE(Exists(AtomicOutput(target).temp_path()));
  WriteTextFileAtomically(target, "kept");
  CheckCanCreate(target);
  EXPECT_EQ(ReadTextFile(target), "kept");
}

TEST(CheckCanCreate, RefusesADirectoryAndAMissingDirectoryNamingThePath) {
  EXPECT_THROW(CheckCanCreate(::testing::TempDir()), IoError);
  try {
    CheckCanCreate("/nonexistent-dir-tempo/x.h5");
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir-tempo/x.h5: cannot create the file"),
              std::string::npos)
        << e.what();
  }
}

// The merge of evaluation shards copies their rollouts this way: the same tree, each file complete, no
// temporary file left, a previous file replaced; a target that cannot be written is an IoError naming it.
TEST(CopyTreeAtomically, CopiesEveryFileAndReplacesPreviousOnes) {
  namespace fs = std::filesystem;
  const std::string from = TempPath("tree_from"), to = TempPath("tree_to");
  fs::remove_all(from);
  fs::remove_all(to);
  CreateDirectories(from + "/SI-TL");
  WriteTextFileAtomically(from + "/SI-TL/A_2s.h5", "new A");
  WriteTextFileAtomically(from + "/top.txt", "top");
  CreateDirectories(to + "/SI-TL");
  WriteTextFileAtomically(to + "/SI-TL/A_2s.h5", "old A");
  WriteTextFileAtomically(to + "/SI-TL/C_2s.h5", "kept C");
  CopyTreeAtomically(from, to);
  EXPECT_EQ(ReadTextFile(to + "/SI-TL/A_2s.h5"), "new A");
  EXPECT_EQ(ReadTextFile(to + "/SI-TL/C_2s.h5"), "kept C");
  EXPECT_EQ(ReadTextFile(to + "/top.txt"), "top");
  size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(to)) files += e.is_regular_file();
  EXPECT_EQ(files, 3u) << "a temporary file was left";
  fs::remove_all(to);
  WriteTextFileAtomically(to, "a file where the tree's directory should be");
  try {
    CopyTreeAtomically(from, to);
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(to + ": cannot create the directory"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace tempo

#include "core/sha256.h"

namespace tempo {
namespace {
TEST(Sha256, MatchesTheStandardTestVectors) {
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}
}  // namespace
}  // namespace tempo

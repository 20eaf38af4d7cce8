// TempFile: exclusive creation beside the destination, removal unless committed, the usual
// permissions after commit, stale files of killed writers removed (a planted symlink removed as a
// link, its target untouched), and removal by the signal handler in a child killed by SIGTERM.
#include "engine/io/temp_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>
#include <utime.h>

#include <csignal>
#include <filesystem>

#include "engine/io/file_io.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> namesIn(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(TempFile, RemovedUnlessCommittedAndKeepsTheExtension) {
  test::TempDir dir;
  std::string kept;
  {
    auto t = TempFile::create(dir.file("image.png"));
    ASSERT_TRUE(t.ok()) << t.error().message();
    kept = t->path();
    EXPECT_EQ(fs::path(kept).parent_path(), dir.path());
    EXPECT_EQ(fs::path(kept).extension(), ".png");
    EXPECT_EQ(fs::path(kept).filename().string().rfind(".image.png.tmp-", 0), 0u) << kept;
    EXPECT_TRUE(fs::exists(kept));
  }
  EXPECT_FALSE(fs::exists(kept));
  EXPECT_TRUE(namesIn(dir.path()).empty());
  auto t = TempFile::create(dir.file("a.txt"));
  ASSERT_TRUE(t.ok());
  ASSERT_EQ(::write(t->fd(), "abc", 3), 3);
  ASSERT_TRUE(t->commit().ok());
  EXPECT_EQ(*readFile(dir.file("a.txt")), "abc");
  EXPECT_EQ(namesIn(dir.path()), std::vector<std::string>{"a.txt"});
  struct stat st {};
  ASSERT_EQ(::stat(dir.file("a.txt").c_str(), &st), 0);
  EXPECT_NE(st.st_mode & 0044, 0u);  // readable by others, as files usually are (umask 022)
}

TEST(TempFile, StaleFilesOfKilledWritersAreRemovedAndSymlinksNotFollowed) {
  test::TempDir dir;
  const std::string victim = dir.file("victim.txt");
  test::writeFile(victim, "precious");
  const std::string stale = dir.file(".out.json.tmp-abcdef.json");
  const std::string fresh = dir.file(".out.json.tmp-ghijkl.json");
  const std::string link = dir.file(".out.json.tmp-zzzzzz.json");
  test::writeFile(stale, "left by kill -9");
  test::writeFile(fresh, "a live writer's");
  fs::create_symlink(victim, link);
  const struct timeval old[2] = {{std::time(nullptr) - 7200, 0}, {std::time(nullptr) - 7200, 0}};
  ASSERT_EQ(::utimes(stale.c_str(), old), 0);
  ASSERT_EQ(::lutimes(link.c_str(), old), 0);
  ASSERT_TRUE(writeFileAtomic(dir.file("out.json"), "{}").ok());
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_FALSE(fs::is_symlink(link));
  EXPECT_TRUE(fs::exists(fresh));  // under an hour old: maybe another writer's
  EXPECT_EQ(*readFile(victim), "precious");
  EXPECT_EQ(*readFile(dir.file("out.json")), "{}");
}

TEST(TempFile, SigtermRemovesLiveTemporaryFiles) {
  test::TempDir dir;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    installTempFileCleanup();
    auto t = TempFile::create(dir.file("model.pt"));
    if (!t.ok()) ::_exit(3);
    ::raise(SIGTERM);
    ::_exit(4);  // not reached
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << status;
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  EXPECT_TRUE(namesIn(dir.path()).empty()) << namesIn(dir.path()).size();
}

}  // namespace
}  // namespace mojo::engine

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <thread>

#include "bamddpg/util/text_file.h"

using bamddpg::writeTextFile;

TEST(TextFile, CreatesTheDirectoriesAndWritesTheWholeText) {
  const std::filesystem::path root = "/tmp/bamddpg_test_text_file";
  std::filesystem::remove_all(root);
  const std::string path = (root / "a" / "b" / "table.md").string();
  writeTextFile(path, "| x |\n| 1 |\n");
  std::ifstream in(path);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()), "| x |\n| 1 |\n");
  writeTextFile(path, "shorter");  // replaces, not appends
  std::ifstream again(path);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(again), std::istreambuf_iterator<char>()), "shorter");
  std::filesystem::remove_all(root);
}

TEST(TextFile, SaysWhichPathItCouldNotWrite) {
  const std::string blocker = "/tmp/bamddpg_test_text_file_blocker";
  std::filesystem::remove_all(blocker);
  std::ofstream(blocker) << "a file where a directory should be";
  try {
    writeTextFile(blocker + "/sub/table.md", "x");
    FAIL() << "wrote below a regular file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(blocker), std::string::npos) << e.what();
  }
  std::filesystem::remove(blocker);
}

// A process killed while it rewrites a file (a training run's curve on resume, its settings.yaml)
// leaves the old text or the new one, never a part of either; its temporary is the only trace.
TEST(TextFile, AWriterKilledAtAnyMomentLeavesTheOldTextOrTheNew) {
  const std::filesystem::path dir = "/tmp/bamddpg_test_text_file_kills";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "learning_curve.csv").string();
  constexpr size_t kSize = 4u << 20;  // big enough that a write takes a while
  const std::string a(kSize, 'a'), b(kSize, 'b');
  writeTextFile(path, a);
  for (int kill = 0; kill < 20; ++kill) {
    const pid_t writer = ::fork();
    ASSERT_GE(writer, 0);
    if (writer == 0) {
      for (int i = 0;; ++i) writeTextFile(path, i % 2 ? a : b);
    }
    // Killed at a different moment of its loop each time (1 to 20 ms in).
    std::this_thread::sleep_for(std::chrono::milliseconds(1 + kill));
    ::kill(writer, SIGKILL);
    ::waitpid(writer, nullptr, 0);
    std::ifstream in(path, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_TRUE(text == a || text == b) << "kill " << kill << ": " << text.size() << " bytes of mixed or cut text";
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (entry.path() != path) std::filesystem::remove(entry.path());  // the killed writer's temporary
    }
  }
  std::filesystem::remove_all(dir);
}

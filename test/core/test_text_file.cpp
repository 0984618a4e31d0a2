#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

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

// The track borders file between our robot module (writer) and the bridge (reader).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "bamddpg/envs/torcs/track_borders.h"
#include "bamddpg/util/text_file.h"

using bamddpg::BorderPoint;

namespace {

const std::string kPath = "/tmp/bamddpg_test_track_borders.txt";

std::vector<BorderPoint> square() {
  return {{0, 5, 0, -5}, {100, 5, 100, -5}, {100.25, 105, 95.125, 105}, {-1e-3, 105, -7.5, 99.75}};
}

std::string errorOf(const std::string& text) {
  bamddpg::writeTextFile(kPath, text);
  try {
    bamddpg::readTrackBorders(kPath);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// The numbers go through std::to_chars and std::from_chars, which ignore the locale TORCS sets.
TEST(TrackBorders, ReadBackExactlyAsWritten) {
  bamddpg::writeTrackBorders(kPath, square());
  const std::vector<BorderPoint> back = bamddpg::readTrackBorders(kPath);
  ASSERT_EQ(back.size(), 4u);
  for (size_t k = 0; k < back.size(); ++k) {
    EXPECT_EQ(back[k].left_x, square()[k].left_x);
    EXPECT_EQ(back[k].left_y, square()[k].left_y);
    EXPECT_EQ(back[k].right_x, square()[k].right_x);
    EXPECT_EQ(back[k].right_y, square()[k].right_y);
  }
  EXPECT_NE(bamddpg::readTextFile(kPath).find("100.25 105 95.125 105\n"), std::string::npos);
  EXPECT_FALSE(std::ifstream(kPath + ".partial." + std::to_string(::getpid())).good()) << "the partial file is left";
}

TEST(TrackBorders, MalformedFilesAreRefusedNamingTheLine) {
  EXPECT_NE(errorOf("# header\n0 1 2 3\n0 1 2\n4 5 6 7\n").find(":3: not four finite numbers"), std::string::npos);
  EXPECT_NE(errorOf("0 1 2 3\n0 1 2 nan\n4 5 6 7\n").find(":2: not four finite numbers"), std::string::npos);
  EXPECT_NE(errorOf("0 1 2 3\n0 1 2 3 4\n4 5 6 7\n").find(":2: more than four numbers"), std::string::npos);
  EXPECT_NE(errorOf("0,5 1 2 3\n").find(":1:"), std::string::npos);
  EXPECT_NE(errorOf("0 1 2 3\n4 5 6 7\n").find("fewer than three points"), std::string::npos);
  std::remove(kPath.c_str());
  EXPECT_NE(errorOf("").find("fewer than three"), std::string::npos);
  std::remove(kPath.c_str());
  try {
    bamddpg::readTrackBorders(kPath);
    ADD_FAILURE() << "a missing file was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(kPath), std::string::npos);
  }
}

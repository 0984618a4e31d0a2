// scripts/plot_runs.py on a known learning curve: a PNG comes out, and a directory without a
// curve gets a clear error and a failing exit status instead of an empty picture.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "bamddpg/util/text_file.h"

using namespace bamddpg;

namespace {

std::string tempDir(const std::string& name) {
  return ::testing::TempDir() + "bamddpg_plot_" + name + "_" + std::to_string(::getpid());
}

int runPlot(const std::string& args, const std::string& log) {
  const std::string command = "/usr/bin/python3 " BAMDDPG_PLOT_SCRIPT " " + args + " > " + log + " 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Three members taking turns for 60 episodes, returns rising; a lap check every 9 episodes.
void writeRun(const std::string& dir) {
  std::string curve = "episode,env,member,steps,return,success,laps,ending,total_steps,wall_time\n";
  for (int e = 0; e < 60; ++e) {
    curve += std::to_string(e) + ",0," + std::to_string(e % 3) + ",100," + std::to_string(10.0 * e + (e % 3)) +
             ",0,0,off track," + std::to_string(100 * (e + 1)) + "," + std::to_string(2.0 * e) + "\n";
  }
  writeTextFile(dir + "/learning_curve.csv", curve);
  std::string checks = "episode,total_steps,passed,steps,total_reward,wall_time\n";
  for (int e = 9; e <= 54; e += 9) {
    checks += std::to_string(e) + "," + std::to_string(100 * e) + "," + (e > 30 ? "1" : "0") + ",900,1000," +
              std::to_string(2.0 * e) + "\n";
  }
  writeTextFile(dir + "/lap_checks.csv", checks);
}

bool isPng(const std::string& path, size_t min_bytes) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in || static_cast<size_t>(in.tellg()) < min_bytes) return false;
  in.seekg(0);
  char magic[8];
  in.read(magic, 8);
  return std::string(magic, 8) == std::string("\x89PNG\r\n\x1a\n", 8);
}

}  // namespace

TEST(PlotRuns, ARunAndASweepBecomePngs) {
  const std::string sweep = tempDir("sweep");
  writeRun(sweep + "/seed_1");
  writeRun(sweep + "/seed_2");
  const std::string one = sweep + "/one.png", all = sweep + "/all.png";
  EXPECT_EQ(runPlot(sweep + "/seed_1 --out " + one + " --window 5", sweep + "/log1.txt"), 0)
      << readTextFile(sweep + "/log1.txt");
  EXPECT_TRUE(isPng(one, 10000)) << one;
  EXPECT_EQ(runPlot(sweep + " --out " + all, sweep + "/log2.txt"), 0) << readTextFile(sweep + "/log2.txt");
  EXPECT_TRUE(isPng(all, 10000)) << all;
}

TEST(PlotRuns, ADirectoryWithoutACurveIsAnError) {
  const std::string empty = tempDir("empty");
  writeTextFile(empty + "/note.txt", "no run here\n");
  const std::string png = empty + "/x.png";
  EXPECT_NE(runPlot(empty + " --out " + png, empty + "/log.txt"), 0);
  EXPECT_NE(readTextFile(empty + "/log.txt").find("plot_runs:"), std::string::npos) << readTextFile(empty + "/log.txt");
  EXPECT_FALSE(std::ifstream(png).good());
}

TEST(PlotRuns, GroupsSideBySideAndPerMember) {
  const std::string dir = tempDir("compare");
  writeRun(dir + "/a/seed_1");
  writeRun(dir + "/a/seed_2");
  writeRun(dir + "/b/seed_1");
  const std::string png = dir + "/fig.png";
  EXPECT_EQ(runPlot("--compare A=" + dir + "/a B=" + dir + "/b --by-member --out " + png, dir + "/log.txt"), 0)
      << readTextFile(dir + "/log.txt");
  EXPECT_TRUE(isPng(png, 10000)) << png;
  EXPECT_NE(runPlot("--compare " + dir + "/a --out " + dir + "/bad.png", dir + "/log2.txt"), 0)
      << "a group needs a label";
  EXPECT_NE(readTextFile(dir + "/log2.txt").find("LABEL=DIR"), std::string::npos) << readTextFile(dir + "/log2.txt");
}

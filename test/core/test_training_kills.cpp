// Faults of a training run. bamddpg_arm_experiment SIGKILLed 20 times at random moments (a seeded schedule) and resumed
// with --resume each time ends with exactly the actors of a run that was never interrupted, byte
// for byte; every resume succeeds, none goes back before the checkpoint the previous process
// wrote, and the learning curve holds every episode once. Prints faults injected / recovered /
// lost, as the fault scripts do.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include "../common/child_process.h"
#include "bamddpg/learning/checkpoint.h"
#include "bamddpg/run/training_run.h"
#include "bamddpg/util/text_file.h"

using namespace bamddpg;

namespace {

const std::vector<std::string> kSettings = {
    "--members",     "2",      "--hidden",           "32,32", "--episodes",      "400", "--threads", "1",
    "--check-every", "10",     "--check-episodes",   "3",     "--eval-episodes", "3",   "--seed",    "3",
    "--quiet",       "--urdf", BAMDDPG_TEST_ARM_URDF};

std::string tempDir(const std::string& name) {
  return ::testing::TempDir() + "bamddpg_kills_" + name + "_" + std::to_string(::getpid());
}

bamddpg_test::Child start(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> argv{BAMDDPG_ARM_TOOL};
  argv.insert(argv.end(), args.begin(), args.end());
  return bamddpg_test::spawn(argv, log);
}

std::vector<std::string> withOut(const std::string& dir) {
  std::vector<std::string> args = kSettings;
  args.insert(args.end(), {"--out", dir, "--force"});
  return args;
}

// The episodes a checkpoint holds (-1: none yet).
int checkpointEpisode(const std::string& dir) {
  const std::string path = dir + "/" + TrainingRun::kCheckpoint;
  if (!std::ifstream(path).good()) return -1;
  Ensemble ensemble(ensembleConfigFor(inspectCheckpoint(path)));
  std::string text;
  loadCheckpoint(path, ensemble, nullptr, &text);
  return RunState::parse(text).episode;
}

// The learning curve's episode lines, each without its last field (the wall time).
std::vector<std::string> curveWithoutWallTime(const std::string& dir) {
  std::istringstream curve(readTextFile(dir + "/" + TrainingRun::kCurve));
  std::vector<std::string> lines;
  std::string line;
  std::getline(curve, line);  // the header
  while (std::getline(curve, line)) lines.push_back(line.substr(0, line.rfind(',')));
  return lines;
}

}  // namespace

TEST(TrainingKills, TwentySigkillsAndResumesEndWithTheUninterruptedActors) {
  const std::string reference = tempDir("reference");
  const auto began = std::chrono::steady_clock::now();
  auto whole = start(withOut(reference), reference + ".log");
  ASSERT_EQ(whole.wait(300.0), 0) << whole.output();
  // Kills land at random shares of the uninterrupted run's time, so that on a fast or a loaded
  // machine alike most of them hit a run between two checkpoints.
  const double run_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - began).count();

  const std::string dir = tempDir("killed");
  std::mt19937 schedule(20261215);
  std::uniform_real_distribution<double> share(0.05, 0.3);
  int injected = 0, recovered = 0, lost = 0, restarts = 0;
  int saved = -1;  // the episodes of the latest checkpoint seen on disk
  std::vector<std::string> args = withOut(dir);
  for (int attempt = 0; injected < 20; ++attempt) {
    ASSERT_LT(attempt, 200) << "the run kept finishing before 20 faults were injected";
    auto child = start(args, dir + ".log." + std::to_string(attempt));
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(share(schedule) * run_ms));
    const int code = ::kill(child.pid, SIGKILL) == 0 ? child.wait(60.0) : -1;
    const std::string out = child.output();
    if (code == 0) {
      // Finished before the kill: start over from scratch, so every fault lands mid-run.
      std::system(("rm -rf " + dir).c_str());
      args = withOut(dir);
      saved = -1;
      ++restarts;
      continue;
    }
    ASSERT_EQ(code, 128 + SIGKILL) << "attempt " << attempt << " did not die of the kill:\n" << out;
    ++injected;
    const int now = checkpointEpisode(dir);  // throws (fails the test) on a damaged checkpoint
    std::printf("kill %d: the checkpoint holds %d episodes\n", injected, now);
    if (now < saved) ++lost;
    if (now >= 0) {
      ++recovered;
      saved = now;
      args = {"--resume", dir};
    } else {
      args = withOut(dir);  // killed before its first checkpoint: nothing to resume
    }
  }
  auto last = start(args, dir + ".log.last");
  ASSERT_EQ(last.wait(300.0), 0) << last.output();
  std::printf(
      "faults injected: %d, resumed from a checkpoint: %d, checkpoints lost: %d (runs restarted because "
      "they finished first: %d)\n",
      injected, recovered, lost, restarts);
  EXPECT_EQ(lost, 0);
  EXPECT_GE(recovered, 10) << "too few kills landed after a checkpoint to show resuming";

  const std::string actors = readTextFile(dir + "/" + TrainingRun::kLastActors);
  EXPECT_FALSE(actors.empty());
  EXPECT_TRUE(actors == readTextFile(reference + "/" + TrainingRun::kLastActors))
      << "the resumed run's actors differ from the uninterrupted run's";
  // Every episode exactly once, in order, with the uninterrupted run's figures (all but the wall time).
  const std::vector<std::string> resumed = curveWithoutWallTime(dir), uninterrupted = curveWithoutWallTime(reference);
  ASSERT_EQ(resumed.size(), 400u);
  for (size_t e = 0; e < resumed.size(); ++e) {
    EXPECT_EQ(std::stoi(resumed[e].substr(0, resumed[e].find(','))), static_cast<int>(e));
    EXPECT_EQ(resumed[e], uninterrupted.at(e));
  }
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp."), std::string::npos) << "left behind: " << entry.path();
  }
}

// A disk that fills up mid-run (a 1.5 MB tmpfs; the checkpoint with its replay outgrows it): the
// failed writes are reported, training goes on to the end, and the last checkpoint that fitted
// stays whole and loadable. Needs root for the mount; elsewhere the test says so and is skipped.
TEST(TrainingFaults, AFullDiskIsReportedTrainingGoesOnAndTheLastCheckpointLoads) {
  if (::geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
  const std::string dir = tempDir("full_disk");
  std::filesystem::create_directories(dir);
  ASSERT_EQ(std::system(("mount -t tmpfs -o size=1536k bamddpg_full_disk " + dir).c_str()), 0);
  std::vector<std::string> args = kSettings;
  args.insert(args.end(), {"--out", dir + "/run"});
  auto run = start(args, dir + ".log");
  const int code = run.wait(300.0);
  const std::string out = run.output();
  int saved = -2;
  try {
    saved = checkpointEpisode(dir + "/run");
  } catch (const std::exception& e) {
    ADD_FAILURE() << "the last checkpoint does not load: " << e.what();
  }
  std::system(("umount " + dir).c_str());
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("write failed: No space left on device; training goes on, the previous checkpoint stays"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("Table 1"), std::string::npos) << "training and evaluation went on to the end";
  EXPECT_GT(saved, 0) << "an early checkpoint fitted";
  EXPECT_LT(saved, 400) << "the disk was to fill up before the end";
  size_t refused = 0;
  for (size_t at = out.find("No space left"); at != std::string::npos; at = out.find("No space left", at + 1))
    ++refused;
  std::printf(
      "faults injected: a full disk; writes refused and reported: %zu; training went on: %s; the last whole "
      "checkpoint holds %d episodes\n",
      refused, code == 0 ? "yes" : "no", saved);
}

#include <gtest/gtest.h>

#include <zlib.h>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

#include "bamddpg/learning/checkpoint.h"

using namespace bamddpg;

namespace {

EnsembleConfig config(uint64_t seed, std::vector<int> hidden = {8, 8}) {
  EnsembleConfig c;
  c.members = 2;
  c.threads = 1;
  c.seed = seed;
  c.member.state_size = 3;
  c.member.action_size = 2;
  c.member.actor_hidden = hidden;
  c.member.critic_hidden = hidden;
  c.member.batch_size = 4;
  return c;
}

ReplayConfig replayConfig() {
  ReplayConfig r;
  r.capacity = 40;
  r.subsample_ratio = 0.5;
  return r;
}

void fill(CentralReplay& replay, int count) {
  Rng rng(4);
  std::uniform_real_distribution<float> u(-1, 1);
  for (int k = 0; k < count; ++k) {
    const float s[3] = {u(rng), u(rng), u(rng)}, a[2] = {u(rng), u(rng)}, s2[3] = {u(rng), u(rng), u(rng)};
    replay.store(TransitionView{s, a, u(rng), s2, k % 7 == 0});
  }
}

std::vector<uint8_t> readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void writeBytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// An edited file with a valid checksum again, so that only the edit is wrong.
void fixChecksum(std::vector<uint8_t>& bytes) {
  const uint32_t crc =
      static_cast<uint32_t>(crc32(crc32(0L, Z_NULL, 0), bytes.data(), static_cast<uInt>(bytes.size() - 4)));
  std::memcpy(bytes.data() + bytes.size() - 4, &crc, 4);
}

void expectSameMembers(Ensemble& a, Ensemble& b) {
  for (int i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.member(i).actor().params(), b.member(i).actor().params());
    EXPECT_EQ(a.member(i).actorTarget().params(), b.member(i).actorTarget().params());
    EXPECT_EQ(a.member(i).critic().params(), b.member(i).critic().params());
    EXPECT_EQ(a.member(i).criticTarget().params(), b.member(i).criticTarget().params());
    EXPECT_EQ(a.member(i).actorOptimizer().secondMoment(), b.member(i).actorOptimizer().secondMoment());
    EXPECT_EQ(a.member(i).criticOptimizer().firstMoment(), b.member(i).criticOptimizer().firstMoment());
    EXPECT_EQ(a.member(i).criticOptimizer().steps(), b.member(i).criticOptimizer().steps());
  }
}

class CheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = ::testing::TempDir() + "bamddpg_test_" + std::to_string(::getpid()) + ".ckpt";
    fill(replay_, 60);
    for (int step = 0; step < 5; ++step) trained_.updateAll(replay_);
    saveCheckpoint(path_, trained_, &replay_);
  }
  void TearDown() override { std::remove(path_.c_str()); }

  // Loading `bytes` must fail with a message containing `expected` and change nothing.
  void expectRejected(const std::vector<uint8_t>& bytes, const std::string& expected) {
    writeBytes(path_, bytes);
    Ensemble target(config(99));
    const Vector before = target.member(1).critic().params();
    CentralReplay target_replay(replayConfig(), 3, 2, 2, 1);
    try {
      loadCheckpoint(path_, target, &target_replay);
      ADD_FAILURE() << "a bad checkpoint was accepted (expected: " << expected << ")";
    } catch (const CheckpointError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
    EXPECT_EQ(target.member(1).critic().params(), before);
    EXPECT_EQ(target_replay.size(), 0);
  }

  std::string path_;
  Ensemble trained_{config(5)};
  CentralReplay replay_{replayConfig(), 3, 2, 2, 8};
};

}  // namespace

TEST_F(CheckpointTest, RoundTripIsBitExactAndTrainingContinuesIdentically) {
  Ensemble loaded(config(99));
  CentralReplay loaded_replay(replayConfig(), 3, 2, 2, 1);
  loadCheckpoint(path_, loaded, &loaded_replay);
  expectSameMembers(trained_, loaded);
  EXPECT_EQ(loaded_replay.buffer().records(), replay_.buffer().records());
  EXPECT_EQ(loaded_replay.buffer().nextSlot(), replay_.buffer().nextSlot());
  for (int i = 0; i < 2; ++i) EXPECT_EQ(loaded_replay.sampler().subsample(i), replay_.sampler().subsample(i));

  fill(replay_, 3);
  fill(loaded_replay, 3);
  trained_.updateAll(replay_);
  loaded.updateAll(loaded_replay);
  expectSameMembers(trained_, loaded);
}

TEST_F(CheckpointTest, APartlyFilledReplayStoresOnlyItsSlotsInUseAndRoundTrips) {
  // 10 of 40 slots: the file holds 10 records (an early checkpoint of a 100000-transition buffer
  // is small), and the buffer loads back identical, the unused slots zero as in a fresh one.
  CentralReplay partly(replayConfig(), 3, 2, 2, 8);
  fill(partly, 10);
  const std::string path = path_ + ".partly";
  saveCheckpoint(path, trained_, &partly);
  const Index record_floats = 2 * 3 + 2 + 2;
  EXPECT_GE(readBytes(path_).size(), readBytes(path).size() + 30 * record_floats * sizeof(Scalar))
      << "the full buffer's file holds 30 more records";
  CentralReplay loaded(replayConfig(), 3, 2, 2, 1);
  Ensemble target(config(99));
  loadCheckpoint(path, target, &loaded);
  EXPECT_EQ(loaded.size(), 10);
  EXPECT_EQ(loaded.buffer().records(), partly.buffer().records());
  EXPECT_EQ(loaded.buffer().nextSlot(), partly.buffer().nextSlot());
  for (int i = 0; i < 2; ++i) EXPECT_EQ(loaded.sampler().subsample(i), partly.sampler().subsample(i));
  fill(partly, 35);  // on past the end of the ring, the same way
  fill(loaded, 35);
  EXPECT_EQ(loaded.buffer().records(), partly.buffer().records());
  std::remove(path.c_str());
}

TEST_F(CheckpointTest, InspectReportsShapesAndBuildsAMatchingEnsemble) {
  const CheckpointInfo info = inspectCheckpoint(path_);
  EXPECT_EQ(info.version, kCheckpointVersion);
  EXPECT_EQ(info.members, 2);
  EXPECT_EQ(info.actor.layer_sizes, (std::vector<int>{3, 8, 8, 2}));
  EXPECT_EQ(info.critic.layer_sizes, (std::vector<int>{5, 8, 8, 1}));
  EXPECT_TRUE(info.has_replay);
  Ensemble rebuilt(ensembleConfigFor(info));
  loadCheckpoint(path_, rebuilt);
  EXPECT_EQ(rebuilt.member(1).actor().params(), trained_.member(1).actor().params());
}

TEST_F(CheckpointTest, ActorsOnlyFilesAreSmallAndActLikeTheEnsemble) {
  const std::string actors = path_ + ".actors";
  saveActors(actors, trained_);
  const CheckpointInfo info = inspectCheckpoint(actors);
  EXPECT_TRUE(info.actors_only);
  EXPECT_FALSE(info.has_replay);
  EXPECT_LT(readBytes(actors).size(), readBytes(path_).size() / 4);
  Ensemble loaded(ensembleConfigFor(info));
  const Vector untouched_critic = loaded.member(0).critic().params();
  loadCheckpoint(actors, loaded);
  EXPECT_EQ(loaded.member(0).critic().params(), untouched_critic);
  const float state[3] = {0.3f, -0.2f, 0.9f};
  float expected[2], got[2];
  trained_.aggregateAct(state, expected);
  loaded.aggregateAct(state, got);
  EXPECT_EQ(expected[0], got[0]);
  EXPECT_EQ(expected[1], got[1]);
  EXPECT_EQ(loaded.member(1).actorTarget().params(), trained_.member(1).actor().params());
  CentralReplay replay(replayConfig(), 3, 2, 2, 1);
  EXPECT_THROW(loadCheckpoint(actors, loaded, &replay), CheckpointError);  // no buffer in it
  std::remove(actors.c_str());
}

TEST_F(CheckpointTest, MergedActorsAreEveryInputsMembersInOrderAndActAsTheirMean) {
  EnsembleConfig three = config(7);
  three.members = 3;
  Ensemble other(three);
  const std::string other_path = path_ + ".other", merged_path = path_ + ".merged";
  saveActors(other_path, other);
  EXPECT_EQ(mergeActors({path_, other_path}, merged_path), 5);  // a full checkpoint and an actors-only one
  const CheckpointInfo info = inspectCheckpoint(merged_path);
  EXPECT_TRUE(info.actors_only);
  ASSERT_EQ(info.members, 5);
  Ensemble merged(ensembleConfigFor(info));
  loadCheckpoint(merged_path, merged);
  for (int i = 0; i < 5; ++i) {
    const Ensemble& source = i < 2 ? trained_ : other;
    EXPECT_EQ(merged.member(i).actor().params(), source.member(i < 2 ? i : i - 2).actor().params()) << i;
  }
  const float state[3] = {0.3f, -0.2f, 0.9f};
  float mean_of_two[2], mean_of_three[2], mean[2];
  trained_.aggregateAct(state, mean_of_two);
  other.aggregateAct(state, mean_of_three);
  merged.aggregateAct(state, mean);
  for (int d = 0; d < 2; ++d) EXPECT_NEAR(mean[d], (2 * mean_of_two[d] + 3 * mean_of_three[d]) / 5, 1e-6);
  // Other actors' shapes are refused, naming the file, and nothing is written.
  const std::string narrow_path = path_ + ".narrow", refused_path = path_ + ".refused";
  saveActors(narrow_path, Ensemble(config(8, {4, 4})));
  try {
    mergeActors({path_, narrow_path}, refused_path);
    ADD_FAILURE() << "actors of another shape were merged";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find(narrow_path), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::ifstream(refused_path).good());
  EXPECT_THROW(mergeActors({path_, path_ + ".missing"}, refused_path), CheckpointError);
  for (const std::string& p : {other_path, merged_path, narrow_path}) std::remove(p.c_str());
}

// The settings an actors file stores, as a TORCS run's: opaque to the checkpoint.
const SettingsList kPolicy{{"action_repeat", "4"}, {"gear_upshift_kmh", "[83, 131, 178, 227, 277]"}};

TEST_F(CheckpointTest, ActorsFilesStoreThePolicyTheyActWithAndOlderFilesNone) {
  const std::string stamped = path_ + ".stamped", plain = path_ + ".plain";
  saveActors(stamped, trained_, kPolicy);
  saveActors(plain, trained_);
  EXPECT_EQ(inspectCheckpoint(stamped).policy, kPolicy);
  EXPECT_TRUE(inspectCheckpoint(plain).policy.empty());
  EXPECT_TRUE(inspectCheckpoint(path_).policy.empty());  // a full checkpoint: its run's settings.yaml says
  Ensemble loaded(config(99));
  loadCheckpoint(stamped, loaded);
  EXPECT_EQ(loaded.member(1).actor().params(), trained_.member(1).actor().params());
  // A version 3 file (written before policies were stored) still loads, with none; one claiming
  // a policy is refused.
  std::vector<uint8_t> bytes = readBytes(plain);
  bytes[8] = 3;
  fixChecksum(bytes);
  writeBytes(plain, bytes);
  EXPECT_EQ(inspectCheckpoint(plain).version, 3u);
  loadCheckpoint(plain, loaded);
  bytes = readBytes(stamped);
  bytes[8] = 3;
  fixChecksum(bytes);
  expectRejected(bytes, "a policy before version 4");
  for (const std::string& p : {stamped, plain}) std::remove(p.c_str());
}

TEST_F(CheckpointTest, APolicyOfACraftedSizeOrNamingASettingTwiceIsRefused) {
  const std::string stamped = path_ + ".stamped";
  saveActors(stamped, trained_, kPolicy);
  const std::vector<uint8_t> bytes = readBytes(stamped);
  // The policy follows magic, version, flags, the three sizes and both shapes (a count, the
  // sizes, the output activation each).
  const size_t policy_at = 8 + 4 + 4 + 3 * 4 + 2 * (4 + 4 * 4 + 4);
  uint32_t count;
  std::memcpy(&count, bytes.data() + policy_at, 4);
  ASSERT_EQ(count, 2u) << "the layout this test edits changed";
  std::vector<uint8_t> huge = bytes;
  const uint32_t crafted = 1u << 31;
  std::memcpy(huge.data() + policy_at, &crafted, 4);
  fixChecksum(huge);
  expectRejected(huge, "invalid policy size");
  // A name twice: "gear_upshift_kmh" made "action_repeat"'s length's twin is the simplest edit,
  // so the test stores two names of one length.
  saveActors(stamped, trained_, {{"pedals", "both"}, {"repeat", "4"}});
  std::vector<uint8_t> twice = readBytes(stamped);
  const size_t second_name = policy_at + 4 + (8 + 6) + (8 + 4) + 8;
  ASSERT_EQ(
      std::string(twice.begin() + static_cast<long>(second_name), twice.begin() + static_cast<long>(second_name) + 6),
      "repeat");
  std::memcpy(twice.data() + second_name, "pedals", 6);
  fixChecksum(twice);
  expectRejected(twice, "the policy names pedals twice");
  // The writer refuses what the reader would.
  EXPECT_THROW(saveActors(stamped, trained_, {{"", "4"}}), CheckpointError);
  EXPECT_THROW(saveActors(stamped, trained_, {{"pedals", "both"}, {"pedals", "one_foot"}}), CheckpointError);
  std::remove(stamped.c_str());
}

TEST_F(CheckpointTest, MergedActorsStoreTheirInputsPolicyAndRefuseAnother) {
  const std::string a = path_ + ".a", b = path_ + ".b", plain = path_ + ".plain", merged = path_ + ".merged";
  const SettingsList other{{"action_repeat", "2"}, {"gear_upshift_kmh", "[83, 131, 178, 227, 277]"}};
  saveActors(a, trained_, kPolicy);
  saveActors(b, trained_, kPolicy);
  saveActors(plain, trained_);
  EXPECT_EQ(mergeActors({plain, a, b}, merged), 6);
  EXPECT_EQ(inspectCheckpoint(merged).policy, kPolicy);
  EXPECT_EQ(mergeActors({plain}, merged, other), 2);  // stamping a file that stores none
  EXPECT_EQ(inspectCheckpoint(merged).policy, other);
  std::remove(merged.c_str());
  for (const std::vector<std::string>& inputs : {std::vector<std::string>{a, merged}, std::vector<std::string>{a}}) {
    saveActors(merged, trained_, other);
    const SettingsList given = inputs.size() == 1 ? other : SettingsList{};
    try {
      mergeActors(inputs, path_ + ".refused", given);
      ADD_FAILURE() << "actors of two policies were merged";
    } catch (const CheckpointError& e) {
      EXPECT_NE(std::string(e.what()).find("stores a policy other than"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(std::ifstream(path_ + ".refused").good());
  }
  // Replacing the stored policy: the inputs must still agree with each other.
  EXPECT_EQ(mergeActors({a, b}, merged, other, true), 4);
  EXPECT_EQ(inspectCheckpoint(merged).policy, other);
  EXPECT_THROW(mergeActors({a, merged}, path_ + ".refused", kPolicy, true), CheckpointError);
  EXPECT_THROW(mergeActors({a}, path_ + ".refused", {}, true), CheckpointError);
  EXPECT_FALSE(std::ifstream(path_ + ".refused").good());
  for (const std::string& p : {a, b, plain, merged}) std::remove(p.c_str());
}

TEST_F(CheckpointTest, RejectsTruncatedFilesAtEveryLength) {
  const std::vector<uint8_t> bytes = readBytes(path_);
  for (size_t length :
       {size_t(0), size_t(5), size_t(12), bytes.size() / 3, bytes.size() / 2, bytes.size() - 4, bytes.size() - 1}) {
    SCOPED_TRACE(length);
    const std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<long>(length));
    // Too short for a header: "truncated"; otherwise the checksum no longer matches.
    expectRejected(cut, length < 20 ? "truncated" : "checksum");
  }
}

TEST_F(CheckpointTest, RejectsCorruptedBytes) {
  std::vector<uint8_t> bytes = readBytes(path_);
  for (size_t offset : {size_t(20), bytes.size() / 2, bytes.size() - 2}) {
    std::vector<uint8_t> bad = bytes;
    bad[offset] ^= 0x40;
    expectRejected(bad, "checksum");
  }
  std::vector<uint8_t> bad_magic = bytes;
  bad_magic[0] = 'X';
  expectRejected(bad_magic, "bad magic");
}

TEST_F(CheckpointTest, RejectsAnotherFormatVersion) {
  std::vector<uint8_t> bytes = readBytes(path_);
  bytes[8] = 77;  // version field, then a valid checksum so only the version is wrong
  fixChecksum(bytes);
  expectRejected(bytes, "format version 77");
}

TEST_F(CheckpointTest, RejectsOtherShapesAndMissingParts) {
  Ensemble wider(config(1, {16, 8}));
  const Vector before = wider.member(0).actor().params();
  try {
    loadCheckpoint(path_, wider);
    ADD_FAILURE() << "a checkpoint with other layer sizes was accepted";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("actor is 3-8-8-2"), std::string::npos) << e.what();
  }
  EXPECT_EQ(wider.member(0).actor().params(), before);

  EnsembleConfig three = config(1);
  three.members = 3;
  Ensemble more(three);
  EXPECT_THROW(loadCheckpoint(path_, more), CheckpointError);

  Ensemble no_replay_source(config(3));
  saveCheckpoint(path_, no_replay_source);
  Ensemble target(config(4));
  CentralReplay target_replay(replayConfig(), 3, 2, 2, 1);
  EXPECT_THROW(loadCheckpoint(path_, target, &target_replay), CheckpointError);

  EXPECT_THROW(loadCheckpoint(path_ + ".missing", target), CheckpointError);
}

TEST_F(CheckpointTest, TwinCriticsRoundTripAndTrainOnIdentically) {
  EnsembleConfig twins = config(5);
  twins.member.twin_critics = true;
  twins.member.target_noise = 0.2;
  twins.member.policy_delay = 2;
  Ensemble trained(twins);
  for (int step = 0; step < 5; ++step) trained.updateAll(replay_);
  saveCheckpoint(path_, trained, &replay_);
  const CheckpointInfo info = inspectCheckpoint(path_);
  EXPECT_TRUE(info.twin_critics);
  EnsembleConfig rebuilt = ensembleConfigFor(info);
  EXPECT_TRUE(rebuilt.member.twin_critics);
  twins.seed = 99;
  Ensemble loaded(twins);
  CentralReplay loaded_replay(replayConfig(), 3, 2, 2, 1);
  loadCheckpoint(path_, loaded, &loaded_replay);
  expectSameMembers(trained, loaded);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(trained.member(i).twinCritic().params(), loaded.member(i).twinCritic().params());
    EXPECT_EQ(trained.member(i).twinCriticTarget().params(), loaded.member(i).twinCriticTarget().params());
    EXPECT_EQ(trained.member(i).twinCriticOptimizer().secondMoment(),
              loaded.member(i).twinCriticOptimizer().secondMoment());
  }
  fill(replay_, 3);
  fill(loaded_replay, 3);
  for (int step = 0; step < 3; ++step) {
    trained.updateAll(replay_);
    loaded.updateAll(loaded_replay);
  }
  expectSameMembers(trained, loaded);

  // Into members with one critic each (and the other way round): refused, nothing changed.
  Ensemble single(config(7));
  const Vector before = single.member(0).critic().params();
  try {
    loadCheckpoint(path_, single);
    ADD_FAILURE() << "twin critics were loaded into single-critic members";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("holds twin critics"), std::string::npos) << e.what();
  }
  EXPECT_EQ(single.member(0).critic().params(), before);
  saveCheckpoint(path_, single);
  EXPECT_THROW(loadCheckpoint(path_, loaded), CheckpointError);
  // Actors alone carry no critic: they load into either kind.
  saveActors(path_, trained);
  loadCheckpoint(path_, single);
  EXPECT_EQ(single.member(1).actor().params(), trained.member(1).actor().params());
}

TEST_F(CheckpointTest, VersionOneFilesStillLoad) {
  // Version 2 only added the twin flag and its parts: a file without them, marked version 1, is
  // what earlier builds wrote (the policies shipped before the twins are such files).
  std::vector<uint8_t> bytes = readBytes(path_);
  bytes[8] = 1;
  fixChecksum(bytes);
  writeBytes(path_, bytes);
  EXPECT_EQ(inspectCheckpoint(path_).version, 1u);
  Ensemble loaded(config(99));
  CentralReplay loaded_replay(replayConfig(), 3, 2, 2, 1);
  loadCheckpoint(path_, loaded, &loaded_replay);
  expectSameMembers(trained_, loaded);
}

namespace {
// Where the replay's records begin in a file: found by their bytes (the states are random).
size_t recordsOffset(const std::vector<uint8_t>& bytes, const ReplayBuffer& buffer) {
  const auto* first = reinterpret_cast<const uint8_t*>(buffer.records().data());
  const size_t length = static_cast<size_t>(buffer.recordSize()) * sizeof(Scalar);
  const auto at = std::search(bytes.begin(), bytes.end(), first, first + length);
  return at == bytes.end() ? bytes.size() : static_cast<size_t>(at - bytes.begin());
}
}  // namespace

// Version 5 stores a record's step count where version 4 had 1 for terminal and 0 for not: such
// a file loads with one step each, the terminal ones negated; a count of 0 is refused.
TEST_F(CheckpointTest, VersionFourRecordsLoadAsOneStepEachAndAZeroStepCountIsRefused) {
  std::vector<uint8_t> bytes = readBytes(path_);
  const size_t offset = recordsOffset(bytes, replay_.buffer());
  ASSERT_LT(offset, bytes.size()) << "the records were not found in the file";
  const size_t record_bytes = static_cast<size_t>(replay_.buffer().recordSize()) * sizeof(Scalar);
  std::vector<uint8_t> zero_steps = bytes;
  for (Index slot = 0; slot < replay_.size(); ++slot) {
    const Scalar old_end = replay_.buffer().terminal(slot) ? Scalar(1) : Scalar(0);
    std::memcpy(bytes.data() + offset + (slot + 1) * record_bytes - sizeof(Scalar), &old_end, sizeof(Scalar));
  }
  bytes[8] = 4;
  fixChecksum(bytes);
  writeBytes(path_, bytes);
  Ensemble loaded(config(99));
  CentralReplay loaded_replay(replayConfig(), 3, 2, 2, 1);
  loadCheckpoint(path_, loaded, &loaded_replay);
  EXPECT_EQ(loaded_replay.buffer().records(), replay_.buffer().records());
  int terminals = 0;
  for (Index slot = 0; slot < replay_.size(); ++slot) terminals += replay_.buffer().terminal(slot) ? 1 : 0;
  EXPECT_GT(terminals, 0) << "the test must hold both kinds";
  EXPECT_LT(terminals, replay_.size()) << "the test must hold both kinds";

  const Scalar no_step = 0;
  std::memcpy(zero_steps.data() + offset + 3 * record_bytes - sizeof(Scalar), &no_step, sizeof(Scalar));
  fixChecksum(zero_steps);
  expectRejected(zero_steps, "a replay record's step count is not a whole number from 1 to");
}

TEST_F(CheckpointTest, AHeaderAskingForHugeNetworksIsRefusedBeforeAnyAllocation) {
  std::vector<uint8_t> bytes = readBytes(path_);
  // The actor's shape follows magic, version, flags and the three sizes: its count, then sizes.
  const size_t actor_sizes = 8 + 4 + 4 + 3 * 4 + 4;
  const int32_t huge = 1 << 30;
  std::memcpy(bytes.data() + actor_sizes + 4, &huge, 4);  // the first hidden layer
  fixChecksum(bytes);
  writeBytes(path_, bytes);
  try {
    inspectCheckpoint(path_);
    ADD_FAILURE() << "a header with a 2^30-wide layer was accepted";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("larger than the file"), std::string::npos) << e.what();
  }
}

namespace {
// The refusal of a CRC-valid file whose header was changed at `offset` to `value`.
std::string refusalOf(const std::string& path, size_t offset, int32_t value) {
  std::vector<uint8_t> bytes = readBytes(path);
  std::memcpy(bytes.data() + offset, &value, 4);
  fixChecksum(bytes);
  writeBytes(path, bytes);
  try {
    inspectCheckpoint(path);
  } catch (const CheckpointError& e) {
    return e.what();
  }
  return "accepted";
}
}  // namespace

// Found by fuzz_checkpoint: an actors-only file holds no critic, so the file's size cannot bound
// the critic (here 2^24 wide) an ensemble built from its header would allocate; nor did the header's state size
// have to be the actor's input (the ensemble is built from the former).
TEST_F(CheckpointTest, AnActorsOnlyHeaderCannotAskForHugeCriticsOrOtherEnds) {
  const std::string actors = path_ + ".actors";
  saveActors(actors, trained_);
  const std::vector<uint8_t> original = readBytes(actors);
  const size_t actor_count = 8 + 4 + 4 + 3 * 4;  // magic, version, flags, members, state, action
  int32_t layers = 0;
  std::memcpy(&layers, original.data() + actor_count, 4);
  const size_t critic_count = actor_count + 4 + 4 * static_cast<size_t>(layers) + 4;
  EXPECT_NE(refusalOf(actors, critic_count + 8, 1 << 24).find("more than this build loads"), std::string::npos);
  writeBytes(actors, original);
  EXPECT_NE(refusalOf(actors, 8 + 4 + 4 + 4, 1 << 24).find("do not fit its state and action sizes"), std::string::npos);
  writeBytes(actors, original);
  EXPECT_NO_THROW(inspectCheckpoint(actors));
  std::remove(actors.c_str());
}

// Found by fuzz_checkpoint: two critic layers 2^31 - 1 wide make a parameter count (over 9.2e18)
// beyond every integer type; the refusal printed it through a conversion to long long, which was
// undefined (UBSan) and, on x86-64, gave a negative count.
TEST_F(CheckpointTest, AHeaderCountBeyondEveryIntegerIsRefusedWithItsCount) {
  const std::string actors = path_ + ".actors";
  saveActors(actors, trained_);
  std::vector<uint8_t> bytes = readBytes(actors);
  const size_t actor_count = 8 + 4 + 4 + 3 * 4;
  int32_t layers = 0;
  std::memcpy(&layers, bytes.data() + actor_count, 4);
  const size_t critic_count = actor_count + 4 + 4 * static_cast<size_t>(layers) + 4;
  int32_t critic_layers = 0;
  std::memcpy(&critic_layers, bytes.data() + critic_count, 4);
  ASSERT_GE(critic_layers, 4) << "the test needs two hidden critic layers";
  const int32_t widest = std::numeric_limits<int32_t>::max();
  std::memcpy(bytes.data() + critic_count + 8, &widest, 4);
  std::memcpy(bytes.data() + critic_count + 12, &widest, 4);
  fixChecksum(bytes);
  writeBytes(actors, bytes);
  try {
    inspectCheckpoint(actors);
    ADD_FAILURE() << "a header of 1e19 parameters was accepted";
  } catch (const CheckpointError& e) {
    const std::string why = e.what();
    EXPECT_NE(why.find("more than this build loads"), std::string::npos) << why;
    const size_t count = why.find("hold ");
    ASSERT_NE(count, std::string::npos) << why;
    EXPECT_GT(std::stod(why.substr(count + 5)), 9.2e18) << "not the header's count: " << why;
  }
  std::remove(actors.c_str());
}

// A full checkpoint holds every critic too, so the file's size bounds them: a header asking for
// critics 20000 wide (10 million parameters, within the build's limit) in a file of a few
// hundred KB is refused before an ensemble of that size (about 240 MB with targets and Adam) is built.
TEST_F(CheckpointTest, AFullHeaderCannotAskForCriticsLargerThanTheFile) {
  saveCheckpoint(path_, trained_);
  const std::vector<uint8_t> original = readBytes(path_);
  const size_t actor_count = 8 + 4 + 4 + 3 * 4;
  int32_t layers = 0;
  std::memcpy(&layers, original.data() + actor_count, 4);
  const size_t critic_count = actor_count + 4 + 4 * static_cast<size_t>(layers) + 4;
  EXPECT_NE(refusalOf(path_, critic_count + 8, 20000).find("larger than the file"), std::string::npos);
  writeBytes(path_, original);
  EXPECT_NO_THROW(inspectCheckpoint(path_));
}

// A directory where a checkpoint is expected is refused by name, not read as an endless file.
TEST(CheckpointFile, ADirectoryIsRefusedAsNotARegularFile) {
  try {
    inspectCheckpoint("/tmp");
    ADD_FAILURE() << "a directory was read as a checkpoint";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
}

// Found by fuzz_checkpoint: a replay section with a few records stored and a capacity of
// billions made the loader lay the records out at that capacity (40 GB) before comparing it
// with the caller's buffer, and even when the caller loads no buffer. Now the capacity is
// checked first, and without a buffer to load into the records are not laid out at all.
TEST(CheckpointReplay, AHugeCapacityWithFewRecordsAsksForNoMemory) {
  const std::string path = ::testing::TempDir() + "bamddpg_test_capacity_" + std::to_string(::getpid()) + ".ckpt";
  Ensemble ensemble(config(5));
  CentralReplay partial(replayConfig(), 3, 2, 2, 8);
  fill(partial, 10);  // 10 of 40: stored compactly
  saveCheckpoint(path, ensemble, &partial);
  std::vector<uint8_t> bytes = readBytes(path);
  const int64_t header[3] = {40, 10, 10};  // capacity, size, next
  const auto at = std::search(bytes.begin(), bytes.end(), reinterpret_cast<const uint8_t*>(header),
                              reinterpret_cast<const uint8_t*>(header) + sizeof(header));
  ASSERT_NE(at, bytes.end()) << "no replay header (capacity 40, size 10, next 10) in the file";
  const int64_t huge = int64_t(4) << 30;  // 4e9 records of 10 floats: 160 GB laid out
  std::memcpy(&*at, &huge, sizeof(huge));
  fixChecksum(bytes);
  writeBytes(path, bytes);
  Ensemble target(config(99));
  EXPECT_NO_THROW(loadCheckpoint(path, target));  // no buffer asked for: the networks load
  expectSameMembers(target, ensemble);
  CentralReplay buffer(replayConfig(), 3, 2, 2, 1);
  try {
    loadCheckpoint(path, target, &buffer);
    ADD_FAILURE() << "a replay of another capacity was loaded";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("differs from the buffer's 40"), std::string::npos) << e.what();
  }
  EXPECT_EQ(buffer.size(), 0);
  std::remove(path.c_str());
}

#include "bamddpg/learning/checkpoint.h"

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "bamddpg/util/text_file.h"
#include "binary_io.h"

namespace bamddpg {

namespace {

using binary_io::crcOf;
using binary_io::Reader;
using binary_io::Writer;

constexpr char kMagic[8] = {'B', 'A', 'M', 'D', 'D', 'P', 'G', '\n'};
constexpr uint32_t kFlagReplay = 1u;
constexpr uint32_t kFlagActorsOnly = 2u;
constexpr uint32_t kFlagTwinCritics = 4u;
constexpr uint32_t kFlagRunState = 8u;
constexpr uint32_t kFlagPolicy = 16u;
constexpr uint32_t kFlagPolicyAverage = 32u;
constexpr uint32_t kKnownFlags =
    kFlagReplay | kFlagActorsOnly | kFlagTwinCritics | kFlagRunState | kFlagPolicy | kFlagPolicyAverage;
constexpr size_t kMaxRunStateBytes = size_t{1} << 28;
// The most steps a stored transition may span (n_step is far below it).
constexpr int kMaxRecordSteps = 1 << 20;
// A TORCS policy is 7 settings; the bound only keeps a crafted count from asking for memory.
constexpr uint32_t kMaxPolicySettings = 256;
// The most weights and biases (actors and critics, all members) a checkpoint may describe: 2^25,
// 128 MB of floats per copy (networks, targets and two Adam moments make four). The largest
// ensemble here, 30 members of 300-600 with twin critics, holds 17 million.
constexpr double kMaxEnsembleParameters = 33554432.0;

template <typename VectorT>
void putVector(Writer& w, const VectorT& v) {
  w.putArray(v.data(), static_cast<size_t>(v.size()));
}

struct StagedAdam {
  long steps;
  std::vector<Scalar> m, v;
};

struct StagedMember {
  std::vector<Scalar> actor, actor_target, critic, critic_target;
  StagedAdam actor_adam, critic_adam;
  std::vector<Scalar> twin, twin_target;
  StagedAdam twin_adam;
  std::vector<Scalar> policy_average;
  Rng rng;
};

struct StagedReplay {
  Index capacity, size, next;
  std::vector<Scalar> records;
  double ratio;
  std::vector<std::vector<int32_t>> in, out;
  Rng rng;
};

void putAdam(Writer& w, const Adam<Scalar>& adam) {
  w.put<int64_t>(adam.steps());
  putVector(w, adam.firstMoment());
  putVector(w, adam.secondMoment());
}

StagedAdam getAdam(Reader& r, size_t size) {
  StagedAdam adam;
  adam.steps = static_cast<long>(r.get<int64_t>());
  if (adam.steps < 0) r.fail("negative optimiser step count");
  adam.m = r.getArray<Scalar>(size);
  adam.v = r.getArray<Scalar>(size);
  return adam;
}

std::vector<uint8_t> readFile(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    throw CheckpointError("checkpoint " + path + ": not a regular file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError("checkpoint " + path + ": cannot open the file (missing or unreadable)");
  // At once, by the file's size: a character iterator took a fifth of the checkpoint fuzzer's
  // time, and a checkpoint with its replay buffer is hundreds of MB.
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size < 0 || !in) throw CheckpointError("checkpoint " + path + ": cannot tell the file's size");
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size)) {
    throw CheckpointError("checkpoint " + path + ": read error (the file shrank while it was read?)");
  }
  return bytes;
}

// Weights and biases of a network of this shape.
double parameterCount(const MlpShape& shape) {
  double count = 0.0;
  for (size_t l = 0; l + 1 < shape.layer_sizes.size(); ++l) {
    count += (static_cast<double>(shape.layer_sizes[l]) + 1.0) * shape.layer_sizes[l + 1];
  }
  return count;
}

// Returns them: the policy's flag has no field of its own (a stored policy is never empty).
uint32_t readFlags(Reader& r, CheckpointInfo& info) {
  const auto flags = r.get<uint32_t>();
  info.has_replay = (flags & kFlagReplay) != 0;
  info.actors_only = (flags & kFlagActorsOnly) != 0;
  info.twin_critics = (flags & kFlagTwinCritics) != 0;
  info.has_run_state = (flags & kFlagRunState) != 0;
  info.policy_average = (flags & kFlagPolicyAverage) != 0;
  if (flags & ~kKnownFlags) r.fail("unknown flags " + std::to_string(flags));
  if ((flags & kFlagPolicy) != 0 && info.version < 4) r.fail("invalid flags (a policy before version 4)");
  if (info.has_run_state && info.version < 2) r.fail("invalid flags (a run state in a version 1 file)");
  if (info.has_replay && info.actors_only) r.fail("invalid flags (a replay buffer without critics)");
  if (info.twin_critics && (info.actors_only || info.version < 2)) r.fail("invalid flags (twin critics)");
  if (info.policy_average && info.actors_only) r.fail("invalid flags (a policy average in an actors file)");
  return flags;
}

// What makes a stored policy unreadable as settings, or "".
std::string policyProblem(const SettingsList& policy) {
  if (policy.size() > kMaxPolicySettings) return "invalid policy size " + std::to_string(policy.size());
  for (size_t i = 0; i < policy.size(); ++i) {
    if (policy[i].first.empty()) return "the policy has a setting without a name";
    for (size_t j = 0; j < i; ++j) {
      if (policy[j].first == policy[i].first) return "the policy names " + policy[i].first + " twice";
    }
  }
  return "";
}

void putPolicy(Writer& w, const SettingsList& policy) {
  w.put<uint32_t>(static_cast<uint32_t>(policy.size()));
  for (const auto& [key, value] : policy) {
    w.putString(key);
    w.putString(value);
  }
}

SettingsList getPolicy(Reader& r) {
  const auto count = r.get<uint32_t>();
  if (count == 0 || count > kMaxPolicySettings) r.fail("invalid policy size " + std::to_string(count));
  SettingsList policy;
  for (uint32_t i = 0; i < count; ++i) {
    std::string key = r.getString();
    policy.emplace_back(std::move(key), r.getString());
  }
  const std::string problem = policyProblem(policy);
  if (!problem.empty()) r.fail(problem);
  return policy;
}

void checkNetworksFit(Reader& r, const CheckpointInfo& info, size_t file_size) {
  // A header whose networks could not fit is refused before anyone builds an ensemble of that
  // size (a crafted header could ask for terabytes): every member's actor is in the file, and so
  // are its critics unless the file holds actors only; those are bounded by kMaxEnsembleParameters.
  const double in_file = info.actors_only ? parameterCount(info.actor) : info.parameters() / info.members;
  if (in_file * info.members * sizeof(Scalar) > static_cast<double>(file_size)) {
    r.fail("the header's networks are larger than the file (damaged or crafted)");
  }
  const double all_params = info.parameters();
  if (all_params > kMaxEnsembleParameters) {
    // Printed as a double: a crafted header's count can exceed every integer type (found by
    // fuzz_checkpoint: converting 1.2e19 to long long was undefined behaviour).
    char count[32];
    std::snprintf(count, sizeof(count), "%.0f", all_params);
    r.fail(std::string("the header's networks hold ") + count + " parameters, more than this build loads (" +
           std::to_string(static_cast<long long>(kMaxEnsembleParameters)) + "; damaged or crafted)");
  }
}

// Checks magic, checksum and version, and reads the header.
CheckpointInfo readHeader(Reader& r, const std::vector<uint8_t>& bytes, const std::string& path) {
  const size_t minimum = sizeof(kMagic) + 2 * sizeof(uint32_t) + sizeof(uint32_t);
  if (bytes.size() < minimum)
    throw CheckpointError("checkpoint " + path + ": truncated (" + std::to_string(bytes.size()) + " bytes)");
  if (std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    throw CheckpointError("checkpoint " + path + ": not a bamddpg checkpoint (bad magic)");
  }
  uint32_t stored_crc;
  std::memcpy(&stored_crc, bytes.data() + bytes.size() - sizeof(uint32_t), sizeof(uint32_t));
  for (size_t i = 0; i < sizeof(kMagic); ++i) r.get<char>();
  // The checksum first: a damaged file must not be reported as another format version.
  if (crcOf(bytes.data(), bytes.size() - sizeof(uint32_t)) != stored_crc) {
    r.fail("checksum mismatch (the file is corrupted or truncated)");
  }
  CheckpointInfo info;
  info.version = r.get<uint32_t>();
  if (info.version < 1 || info.version > kCheckpointVersion) {
    r.fail("format version " + std::to_string(info.version) + ", this build reads versions 1 to " +
           std::to_string(kCheckpointVersion));
  }
  const uint32_t flags = readFlags(r, info);
  info.members = r.get<int32_t>();
  info.state_size = r.get<int32_t>();
  info.action_size = r.get<int32_t>();
  if (info.members < 1 || info.state_size < 1 || info.action_size < 1) r.fail("invalid sizes in the header");
  info.actor = r.getShape();
  info.critic = r.getShape();
  if ((flags & kFlagPolicy) != 0) info.policy = getPolicy(r);
  if (info.policy_average) {
    info.policy_average_rate = r.get<double>();
    if (!(info.policy_average_rate > 0.0 && info.policy_average_rate <= 1.0)) r.fail("invalid policy average rate");
  }
  // An ensemble is built from the sizes in the header: they must be the networks' own ends.
  const std::vector<int>& actor = info.actor.layer_sizes;
  const std::vector<int>& critic = info.critic.layer_sizes;
  if (actor.front() != info.state_size || actor.back() != info.action_size ||
      static_cast<double>(critic.front()) != static_cast<double>(info.state_size) + info.action_size ||
      critic.back() != 1) {
    r.fail("the header's network shapes do not fit its state and action sizes");
  }
  checkNetworksFit(r, info, bytes.size());
  return info;
}

std::string describe(const MlpShape& shape) {
  std::string s;
  for (int size : shape.layer_sizes) s += (s.empty() ? "" : "-") + std::to_string(size);
  return s + " " + activationName(shape.output_activation);
}

}  // namespace

namespace {

// An actors file holds each member's policy (its averaged actor when it keeps one): what drives.
void putMembers(Writer& w, const Ensemble& ensemble, bool actors_only, bool twins) {
  for (int i = 0; i < ensemble.size(); ++i) {
    const DdpgMember& m = ensemble.member(i);
    if (actors_only) {
      putVector(w, m.policy().params());
      continue;
    }
    putVector(w, m.actor().params());
    putVector(w, m.actorTarget().params());
    putVector(w, m.critic().params());
    putVector(w, m.criticTarget().params());
    putAdam(w, m.actorOptimizer());
    putAdam(w, m.criticOptimizer());
    if (twins) {
      putVector(w, m.twinCritic().params());
      putVector(w, m.twinCriticTarget().params());
      putAdam(w, m.twinCriticOptimizer());
    }
    if (m.hasPolicyAverage()) putVector(w, m.policy().params());
    w.putEngine(m.rng());
  }
}

void putReplay(Writer& w, const CentralReplay& replay, const std::string& path) {
  // Announced transitions are in the subsamples but not in the buffer yet: such a file would
  // not load.
  if (replay.hasAnnouncement()) throw std::logic_error("checkpoint " + path + ": the replay has announced transitions");
  const ReplayBuffer& buffer = replay.buffer();
  const BootstrapSampler& sampler = replay.sampler();
  w.put<int64_t>(buffer.capacity());
  w.put<int64_t>(buffer.size());
  w.put<int64_t>(buffer.nextSlot());
  // Only the slots in use: until the buffer is full they are the first `size` ones (the rest is
  // zero), so an early checkpoint is small. Files that hold every slot load as well.
  const size_t record_size = buffer.records().size() / static_cast<size_t>(buffer.capacity());
  w.putArray(buffer.records().data(), static_cast<size_t>(buffer.size()) * record_size);
  w.put<double>(sampler.ratio());
  for (int i = 0; i < sampler.members(); ++i) {
    w.putArray(sampler.subsample(i).data(), sampler.subsample(i).size());
    w.putArray(sampler.complement(i).data(), sampler.complement(i).size());
  }
  w.putEngine(sampler.generator());
}

// A crash leaves the old file or the new one.
void writeAtomically(const std::string& path, const std::vector<uint8_t>& bytes) {
  try {
    writeFileAtomically(path, bytes.data(), bytes.size());
  } catch (const std::system_error& e) {
    throw CheckpointError("checkpoint " + path + ": write failed: " + e.code().message());
  }
}

void writeCheckpoint(const std::string& path, const Ensemble& ensemble, const CentralReplay* replay, bool actors_only,
                     const std::string* run_state, const SettingsList& policy) {
  const std::string problem = policyProblem(policy);
  if (!problem.empty()) throw CheckpointError("checkpoint " + path + ": " + problem);
  Writer w;
  for (char c : kMagic) w.put<char>(c);
  w.put<uint32_t>(kCheckpointVersion);
  const bool twins = !actors_only && ensemble.config().member.twin_critics;
  const bool average = !actors_only && ensemble.config().member.policy_average_rate > 0.0;
  w.put<uint32_t>((replay != nullptr ? kFlagReplay : 0u) | (actors_only ? kFlagActorsOnly : 0u) |
                  (twins ? kFlagTwinCritics : 0u) | (run_state != nullptr ? kFlagRunState : 0u) |
                  (policy.empty() ? 0u : kFlagPolicy) | (average ? kFlagPolicyAverage : 0u));
  w.put<int32_t>(ensemble.size());
  w.put<int32_t>(ensemble.stateSize());
  w.put<int32_t>(ensemble.actionSize());
  w.putShape(ensemble.config().member.actorShape());
  w.putShape(ensemble.config().member.criticShape());
  if (!policy.empty()) putPolicy(w, policy);
  if (average) w.put<double>(ensemble.config().member.policy_average_rate);
  putMembers(w, ensemble, actors_only, twins);
  if (replay != nullptr) putReplay(w, *replay, path);
  if (run_state != nullptr) {
    if (run_state->size() > kMaxRunStateBytes) throw CheckpointError("checkpoint " + path + ": run state too large");
    w.putString(*run_state);
  }
  const uint32_t crc = crcOf(w.bytes().data(), w.bytes().size());
  w.put<uint32_t>(crc);
  writeAtomically(path, w.bytes());
}

}  // namespace

void saveCheckpoint(const std::string& path, const Ensemble& ensemble, const CentralReplay* replay,
                    const std::string* run_state) {
  writeCheckpoint(path, ensemble, replay, false, run_state, {});
}

void saveActors(const std::string& path, const Ensemble& ensemble, const SettingsList& policy) {
  writeCheckpoint(path, ensemble, nullptr, true, nullptr, policy);
}

namespace {

// "key: value, not other" for the first setting of `a` that `b` lacks or holds otherwise.
std::string firstDifference(const SettingsList& a, const SettingsList& b) {
  const std::vector<SettingChange> changes = settingChanges(a, b);
  if (changes.empty()) return "other settings";
  const SettingChange& first = changes.front();
  return first.key + ": " + first.value + ", not " + first.other.value_or("set");
}

}  // namespace

int mergeActors(const std::vector<std::string>& inputs, const std::string& out, const SettingsList& policy,
                bool replace_stored) {
  if (inputs.empty()) throw CheckpointError("merge: no checkpoints to merge");
  if (replace_stored && policy.empty()) throw CheckpointError("merge: no policy given to replace the stored one");
  std::vector<CheckpointInfo> infos;
  int members = 0;
  // Members that act with other settings (another gearbox, say) would not drive as one: the
  // inputs must agree, and unless it replaces theirs, agree with the policy given.
  SettingsList merged_policy = replace_stored ? SettingsList{} : policy;
  std::string policy_origin = "the policy given";
  for (const std::string& in : inputs) {
    infos.push_back(inspectCheckpoint(in));
    if (infos.back().actor != infos.front().actor) {  // the actor's input size is the state size
      throw CheckpointError("merge: " + in + "'s actors differ in shape from " + inputs.front() + "'s");
    }
    const SettingsList& stored = infos.back().policy;
    if (!stored.empty() && merged_policy.empty()) {
      merged_policy = stored;
      policy_origin = in + "'s";
    } else if (!stored.empty() && stored != merged_policy) {
      throw CheckpointError("merge: " + in + " stores a policy other than " + policy_origin + " (" +
                            firstDifference(stored, merged_policy) + ")");
    }
    members += infos.back().members;
  }
  if (replace_stored) merged_policy = policy;
  EnsembleConfig config = ensembleConfigFor(infos.front());
  config.members = members;
  config.threads = 1;
  Ensemble merged(config);
  int next = 0;
  for (size_t i = 0; i < inputs.size(); ++i) {
    EnsembleConfig source_config = ensembleConfigFor(infos[i]);
    source_config.threads = 1;
    Ensemble source(source_config);
    loadCheckpoint(inputs[i], source);
    // The actors alone: saveActors writes nothing else (a loaded actors file's targets are its actors).
    for (int m = 0; m < source.size(); ++m, ++next) {
      merged.member(next).actor().params() = source.member(m).actor().params();
    }
  }
  saveActors(out, merged, merged_policy);
  return members;
}

double CheckpointInfo::parameters() const {
  return members * (parameterCount(actor) + (twin_critics ? 2.0 : 1.0) * parameterCount(critic));
}

CheckpointInfo inspectCheckpoint(const std::string& path) {
  const std::vector<uint8_t> bytes = readFile(path);
  Reader r(bytes, bytes.size() >= 4 ? bytes.size() - 4 : 0, path);
  return readHeader(r, bytes, path);
}

EnsembleConfig ensembleConfigFor(const CheckpointInfo& info) {
  EnsembleConfig config;
  config.members = info.members;
  config.member.state_size = info.state_size;
  config.member.action_size = info.action_size;
  config.member.actor_hidden.assign(info.actor.layer_sizes.begin() + 1, info.actor.layer_sizes.end() - 1);
  config.member.critic_hidden.assign(info.critic.layer_sizes.begin() + 1, info.critic.layer_sizes.end() - 1);
  config.member.actor_output = info.actor.output_activation;
  config.member.twin_critics = info.twin_critics;
  config.member.policy_average_rate = info.policy_average_rate;
  return config;
}

namespace {

// The file's networks and parts against the caller's ensemble and what it asks to load.
void checkFits(Reader& r, const CheckpointInfo& info, const Ensemble& ensemble, bool wants_replay,
               bool wants_run_state) {
  const DdpgConfig& expected = ensemble.config().member;
  if (info.members != ensemble.size()) {
    r.fail("holds " + std::to_string(info.members) + " members, the ensemble has " + std::to_string(ensemble.size()));
  }
  if (info.state_size != ensemble.stateSize() || info.action_size != ensemble.actionSize()) {
    r.fail("made for state " + std::to_string(info.state_size) + " / action " + std::to_string(info.action_size) +
           ", the ensemble has state " + std::to_string(ensemble.stateSize()) + " / action " +
           std::to_string(ensemble.actionSize()));
  }
  if (info.actor != expected.actorShape()) {
    r.fail("actor is " + describe(info.actor) + ", the ensemble's is " + describe(expected.actorShape()));
  }
  if (info.critic != expected.criticShape()) {
    r.fail("critic is " + describe(info.critic) + ", the ensemble's is " + describe(expected.criticShape()));
  }
  if (!info.actors_only && info.twin_critics != expected.twin_critics) {
    r.fail(info.twin_critics ? "holds twin critics, the ensemble's members have one critic each"
                             : "holds one critic per member, the ensemble's members have twin critics");
  }
  const bool wants_average = expected.policy_average_rate > 0.0;
  if (!info.actors_only && info.policy_average != wants_average) {
    r.fail(info.policy_average ? "holds averaged actors, the ensemble's members keep none (policy_average_rate 0)"
                               : "holds no averaged actors, the ensemble's members keep one (policy_average_rate > 0)");
  }
  if (wants_replay && !info.has_replay) r.fail("holds no replay buffer");
  if (wants_run_state && !info.has_run_state) r.fail("holds no run state (not a training run's checkpoint)");
}

std::vector<StagedMember> readMembers(Reader& r, const CheckpointInfo& info, const Ensemble& ensemble) {
  std::vector<StagedMember> members(static_cast<size_t>(info.members));
  for (int i = 0; i < info.members; ++i) {
    const DdpgMember& m = ensemble.member(i);
    const auto actor_size = static_cast<size_t>(m.actor().numParams());
    const auto critic_size = static_cast<size_t>(m.critic().numParams());
    StagedMember& s = members[static_cast<size_t>(i)];
    s.actor = r.getArray<Scalar>(actor_size);
    if (info.actors_only) continue;
    s.actor_target = r.getArray<Scalar>(actor_size);
    s.critic = r.getArray<Scalar>(critic_size);
    s.critic_target = r.getArray<Scalar>(critic_size);
    s.actor_adam = getAdam(r, actor_size);
    s.critic_adam = getAdam(r, critic_size);
    if (info.twin_critics) {
      s.twin = r.getArray<Scalar>(critic_size);
      s.twin_target = r.getArray<Scalar>(critic_size);
      s.twin_adam = getAdam(r, critic_size);
    }
    if (info.policy_average) s.policy_average = r.getArray<Scalar>(actor_size);
    s.rng = r.getEngine<Rng>();
  }
  return members;
}

// Records of files before version 5 end in 1 (terminal) or 0 (not): one step either way.
void countOneStep(std::vector<Scalar>& records, size_t record_size) {
  for (size_t end = record_size - 1; end < records.size(); end += record_size) {
    records[end] = ReplayBuffer::endOf(1, records[end] != Scalar(0));
  }
}

// A stored record's end is its step count, negated when terminal: never 0.
bool stepCountsValid(const std::vector<Scalar>& records, size_t stored, size_t record_size) {
  for (size_t slot = 0; slot < stored; ++slot) {
    const Scalar steps = ReplayBuffer::endSteps(records[slot * record_size + record_size - 1]);
    if (!(steps >= Scalar(1) && steps <= Scalar(kMaxRecordSteps)) || steps != std::floor(steps)) return false;
  }
  return true;
}

StagedReplay readReplay(Reader& r, const CheckpointInfo& info, const CentralReplay* replay) {
  StagedReplay staged;
  staged.capacity = r.get<int64_t>();
  staged.size = r.get<int64_t>();
  staged.next = r.get<int64_t>();
  const Index record_size = 2 * info.state_size + info.action_size + 2;
  if (staged.capacity < 1 || staged.capacity > (Index(1) << 40) / record_size) r.fail("replay capacity out of range");
  // The caller's buffer fixes the capacity, and only a buffer to load into needs the records
  // laid out at full capacity: a crafted header with a few records stored and a capacity of
  // billions asked for that much memory before (found by fuzz_checkpoint: 40 GB).
  if (replay != nullptr && staged.capacity != replay->buffer().capacity()) {
    r.fail("replay capacity " + std::to_string(staged.capacity) + " differs from the buffer's " +
           std::to_string(replay->buffer().capacity()));
  }
  staged.records = r.getAnyArray<Scalar>(static_cast<size_t>(staged.capacity * record_size));
  const size_t stored = staged.records.size(), every = static_cast<size_t>(staged.capacity * record_size);
  if (staged.size < 0 || staged.size > staged.capacity ||
      (stored != every && stored != static_cast<size_t>(staged.size * record_size))) {
    r.fail("replay records do not match its size");
  }
  if (info.version < 5) {
    countOneStep(staged.records, static_cast<size_t>(record_size));
  } else if (!stepCountsValid(staged.records, static_cast<size_t>(staged.size), static_cast<size_t>(record_size))) {
    r.fail("a replay record's step count is not a whole number from 1 to " + std::to_string(kMaxRecordSteps));
  }
  if (replay != nullptr) staged.records.resize(every, Scalar(0));
  staged.ratio = r.get<double>();
  for (int i = 0; i < info.members; ++i) {
    staged.in.push_back(r.getAnyArray<int32_t>(static_cast<size_t>(staged.capacity)));
    staged.out.push_back(r.getAnyArray<int32_t>(static_cast<size_t>(staged.capacity)));
  }
  staged.rng = r.getEngine<Rng>();
  return staged;
}

// Validates the replay part against the caller's buffer on copies, so a failure changes nothing.
void restoreReplay(Reader& r, StagedReplay& staged, CentralReplay& replay) {
  if (staged.ratio != replay.sampler().ratio()) r.fail("bootstrap ratio differs from the configured one");
  ReplayBuffer buffer = replay.buffer();
  BootstrapSampler sampler = replay.sampler();
  try {
    buffer.restore(std::move(staged.records), staged.size, staged.next);
    sampler.restore(staged.size, staged.in, staged.out);
  } catch (const std::invalid_argument& e) {
    r.fail(e.what());
  }
  sampler.generator() = staged.rng;
  replay.buffer() = std::move(buffer);
  replay.sampler() = std::move(sampler);
}

void assign(Vector& target, const std::vector<Scalar>& values) {
  target = Eigen::Map<const Vector>(values.data(), static_cast<Index>(values.size()));
}

void assign(Adam<Scalar>& optimizer, const StagedAdam& staged) {
  assign(optimizer.firstMoment(), staged.m);
  assign(optimizer.secondMoment(), staged.v);
  optimizer.setSteps(staged.steps);
}

// The last step of a load, once everything has been read and checked: it cannot fail.
void installMembers(Ensemble& ensemble, const std::vector<StagedMember>& members, const CheckpointInfo& info) {
  for (int i = 0; i < info.members; ++i) {
    DdpgMember& m = ensemble.member(i);
    const StagedMember& s = members[static_cast<size_t>(i)];
    assign(m.actor().params(), s.actor);
    if (info.actors_only) {
      assign(m.actorTarget().params(), s.actor);
      if (m.hasPolicyAverage()) assign(m.policy().params(), s.actor);
      continue;
    }
    assign(m.actorTarget().params(), s.actor_target);
    assign(m.critic().params(), s.critic);
    assign(m.criticTarget().params(), s.critic_target);
    assign(m.actorOptimizer(), s.actor_adam);
    assign(m.criticOptimizer(), s.critic_adam);
    if (info.twin_critics) {
      assign(m.twinCritic().params(), s.twin);
      assign(m.twinCriticTarget().params(), s.twin_target);
      assign(m.twinCriticOptimizer(), s.twin_adam);
    }
    if (info.policy_average) assign(m.policy().params(), s.policy_average);
    m.rng() = s.rng;
  }
}

}  // namespace

void loadCheckpoint(const std::string& path, Ensemble& ensemble, CentralReplay* replay, std::string* run_state) {
  const std::vector<uint8_t> bytes = readFile(path);
  Reader r(bytes, bytes.size() >= 4 ? bytes.size() - 4 : 0, path);
  const CheckpointInfo info = readHeader(r, bytes, path);
  checkFits(r, info, ensemble, replay != nullptr, run_state != nullptr);
  const std::vector<StagedMember> members = readMembers(r, info, ensemble);
  StagedReplay staged_replay;
  if (info.has_replay) staged_replay = readReplay(r, info, replay);
  std::string staged_run_state;
  if (info.has_run_state) {
    const std::vector<char> chars = r.getAnyArray<char>(kMaxRunStateBytes);
    staged_run_state.assign(chars.begin(), chars.end());
  }
  if (replay != nullptr) restoreReplay(r, staged_replay, *replay);
  if (run_state != nullptr) *run_state = std::move(staged_run_state);
  installMembers(ensemble, members, info);
}

}  // namespace bamddpg

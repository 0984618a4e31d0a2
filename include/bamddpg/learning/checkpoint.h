// Versioned binary checkpoints of a whole ensemble, optionally with its replay buffer, or of its
// actors alone (what driving needs: a small file to ship with a trained policy).
//
// File layout (little-endian): magic "BAMDDPG\n", u32 format version, u32 flags, the network
// shapes, with the policy flag the settings the actors act with (a count, then key and value
// strings), then per member the actor, critic, both targets, both Adam states, with the twin flag
// the second critic, its target and Adam state, and the minibatch generator (actors-only flag:
// the actor alone); with the replay flag the buffer's records in use (version 3: until the buffer
// is full only its first `size` slots; before, every slot), ring position, bootstrap subsamples
// and their generator; with the run-state flag a length-prefixed text; last the zlib crc32 of everything before it.
// Written to a temporary file that is renamed over the target (and the directory synced), so a crash mid-write never
// leaves a half-written checkpoint.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "bamddpg/learning/central_replay.h"
#include "bamddpg/learning/ensemble.h"
#include "bamddpg/util/settings.h"

namespace bamddpg {

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Version 2 added the twin critics, version 3 stores only the replay slots in use, version 4 the
// policy's settings, version 5 a replay record's step count (n_step; before, the end was 1 for
// terminal and 0 for not); files of versions 1 (never twins) to 4 still load.
constexpr uint32_t kCheckpointVersion = 5;

struct CheckpointInfo {
  uint32_t version = 0;
  int members = 0;
  int state_size = 0;
  int action_size = 0;
  MlpShape actor;
  MlpShape critic;
  bool has_replay = false;
  bool actors_only = false;
  bool twin_critics = false;
  bool has_run_state = false;
  bool policy_average = false;       // a full checkpoint's members keep averaged actors ...
  double policy_average_rate = 0.0;  // ... at this rate (so ensembleConfigFor builds members that do)
  // How the actors act, as settings (a TORCS policy's action repeat, pedals, gearbox and
  // observation: what the networks alone do not say); empty when the file does not say.
  SettingsList policy;

  // Weights and biases of all its members' networks (actors, and critics whether stored or not).
  double parameters() const;
};

// Writes `ensemble` (and `replay` when not null) to `path`. Throws CheckpointError on I/O failure.
// `run_state` (when not null) is stored alongside: what a training run needs besides networks and
// replay to go on (its episode, its best so far), in the same atomic write, so the two always agree.
void saveCheckpoint(const std::string& path, const Ensemble& ensemble, const CentralReplay* replay = nullptr,
                    const std::string* run_state = nullptr);

// Writes only the members' policies (their averaged actors where they keep them, else their
// actors): enough to act and aggregate, not to go on training; with the
// `policy` they act with, so that a driver needs nothing but the file.
void saveActors(const std::string& path, const Ensemble& ensemble, const SettingsList& policy = {});

// Writes into `out` (actors only) every member of the checkpoints `inputs`, in their order: one
// ensemble whose aggregate is the mean of all their members' actions (a run's last lap checks
// driven as one, say), stored with the policy of the inputs that store one, else `policy`.
// Returns its members. Throws CheckpointError when an input cannot be read, its actors' shape
// differs from the first's, or it stores a policy other than another input's or than `policy`.
// `replace_stored`: `out` stores `policy` whatever the inputs store (they must still agree with
// each other): the same networks driven another way, another gearbox say.
int mergeActors(const std::vector<std::string>& inputs, const std::string& out, const SettingsList& policy = {},
                bool replace_stored = false);

// Reads only the header (after checking the whole file's checksum). Throws CheckpointError.
CheckpointInfo inspectCheckpoint(const std::string& path);

// An ensemble configuration whose members have the checkpoint's shapes (training settings default).
EnsembleConfig ensembleConfigFor(const CheckpointInfo& info);

// Loads into `ensemble` and, when `replay` is not null, into `replay` (the file must then hold one).
// Throws CheckpointError naming the problem (missing, truncated, corrupted, other version, shapes
// that differ from `ensemble`) and then leaves `ensemble` and `replay` exactly as they were.
// An actors-only file sets each member's actor and actor target and leaves the rest as it was.
// `run_state`, when not null, receives the stored run state (the file must then hold one).
void loadCheckpoint(const std::string& path, Ensemble& ensemble, CentralReplay* replay = nullptr,
                    std::string* run_state = nullptr);

}  // namespace bamddpg

// The races of one car: the race being driven and, with a spare port, the next one, which starts
// and loads in the background while this one is driven (starting TORCS costs more than most
// training episodes). Each race has its own SCR client, on its own port. ROS-free, so the
// in-process environment and the bridge node rotate races the same way.
#pragma once

#include <memory>
#include <string>

#include "bamddpg/envs/torcs/scr_client.h"
#include "bamddpg/envs/torcs/torcs_race.h"

namespace bamddpg {

// An SCR id no other process can foresee ("bamddpg-" and 16 hexadecimal digits of the kernel's
// randomness).
std::string randomScrId();

class TorcsRaceRotation {
 public:
  // `race.port` is the first slot's port; `spare_port` the second's (0: one slot, every race
  // starts when it is needed). `client` is used for both, with the slot's port; the races and
  // their clients share a random SCR id (randomScrId), whatever `client.id` says.
  // Throws std::invalid_argument for a bad race configuration or a spare port equal to the race's.
  TorcsRaceRotation(const TorcsRaceConfig& race, int spare_port, const ScrClientConfig& client);

  // Makes the next race the active one: the spare, when one has been loading, or else a race
  // started now on the active slot (ending any race under way there). Identify with client().
  void next();
  // Once the active race has identified: the spare slot starts the race after it.
  void startSpare();
  // Starts the active slot's race again (it died, or did not identify).
  void restartActive();
  // The next race is on this track, and so is the spare after it unless setSpareTrack says
  // another. A spare already loading for this track is kept; one for another track is dropped.
  void setTrack(const std::string& track);
  // The spare started next (startSpare) loads this track (training on several tracks: the next
  // episode's); empty: the track of the race being driven.
  void setSpareTrack(const std::string& track) { spare_track_ = track; }
  // Ends both races.
  void stopAll();

  TorcsRace& race() { return *races_[active_]; }
  ScrClient& client() { return *clients_[active_]; }
  const TorcsRaceConfig& config() const { return races_[active_]->config(); }
  bool hasSpare() const { return races_[1] != nullptr; }
  // Both clients' counters, added up.
  ScrClientCounters counters() const;

 private:
  // `slot`'s next race is on `track` (the race it holds ends when the track is another).
  void putOnTrack(int slot, const std::string& track);

  std::unique_ptr<TorcsRace> races_[2];
  std::unique_ptr<ScrClient> clients_[2];
  int active_ = 0;
  bool spare_started_ = false;
  std::string spare_track_;
};

}  // namespace bamddpg

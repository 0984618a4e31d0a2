#include "bamddpg/envs/torcs/torcs_race_rotation.h"

#include <cstdio>
#include <random>
#include <stdexcept>

namespace bamddpg {

std::string randomScrId() {
  std::random_device entropy;  // the kernel's random source: no other process can guess it
  char id[32];
  std::snprintf(id, sizeof(id), "bamddpg-%08x%08x", entropy(), entropy());
  return id;
}

TorcsRaceRotation::TorcsRaceRotation(const TorcsRaceConfig& race, int spare_port, const ScrClientConfig& client) {
  if (spare_port != 0 && (spare_port < 1 || spare_port > 65535 || spare_port == race.port)) {
    throw std::invalid_argument("torcs races: the spare port must be 0 or a UDP port other than the race's");
  }
  const int slots = spare_port != 0 ? 2 : 1;
  // These races answer only our clients: the SCR default id would let any local process that
  // sends SCR(init) take the car.
  const std::string id = randomScrId();
  for (int k = 0; k < slots; ++k) {
    TorcsRaceConfig slot_race = race;
    if (k == 1) slot_race.port = spare_port;
    slot_race.client_id = id;
    races_[k] = std::make_unique<TorcsRace>(slot_race);
    ScrClientConfig slot_client = client;
    slot_client.server_port = slot_race.port;
    slot_client.id = id;
    clients_[k] = std::make_unique<ScrClient>(slot_client);
  }
}

void TorcsRaceRotation::next() {
  if (spare_started_) {
    active_ = 1 - active_;
    spare_started_ = false;
    // A spare that ended while it waited (no client within its wait, a taken port) starts again.
    if (!races_[active_]->running()) races_[active_]->start();
  } else {
    races_[active_]->start();
  }
}

void TorcsRaceRotation::startSpare() {
  if (!hasSpare()) return;
  // The race just left ends here; the next one loads on its port meanwhile.
  putOnTrack(1 - active_, spare_track_.empty() ? races_[active_]->config().track : spare_track_);
  races_[1 - active_]->start();
  spare_started_ = true;
}

void TorcsRaceRotation::restartActive() { races_[active_]->start(); }

void TorcsRaceRotation::setTrack(const std::string& track) {
  const int spare = 1 - active_;
  if (spare_started_ && races_[spare]->config().track != track) {
    races_[spare]->stop();  // loaded for another track
    spare_started_ = false;
  }
  // The race left behind is done with (next() starts this slot or leaves it for the spare).
  putOnTrack(active_, track);
}

void TorcsRaceRotation::putOnTrack(int slot, const std::string& track) {
  std::unique_ptr<TorcsRace>& race = races_[slot];
  if (race->config().track == track) return;
  TorcsRaceConfig changed = race->config();
  changed.track = track;
  race = std::make_unique<TorcsRace>(changed);  // the old one ends its race on the way out
}

void TorcsRaceRotation::stopAll() {
  for (auto& race : races_) {
    if (race != nullptr) race->stop();
  }
  spare_started_ = false;
}

ScrClientCounters TorcsRaceRotation::counters() const {
  ScrClientCounters sum;
  for (const auto& client : clients_) {
    if (client == nullptr) continue;
    const ScrClientCounters& c = client->counters();
    sum.sensor_packets += c.sensor_packets;
    sum.bad_packets += c.bad_packets;
    sum.foreign_packets += c.foreign_packets;
    sum.timeouts += c.timeouts;
    sum.identifications += c.identifications;
    sum.restarts += c.restarts;
    sum.shutdowns += c.shutdowns;
  }
  return sum;
}

}  // namespace bamddpg

// bamddpg_scr: a TORCS robot module that lets an SCR-protocol client drive the car over UDP.
//
// Up to 10 cars, car k on port BAMDDPG_SCR_PORT + k (see scr_server.h for the settings). Each
// simulation step (0.02 s) sends every sensor and applies the client's answer. A client's meta=1
// asks for a restart: the module answers ***restart*** and ends the TORCS process: the next episode
// is another race (a race restart inside TORCS is not offered to robots), which a race zygote forks
// (race_zygote.h) or the race launcher starts. At the end of the race the client gets ***shutdown***.
#include <robot.h>
#include <tgf.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "race_zygote.h"
#include "scr_sensors.h"
#include "scr_server.h"
#include "track_sampling.h"

namespace {

using bamddpg::ScrCommand;
using bamddpg::ScrSensors;
using bamddpg::torcs_robot::ScrServer;
using bamddpg::torcs_robot::ScrServerConfig;

constexpr int kCars = 10;

struct Car {
  std::unique_ptr<ScrServer> server;
  ScrCommand command;
  ScrSensors sensors;
  int held = 0;  // ticks the command still holds for (ScrCommand::hold)
};

// A race nobody can drive ends at once instead of parking its car until the launcher's time limit:
// the port was taken (another race, another program), or no client came (a spare race whose
// episode before it outlasted the wait). The environment or bridge that started it sees it end and
// starts another, or reports the failure.
[[noreturn]] void endUndrivableRace(int index, const char* why) {
  std::fprintf(stderr, "bamddpg_scr: car %d: %s; ending the race\n", index, why);
  std::fflush(nullptr);
  std::_Exit(3);
}
Car cars[kCars];

// With BAMDDPG_SCR_TRACK_BORDERS set (torcs_race.sh --borders FILE), the track's borders go to
// that file for the bridge's rviz markers. Losing them costs a picture, not the race.
void writeBordersOnce(const tTrack* track) {
  static bool written = false;
  const char* path = std::getenv("BAMDDPG_SCR_TRACK_BORDERS");
  if (written || path == nullptr || *path == '\0') return;
  written = true;
  try {
    bamddpg::writeTrackBorders(path, bamddpg::torcs_robot::sampleTrackBorders(track, 5.0));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bamddpg_scr: the track borders are not written: %s\n", e.what());
  }
}

void newTrack(int, tTrack* track, void*, void** car_settings, tSituation*) {
  *car_settings = nullptr;
  writeBordersOnce(track);
}

void newRace(int index, tCarElt*, tSituation*) {
  // The first car's newRace is the last moment shared by every race of this torcs-bin: a zygote
  // forks each race from here.
  static bool forked = false;
  if (!forked) {
    forked = true;
    const int zygote = bamddpg::torcs_robot::zygoteSocketFromEnvironment();
    if (zygote >= 0) bamddpg::torcs_robot::forkRacesOnRequest(zygote);
  }
  Car& c = cars[index];
  c.command = ScrCommand{};
  c.command.gear = 0;  // neutral until the client answers
  c.held = 0;
  try {
    c.server = std::make_unique<ScrServer>(ScrServerConfig::fromEnvironment(index));
  } catch (const std::exception& e) {
    endUndrivableRace(index, e.what());
  }
}

// What the client's link was like, in torcs.log when the race ends (by the race or by meta 1).
void reportLink(int index) {
  const ScrServer& server = *cars[index].server;
  std::fprintf(stderr, "bamddpg_scr: car %d: %lu answers missed the window, %lu bad packets, %lu foreign inits\n",
               index, static_cast<unsigned long>(server.timeouts()), static_cast<unsigned long>(server.badPackets()),
               static_cast<unsigned long>(server.foreignInits()));
}

void drive(int index, tCarElt* car, tSituation* s) {
  Car& c = cars[index];
  if (!c.server->identified() && !c.server->waitForClient()) endUndrivableRace(index, "no client identified");
  bamddpg::torcs_robot::computeSensors(car, s, c.server->trackAngles(), c.command.focus, c.sensors);
  if (c.held > 0) {
    // The client's last command holds for this tick: its packet goes out unanswered, and the
    // gear is the one the client would have sent for it, from the packet's speed as the client
    // reads it (km/h on the wire), so that holding changes nothing but the waiting.
    --c.held;
    const std::string packet = c.server->send(c.sensors);
    ScrSensors seen;
    try {
      bamddpg::parseScrServerMessage(packet.data(), packet.size(), seen);
    } catch (const bamddpg::ScrParseError&) {
      seen.speed_x = c.sensors.speed_x;  // a packet the client refuses too: the car's own speed
      seen.gear = c.sensors.gear;
    }
    c.command.gear = c.command.gearbox.gear(seen.speed_x, seen.gear);
  } else if (c.server->exchange(c.sensors, c.command)) {
    c.held = c.command.hold;
  }
  if (c.command.meta) {
    c.server->sendRestart();
    reportLink(index);
    std::fflush(nullptr);
    std::_Exit(0);
  }
  car->_steerCmd = static_cast<tdble>(c.command.steer);
  car->_accelCmd = static_cast<tdble>(c.command.accel);
  car->_brakeCmd = static_cast<tdble>(c.command.brake);
  car->_clutchCmd = static_cast<tdble>(c.command.clutch);
  car->_gearCmd = c.command.gear;
}

void shutdown(int index) {
  Car& c = cars[index];
  if (c.server) {
    c.server->sendShutdown();
    reportLink(index);
  }
  c.server.reset();
}

int initInterface(int index, void* pointer) {
  auto* itf = static_cast<tRobotItf*>(pointer);
  itf->rbNewTrack = newTrack;
  itf->rbNewRace = newRace;
  itf->rbDrive = drive;
  itf->rbPitCmd = nullptr;
  itf->rbEndRace = nullptr;
  itf->rbShutdown = shutdown;
  itf->index = index;
  return 0;
}

}  // namespace

// The module's entry point; TORCS looks it up by the library's base name.
extern "C" int bamddpg_scr(tModInfo* info) {
  std::memset(info, 0, kCars * sizeof(tModInfo));
  for (int i = 0; i < kCars; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "bamddpg_scr %d", i);
    info[i].name = strdup(name);  // TORCS frees both strings when it unloads the module
    info[i].desc = strdup("SCR-protocol UDP driver of the bamddpg package");
    info[i].fctInit = initInterface;
    info[i].gfId = ROB_IDENT;
    info[i].index = i;
  }
  return 0;
}

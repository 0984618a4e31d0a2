// A torcs-bin that has loaded TORCS, the track, the car and this module once, then forks every
// race from that state on request: a race start costs a fork instead of a process start and the
// loading (about 40 ms of CPU each, a third of the simulator's CPU in training). A fork repeats
// the loaded state exactly, so each race is the race a fresh torcs-bin would drive.
//
// The requests come over a SOCK_SEQPACKET socket that TorcsRace hands over as file descriptor
// BAMDDPG_SCR_ZYGOTE_FD: 's' starts a race (answered "s PID"), 'k' kills the race under way
// (answered "e PID STATUS"); a race that ends by itself is answered "e PID STATUS" too. The
// end of the socket (its owner gone) kills the race and ends the zygote. Each race dies with the
// zygote (PR_SET_PDEATHSIG), so none outlives it however it ends.
#pragma once

namespace bamddpg::torcs_robot {

// The zygote's socket, or -1 when this torcs-bin drives one race itself (BAMDDPG_SCR_ZYGOTE_FD
// unset). Exits the process with a message when the variable is set but is not an open socket.
int zygoteSocketFromEnvironment();

// Serves requests on `socket` until a race is to start: returns in the race's process only. The
// zygote itself never returns (it exits at the end of the socket).
void forkRacesOnRequest(int socket);

}  // namespace bamddpg::torcs_robot

#include "race_zygote.h"

#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace bamddpg::torcs_robot {

namespace {

[[noreturn]] void fail(const char* why) {
  std::fprintf(stderr, "bamddpg_scr: race zygote: %s: %s\n", why, std::strerror(errno));
  std::fflush(nullptr);
  std::_Exit(4);
}

void answer(int socket, const std::string& message) {
  // The owner gone makes this fail; the next read then sees the end of the socket.
  (void)::send(socket, message.data(), message.size(), MSG_NOSIGNAL);
}

struct Race {
  pid_t pid = -1;
  int alive = -1;  // read end of a pipe the race holds the write end of: its end is the race's
};

void reap(int socket, Race& race) {
  int status = 0;
  while (::waitpid(race.pid, &status, 0) < 0 && errno == EINTR) {
  }
  ::close(race.alive);
  answer(socket, "e " + std::to_string(race.pid) + " " + std::to_string(status));
  race = Race{};
}

void killRace(int socket, Race& race) {
  if (race.pid <= 0) return;
  ::kill(race.pid, SIGKILL);
  reap(socket, race);
}

}  // namespace

int zygoteSocketFromEnvironment() {
  const char* text = std::getenv("BAMDDPG_SCR_ZYGOTE_FD");
  if (text == nullptr || *text == '\0') return -1;
  char* end = nullptr;
  const long fd = std::strtol(text, &end, 10);
  int type = 0;
  socklen_t size = sizeof(type);
  if (*end != '\0' || fd < 0 || fd > 1024 ||
      ::getsockopt(static_cast<int>(fd), SOL_SOCKET, SO_TYPE, &type, &size) != 0 || type != SOCK_SEQPACKET) {
    std::fprintf(stderr, "bamddpg_scr: BAMDDPG_SCR_ZYGOTE_FD '%s' is not a packet socket\n", text);
    std::fflush(nullptr);
    std::_Exit(4);
  }
  return static_cast<int>(fd);
}

void forkRacesOnRequest(int socket) {
  const pid_t zygote = ::getpid();
  Race race;
  while (true) {
    pollfd events[2] = {{socket, POLLIN, 0}, {race.alive, POLLIN, 0}};
    if (::poll(events, race.pid > 0 ? 2 : 1, -1) < 0) {
      if (errno == EINTR) continue;
      fail("poll");
    }
    if (race.pid > 0 && (events[1].revents & (POLLIN | POLLHUP)) != 0) reap(socket, race);  // it ended by itself
    if ((events[0].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
    char request = 0;
    const ssize_t n = ::recv(socket, &request, 1, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {  // the owner is gone
      killRace(socket, race);
      std::_Exit(0);
    }
    if (request == 'k') {
      killRace(socket, race);
    } else if (request == 's') {
      killRace(socket, race);
      int alive[2];
      if (::pipe(alive) != 0) fail("pipe");
      std::fflush(nullptr);  // or each race would write the zygote's buffered output again
      const pid_t pid = ::fork();
      if (pid < 0) fail("fork");
      if (pid == 0) {
        ::close(alive[0]);
        ::close(socket);
        ::prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (::getppid() != zygote) std::_Exit(5);  // the zygote died before prctl
        return;                                    // the race: TORCS goes on from its newRace()
      }
      ::close(alive[1]);
      race.pid = pid;
      race.alive = alive[0];
      answer(socket, "s " + std::to_string(pid));
    }
  }
}

}  // namespace bamddpg::torcs_robot

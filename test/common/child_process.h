// Runs a program as a child process, for tests that start nodes, recorders or the simulator.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace bamddpg_test {

struct Child {
  pid_t pid = -1;
  std::string log_path;

  // Waits up to `timeout_s`; returns the exit code, or -1 after killing a child that did not end.
  int wait(double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    int status = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      if (::waitpid(pid, &status, WNOHANG) == pid)
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    return -1;
  }
  void interrupt() { ::kill(pid, SIGINT); }
  void terminate() { ::kill(pid, SIGTERM); }
  std::string output() const {
    std::ifstream in(log_path);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
};

// Starts `argv` with stdout and stderr going to a log file.
inline Child spawn(const std::vector<std::string>& argv, const std::string& log_path) {
  Child child;
  child.log_path = log_path;
  child.pid = ::fork();
  if (child.pid == 0) {
    const int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  return child;
}

}  // namespace bamddpg_test

#include "solver_process.hpp"
#include "console.hpp"
#include "hf/errors.hpp"
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <iostream>
#include <sched.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace hf::orch {
namespace {

// Copies lines from `fd` to `out`, each prefixed with "[role] ", until the pipe closes.
void forward(int fd, std::string prefix, std::ostream& out) {
  std::string line;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    for (ssize_t i = 0; i < n; ++i) {
      line += buf[i];
      if (buf[i] == '\n') {
        print_lines(out, prefix + line);
        line.clear();
      }
    }
  }
  if (!line.empty()) print_lines(out, prefix + line);
  ::close(fd);
}

} // namespace

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exited with code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status))
    return "killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
           strsignal(WTERMSIG(status)) + ")";
  return "ended with status " + std::to_string(status);
}

SolverProcess::SolverProcess(std::string role, const std::vector<std::string>& command,
                             const std::vector<std::string>& env, const std::vector<int>& cpus)
    : role_(std::move(role)) {
  if (command.empty()) throw UsageError("no command given for the " + role_ + " solver");
  int out[2] = {-1, -1}, err[2] = {-1, -1}, exec_fail[2] = {-1, -1};
  auto close_pipes = [&] {
    for (int* p : {out, err, exec_fail})
      for (int i = 0; i < 2; ++i)
        if (p[i] >= 0) ::close(p[i]);
  };
  if (::pipe(out) || ::pipe(err) || ::pipe2(exec_fail, O_CLOEXEC)) {
    close_pipes();
    throw RunError("cannot create pipes for the " + role_ + " solver");
  }
  const pid_t parent = ::getpid();
  // Everything the child needs is built before fork: between fork and exec only async-signal-safe
  // calls are allowed (the orchestrator has threads).
  std::vector<char*> argv;
  for (const auto& a : command) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<char*> envp;
  for (char** e = environ; *e; ++e) envp.push_back(*e);
  for (const std::string& e : env) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  cpu_set_t cores;
  CPU_ZERO(&cores);
  for (const int c : cpus) CPU_SET(c, &cores);
  pid_ = ::fork();
  if (pid_ < 0) {
    close_pipes();
    throw RunError("cannot fork the " + role_ + " solver");
  }
  if (pid_ == 0) {
    // The orchestrator handles Ctrl-C and tells its solvers to finish: keep the terminal's SIGINT
    // away from them, and end them if the orchestrator dies.
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);
    ::dup2(out[1], STDOUT_FILENO);
    ::dup2(err[1], STDERR_FILENO);
    ::close(out[0]), ::close(out[1]), ::close(err[0]), ::close(err[1]), ::close(exec_fail[0]);
    // What failed and why, for the parent: 0 the binding to `cpus` (a plain system call), 1 exec.
    int failure[2] = {0, 0};
    if (cpus.empty() || ::sched_setaffinity(0, sizeof cores, &cores) == 0) {
      ::execvpe(argv[0], argv.data(), envp.data());
      failure[0] = 1;
    }
    failure[1] = errno;
    (void)!::write(exec_fail[1], failure, sizeof failure);
    ::_exit(127);
  }
  ::close(out[1]), ::close(err[1]), ::close(exec_fail[1]);
  int failure[2] = {0, 0};
  if (::read(exec_fail[0], failure, sizeof failure) == sizeof failure) {
    ::close(exec_fail[0]), ::close(out[0]), ::close(err[0]);
    ::waitpid(pid_, &status_, 0);
    ended_ = true;
    if (failure[0] == 0)
      throw RunError("cannot bind the " + role_ +
                     " solver to its cores: " + std::strerror(failure[1]) +
                     "; [coupling] pin = false leaves the processes to the system");
    throw UsageError("cannot start the " + role_ + " solver '" + command[0] +
                     "': " + std::strerror(failure[1]));
  }
  ::close(exec_fail[0]);
  forwarders_.emplace_back(forward, out[0], "[" + role_ + "] ", std::ref(std::cout));
  forwarders_.emplace_back(forward, err[0], "[" + role_ + "] ", std::ref(std::cerr));
}

SolverProcess::~SolverProcess() {
  if (!ended_) wait_or_kill(2.0);
  for (auto& t : forwarders_)
    if (t.joinable()) t.join();
}

void SolverProcess::check_alive() {
  if (ended_)
    throw RunError("solver '" + role_ + "' (pid " + std::to_string(pid_) + ") " +
                   describe_status(status_));
  if (::waitpid(pid_, &status_, WNOHANG) == pid_) {
    ended_ = true;
    throw RunError("solver '" + role_ + "' (pid " + std::to_string(pid_) + ") " +
                   describe_status(status_));
  }
}

bool SolverProcess::exited_cleanly() const {
  return ended_ && WIFEXITED(status_) && WEXITSTATUS(status_) == 0;
}

std::string SolverProcess::wait_or_kill(double seconds) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  while (!ended_) {
    if (::waitpid(pid_, &status_, WNOHANG) == pid_) {
      ended_ = true;
      break;
    }
    if (Clock::now() > deadline) {
      // The whole process group: a solver started through a shell or launcher dies with it.
      ::kill(-pid_, SIGKILL);
      ::waitpid(pid_, &status_, 0);
      ended_ = true;
      return "killed after not ending within " + std::to_string(int(seconds)) + " s";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return describe_status(status_);
}

} // namespace hf::orch

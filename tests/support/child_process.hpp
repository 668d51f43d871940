#pragma once
// A child process with its stdout on a pipe, read line by line with poll() timeouts (the
// station tests run the stations as processes), and the steady-clock helper they share.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <string>
#include <vector>

extern char** environ;

namespace skinaid::testing {

using Steady = std::chrono::steady_clock;

inline double since(Steady::time_point t0) {
  return std::chrono::duration<double>(Steady::now() - t0).count();
}

// A child process with its stdout on a pipe, read line by line with poll() timeouts.
class Child {
 public:
  Child(const std::vector<std::string>& args, const std::string& stderr_path) {
    int fds[2];
    if (pipe(fds) != 0) throw std::runtime_error("pipe");
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&fa, fds[0]);
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, stderr_path.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int rc = posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    close(fds[1]);
    fd_ = fds[0];
    if (rc != 0) throw std::runtime_error("posix_spawn " + args[0] + " failed");
  }
  ~Child() {
    if (pid_ > 0) {
      kill(pid_, SIGCONT);
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (fd_ >= 0) close(fd_);
  }
  pid_t pid() const { return pid_; }
  void signal(int sig) { kill(pid_, sig); }
  // Wait for the exit (bounded); returns the exit status or -1 on timeout.
  int wait_exit(double timeout) {
    const auto t0 = Steady::now();
    while (since(t0) < timeout) {
      drain(0.05);
      int st = 0;
      const pid_t r = waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        pid_ = -1;
        drain(0.0);
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
    }
    return -1;
  }
  // Next line containing `needle` after the lines already consumed by earlier calls, within
  // timeout [s]; "" when it did not come.
  // The pipe is always read at least once (a zero timeout polls what has arrived).
  std::string wait_for(const std::string& needle, double timeout) {
    const auto t0 = Steady::now();
    for (bool last = false;;) {
      for (; next_ < lines_.size(); ++next_)
        if (lines_[next_].find(needle) != std::string::npos) return lines_[next_++];
      if (last) return "";
      const double left = timeout - since(t0);
      last = left <= 0;
      drain(std::max(0.0, left));
    }
  }
  // Is there a line with `needle` among all lines read so far (after reading for `timeout`)?
  bool saw(const std::string& needle, double timeout = 0.0) {
    const auto t0 = Steady::now();
    do {
      drain(std::max(0.0, timeout - since(t0)));
      for (const auto& l : lines_)
        if (l.find(needle) != std::string::npos) return true;
    } while (since(t0) < timeout);
    return false;
  }
  // Lines with `needle` read after line index `from`.
  int count_after(std::size_t from, const std::string& needle) const {
    int n = 0;
    for (std::size_t i = from; i < lines_.size(); ++i)
      if (lines_[i].find(needle) != std::string::npos) ++n;
    return n;
  }
  std::size_t lines_read() const { return lines_.size(); }
  std::string all() const {
    std::string s;
    for (const auto& l : lines_) s += l + "\n";
    return s;
  }

 private:
  // Read what is available, waiting at most `timeout` [s] for the first bytes.
  void drain(double timeout) {
    if (fd_ < 0) return;
    pollfd p{fd_, POLLIN, 0};
    int ms = static_cast<int>(timeout * 1000.0);
    while (poll(&p, 1, ms) > 0) {
      char buf[4096];
      const ssize_t n = read(fd_, buf, sizeof buf);
      if (n <= 0) {
        close(fd_);
        fd_ = -1;
        return;
      }
      partial_.append(buf, static_cast<std::size_t>(n));
      std::size_t pos;
      while ((pos = partial_.find('\n')) != std::string::npos) {
        lines_.push_back(partial_.substr(0, pos));
        partial_.erase(0, pos + 1);
      }
      ms = 0;
    }
  }
  pid_t pid_ = -1;
  int fd_ = -1;
  std::string partial_;
  std::vector<std::string> lines_;
  std::size_t next_ = 0;
};

}  // namespace skinaid::testing

// Child processes for the Slurm tools and the parsing of squeue (slurm_commands.hpp).
#include "lfdem/server/slurm_commands.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <sstream>

namespace lfdem::server {

std::string ProcessResult::one_line() const {
  if (not_found) return "command not found";
  if (timed_out) return "timed out";
  std::string text = err.empty() ? out : err;
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  for (char& c : text)
    if (c == '\n') c = ' ';
  if (text.empty()) text = "exit status " + std::to_string(exit_code);
  return text;
}

ProcessResult run_process(const std::vector<std::string>& argv, double timeout_s) {
  ProcessResult r;
  int out_pipe[2], err_pipe[2], exec_pipe[2];
  if (pipe2(out_pipe, O_CLOEXEC) != 0) return r;
  if (pipe2(err_pipe, O_CLOEXEC) != 0) return r;
  if (pipe2(exec_pipe, O_CLOEXEC) != 0) return r;
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return r;
  if (pid == 0) {
    const int devnull = open("/dev/null", O_RDONLY);
    dup2(devnull, 0);
    dup2(out_pipe[1], 1);
    dup2(err_pipe[1], 2);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);  // lfdemd blocks SIGTERM; the child must not
    execvp(args[0], args.data());
    const int e = errno;
    (void)!write(exec_pipe[1], &e, sizeof e);
    _exit(127);
  }
  close(out_pipe[1]);
  close(err_pipe[1]);
  close(exec_pipe[1]);
  int child_errno = 0;
  if (read(exec_pipe[0], &child_errno, sizeof child_errno) == sizeof child_errno)
    r.not_found = child_errno == ENOENT;
  close(exec_pipe[0]);

  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  int open_fds = 2;
  char buf[4096];
  while (open_fds > 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      r.timed_out = true;
      kill(pid, SIGKILL);
      break;
    }
    const int n = poll(fds, 2, static_cast<int>(left));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t got = read(fds[i].fd, buf, sizeof buf);
      if (got > 0) {
        (i == 0 ? r.out : r.err).append(buf, static_cast<std::size_t>(got));
      } else {
        close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  for (auto& f : fds)
    if (f.fd >= 0) close(f.fd);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!r.timed_out && WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  return r;
}

std::vector<std::string> squeue_argv() {
  return {"squeue", "--noheader", "--states=all", "--format=%i|%j|%T|%r"};
}

std::vector<SlurmJobEntry> parse_squeue(const std::string& out) {
  std::vector<SlurmJobEntry> jobs;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::size_t start = 0;
    for (;;) {
      const std::size_t bar = line.find('|', start);
      f.push_back(line.substr(start, bar == std::string::npos ? std::string::npos : bar - start));
      if (bar == std::string::npos) break;
      start = bar + 1;
    }
    if (f.size() != 4 || f[0].empty()) continue;
    jobs.push_back({f[0], f[1], f[2], f[3]});
  }
  return jobs;
}

std::string parse_sbatch_id(const std::string& out) {
  return out.substr(0, out.find_first_of(";\n"));
}

bool slurm_state_alive(const std::string& state) {
  static const char* const kFinished[] = {"COMPLETED", "CANCELLED",     "FAILED",   "TIMEOUT",
                                          "NODE_FAIL", "BOOT_FAIL",     "DEADLINE", "OUT_OF_MEMORY",
                                          "PREEMPTED", "SPECIAL_EXIT",  "REVOKED"};
  for (const char* s : kFinished)
    if (state == s) return false;
  return !state.empty();
}

std::string slurm_job_name(const std::string& job_id, int attempt) {
  return "lfdem-" + job_id + "-" + std::to_string(attempt);
}

std::optional<std::pair<std::string, int>> parse_slurm_job_name(const std::string& name) {
  if (name.rfind("lfdem-", 0) != 0) return std::nullopt;
  const std::size_t dash = name.rfind('-');
  if (dash <= 6 || dash + 1 >= name.size()) return std::nullopt;
  const std::string id = name.substr(6, dash - 6);
  const std::string n = name.substr(dash + 1);
  for (char c : n)
    if (c < '0' || c > '9') return std::nullopt;
  if (n.size() > 9) return std::nullopt;
  return std::make_pair(id, std::stoi(n));
}

std::vector<std::string> split_words(const std::string& text) {
  std::vector<std::string> words;
  std::istringstream in(text);
  std::string w;
  while (in >> w) words.push_back(w);
  return words;
}

}  // namespace lfdem::server

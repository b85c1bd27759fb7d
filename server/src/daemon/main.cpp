// lfdemd: the LF-DEM job daemon.
//
// Signals: SIGTERM and SIGINT are blocked in every thread and received synchronously here
// with sigwait, so no handler and no global flag are needed; SIGPIPE is ignored (a client
// that hangs up must not kill the daemon).
#include <pthread.h>
#include <signal.h>

#include <chrono>
#include <ctime>
#include <iostream>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "lfdem/server/daemon.hpp"
#include "lfdem/server/options.hpp"
#include "lfdem/process_memory.hpp"
#include "lfdem/threads.hpp"

int main(int argc, char** argv) {
  // One OpenMP thread per simulation (may re-execute this program with the limit set).
  lfdem::limit_openmp_threads(argv);
  lfdem::set_process_memory_policy();  // freed factor-sized blocks leave, large ones on huge pages
  using lfdem::server::ParseOutcome;
  ParseOutcome parsed = lfdem::server::parse_flags(std::vector<std::string>(argv + 1, argv + argc));
  if (parsed.help) {
    std::cout << lfdem::server::usage_text();
    return 0;
  }
  if (parsed.version) {
    std::cout << lfdem::server::version_line() << "\n";
    return 0;
  }
  if (!parsed.error.empty()) {
    std::cerr << "lfdemd: " << parsed.error << "\n" << lfdem::server::usage_text();
    return 2;
  }

  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);  // inherited by every thread below
  signal(SIGPIPE, SIG_IGN);

  auto log_mutex = std::make_shared<std::mutex>();
  auto log = [log_mutex](const std::string& line) {
    const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
    std::lock_guard<std::mutex> lock(*log_mutex);
    std::cerr << stamp << " lfdemd: " << line << std::endl;
  };

  auto created = lfdem::server::Daemon::create(parsed.options, log);
  if (!created.ok()) {
    log(created.problem().detail);
    return 1;
  }
  auto& daemon = created.value();
  auto started = daemon->start();
  if (!started.ok()) {
    log(started.problem().detail);
    return 1;
  }
  int sig = 0;
  sigwait(&stop_signals, &sig);
  log(std::string("received ") + (sig == SIGTERM ? "SIGTERM" : "SIGINT") +
      ": checkpointing running jobs");
  daemon->stop();
  return 0;
}

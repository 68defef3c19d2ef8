// ChildProcess: one process the launcher started, addressed only by its pid.
// Stop() sends SIGTERM, waits, then SIGKILLs, and always reaps, so nothing
// the launcher started outlives it; the destructor stops a process still
// running. Move-only. Not thread-safe.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

#include "common/status.h"

namespace cmap::peers {

class ChildProcess {
 public:
  // Starts argv[0] (a path) with its arguments; stdout and stderr are
  // appended to `log_path`. Fails when the program cannot be started.
  static StatusOr<ChildProcess> Spawn(const std::vector<std::string>& argv,
                                      const std::string& log_path);

  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess();

  pid_t pid() const { return pid_; }
  // Reaps the process if it has exited (non-blocking).
  bool Running();
  // Sends `signal` to the process if it is still running.
  void Signal(int signal);
  // SIGTERM, up to `grace_s` for it to exit, then SIGKILL. Returns the exit
  // status as ExitStatus() does.
  int Stop(double grace_s);
  // Exit code, or -N when killed by signal N; nullopt while running.
  std::optional<int> ExitStatus() const { return exit_status_; }

 private:
  explicit ChildProcess(pid_t pid) : pid_(pid) {}
  pid_t pid_ = -1;
  std::optional<int> exit_status_;
};

}  // namespace cmap::peers

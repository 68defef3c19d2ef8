#include "evaluation/gnuplot.h"

#include <fmt/format.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <utility>
#include <vector>

#include "io/trajectory_io.h"

extern char** environ;

namespace cmap::internal {
namespace {

namespace fs = std::filesystem;

// The last `max_chars` of `text`: gnuplot's complaint is at the end.
std::string Tail(const std::string& text, std::size_t max_chars) {
  return text.size() <= max_chars ? text : "..." + text.substr(text.size() - max_chars);
}

// Starts `argv` with stdout and stderr to `log_path` and waits. The exit
// status, or -1 with `spawn_error` set when it could not be started.
int SpawnAndWait(const std::vector<std::string>& argv, const std::string& log_path,
                 int* spawn_error) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  *spawn_error = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (*spawn_error != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

StatusOr<GnuplotJob> GnuplotJob::Create(const PlotOptions& options) {
  std::error_code ec;
  const fs::path parent = options.work_dir.empty() ? fs::temp_directory_path(ec)
                                                   : fs::path(options.work_dir);
  // mkdtemp's template: it replaces the X's and makes the folder, a new one,
  // which is the only folder the destructor removes.
  std::string pattern = (fs::absolute(parent, ec) / "cmap-plot-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    return IoError(fmt::format("cannot make a plot folder '{}': {}", pattern, std::strerror(errno)));
  }
  return GnuplotJob(pattern, options);
}

GnuplotJob::GnuplotJob(std::string dir, PlotOptions options)
    : dir_(std::move(dir)), options_(std::move(options)) {}

GnuplotJob::GnuplotJob(GnuplotJob&& other) noexcept
    : dir_(std::exchange(other.dir_, "")), options_(std::move(other.options_)) {}

GnuplotJob::~GnuplotJob() {
  if (dir_.empty()) return;
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

std::string GnuplotJob::Path(const std::string& name) const { return (fs::path(dir_) / name).string(); }

Status GnuplotJob::WriteFile(const std::string& name, const std::string& contents) const {
  return WriteFileAtomically(Path(name), contents);
}

StatusOr<std::string> GnuplotJob::RunForSvg(const std::string& script) const {
  CMAP_RETURN_IF_ERROR(WriteFile("script.gp", script));
  int spawn_error = 0;
  const int exit_code =
      SpawnAndWait({options_.gnuplot_binary, Path("script.gp")}, Path("gnuplot.log"), &spawn_error);
  if (exit_code < 0) {
    return FailedPrecondition(fmt::format("cannot run '{}': {} (scripts/deps.sh installs gnuplot-nox)",
                                          options_.gnuplot_binary, std::strerror(spawn_error)));
  }
  const StatusOr<std::string> log = ReadFileToString(Path("gnuplot.log"));
  const std::string messages = log.ok() ? Tail(*log, 600) : "";
  if (exit_code != 0) {
    return Internal(fmt::format("gnuplot exited with {}: {}", exit_code, messages));
  }
  StatusOr<std::string> svg = ReadFileToString(Path("out.svg"));
  if (!svg.ok() || svg->find("</svg>") == std::string::npos) {
    return Internal(fmt::format("gnuplot wrote no SVG: {}", messages));
  }
  return svg;
}

std::string GnuplotQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') out += '\'';
    if (c == '\n') {
      out += ' ';
      continue;
    }
    out += c;
  }
  return out + "'";
}

}  // namespace cmap::internal

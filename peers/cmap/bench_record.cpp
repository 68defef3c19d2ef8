#include "cmap/bench_record.h"

#include <fmt/chrono.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <thread>

#include "cmap/build_info.h"

namespace cmap::cli {
namespace {

double LoadAverage() {
  double load = 0.0;
  return getloadavg(&load, 1) == 1 ? load : -1.0;
}

// Arguments with shell-special characters are quoted so the line can be pasted.
std::string Quoted(const std::string& arg) {
  if (arg.find_first_of(" \t'\"$|&;<>*?()[]{}") == std::string::npos && !arg.empty()) return arg;
  return "'" + arg + "'";
}

}  // namespace

BenchStart StartBench() { return {std::chrono::system_clock::now(), LoadAverage()}; }

std::string InvokedCommand() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  const std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string line = "build/bin/cmap";
  bool first = true;
  std::string::size_type at = 0;
  while (at < raw.size()) {
    const auto end = raw.find('\0', at);
    const std::string arg = raw.substr(at, end == std::string::npos ? std::string::npos : end - at);
    if (!first) line += " " + Quoted(arg);
    first = false;
    if (end == std::string::npos) break;
    at = end + 1;
  }
  return line;
}

std::string BenchFooter(const BenchStart& start) {
  const std::string commit =
      fmt::format("{}{}", BuildCommit(), BuildTreeHadChanges() ? " with uncommitted changes" : "");
  return fmt::format(
      "Command: `{}`. Built from commit {}; run {:%Y-%m-%d %H:%M} UTC; load average (1 min) "
      "{:.2f} at the start, {:.2f} at the end, on {} cores.\n",
      InvokedCommand(), commit, fmt::gmtime(std::chrono::system_clock::to_time_t(start.at)),
      start.load_1min, LoadAverage(), std::thread::hardware_concurrency());
}

}  // namespace cmap::cli

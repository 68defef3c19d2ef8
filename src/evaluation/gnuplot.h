// One gnuplot run in a temporary folder of its own: the data files and the
// script go in, the SVG comes out (internal to the plots; plots.h is what
// other modules use). Not thread-safe per object; distinct objects are
// independent.
#pragma once

#include <string>

#include "common/status.h"
#include "evaluation/plots.h"

namespace cmap::internal {

class GnuplotJob {
 public:
  // Makes the folder (mkdtemp under options.work_dir or the system's
  // temporary directory). kIoError when it cannot.
  static StatusOr<GnuplotJob> Create(const PlotOptions& options);
  GnuplotJob(GnuplotJob&& other) noexcept;
  GnuplotJob& operator=(GnuplotJob&&) = delete;
  GnuplotJob(const GnuplotJob&) = delete;
  ~GnuplotJob();  // removes the folder and everything in it

  // The absolute path of `name` inside the folder.
  std::string Path(const std::string& name) const;
  Status WriteFile(const std::string& name, const std::string& contents) const;

  // Writes `script` (which must `set output` to Path("out.svg")), runs gnuplot
  // on it and returns out.svg. kFailedPrecondition when gnuplot cannot be
  // started, kInternal when it fails or writes nothing (with its stderr).
  StatusOr<std::string> RunForSvg(const std::string& script) const;

 private:
  GnuplotJob(std::string dir, PlotOptions options);
  std::string dir_;
  PlotOptions options_;
};

// `text` as a single-quoted gnuplot string (quotes doubled).
std::string GnuplotQuote(const std::string& text);

}  // namespace cmap::internal

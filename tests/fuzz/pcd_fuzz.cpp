// ReadScan (io/dataset.h) on an arbitrary file: a refusal is a Status, never an exception, an
// allocation the file cannot back or a read past its end (the sanitizers of scripts/fuzz.sh
// see those); an accepted cloud has as many colours as points, or none.
#include "fuzz_support.h"
#include "io/dataset.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cmap;
  const std::filesystem::path path = fuzz::Scratch::Dir() / "scan.pcd";
  fuzz::WriteFile(path, fuzz::AsString(data, size));
  const StatusOr<ScanCloud> read = ReadScan(path.string());
  if (!read.ok()) return 0;
  CMAP_FUZZ_CHECK(!read->has_rgb() || read->rgb.cols() == read->xyz.cols());
  // Each point takes at least one byte of the file (12 binary, 6 ascii characters).
  CMAP_FUZZ_CHECK(static_cast<std::size_t>(read->xyz.cols()) <= size);
  return 0;
}

// ReadDataset (io/dataset.h) with the fuzz input as dataset.yaml, beside a valid robot folder
// (dataset_fixture.h): a refusal is a Status naming the file, never a YAML exception or an
// assert; an accepted dataset keeps CheckAccepted's properties.
#include "dataset_fixture.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cmap;
  const fuzz::DatasetFixture& f = fuzz::Fixture();
  fuzz::WriteFile(f.dir / "dataset.yaml", fuzz::AsString(data, size));
  const StatusOr<Dataset> read = ReadDataset(f.dir.string());
  if (read.ok()) {
    fuzz::CheckAccepted(*read);
  } else {
    CMAP_FUZZ_CHECK(!read.status().message().empty());
  }
  return 0;
}

// ReadDataset (io/dataset.h) with the fuzz input as the robot's detections.csv in a valid
// dataset (dataset_fixture.h): a refusal is a Status naming the file and line; an accepted
// detection has a finite pose and a covariance InformationFromCovariance inverts.
#include "dataset_fixture.h"
#include "graph/covariance.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cmap;
  const fuzz::DatasetFixture& f = fuzz::Fixture();
  fuzz::WriteFile(f.dir / "reu1" / "detections.csv", fuzz::AsString(data, size));
  const StatusOr<Dataset> read = ReadDataset(f.dir.string());
  if (!read.ok()) return 0;
  fuzz::CheckAccepted(*read);
  for (const RobotDetection& d : read->robots[0].detections) {
    CMAP_FUZZ_CHECK(InformationFromCovariance(d.covariance).ok());
  }
  return 0;
}

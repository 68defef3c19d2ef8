// LoadSwarmScenario (peers/swarm/scenario.h) on an arbitrary file: a refusal is a Status,
// never a YAML exception; an accepted scenario is IsValid.
#include "fuzz_support.h"
#include "peers/swarm/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cmap;
  const std::filesystem::path path = fuzz::Scratch::Dir() / "swarm.yaml";
  fuzz::WriteFile(path, fuzz::AsString(data, size));
  const auto read = peers::LoadSwarmScenario(path.string());
  if (read.ok()) CMAP_FUZZ_CHECK(read->IsValid(nullptr));
  return 0;
}

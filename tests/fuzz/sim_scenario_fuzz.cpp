// LoadScenario (simulation/scenario.h), the `cmap sim` scenario, on an arbitrary file: a
// refusal is a Status, never a YAML exception or an assert; an accepted one is IsValid.
#include "fuzz_support.h"
#include "simulation/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cmap;
  const std::filesystem::path path = fuzz::Scratch::Dir() / "scenario.yaml";
  fuzz::WriteFile(path, fuzz::AsString(data, size));
  const auto read = sim::LoadScenario(path.string());
  if (read.ok()) CMAP_FUZZ_CHECK(read->IsValid(nullptr));
  return 0;
}

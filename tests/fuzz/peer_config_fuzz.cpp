// LoadPeerConfig (peers/peer/peer_config.h) on an arbitrary file: a refusal is a Status,
// never a YAML exception; an accepted configuration is IsValid.
#include "fuzz_support.h"
#include "peers/peer/peer_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cmap;
  const std::filesystem::path path = fuzz::Scratch::Dir() / "peer.yaml";
  fuzz::WriteFile(path, fuzz::AsString(data, size));
  const auto read = peers::LoadPeerConfig(path.string());
  if (read.ok()) CMAP_FUZZ_CHECK(read->IsValid(nullptr));
  return 0;
}

#include "peers/dds/samples.h"

namespace cmap::peers {

const char* SeparatorOriginName(SeparatorOrigin origin) {
  switch (origin) {
    case SeparatorOrigin::kMatching: return "matching";
    case SeparatorOrigin::kDetection: return "detection";
    case SeparatorOrigin::kGiven: return "given";
  }
  return "unknown";
}

}  // namespace cmap::peers

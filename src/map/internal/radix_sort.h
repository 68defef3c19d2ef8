// A stable LSD radix sort of records by an unsigned integer `key` member
// (internal to src/map; not included by other modules).
//
// Sorts by the key's low `bits` bits only (higher bits must be 0 or are
// ignored), in passes of 11 bits, each reading and writing every record once:
// O(records * ceil(bits / 11)), sequential memory traffic, no comparisons.
// `scratch` is the second buffer (resized; its contents are garbage after).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace cmap::map::internal {

template <typename Record>
void RadixSortByKey(std::vector<Record>& records, int bits, std::vector<Record>& scratch) {
  constexpr int kDigitBits = 11;
  constexpr std::size_t kBuckets = std::size_t{1} << kDigitBits;
  scratch.resize(records.size());
  std::vector<std::size_t> start(kBuckets + 1);
  for (int shift = 0; shift < bits; shift += kDigitBits) {
    std::fill(start.begin(), start.end(), 0);
    for (const Record& r : records) ++start[((r.key >> shift) & (kBuckets - 1)) + 1];
    for (std::size_t b = 1; b <= kBuckets; ++b) start[b] += start[b - 1];
    for (const Record& r : records) scratch[start[(r.key >> shift) & (kBuckets - 1)]++] = r;
    records.swap(scratch);
  }
}

}  // namespace cmap::map::internal

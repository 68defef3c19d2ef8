#include "common/heap.h"

#include <malloc.h>

namespace cmap {

void KeepFreedMemoryInTheHeap() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest allowed value
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

}  // namespace cmap

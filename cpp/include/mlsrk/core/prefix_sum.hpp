#pragma once
// Parallel prefix sums of counts (the counting sort of the neighbor grid, the wall images,
// issue 13). Integer sums are exact, so the result is the same for any thread count.
#include <vector>

#include "mlsrk/core/parallel.hpp"
#include "mlsrk/core/types.hpp"


namespace mlsrk {

// v[i] ← v[0] + … + v[i] for i in [0, n). Each thread sums its static block, the block
// totals are scanned, then each block is scanned from its offset (two reads of v).
template <class T>
void inclusive_scan(T* v, Index n) {
  std::vector<T> offset;
#pragma omp parallel if (parallel_items(n))
  {
    const ThreadBlock me(n);
    const int threads = me.threads, t = me.thread;
#pragma omp single
    offset.assign(static_cast<size_t>(threads) + 1, T(0));
    const Index begin = me.begin, end = me.end;
    T sum = T(0);
    for (Index i = begin; i < end; ++i) sum += v[i];
    offset[t + 1] = sum;
#pragma omp barrier
#pragma omp single
    for (int b = 0; b < threads; ++b) offset[b + 1] += offset[b];
    T run = offset[t];
    for (Index i = begin; i < end; ++i) {
      run += v[i];
      v[i] = run;
    }
  }
}

}  // namespace mlsrk

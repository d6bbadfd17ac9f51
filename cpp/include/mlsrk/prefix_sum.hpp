#pragma once
// Parallel prefix sums of counts (the counting sort of the neighbor grid, the wall images,
// issue 13). Integer sums are exact, so the result is the same for any thread count.
#include <vector>

#include "mlsrk/parallel.hpp"
#include "mlsrk/types.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace mlsrk {

// v[i] ← v[0] + … + v[i] for i in [0, n). Each thread sums its static block, the block
// totals are scanned, then each block is scanned from its offset (two reads of v).
template <class T>
void inclusive_scan(T* v, Index n) {
  std::vector<T> offset;
#pragma omp parallel if (parallel_items(n))
  {
    int threads = 1, t = 0;
#ifdef _OPENMP
    threads = omp_get_num_threads();
    t = omp_get_thread_num();
#endif
#pragma omp single
    offset.assign(static_cast<size_t>(threads) + 1, T(0));
    const Index begin = n * t / threads, end = n * (t + 1) / threads;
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

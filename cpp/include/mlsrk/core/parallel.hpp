#pragma once
// When a parallel loop is worth its threads (issue 13). Below a work threshold a loop runs
// on the calling thread alone (OpenMP `if` clause): waking the other threads costs 2–50 µs
// on an idle machine, and under load a pass waits for whichever thread the scheduler left
// out, a time slice of milliseconds, so small passes only lose by forking. Every loop
// writes each index on its own (gathers; max and integer reductions), so results are
// bit-identical whichever way a loop runs (tests/core/test_threads.py checks this).
//
// The thresholds are process-wide like the OpenMP thread count they qualify (they hold no
// simulation state); tests lower them to run small scenes in parallel.
#include <atomic>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "mlsrk/core/types.hpp"

namespace mlsrk {

// Loops doing a neighbor gather per row (about 10–60 pairs, 0.3–3 µs per row).
inline constexpr Index kParallelMinRows = 4096;
// Loops doing O(1) work per item (copies, per-particle updates, 5–50 ns per item).
inline constexpr Index kParallelMinItems = 32768;

inline std::atomic<Index> parallel_min_rows{kParallelMinRows};
inline std::atomic<Index> parallel_min_items{kParallelMinItems};

inline bool parallel_rows(Index n) { return n >= parallel_min_rows.load(std::memory_order_relaxed); }
inline bool parallel_items(Index n) { return n >= parallel_min_items.load(std::memory_order_relaxed); }

// Inside a parallel region: this thread's number, the team's size and its static block
// [begin, end) of n items (thread after thread, so that per-block results placed in
// thread order give the serial order for any thread count).
struct ThreadBlock {
  int thread = 0, threads = 1;
  Index begin = 0, end = 0;
  explicit ThreadBlock(Index n) {
#ifdef _OPENMP
    threads = omp_get_num_threads();
    thread = omp_get_thread_num();
#endif
    begin = n * thread / threads;
    end = n * (thread + 1) / threads;
  }
};

}  // namespace mlsrk

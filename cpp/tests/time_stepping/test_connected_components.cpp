// label_components (connected_components.hpp) against a breadth-first search on random
// neighbor graphs: clustered points joined within a radius (a symmetric list, as the
// solver's), with kinematic points and rows past n (wall ghosts), and a list with one-sided
// entries. Labels must equal the reference's (numbered by smallest index) with and without
// the pair table's mirror, serially and in parallel blocks of 1 to 4 threads.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <queue>
#include <string>
#include <random>
#include <vector>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "check.hpp"
#include "mlsrk/approximation/pair_table.hpp"
#include "mlsrk/time_stepping/connected_components.hpp"

using namespace mlsrk;

namespace {

struct Graph {
  NeighborList list;
  std::vector<std::int64_t> mirror;
  std::vector<std::uint8_t> kinematic;
  Index n = 0;
};

// Points in a few clusters on a line; entries within `radius` (rows sorted), plus, if
// one_sided, some entries that only one end of the pair holds.
Graph random_graph(unsigned seed, Index n, Index rows, bool one_sided) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> x(static_cast<size_t>(rows));
  for (Index i = 0; i < rows; ++i) x[i] = std::floor(8.0 * u(rng)) * 10.0 + 6.0 * u(rng);
  Graph g;
  g.n = n;
  g.kinematic.resize(static_cast<size_t>(n));
  for (Index i = 0; i < n; ++i) g.kinematic[i] = u(rng) < 0.05;
  std::vector<std::vector<std::int32_t>> adj(static_cast<size_t>(rows));
  for (Index i = 0; i < rows; ++i)
    for (Index j = 0; j < rows; ++j)
      if (std::abs(x[i] - x[j]) < 0.08) adj[i].push_back(static_cast<std::int32_t>(j));
  // n > rows: the last points have no row of their own, only entries in others' rows.
  for (Index j = rows; j < n; ++j)
    for (int k = 0; k < 2; ++k) adj[static_cast<size_t>(u(rng) * rows)].push_back(static_cast<std::int32_t>(j));
  for (auto& row : adj) std::sort(row.begin(), row.end());
  if (one_sided)
    for (int k = 0; k < 20; ++k) {
      const Index i = static_cast<Index>(u(rng) * rows), j = static_cast<Index>(u(rng) * rows);
      adj[i].push_back(static_cast<std::int32_t>(j));
      std::sort(adj[i].begin(), adj[i].end());
      adj[i].erase(std::unique(adj[i].begin(), adj[i].end()), adj[i].end());
    }
  g.list.offsets.push_back(0);
  for (const auto& row : adj) {
    g.list.indices.insert(g.list.indices.end(), row.begin(), row.end());
    g.list.offsets.push_back(static_cast<Index>(g.list.indices.size()));
  }
  g.mirror.resize(g.list.indices.size());
  for (Index i = 0; i < rows; ++i)
    for (Index s = g.list.offsets[i]; s < g.list.offsets[i + 1]; ++s)
      g.mirror[s] = mirror_entry(g.list, rows, i, g.list.indices[s]);
  return g;
}

// Components by breadth-first search over the entries in both directions.
std::vector<Index> reference_labels(const Graph& g) {
  const Index rows = g.list.rows();
  std::vector<std::vector<Index>> adj(static_cast<size_t>(g.n));
  for (Index i = 0; i < std::min(rows, g.n); ++i)
    for (Index s = g.list.offsets[i]; s < g.list.offsets[i + 1]; ++s) {
      const Index j = g.list.indices[s];
      if (j == i || j >= g.n || g.kinematic[i] || g.kinematic[j]) continue;
      adj[i].push_back(j);
      adj[j].push_back(i);
    }
  std::vector<Index> label(static_cast<size_t>(g.n), -1);
  Index count = 0;
  for (Index start = 0; start < g.n; ++start) {
    if (g.kinematic[start] || label[start] >= 0) continue;
    std::queue<Index> q;
    q.push(start);
    label[start] = count;
    while (!q.empty()) {
      const Index i = q.front();
      q.pop();
      for (Index j : adj[i])
        if (label[j] < 0) {
          label[j] = count;
          q.push(j);
        }
    }
    ++count;
  }
  return label;
}

}  // namespace

int main() {
  const Index saved = parallel_min_rows;
  parallel_min_rows = 0;  // parallel blocks even for these small graphs
  int cases = 0;
  for (unsigned seed = 1; seed <= 6; ++seed)
    for (bool one_sided : {false, true}) {
      // Odd seeds: n < rows, the last rows are wall ghosts (they join nothing). Even seeds:
      // n > rows, the last points have no row.
      const Graph g = seed % 2 ? random_graph(seed, 900, 1000, one_sided) : random_graph(seed, 1000, 900, one_sided);
      const std::vector<Index> expected = reference_labels(g);
      const Index expected_count = *std::max_element(expected.begin(), expected.end()) + 1;
      for (int threads = 1; threads <= 4; ++threads) {
#ifdef _OPENMP
        omp_set_num_threads(threads);
#endif
        for (bool with_mirror : {false, true}) {
          test::ScopedContext ctx("seed " + std::to_string(seed) + (one_sided ? " one-sided" : "") + ", " +
                                  std::to_string(threads) + " threads" + (with_mirror ? ", mirror" : ""));
          std::vector<Index> label;
          const Index count =
              label_components(g.n, g.kinematic, g.list, label, with_mirror ? g.mirror.data() : nullptr);
          CHECK(count == expected_count);
          CHECK(label == expected);
          ++cases;
        }
      }
    }
  parallel_min_rows = saved;
  CHECK(cases == 96);
  return mlsrk::test::report("test_connected_components");
}

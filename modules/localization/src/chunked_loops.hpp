// Loops over particles in fixed chunks (parallel_chunks.hpp), for the library's OpenMP-built
// sources only.
#pragma once

#include "hmcl/localization/parallel_chunks.hpp"

#include <algorithm>
#include <vector>

namespace hmcl::localization {

// body(chunk, begin, end) for every chunk.
template <class Body>
void forParticleChunks(size_t n, int threads, Body&& body) {
  const size_t chunks = particleChunks(n);
#pragma omp parallel for num_threads(std::max(1, threads)) schedule(static) if (chunks > 1)
  for (size_t c = 0; c < chunks; ++c) body(c, c * kParticleChunk, std::min(n, (c + 1) * kParticleChunk));
}

// Σ_i term(i) over [0, n): per-chunk sums, added in chunk order.
template <class Term>
double sumOverParticles(size_t n, int threads, Term&& term) {
  std::vector<double> sums(particleChunks(n), 0.0);
  forParticleChunks(n, threads, [&](size_t c, size_t begin, size_t end) {
    double s = 0;
    for (size_t i = begin; i < end; ++i) s += term(i);
    sums[c] = s;
  });
  double total = 0;
  for (double s : sums) total += s;
  return total;
}

}  // namespace hmcl::localization

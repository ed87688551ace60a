// The fixed chunks in which the filter's loops over particles run, in parallel (OpenMP) when there
// is more than one (the loops: src/chunked_loops.hpp).
//
// Chunk c always covers [c·kParticleChunk, min(n, (c + 1)·kParticleChunk)), whatever the number of
// threads, so per-chunk partial sums added in chunk order give the same result on any number of
// threads; with a single chunk (n ≤ kParticleChunk, tracking-size clouds) the loop is the plain
// serial loop, in the same order.
#pragma once

#include <cstddef>

namespace hmcl::localization {

constexpr size_t kParticleChunk = 8192;

inline size_t particleChunks(size_t n) { return (n + kParticleChunk - 1) / kParticleChunk; }

}  // namespace hmcl::localization

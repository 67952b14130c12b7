#pragma once
// Internal: wraps a configured sampler so every draw is counted. Lets the CLI, benchmarks and
// tests prove the planner really drew from the configured sampler (OMPL 1.5.2 has code paths,
// e.g. informed sampling, that silently bypass a space's sampler allocator).
#include <mavplan/plugin.hpp>

#include <cstdint>
#include <memory>

namespace mavplan {

StateSamplerAllocatorFn countingAllocator(StateSamplerAllocatorFn inner,
                                          std::shared_ptr<std::uint64_t> counter);

}  // namespace mavplan

#pragma once
// The order statistics every report uses, in one place. Two definitions on purpose:
//   percentiles()  nearest rank: each figure is a value that occurred (a flight's replan
//                  latency p99 is one real replan's latency);
//   quantile()     linear interpolation between order statistics (numpy's default): the
//                  bench summaries' medians and p90s over runs.
#include <cstddef>
#include <vector>

namespace mavplan {

struct Percentiles {
  double p50 = 0.0, p99 = 0.0, max = 0.0;
  std::size_t count = 0;  // finite values
};
// Over the finite values; zeros when there are none.
Percentiles percentiles(std::vector<double> values);

// Quantile q in [0, 1] over the non-NaN values; NaN when there are none.
double quantile(std::vector<double> values, double q);

}  // namespace mavplan

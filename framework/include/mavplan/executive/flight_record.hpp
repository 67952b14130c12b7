#pragma once
// The flight record written as it is flown (mavplan fly streams every flight): trajectory.csv,
// commands.csv, cycles.csv and events.csv line by line, with in memory only what the summary
// and the picture need, each bounded: a thinned flown path (ThinnedTrack), a histogram of the
// cycle times (StreamingPercentiles) and counts. Streams are flushed at each event and at the
// end, so a process that dies loses at most the last few seconds of samples.
#include <mavplan/executive/executive.hpp>
#include <mavplan/stats.hpp>

#include <memory>
#include <string>
#include <vector>

namespace mavplan::executive {

class StreamingFlightRecord final : public FlightRecordSink {
 public:
  // Creates the four files in `dir` (which must exist) with their headers; throws
  // std::runtime_error naming the file that cannot be written.
  explicit StreamingFlightRecord(const std::string& dir, std::size_t kept_samples = 4096);
  ~StreamingFlightRecord() override;

  void trajectory(const TrajectorySample& sample) override;
  void command(const CommandSample& sample) override;
  void cycle(const CycleSample& sample) override;
  void event(const ExecEvent& event) override;
  void tookOff(double t_s) override;
  void ended(double t_s) override;

  struct Totals {
    std::vector<TrajectorySample> flown;  // thinned evenly over the whole record, the last sample last
    double airborne_distance_m = 0.0;     // every sample from take-off on
    std::size_t airborne_commands = 0;    // from take-off to the end
    Percentiles cycle_ms;                 // within 0.5 % (StreamingPercentiles)
    Percentiles cross_track_m;            // Following cycles, within 0.5 %
    std::size_t trajectory_samples = 0, commands = 0, cycles = 0, events = 0;
  };
  // Flushes the files and returns what the record holds so far (after the flight: the whole
  // flight's). Throws std::runtime_error when a file could not be written (a full disk).
  Totals totals();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mavplan::executive

#include <mavplan/executive/flight_record.hpp>
#include <mavplan/thinned_track.hpp>

#include "record_csv.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <mutex>
#include <optional>
#include <stdexcept>

namespace mavplan::executive {

namespace {
struct CsvFile {
  std::string path;
  std::ofstream out;
  CsvFile(const std::string& p, const char* header) : path(p), out(p) {
    if (!out) throw std::runtime_error("cannot write " + path);
    out << std::setprecision(9) << header;
  }
};
}  // namespace

// One mutex over everything: each thread appends a line at 15-20 Hz, so it is never contended
// for long, and the totals stay consistent with the files.
struct StreamingFlightRecord::Impl {
  std::mutex mutex;
  CsvFile trajectory, commands, cycles, events;
  ThinnedTrack<TrajectorySample> flown;
  std::optional<double> takeoff_s, end_s;
  std::optional<Vec3> last_airborne;
  Totals totals;
  StreamingPercentiles cycle_ms, cross_track_m;

  Impl(const std::string& dir, std::size_t kept)
      : trajectory(dir + "/trajectory.csv", csv::kTrajectoryHeader),
        commands(dir + "/commands.csv", csv::kCommandsHeader),
        cycles(dir + "/cycles.csv", csv::kCyclesHeader),
        events(dir + "/events.csv", csv::kEventsHeader),
        flown(kept) {}

  void flushAll() {
    for (CsvFile* f : {&trajectory, &commands, &cycles, &events}) f->out.flush();
  }
};

StreamingFlightRecord::StreamingFlightRecord(const std::string& dir, std::size_t kept_samples)
    : impl_(std::make_unique<Impl>(dir, kept_samples)) {}

StreamingFlightRecord::~StreamingFlightRecord() = default;

void StreamingFlightRecord::trajectory(const TrajectorySample& s) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  csv::row(impl_->trajectory.out, s);
  impl_->flown.add(s);
  ++impl_->totals.trajectory_samples;
  if (impl_->takeoff_s && s.t_s >= *impl_->takeoff_s) {
    if (impl_->last_airborne)
      impl_->totals.airborne_distance_m += (s.position - *impl_->last_airborne).norm();
    impl_->last_airborne = s.position;
  }
}

void StreamingFlightRecord::command(const CommandSample& c) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  csv::row(impl_->commands.out, c);
  ++impl_->totals.commands;
  if (impl_->takeoff_s && c.t_s >= *impl_->takeoff_s && (!impl_->end_s || c.t_s <= *impl_->end_s))
    ++impl_->totals.airborne_commands;
}

void StreamingFlightRecord::cycle(const CycleSample& c) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  csv::row(impl_->cycles.out, c);
  impl_->cycle_ms.add(c.wall_ms);
  impl_->cross_track_m.add(c.cross_track_m);  // NaN (not Following) is not counted
  ++impl_->totals.cycles;
}

void StreamingFlightRecord::event(const ExecEvent& e) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  csv::row(impl_->events.out, e);
  ++impl_->totals.events;
  impl_->flushAll();
}

void StreamingFlightRecord::tookOff(double t_s) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->takeoff_s = t_s;
}

void StreamingFlightRecord::ended(double t_s) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->end_s = t_s;
  impl_->flushAll();
}

StreamingFlightRecord::Totals StreamingFlightRecord::totals() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->flushAll();
  for (const CsvFile* f : {&impl_->trajectory, &impl_->commands, &impl_->cycles, &impl_->events})
    if (!f->out) throw std::runtime_error("writing " + f->path + " failed (disk full?)");
  Totals t = impl_->totals;
  t.flown = impl_->flown.items();
  t.cycle_ms = impl_->cycle_ms.get();
  t.cross_track_m = impl_->cross_track_m.get();
  return t;
}

}  // namespace mavplan::executive

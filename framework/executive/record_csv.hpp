#pragma once
// The flight record's CSV layouts, one place for both writers: the in-memory record written
// after the flight (writeMissionOutputs) and the one streamed as it is flown (flight_record.cpp).
#include <mavplan/executive/executive.hpp>

#include <ostream>
#include <string>

namespace mavplan::executive::csv {

inline const char* kTrajectoryHeader = "t_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,yaw_rad\n";
inline const char* kCommandsHeader = "t_s,vx_mps,vy_mps,vz_mps,yaw_rate_rps,state,hold\n";
inline const char* kCyclesHeader = "t_s,wall_ms,cross_track_m\n";
inline const char* kEventsHeader = "t_s,type,latency_ms,planner_time_ms,detail\n";

void row(std::ostream& f, const TrajectorySample& s);
void row(std::ostream& f, const CommandSample& c);
void row(std::ostream& f, const CycleSample& c);
void row(std::ostream& f, const ExecEvent& e);
std::string field(const std::string& s);  // quoted when it holds a comma, quote or newline

}  // namespace mavplan::executive::csv

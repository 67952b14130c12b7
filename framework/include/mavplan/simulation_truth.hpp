#pragma once
// Optional interface a drone plugin may implement beside DroneInterface: what only a simulator
// knows. A real vehicle's plugin implements DroneInterface alone; the mission runner discovers
// this one with dynamic_cast (as plan() discovers PlannerReport) and reports collisions and
// draws the true world when it is there.
#include <mavplan/geometry.hpp>
#include <mavplan/shapes.hpp>

#include <limits>
#include <string>
#include <vector>

namespace mavplan {

// Collisions of the real body with the real obstacles.
struct GroundTruth {
  struct Contact {
    double t_s = 0.0;      // clock time the body entered the obstacle
    std::string obstacle;  // "ground", "static 12", "moving 1" (the world file's order)
    Vec3 position = Vec3::Zero();
  };
  std::size_t collisions = 0;     // contact events: body entering an obstacle, counted once per entry
  std::vector<Contact> contacts;  // the first 100 of them
  double min_clearance_m = std::numeric_limits<double>::infinity();  // body surface to any obstacle
  double clearance_m = std::numeric_limits<double>::infinity();      // the same, now
};

// The true world, for pictures of a flight: static obstacles and where moving ones have been.
struct WorldSketch {
  using Shape = mavplan::Shape;
  Aabb bounds;
  std::vector<Shape> static_obstacles;
  std::vector<Shape> moving_obstacles;           // as they are now
  std::vector<std::vector<Vec3>> moving_tracks;  // centre positions recorded so far, one per obstacle
};

class SimulationTruth {
 public:
  virtual ~SimulationTruth();
  virtual GroundTruth groundTruth() const = 0;
  virtual WorldSketch worldSketch() const = 0;
  // The true centres of the moving obstacles (the world file's order) at clock time t_s, past or
  // future: a simulator's motions are scripted. For scoring the tracker's predictions
  // (executive/prediction_score.hpp), never for flying. Empty: the backend cannot say.
  virtual std::vector<Vec3> moverCentersAt(double t_s) const;
};

}  // namespace mavplan

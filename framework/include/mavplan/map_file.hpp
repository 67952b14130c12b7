#pragma once
// Filling an obstacle map from files, for planning queries and benchmarks: `.pcd` point
// clouds, OctoMap `.bt`/`.ot` trees and OctoMap's `scan.dat` text scan graphs.
#include <mavplan/map.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace mavplan {

// One scan of a scan graph: its points already in the world frame, and where the sensor was.
struct Scan {
  Pose sensor_pose;
  PointCloud cloud;
};

// Reads OctoMap's plain-ASCII scan graph (the format of ScanGraph::readPlainASCII): a line
// "NODE x y z roll pitch yaw" starts a scan taken from that pose (metres, radians; rotation
// Rz(yaw) Ry(pitch) Rx(roll)), each following "x y z" line is a point in that scan's frame.
// Lines starting with '#' or a space and empty lines are skipped. Points before the first NODE
// form one scan taken at the origin (liboctomap's example scan.dat has no NODE line at all).
// A path ending in ".bz2" is decompressed while reading. Throws std::runtime_error naming the
// file and line on anything else.
std::vector<Scan> readScanDat(const std::string& path);

// Occupied voxel centres of an OctoMap file (.bt or .ot), pruned leaves expanded to the tree's
// resolution. Throws std::runtime_error when the file cannot be read.
std::vector<Eigen::Vector3f> readOctomapOccupied(const std::string& path);

struct MapFillStats {
  std::size_t scans = 0;   // insert() calls made
  std::size_t points = 0;  // points handed to the map (non-finite ones included: maps drop them)
};

// Inserts a file into `map`, chosen by extension: `.pcd` and `.bt`/`.ot` as one cloud observed
// from `sensor_pose`; `.dat` / `.dat.bz2` (scan graph) as one insert per scan, each from its
// own pose (`sensor_pose` is then unused). Throws std::runtime_error for an unknown extension
// or an unreadable file.
MapFillStats fillMapFromFile(ObstacleMap& map, const std::string& path, const Pose& sensor_pose = Pose());

}  // namespace mavplan

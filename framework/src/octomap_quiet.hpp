#pragma once
// Internal: liboctomap (Debian's build) prints "Reading binary octree type OcTree" on std::cerr
// for every file it reads. Its failures are reported by return values, which the readers turn
// into their own errors, so the chatter is muted around the read. Loading happens before any
// thread of ours writes to std::cerr.
#include <iostream>
#include <streambuf>

namespace mavplan {

class QuietOctomap {
 public:
  QuietOctomap() : saved_(std::cerr.rdbuf(&sink_)) {}
  ~QuietOctomap() { std::cerr.rdbuf(saved_); }
  QuietOctomap(const QuietOctomap&) = delete;
  QuietOctomap& operator=(const QuietOctomap&) = delete;

 private:
  struct NullBuffer : std::streambuf {
    int overflow(int c) override { return traits_type::not_eof(c); }
  };
  NullBuffer sink_;
  std::streambuf* saved_;
};

}  // namespace mavplan

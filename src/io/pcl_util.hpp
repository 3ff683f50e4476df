// Private to src/io: silences PCL's console while one of its readers or writers runs, so that
// faults reach the caller only as typed scenelab errors. Serialised by a mutex because PCL's
// verbosity level is global.
#pragma once

#include <mutex>

namespace scenelab::io_detail {

class QuietPcl {
 public:
  QuietPcl();
  ~QuietPcl();
  QuietPcl(const QuietPcl&) = delete;
  QuietPcl& operator=(const QuietPcl&) = delete;

 private:
  std::lock_guard<std::mutex> lock_;
  int saved_ = 0;
};

}  // namespace scenelab::io_detail

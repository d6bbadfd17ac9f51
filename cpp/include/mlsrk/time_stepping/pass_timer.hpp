#pragma once
// Adds the wall time of its scope to one pass's total (Solver::timings).
#include <chrono>

namespace mlsrk {

class PassTimer {
 public:
  explicit PassTimer(double& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~PassTimer() {
    total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  double& total_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace mlsrk

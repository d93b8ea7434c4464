// The error of bad input to an analysis (a malformed range, an unknown key, a journal that is
// not slvs'...): a one-line message naming the option or the cause.
#pragma once

#include <stdexcept>

namespace slvs::inline parallel {

class AnalysisError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace slvs::inline parallel
